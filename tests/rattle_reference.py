"""The rattle benchmark cases written out independently for scipy.integrate.solve_ivp.

Deviation coordinates y = [d_input, d_loose, v_input, v_loose], the ElastoBacklash law
with plain if/else for the flanks, a scalar-Python right-hand side (the baseline the
design compares against). Used by tests/test_clearance.py and bench/bench_rattle.py.
"""

import math

import gearcore as gc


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
        dl, rl = r1 * d2 - r2 * d4, r1 * v2 - r2 * v4
        f = 0.0
        if dl > half:
            fc, fd = k * (dl - half), c * rl
            f = max(0.0, fc + min(fc, fd))
        elif dl < -half:
            fc, fd = k * (dl + half), c * rl
            f = min(0.0, fc + max(fc, fd))
        w4 = w4n + v4
        drag = 1e-4 * w4 + 0.05 * math.tanh(w4 / 0.5)
        return [v2, v4, (clutch - r1 * f) / j2, (r2 * f - drag) / j4]

    return rhs, w4n
