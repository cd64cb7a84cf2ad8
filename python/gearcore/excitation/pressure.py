"""Cylinder pressure over one four-stroke cycle: a measured trace, or a parametric model.

Crank angle ``theta`` (rad) runs from the cylinder's *firing* TDC: expansion over
``(0, pi)``, exhaust ``(pi, 2 pi)``, intake ``(2 pi, 3 pi)``, compression ``(3 pi, 4
pi)``; the trace is periodic in 720° (4 pi). Pressures are absolute, Pa (give bar as
``p_bar * gc.units.bar``).

Two sources, labelled by :attr:`PressureTrace.source`:

* ``PressureTrace(theta, pressure)``: samples of a measured (or otherwise given) trace,
  interpolated linearly and periodically;
* :func:`wiebe_cycle`: a documented *parametric* model, not a measurement: polytropic
  compression and expansion with a Wiebe heat release in the closed part, ideal gas
  exchange at constant pressures between BDC and BDC.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from gearcore import _checks
from gearcore.excitation.crank import SliderCrank
from gearcore.excitation.harmonics import CYCLE, cycle_angles

__all__ = ["PressureTrace", "wiebe_burned_fraction", "wiebe_cycle"]


@dataclasses.dataclass(frozen=True)
class PressureTrace:
    """Absolute cylinder pressure over one 720° cycle, from firing TDC.

    Parameters
    ----------
    theta : array_like, shape (n,)
        Crank angles from firing TDC, rad, strictly increasing and spanning less than
        one cycle (``theta[-1] - theta[0] < 4 pi``; the trace wraps around), n >= 4.
    pressure : array_like, shape (n,)
        Absolute pressure at those angles, Pa (finite, >= 0).
    source : str, default "measured"
        What the trace is (shown on plots and in reports): ``"measured"``, a file name,
        or the parametric model's description.

    Raises
    ------
    ValueError
        Naming the argument: shapes that differ or are not 1-D with 4 samples, angles not
        increasing or spanning a cycle or more, non-finite or negative pressures, an
        empty ``source``.
    """

    theta: np.ndarray
    pressure: np.ndarray
    source: str = "measured"

    def __post_init__(self) -> None:
        th = _array(self.theta, "theta")
        p = _array(self.pressure, "pressure")
        if th.shape != p.shape:
            raise ValueError(
                f"theta and pressure must have the same length, got {th.size} and {p.size}"
            )
        if np.any(np.diff(th) <= 0.0):
            i = int(np.flatnonzero(np.diff(th) <= 0.0)[0])
            raise ValueError(
                f"theta must increase, got {float(th[i])!r} then {float(th[i + 1])!r} rad "
                f"at samples {i}, {i + 1}"
            )
        if th[-1] - th[0] >= CYCLE:
            raise ValueError(
                f"theta must span less than one cycle (4 pi rad, the trace wraps), got "
                f"{float(th[0])!r} .. {float(th[-1])!r} rad"
            )
        if np.any(p < 0.0):
            i = int(np.flatnonzero(p < 0.0)[0])
            raise ValueError(
                f"pressure must be absolute (>= 0 Pa), got {float(p[i])!r} at sample {i}"
            )
        _checks.name(self.source, "source")
        th.setflags(write=False)
        p.setflags(write=False)
        object.__setattr__(self, "theta", th)
        object.__setattr__(self, "pressure", p)

    def at(self, theta: Any) -> np.ndarray:
        """Pressure at crank angles ``theta`` (linear interpolation, periodic in 4 pi).

        Parameters
        ----------
        theta : float or array_like
            Crank angles from firing TDC, rad (any value: wrapped into the cycle).

        Returns
        -------
        numpy.ndarray
            Absolute pressure, Pa, the shape of ``theta``.
        """
        th = np.asarray(theta, dtype=np.float64)
        if not np.all(np.isfinite(th)):
            raise ValueError(f"theta must be finite, got {_checks.brief(theta)}")
        return np.interp(th, self.theta, self.pressure, period=CYCLE)

    def indicated_work(self, crank: SliderCrank) -> float:
        """Net indicated work per cycle ``∮ p dV``, J, on the trace's samples.

        Parameters
        ----------
        crank : SliderCrank
            The cylinder's geometry (its ``compression_ratio`` is not needed: ``dV = A
            ds``).

        Returns
        -------
        float
            ``∮ p dV`` by the trapezoidal rule over the samples, closed around the cycle,
            J.
        """
        if not isinstance(crank, SliderCrank):
            raise ValueError(f"crank must be a SliderCrank, got {type(crank).__name__}")
        th = np.append(self.theta, self.theta[0] + CYCLE)
        p = np.append(self.pressure, self.pressure[0])
        v = crank.piston_area * crank.piston_position(th)
        return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(v)))

    def plot(self, crank: SliderCrank | None = None, *, ax=None):
        """The pressure over the 720° cycle, and with ``crank`` its log p - log V diagram
        beside (polytropes are straight lines there).

        Parameters
        ----------
        crank : SliderCrank, optional
            The cylinder, with a ``compression_ratio``, for the p-V diagram.
        ax : matplotlib.axes.Axes or sequence of two, optional
            Axes to draw on (two with ``crank``); default: a new figure.

        Returns
        -------
        matplotlib.figure.Figure
            The figure: pressure (bar) over crank angle (deg) [and over volume (cm³)].

        Raises
        ------
        ValueError
            If ``crank`` is not a SliderCrank with a compression ratio.
        """
        from gearcore.plotting import excitation

        if crank is not None and (
            not isinstance(crank, SliderCrank) or crank.compression_ratio is None
        ):
            raise ValueError(
                f"crank must be a SliderCrank with a compression_ratio, got {_checks.brief(crank)}"
            )
        return excitation.plot_pressure(self, crank, ax=ax)


def _array(value: Any, name: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must hold real numbers, got {_checks.brief(value)}") from None
    if arr.ndim != 1 or arr.size < 4:
        raise ValueError(f"{name} must be 1-D with at least 4 samples, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        i = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(f"{name} must be finite, got {float(arr[i])!r} at sample {i}")
    return arr


def wiebe_burned_fraction(
    theta: Any, start: float, duration: float, *, a: float = 5.0, m: float = 2.0
):
    """Wiebe mass fraction burned ``x_b = 1 - exp(-a ((theta - start) / duration)^(m+1))``.

    Wiebe (1970), *Brennverlauf und Kreisprozeß von Verbrennungsmotoren*; Heywood (1988),
    *Internal Combustion Engine Fundamentals*, eq. 9.23. ``a = 5`` burns 99.3 % within
    ``duration``; ``m = 2`` is the usual shape factor.

    Parameters
    ----------
    theta : float or array_like
        Crank angles, rad (the same origin as ``start``).
    start : float
        Start of combustion, rad.
    duration : float
        Combustion duration, rad (> 0).
    a : float, default 5
        Efficiency parameter (> 0).
    m : float, default 2
        Shape factor (> -1).

    Returns
    -------
    numpy.ndarray
        ``x_b`` in [0, 1), 0 before ``start``, the shape of ``theta``.

    Raises
    ------
    ValueError
        Naming the argument: a non-finite angle or start, a duration or ``a`` not
        positive, ``m`` not above -1.
    """
    start = _checks.real(start, "start")
    if not math.isfinite(start):
        raise ValueError(f"start must be finite, got {start!r}")
    dur = _checks.positive(duration, "duration")
    a = _checks.positive(a, "a")
    m = _checks.real(m, "m")
    if not (math.isfinite(m) and m > -1.0):
        raise ValueError(f"m must be finite and > -1, got {m!r}")
    try:
        th = np.asarray(theta, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"theta must be crank angles in rad, got {_checks.brief(theta)}") from None
    if not np.all(np.isfinite(th)):
        raise ValueError(f"theta must be finite, got {_checks.brief(theta)}")
    u = np.clip((th - start) / dur, 0.0, None)
    return -np.expm1(-a * u ** (m + 1.0))


def wiebe_cycle(
    crank: SliderCrank,
    *,
    heat_release: float,
    start_of_combustion: float,
    combustion_duration: float,
    intake_pressure: float = 1.0e5,
    exhaust_pressure: float = 1.1e5,
    polytropic_exponent: float = 1.35,
    wiebe_a: float = 5.0,
    wiebe_m: float = 2.0,
    samples: int = 1440,
) -> PressureTrace:
    """A *parametric* cylinder pressure: polytropes plus a Wiebe heat release.

    The model (a single-zone closed cycle with valve events at BDC, a textbook idealization,
    not a measurement): from BDC before firing TDC (inlet valve closing, ``theta = -pi``)
    to BDC after (exhaust valve opening, ``theta = pi``) the charge obeys the first law
    with a polytropic exponent ``n`` standing for the ratio of specific heats and the
    wall heat loss together (Heywood 1988, eq. 9.25 with ``gamma -> n``):

        dp/dtheta = -n p/V dV/dtheta + (n - 1)/V dQ/dtheta,   Q = heat_release * x_b,

    ``x_b`` the Wiebe function (:func:`wiebe_burned_fraction`). It is integrated exactly
    through its integrating factor, ``p V^n = p_ivc V_ivc^n + (n - 1) ∫ V^(n-1) dQ``
    (the quadrature on a 16-times finer grid); without heat release it is the polytrope
    ``p V^n = const``. At BDC after expansion the pressure drops to ``exhaust_pressure``
    for the exhaust stroke and to ``intake_pressure`` at the gas-exchange TDC for the
    intake stroke (ideal gas exchange). The net indicated work per cycle is then
    ``Q - V_bdc (p_evo - p_ivc) / (n - 1) + (p_intake - p_exhaust) V_d``.

    Parameters
    ----------
    crank : SliderCrank
        The cylinder; it must have a ``compression_ratio``.
    heat_release : float
        Heat released per cycle into the charge, J (>= 0; fuel mass times its lower
        heating value times the combustion efficiency; 0: motored).
    start_of_combustion : float
        Crank angle of the start of combustion from firing TDC, rad (negative: before
        TDC; give degrees as ``-8 * gc.units.deg``).
    combustion_duration : float
        Rad (> 0); the combustion must end before BDC (``start + duration < pi``).
    intake_pressure : float, default 1e5
        Absolute pressure of the intake stroke and at inlet valve closing, Pa (> 0).
    exhaust_pressure : float, default 1.1e5
        Absolute pressure of the exhaust stroke, Pa (> 0).
    polytropic_exponent : float, default 1.35
        ``n`` of compression and expansion (> 1).
    wiebe_a, wiebe_m : float, default 5, 2
        Wiebe efficiency and shape parameters.
    samples : int, default 1440
        Trace samples over the cycle (0.5° at 1440; >= 16), at :func:`cycle_angles`.

    Returns
    -------
    PressureTrace
        Labelled ``"parametric: ..."`` with the model's parameters.

    Raises
    ------
    ValueError
        Naming the argument: a crank without a compression ratio, a value out of range,
        a combustion that starts before inlet valve closing or ends after BDC.
    """
    if not isinstance(crank, SliderCrank):
        raise ValueError(f"crank must be a SliderCrank, got {type(crank).__name__}")
    if crank.compression_ratio is None:
        raise ValueError("crank must have a compression_ratio for the parametric pressure model")
    q_total = _checks.real(heat_release, "heat_release")
    if not (math.isfinite(q_total) and q_total >= 0.0):
        raise ValueError(f"heat_release must be finite and >= 0 J, got {heat_release!r}")
    soc = _checks.real(start_of_combustion, "start_of_combustion")
    dur = _checks.positive(combustion_duration, "combustion_duration")
    if not (math.isfinite(soc) and -math.pi < soc and soc + dur < math.pi):
        raise ValueError(
            "start_of_combustion and combustion_duration must keep the combustion between "
            f"inlet valve closing (-pi) and BDC (pi), got start {start_of_combustion!r} and "
            f"duration {combustion_duration!r} rad"
        )
    p_in = _checks.positive(intake_pressure, "intake_pressure")
    p_ex = _checks.positive(exhaust_pressure, "exhaust_pressure")
    n = _checks.real(polytropic_exponent, "polytropic_exponent")
    if not (math.isfinite(n) and n > 1.0):
        raise ValueError(f"polytropic_exponent must be finite and > 1, got {polytropic_exponent!r}")
    count = _samples(samples)
    a = _checks.positive(wiebe_a, "wiebe_a")
    m = _checks.real(wiebe_m, "wiebe_m")
    if not (math.isfinite(m) and m > -1.0):
        raise ValueError(f"wiebe_m must be finite and > -1, got {wiebe_m!r}")

    theta = cycle_angles(count)
    # The closed part on a fine grid from -pi to pi (through firing TDC at 0).
    fine = 16 * count // 2
    phi = np.linspace(-math.pi, math.pi, fine + 1)
    v = crank.volume(phi)
    q = q_total * wiebe_burned_fraction(phi, soc, dur, a=a, m=m)
    # ∫ V^(n-1) dQ, trapezoidal in Q (Q is smooth; V^(n-1) varies slowly).
    w = v ** (n - 1.0)
    integral = np.concatenate(([0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(q))))
    p_closed = (p_in * v[0] ** n + (n - 1.0) * integral) / v**n
    # The trace's angles, wrapped to (-pi, pi] for the closed part.
    wrapped = np.where(theta > 3.0 * math.pi, theta - CYCLE, theta)
    p = np.empty_like(theta)
    closed = wrapped <= math.pi
    p[closed] = np.interp(wrapped[closed], phi, p_closed)
    exhaust = (theta > math.pi) & (theta < 2.0 * math.pi)
    p[exhaust] = p_ex
    intake = (theta >= 2.0 * math.pi) & (theta <= 3.0 * math.pi)
    p[intake] = p_in
    label = (
        f"parametric: polytropic compression/expansion (n = {n:g}) with a Wiebe heat release "
        f"(Q = {q_total:g} J, start {math.degrees(soc):g}°, duration {math.degrees(dur):g}°, "
        f"a = {a:g}, m = {m:g}), ideal gas exchange ({p_in:g} / {p_ex:g} Pa); "
        "Heywood 1988 §9.2, Wiebe 1970"
    )
    return PressureTrace(theta, p, source=label)


def _samples(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 16:
        raise ValueError(f"samples must be an integer >= 16, got {_checks.brief(value)}")
    return int(value)
