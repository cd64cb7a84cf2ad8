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

import dataclasses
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
from gearcore.simulation.ensembles import ensemble
from gearcore.studies.clutch_stiffness import MESH, PAPER_TABLE_I_RESULTS

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "BOUNDS",
    "CHECK_REPLICATES",
    "CHECK_RTOLS",
    "GRID",
    "OrderFit",
    "MAX_EVALUATIONS",
    "ORDERS",
    "PLATEAU_DB",
    "REPLICATES",
    "check",
    "checked_points",
    "figure",
    "headline",
    "linear_transmissibility",
    "pattern",
    "plausibility",
    "report",
    "run",
    "table_i_arithmetic",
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
#: The fit's solver tolerance (gearcore.simulate's default).
RTOL = 1e-8
#: Run length and output step, s; L_beta over the second half.
T_END = 1.0
DT = 1e-4
#: The check: the estimate and the best point where the pattern holds run again with
#: :data:`CHECK_REPLICATES` replicates (the fit's among them) at each tolerance.
CHECK_RTOLS = (1e-6, 1e-8, 1e-10)
CHECK_REPLICATES = 4
#: The soft plateau's tolerance, dB (a choice: a third of the paper's 15 dB drop would be
#: 5 dB; 1.5 dB is what the paper's three softest values spread).
PLATEAU_DB = 1.5
#: Table I's stiffnesses (N m/deg) and L_beta (dB).
STIFFNESSES = tuple(sorted(PAPER_TABLE_I_RESULTS))
TARGETS = tuple(PAPER_TABLE_I_RESULTS[k][2] for k in STIFFNESSES)
METRIC = "rattle.l_beta"


@dataclasses.dataclass(frozen=True)
class OrderFit:
    """One dominant order's calibration and its check.

    Attributes
    ----------
    order : int
        The dominant engine order.
    calibration : gearcore.Calibration
        The fit.
    check : pandas.DataFrame
        :func:`check`'s table.
    """

    order: int
    calibration: Calibration
    check: pandas.DataFrame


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


def pattern(predictions: pandas.DataFrame, *, intervals: bool = False) -> pandas.DataFrame:
    """Which evaluated points reproduce Table I's pattern, and by how much each misses.

    Parameters
    ----------
    predictions : pandas.DataFrame
        :attr:`gearcore.Calibration.predictions` of this study's fit (or rows with the
        same columns: ``point``, the unknowns, ``clutch_stiffness``, ``target``,
        ``mean``, and with ``intervals`` ``ci_low``/``ci_high``).
    intervals : bool
        Judge the signs by the 95 % intervals (loud: ``ci_low > 0``; quiet:
        ``ci_high < 0``) instead of the means.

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
        low = g["ci_low"].to_numpy(float) if intervals else mean
        high = g["ci_high"].to_numpy(float) if intervals else mean
        loud_bad = int(np.sum(~(low[loud] > 0)))
        quiet_bad = int(np.sum(~(high[quiet] < 0)))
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
    check_rtols: Sequence[float] = CHECK_RTOLS,
    check_replicates: int = CHECK_REPLICATES,
    threads: int | None = None,
    progress: bool = True,
) -> dict[int, OrderFit]:
    """Fit the unknowns to Table I's L_beta per dominant order, check the points that
    matter at other tolerances with more replicates; write the tables, the figure and the
    report into ``out``.

    Parameters
    ----------
    out : str or pathlib.Path, optional
        Folder for ``clutch_calibration.csv`` (every point's predictions),
        ``clutch_calibration_unknowns.csv`` (the estimates, per order),
        ``clutch_calibration.md`` (:func:`report`), ``clutch_calibration_headline.md``
        (:func:`headline`) and ``clutch_calibration.png`` (:func:`figure`); created if
        missing; None writes nothing.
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
    check_rtols : sequence of float
        Tolerances of the check (default :data:`CHECK_RTOLS`; empty: no check).
    check_replicates : int
        Replicates of the check, at least 2 (default :data:`CHECK_REPLICATES`).
    threads : int, optional
        C++ threads; default: CPUs.
    progress : bool
        Progress bars on a terminal's stderr.

    Returns
    -------
    dict
        Order -> :class:`OrderFit` (the :class:`gearcore.Calibration` and :func:`check`'s
        table, written as ``clutch_calibration_check.csv``).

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
    fits: dict[int, OrderFit] = {}
    for order in orders:
        if order not in (1, 2):
            raise ValueError(f"orders must be 1 or 2, got {order!r}")
        window = (0.5 * t_end, t_end)
        cal = calibrate(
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
            rtol=RTOL,
            threads=threads,
            progress=progress,
        )
        fits[int(order)] = OrderFit(
            int(order),
            cal,
            check(
                cal,
                int(order),
                rtols=check_rtols,
                replicates=check_replicates,
                t_end=t_end,
                dt=dt,
                threads=threads,
                progress=progress,
            ),
        )
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        pd.concat(
            [f.calibration.predictions.assign(order=o) for o, f in fits.items()],
            ignore_index=True,
        ).to_csv(out / "clutch_calibration.csv", index=False)
        pd.concat(
            [f.calibration.unknowns.assign(order=o) for o, f in fits.items()],
            ignore_index=True,
        ).to_csv(out / "clutch_calibration_unknowns.csv", index=False)
        pd.concat(
            [f.check.assign(order=o) for o, f in fits.items()],
            ignore_index=True,
        ).to_csv(out / "clutch_calibration_check.csv", index=False)
        (out / "clutch_calibration.md").write_text(report(fits), encoding="utf-8")
        (out / "clutch_calibration_headline.md").write_text(headline(fits), encoding="utf-8")
        figure(fits).savefig(out / "clutch_calibration.png", dpi=120)
    return fits


def checked_points(cal: Calibration) -> dict[str, int]:
    """The points the check runs again: the estimate, and the pattern's best point (the
    lowest objective among those where it holds), if any.

    Parameters
    ----------
    cal : gearcore.Calibration
        One order's fit.

    Returns
    -------
    dict
        Role (``"estimate"``, ``"pattern"``, or ``"estimate and pattern"`` when they are
        one point) -> point.
    """
    roles = {"estimate": cal.best_point}
    pat = pattern(cal.predictions)
    holds = cal.evaluations[cal.evaluations["point"].isin(pat.loc[pat["holds"], "point"])]
    if len(holds):
        best = int(holds.loc[holds["objective"].idxmin(), "point"])
        if best == cal.best_point:  # one point, run once
            return {"estimate and pattern": best}
        roles["pattern"] = best
    return roles


def check(
    cal: Calibration,
    order: int,
    *,
    rtols: Sequence[float] = CHECK_RTOLS,
    replicates: int = CHECK_REPLICATES,
    t_end: float = T_END,
    dt: float = DT,
    threads: int | None = None,
    progress: bool = True,
) -> pandas.DataFrame:
    """Run the checked points (:func:`checked_points`) again at each tolerance with
    ``replicates`` replicates, the same seed (the fit's replicates among them).

    Parameters
    ----------
    cal : gearcore.Calibration
        One order's fit.
    order : int
        Its dominant engine order.
    rtols : sequence of float
        Tolerances.
    replicates : int
        Replicates per point and stiffness, at least 2.
    t_end, dt : float
        Run length and output step, s (the fit's).
    threads : int, optional
        C++ threads; default: CPUs.
    progress : bool
        Progress bars on a terminal's stderr.

    Returns
    -------
    pandas.DataFrame
        One row per role, tolerance and stiffness: ``role``, ``point``, the unknowns,
        ``rtol``, ``clutch_stiffness``, ``target``, ``mean``, ``ci_low``, ``ci_high``,
        ``n``.
    """
    import pandas as pd

    ks = list(cal.fit["clutch_stiffness"])
    targets = dict(zip(ks, cal.fit["target"]))
    roles = checked_points(cal)
    ev = cal.evaluations.set_index("point")
    designs = pd.DataFrame(
        [
            {**{u: float(ev.loc[point, u]) for u in BOUNDS}, "clutch_stiffness": k}
            for point in roles.values()
            for k in ks
        ]
    )
    window = (0.5 * t_end, t_end)
    frames = []
    for rtol in rtols:
        if not len(designs):
            break
        ens = ensemble(
            functools.partial(_model, int(order)),
            replicates,
            perturb=perturb.initial(velocity=INITIAL_VELOCITY),
            parameters=designs,
            grid=False,
            t_end=t_end,
            dt=dt,
            metrics={"rattle": sweeps.rattle(**MESH, window=window)},
            seed=SEED,
            rtol=float(rtol),
            threads=threads,
            progress=progress,
        )
        s = ens.summary()
        s = s[s["metric"] == METRIC].reset_index(drop=True)
        frame = designs.copy()
        frame.insert(0, "point", [p for p in roles.values() for _ in ks])
        frame.insert(0, "role", [r for r in roles for _ in ks])
        frame.insert(len(BOUNDS) + 2, "rtol", float(rtol))
        frame["target"] = [targets[k] for k in frame["clutch_stiffness"]]
        for col in ("mean", "ci_low", "ci_high", "n"):
            frame[col] = s[col].to_numpy(float)
        frames.append(frame)
    if not frames:
        return pd.DataFrame(
            columns=["role", "point", *BOUNDS, "rtol", "clutch_stiffness", "target", "mean"]
        )
    return pd.concat(frames, ignore_index=True)


#: The paper's stated values the pattern's parameters are held against: its hysteresis
#: (N m) and the firing order of its two-cylinder four-stroke engine (83.8 rad/s forcing
#: at 800 rpm).
PAPER_HYSTERESIS = 1.2
PAPER_FIRING_ORDER = 1
#: How far (relative) a fitted hysteresis may lie from a reading of the paper's and still
#: count as that reading.
HYSTERESIS_MATCH = 0.25


def plausibility(fit: OrderFit) -> str:
    """Where the pattern holds, what its parameters mean physically, generated from them:
    the drag, the excitation as a speed fluctuation (rpm peak-to-peak at the order), the
    loop height against both readings of the paper's hysteresis, and the order against
    the paper's engine.

    Parameters
    ----------
    fit : OrderFit
        One order's fit.

    Returns
    -------
    str
        A paragraph (Markdown); says so when the pattern holds nowhere.
    """
    cal = fit.calibration
    pat = pattern(cal.predictions)
    holds = pat[pat["holds"]]
    if not len(holds):
        return (
            f"No evaluated parameter set reproduces Table I's pattern at order {fit.order}: "
            "within these bounds no such region exists."
        )

    def span(name: str, scale: float = 1.0) -> str:
        lo, hi = scale * holds[name].min(), scale * holds[name].max()
        return f"{lo:.3g}" if math.isclose(lo, hi) else f"{lo:.3g}–{hi:.3g}"

    w = fit.order * presets.PAPER_IDLE_SPEED
    rpm_pp = 2.0 / w / units.rpm  # rad/s² of amplitude -> rpm peak-to-peak
    h = holds["hysteresis"]
    readings = {"loop height": PAPER_HYSTERESIS, "friction torque": 2 * PAPER_HYSTERESIS}
    matching = [
        name for name, value in readings.items() if (abs(h / value - 1.0) <= HYSTERESIS_MATCH).any()
    ]
    same_order = fit.order == PAPER_FIRING_ORDER
    consistent = same_order and bool(matching)
    hyst = (
        f"consistent with the paper's 1.2 N m read as {' or '.join(matching)}"
        if matching
        else f"{h.min() / PAPER_HYSTERESIS:.2g}–{h.max() / PAPER_HYSTERESIS:.2g} × the paper's "
        "1.2 N m read as loop height, matching neither reading (within "
        f"{100 * HYSTERESIS_MATCH:g} %)"
    )
    order_text = (
        "the paper's own firing order"
        if same_order
        else f"while the paper's engine, a two-cylinder four-stroke, fires at order "
        f"{PAPER_FIRING_ORDER} (its stated 83.8 rad/s forcing)"
    )
    return (
        f"Where the pattern holds at order {fit.order} ({len(holds)} of {len(pat)} points): "
        f"drag {span('drag_coulomb')} N m; excitation {span('acceleration')} rad/s², "
        f"{span('acceleration', rpm_pp)} rpm peak-to-peak at order {fit.order} and 800 rpm; "
        f"loop height {span('hysteresis')} N m, {hyst}; order {fit.order} dominant, "
        f"{order_text}. "
        + (
            "The set is physically plausible and consistent with what the paper states."
            if consistent
            else "A driveline can have these values, but they are not the paper's stated "
            "engine and hysteresis: Table I's pattern, not its values, is reproduced only by "
            "departing from them."
        )
    )


def table_i_arithmetic() -> pandas.DataFrame:
    """Table I read arithmetically: per row, ``beta_rms / RI`` and the L_beta its
    ``beta_rms`` gives, ``20 log10(√2 beta_rms)``, against the paper's L_beta; and the
    ``beta_rms`` the paper's L_beta implies.

    Returns
    -------
    pandas.DataFrame
        One row per k_t (N m/deg, ascending): ``ri``, ``beta_rms``, ``l_beta_db`` (the
        paper's), ``beta_over_ri``, ``l_beta_from_beta_db``, ``l_beta_difference_db``
        (paper − from beta) and ``beta_from_l_beta``.
    """
    import pandas as pd

    rows = []
    for k in STIFFNESSES:
        ri, beta, l_beta = PAPER_TABLE_I_RESULTS[k]
        from_beta = 20 * math.log10(math.sqrt(2) * beta)
        rows.append(
            {
                "k_t_nm_per_deg": k,
                "ri": ri,
                "beta_rms": beta,
                "l_beta_db": l_beta,
                "beta_over_ri": beta / ri,
                "l_beta_from_beta_db": from_beta,
                "l_beta_difference_db": l_beta - from_beta,
                "beta_from_l_beta": 10 ** (l_beta / 20) / math.sqrt(2),
            }
        )
    return pd.DataFrame(rows)


def _arithmetic_lines() -> list[str]:
    """Table I's internal arithmetic as a report section, every number computed."""
    t = table_i_arithmetic()
    ratio = t["beta_over_ri"]
    loud, quiet = t[t["k_t_nm_per_deg"] >= 0.5], t[t["k_t_nm_per_deg"] <= 0.4]
    spread = (ratio.max() - ratio.min()) / ratio.mean()
    worst = t.loc[t["l_beta_difference_db"].abs().idxmax()]
    lines = [
        "## Table I, read arithmetically",
        "",
        "| k_t (N m/deg) | RI | β_rms | L_beta (dB) | β_rms / RI | 20 log10(√2 β_rms) (dB) | "
        "difference (dB) |",
        "|---|---|---|---|---|---|---|",
        *(
            f"| {r.k_t_nm_per_deg:g} | {r.ri:g} | {r.beta_rms:g} | {r.l_beta_db:g} | "
            f"{r.beta_over_ri:.4f} | {r.l_beta_from_beta_db:.2f} | "
            f"{r.l_beta_difference_db:+.2f} |"
            for r in t.itertuples()
        ),
        "",
        f"β_rms / RI stays within {ratio.min():.3f}–{ratio.max():.3f} (±{50 * spread:.0f} % "
        f"about {ratio.mean():.3f}) over all ten rows, while RI changes "
        f"{loud['ri'].mean() / quiet['ri'].mean():.1f}× between the rattling rows (k_t ≥ 0.5) "
        "and the quiet ones (k_t ≤ 0.4). β_rms is the input gear's acceleration over the "
        "threshold; the loose gear's acceleration, dominated by impacts when it rattles "
        "and by the drag when it does not, would not keep a fixed ratio to it. The paper's "
        "RI therefore reads as the input gear's acceleration over a reference that does "
        "not change with k_t, although the paper defines it as the unloaded (loose) gear's "
        "over the flywheel's, which is what this study and gearcore compute.",
        "",
        f"L_beta = 20 log10(√2 β_rms) reproduces the paper's L_beta to within "
        f"{abs(worst.l_beta_difference_db):.2f} dB (largest at {worst.k_t_nm_per_deg:g} "
        f"N m/deg: its {worst.l_beta_db:g} dB implies β_rms {worst.beta_from_l_beta:.3f}, "
        f"against the {worst.beta_rms:g} printed).",
        "",
    ]
    return lines


def _check_summary(table: pandas.DataFrame) -> str:
    """The check of the pattern's point in a clause: at how many tolerances it holds."""
    g = table[table["role"].str.contains("pattern")] if len(table) else table
    if not len(g):
        return ""
    by_mean = by_ci = 0
    rtols = list(dict.fromkeys(g["rtol"]))
    for rtol in rtols:
        rows = g[g["rtol"] == rtol].assign(point=0)
        by_mean += bool(pattern(rows).iloc[0]["holds"])
        by_ci += bool(pattern(rows, intervals=True).iloc[0]["holds"])
    return (
        f"; the pattern's best point, rerun with {int(g['n'].max())} replicates at rtol "
        + ", ".join(f"{r:g}" for r in rtols)
        + f", holds by the means at {by_mean} and by the 95 % intervals at {by_ci} of "
        f"{len(rtols)} tolerances"
    )


def _check_lines(table: pandas.DataFrame) -> list[str]:
    """The check as Markdown: per role and tolerance, the pattern by means and intervals."""
    if not len(table):
        return []
    lines = [
        "| point | rtol | pattern by means | by 95 % intervals | L_beta at 0.4 (dB) | "
        "at 0.5 (dB) | replicates |",
        "|---|---|---|---|---|---|---|",
    ]
    for (role, rtol), g in table.groupby(["role", "rtol"], sort=False):
        # One "point" per (role, rtol) so that pattern() judges each run on its own.
        by_mean = pattern(g.assign(point=0)).iloc[0]
        by_ci = pattern(g.assign(point=0), intervals=True).iloc[0]
        at = g.set_index("clutch_stiffness")

        def cell(k: float, at: pandas.DataFrame = at) -> str:
            if k not in at.index:
                return "—"
            r = at.loc[k]
            return f"{r['mean']:.2f} [{r['ci_low']:.2f}, {r['ci_high']:.2f}]"

        lines.append(
            f"| {role} ({', '.join(f'{u} {g.iloc[0][u]:.3g}' for u in BOUNDS)}) | {rtol:g} | "
            f"{'holds' if by_mean['holds'] else f'{by_mean.violations} sign breaks'} | "
            f"{'holds' if by_ci['holds'] else f'{by_ci.violations} sign breaks'} | "
            f"{cell(0.4)} | {cell(0.5)} | {int(g['n'].min())} |"
        )
    return lines


def figure(fits: dict[int, OrderFit]) -> Any:
    """Table I against each order's calibrated model, L_beta over k_t.

    Parameters
    ----------
    fits : dict
        :func:`run`'s result (order -> :class:`OrderFit`).

    Returns
    -------
    matplotlib.figure.Figure
        One panel per order.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        1, len(fits), figsize=(5.5 * len(fits), 4.2), layout="constrained", squeeze=False
    )
    for ax, (order, fit) in zip(axes[0], fits.items()):
        cal = fit.calibration
        cal.plot_fit(ax=ax)
        ax.set_xscale("log")
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.set_xlabel("idle-stage stiffness k_t, N m/deg")
        ax.set_ylabel("L_beta, dB")
        est = ", ".join(f"{k} {v:.3g}" for k, v in cal.values.items())
        ax.set_title(f"order {order} dominant, calibrated: {est}", fontsize="small")
    return fig


def headline(fits: dict[int, OrderFit]) -> str:
    """One paragraph: per order, the calibrated unknowns, the misfit, and whether any
    evaluated point reproduces Table I's pattern.

    Parameters
    ----------
    fits : dict
        :func:`run`'s result (order -> :class:`OrderFit`).

    Returns
    -------
    str
        The paragraph (Markdown), ending in a newline.
    """
    parts = []
    for order, fit in fits.items():
        cal = fit.calibration
        pat = pattern(cal.predictions)
        est = ", ".join(f"{u} {cal.values[u]:.3g}" for u in BOUNDS)
        parts.append(
            f"order {order} dominant: calibrated {est} (N m, rad/s², N m), RMS residual "
            f"{cal.rms_residual:.2f} dB over {len(cal.fit)} stiffnesses; Table I's pattern "
            f"holds at {int(pat['holds'].sum())} of {len(pat)} evaluated points "
            f"(fewest sign breaks: {int(pat['violations'].min())})" + _check_summary(fit.check)
        )
    t = {o: {k: linear_transmissibility(k, o) for k in (0.4, 0.5, 15.44)} for o in (1, 2)}
    return (
        f"Calibration against Table I's L_beta ({REPLICATES} replicates per point; "
        "drag, excitation level and loop height unknown): "
        + "; ".join(parts)
        + ". "
        + " ".join(plausibility(fit) for fit in fits.values())
        + " "
        + _verdict(t)
        + "\n"
    )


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


def report(fits: dict[int, OrderFit]) -> str:
    """The Markdown report: per order, the calibrated unknowns, the fit against Table I,
    the pattern search, and what the linear driveline says about it.

    Parameters
    ----------
    fits : dict
        :func:`run`'s result (order -> :class:`OrderFit`).

    Returns
    -------
    str
        The report.
    """
    lines = [
        "# Calibrating the pre-damper paper's unknowns against its Table I",
        "",
        "Least squares (`gearcore.calibrate`) of Table I's L_beta at "
        f"{len(next(iter(fits.values())).calibration.fit)} stiffnesses over the three "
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
    for order, fit in fits.items():
        cal = fit.calibration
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
        lines += [plausibility(fit), ""]
        if len(fit.check):
            lines += [
                f"Checked with {int(fit.check['n'].max())} replicates (the fit's among them) "
                "at each tolerance:",
                "",
                *_check_lines(fit.check),
                "",
            ]
    lines += _physics()
    lines += _arithmetic_lines()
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
