"""gearcore against its performance anchor (DESIGN.md §5, issue 28): the same equations as
numba ``cfunc`` right-hand sides for numbalsoda's compiled LSODA and DOP853
(bench/peer_numba.py). Writes bench/results/peer.md (medians, ratios gearcore/peer) and
the work-precision figures bench/results/peer_r1.png, peer_gear_pair.png.

* The peer's rhs is checked first, to 1e-12 relative, against the Python references
  (gearcore.testing.rattle_rhs; bench_gear_pair.scipy_rhs) and against gearcore's own
  model (the accelerations of a solution at its initial state).
* R1, judged by the error: max |loose-gear speed - reference| on the 1e-4 s grid over
  [0, 1] s, the reference gearcore at rtol 1e-12 (the peer's DOP853 at 1e-13 agrees with
  it, printed). gearcore BDF and Adams at several rtol (exact_rms=False: the peer computes
  no RMS either), numbalsoda LSODA, DOP853 and DOP853 with gearcore's step cap
  (numbalsoda.solve_ivp) at several rtol, scipy's best (LSODA, plain Python rhs, no
  max_step). Ratios: gearcore's time over the best peer's at the same error (log-log
  interpolation along the peer's curves).
* R2 (chaotic), judged by the statistics of 4 s after a 0.2 s start-up: free-flight
  fraction, impacts per second, rms loose acceleration, RI, L_beta, rms loose speed, all
  from the 1e-4 s samples through one function for every solver. A run has "equal
  statistics" when each lies within 3 standard errors (sixteen 0.25 s blocks, combined
  with the reference's) of a converged reference (gearcore rtol 1e-10); the ratio compares
  the cheapest such run of each side, per simulated second.
* The 6-DOF gear pair (3000 rpm, 1 kHz mesh frequency), 0.2 s, judged by the error of
  the gear speed against gearcore at rtol 1e-10.
* A sweep of R2 variants (mesh damping 180..220 N s/m, 0.5 s each, rattle, RMS and
  kurtosis metrics) on 2 cores: gc.sweep threads=2 against the peer in a 2-process
  multiprocessing pool and in numba prange on 2 threads, the peer at its loosest rtol
  with equal statistics on R2; gearcore at its defaults and at its cheapest setting with
  equal statistics on R2.

All times are medians over GEARCORE_BENCH_REPEATS (default 5) runs, contenders interleaved
within each repeat so they share the machine's noise; the ratios are of medians measured
in the same run.

    bash tools/dev.sh bench -k peer -s
"""

from __future__ import annotations

import math
import multiprocessing
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numbalsoda", reason="the peer needs numba + numbalsoda (tools/dev.sh bench)")

from scipy.integrate import solve_ivp  # noqa: E402

import bench_gear_pair  # noqa: E402  (bench/ is on sys.path under pytest)
import gearcore as gc  # noqa: E402
import peer_numba as peer  # noqa: E402
from gearcore.testing import rattle_rhs  # noqa: E402
from timing import race  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "bench" / "results"
REPEATS = int(os.environ.get("GEARCORE_BENCH_REPEATS", "5"))
VARIANTS = int(os.environ.get("GEARCORE_BENCH_VARIANTS", "120"))
REPORT: dict[str, str] = {}
SUMMARY: list[tuple[str, str, str, str, float]] = []  # case, gearcore, peer, how, ratio
STATE: dict[str, float] = {}
LOAD: list[tuple[float, float, float]] = []


@pytest.fixture(scope="module", autouse=True)
def report():
    LOAD.append(os.getloadavg())
    yield
    LOAD.append(os.getloadavg())
    if REPORT:
        write_report()


def time_at(curve, target, by_rtol=False):
    """Time at error `target` along a curve [(error, time, rtol)], log-log interpolation
    on its lower-left front (the cheapest run at each error: what a user who knew which
    rtol to pick would get); beyond the front's loose end the time of its cheapest run;
    None below its most accurate run. by_rtol: each point's error is first
    raised to the largest error at its rtol or any tighter one (what a user can rely on
    when the error is not monotone in rtol, as on R1's start-up impacts)."""
    pts = [(e, t) for e, t, _ in curve]
    if by_rtol:
        by = sorted(curve, key=lambda q: q[2])  # tightest first
        worst, pts = 0.0, []
        for e, t, _ in by:
            worst = max(worst, e)
            pts.append((worst, t))
    front = []
    for e, t in sorted(pts):  # by error, rising: keep a point only if it is cheaper
        if not front or t < front[-1][1]:
            front.append((e, t))
    if not front or target < front[0][0]:
        return None
    if target >= front[-1][0]:  # looser than the loosest useful run: that run's time
        return front[-1][1]
    errs = np.log([q[0] for q in front])
    times = np.log([q[1] for q in front])
    return float(np.exp(np.interp(math.log(target), errs, times)))


def fmt_curve(curve):
    return "  ".join(f"({e:.1e}, {t:.4f})" for e, t, _ in curve)


def equal_error_table(curves, case, record, scipy=None):
    """Table rows (one per gearcore run) and the summary entries: gearcore's time over
    the best peer's at gearcore's error, on the peer's front and by rtol. The summary
    entries are recorded (bench/conftest.py) under the group "peer: <case>"."""
    peer_curves = {n: c for n, c in curves.items() if n.startswith("peer")}
    rows, found_any, measured = [], {}, {}
    for name in ("gearcore bdf", "gearcore adams"):
        for e_gc, t_gc, rtol in curves[name]:
            front = [(time_at(c, e_gc), n) for n, c in peer_curves.items()]
            front = [(t, n) for t, n in front if t is not None]
            safe = [time_at(c, e_gc, by_rtol=True) for c in peer_curves.values()]
            safe = [t for t in safe if t is not None]
            sc = ""
            if scipy is not None:
                t_sc = time_at(curves[scipy], e_gc)
                sc = f" {t_sc / t_gc:.1f} |" if t_sc else " — |"
            if not front:
                rows.append(
                    f"| {name} | {rtol:.0e} | {e_gc:.1e} | {t_gc * 1e3:.1f} | outside the "
                    f"peer's curves | — | — |{sc}"
                )
                continue
            best, pname = min(front)
            ratio_safe = f"{t_gc / min(safe):.1f}" if safe else "—"
            rows.append(
                f"| {name} | {rtol:.0e} | {e_gc:.1e} | {t_gc * 1e3:.1f} | {best * 1e3:.1f} "
                f"({pname[5:]}) | **{t_gc / best:.1f}** | {ratio_safe} |{sc}"
            )
            old = found_any.get(name)
            if old is None or t_gc / best < old[4]:
                found_any[name] = (case, name, pname[5:], f"error {e_gc:.1e}", t_gc / best)
                measured[name] = dict(
                    value=t_gc,
                    baseline=f"numba + numbalsoda {pname[5:]} at equal error (interpolated)",
                    baseline_value=best,
                    error=e_gc,
                    rtol=rtol,
                    peer_by_rtol=min(safe) if safe else None,
                )
    SUMMARY.extend(found_any.values())
    for name, m in measured.items():
        record(f"peer: {case}", name, m.pop("value"), error_unit="rad/s", repeats=REPEATS, **m)
    head = (
        "| gearcore | rtol | error | gearcore ms | best peer ms at that error | "
        "gearcore / peer | gearcore / peer, peer by rtol |"
    )
    if scipy is not None:
        head += " scipy LSODA / gearcore |"
    return [head, "|---" * (head.count("|") - 1) + "|", *rows]


def test_peer_rhs_matches_the_references():
    """Correctness first: the compiled rhs against two independent evaluations."""
    rows = []
    for case in ("R1", "R2"):
        for against, worst in peer.check_rattle_rhs(case).items():
            rows.append((case, against, worst))
    model = gc.presets.gear_pair_6dof(speed=bench_gear_pair.SPEED)
    for against, worst in peer.check_gear_pair_rhs(model, bench_gear_pair.scipy_rhs).items():
        rows.append(("gear pair", against, worst))
    lines = ["| model | against | largest relative difference |", "|---|---|---|"]
    lines += [f"| {c} | {a} | {w:.1e} |" for c, a, w in rows]
    REPORT["0 rhs"] = "## The peer's right-hand side\n\n" + "\n".join(lines)
    print("\n" + "\n".join(lines))
    for c, a, w in rows:
        assert w < 1e-12, (c, a, w)


# -- R1: work-precision -------------------------------------------------------------------
T_R1, DT = 1.0, 1e-4
# The peer's one absolute tolerance: the states are angles ~1e-3 rad and speeds ~1 rad/s.
ATOL_RATIO = 1e-6


def test_r1_work_precision(record):
    model = gc.presets.rattle_benchmark("R1")
    cap = gc._core.default_max_step(model._core)
    t_eval = np.linspace(0.0, T_R1, int(round(T_R1 / DT)) + 1)
    p = peer.rattle_params("R1")
    w4n = p[peer.W4N]
    # gearcore at 1e-12 is still 2.7e-6 rad/s from its own 1e-13 run (at a start-up
    # impact); at 1e-13 it is within 4e-7 of the peer's DOP853 at 1e-13.
    ref = gc.simulate(
        model, t_end=T_R1, dt=DT, rtol=1e-13, exact_rms=False, max_steps=10**8
    ).velocity("loose")
    tight, ok = peer.integrate(peer.RATTLE_PTR, np.zeros(4), t_eval, p, "DOP853", 1e-13, 1e-19)
    assert ok
    ref_gap = float(np.max(np.abs(tight[:, 3] + w4n - ref)))

    def err(speed):
        return float(np.max(np.abs(speed - ref)))

    contenders = {}
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
        for method in ("bdf", "adams"):
            contenders[(f"gearcore {method}", rtol)] = lambda r=rtol, m=method: gc.simulate(
                model, t_end=T_R1, dt=DT, rtol=r, method=m, exact_rms=False
            ).velocity("loose")
    peer_rtols = {
        "LSODA": (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11),
        "DOP853": (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12),
        "DOP853 capped": (1e-7, 1e-9, 1e-11),
    }
    for solver, rtols in peer_rtols.items():
        for rtol in rtols:

            def run(s=solver, r=rtol):
                y, ok = peer.integrate(
                    peer.RATTLE_PTR, np.zeros(4), t_eval, p, s, r, r * ATOL_RATIO, cap
                )
                assert ok, (s, r)
                return y[:, 3] + w4n

            contenders[(f"peer {solver}", rtol)] = run
    for fn in contenders.values():  # warm-up: numba's dispatch, the caches
        fn()
    med, out = race(contenders, REPEATS)
    curves: dict[str, list[tuple[float, float, float]]] = {}
    for (name, rtol), t in med.items():
        curves.setdefault(name, []).append((err(out[(name, rtol)]), t, rtol))

    rhs, _ = rattle_rhs("R1")
    curves["scipy LSODA"] = []
    for rtol in (1e-7, 1e-9):
        t_s, s = race(
            {
                0: lambda r=rtol: solve_ivp(
                    rhs,
                    (0, T_R1),
                    [0, 0, 0, 0],
                    method="LSODA",
                    rtol=r,
                    atol=r * ATOL_RATIO,
                    t_eval=t_eval,
                )
            },
            max(1, REPEATS // 2),
        )
        assert s[0].success
        curves["scipy LSODA"].append((err(s[0].y[3] + w4n), t_s[0], rtol))

    table = equal_error_table(curves, "R1, equal error", record, scipy="scipy LSODA")
    plot_work_precision(
        curves, "R1, 1 s: max |loose-gear speed - reference|", RESULTS / "peer_r1.png"
    )
    lines = [
        "## R1, work–precision (1 s, error = max |loose-gear speed − reference|, rad/s)",
        "",
        f"Reference: gearcore at rtol 1e-13; the peer's DOP853 at rtol 1e-13 differs from "
        f"it by {ref_gap:.1e} rad/s (errors below that are not resolved). gearcore with "
        "exact_rms=False (the peer computes no RMS), its default adaptive step cap; the "
        f"peer with atol = rtol × {ATOL_RATIO:g}; 'DOP853 capped' is numbalsoda.solve_ivp "
        f"with gearcore's fixed cap {cap:.2e} s; scipy: solve_ivp LSODA with the plain "
        "Python rhs of gearcore.testing, no max_step (the best scipy setup). The peer's "
        "time at gearcore's error: log-log interpolation along the front of each peer "
        "curve, the best of them; 'peer by rtol' counts each peer run at the worst error "
        "of its rtol and all tighter ones (the error is not monotone in rtol here: the "
        "start-up impacts).",
        "",
        *table,
        "",
        "All curves (error rad/s, median s):",
        "",
        *[f"- {n}: {fmt_curve(c)}" for n, c in curves.items()],
        "",
        "![R1 work-precision](peer_r1.png)",
    ]
    REPORT["1 r1"] = "\n".join(lines)
    print("\n" + "\n".join(lines))
    # Correctness inside the benchmark: everyone converges to the same trajectory.
    assert ref_gap < 1e-6
    assert min(e for e, _, _ in curves["gearcore bdf"]) < 5e-5
    assert min(e for n, c in curves.items() if n.startswith("peer") for e, _, _ in c) < 1e-5


def plot_work_precision(curves, title, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    styles = {"gearcore": "o-", "peer": "s--", "scipy": "^:"}
    for name, c in curves.items():
        pts = sorted(c, key=lambda q: -q[2])  # in rtol order, loosest first
        if not pts:
            continue
        ax.loglog([q[1] for q in pts], [q[0] for q in pts], styles[name.split()[0]], label=name)
    ax.set_xlabel("wall time, s (median)")
    ax.set_ylabel("error, rad/s")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- R2: statistics -----------------------------------------------------------------------
T_R2, T_START, BLOCKS = 4.2, 0.2, 16


def gc_states(model, sol):
    """gearcore's samples as the peer's deviation states (n, 4)."""
    free = model.free_dofs
    pos = np.array([sol.position(d) for d in free])
    vel = np.array([sol.velocity(d) for d in free])
    return np.asarray(gc._core.deviation_states(model._core, sol.t, pos, vel))


def block_stats(t, y, p):
    """The statistics over [T_START, T_R2] and their standard errors from BLOCKS blocks."""
    whole = peer.rattle_summary(peer.rattle_stats(t, y, p, T_START))
    edges = np.linspace(T_START, t[-1], BLOCKS + 1)
    per = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (t >= a) & (t <= b)
        per.append(peer.rattle_summary(peer.rattle_stats(t[m], y[m], p, a)))
    se = np.std(per, axis=0, ddof=1) / math.sqrt(BLOCKS)
    return whole, se


def test_r2_statistics_per_simulated_second(record):
    model = gc.presets.rattle_benchmark("R2")
    p = peer.rattle_params("R2")
    t_eval = np.linspace(0.0, T_R2, int(round(T_R2 / DT)) + 1)
    ref_sol = gc.simulate(model, t_end=T_R2, dt=DT, rtol=1e-10, exact_rms=False)
    ref, ref_se = block_stats(ref_sol.t, gc_states(model, ref_sol), p)
    tight, ok = peer.integrate(peer.RATTLE_PTR, np.zeros(4), t_eval, p, "DOP853", 1e-12, 1e-18)
    assert ok
    alt, alt_se = block_stats(t_eval, tight, p)

    contenders = {}
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        for method in ("bdf", "adams"):
            contenders[(f"gearcore {method}", rtol)] = lambda r=rtol, m=method: gc.simulate(
                model, t_end=T_R2, dt=DT, rtol=r, method=m, exact_rms=False
            )
    # The defaults: exact RMS on (what the sweep's metrics use).
    contenders[("gearcore bdf, defaults (exact RMS)", 1e-8)] = lambda: gc.simulate(
        model, t_end=T_R2, dt=DT, rtol=1e-8
    )
    for solver in ("LSODA", "DOP853"):
        for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9):

            def run(s=solver, r=rtol):
                y, ok = peer.integrate(
                    peer.RATTLE_PTR, np.zeros(4), t_eval, p, s, r, r * ATOL_RATIO
                )
                assert ok, (s, r)
                return y

            contenders[(f"peer {solver}", rtol)] = run
    for fn in contenders.values():
        fn()
    med, out = race(contenders, REPEATS)
    rows = []
    best: dict[str, tuple[float, str, float]] = {}
    for (name, rtol), t in med.items():
        y = out[(name, rtol)]
        if name.startswith("gearcore"):
            y = gc_states(model, y)
        st, se = block_stats(t_eval, y, p)
        z = np.abs(st - ref) / np.hypot(se, ref_se)
        equal = bool(np.all(z < 3.0))
        per_second = t / T_R2
        rows.append(
            f"| {name} | {rtol:.0e} | {per_second * 1e3:.1f} | "
            + " | ".join(f"{v:.4g}" for v in st)
            + f" | {z.max():.1f} | {'yes' if equal else 'no'} |"
        )
        side = "gearcore" if name.startswith("gearcore") else "peer"
        if equal and (side not in best or per_second < best[side][0]):
            best[side] = (per_second, name, rtol)
            if side == "gearcore":
                STATE["gearcore rtol"] = rtol
                STATE["gearcore method"] = name.split()[1].rstrip(",")
    peer_equal = [r for (n, r), _ in med.items() if n == "peer LSODA"]
    # The peer's loosest rtol with equal statistics for both of its methods (the sweep's).
    for rtol in sorted(set(peer_equal), reverse=True):
        ok_all = True
        for solver in ("LSODA", "DOP853"):
            st, se = block_stats(t_eval, out[(f"peer {solver}", rtol)], p)
            ok_all &= bool(np.all(np.abs(st - ref) / np.hypot(se, ref_se) < 3.0))
        if ok_all:
            STATE["peer rtol"] = rtol
            break
    header = " | ".join(peer.STAT_NAMES)
    lines = [
        f"## R2, statistics ({T_R2 - T_START:g} s after a {T_START:g} s start-up; time per "
        "simulated second)",
        "",
        f"Reference: gearcore at rtol 1e-10. Standard errors from {BLOCKS} blocks. The peer's "
        "DOP853 at rtol 1e-12, an independent converged run, has "
        + ", ".join(f"{n} {v:.4g}" for n, v in zip(peer.STAT_NAMES, alt))
        + f" (largest z {np.max(np.abs(alt - ref) / np.hypot(alt_se, ref_se)):.1f}). "
        "'equal' = every statistic within 3 combined standard errors of the reference.",
        "",
        f"| run | rtol | ms per simulated s | {header} | largest z | equal |",
        "|---|---|---|" + "---|" * len(peer.STAT_NAMES) + "---|---|",
        "| reference | 1e-10 | — | " + " | ".join(f"{v:.4g}" for v in ref) + " | — | — |",
        "| its standard error | | | " + " | ".join(f"{v:.2g}" for v in ref_se) + " | | |",
        *rows,
    ]
    if "gearcore" in best and "peer" in best:
        g, pr = best["gearcore"], best["peer"]
        ratio = g[0] / pr[0]
        lines += [
            "",
            f"Cheapest at equal statistics: {g[1]} rtol {g[2]:.0e} {g[0] * 1e3:.1f} ms, "
            f"{pr[1]} rtol {pr[2]:.0e} {pr[0] * 1e3:.1f} ms per simulated second: "
            f"gearcore / peer **{ratio:.1f}**.",
        ]
        SUMMARY.append(
            (
                "R2, equal statistics, per simulated s",
                f"{g[1]} {g[2]:.0e}",
                f"{pr[1][5:]} {pr[2]:.0e}",
                "cheapest with equal statistics",
                ratio,
            )
        )
    REPORT["2 r2"] = "\n".join(lines)
    print("\n" + "\n".join(lines))
    # Correctness: two independent converged runs agree statistically.
    assert np.all(np.abs(alt - ref) / np.hypot(alt_se, ref_se) < 4.0)
    assert "gearcore" in best and "peer" in best
    g, pr = best["gearcore"], best["peer"]
    record(
        "peer: R2, equal statistics, per simulated s",
        f"{g[1]} rtol {g[2]:.0e}",
        g[0],
        "s per simulated s",
        baseline=f"numba + numbalsoda {pr[1][5:]} rtol {pr[2]:.0e}",
        baseline_value=pr[0],
        rtol=g[2],
        baseline_rtol=pr[2],
        t_end=T_R2,
        t_start=T_START,
        repeats=REPEATS,
        statistics=list(peer.STAT_NAMES),
        reference=ref,
    )


# -- the 6-DOF gear pair ------------------------------------------------------------------
T_GP, DT_GP, REF_GP = 0.2, 5e-5, 1e-11


def test_gear_pair_work_precision(record):
    model = gc.presets.gear_pair_6dof(speed=bench_gear_pair.SPEED)
    cap = gc._core.default_max_step(model._core)
    p = peer.gear_pair_params(model)
    y0 = np.array(gc._core.initial_deviation_state(model._core, 0.0))
    budget = 10**8
    reference = gc.simulate(
        model, t_end=T_GP, dt=DT_GP, rtol=REF_GP, exact_rms=False, max_steps=budget
    )
    t_eval = reference.t
    w_g = model.nominal_speed("gear")
    ref = reference.velocity("gear") - w_g
    # Tighter, the peer stalls at the first stiffness jump (its step shrinks to 1e-18 s).
    tight, ok = peer.integrate(peer.GEAR_PTR, y0, t_eval, p, "DOP853 capped", 1e-10, 1e-14, cap)
    assert ok
    ref_gap = float(np.max(np.abs(tight[:, 8] - ref)))

    def err(v):
        return float(np.max(np.abs(v - ref)))

    gc_rtols = (1e-6, 1e-7, 1e-8, 1e-9)
    contenders = {}
    for rtol in gc_rtols:
        for method in ("bdf", "adams"):
            contenders[(f"gearcore {method}", rtol)] = lambda r=rtol, m=method: (
                gc.simulate(
                    model,
                    t_end=T_GP,
                    dt=DT_GP,
                    rtol=r,
                    method=m,
                    exact_rms=False,
                    max_steps=budget,
                ).velocity("gear")
                - w_g
            )
    # Each at its best settings: LSODA fails past rtol 1e-9 (a 0.17 rad/s error at 1e-9
    # with atol = 1e-4 rtol; stuck at the first jump at 1e-10), DOP853 with atol = 1e-6
    # rtol at rtol 1e-10 (its step shrinks to 1e-18 s at the first jump).
    peer_rtols = {
        "LSODA": ((1e-6, 1e-7, 1e-8, 1e-9), 1e-6),
        "DOP853": ((1e-6, 1e-7, 1e-8, 1e-9, 1e-10), 1e-4),
        "DOP853 capped": ((1e-6, 1e-8, 1e-10), 1e-4),
    }
    for solver, (rtols, ratio) in peer_rtols.items():
        for rtol in rtols:

            def run(s=solver, r=rtol, a=ratio):
                y, ok = peer.integrate(peer.GEAR_PTR, y0, t_eval, p, s, r, r * a, cap, mxstep=10**7)
                assert ok, (s, r)
                return y[:, 8]

            contenders[(f"peer {solver}", rtol)] = run
    for fn in contenders.values():
        fn()
    med, out = race(contenders, max(3, REPEATS - 2))
    curves: dict[str, list[tuple[float, float, float]]] = {}
    for (name, rtol), t in med.items():
        curves.setdefault(name, []).append((err(out[(name, rtol)]), t, rtol))
    table = equal_error_table(curves, "gear pair, equal error", record)
    plot_work_precision(
        curves,
        f"6-DOF gear pair, {T_GP:g} s at 3000 rpm: max |gear speed - reference|",
        RESULTS / "peer_gear_pair.png",
    )
    lines = [
        f"## 6-DOF gear pair, work–precision ({T_GP:g} s at 3000 rpm, 1 kHz mesh frequency; "
        "error = max |gear speed − reference|, rad/s)",
        "",
        f"Reference: gearcore at rtol {REF_GP:.0e} ({reference.stats['steps']} steps, "
        f"{reference.stats['reinitializations']} re-initializations); the peer's capped "
        f"DOP853 at rtol 1e-10 differs from it by {ref_gap:.1e} rad/s. The peer steps over "
        "the stiffness jumps (its tight runs fail there: LSODA past rtol 1e-9, DOP853 with "
        "atol below ~1e-14); LSODA with atol = rtol × 1e-6, DOP853 with atol = rtol × 1e-4 "
        f"(each its best); 'capped': gearcore's cap {cap:.2e} s.",
        "",
        *table,
        "",
        "All curves (error rad/s, median s):",
        "",
        *[f"- {n}: {fmt_curve(c)}" for n, c in curves.items()],
        "",
        "![gear pair work-precision](peer_gear_pair.png)",
    ]
    REPORT["3 gear pair"] = "\n".join(lines)
    print("\n" + "\n".join(lines))
    assert ref_gap < 1e-7
    assert min(e for e, _, _ in curves["gearcore bdf"]) < 1e-6


# -- sweep on 2 cores ---------------------------------------------------------------------
T_SW, WINDOW = 0.5, (0.2, 0.5)
RATTLE = dict(driving_gear="input", loose_gear="loose", reference="flywheel", mesh="mesh")


def test_sweep_of_r2_variants_on_2_cores(record):
    model = gc.presets.rattle_benchmark("R2")
    damping = np.linspace(180.0, 220.0, VARIANTS)
    rtol_peer = STATE.get("peer rtol", 1e-8)
    # gearcore's cheapest with equal statistics on R2 (test_r2_...), or Adams at 1e-8.
    rtol_gc = STATE.get("gearcore rtol", 1e-8)
    method_gc = STATE.get("gearcore method", "adams")
    t_eval = np.linspace(0.0, T_SW, int(round(T_SW / DT)) + 1)
    params = np.array([peer.rattle_params("R2", mesh_damping=c) for c in damping])
    mets = [
        gc.sweep.rattle(window=WINDOW, **RATTLE),
        gc.sweep.rms("loose", window=WINDOW),
        gc.sweep.kurtosis("loose", window=WINDOW),
    ]
    kw = dict(t_end=T_SW, dt=DT, metrics=mets, progress=False)
    ctx = multiprocessing.get_context("fork")  # the workers inherit the compiled cfunc
    pool = ctx.Pool(2)
    peer.set_threads(2)
    for solver in (0, 1):  # compile the prange loops outside the timing
        peer.rattle_sweep_prange(solver, params[:2], t_eval, 1e-6, 1e-12, WINDOW[0])

    def pool_run(solver):
        jobs = [(solver, q, t_eval, rtol_peer, rtol_peer * ATOL_RATIO, WINDOW[0]) for q in params]
        return np.array(pool.map(peer.rattle_variant, jobs, chunksize=4))

    def prange_run(solver, threads=2):
        peer.set_threads(threads)
        try:
            stats, ok = peer.rattle_sweep_prange(
                solver, params, t_eval, rtol_peer, rtol_peer * ATOL_RATIO, WINDOW[0]
            )
        finally:
            peer.set_threads(2)
        assert ok.all()
        return stats

    contenders = {
        "gearcore sweep bdf (defaults: rtol 1e-8, exact RMS), 2 threads": lambda: gc.sweep(
            model, {"mesh.damping": damping}, threads=2, **kw
        ),
        f"gearcore sweep {method_gc} rtol {rtol_gc:.0e} (exact RMS), 2 threads": lambda: gc.sweep(
            model, {"mesh.damping": damping}, threads=2, method=method_gc, rtol=rtol_gc, **kw
        ),
        "gearcore sweep bdf, 1 thread": lambda: gc.sweep(
            model, {"mesh.damping": damping}, threads=1, **kw
        ),
        f"peer LSODA rtol {rtol_peer:.0e}, 2-process pool": lambda: pool_run("LSODA"),
        f"peer DOP853 rtol {rtol_peer:.0e}, 2-process pool": lambda: pool_run("DOP853"),
        f"peer LSODA rtol {rtol_peer:.0e}, prange 2 threads": lambda: prange_run(0),
        f"peer DOP853 rtol {rtol_peer:.0e}, prange 2 threads": lambda: prange_run(1),
        f"peer DOP853 rtol {rtol_peer:.0e}, prange 1 thread": lambda: prange_run(1, 1),
    }
    try:
        med, out = race(contenders, max(3, REPEATS - 2))
    finally:
        pool.close()
        pool.join()
    # Correctness: the prange loop (threads) gives the pool's (processes) numbers; both
    # sides see the same free-flight fraction (a chaotic system: statistics).
    key_pool = f"peer LSODA rtol {rtol_peer:.0e}, 2-process pool"
    key_prange = f"peer LSODA rtol {rtol_peer:.0e}, prange 2 threads"
    assert np.array_equal(out[key_pool], out[key_prange])
    table = out["gearcore sweep bdf (defaults: rtol 1e-8, exact RMS), 2 threads"]
    assert (table.status == "ok").all()
    free_gc = float(table.free_flight_fraction.mean())
    free_peer = float(out[key_pool][:, 0].mean())
    assert abs(free_gc - free_peer) < 0.05, (free_gc, free_peer)

    per = {k: v / VARIANTS for k, v in med.items()}
    peer_keys = [k for k in per if k.startswith("peer") and "1 thread" not in k]
    best_peer = min(peer_keys, key=lambda k: per[k])
    lines = [
        f"## Sweep of R2 variants on 2 cores ({VARIANTS} variants, mesh damping 180–220 N s/m, "
        f"{T_SW:g} s each, rattle + RMS + kurtosis)",
        "",
        f"The peer at rtol {rtol_peer:.0e} (its loosest with equal statistics on R2, both "
        "methods), statistics from its samples; gearcore computes its metrics itself (exact "
        f"RMS). Mean free-flight fraction: gearcore {free_gc:.3f}, peer {free_peer:.3f}. "
        f"Load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores: where it is above "
        "the core count, 2 threads cannot gain over 1 and the 2-core comparison is a "
        "1-core one; the ratios between the rows still hold.",
        "",
        "| run | ms per variant | variants/s | time / best peer |",
        "|---|---|---|---|",
        *[
            f"| {k} | {v * 1e3:.2f} | {1 / v:.1f} | {v / per[best_peer]:.2f} |"
            for k, v in per.items()
        ],
    ]
    REPORT["4 sweep"] = "\n".join(lines)
    print("\n" + "\n".join(lines))
    for k in list(per)[:2]:
        record(
            "peer: sweep of R2, 2 cores",
            k,
            per[k],
            "s/variant",
            baseline=f"numba + numbalsoda {best_peer[5:]}",
            baseline_value=per[best_peer],
            variants=VARIANTS,
            t_end=T_SW,
            repeats=max(3, REPEATS - 2),
            free_flight={"gearcore": free_gc, "peer": free_peer},
            all_runs_s_per_variant=per,
        )
        SUMMARY.append(
            (
                "sweep of R2, 2 cores",
                k.split(" (")[0].replace(" sweep", ""),
                best_peer[5:],
                "throughput",
                per[k] / per[best_peer],
            )  # fmt: skip
        )


def write_report():
    try:
        commit = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    from importlib.metadata import version

    import numba
    import numbalsoda  # noqa: F401

    lines = [
        "# gearcore against numba + numbalsoda (generated)",
        "",
        "Written by bench/bench_peer.py; do not edit. Produced by",
        "",
        "    bash tools/dev.sh bench -k peer -s",
        "",
        "(on a built tree: `MPLBACKEND=Agg .venv/bin/python -m pytest bench/bench_peer.py -s`)",
        "",
        f"on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, commit {commit}, "
        f"gearcore {gc.__version__}, numba {numba.__version__}, numbalsoda "
        f"{version('numbalsoda')}, Python {platform.python_version()}, {os.cpu_count()} "
        f"cores; load average at start {LOAD[0][0]:.1f}, at end {LOAD[-1][0]:.1f} (a "
        "shared machine: read the ratios, measured in the same run, not the absolute "
        f"times). Medians of {REPEATS} repeats (gear pair and sweep: "
        f"{max(3, REPEATS - 2)}), contenders interleaved.",
        "",
        "## Summary: gearcore time / peer time (> 1: gearcore slower)",
        "",
        "| case | gearcore | peer | at | gearcore / peer |",
        "|---|---|---|---|---|",
        *[f"| {c} | {g} | {p} | {h} | **{r:.1f}** |" for c, g, p, h, r in SUMMARY],
        "",
        "For R1 and the gear pair the row is gearcore's most favourable point of its "
        "curve; every point is in the tables of bench/results/peer.md. DESIGN.md §5's "
        "target is ≤ 0.67 "
        "(gearcore 1.5× faster).",
        "",
    ]
    # The summary alone, which the README quotes (tools/quoted.py, "repo:" passages).
    start = lines.index("## Summary: gearcore time / peer time (> 1: gearcore slower)")
    summary = [
        f"gearcore time / numba + numbalsoda time (> 1: gearcore slower), "
        f"{time.strftime('%Y-%m-%d', time.gmtime())}, commit {commit}, load average "
        f"{LOAD[0][0]:.1f}–{LOAD[-1][0]:.1f} on {os.cpu_count()} cores "
        "(bench/results/peer.md has every point):",
        *lines[start + 1 :],
    ]
    lines += [REPORT[k] + "\n" for k in sorted(REPORT)]
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "peer.md").write_text("\n".join(lines))
    (RESULTS / "peer_summary.md").write_text("\n".join(summary))
