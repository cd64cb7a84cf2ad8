"""Sweep throughput: variants of R2 on 1 and 2 threads against the bare CVODE floor in
two independent processes and against a plain Python loop over solve_ivp; per-variant
overhead of a tiny model.

* R2 (gc.presets.rattle_benchmark("R2")) at 0.5 s each, mesh damping varied 180..220
  N s/m, rattle + RMS + impact metrics per variant; GEARCORE_BENCH_VARIANTS variants
  (default 1000). Target (DESIGN.md §5, issue 8): >= 1.8x throughput on 2 threads vs 1,
  judged against what two independent processes of the floor get on this machine.
* The floor: build/dev/gearcore_rattle_floor (no RMS quadrature, fixed step cap), one
  process alone and two at once; the sweep also runs like for like (exact_rms=False, the
  same fixed cap) on a fifth of the variants.
* solve_ivp: LSODA at rtol 1e-8 (converged statistics, bench_rattle.py), one R2 run per
  block, its time per variant extrapolated to the sweep. Target: >= 18x on 2 threads.
  The sweep also runs with method="adams" on a fifth of the variants (what LSODA itself
  picks on this non-stiff problem; on 80 variants its means of L_beta, impacts,
  free-flight fraction, RMS and kurtosis agree with BDF's within their standard errors).
* Tiny model (1 mass, 10 output intervals): time per variant in a sweep vs per
  gc.simulate call in a loop.

    GEARCORE_BENCH_VARIANTS=200 bash tools/dev.sh bench -k sweep -s
"""

from __future__ import annotations

import os
import statistics
import subprocess
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import gearcore as gc
from gearcore.testing import rattle_rhs  # shared with the tests
from timing import timed

ROOT = Path(__file__).resolve().parent.parent

FLOOR = ROOT / "build" / "dev" / "gearcore_rattle_floor"
VARIANTS = int(os.environ.get("GEARCORE_BENCH_VARIANTS", "1000"))
T_END, DT = 0.5, 1e-4
WINDOW = (0.2, 0.5)
RATTLE = dict(driving_gear="input", loose_gear="loose", reference="flywheel", mesh="mesh")


def metrics():
    return [
        gc.sweep.rattle(window=WINDOW, **RATTLE),
        gc.sweep.rms("loose", window=WINDOW),
        gc.sweep.kurtosis("loose", window=WINDOW),
    ]


def floor_processes(count, repeats, max_step):
    """Median time per R2 run of `count` floor processes started together."""
    assert FLOOR.exists(), f"{FLOOR} missing: run 'bash tools/dev.sh test' (or bench) first"
    args = [str(FLOOR), "R2", "1e-8", repr(T_END), repr(DT), repr(max_step), str(repeats)]
    procs = [subprocess.Popen(args, stdout=subprocess.PIPE, text=True) for _ in range(count)]
    medians = [float(p.communicate()[0].split()[0]) for p in procs]
    assert all(p.returncode == 0 for p in procs)
    return statistics.mean(medians)


def test_sweep_throughput_against_the_floor_and_solve_ivp(record):
    """The variants run in five blocks; in each block every contender runs once, in
    turn, so they share the machine's noise. Medians over the blocks."""
    model = gc.presets.rattle_benchmark("R2")
    cap = gc._core.default_max_step(model._core)
    damping = np.linspace(180.0, 220.0, VARIANTS)
    kw = dict(t_end=T_END, dt=DT, metrics=metrics(), progress=False)
    like = dict(kw, exact_rms=False, max_step=cap)
    rhs, _ = rattle_rhs("R2")
    t_eval = np.linspace(0.0, T_END, int(round(T_END / DT)) + 1)
    blocks = min(5, VARIANTS // 2)
    repeats = max(3, min(20, VARIANTS // 50))
    times: dict[str, list[float]] = {
        k: [] for k in ("sweep1", "sweep2", "adams2", "like1", "like2", "floor1", "floor2", "lsoda")
    }
    tables, adams_tables = [], []
    for b in range(blocks):
        block = {"mesh.damping": damping[b::blocks]}
        sub = {"mesh.damping": damping[b :: 5 * blocks]}
        n, n_sub = len(block["mesh.damping"]), len(sub["mesh.damping"])
        # A B B A within the block: a drift of the machine's load cancels in the ratios.
        half = {"mesh.damping": block["mesh.damping"][: n // 2]}
        rest = {"mesh.damping": block["mesh.damping"][n // 2 :]}
        t1a, one_a = timed(lambda: gc.sweep(model, half, threads=1, **kw))
        t2a, two_a = timed(lambda: gc.sweep(model, half, threads=2, **kw))
        t2b, two_b = timed(lambda: gc.sweep(model, rest, threads=2, **kw))
        t1b, one_b = timed(lambda: gc.sweep(model, rest, threads=1, **kw))
        # Correctness inside the benchmark: the thread count changes nothing.
        assert one_a.equals(two_a) and one_b.equals(two_b)
        assert (one_a.status == "ok").all() and (one_b.status == "ok").all()
        tables.append(one_a)
        times["sweep1"].append((t1a + t1b) / n)
        times["sweep2"].append((t2a + t2b) / n)
        ta, adams = timed(lambda: gc.sweep(model, sub, threads=2, method="adams", **kw))
        assert (adams.status == "ok").all()
        adams_tables.append(adams)
        times["adams2"].append(ta / n_sub)
        l1 = timed(lambda: gc.sweep(model, sub, threads=1, **like))[0]
        l2 = timed(lambda: gc.sweep(model, sub, threads=2, **like))[0]
        f1 = floor_processes(1, repeats, cap)
        f2 = floor_processes(2, repeats, cap) / 2  # per variant of the pair
        f1 = 0.5 * (f1 + floor_processes(1, repeats, cap))
        times["like1"].append(l1 / n_sub)
        times["like2"].append(l2 / n_sub)
        times["floor1"].append(f1)
        times["floor2"].append(f2)
        t, s = timed(
            lambda: solve_ivp(
                rhs,
                (0, T_END),
                [0, 0, 0, 0],
                method="LSODA",
                rtol=1e-8,
                atol=1e-14,
                max_step=cap,
                t_eval=t_eval,
            )
        )
        assert s.success
        times["lsoda"].append(t)
    med = {k: statistics.median(v) for k, v in times.items()}
    # LSODA at rtol 1e-8 has converged statistics (bench_rattle.py): compare free flight.
    gap = 0.5 * 0.045 * 0.18 * gc.units.deg
    late = t_eval >= WINDOW[0]
    free_scipy = float(
        np.mean(np.abs(gc.presets.R_INPUT * s.y[0] - gc.presets.R_LOOSE * s.y[1])[late] < gap)
    )
    free_gc = float(np.median([t.free_flight_fraction.median() for t in tables]))
    free_adams = float(np.median([t.free_flight_fraction.median() for t in adams_tables]))
    assert abs(free_scipy - free_gc) < 0.1  # chaotic: statistics, not trajectories
    assert abs(free_scipy - free_adams) < 0.1

    labels = [
        ("sweep1", "sweep, defaults (exact RMS, adaptive cap), 1 thread"),
        ("sweep2", "sweep, defaults, 2 threads"),
        ("adams2", "sweep, method='adams', 2 threads"),
        ("like1", "sweep, like for like (no RMS quadrature, fixed cap), 1 thread"),
        ("like2", "sweep, like for like, 2 threads"),
        ("floor1", "floor, 1 process"),
        ("floor2", "floor, 2 independent processes"),
        ("lsoda", "solve_ivp LSODA loop (rtol 1e-8), 1 process"),
    ]
    print(
        f"\nR2, {T_END} s per variant, {VARIANTS} variants in {blocks} interleaved blocks "
        f"(like for like on a fifth; floor median of {repeats} runs per process; LSODA one "
        "run per block); medians over the blocks:"
    )
    print(f"  {'':64s} {'s/variant':>10s} {'variants/s':>11s}")
    for key, name in labels:
        print(f"  {name:64s} {med[key]:10.4f} {1 / med[key]:11.2f}")
    ratio = [a / b for a, b in zip(times["sweep1"], times["sweep2"])]
    floor_ratio = [a / b for a, b in zip(times["floor1"], times["floor2"])]
    print(
        f"  per block, 2 threads vs 1: sweep {min(ratio):.2f}..{max(ratio):.2f}x, floor "
        f"{min(floor_ratio):.2f}..{max(floor_ratio):.2f}x"
    )
    print(
        f"  2 threads vs 1: sweep {med['sweep1'] / med['sweep2']:.2f}x (like for like "
        f"{med['like1'] / med['like2']:.2f}x); floor 2 processes vs 1: "
        f"{med['floor1'] / med['floor2']:.2f}x"
    )
    print(
        f"  like for like vs floor: 1 thread {med['like1'] / med['floor1']:.2f}, "
        f"2 threads vs 2 processes {med['like2'] / med['floor2']:.2f}"
    )
    print(
        f"  LSODA loop vs sweep: 2 threads {med['lsoda'] / med['sweep2']:.1f}x, 1 thread "
        f"{med['lsoda'] / med['sweep1']:.1f}x; with Adams, 2 threads "
        f"{med['lsoda'] / med['adams2']:.1f}x; free flight gearcore {free_gc:.3f} "
        f"(Adams {free_adams:.3f}), LSODA {free_scipy:.3f}"
    )
    info = dict(variants=VARIANTS, blocks=blocks, t_end=T_END, dt=DT, model="R2")
    floor_scaling = med["floor1"] / med["floor2"]
    record(
        "sweep: R2, 2 threads vs 1",
        "gearcore sweep, defaults, 2 threads",
        med["sweep2"],
        "s/variant",
        baseline="gearcore sweep, defaults, 1 thread",
        baseline_value=med["sweep1"],
        floor_2_processes_vs_1=floor_scaling,
        block_ratios=ratio,
        **info,
    )
    record(
        "sweep: R2 like for like, 2 threads vs 1",
        "gearcore sweep, like for like (no RMS quadrature, fixed cap), 2 threads",
        med["like2"],
        "s/variant",
        baseline="gearcore sweep, like for like, 1 thread",
        baseline_value=med["like1"],
        floor_2_processes_vs_1=floor_scaling,
        **dict(info, variants=VARIANTS // 5),
    )
    for key, label in (("like1", "1 thread vs 1 process"), ("like2", "2 threads vs 2 processes")):
        record(
            f"sweep: R2 like for like vs the floor, {label}",
            f"gearcore sweep, like for like, {label.split(' vs ')[0]}",
            med[key],
            "s/variant",
            baseline=f"bare CVODE floor, {label.split(' vs ')[1]}",
            baseline_value=med["floor" + key[-1]],
            floor_repeats=repeats,
            **dict(info, variants=VARIANTS // 5),
        )
    for key, label in (("sweep2", "defaults"), ("adams2", "method='adams'")):
        record(
            f"sweep: R2 vs a solve_ivp loop, {label}",
            f"gearcore sweep, {label}, 2 threads",
            med[key],
            "s/variant",
            baseline="solve_ivp LSODA loop (rtol 1e-8), 1 process",
            baseline_value=med["lsoda"],
            free_flight={"gearcore": free_gc, "adams": free_adams, "LSODA": free_scipy},
            **dict(info, variants=VARIANTS if key == "sweep2" else VARIANTS // 5),
        )


def tiny_model():
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_spring("s", "x", stiffness=1e4)
    m.set_initial("x", position=1e-3)
    return m


def test_sweep_overhead_per_variant_of_a_tiny_model(record):
    m = tiny_model()
    n = 2000
    params = {"s.stiffness": np.linspace(0.9e4, 1.1e4, n)}
    kw = dict(t_end=1e-3, dt=1e-4, rtol=1e-6, progress=False)
    times = {}
    for label, threads, mets in (
        ("1 thread, no metric", 1, None),
        ("2 threads, no metric", 2, None),
        ("1 thread, rms + peak", 1, [gc.sweep.rms("x"), gc.sweep.peak("x")]),
    ):
        samples = []
        for _ in range(3):
            t, table = timed(lambda: gc.sweep(m, params, threads=threads, metrics=mets, **kw))
            samples.append(t / n)
        assert (table.status == "ok").all()
        times[label] = statistics.median(samples)
    loop = []
    for _ in range(3):
        t, _ = timed(lambda: [gc.simulate(m, 1e-3, 1e-4, rtol=1e-6) for _ in range(n)])
        loop.append(t / n)
    per_call = statistics.median(loop)
    print(f"\ntiny model (1 mass, 10 intervals), {n} variants, medians of 3:")
    for label, per in times.items():
        print(f"  sweep, {label:22s} {per * 1e6:8.1f} us/variant")
    print(f"  gc.simulate loop             {per_call * 1e6:8.1f} us/call")
    for label, per in times.items():
        record(
            "sweep-overhead: tiny model",
            f"gearcore sweep, {label}",
            per,
            "s/variant",
            baseline="gc.simulate loop (s/call)",
            baseline_value=per_call,
            variants=n,
            repeats=3,
        )
