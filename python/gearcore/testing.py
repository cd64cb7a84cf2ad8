"""References shared by the tests and the benchmarks: the rattle cases written out
independently of the C++ core, for ``scipy.integrate.solve_ivp`` (and numba).

Deviation coordinates y = [d_input, d_loose, v_input, v_loose] (the neutral-rattle
driveline adds the flywheel), the ElastoBacklash law with plain if/else for the flanks, a
scalar-Python right-hand side: the baseline the design compares against. Nothing here
calls the core: the presets and units give the parameters only.
"""

import math
from typing import Callable

from gearcore import presets, units

Rhs = Callable[[float, list], list]


def elastobacklash(delta: float, rate: float, half: float, k: float, c: float) -> float:
    """Modelica's ElastoBacklash on a deflection with backlash 2*half, plain if/else.

    Parameters
    ----------
    delta, rate : float
        The deflection (m) and its rate (m/s).
    half : float
        Half the backlash, m.
    k, c : float
        Contact stiffness (N/m) and damping (N s/m).

    Returns
    -------
    float
        The contact force, N: zero in the gap, never pulling.
    """
    if delta > half:
        fc, fd = k * (delta - half), c * rate
        return max(0.0, fc + min(fc, fd))
    if delta < -half:
        fc, fd = k * (delta + half), c * rate
        return min(0.0, fc + max(fc, fd))
    return 0.0


def r1_rhs() -> tuple[Rhs, float]:
    """The benchmark case R1 (:func:`rattle_rhs` of ``"R1"``).

    Returns
    -------
    rhs : callable
        ``rhs(t, y) -> dy/dt``.
    speed : float
        The loose gear's nominal speed, rad/s.
    """
    return rattle_rhs("R1")


def rattle_rhs(case: str) -> tuple[Rhs, float]:
    """The right-hand side of :func:`gearcore.presets.rattle_benchmark` ``(case)``.

    Parameters
    ----------
    case : {"R1", "R2"}
        The benchmark case.

    Returns
    -------
    rhs : callable
        ``rhs(t, y) -> dy/dt`` in deviation coordinates.
    speed : float
        The loose gear's nominal speed, rad/s.
    """
    w = presets.RATTLE_SPEED
    amp = presets.RATTLE_ACCEL / (2 * w) ** 2
    j2, j4 = 0.0047, 5e-4
    kc, cc = presets.RATTLE_CLUTCH[case] * units.nm_per_deg, 0.05
    k, c, half = 2e8, 200.0, 0.5 * 0.045 * 0.18 * units.deg
    r1, r2 = presets.R_INPUT, presets.R_LOOSE
    w4n = w * r1 / r2

    def rhs(t, y):
        d2, d4, v2, v4 = y
        hf = amp * math.cos(2 * w * t + math.pi / 2)
        hv = -amp * 2 * w * math.sin(2 * w * t + math.pi / 2)
        clutch = kc * (hf - d2) + cc * (hv - v2)
        f = elastobacklash(r1 * d2 - r2 * d4, r1 * v2 - r2 * v4, half, k, c)
        w4 = w4n + v4
        drag = 1e-4 * w4 + 0.05 * math.tanh(w4 / 0.5)
        return [v2, v4, (clutch - r1 * f) / j2, (r2 * f - drag) / j4]

    return rhs, w4n


def neutral_rattle_rhs(
    clutch_stiffness: float = 0.2,
    dominant_order: int = 2,
    acceleration: float = 150.0,
    idle_angle: float = 9.0,
) -> tuple[Rhs, tuple[float, float, float]]:
    """:func:`gearcore.presets.neutral_rattle` (its defaults otherwise) written out from
    the paper's quantities: torque-driven flywheel, two-stage clutch (idle stage, main
    15.44 N m/deg) with friction ±H/2 regularized by tanh over 1e-3 rad/s, the
    ElastoBacklash mesh and the drag.

    Parameters
    ----------
    clutch_stiffness : float
        Idle-stage stiffness, N m/deg.
    dominant_order : {1, 2}
        The engine order of the larger harmonic (the other is 0.3 of it).
    acceleration : float
        Flywheel angular acceleration amplitude of the dominant order, rad/s².
    idle_angle : float
        The idle stage's travel, deg.

    Returns
    -------
    rhs : callable
        ``rhs(t, y) -> dy/dt``, y = deviations [d1, d2, d4, v1, v2, v4].
    speeds : tuple of float
        Nominal speeds of flywheel, input and loose gear, rad/s.
    """
    p = presets
    w = p.PAPER_IDLE_SPEED
    j1, j2, j4 = p.PAPER_J1, p.PAPER_J2, 5e-4
    k0, k1 = clutch_stiffness * units.nm_per_deg, p.PAPER_MAIN_STIFFNESS * units.nm_per_deg
    travel, friction, v_reg = idle_angle * units.deg, p.PAPER_HYSTERESIS / 2, 1e-3
    k, c = 2e8, 200.0
    r3, r4 = p.R_INPUT, p.R_LOOSE
    half = 0.5 * r4 * 0.18 * units.deg
    w4n = w * r3 / r4
    drag_nominal = 1e-4 * w4n + 0.05 * math.tanh(w4n / 0.5)
    mean = drag_nominal * w4n / w  # the power balance at the nominal speeds
    amp = {dominant_order: (j1 + j2) * acceleration}
    amp[3 - dominant_order] = 0.3 * amp[dominant_order]

    def rhs(t, y):
        d1, d2, d4, v1, v2, v4 = y
        engine = mean + amp[1] * math.cos(w * t) + amp[2] * math.cos(2 * w * t)
        twist, rate = d1 - d2, v1 - v2
        a = abs(twist)
        spring = math.copysign(k0 * min(a, travel) + k1 * max(a - travel, 0.0), twist)
        clutch = spring + friction * math.tanh(rate / v_reg)
        f = elastobacklash(r3 * d2 - r4 * d4, r3 * v2 - r4 * v4, half, k, c)
        w4 = w4n + v4
        drag = 1e-4 * w4 + 0.05 * math.tanh(w4 / 0.5)
        return [v1, v2, v4, (engine - clutch) / j1, (clutch - r3 * f) / j2, (r4 * f - drag) / j4]

    return rhs, (w, w, w4n)
