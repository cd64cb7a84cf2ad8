"""A 200-step up-and-down frequency-response sweep of the backlash oscillator
(``x'' + 2ζx' + f(x) = F_m + F_a cos Ωt``, ζ = 0.05, F_m = 0.1, F_a = 0.02, unit
half-backlash): :func:`gearcore.frequency_response` against a plain scipy continuation
script doing the same thing (``solve_ivp`` DOP853, the contact switches as directional
terminal events with a restart at each, one forcing cycle per call, settled by the same
stroboscopic criterion), at equal accuracy.

Accuracy: the first-harmonic amplitude of the no-impact steps against the closed form
``F_a/|1 - Ω² + 2iζΩ|`` (contact throughout: the response is linear), and gearcore's
and scipy's amplitudes on every step against each other. Both settle to 1e-6 of the
range; the scipy tolerance is the loosest of a short ladder whose error is no larger
than gearcore's.

    .venv/bin/python -m pytest bench/bench_frequency_response.py -s

Not collected by the test suite (``testpaths = ["tests"]``).
"""

from __future__ import annotations

import os
import statistics

import numpy as np
from scipy.integrate import solve_ivp

import gearcore as gc
from timing import repeat_times, timed

REPEATS = int(os.environ.get("GEARCORE_BENCH_REPEATS", "3"))
ZETA, FM, FA = 0.05, 0.1, 0.02
VALUES = np.linspace(0.78, 0.95, 100)  # 100 up + 100 down = 200 steps, both jumps inside
TOL, MIN_CYCLES, MAX_CYCLES = 1e-6, 8, 400
OMEGA = "force.harmonics[0].omega"


def model():
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_clearance("gap", "x", stiffness=1.0, backlash=2.0)
    m.add_spring("damper", "x", stiffness=0.0, damping=2 * ZETA)
    m.add_load("force", "x", mean=FM, harmonics=[(VALUES[0], FA, 0.0)])
    m.set_initial("x", position=1.1)
    return m


def run_gearcore(rtol, method):
    r = gc.frequency_response(
        model(),
        parameter=OMEGA,
        values=VALUES,
        direction="both",
        rtol=rtol,
        method=method,
        settle={"tol": TOL, "min_cycles": MIN_CYCLES, "max_cycles": MAX_CYCLES},
    )
    return r.table["h1"].to_numpy(), r.table["status"].tolist(), r.table["regime"].to_numpy()


# -- the scipy script: what a user writes without gearcore ---------------------------------
def _cycle(state, W, rtol):
    T = 2 * np.pi / W
    side = 1 if state[0] > 1 else (-1 if state[0] < -1 else 0)

    def surface(level, direction):
        def g(t, y):
            return y[0] - level

        g.terminal, g.direction = True, direction
        return g

    watch = {1: [surface(1.0, -1)], -1: [surface(-1.0, 1)], 0: [surface(1.0, 1), surface(-1.0, -1)]}
    after = {(1, 0): 0, (-1, 0): 0, (0, 0): 1, (0, 1): -1}

    def rhs(t, y):
        x, v = y[0], y[1]
        force = (x - side) if side else 0.0
        return [
            v,
            -2 * ZETA * v - force + FM + FA * np.cos(W * t),
            x * np.cos(W * t),
            x * np.sin(W * t),
        ]

    t, y = 0.0, np.array([state[0], state[1], 0.0, 0.0])
    lo, hi = y[:2].copy(), y[:2].copy()
    while t < T:
        sol = solve_ivp(
            rhs, (t, T), y, method="DOP853", rtol=rtol, atol=rtol * 1e-3, events=watch[side]
        )
        t, y = sol.t[-1], sol.y[:, -1].copy()
        lo = np.minimum(lo, sol.y[:2].min(axis=1))
        hi = np.maximum(hi, sol.y[:2].max(axis=1))
        if sol.status == 1:
            which = next(i for i, e in enumerate(sol.t_events) if len(e))
            t, y = sol.t_events[which][0], sol.y_events[which][0].copy()
            side = after[(side, which)]
    return y[:2], 2.0 / T * abs(y[2] - 1j * y[3]), hi - lo


def run_scipy(rtol):
    state = np.array([1.1, 0.0])
    out = []
    for W in list(VALUES) + list(VALUES[::-1]):
        previous, diffs, strobes = state, [], [state]
        for k in range(MAX_CYCLES):
            state, h1, span = _cycle(previous, W, rtol)
            # gearcore's criterion for a 1T orbit: the strobe repeats within TOL of the
            # state's range over the cycle, the remaining transient extrapolated from
            # its contraction rate over the last three cycles.
            span = np.maximum(span, 1e-3 * np.abs(state))
            diffs.append(float(np.max(np.abs(state - previous) / span)))
            strobes.append(state)
            previous = state
            if k + 1 < max(MIN_CYCLES, 4):
                continue
            d0, d3 = diffs[-1], diffs[-4]
            rho = (d0 / d3) ** (1 / 3) if d3 > 0 else 0.0
            if d0 <= 0.1 * TOL:
                break
            drift = float(np.max(np.abs(strobes[-1] - strobes[-4]) / span))
            if d0 <= TOL and (d0 / (1 - rho) <= TOL if rho < 1 else drift < 2 * d0):
                break
        out.append(h1)
    return np.array(out)


def median_time(fn, repeats=REPEATS):
    """(median seconds, the seconds of each run, the last result)."""
    times, out = repeat_times(fn, repeats)
    return statistics.median(times), times, out


def test_frequency_response_sweep_against_scipy(record):
    steps = np.array(list(VALUES) + list(VALUES[::-1]))
    exact = FA / np.abs(1 - steps**2 + 2j * ZETA * steps)
    results = {}
    for method in ("bdf", "adams"):
        t, runs, (h, status, regime) = median_time(lambda: run_gearcore(1e-8, method))
        assert all(s == "settled" for s in status)
        results[method] = (t, runs, h)
    # The steps on the linear branch: no impact (contact throughout).
    no_impact = regime == "no_impact"
    assert 40 < no_impact.sum() < 160  # both branches visited: hysteresis

    def error(h):
        return float(np.max(np.abs(h - exact)[no_impact] / exact[no_impact]))

    target = max(error(r[2]) for r in results.values())  # the less accurate gearcore run
    # scipy: the loosest rtol of the ladder whose error is no larger (its run counts as
    # the first repeat).
    chosen = None
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10):
        first, h_sp = timed(lambda: run_scipy(rtol))
        if error(h_sp) <= target:
            chosen = rtol
            break
    assert chosen is not None, "scipy reached gearcore's accuracy at none of the tolerances"
    t_rest, runs_rest, _ = (
        median_time(lambda: run_scipy(chosen), REPEATS - 1) if REPEATS > 1 else (first, [], None)
    )
    runs_sp = [first] + runs_rest
    t_sp = statistics.median(runs_sp)
    # The same answer on every step, impacting ones included (both settled to 1e-6),
    # except within 0.004 of the two folds (0.7981, 0.9091: gearcore.dynamics.periodic), where
    # the transient crawls (critical slowing down, the ghost of the vanished orbit just
    # past it) and where a sweep jumps depends on how settling is judged; both must
    # still jump there.
    away = (np.abs(steps - 0.7981) > 0.004) & (np.abs(steps - 0.9091) > 0.004)
    for _, _, h in results.values():
        np.testing.assert_allclose(h_sp[away], h[away], rtol=2e-5)
    for h in [h_sp] + [r[2] for r in results.values()]:
        up, down = h[:100], h[100:]
        w_down = VALUES[::-1]
        assert np.all(up[VALUES < 0.905] < 0.1) and np.all(up[VALUES > 0.913] > 0.15)
        assert np.all(down[(w_down > 0.8021) & (w_down < 0.85)] > 0.2)
        assert np.all(down[w_down < 0.794] < 0.06)
    print(
        f"\n200-step up/down sweep of the backlash oscillator, median of {REPEATS} runs "
        f"({(~away).sum()} steps near the folds not compared):"
    )
    for method, (t, runs, h) in results.items():
        print(
            f"  gearcore.frequency_response {method} rtol 1e-8: {t:6.2f} s "
            f"{[round(r, 2) for r in runs]}  no-impact h1 error {error(h):.2g}"
        )
    print(
        f"  scipy solve_ivp DOP853 + events rtol {chosen:g}: {t_sp:6.2f} s "
        f"{[round(r, 2) for r in runs_sp]}  no-impact h1 error {error(h_sp):.2g}"
    )
    for method, (t, _, _) in results.items():
        print(f"  ratio scipy / gearcore {method}: {t_sp / t:.1f}x")
    for method, (t, runs, h) in results.items():
        record(
            "frequency-response: 200-step up/down sweep",
            f"gc.frequency_response {method}, rtol 1e-8",
            t,
            baseline=f"scipy continuation script (solve_ivp DOP853 + events), rtol {chosen:g}",
            baseline_value=t_sp,
            error=error(h),
            baseline_error=error(h_sp),
            runs=runs,
            baseline_runs=runs_sp,
            repeats=REPEATS,
            steps=len(steps),
        )


def test_a_family_of_sweeps_in_threads(record):
    """Four forcing amplitudes (F_a = 0.01 … 0.04), each a 60-step up sweep through the
    jump region: ``gc.frequency_responses(threads=2)`` against the four sweeps one after
    the other in the same run. Medians of REPEATS."""
    over = {"force.harmonics[0].amplitude": [0.01, 0.02, 0.03, 0.04]}
    values = np.linspace(0.8, 0.95, 60)
    settle = {"tol": TOL, "min_cycles": MIN_CYCLES, "max_cycles": MAX_CYCLES}

    def serial():
        return gc.frequency_responses(
            model(), over=over, threads=1, parameter=OMEGA, values=values, settle=settle
        )

    def threaded():
        return gc.frequency_responses(
            model(), over=over, threads=2, parameter=OMEGA, values=values, settle=settle
        )

    t1, _, a = median_time(serial)
    t2, _, b = median_time(threaded)
    for f in a:
        assert a[f].table["h1"].equals(b[f].table["h1"])  # the same rows, any thread count
    print(
        f"\nfamily of 4 sweeps x 60 steps: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s, "
        f"speed-up {t1 / t2:.2f}x"
    )
    record(
        "frequency-response: a family of 4 sweeps",
        "gc.frequency_responses, 2 threads",
        t2,
        baseline="gc.frequency_responses, 1 thread",
        baseline_value=t1,
        sweeps=4,
        steps=len(values),
        repeats=REPEATS,
    )
