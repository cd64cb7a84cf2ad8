"""The rattle benchmark cases written out independently for scipy.integrate.solve_ivp.

Deviation coordinates y = [d_input, d_loose, v_input, v_loose], the ElastoBacklash law
with plain if/else for the flanks, a scalar-Python right-hand side (the baseline the
design compares against). Used by tests/test_clearance.py and bench/bench_rattle.py.
"""

import math

import gearcore as gc


def elastobacklash(delta, rate, half, k, c):
    """Modelica's ElastoBacklash on a deflection with backlash 2*half, plain if/else."""
    if delta > half:
        fc, fd = k * (delta - half), c * rate
        return max(0.0, fc + min(fc, fd))
    if delta < -half:
        fc, fd = k * (delta + half), c * rate
        return min(0.0, fc + max(fc, fd))
    return 0.0


def r1_rhs():
    """R1: (rhs, nominal loose-gear speed in rad/s)."""
    return rattle_rhs("R1")


def rattle_rhs(case):
    """(rhs, nominal loose-gear speed in rad/s) of rattle_benchmark(case)."""
    w = gc.presets.RATTLE_SPEED
    amp = gc.presets.RATTLE_ACCEL / (2 * w) ** 2
    j2, j4 = 0.0047, 5e-4
    kc, cc = gc.presets.RATTLE_CLUTCH[case] * gc.units.nm_per_deg, 0.05
    k, c, half = 2e8, 200.0, 0.5 * 0.045 * 0.18 * gc.units.deg
    r1, r2 = gc.presets.R_INPUT, gc.presets.R_LOOSE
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


def neutral_rattle_rhs(clutch_stiffness=0.2, dominant_order=2, acceleration=150.0, idle_angle=9.0):
    """(rhs, nominal speeds) of presets.neutral_rattle with its defaults otherwise, written
    out from the paper's quantities: torque-driven flywheel, two-stage clutch (idle stage,
    main 15.44 N m/deg) with friction ±H/2 regularized by tanh over 1e-3 rad/s, the
    ElastoBacklash mesh and the drag. y = deviations [d1, d2, d4, v1, v2, v4]."""
    p = gc.presets
    w = p.PAPER_IDLE_SPEED
    j1, j2, j4 = p.PAPER_J1, p.PAPER_J2, 5e-4
    k0, k1 = clutch_stiffness * gc.units.nm_per_deg, p.PAPER_MAIN_STIFFNESS * gc.units.nm_per_deg
    travel, friction, v_reg = idle_angle * gc.units.deg, p.PAPER_HYSTERESIS / 2, 1e-3
    k, c = 2e8, 200.0
    r3, r4 = p.R_INPUT, p.R_LOOSE
    half = 0.5 * r4 * 0.18 * gc.units.deg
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
