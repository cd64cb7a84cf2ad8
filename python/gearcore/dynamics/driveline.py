"""Closed-form driveline relations: two-inertia frequencies, transmissibility, engine
orders, and what engineers quote about idle excitation turned into model inputs.

All in SI units (rad/s, N m/rad, kg m², N m); convert with :mod:`gearcore.units`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from gearcore import _checks, _core

if TYPE_CHECKING:  # pragma: no cover
    from gearcore.model import Model

__all__ = [
    "acceleration_from_speed_fluctuation",
    "base_frequency",
    "damping_ratio",
    "free_free_frequency",
    "mean_torque_for_balance",
    "nominal_losses",
    "order_frequency",
    "resonance_stiffness",
    "transmissibility",
]


def free_free_frequency(stiffness: float, j1: float, j2: float) -> float:
    """``sqrt(k (J1 + J2) / (J1 J2))`` (rad/s): the torsional mode of two inertias on a
    spring, free at both ends — the torque-driven flywheel and gearbox input of the
    clutch paper's resonance calculation.

    Parameters
    ----------
    stiffness : float
        Torsional stiffness k of the spring, N m/rad (> 0).
    j1 : float
        Inertia J1 of the first (flywheel, driven) side, kg m² (> 0).
    j2 : float
        Inertia J2 of the second (gearbox input) side, kg m² (> 0).

    Returns
    -------
    float
        The free-free natural frequency, rad/s.

    Raises
    ------
    ValueError
        If an argument is not a positive finite number (the message names it).
    """
    k = _checks.positive(stiffness, "stiffness")
    a, b = _checks.positive(j1, "j1"), _checks.positive(j2, "j2")
    return math.sqrt(k * (a + b) / (a * b))


def base_frequency(stiffness: float, j2: float) -> float:
    """``sqrt(k / J2)`` (rad/s): the gearbox side on the spring over a moving base (the
    flywheel's imposed motion); it sets the frequency ratio of isolation.

    Parameters
    ----------
    stiffness : float
        Torsional stiffness k of the spring, N m/rad (> 0).
    j2 : float
        Inertia J2 of the second (gearbox input) side, kg m² (> 0).

    Returns
    -------
    float
        The base-excited natural frequency, rad/s.

    Raises
    ------
    ValueError
        If an argument is not a positive finite number (the message names it).
    """
    return math.sqrt(_checks.positive(stiffness, "stiffness") / _checks.positive(j2, "j2"))


def damping_ratio(damping: float, stiffness: float, j2: float) -> float:
    """``c / (2 sqrt(k J2))`` of the base-excited gearbox side.

    Parameters
    ----------
    damping : float
        Viscous damping c of the spring, N m s/rad (>= 0).
    stiffness : float
        Torsional stiffness k of the spring, N m/rad (> 0).
    j2 : float
        Inertia J2 of the second (gearbox input) side, kg m² (> 0).

    Returns
    -------
    float
        The damping ratio zeta, dimensionless.

    Raises
    ------
    ValueError
        If ``damping`` is negative or not a number, or ``stiffness`` or ``j2`` is not
        positive.
    """
    c = _checks.real(damping, "damping")
    if c < 0:
        raise ValueError(f"damping must be non-negative, got {damping!r}")
    return c / (
        2.0 * math.sqrt(_checks.positive(stiffness, "stiffness") * _checks.positive(j2, "j2"))
    )


def transmissibility(r: float, zeta: float = 0.0) -> float:
    """Base-excitation transmissibility ``sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta
    r)^2))`` (Kelly, Mechanical Vibrations): below 1 (isolation) only for r > sqrt(2).

    Parameters
    ----------
    r : float
        Frequency ratio, excitation over :func:`base_frequency`, dimensionless (>= 0).
    zeta : float, default 0.0
        Damping ratio (:func:`damping_ratio`), dimensionless (>= 0).

    Returns
    -------
    float
        Amplitude ratio of the output motion over the base motion, dimensionless;
        ``inf`` at undamped resonance (r = 1, zeta = 0).

    Raises
    ------
    ValueError
        If ``r`` or ``zeta`` is negative or not a number.
    """
    r = _checks.real(r, "r")
    z = _checks.real(zeta, "zeta")
    if r < 0 or z < 0:
        raise ValueError(f"r and zeta must be non-negative, got r={r!r}, zeta={z!r}")
    two_zr = 2.0 * z * r
    den = (1.0 - r * r) ** 2 + two_zr**2
    return math.inf if den == 0.0 else math.sqrt((1.0 + two_zr**2) / den)


def resonance_stiffness(omega: float, j1: float, j2: float) -> float:
    """The clutch stiffness (N m/rad) whose free-free mode sits at ``omega`` (rad/s):
    ``omega^2 J1 J2 / (J1 + J2)`` (the paper's 0.54 N m/deg at 800 rpm, order 1).

    Parameters
    ----------
    omega : float
        Target angular frequency, rad/s (> 0).
    j1 : float
        Inertia J1 of the first (flywheel, driven) side, kg m² (> 0).
    j2 : float
        Inertia J2 of the second (gearbox input) side, kg m² (> 0).

    Returns
    -------
    float
        The stiffness, N m/rad (the inverse of :func:`free_free_frequency`).

    Raises
    ------
    ValueError
        If an argument is not a positive finite number (the message names it).
    """
    w = _checks.positive(omega, "omega")
    a, b = _checks.positive(j1, "j1"), _checks.positive(j2, "j2")
    return w * w * a * b / (a + b)


def order_frequency(order: float, speed: float) -> float:
    """Angular frequency (rad/s) of engine order ``order`` at crank speed ``speed``
    (rad/s). A four-stroke engine of z cylinders fires at order z/2.

    Parameters
    ----------
    order : float
        Engine order, events per crank revolution (> 0).
    speed : float
        Crank speed, rad/s (> 0; give rpm through ``units.rpm``).

    Returns
    -------
    float
        ``order * speed``, rad/s.

    Raises
    ------
    ValueError
        If an argument is not a positive finite number (the message names it).
    """
    return _checks.positive(order, "order") * _checks.positive(speed, "speed")


def acceleration_from_speed_fluctuation(peak_to_peak: float, order: float, speed: float) -> float:
    """Angular acceleration amplitude (rad/s²) of a sinusoidal speed fluctuation of
    ``peak_to_peak`` (rad/s) at engine order ``order`` and mean speed ``speed`` (rad/s):
    ``order * speed * peak_to_peak / 2``. Give rpm through ``units.rpm``.

    Parameters
    ----------
    peak_to_peak : float
        Peak-to-peak speed fluctuation, rad/s (> 0).
    order : float
        Engine order of the fluctuation (> 0).
    speed : float
        Mean crank speed, rad/s (> 0).

    Returns
    -------
    float
        Amplitude of the angular acceleration, rad/s².

    Raises
    ------
    ValueError
        If an argument is not a positive finite number (the message names it).
    """
    pp = _checks.positive(peak_to_peak, "peak_to_peak")
    return order_frequency(order, speed) * 0.5 * pp


def nominal_losses(model: Model) -> float:
    """Power (W) the drag elements dissipate when every DOF moves at its nominal speed.

    Parameters
    ----------
    model : gearcore.Model
        The model; only its ``drag`` elements count (viscous plus smoothed Coulomb
        force at the nominal relative speed of their arms).

    Returns
    -------
    float
        Dissipated power, W (0 without drag elements).
    """
    return _core.nominal_drag_power(model._core)


def mean_torque_for_balance(model: Model, dof: str) -> float:
    """Mean torque (N m) on ``dof`` that balances :func:`nominal_losses` at its nominal
    speed, so a torque-driven flywheel neither speeds up nor slows down on average.

    Parameters
    ----------
    model : gearcore.Model
        The model.
    dof : str
        Name of the driven DOF.

    Returns
    -------
    float
        ``nominal_losses(model) / nominal_speed(dof)``, N m.

    Raises
    ------
    ValueError
        If ``dof`` has no (zero) nominal speed, or is not a DOF of ``model``.
    """
    speed = model.nominal_speed(dof)
    if speed == 0.0:
        raise ValueError(f"mean_torque_for_balance: {dof!r} has no nominal speed")
    return nominal_losses(model) / speed
