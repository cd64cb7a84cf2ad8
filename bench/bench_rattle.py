"""The rattle benchmark cases against the performance floor and against scipy.

* floor: a bare, hand-written CVODE program for R1/R2 (bench/floor/rattle_floor.cpp, same
  equations, law, events, options and dense output), built into build/dev. Target: the
  engine within 1.2x of it.
* work-precision on R1: error = max |loose-gear speed - reference| over [0, 1] s against
  a run at rtol 1e-12; gearcore at several rtol; scipy.integrate.solve_ivp (LSODA, BDF,
  Radau, RK45, DOP853; plain scalar-Python right-hand side, the same max_step) at
  several rtol. Target: >= 10x faster than the best scipy method at equal error.
  Trajectory comparisons run gearcore with exact_rms=False: scipy computes no RMS
  quadrature either (with the adaptive cap it is in the floor test's last columns).

    bash tools/dev.sh bench -k rattle -s
"""

from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearcore as gc
from gearcore.testing import r1_rhs, rattle_rhs  # shared with the tests
from timing import median_time, timed

ROOT = Path(__file__).resolve().parent.parent

FLOOR = ROOT / "build" / "dev" / "gearcore_rattle_floor"
REPEATS = int(os.environ.get("GEARCORE_BENCH_REPEATS", "7"))


def run_floor(case, rtol, max_step, repeats=REPEATS, trajectory=None):
    # No silent skip: the floor is built by the test command into build/dev.
    assert FLOOR.exists(), f"{FLOOR} missing: run 'bash tools/dev.sh test' (or bench) first"
    args = [str(FLOOR), case, repr(rtol), "1.0", "1e-4", repr(max_step), str(repeats)]
    if trajectory:
        args.append(str(trajectory))
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout.split()
    return float(out[0]), int(out[1]), int(out[2]), float(out[3])


@pytest.mark.parametrize("case", ["R1", "R2"])
def test_engine_against_the_bare_cvode_floor(case, tmp_path, record):
    """Like for like: the floor computes no RMS quadrature and has a fixed step cap, so
    gearcore runs with exact_rms=False and the same fixed max_step here. The last two
    columns: gearcore's defaults (exact_rms on, adaptive cap) relative to that."""
    model = gc.presets.rattle_benchmark(case)
    max_step = gc._core.default_max_step(model._core)
    rows = []
    for rtol in (1e-8, 1e-10):
        # Interleave to share the machine's noise.
        t_gc, sol = median_time(
            lambda: gc.simulate(
                model, t_end=1.0, dt=1e-4, rtol=rtol, exact_rms=False, max_step=max_step
            ),
            REPEATS,
        )
        t_default, default = median_time(
            lambda: gc.simulate(model, t_end=1.0, dt=1e-4, rtol=rtol), REPEATS
        )
        traj = tmp_path / "floor.bin"
        t_floor, steps, events, _ = run_floor(case, rtol, max_step, trajectory=traj)
        floor_speed = np.fromfile(traj)
        if case == "R1":  # not chaotic: the two programs must agree pointwise
            assert np.max(np.abs(floor_speed - sol.velocity("loose"))) < 1e-3
        assert abs(sol.stats["steps"] - steps) < 0.05 * steps
        for label, t, run in (("like for like", t_gc, sol), ("defaults", t_default, default)):
            record(
                f"floor: {case} {label} rtol {rtol:.0e}",
                "gearcore simulate",
                t,
                baseline="bare CVODE floor",
                baseline_value=t_floor,
                rtol=rtol,
                t_end=1.0,
                dt=1e-4,
                repeats=REPEATS,
                steps=run.stats["steps"],
                floor_steps=steps,
                floor_events=events,
            )
        rows.append(
            (
                rtol,
                t_gc,
                t_floor,
                t_gc / t_floor,
                sol.stats["steps"],
                steps,
                t_default / t_floor,
                default.stats["steps"],
            )
        )
    print(
        f"\n{case}: rtol, gearcore s, floor s, ratio, steps gearcore, steps floor | "
        "defaults (exact RMS, adaptive cap): time / floor, steps"
    )
    for r in rows:
        print("  {:.0e}  {:.4f}  {:.4f}  {:.3f}  {}  {} | {:.3f}  {}".format(*r))


def test_work_precision_r1_against_solve_ivp(tmp_path, record):
    model = gc.presets.rattle_benchmark("R1")
    max_step = gc._core.default_max_step(model._core)
    ref = gc.simulate(model, t_end=1.0, dt=1e-4, rtol=1e-12).velocity("loose")
    t_eval = np.linspace(0.0, 1.0, 10001)

    def err(speed):
        return float(np.max(np.abs(speed - ref)))

    curves = {"gearcore": [], "floor": []}
    gc_rtols = []
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10):
        t, sol = median_time(
            lambda: gc.simulate(model, t_end=1.0, dt=1e-4, rtol=rtol, exact_rms=False), 5
        )
        curves["gearcore"].append((err(sol.velocity("loose")), t))
        gc_rtols.append(rtol)
        traj = tmp_path / "floor.bin"
        tf, *_ = run_floor("R1", rtol, max_step, 5, traj)
        curves["floor"].append((err(np.fromfile(traj)), tf))

    rhs, w4n = r1_rhs()
    scipy_rtols = {
        "RK45": (1e-6, 1e-8, 1e-10),
        "DOP853": (1e-7, 1e-9, 1e-11),
        "LSODA": (1e-7, 1e-9, 1e-11),
        "BDF": (1e-6, 1e-8),
        "Radau": (1e-6, 1e-8),
    }
    for method, rtols in scipy_rtols.items():
        curves[method] = []
        for rtol in rtols:
            elapsed, s = timed(
                lambda: solve_ivp(
                    rhs,
                    (0, 1),
                    [0, 0, 0, 0],
                    method=method,
                    rtol=rtol,
                    atol=rtol * 1e-6,
                    max_step=max_step,
                    t_eval=t_eval,
                )
            )
            if s.success:
                curves[method].append((err(s.y[3] + w4n), elapsed))

    def time_at(curve, target):
        """Time at error `target`, log-log interpolation along the curve."""
        pts = sorted(curve)  # by error
        errs = np.log([p[0] for p in pts])
        times = np.log([p[1] for p in pts])
        if not (errs[0] <= math.log(target) <= errs[-1]):
            return None
        return float(np.exp(np.interp(math.log(target), errs, times)))

    print("\nwork-precision R1 (error rad/s, seconds):")
    for name, curve in curves.items():
        print(f"  {name:9s} " + "  ".join(f"({e:.1e}, {t:.3f})" for e, t in curve))
    print("  at equal error: gearcore time, best scipy time, speed-up")
    found_at = []
    for (e_gc, t_gc), rtol in zip(curves["gearcore"], gc_rtols):
        scipy_times = [
            (time_at(c, e_gc), n) for n, c in curves.items() if n not in ("gearcore", "floor")
        ]
        scipy_times = [(t, n) for t, n in scipy_times if t is not None]
        if scipy_times:
            best, method = min(scipy_times)
            print(f"  err {e_gc:.1e}: {t_gc:.3f} s vs {best:.3f} s -> {best / t_gc:.1f}x")
            found_at.append((e_gc, t_gc, rtol, best, method))
    assert all(e < 1.0 for e, _ in curves["gearcore"])
    for e_gc, t_gc, rtol, best, method in found_at:
        record(
            f"work-precision: R1 rtol {rtol:.0e}",
            "gearcore simulate (exact_rms=False)",
            t_gc,
            baseline=f"best solve_ivp at equal error ({method}, interpolated)",
            baseline_value=best,
            error=e_gc,
            error_unit="rad/s",
            rtol=rtol,
            repeats=5,
            curves={n: [list(p) for p in c] for n, c in curves.items()},
        )


def test_r2_wall_time_per_simulated_second(record):
    """R2 at rtol 1e-8, where its statistics have converged (tests/model/test_clearance.py):
    gearcore vs the floor vs LSODA (the best scipy method on R1), impact rates compared."""
    model = gc.presets.rattle_benchmark("R2")
    max_step = gc._core.default_max_step(model._core)
    t_gc, sol = median_time(
        lambda: gc.simulate(model, t_end=1.0, dt=1e-4, rtol=1e-8, exact_rms=False), 5
    )
    t_floor, *_ = run_floor("R2", 1e-8, max_step, 5)
    rhs, _ = rattle_rhs("R2")
    t_lsoda, s = timed(
        lambda: solve_ivp(
            rhs,
            (0, 1),
            [0, 0, 0, 0],
            method="LSODA",
            rtol=1e-8,
            atol=1e-14,
            max_step=max_step,
            t_eval=sol.t,
        )
    )
    assert s.success
    gap = 0.5 * 0.045 * 0.18 * gc.units.deg
    free = lambda d2, d4: np.abs(gc.presets.R_INPUT * d2 - gc.presets.R_LOOSE * d4) < gap
    frac_gc = np.mean(sol.contact("mesh")[sol.t >= 0.2] == 0)
    frac_scipy = np.mean(free(s.y[0], s.y[1])[sol.t >= 0.2])
    print(
        f"\nR2 per simulated second at rtol 1e-8: gearcore {t_gc:.3f} s, floor {t_floor:.3f} s, "
        f"LSODA {t_lsoda:.3f} s; gearcore/floor {t_gc / t_floor:.2f}, LSODA/gearcore "
        f"{t_lsoda / t_gc:.1f}; fraction of time in free flight gearcore {frac_gc:.3f}, "
        f"LSODA {frac_scipy:.3f}"
    )
    assert abs(frac_gc - frac_scipy) < 0.1  # chaotic: statistics, not trajectories
    info = dict(rtol=1e-8, t_end=1.0, dt=1e-4, free_flight_gearcore=frac_gc)
    record(
        "r2-wall: R2 per simulated second, rtol 1e-8",
        "gearcore simulate (exact_rms=False)",
        t_gc,
        baseline="bare CVODE floor",
        baseline_value=t_floor,
        repeats=5,
        **info,
    )
    record(
        "r2-wall: R2 per simulated second, rtol 1e-8",
        "gearcore simulate (exact_rms=False)",
        t_gc,
        baseline="solve_ivp LSODA (one run)",
        baseline_value=t_lsoda,
        free_flight_lsoda=frac_scipy,
        **info,
    )
