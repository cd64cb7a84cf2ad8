"""Calibrating the pre-damper paper's unknowns against its Table I.

The clutch pre-damper paper (*Design and Analysis of Clutch Pre Damper to Reduce Neural
Gear Rattle in Automotive Driveline*) gives J1, J2, the idle speed, the stages and the
hysteresis, but not the three values that decide its Table I: the loose gear's drag
torque, the excitation level, and what its "hysteresis 1.2 N m" means. This study fits
them by least squares (:func:`gearcore.calibrate`) to Table I's ten L_beta values, for
engine order 1 and order 2 dominant, on the driveline of
:func:`gearcore.presets.neutral_rattle`, and searches every evaluated parameter set for
Table I's *pattern*:

* L_beta > 0 dB at and above 0.5 N m/deg;
* L_beta < 0 dB at and below 0.4 N m/deg;
* the soft plateau: L_beta within :data:`PLATEAU_DB` of the paper's at 0.1 and 0.2 N m/deg.

The unknowns, each searched on a log scale within bounds that a passenger-car or
light-commercial diesel idle can have:

* ``drag_coulomb``: the loose gear's drag torque T_d, N m (oil churning and bearing drag
  at idle temperature; the preset's 0.05 N m);
* ``acceleration``: the dominant order's flywheel angular acceleration amplitude, rad/s²
  (300 rad/s² is 68 rpm peak-to-peak at order 1 and 800 rpm);
* ``hysteresis``: the pre-damper's loop height H, N m (friction T_f = H/2), spanning both
  readings of the paper's 1.2 N m (loop height: H = 1.2; friction torque: H = 2.4).

A rattling driveline is chaotic: every point is the mean over :data:`REPLICATES`
replicates, with their interval, the replicates' perturbations the same at every point.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import presets, units
from gearcore.dynamics import driveline
from gearcore.simulation import perturb, sweeps
from gearcore.simulation.calibration import Calibration, calibrate
from gearcore.studies.clutch_stiffness import MESH, PAPER_TABLE_I_RESULTS

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "BOUNDS",
    "GRID",
    "MAX_EVALUATIONS",
    "ORDERS",
    "PLATEAU_DB",
    "REPLICATES",
    "figure",
    "linear_transmissibility",
    "pattern",
    "report",
    "run",
]

#: The unknowns' bounds (all searched on a log scale).
BOUNDS = {
    "drag_coulomb": (0.02, 0.5),
    "acceleration": (50.0, 1500.0),
    "hysteresis": (0.3, 2.4),
}
#: Dominant engine orders fitted, each on its own.
ORDERS = (1, 2)
#: Grid points per unknown, and the least-squares refinement's evaluations.
GRID = 3
MAX_EVALUATIONS = 4
#: Replicates per point and stiffness; their seed and initial velocity perturbation.
REPLICATES = 2
SEED = 2026
INITIAL_VELOCITY = 1e-6
#: Run length and output step, s; L_beta over the second half.
T_END = 1.0
DT = 1e-4
#: The soft plateau's tolerance, dB (a choice: a third of the paper's 15 dB drop would be
#: 5 dB; 1.5 dB is what the paper's three softest values spread).
PLATEAU_DB = 1.5
#: Table I's stiffnesses (N m/deg) and L_beta (dB).
STIFFNESSES = tuple(sorted(PAPER_TABLE_I_RESULTS))
TARGETS = tuple(PAPER_TABLE_I_RESULTS[k][2] for k in STIFFNESSES)
METRIC = "rattle.l_beta"


def _model(
    order: int, clutch_stiffness: float, drag_coulomb: float, acceleration: float, hysteresis: float
):
    """A point and condition (module level: it pickles)."""
    return presets.neutral_rattle(
        clutch_stiffness=float(clutch_stiffness),
        dominant_order=int(order),
        acceleration=float(acceleration),
        drag_coulomb=float(drag_coulomb),
        hysteresis=float(hysteresis),
        hysteresis_reading="loop_height",
    )


def linear_transmissibility(k_t_nm_per_deg: float, order: int) -> float:
    """The gearbox input's acceleration over a rigid driveline's, linear and undamped,
    the flywheel torque-driven at ``order`` of the idle speed: ``1 / |1 - (ω/ω_n)²|``
    with ``ω_n² = k (J1 + J2) / (J1 J2)``.

    Parameters
    ----------
    k_t_nm_per_deg : float
        Idle-stage stiffness, N m/deg.
    order : int
        Engine order.

    Returns
    -------
    float
        The ratio (1 for a rigid clutch; infinite at resonance).
    """
    w = order * presets.PAPER_IDLE_SPEED
    k_res = driveline.resonance_stiffness(w, presets.PAPER_J1, presets.PAPER_J2)
    r2 = k_res / (k_t_nm_per_deg * units.nm_per_deg)
    return math.inf if r2 == 1.0 else 1.0 / abs(1.0 - r2)


def pattern(predictions: pandas.DataFrame) -> pandas.DataFrame:
    """Which evaluated points reproduce Table I's pattern, and by how much each misses.

    Parameters
    ----------
    predictions : pandas.DataFrame
        :attr:`gearcore.Calibration.predictions` of this study's fit.

    Returns
    -------
    pandas.DataFrame
        One row per point: the unknowns, ``loud_ok`` (L_beta > 0 at every k >= 0.5),
        ``quiet_ok`` (< 0 at every k <= 0.4), ``plateau_ok`` (within :data:`PLATEAU_DB`
        of the paper at 0.1 and 0.2), ``violations`` (stiffnesses breaking the sign
        pattern) and ``holds`` (all three).
    """
    import pandas as pd

    rows = []
    for point, g in predictions.groupby("point"):
        k = g["clutch_stiffness"].to_numpy(float)
        mean = g["mean"].to_numpy(float)
        target = g["target"].to_numpy(float)
        loud, quiet, soft = k >= 0.5, k <= 0.4, k <= 0.2
        loud_bad = int(np.sum(~(mean[loud] > 0)))
        quiet_bad = int(np.sum(~(mean[quiet] < 0)))
        plateau = bool(np.all(np.abs(mean[soft] - target[soft]) <= PLATEAU_DB))
        first = g.iloc[0]
        rows.append(
            {
                "point": int(point),
                **{u: float(first[u]) for u in BOUNDS},
                "loud_ok": loud_bad == 0,
                "quiet_ok": quiet_bad == 0,
                "plateau_ok": plateau,
                "violations": loud_bad + quiet_bad,
                "holds": loud_bad == 0 and quiet_bad == 0 and plateau,
            }
        )
    return pd.DataFrame(rows)


def run(
    out: str | Path | None = None,
    *,
    orders: Sequence[int] = ORDERS,
    stiffnesses: Sequence[float] = STIFFNESSES,
    grid: int = GRID,
    max_evaluations: int = MAX_EVALUATIONS,
    replicates: int = REPLICATES,
    t_end: float = T_END,
    dt: float = DT,
    threads: int | None = None,
    progress: bool = True,
) -> dict[int, Calibration]:
    """Fit the unknowns to Table I's L_beta per dominant order; write the tables, the
    figure and the report into ``out``.

    Parameters
    ----------
    out : str or pathlib.Path, optional
        Folder for ``clutch_calibration.csv`` (every point's predictions),
        ``clutch_calibration_unknowns.csv`` (the estimates, per order),
        ``clutch_calibration.md`` (:func:`report`) and ``clutch_calibration.png``
        (:func:`figure`); created if missing; None writes nothing.
    orders : sequence of int
        Dominant engine orders, each fitted on its own (default :data:`ORDERS`).
    stiffnesses : sequence of float
        Table I's stiffnesses fitted, N m/deg (default: all ten, :data:`STIFFNESSES`).
    grid : int
        Grid points per unknown (default :data:`GRID`).
    max_evaluations : int
        The refinement's objective evaluations (default :data:`MAX_EVALUATIONS`).
    replicates : int
        Runs per point and stiffness, at least 2 (default :data:`REPLICATES`).
    t_end, dt : float
        Run length and output step, s; L_beta over the second half.
    threads : int, optional
        C++ threads; default: CPUs.
    progress : bool
        Progress bars on a terminal's stderr.

    Returns
    -------
    dict
        Order -> :class:`gearcore.Calibration`.

    Raises
    ------
    ValueError
        If an order is not 1 or 2, a stiffness is not one of Table I's, or
        :func:`gearcore.calibrate` refuses its arguments.
    """
    import pandas as pd

    ks = [float(k) for k in stiffnesses]
    unknown = sorted(set(ks) - set(STIFFNESSES))
    if unknown or len(set(ks)) != len(ks):
        raise ValueError(
            f"stiffnesses must be distinct values of Table I {list(STIFFNESSES)}, got {ks!r}"
        )
    targets = [PAPER_TABLE_I_RESULTS[k][2] for k in ks]
    fits: dict[int, Calibration] = {}
    for order in orders:
        if order not in (1, 2):
            raise ValueError(f"orders must be 1 or 2, got {order!r}")
        window = (0.5 * t_end, t_end)
        fits[int(order)] = calibrate(
            functools.partial(_model, int(order)),
            BOUNDS,
            {"clutch_stiffness": ks},
            targets,
            metric=METRIC,
            metrics={"rattle": sweeps.rattle(**MESH, window=window)},
            t_end=t_end,
            dt=dt,
            log=list(BOUNDS),
            grid=grid,
            max_evaluations=max_evaluations,
            replicates=replicates,
            perturb=perturb.initial(velocity=INITIAL_VELOCITY),
            seed=SEED,
            threads=threads,
            progress=progress,
        )
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        pd.concat(
            [c.predictions.assign(order=o) for o, c in fits.items()], ignore_index=True
        ).to_csv(out / "clutch_calibration.csv", index=False)
        pd.concat([c.unknowns.assign(order=o) for o, c in fits.items()], ignore_index=True).to_csv(
            out / "clutch_calibration_unknowns.csv", index=False
        )
        (out / "clutch_calibration.md").write_text(report(fits), encoding="utf-8")
        figure(fits).savefig(out / "clutch_calibration.png", dpi=120)
    return fits


def figure(fits: dict[int, Calibration]) -> Any:
    """Table I against each order's calibrated model, L_beta over k_t.

    Parameters
    ----------
    fits : dict
        :func:`run`'s result.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per order.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        1, len(fits), figsize=(5.5 * len(fits), 4.2), layout="constrained", squeeze=False
    )
    for ax, (order, cal) in zip(axes[0], fits.items()):
        cal.plot_fit(ax=ax)
        ax.set_xscale("log")
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.set_xlabel("idle-stage stiffness k_t, N m/deg")
        ax.set_ylabel("L_beta, dB")
        est = ", ".join(f"{k} {v:.3g}" for k, v in cal.values.items())
        ax.set_title(f"order {order} dominant, calibrated: {est}", fontsize="small")
    return fig


def _fit_table(cal: Calibration, order: int) -> list[str]:
    lines = [
        "| k_t (N m/deg) | paper L_beta (dB) | calibrated model (dB, mean [95 % CI]) | "
        "residual (dB) | linear transmissibility |",
        "|---|---|---|---|---|",
    ]
    for _, r in cal.fit.sort_values("clutch_stiffness").iterrows():
        k = float(r["clutch_stiffness"])
        tr = linear_transmissibility(k, order)
        lines.append(
            f"| {k:g} | {r['target']:.2f} | {r['mean']:.2f} [{r['ci_low']:.2f}, "
            f"{r['ci_high']:.2f}] | {r['mean'] - r['target']:+.2f} | {tr:.2f} |"
        )
    return lines


def report(fits: dict[int, Calibration]) -> str:
    """The Markdown report: per order, the calibrated unknowns, the fit against Table I,
    the pattern search, and what the linear driveline says about it.

    Parameters
    ----------
    fits : dict
        :func:`run`'s result.

    Returns
    -------
    str
        The report.
    """
    lines = [
        "# Calibrating the pre-damper paper's unknowns against its Table I",
        "",
        "Least squares (`gearcore.calibrate`) of Table I's L_beta at "
        f"{len(next(iter(fits.values())).fit)} stiffnesses over the three "
        "values the paper does not give: the loose gear's drag torque `drag_coulomb` (N m), "
        "the dominant order's flywheel acceleration amplitude `acceleration` (rad/s²) and the "
        "pre-damper's loop height `hysteresis` (N m; friction ±H/2), each on a log scale "
        "within "
        + ", ".join(f"`{k}` {lo:g}–{hi:g}" for k, (lo, hi) in BOUNDS.items())
        + ". Every point is the mean of "
        f"{REPLICATES} replicates (the same perturbations at every point); "
        "the values below are **calibrated** (target: Table I's L_beta; method: a grid, "
        "then `scipy.optimize.least_squares`; σ unknown, estimated from the residuals).",
        "",
    ]
    for order, cal in fits.items():
        pat = pattern(cal.predictions)
        holds = pat[pat["holds"]]
        lines += [
            f"## Engine order {order} dominant",
            "",
            cal.to_markdown(),
            f"RMS residual at the estimate: {cal.rms_residual:.2f} dB over "
            f"{len(cal.fit)} stiffnesses ({len(cal.evaluations)} points evaluated, "
            f"{int(cal.evaluations['in_region'].sum())} inside the "
            f"{100 * cal.confidence:g} % region).",
            "",
            *_fit_table(cal, order),
            "",
        ]
        best = pat.sort_values(["violations", "point"]).iloc[0]
        if len(holds):
            lines.append(
                f"Table I's pattern holds at {len(holds)} of {len(pat)} evaluated points, "
                "e.g. " + ", ".join(f"`{u}` {holds.iloc[0][u]:.3g}" for u in BOUNDS) + "."
            )
        else:
            lines.append(
                f"Table I's pattern holds at none of the {len(pat)} evaluated points. The "
                f"nearest breaks the sign pattern at {int(best['violations'])} of {len(cal.fit)} "
                "stiffnesses ("
                + ", ".join(f"`{u}` {best[u]:.3g}" for u in BOUNDS)
                + f"; loud side {'kept' if best['loud_ok'] else 'broken'}, quiet side "
                f"{'kept' if best['quiet_ok'] else 'broken'}, plateau "
                f"{'kept' if best['plateau_ok'] else 'missed'})."
            )
        lines.append("")
    lines += _physics()
    return "\n".join(lines) + "\n"


#: How close (dB) a linear prediction of a Table I difference must come to count as
#: having it.
AGREE_DB = 5.0


def _verdict(t: dict[int, dict[float, float]]) -> str:
    """What the linear differences say about Table I's two, generated from the numbers."""
    paper_drop = TARGETS[STIFFNESSES.index(0.4)] - TARGETS[STIFFNESSES.index(0.5)]
    paper_level = TARGETS[STIFFNESSES.index(15.44)] - TARGETS[STIFFNESSES.index(0.5)]
    parts, both = [], []
    for o in (1, 2):
        drop = 20 * math.log10(t[o][0.4] / t[o][0.5])
        level = 20 * math.log10(t[o][15.44] / t[o][0.5])
        ok_drop, ok_level = abs(drop - paper_drop) <= AGREE_DB, abs(level - paper_level) <= AGREE_DB
        both.append(ok_drop and ok_level)
        parts.append(
            f"order {o} gives {drop:+.1f} dB ({'within' if ok_drop else 'not within'} "
            f"{AGREE_DB:g} dB of it) and {level:+.1f} dB ({'within' if ok_level else 'not within'})"
        )
    head = (
        f"Table I changes by {paper_drop:+.1f} dB from 0.5 to 0.4 N m/deg and by "
        f"{paper_level:+.1f} dB from 0.5 to 15.44 N m/deg; the linear driveline: "
        + "; ".join(parts)
        + ". "
    )
    if any(both):
        tail = "A linear driveline can have both differences at that order."
    else:
        tail = (
            "Neither order has both, and no choice of drag or excitation level changes "
            "these differences: only the pre-damper's friction (stuck: a rigid coupling; "
            "slipping: the ±T_f square wave) can, and the fit above measures how far it gets."
        )
    return head + tail


def _physics() -> list[str]:
    t = {o: {k: linear_transmissibility(k, o) for k in (0.4, 0.5, 15.44)} for o in (1, 2)}
    k_res = {
        o: units.to_nm_per_deg(
            driveline.resonance_stiffness(
                o * presets.PAPER_IDLE_SPEED, presets.PAPER_J1, presets.PAPER_J2
            )
        )
        for o in (1, 2)
    }

    def db(x: float) -> str:
        return f"{20 * math.log10(x):+.1f} dB"

    return [
        "## Why, in the linear driveline",
        "",
        "L_beta is 20 log10 of the gearbox input's RMS acceleration over the drag's threshold "
        "acceleration (times √2): drag and excitation level shift every row of Table I by the "
        "same number of dB as long as the pre-damper behaves linearly, so only the "
        "clutch's transmissibility shapes the pattern, and J1, J2 and the speed, which the "
        "paper gives, fix it. With the flywheel torque-driven, the input's acceleration is "
        "a rigid driveline's times 1/|1 − (ω/ω_n)²|, resonant at "
        f"{k_res[1]:.2f} N m/deg (order 1) and {k_res[2]:.2f} N m/deg (order 2):",
        "",
        "| order | 0.5 N m/deg | 0.4 N m/deg | 15.44 N m/deg | 0.4 against 0.5 | "
        "15.44 against 0.5 | Table I |",
        "|---|---|---|---|---|---|---|",
        *(
            f"| {o} | {t[o][0.5]:.2f} | {t[o][0.4]:.2f} | {t[o][15.44]:.2f} | "
            f"{db(t[o][0.4] / t[o][0.5])} | {db(t[o][15.44] / t[o][0.5])} | "
            f"{TARGETS[STIFFNESSES.index(0.4)] - TARGETS[STIFFNESSES.index(0.5)]:+.1f} dB, "
            f"{TARGETS[STIFFNESSES.index(15.44)] - TARGETS[STIFFNESSES.index(0.5)]:+.1f} dB |"
            for o in (1, 2)
        ),
        "",
        _verdict(t),
        "",
    ]
