"""Ensemble throughput (issue 23): 200 R2 replicates (gc.presets.rattle_benchmark("R2"),
0.5 s each, initial velocity deviations of 1e-3 rad/s, rattle + RMS metrics) as one
gc.ensemble against the same 200 perturbed models simulated one by one in a Python loop
(gc.simulate + the same metrics from the Solution), and the ensemble's thread scaling
(1 vs 2 threads). Five interleaved blocks; medians of the per-replicate times, and the
ratios against the loop measured in the same block. Correctness: the ensemble's values
equal the loop's bit for bit.

    bash tools/dev.sh bench -k ensemble -s
"""

from __future__ import annotations

import os
import statistics

import numpy as np

import gearcore as gc
from timing import timed

REPLICATES = int(os.environ.get("GEARCORE_BENCH_REPLICATES", "200"))
BLOCKS = 5
T_END, DT = 0.5, 1e-4
WINDOW = (0.2, 0.5)
SEED = 2026


def test_ensemble_against_a_loop_of_simulate_calls_and_its_thread_scaling(record):
    model = gc.presets.rattle_benchmark("R2")
    perturb = gc.perturb.initial(velocity=1e-3)
    per_block = REPLICATES // BLOCKS
    kw = dict(
        perturb=perturb,
        t_end=T_END,
        dt=DT,
        metrics=[gc.sweep.rms("loose", window=WINDOW)],
        progress=False,
    )
    times: dict[str, list[float]] = {"loop": [], "ensemble 1 thread": [], "ensemble 2 threads": []}
    for block in range(BLOCKS):
        seed = SEED + block

        def simulate_loop():
            loop = []
            for r in range(per_block):
                rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(r, 0)))
                m = gc.Model.from_specs(perturb.apply(model.specs, rng))
                loop.append(gc.simulate(m, t_end=T_END, dt=DT).rms("loose", window=WINDOW))
            return loop

        t, loop = timed(simulate_loop)
        times["loop"].append(t / per_block)
        for threads, key in ((1, "ensemble 1 thread"), (2, "ensemble 2 threads")):
            t, e = timed(lambda: gc.ensemble(model, per_block, seed=seed, threads=threads, **kw))
            times[key].append(t / per_block)
            np.testing.assert_array_equal(e.samples("loose.rms"), np.array(loop))
    loop_median = statistics.median(times["loop"])
    print(f"\n{REPLICATES} R2 replicates x {T_END} s, {BLOCKS} blocks (medians per replicate)")
    for key, values in times.items():
        med = statistics.median(values)
        ratios = [lp / v for lp, v in zip(times["loop"], values)]
        print(
            f"  {key:20s} {med * 1e3:8.2f} ms/replicate  "
            f"loop/this {statistics.median(ratios):5.2f}x (blocks {min(ratios):.2f}-{max(ratios):.2f})"
        )
    scaling = [a / b for a, b in zip(times["ensemble 1 thread"], times["ensemble 2 threads"])]
    print(f"  thread scaling 2 vs 1: {statistics.median(scaling):.2f}x")
    assert loop_median > 0
    info = dict(replicates=REPLICATES, blocks=BLOCKS, t_end=T_END, dt=DT, model="R2")
    for key in ("ensemble 2 threads", "ensemble 1 thread"):
        ratios = [lp / v for lp, v in zip(times["loop"], times[key])]
        record(
            "ensemble: R2 replicates vs a simulate loop",
            f"gc.{key}",
            statistics.median(times[key]),
            "s/replicate",
            baseline="gc.simulate loop",
            baseline_value=loop_median,
            block_ratio_median=statistics.median(ratios),
            block_ratios=ratios,
            bit_identical=True,
            **info,
        )
    record(
        "ensemble: R2 thread scaling",
        "gc.ensemble 2 threads",
        statistics.median(times["ensemble 2 threads"]),
        "s/replicate",
        baseline="gc.ensemble 1 thread",
        baseline_value=statistics.median(times["ensemble 1 thread"]),
        block_ratio_median=statistics.median(scaling),
        **info,
    )
