"""The idle-rattle map's grid (gearcore.studies.rattle_map) as one sweep in C++ threads,
against a plain Python loop over solve_ivp on the same equations.

* The grid: 20 idle-stage stiffnesses (0.1 .. 15.44 N m/deg) x 10 order-2 excitation
  levels (50 .. 300 rad/s²), 200 variants of presets.neutral_rattle at 1.5 s each, the
  map's criteria (rattle over the second half, the input's peak acceleration) reduced in
  C++; gc.sweep on 2 threads.
* solve_ivp: LSODA at the same rtol 1e-8 and the sweep's step cap, on
  gearcore.testing.neutral_rattle_rhs (the same driveline written out in scalar Python),
  L_beta from its output; GEARCORE_BENCH_MAP_IVP variants of the grid (default 4), its
  time per variant extrapolated to the grid.
* Three blocks; in each, both contenders run once, in turn (they share the machine's
  noise); medians over the blocks. The ratio is per variant.

    bash tools/dev.sh bench -k rattle_map -s
"""

from __future__ import annotations

import math
import os
import statistics

import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

import gearcore as gc
from gearcore.studies import rattle_map
from gearcore.testing import neutral_rattle_rhs  # shared with the tests
from timing import timed

IVP_VARIANTS = int(os.environ.get("GEARCORE_BENCH_MAP_IVP", "4"))
STIFFNESSES = np.geomspace(0.1, 15.44, 20)
ACCELERATIONS = np.linspace(50.0, 300.0, 10)
T_END, DT = rattle_map.T_END, rattle_map.DT
WINDOW = (0.5 * T_END, T_END)
RTOL = 1e-8


def _model(k_t: float, acceleration: float) -> gc.Model:
    return gc.presets.neutral_rattle(
        clutch_stiffness=float(k_t),
        dominant_order=rattle_map.DOMINANT_ORDER,
        acceleration=float(acceleration),
    )


def run_sweep(grid: pd.DataFrame) -> tuple[float, pd.DataFrame]:
    return timed(
        lambda: gc.sweep(
            _model,
            parameters=grid,
            t_end=T_END,
            dt=DT,
            rtol=RTOL,
            metrics={
                "rattle": gc.sweep.rattle(**rattle_map.MESH, window=WINDOW),
                "peak": gc.sweep.peak("input", window=WINDOW),
            },
            threads=2,
            progress=False,
        )
    )


def ivp_l_beta(k_t: float, acceleration: float, max_step: float) -> float:
    rhs, (w, _, w4) = neutral_rattle_rhs(
        clutch_stiffness=k_t, dominant_order=rattle_map.DOMINANT_ORDER, acceleration=acceleration
    )
    t = np.arange(0.0, T_END + 0.5 * DT, DT)
    ref = solve_ivp(
        rhs,
        (0.0, T_END),
        [0.0] * 6,
        method="LSODA",
        t_eval=t,
        rtol=RTOL,
        atol=RTOL * 1e-6,
        max_step=max_step,
    )
    assert ref.success, ref.message
    late = t >= WINDOW[0]
    acc = np.array([rhs(ti, yi)[4] for ti, yi in zip(t[late], ref.y[:, late].T)])
    gain = 1.0 / rattle_map.friction_floor()["threshold_acceleration"]
    return 20 * math.log10(gain * math.sqrt(np.mean(acc**2)) * math.sqrt(2))


def test_rattle_map_grid_against_a_solve_ivp_loop(record):
    grid = pd.DataFrame(
        [(k, a) for k in STIFFNESSES for a in ACCELERATIONS], columns=["k_t", "acceleration"]
    )
    cap = gc._core.default_max_step(_model(0.2, 150.0)._core)
    picks = grid.iloc[np.linspace(0, len(grid) - 1, IVP_VARIANTS).astype(int)]
    sweep_times, ivp_times = [], []
    for _ in range(3):
        t_sweep, table = run_sweep(grid)
        sweep_times.append(t_sweep / len(grid))
        t, ivp = timed(lambda: [ivp_l_beta(r.k_t, r.acceleration, cap) for r in picks.itertuples()])
        ivp_times.append(t / len(picks))
    assert (table.status == "ok").all()
    per_sweep, per_ivp = statistics.median(sweep_times), statistics.median(ivp_times)
    ours = table.loc[picks.index, "rattle.l_beta"].to_numpy()
    print(
        f"\nrattle map grid, {len(grid)} variants x {T_END:g} s: gc.sweep on 2 threads "
        f"{per_sweep * 1e3:.1f} ms per variant ({per_sweep * len(grid):.1f} s for the grid); "
        f"solve_ivp LSODA loop {per_ivp * 1e3:.0f} ms per variant: {per_ivp / per_sweep:.1f}x"
    )
    print("  L_beta dB on the solve_ivp subset, gearcore / solve_ivp (chaotic cells differ):")
    for (k, a), x, y in zip(picks[["k_t", "acceleration"]].to_numpy(), ours, ivp):
        print(f"    k_t {k:6.3g} N m/deg, {a:5.0f} rad/s²: {x:7.2f} / {y:7.2f}")
    assert per_ivp > per_sweep
    record(
        "rattle-map: grid 20 x 10",
        "gc.sweep, 2 threads",
        per_sweep,
        "s/variant",
        baseline=f"solve_ivp LSODA loop ({len(picks)} variants per block)",
        baseline_value=per_ivp,
        variants=len(grid),
        blocks=3,
        t_end=T_END,
        rtol=RTOL,
        l_beta={"gearcore": ours, "solve_ivp": ivp},
    )
