"""The idle-rattle map: which idle-stage stiffness is quiet, at which excitation.

The clutch pre-damper paper (*Design and Analysis of Clutch Pre Damper to Reduce Neural
Gear Rattle in Automotive Driveline*) asks which idle-stage stiffness k_t makes neutral
rattle go away, and answers with single readings at one excitation its text does not
give. This study maps the answer instead: the rattle criteria over k_t × the dominant
engine order's flywheel acceleration amplitude (the excitation level), under both
readings of the paper's "hysteresis 1.2 N m" (loop height: friction ±0.6 N m; friction
torque: ±1.2 N m), on the driveline of :func:`gearcore.presets.neutral_rattle`.

Criteria, each over the steady second half of the run and as a mean with its 95 % interval
over :data:`REPLICATES` perturbed replicates (a rattling driveline is chaotic):

* ``L_beta`` (dB) of the paper: above 0 dB rattle is expected. It is calibrated on a
  sinusoid; for the square wave a slipping pre-damper's friction sends into the gearbox it
  reads high.
* ``beta_peak``, the largest ``|beta(t)|`` on the output samples: below 1 the driving
  gear never decelerates faster than drag decelerates the loose gear, so the loose gear
  cannot leave its flank, whatever the waveform. A sufficient condition for quiet.
* impacts per second faster than 1 mm/s on the line of action, and the share of the time
  in free flight: what rattles, counted; and the impacts' approach kinetic energy
  ``½ m_eff v²`` and momentum ``m_eff v`` per second (``m_eff`` the mesh's effective mass
  on the line of action): how hard it rattles;
* a radiated-noise proxy, ``noise_db``: the loose gear's tangential acceleration level in
  :data:`NOISE_BAND` (dB re 1 µm/s², :func:`gearcore.metrics.band_level`) — for
  comparing cells sampled alike, not a sound pressure level.

The map's lines: ``L_beta = 0``; the *friction floor*, the L_beta of the friction square
wave alone, ``beta_f = T_f / (J2e a_th)`` (``T_f`` the pre-damper's friction torque,
``J2e`` the gearbox side's inertia with the loose gear in contact, ``a_th`` the rattle
threshold acceleration): while the pre-damper slips, L_beta cannot read below it however
soft the spring; ``beta_peak = 1``; and the idle-stage stiffnesses at which engine orders
1 and 2 are resonant (free-free, ``ω² J1 J2 / (J1 + J2)``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import presets, units
from gearcore.dynamics import driveline
from gearcore.results import metrics
from gearcore.simulation import perturb, sweeps
from gearcore.simulation.ensembles import ensemble
from gearcore.studies.clutch_stiffness import MESH

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "ACCELERATIONS",
    "DOMINANT_ORDER",
    "IMPACT_RATE",
    "READINGS",
    "REPLICATES",
    "RTOL",
    "STIFFNESSES",
    "TRACE_CASES",
    "beta_traces",
    "boundary_cells",
    "figure",
    "friction_floor",
    "headline",
    "quiet_limits",
    "report",
    "resonant_stiffnesses",
    "run",
]

#: Idle-stage stiffnesses k_t, N m/deg: 10 log-spaced from the paper's softest (0.1) to
#: its conventional clutch (15.44).
STIFFNESSES = tuple(float(k) for k in np.geomspace(0.1, 15.44, 10))
#: Flywheel angular acceleration amplitudes of the dominant order, rad/s² (the preset's
#: default is 300; 150 rad/s² at order 2 is about 17 rpm peak-to-peak at 800 rpm).
ACCELERATIONS = (50.0, 100.0, 150.0, 225.0, 300.0)
#: The dominant engine order (order 1 at 0.3 of it).
DOMINANT_ORDER = 2
#: The two readings of the paper's hysteresis: (label, ``hysteresis_reading``).
READINGS = (("loop height", "loop_height"), ("friction torque", "friction"))
#: Replicates per map cell.
REPLICATES = 3
#: The replicates' seed and initial velocity perturbation (rad/s), as the clutch study's.
SEED = 2026
INITIAL_VELOCITY = 1e-6
#: Impacts per second above which a cell counts as rattling by impacts (a choice, not the
#: paper's: it gives no impact criterion).
IMPACT_RATE = 1.0
#: The paper's Figs. 5-7 as beta(t) traces: (k_t in N m/deg, what the paper shows), at
#: engine order 1 dominant (the paper's forcing) and :data:`TRACE_ACCELERATION`.
TRACE_CASES = (
    (0.54, "k_t 0.54 N m/deg, the order-1 resonance (the paper's Fig. 5: resonance)"),
    (0.5, "k_t 0.5 N m/deg (the paper's Fig. 6: beating)"),
    (15.44, "k_t 15.44 N m/deg, the conventional clutch (the paper's Fig. 7: rattle)"),
)
#: rad/s²: the preset's and the clutch study's excitation.
TRACE_ACCELERATION = 300.0
#: The map's solver tolerance (gearcore.simulate's default) and the tolerances of the
#: check: the cells at the answer's limits run again at each, with the same replicates.
RTOL = 1e-8
CHECK_RTOLS = (1e-6, 1e-10)
#: Run length and output step, s; the criteria use the second half.
T_END = 1.5
DT = 1e-4
#: The criteria: the study's column -> the ensemble's.
CRITERIA = {
    "l_beta_db": "rattle.l_beta",
    "beta_rms": "rattle.beta_rms",
    "input_peak_acceleration": "peak",
    "impacts_per_s": "rattle.impacts_per_s",
    "free_flight_fraction": "rattle.free_flight_fraction",
    "impact_energy_per_s": "rattle.impact_energy_per_s",
    "impact_impulse_per_s": "rattle.impact_impulse_per_s",
    "noise_db": "noise",
}
#: The radiated-noise proxy: the loose gear's tangential acceleration level in this band,
#: Hz (rattle is heard between about 500 Hz and 5 kHz; the top edge stays at 0.4 of the
#: 10 kHz output rate), dB re NOISE_REFERENCE m/s².
NOISE_BAND = (500.0, 4000.0)
NOISE_REFERENCE = 1e-6


@dataclasses.dataclass(frozen=True)
class _NoiseLevel:
    """The map's noise proxy for one run (module level: it pickles)."""

    window: tuple[float, float]

    def __call__(self, sol: Any) -> float:
        return metrics.band_level(
            sol,
            "loose",
            band=NOISE_BAND,
            window=self.window,
            radius=presets.R_LOOSE,
            reference=NOISE_REFERENCE,
        )


def _model(reading: str, hysteresis_reading: str, k_t_nm_per_deg: float, acceleration: float):
    """One cell of the map (module level: it pickles); ``reading`` is the label."""
    return presets.neutral_rattle(
        clutch_stiffness=float(k_t_nm_per_deg),
        dominant_order=DOMINANT_ORDER,
        acceleration=float(acceleration),
        hysteresis_reading=str(hysteresis_reading),
    )


def friction_floor(hysteresis_reading: str = "loop_height") -> dict[str, float]:
    """The L_beta a slipping pre-damper's friction alone gives: its friction torque as a
    ±T_f square wave on the gearbox side, whatever the spring.

    Parameters
    ----------
    hysteresis_reading : {"loop_height", "friction"}
        The reading of the paper's hysteresis (:func:`gearcore.presets.neutral_rattle`).

    Returns
    -------
    dict
        ``friction_torque`` T_f (N m), ``gearbox_inertia`` J2e = J2 + I4 (R3/R4)² (kg m²,
        the loose gear in contact), ``threshold_acceleration`` a_th = T_d R4 / (I4 R3)
        (rad/s², the drag torque T_d at the nominal speed), ``beta`` = T_f / (J2e a_th)
        and ``l_beta_db`` = 20 log10(beta √2) (a square wave's RMS is its amplitude).
    """
    m = presets.neutral_rattle(hysteresis_reading=hysteresis_reading)
    clutch = m.parameters("clutch")
    if clutch["hysteresis_reading"] not in ("loop_height", "friction"):
        raise ValueError(
            f"hysteresis_reading must be loop_height or friction, got {hysteresis_reading!r}"
        )
    # The idle stage's hysteresis H (a float here): T_f = H/2 read as the loop height, H as
    # the friction torque (Model.add_clutch_damper).
    friction = float(clutch["hysteresis"]) * (
        0.5 if clutch["hysteresis_reading"] == "loop_height" else 1.0
    )
    loose = m.inertia("loose")
    j2e = m.inertia("input") + loose * (presets.R_INPUT / presets.R_LOOSE) ** 2
    threshold = m.nominal_drag_torque("loose") * presets.R_LOOSE / (loose * presets.R_INPUT)
    beta = friction / (j2e * threshold)
    return {
        "friction_torque": friction,
        "gearbox_inertia": j2e,
        "threshold_acceleration": threshold,
        "beta": beta,
        "l_beta_db": 20 * math.log10(beta * math.sqrt(2)),
    }


def resonant_stiffnesses(orders: Sequence[int] = (1, 2)) -> dict[int, float]:
    """The idle-stage stiffness (N m/deg) at which each engine order is resonant, the
    flywheel and the gearbox input free-free: ``k = (n ω)² J1 J2 / (J1 + J2)``.

    Parameters
    ----------
    orders : sequence of int
        Engine orders.

    Returns
    -------
    dict
        Order -> stiffness, N m/deg.
    """
    w = presets.PAPER_IDLE_SPEED
    return {
        n: units.to_nm_per_deg(
            driveline.resonance_stiffness(n * w, presets.PAPER_J1, presets.PAPER_J2)
        )
        for n in orders
    }


def _threshold_gain() -> float:
    """beta per rad/s² of the driving gear: I4 R3 / (T_d R4)."""
    return 1.0 / friction_floor()["threshold_acceleration"]


def run(
    out: str | Path | None = None,
    *,
    stiffnesses: Sequence[float] = STIFFNESSES,
    accelerations: Sequence[float] = ACCELERATIONS,
    readings: Sequence[tuple[str, str]] = READINGS,
    replicates: int = REPLICATES,
    t_end: float = T_END,
    dt: float = DT,
    seed: int = SEED,
    check_rtols: Sequence[float] = CHECK_RTOLS,
    threads: int | None = None,
    progress: bool = True,
) -> pandas.DataFrame:
    """Map the rattle criteria over idle-stage stiffness × excitation level; write the
    table, the figure and the report into ``out``.

    Parameters
    ----------
    out : str or pathlib.Path, optional
        Folder for ``clutch_map.csv`` (the returned table), ``clutch_map_limits.csv``
        (:func:`quiet_limits`), ``clutch_map.md`` (the report), ``clutch_map_headline.md``
        (:func:`headline`), ``clutch_map.png`` and ``clutch_beta.png``
        (:func:`beta_traces`);
        created if missing; None writes nothing.
    stiffnesses : sequence of float
        Idle-stage stiffnesses k_t, N m/deg (default :data:`STIFFNESSES`).
    accelerations : sequence of float
        Flywheel acceleration amplitudes of the dominant order, rad/s² (default
        :data:`ACCELERATIONS`).
    readings : sequence of (str, str)
        ``(label, hysteresis_reading)`` pairs (default :data:`READINGS`).
    replicates : int
        Runs per cell, at least 2 (default :data:`REPLICATES`).
    t_end, dt : float
        Run length and output step, s; the criteria use the second half.
    seed : int
        Seed of the replicates' perturbations.
    check_rtols : sequence of float
        Tolerances at which the cells at the answer's limits (:func:`boundary_cells`) run
        again, with the same replicates (default :data:`CHECK_RTOLS`; empty: no check).
        The map itself runs at :data:`RTOL`.
    threads : int, optional
        Simulations run concurrently in C++ threads; default: CPUs.
    progress : bool, default True
        A progress bar on a terminal's stderr.

    Returns
    -------
    pandas.DataFrame
        One row per (reading, k_t, acceleration): ``reading``, ``hysteresis_reading``,
        ``k_t_nm_per_deg``, ``acceleration_rad_s2``, ``replicates`` (runs that
        succeeded), and the mean with ``_ci_low``/``_ci_high`` (95 %) of ``l_beta_db``
        (dB), ``beta_rms``, ``beta_peak`` (dimensionless), ``impacts_per_s`` (1/s),
        ``free_flight_fraction``, ``impact_energy_per_s`` (W: the impacts' approach
        kinetic energy per second), ``impact_impulse_per_s`` (N: their approach
        momentum per second, on the line of action) and ``noise_db`` (dB, the noise
        proxy); ``quiet_by_l_beta``, ``quiet_by_beta_peak``,
        ``quiet_by_impacts`` (the interval's upper end below 0 dB, below 1, below
        :data:`IMPACT_RATE`). ``attrs`` holds ``friction_floor`` (per reading),
        ``resonances``, ``limits`` (:func:`quiet_limits`) and ``tolerance`` (the check:
        one row per checked cell and tolerance, with its verdicts; written as
        ``clutch_map_tolerance.csv``) with ``limits_changed`` (answer entries that differ
        when the checked cells take each tolerance's verdicts).

    Raises
    ------
    ValueError
        If ``replicates`` is below 2, the grids repeat or are empty, or a model refuses
        its arguments.
    """
    import pandas as pd

    ks = [float(k) for k in stiffnesses]
    accs = [float(a) for a in accelerations]
    for name, values in (("stiffnesses", ks), ("accelerations", accs)):
        if not values or len(set(values)) != len(values):
            raise ValueError(f"{name} must be distinct values, got {values!r}")
    readings = [(str(label), str(reading)) for label, reading in readings]
    if not readings or len({r[0] for r in readings}) != len(readings):
        raise ValueError(f"readings must have distinct labels, got {readings!r}")
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)
    designs = pd.DataFrame(
        [(label, reading, k, a) for label, reading in readings for k in ks for a in accs],
        columns=["reading", "hysteresis_reading", "k_t_nm_per_deg", "acceleration"],
    )
    window = (0.5 * t_end, t_end)

    def cells(chosen: pandas.DataFrame, rtol: float) -> pandas.DataFrame:
        ens = ensemble(
            _model,
            replicates,
            perturb=perturb.initial(velocity=INITIAL_VELOCITY),
            parameters=chosen.reset_index(drop=True),
            t_end=t_end,
            dt=dt,
            metrics={
                "rattle": sweeps.rattle(**MESH, window=window),
                "peak": sweeps.peak("input", window=window),
                "noise": _NoiseLevel(window),
            },
            seed=seed,
            rtol=rtol,
            threads=threads,
            progress=progress,
        )
        return _table(ens.summary(), chosen.reset_index(drop=True)).set_index(chosen.index)

    df = cells(designs, RTOL)
    df.attrs["friction_floor"] = {label: friction_floor(reading) for label, reading in readings}
    df.attrs["resonances"] = resonant_stiffnesses()
    df.attrs["window"] = window
    df.attrs["replicates"] = replicates
    limits = quiet_limits(df)
    df.attrs["limits"] = limits
    checked = boundary_cells(df)
    rows, changed = [], {}
    for rtol in sorted({float(r) for r in check_rtols} - {RTOL}, reverse=True):
        again = cells(designs.loc[checked], rtol)
        again.insert(0, "rtol", rtol)
        rows.append(again)
        swapped = df.copy()
        for verdict in VERDICTS:
            swapped.loc[checked, verdict] = again[verdict].to_numpy()
        changed[rtol] = _changed_entries(limits, quiet_limits(swapped))
    tolerance = pd.concat(rows) if rows else df.iloc[:0].assign(rtol=[])
    for verdict in VERDICTS:
        tolerance[f"{verdict}_kept"] = tolerance[verdict].to_numpy(bool) == df.loc[
            tolerance.index, verdict
        ].to_numpy(bool)
    df.attrs["tolerance"] = tolerance
    df.attrs["limits_changed"] = changed
    df.attrs["rtol"] = RTOL
    if out is not None:
        out = Path(out)
        df.to_csv(out / "clutch_map.csv", index=False)
        limits.to_csv(out / "clutch_map_limits.csv", index=False)
        tolerance.to_csv(out / "clutch_map_tolerance.csv", index_label="cell")
        (out / "clutch_map.md").write_text(report(df), encoding="utf-8")
        (out / "clutch_map_headline.md").write_text(headline(df), encoding="utf-8")
        figure(df).savefig(out / "clutch_map.png", dpi=120)
        beta_traces(t_end=max(t_end, 1.0), dt=dt).savefig(out / "clutch_beta.png", dpi=120)
    return df


def _table(summary: pandas.DataFrame, designs: pandas.DataFrame) -> pandas.DataFrame:
    """One row per design with each criterion's mean and interval."""
    df = designs.rename(columns={"acceleration": "acceleration_rad_s2"}).copy()
    gain = _threshold_gain()
    for column, metric in CRITERIA.items():
        rows = summary[summary.metric == metric].set_index("design").reindex(df.index)
        scale = gain if column == "input_peak_acceleration" else 1.0
        name = "beta_peak" if column == "input_peak_acceleration" else column
        df[name] = rows["mean"].to_numpy() * scale
        df[f"{name}_ci_low"] = rows["ci_low"].to_numpy() * scale
        df[f"{name}_ci_high"] = rows["ci_high"].to_numpy() * scale
        if column == "l_beta_db":
            df["replicates"] = rows["n"].to_numpy()
    df["quiet_by_l_beta"] = df["l_beta_db_ci_high"] < 0.0
    df["quiet_by_beta_peak"] = df["beta_peak_ci_high"] < 1.0
    df["quiet_by_impacts"] = df["impacts_per_s_ci_high"] < IMPACT_RATE
    return df


VERDICTS = ("quiet_by_l_beta", "quiet_by_beta_peak", "quiet_by_impacts")


def boundary_cells(df: pandas.DataFrame) -> list[Any]:
    """The cells that decide the answer: in each row of the map (a reading and an
    excitation, k_t increasing), for each criterion, the last cell of the quiet run from
    the softest k_t and the first cell after it.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`run` returns.

    Returns
    -------
    list
        Index labels of ``df``, in order.
    """
    chosen: set[Any] = set()
    for _, row in df.groupby(["reading", "acceleration_rad_s2"], sort=False):
        row = row.sort_values("k_t_nm_per_deg")
        for verdict in VERDICTS:
            quiet = row[verdict].to_numpy(bool)
            first_loud = int(np.argmin(quiet)) if not quiet.all() else len(quiet)
            for i in (first_loud - 1, first_loud):
                if 0 <= i < len(row):
                    chosen.add(row.index[i])
    return sorted(chosen)


def _changed_entries(before: pandas.DataFrame, after: pandas.DataFrame) -> int:
    """Entries of two answer tables that differ (NaN equal to NaN)."""
    columns = [c for c in before.columns if c.startswith("quiet_up_to_")]
    a, b = before[columns].to_numpy(float), after[columns].to_numpy(float)
    return int(np.sum(~((a == b) | (np.isnan(a) & np.isnan(b)))))


def quiet_limits(df: pandas.DataFrame) -> pandas.DataFrame:
    """The map's answer: per reading and excitation, the stiffest k_t up to which every
    softer k_t of the map is quiet, by each criterion.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`run` returns.

    Returns
    -------
    pandas.DataFrame
        ``reading``, ``acceleration_rad_s2`` and, per criterion (``l_beta``,
        ``beta_peak``, ``impacts``), ``quiet_up_to_<criterion>``: k_t in N m/deg, NaN
        when even the softest is not quiet.
    """
    import pandas as pd

    rows = []
    for (reading, acc), cell in df.groupby(["reading", "acceleration_rad_s2"], sort=False):
        cell = cell.sort_values("k_t_nm_per_deg")
        row: dict[str, Any] = {"reading": reading, "acceleration_rad_s2": acc}
        for criterion in ("l_beta", "beta_peak", "impacts"):
            quiet = cell[f"quiet_by_{criterion}"].to_numpy()
            run_length = int(np.argmin(quiet)) if not quiet.all() else len(quiet)
            row[f"quiet_up_to_{criterion}"] = (
                float(cell["k_t_nm_per_deg"].iloc[run_length - 1]) if run_length else math.nan
            )
        rows.append(row)
    return pd.DataFrame(rows)


def figure(df: pandas.DataFrame):
    """The map: mean L_beta over k_t × excitation, one panel per reading, with the lines
    of the module docstring. Returns the Figure.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`run` returns (with its ``attrs``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from gearcore.plotting import plot_map

    labels = list(dict.fromkeys(df["reading"]))
    fig, axes = plt.subplots(
        1, len(labels), figsize=(6.5 * len(labels), 5.0), layout="constrained", squeeze=False
    )
    for ax, label in zip(axes[0], labels):
        sub = df[df.reading == label]
        plot_map(
            sub,
            "k_t_nm_per_deg",
            "acceleration_rad_s2",
            "l_beta_db",
            logx=True,
            label="L_beta [dB] (mean)",
            contour=0.0,
            ax=ax,
        )

        def grid(column: str, sub=sub):
            return sub.pivot_table(
                index="acceleration_rad_s2", columns="k_t_nm_per_deg", values=column
            )

        lbeta, peak = grid("l_beta_db"), grid("beta_peak")
        x, y = lbeta.columns.to_numpy(), lbeta.index.to_numpy()
        floor = df.attrs["friction_floor"][label]["l_beta_db"]
        if lbeta.shape[0] > 1 and lbeta.shape[1] > 1:
            ax.contour(x, y, lbeta.to_numpy(), levels=[floor], colors="white", linestyles="--")
            ax.contour(x, y, peak.to_numpy(), levels=[1.0], colors="black", linestyles=":")
        for order, k in df.attrs["resonances"].items():
            if x.min() <= k <= x.max():
                ax.axvline(k, color="grey", lw=0.8)
                ax.annotate(
                    f"order {order} resonant",
                    (k, 1.0),
                    xycoords=("data", "axes fraction"),
                    xytext=(3, -12),
                    textcoords="offset points",
                    fontsize="small",
                    color="grey",
                )
        ax.set_title(
            f"hysteresis as {label}: white L_beta = 0 dB, dashed friction floor "
            f"{floor:+.1f} dB, dotted beta_peak = 1",
            fontsize="small",
        )
        ax.set_xlabel("idle-stage stiffness k_t [N m/deg]")
        ax.set_ylabel(f"order-{DOMINANT_ORDER} flywheel acceleration amplitude [rad/s²]")
    return fig


def beta_traces(
    *,
    cases: Sequence[tuple[float, str]] = TRACE_CASES,
    acceleration: float = TRACE_ACCELERATION,
    t_end: float = 2.0,
    dt: float = DT,
):
    """The paper's Figs. 5-7 as beta(t) over the second half of one unperturbed run each,
    engine order 1 dominant, with the rattle threshold beta = ±1. Returns the Figure.

    Parameters
    ----------
    cases : sequence of (float, str)
        ``(k_t in N m/deg, title)`` per panel (default :data:`TRACE_CASES`).
    acceleration : float
        Flywheel acceleration amplitude of engine order 1, rad/s².
    t_end, dt : float
        Run length and output step, s.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per case: beta (dimensionless) against time (s).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from gearcore.results.metrics import rattle
    from gearcore.simulation.run import simulate

    fig, axes = plt.subplots(
        len(cases), 1, figsize=(8.0, 2.4 * len(cases)), layout="constrained", sharex=True
    )
    for ax, (k_t, title) in zip(np.atleast_1d(axes), cases):
        m = presets.neutral_rattle(
            clutch_stiffness=float(k_t), dominant_order=1, acceleration=float(acceleration)
        )
        sol = simulate(m, t_end=t_end, dt=dt)
        r = rattle(sol, window=(0.5 * t_end, t_end), **MESH)
        ax.plot(r.t, r.beta, lw=0.6)
        for level in (-1.0, 1.0):
            ax.axhline(level, color="grey", ls="--", lw=0.8)
        ax.set_ylabel("beta [-]")
        ax.set_title(f"{title}; L_beta {r.l_beta:+.1f} dB", fontsize="small")
        ax.grid(True, lw=0.4, alpha=0.6)
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    return fig


def _limit_text(value: float) -> str:
    return "none of the map" if math.isnan(value) else f"k_t ≤ {value:.3g} N m/deg"


def _limits_table(limits: pandas.DataFrame) -> list[str]:
    lines = [
        "| hysteresis as | acceleration [rad/s²] | quiet by L_beta | by beta_peak | by impacts |",
        "|---|---|---|---|---|",
    ]
    for row in limits.itertuples(index=False):
        lines.append(
            f"| {row.reading} | {row.acceleration_rad_s2:g} | "
            f"{_limit_text(row.quiet_up_to_l_beta)} | {_limit_text(row.quiet_up_to_beta_peak)} "
            f"| {_limit_text(row.quiet_up_to_impacts)} |"
        )
    return lines


def _disagreements(df: pandas.DataFrame) -> int:
    """Cells where L_beta reads rattle (above 0 dB) and fewer than IMPACT_RATE impacts
    per second happen."""
    return int(((df.l_beta_db_ci_low > 0) & df.quiet_by_impacts).sum())


def headline(df: pandas.DataFrame) -> str:
    """The paragraph the README quotes: the map's answer and where L_beta misleads.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`run` returns (with its ``attrs``).

    Returns
    -------
    str
        Markdown.
    """
    floors = ", ".join(
        f"{label} {f['l_beta_db']:+.2f} dB" for label, f in df.attrs["friction_floor"].items()
    )
    lines = [
        f"Rattle map ({len(df)} cells × {df.attrs['replicates']} replicates, engine order "
        f"{DOMINANT_ORDER} dominant; quiet = the 95 % interval below the limit): the "
        "stiffest idle stage up to which every softer one of the map is quiet.",
        "",
        *_limits_table(df.attrs["limits"]),
        "",
        f"L_beta reads rattle where fewer than {IMPACT_RATE:g} impact per second happen in "
        f"{_disagreements(df)} of {len(df)} cells: a slipping pre-damper's friction square "
        f"wave keeps L_beta above its friction floor ({floors}) with no impact at all.",
        "",
    ]
    text = _tolerance_text(df)
    if text:
        lines += [text, ""]
    return "\n".join(lines)


def _tolerance_text(df: pandas.DataFrame) -> str | None:
    """The check's sentence: verdicts kept at the other tolerances, answer entries moved."""
    tol = df.attrs.get("tolerance")
    if tol is None or not len(tol):
        return None
    parts = []
    for rtol, group in tol.groupby("rtol", sort=False):
        kept = int(group[[f"{v}_kept" for v in VERDICTS]].all(axis=1).sum())
        parts.append(
            f"at rtol {rtol:.0e} {kept} of {len(group)} keep all three verdicts and "
            f"{df.attrs['limits_changed'][rtol]} of the answer's "
            f"{3 * len(df.attrs['limits'])} entries change"
        )
    return (
        f"Tolerance check (the map at rtol {df.attrs['rtol']:.0e}; the cells at the answer's "
        "limits again, same replicates): " + "; ".join(parts) + "."
    )


def report(df: pandas.DataFrame) -> str:
    """The map's Markdown report, every number computed from ``df``.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`run` returns (with its ``attrs``).

    Returns
    -------
    str
        Markdown.
    """
    limits = df.attrs["limits"]
    lines = [
        "# Idle-rattle map: idle-stage stiffness × excitation",
        "",
        f"Driveline of `gearcore.presets.neutral_rattle`, engine order {DOMINANT_ORDER} "
        f"dominant (order {3 - DOMINANT_ORDER} at 0.3 of it); each cell the mean of "
        f"{df.attrs['replicates']} perturbed replicates over t = "
        f"{df.attrs['window'][0]:g}–{df.attrs['window'][1]:g} s, quiet when the 95 % "
        "interval's upper end is below the criterion's limit (L_beta 0 dB; beta_peak 1; "
        f"{IMPACT_RATE:g} impact per second). Figure: `clutch_map.png`; table: "
        "`clutch_map.csv`.",
        "",
        "## The answer: quiet up to which stiffness",
        "",
        *_limits_table(limits),
    ]
    lines += ["", "## The friction floor", ""]
    for label, floor in df.attrs["friction_floor"].items():
        sub = df[df.reading == label]
        slipping_quiet = sub[(sub.l_beta_db_ci_low > 0) & sub.quiet_by_impacts]
        lines.append(
            f"- Hysteresis as {label}: T_f = {floor['friction_torque']:.3g} N m, J2e = "
            f"{floor['gearbox_inertia']:.4g} kg m², a_th = "
            f"{floor['threshold_acceleration']:.4g} rad/s², so beta_f = "
            f"{floor['beta']:.3g} and L_beta cannot read below {floor['l_beta_db']:+.2f} dB "
            "while the pre-damper slips. Cells with L_beta above 0 dB and yet fewer than "
            f"{IMPACT_RATE:g} impact per second (L_beta reads rattle, nothing hits): "
            f"{len(slipping_quiet)} of {len(sub)}."
        )
    text = _tolerance_text(df)
    if text:
        lines += ["", "## Tolerance", "", text + " Table: `clutch_map_tolerance.csv`."]
    res = df.attrs["resonances"]
    lines += [
        "",
        "## Resonances",
        "",
        "Engine order n is resonant with the idle stage (flywheel and gearbox input "
        "free-free) at k_t = (n ω)² J1 J2 / (J1 + J2): "
        + ", ".join(f"order {n} at {k:.3g} N m/deg" for n, k in res.items())
        + ".",
        "",
    ]
    return "\n".join(lines)
