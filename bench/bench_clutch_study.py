"""The clutch study's ten Table-I simulations and metrics: gearcore vs solve_ivp.

Both integrate the same equations (presets.neutral_rattle, order 1 dominant, loop-height
hysteresis, and its hand-written twin gearcore.testing.neutral_rattle_rhs) over
1 s and evaluate L_beta over 0.5-1 s. solve_ivp uses LSODA (the fastest scipy method on
the rattle benchmark) with gearcore's default step cap. LSODA runs at rtol 1e-6 and 1e-7,
gearcore at 1e-7, 1e-8, 1e-9; each is timed at the loosest tolerance whose L_beta values have converged
(mean change < 0.3 dB against its tightest run); one thread. Plotting and I/O are not
timed. Target: >= 10x.

    bash tools/dev.sh bench -k clutch_study -s
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import gearcore as gc
from gearcore import presets
from gearcore.results import metrics
from gearcore.testing import neutral_rattle_rhs
from timing import timed

ROOT = Path(__file__).resolve().parent.parent

T_END, WINDOW, DT = 1.0, (0.5, 1.0), 1e-4
ACCELERATION = 300.0


def scipy_l_beta(k_t: float, rtol: float, max_step: float) -> float:
    rhs, _ = neutral_rattle_rhs(k_t, 1, ACCELERATION)
    t = np.arange(0.0, T_END + DT / 2, DT)
    ref = solve_ivp(
        rhs,
        (0.0, T_END),
        [0.0] * 6,
        method="LSODA",
        t_eval=t,
        rtol=rtol,
        atol=rtol * 1e-6,
        max_step=max_step,
    )
    assert ref.success, ref.message
    late = t >= WINDOW[0]
    acc = np.array([rhs(ti, yi)[4] for ti, yi in zip(t[late], ref.y[:, late].T)])
    td = 1e-4 * (presets.PAPER_IDLE_SPEED * 2 / 3) + 0.05 * math.tanh(
        presets.PAPER_IDLE_SPEED * 2 / 3 / 0.5
    )
    gain = 5e-4 * presets.R_INPUT / (td * presets.R_LOOSE)
    return 20 * math.log10(gain * math.sqrt(np.mean(acc**2)) * math.sqrt(2))


def gearcore_l_beta(k_t: float, rtol: float) -> float:
    model = presets.neutral_rattle(clutch_stiffness=k_t, acceleration=ACCELERATION)
    sol = gc.simulate(model, t_end=T_END, dt=DT, rtol=rtol)
    return metrics.rattle(
        sol,
        driving_gear="input",
        loose_gear="loose",
        reference="flywheel",
        mesh="mesh",
        window=WINDOW,
    ).l_beta


def timed_sweep(fn, rtol):
    t, values = timed(lambda: [fn(k, rtol) for k in presets.PAPER_TABLE_I])
    return t, np.array(values)


def test_clutch_study_against_solve_ivp(record):
    """Each tool at the loosest tolerance whose ten L_beta values agree with its own
    tightest run within 0.3 dB on average (chaotic runs: statistics, not trajectories)."""
    gearcore_l_beta(0.2, 1e-7)  # warm-up: imports (pandas for the event table)
    model = presets.neutral_rattle(acceleration=ACCELERATION)
    max_step = gc._core.default_max_step(model._core)
    gc_runs = {r: timed_sweep(gearcore_l_beta, r) for r in (1e-7, 1e-8, 1e-9)}
    sp_runs = {r: timed_sweep(lambda k, rt: scipy_l_beta(k, rt, max_step), r) for r in (1e-6, 1e-7)}

    def converged(runs):
        tight = runs[min(runs)][1]
        for r in sorted(runs, reverse=True):
            if np.mean(np.abs(runs[r][1] - tight)) < 0.3:
                return r
        return min(runs)

    print(
        "\ntool, rtol, time for the ten runs s, L_beta dB per k_t "
        + " ".join(f"{k:g}" for k in presets.PAPER_TABLE_I)
    )
    for name, runs in (("gearcore", gc_runs), ("solve_ivp LSODA", sp_runs)):
        for r, (t, lb) in sorted(runs.items(), reverse=True):
            print(f"  {name:16s} {r:.0e}  {t:6.2f}  " + " ".join(f"{v:6.2f}" for v in lb))
    r_gc, r_sp = converged(gc_runs), converged(sp_runs)
    t_gc, t_sp = gc_runs[r_gc][0], sp_runs[r_sp][0]
    print(
        f"  converged: gearcore at {r_gc:.0e} {t_gc:.2f} s, LSODA at {r_sp:.0e} {t_sp:.2f} s: "
        f"{t_sp / t_gc:.1f}x; at the same rtol 1e-7: {sp_runs[1e-7][0] / gc_runs[1e-7][0]:.1f}x"
    )
    info = dict(runs=len(presets.PAPER_TABLE_I), t_end=T_END, window=WINDOW, dt=DT, threads=1)
    record(
        "clutch-study: Table I, converged L_beta",
        f"gearcore simulate + rattle metrics, rtol {r_gc:.0e}",
        t_gc,
        baseline=f"solve_ivp LSODA, rtol {r_sp:.0e}",
        baseline_value=t_sp,
        rtol=r_gc,
        baseline_rtol=r_sp,
        l_beta={"gearcore": gc_runs[r_gc][1], "LSODA": sp_runs[r_sp][1]},
        **info,
    )
    record(
        "clutch-study: Table I, rtol 1e-7",
        "gearcore simulate + rattle metrics, rtol 1e-07",
        gc_runs[1e-7][0],
        baseline="solve_ivp LSODA, rtol 1e-07",
        baseline_value=sp_runs[1e-7][0],
        rtol=1e-7,
        **info,
    )
