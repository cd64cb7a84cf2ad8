"""NVH metrics from a simulated solution: gear rattle criteria and harmonic isolation.

Rattle criteria after the clutch pre-damper paper (*Design and Analysis of Clutch Pre
Damper to Reduce Neural Gear Rattle in Automotive Driveline*). A loose gear 4 (inertia
I4, radius R4) is driven through a backlash by gear 3 (radius R3) and held back by a drag
torque T_d4. It can leave the driving flank when the driving gear decelerates faster
than drag alone decelerates the loose gear, i.e. when

    beta(t) = I4 R3 / (T_d4 R4) * theta3''(t)

exceeds 1 in magnitude (the rattle threshold). ``beta_rms`` is its RMS over the window and
``L_beta = 20 log10(beta_rms * sqrt(2))`` dB: 0 dB is a sinusoidal beta of amplitude 1,
the threshold (the paper writes ``beta_rms / 0.707``; 0.707 is 1/sqrt(2)).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import _checks, _core

if TYPE_CHECKING:  # pragma: no cover
    from gearcore.results.solution import Solution

__all__ = ["RattleMetrics", "band_level", "harmonic_amplitude", "isolation", "rattle"]

#: Contact onsets slower than this (m/s on the line of action for arms in metres, rad/s
#: for unit arms) are grazing touches, not impacts. 1 mm/s carries ~1e-6 of the kinetic
#: energy of a 0.1 m/s rattle impact.
DEFAULT_IMPACT_SPEED = 1e-3


@dataclasses.dataclass(frozen=True)
class RattleMetrics:
    """Rattle criteria over a window; accelerations' RMS values are exact (see
    :meth:`gearcore.Solution.rms`).

    Attributes
    ----------
    beta_rms : float
        RMS of beta(t), dimensionless.
    l_beta : float
        ``20 log10(beta_rms sqrt 2)``, dB; above 0 dB rattle is expected.
    rattle_index : float
        RMS of the loose gear's acceleration over that of the reference, dimensionless
        (NaN when the reference does not move).
    impacts : int
        Contact onsets faster than ``impact_speed`` in the window.
    impacts_per_s : float
        ``impacts`` over the window length, 1/s.
    free_flight_fraction : float
        Share of the window with the mesh out of contact, 0 to 1.
    impact_energy_per_s : float
        Approach kinetic energy ``½ m_eff v²`` of the impacts counted, summed per second
        of window, W (:meth:`gearcore.Model.contact_effective_mass`; v the approach
        speed on the line of action). What a restitution ``e`` dissipates is
        ``(1 - e²)`` of it.
    impact_impulse_per_s : float
        Approach momentum ``m_eff v`` of the impacts counted, summed per second, N (N m
        with unit arms): the mean force of the impacts were they plastic; an elastic
        impact's impulse is twice it.
    drag_torque : float
        T_d4 used, N m.
    threshold_acceleration : float
        Driving-gear acceleration at beta = 1, rad/s².
    window : (float, float)
        ``(t_from, t_to)`` actually used, s.
    t : numpy.ndarray, shape (n,)
        Sample times of the window, s.
    beta : numpy.ndarray, shape (n,)
        beta at those samples, dimensionless.
    """

    beta_rms: float  #: RMS of beta(t), dimensionless
    l_beta: float  #: 20 log10(beta_rms sqrt 2), dB; > 0 dB: rattle expected
    rattle_index: float  #: RMS(loose-gear acc.) / RMS(reference acc.)
    impacts: int  #: contact onsets faster than impact_speed in the window
    impacts_per_s: float
    free_flight_fraction: float  #: share of the window with the mesh out of contact
    impact_energy_per_s: float  #: approach kinetic energy of the impacts per second, W
    impact_impulse_per_s: float  #: approach momentum of the impacts per second, N
    drag_torque: float  #: T_d4 used, N m
    threshold_acceleration: float  #: driving-gear acceleration at beta = 1, rad/s²
    window: tuple[float, float]  #: (t_from, t_to) actually used, s
    t: np.ndarray = dataclasses.field(repr=False)  #: sample times of the window, s
    beta: np.ndarray = dataclasses.field(repr=False)  #: beta at those samples

    def as_dict(self) -> dict[str, Any]:
        """The scalar metrics (for a table row).

        Returns
        -------
        dict of str to float or int
            Every attribute but ``t``, ``beta`` and ``window``, in the units above.
        """
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name not in ("t", "beta", "window")
        }


def rattle(
    sol: Solution,
    *,
    driving_gear: str,
    loose_gear: str,
    reference: str,
    mesh: str,
    drag_torque: float | None = None,
    window: Sequence[float] | None = None,
    impact_speed: float = DEFAULT_IMPACT_SPEED,
) -> RattleMetrics:
    """Rattle criteria of ``loose_gear`` driven by ``driving_gear`` through ``mesh``.

    Parameters
    ----------
    sol : Solution
        A simulation of the model (its snapshot :attr:`Solution.model` supplies I4, the
        radii R3, R4 — the mesh's arms — and the drag elements).
    driving_gear, loose_gear : str
        The two DOFs of the clearance element ``mesh``.
    reference : str
        The DOF whose acceleration normalizes the rattle index (the flywheel, or the
        gearbox input).
    mesh : str
        The clearance element between the two gears (its arms are R3 and R4, m).
    drag_torque : float, optional
        T_d4 in N m. ``None`` evaluates the drag elements acting on the loose gear at the
        nominal speeds.
    window : (t_from, t_to), optional
        In s; default the whole run. Skip the start-up transient.
    impact_speed : float, default ``DEFAULT_IMPACT_SPEED`` (1e-3)
        Minimum approach speed of a contact onset counted as an impact: m/s on the line
        of action for arms in metres, rad/s for unit arms.

    Returns
    -------
    RattleMetrics
        The criteria over the window.

    Raises
    ------
    ValueError
        If ``mesh`` is not a clearance, the gears are not its two DOFs, ``reference``
        is not a DOF, the drag torque is not positive (or no drag element acts on the
        loose gear and ``drag_torque`` is None), or ``impact_speed`` is negative.
    """
    model = sol.model
    if model.element_kind(mesh) != "clearance":
        raise ValueError(f"rattle: mesh {mesh!r} is a {model.element_kind(mesh)}, not a clearance")
    a, b = model.element_dofs(mesh)
    if {driving_gear, loose_gear} != {a, b}:
        raise ValueError(
            f"rattle: driving_gear {driving_gear!r} and loose_gear {loose_gear!r} must be the "
            f"two DOFs of mesh {mesh!r} ({a!r}, {b!r})"
        )
    model.dof_kind(reference)  # raises for an unknown DOF
    arm_a, arm_b = model.parameters(mesh)["arms"]
    r3, r4 = (arm_a, arm_b) if driving_gear == a else (arm_b, arm_a)
    i4 = model.inertia(loose_gear)
    if drag_torque is None:
        td = model.nominal_drag_torque(loose_gear)
    else:
        td = float(drag_torque)
    if not (math.isfinite(td) and td > 0):
        raise ValueError(f"rattle: drag_torque must be positive, got {td!r}")
    if not (impact_speed >= 0):
        raise ValueError(f"rattle: impact_speed must be non-negative, got {impact_speed!r}")

    s = sol.window(window)
    t = sol.t[s]
    t_from, t_to = float(t[0]), float(t[-1])
    gain = _core.rattle_gain(i4, r3, td, r4)
    acc_rms_driving = sol.rms(driving_gear, window=(t_from, t_to))
    beta_rms = gain * acc_rms_driving
    ref_rms = sol.rms(reference, window=(t_from, t_to))
    rattle_index = _core.rattle_index(sol.rms(loose_gear, window=(t_from, t_to)), ref_rms)

    c = sol.contact_summary(mesh, window=(t_from, t_to), impact_speed=impact_speed)
    m_eff = model.contact_effective_mass(mesh)
    l_beta = _core.rattle_level(beta_rms)
    return RattleMetrics(
        beta_rms=beta_rms,
        l_beta=l_beta,
        rattle_index=rattle_index,
        impacts=c.impacts,
        impacts_per_s=c.impacts / c.span,
        free_flight_fraction=float(c.free_time / c.span),
        impact_energy_per_s=0.5 * m_eff * c.approach_speed_square_sum / c.span,
        impact_impulse_per_s=m_eff * c.approach_speed_sum / c.span,
        drag_torque=td,
        threshold_acceleration=1.0 / gain,
        window=(t_from, t_to),
        t=t,
        beta=gain * sol.acceleration(driving_gear)[s],
    )


def band_level(
    sol: Solution,
    dof: str,
    *,
    band: Sequence[float],
    window: Sequence[float] | None = None,
    radius: float = 1.0,
    reference: float = 1e-6,
) -> float:
    """Band-limited acceleration level of ``dof``, dB: ``20 log10(a_band / reference)``
    with ``a_band`` the RMS of ``radius · q''`` in ``band``
    (:func:`gearcore.spectrum.band_rms` of the output samples). A radiated-noise proxy
    for rattle: with the gear's radius, its tangential acceleration over the band the
    ear and the housing care about.

    The output samples are exact values of the solution, not a filtered measurement:
    content above half the sample rate folds into the band. Use it to compare runs
    sampled alike, not as a sound pressure level.

    Parameters
    ----------
    sol : Solution
        A simulation with uniform output samples.
    dof : str
        The DOF whose acceleration is taken.
    band : (float, float)
        ``(f_lo, f_hi)``, Hz, within half the sample rate.
    window : (t_from, t_to), optional
        In s; default the whole run.
    radius : float
        Multiplies the acceleration (m, for a gear's tangential acceleration in m/s²;
        default 1).
    reference : float
        The level's reference in the unit of ``radius · q''`` (default 1e-6: dB re
        1 µm/s² with a radius in metres).

    Returns
    -------
    float
        The level, dB (``-inf`` for a signal without content in the band).

    Raises
    ------
    ValueError
        If ``dof`` is unknown, the samples are not uniform, ``band`` is outside
        ``[0, fs/2]``, or ``radius`` or ``reference`` is not positive.
    """
    from gearcore.analysis import spectrum

    radius = _checks.positive(radius, "radius")
    reference = _checks.positive(reference, "reference")
    s = sol.window(window)
    t = sol.t[s]
    steps = np.diff(t)
    if len(t) < 2 or not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
        raise ValueError("band_level needs uniform output samples in the window")
    a = radius * sol.acceleration(dof)[s]
    value = spectrum.band_rms(a, 1.0 / float(steps[0]), (float(band[0]), float(band[1])))
    return 20 * math.log10(value / reference) if value > 0 else -math.inf


def harmonic_amplitude(t: Any, x: Any, frequency: float) -> float:
    """Amplitude of the component of ``x`` at ``frequency`` (Hz), by a least-squares fit
    of ``a cos(wt) + b sin(wt) + c`` over the samples (no FFT leakage for a window that
    is not a whole number of periods).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s (n >= 4; need not be uniform).
    x : array_like, shape (n,)
        Samples, any unit.
    frequency : float
        Frequency of the component, Hz (> 0).

    Returns
    -------
    float
        The amplitude ``hypot(a, b)``, in the unit of ``x``.

    Raises
    ------
    ValueError
        If ``t`` and ``x`` are not 1-D of the same length >= 4, or ``frequency`` is not
        positive and finite.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.shape != x.shape or t.size < 4:
        raise ValueError("t and x must be 1-D arrays of the same length (>= 4)")
    if not (math.isfinite(frequency) and frequency > 0):
        raise ValueError(f"frequency must be positive (Hz), got {frequency!r}")
    w = 2 * math.pi * frequency
    tc = t - t.mean()  # conditioning
    basis = np.column_stack([np.cos(w * tc), np.sin(w * tc), np.ones_like(tc)])
    (ca, cb, _), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(math.hypot(ca, cb))


def isolation(
    sol: Solution,
    source: str,
    target: str,
    frequency: float,
    *,
    quantity: str = "acceleration",
    window: Sequence[float] | None = None,
) -> float:
    """Vibration isolation in % at ``frequency`` (Hz) from ``source`` to ``target``:
    ``100 (1 - A_target / A_source)`` with the harmonic amplitudes fitted by
    :func:`harmonic_amplitude` over ``window``. 100 % is perfect isolation, negative
    values amplification. NaN with a RuntimeWarning when the source has no such harmonic
    (amplitude below 1e-9 of its RMS).

    Parameters
    ----------
    sol : Solution
        A simulation.
    source, target : str
        DOFs on the excitation and the isolated side.
    frequency : float
        Frequency of the harmonic, Hz (> 0).
    quantity : {"position", "velocity", "acceleration"}, default "acceleration"
        Which signal of the two DOFs is compared.
    window : (t_from, t_to), optional
        In s; default the whole run.

    Returns
    -------
    float
        The isolation, % (NaN when the source has no such harmonic).

    Raises
    ------
    ValueError
        If ``quantity`` is unknown, a DOF is unknown, the window is invalid, or
        ``frequency`` is not positive.

    Warns
    -----
    RuntimeWarning
        When the source has no component at ``frequency``.
    """
    if quantity not in ("position", "velocity", "acceleration"):
        raise ValueError(f"quantity must be position, velocity or acceleration, got {quantity!r}")
    s = sol.window(window)
    t = sol.t[s]
    xs = getattr(sol, quantity)(source)[s]
    xt = getattr(sol, quantity)(target)[s]
    out, weak = _isolation_percent(
        harmonic_amplitude(t, xs, frequency), harmonic_amplitude(t, xt, frequency), xs
    )
    if weak.any():
        warnings.warn(
            f"isolation: {source!r} has no component at {frequency:g} Hz; result is NaN",
            RuntimeWarning,
            stacklevel=2,
        )
    return float(out)


def _isolation_percent(a_in: Any, a_out: Any, source: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``100 (1 - a_out / a_in)`` per harmonic, NaN where the source amplitude is below
    1e-9 of the source signal's RMS (no such component); also that mask. Shared by
    :func:`isolation` and :meth:`gearcore.Recording.isolation`."""
    a_in, a_out = np.asarray(a_in, dtype=float), np.asarray(a_out, dtype=float)
    scale = float(np.sqrt(np.mean((source - source.mean()) ** 2)))
    weak = ~(a_in > 1e-9 * max(scale, 1e-300))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(weak, np.nan, 100.0 * (1.0 - a_out / np.where(weak, 1.0, a_in)))
    return out, weak
