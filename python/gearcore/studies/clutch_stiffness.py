"""The clutch pre-damper study of the neutral-rattle paper (its Tables I, III).

Sweeps the idle-stage stiffness k_t over the paper's Table I under the readings the paper
leaves open — engine order 1 or order 2 dominating the excitation; "hysteresis 1.2 N m"
as loop height (friction ±0.6 N m) or as friction torque (±1.2 N m) — and reports which
of the paper's findings each reading reproduces. Everything in the report is computed
from the DataFrame it ships with.

A rattling driveline is chaotic: two runs started a micro-radian per second apart part
ways within tens of milliseconds, so one run's L_beta is one sample. Every number of
the study is a statistic over an ensemble (:func:`gearcore.ensemble`): :data:`REPLICATES`
replicates per design, each started with the free DOFs' initial velocities moved by
normal draws of standard deviation :data:`INITIAL_VELOCITY` (rad/s,
:func:`gearcore.simulation.perturb.initial`; replicate r of every design gets the same draw, so
designs compare pair by pair), at rtol :data:`RTOL`. A metric is its mean with the
95 % Student-t interval over the replicates; a comparison of two designs is the paired
difference with its interval (:meth:`gearcore.simulation.ensembles.Ensemble.compare`). Verdicts
come from the intervals: L_beta is *significantly* above (rattle) or below (quiet)
0 dB when its interval excludes 0 dB and *within the noise* when it straddles it; a
difference is *significant* when its interval excludes 0. A Poincaré section of the
input and loose gears' velocities, once per engine cycle over the steady window, tells
periodic designs (one orbit: one number, its interval at the solver's error) from
chaotic ones (:meth:`gearcore.simulation.ensembles.Ensemble.regime`). The conventional clutch, the
selected 0.2 N m/deg pre-damper and the softest k_t of the first reading are run again
at every tolerance of :data:`RTOLS` with the same replicates: the check that a headline
number is physics, not ``rtol``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np

from gearcore import presets, units
from gearcore.analysis import spectrum, uncertainty
from gearcore.dynamics import driveline
from gearcore.results import metrics
from gearcore.simulation import perturb
from gearcore.simulation.ensembles import Ensemble, Section, ensemble
from gearcore.simulation.run import simulate
from gearcore.simulation.sweeps import rattle as _rattle_metric

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "INITIAL_VELOCITY",
    "PAPER_TABLE_I_RESULTS",
    "REPLICATES",
    "RTOL",
    "RTOLS",
    "clutch_stiffness_sweep",
    "first_principles",
    "headline",
    "report",
]

#: The paper's Table I: k_t (N m/deg) -> (RI, beta_rms, L_beta dB).
PAPER_TABLE_I_RESULTS = {
    15.44: (18.22, 2.16, 9.724),
    7.5: (19.43, 2.31, 10.29),
    3.0: (19.8, 2.39, 10.58),
    1.5: (19.02, 2.31, 10.3),
    0.75: (18.66, 2.27, 10.15),
    0.5: (18.62, 2.27, 10.14),
    0.4: (3.74, 0.40, -4.81),
    0.3: (3.41, 0.36, -5.63),
    0.2: (3.15, 0.34, -6.32),
    0.1: (3.13, 0.33, -6.39),
}
#: The paper's Table III: vibration isolation % at harmonics 1, 2 (vehicle measurement).
PAPER_TABLE_III = {"conventional": (-4.62, -4.76), "pre-damper": (56.44, 63.05)}
#: The pre-damper stiffness the paper selects and compares in Table III, N m/deg.
SELECTED_K_T = 0.2

VARIANTS = (
    # (label, dominant order, hysteresis reading)
    ("order 1, loop height", 1, "loop_height"),
    ("order 1, friction", 1, "friction"),
    ("order 2, loop height", 2, "loop_height"),
    ("order 2, friction", 2, "friction"),
)

#: Replicates per design: 95 % intervals of a few tenths of a dB on a rattling L_beta
#: (measured: its replicate spread is 0.03 to 0.2 dB), with the whole study in about a
#: minute on 2 cores.
REPLICATES = 6
#: The perturbations' seed.
SEED = 2026
#: Standard deviation of the replicates' initial velocity deviations, rad/s.
INITIAL_VELOCITY = 1e-6
#: The ensemble's solver tolerance (gearcore.simulate's default).
RTOL = 1e-8
#: The tolerances of the check, RTOL among them; the smallest is the reference.
RTOLS = (1e-6, 1e-8, 1e-10)
#: Poincaré section: these DOFs' velocities once per engine cycle (order 1) over the
#: steady window, at most this many cycles.
SECTION_DOFS = ("input", "loose")
MAX_SECTION_CYCLES = 16


class _Mesh(TypedDict):
    """The keyword arguments of :func:`gearcore.results.metrics.rattle` that name the mesh."""

    driving_gear: str
    loose_gear: str
    reference: str
    mesh: str


MESH: _Mesh = {
    "driving_gear": "input",
    "loose_gear": "loose",
    "reference": "flywheel",
    "mesh": "mesh",
}

#: The study's metric columns -> the ensemble's columns (``clutch_ensemble.csv``).
METRICS = {
    "rattle_index": "rattle.rattle_index",
    "beta_rms": "rattle.beta_rms",
    "l_beta_db": "rattle.l_beta",
    "impacts_per_s": "rattle.impacts_per_s",
    "free_flight_fraction": "rattle.free_flight_fraction",
    "isolation_order1_pct": "isolation.order1_pct",
    "isolation_order2_pct": "isolation.order2_pct",
}
#: Table III's comparisons: the study's metric -> the paper's (conventional, pre-damper);
#: L_beta from the paper's Table I at 15.44 and 0.2 N m/deg (its Table III has none).
TABLE_III_METRICS = {
    "isolation_order1_pct": (PAPER_TABLE_III["conventional"][0], PAPER_TABLE_III["pre-damper"][0]),
    "isolation_order2_pct": (PAPER_TABLE_III["conventional"][1], PAPER_TABLE_III["pre-damper"][1]),
    "l_beta_db": (PAPER_TABLE_I_RESULTS[15.44][2], PAPER_TABLE_I_RESULTS[0.2][2]),
}
#: The paper's drop of L_beta along Table I: from 0.5 to 0.4 N m/deg, dB.
PAPER_DROP = (0.5, 0.4, PAPER_TABLE_I_RESULTS[0.4][2] - PAPER_TABLE_I_RESULTS[0.5][2])


def first_principles() -> pandas.DataFrame:
    """The paper's closed-form numbers recomputed: resonance stiffness, natural
    frequencies and frequency ratios, next to the values it prints.

    Returns
    -------
    pandas.DataFrame
        One row per quantity: ``quantity`` (its unit in the text: rad/s, N m/deg or
        dimensionless), ``paper`` (the printed value, NaN where it gives none),
        ``gearcore`` (recomputed from :mod:`gearcore.dynamics.driveline`), ``how`` (formula or
        remark) and ``ratio`` (gearcore / paper).
    """
    import pandas as pd

    j1, j2, w = presets.PAPER_J1, presets.PAPER_J2, presets.PAPER_IDLE_SPEED
    k_conv, k_pre = 15.44 * units.nm_per_deg, 0.2 * units.nm_per_deg
    rows = [
        ("forcing frequency, order 1 (rad/s)", 83.776, w, "2π·800/60; the paper writes rad/s²"),
        (
            "resonance stiffness at order 1 (N m/deg)",
            0.54,
            units.to_nm_per_deg(driveline.resonance_stiffness(w, j1, j2)),
            "ω² J1 J2 / (J1 + J2)",
        ),
        (
            "free-free frequency at 0.2 N m/deg (rad/s)",
            20.15,
            driveline.free_free_frequency(k_pre, j1, j2),
            "√(k(J1+J2)/(J1J2)) with k = 11.46 N m/rad; the paper's 20.15 does not follow",
        ),
        (
            "free-free frequency at 0.2 N m/deg with J2 = 0.047 kg m² (rad/s)",
            20.15,
            driveline.free_free_frequency(k_pre, j1, 10 * j2),
            "the paper's 20.15 follows from J2 ten times its stated 0.0047 kg m²",
        ),
        (
            "natural frequency, conventional 15.44 N m/deg (rad/s)",
            548.0,
            driveline.free_free_frequency(k_conv, j1, j2),
            "free-free",
        ),
        (
            "natural frequency, conventional, base-excited √(k/J2) (rad/s)",
            548.0,
            driveline.base_frequency(k_conv, j2),
            "gearbox side on a moving base",
        ),
        (
            "natural frequency, pre-damper 0.2 N m/deg (rad/s)",
            62.0,
            driveline.free_free_frequency(k_pre, j1, j2),
            "free-free",
        ),
        (
            "natural frequency, pre-damper, base-excited √(k/J2) (rad/s)",
            62.0,
            driveline.base_frequency(k_pre, j2),
            "gearbox side on a moving base",
        ),
        (
            "frequency ratio r, conventional, order 1 (free-free)",
            0.18,
            w / driveline.free_free_frequency(k_conv, j1, j2),
            "",
        ),
        (
            "frequency ratio r, conventional, order 1 (base-excited)",
            0.18,
            w / driveline.base_frequency(k_conv, j2),
            "",
        ),
        (
            "frequency ratio r, pre-damper, order 1 (free-free)",
            1.61,
            w / driveline.free_free_frequency(k_pre, j1, j2),
            "isolation needs r > √2",
        ),
        (
            "frequency ratio r, pre-damper, order 1 (base-excited)",
            1.61,
            w / driveline.base_frequency(k_pre, j2),
            "",
        ),
        (
            "frequency ratio r, pre-damper, order 2 (base-excited)",
            math.nan,
            2 * w / driveline.base_frequency(k_pre, j2),
            "the paper gives none",
        ),
    ]
    df = pd.DataFrame(rows, columns=["quantity", "paper", "gearcore", "how"])
    df["ratio"] = df["gearcore"] / df["paper"]
    return df


# -- the ensemble -------------------------------------------------------------------------
def _model(
    variant: str,
    clutch: str,
    k_t_nm_per_deg: float,
    dominant_order: int,
    hysteresis_reading: str,
) -> Any:
    """One design of the ensemble (module level: it pickles). ``variant`` is the
    reading's label, carried in the tables; the model is the other four values'."""
    return presets.neutral_rattle(
        clutch_stiffness=float(k_t_nm_per_deg),
        dominant_order=int(dominant_order),
        hysteresis_reading=str(hysteresis_reading),
        conventional=clutch == "conventional",
    )


@dataclasses.dataclass(frozen=True)
class _Isolation:
    """Vibration isolation flywheel -> input at engine orders 1 and 2, % (a sweep
    metric: :func:`gearcore.results.metrics.isolation` over ``window``)."""

    window: tuple[float, float]

    def __call__(self, sol: Any) -> dict[str, float]:
        f1 = presets.PAPER_IDLE_SPEED / (2 * math.pi)
        return {
            f"order{n}_pct": metrics.isolation(sol, "flywheel", "input", n * f1, window=self.window)
            for n in (1, 2)
        }


def _section(t_end: float, window: tuple[float, float]) -> Section | None:
    """Once per engine cycle over the steady window (None if it holds under 2 cycles)."""
    period = 2 * math.pi / presets.PAPER_IDLE_SPEED
    cycles = min(MAX_SECTION_CYCLES, 1 + int((t_end - window[0]) / period + 1e-9))
    return Section(SECTION_DOFS, period, cycles) if cycles >= 2 else None


def _run(
    designs: pandas.DataFrame,
    replicates: int,
    *,
    t_end: float,
    dt: float,
    window: tuple[float, float],
    seed: int,
    rtol: float,
    section: Section | None,
    threads: int | None,
    progress: bool,
) -> Ensemble:
    return ensemble(
        _model,
        replicates,
        perturb=perturb.initial(velocity=INITIAL_VELOCITY),
        parameters=designs,
        t_end=t_end,
        dt=dt,
        metrics={"rattle": _rattle_metric(**MESH, window=window), "isolation": _Isolation(window)},
        seed=seed,
        section=section,
        threads=threads,
        progress=progress,
        rtol=rtol,
    )


def _require_runs(ens: Ensemble) -> None:
    """Refuse an ensemble in which a design has fewer than two successful replicates
    (no interval), naming it and its first failure."""
    designs = ens.designs()
    short = designs[designs["runs_ok"] < 2]
    if short.empty:
        return
    d = int(short.index[0])
    bad = ens.table[(ens.table["design"] == d) & (ens.table["status"] != "ok")]
    why = f"{bad['status'].iloc[0]}: {bad['message'].iloc[0]}" if len(bad) else "no runs"
    params = {p: designs.loc[d, p] for p in ens.parameters}
    raise ValueError(
        f"clutch study: design {params} has {int(short.loc[d, 'runs_ok'])} successful "
        f"replicates of {ens.replicates}, too few for an interval ({why})"
    )


def _ci_columns(name: str, e: uncertainty.Estimate) -> dict[str, float]:
    return {name: e.mean, f"{name}_ci_low": e.ci_low, f"{name}_ci_high": e.ci_high}


def _level_verdict(low: float, high: float) -> str:
    """L_beta against the 0 dB rattle threshold, from its interval."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return "no interval"
    if low > 0.0:
        return "rattles (significant)"
    if high < 0.0:
        return "quiet (significant)"
    return "within the noise"


def _difference_verdict(low: float, high: float) -> str:
    """A difference of two designs, from its interval."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return "no interval"
    return "within the noise" if low <= 0.0 <= high else "significant"


def _table_i(ens: Ensemble, summary: pandas.DataFrame, rows: list[int]) -> pandas.DataFrame:
    """One row per Table I design: its parameters, closed forms and each metric's mean
    and interval over the replicates."""
    import pandas as pd

    designs = ens.designs()
    regime = (
        summary.drop_duplicates("design").set_index("design")["regime"]
        if "regime" in summary.columns
        else None
    )
    w = presets.PAPER_IDLE_SPEED
    out = []
    for d in rows:
        p = designs.loc[d]
        k = (
            presets.PAPER_MAIN_STIFFNESS if p["clutch"] == "conventional" else p["k_t_nm_per_deg"]
        ) * units.nm_per_deg
        w0 = driveline.base_frequency(k, presets.PAPER_J2)
        order = int(p["dominant_order"])
        rec: dict[str, Any] = {
            "variant": p["variant"],
            "dominant_order": order,
            "hysteresis_reading": p["hysteresis_reading"],
            "k_t_nm_per_deg": float(p["k_t_nm_per_deg"]),
            "design": int(d),
            "omega_ff_rad_s": driveline.free_free_frequency(k, presets.PAPER_J1, presets.PAPER_J2),
            "omega_0_rad_s": w0,
            "r": order * w / w0,
            "transmissibility_linear": driveline.transmissibility(order * w / w0),
            "replicates": int(p["runs_ok"]),
            "regime": regime.loc[d] if regime is not None else "not classified",
            "rattling_replicates": int((ens.samples("rattle.impacts", int(d)) > 0).sum()),
        }
        for name, column in METRICS.items():
            rec.update(_ci_columns(name, ens.estimate(column, int(d))))
        rec["l_beta_verdict"] = _level_verdict(rec["l_beta_db_ci_low"], rec["l_beta_db_ci_high"])
        ok = ens.table[(ens.table["design"] == d) & (ens.table["status"] == "ok")]
        rec["steps"] = float(ok["steps"].mean())
        rec["events"] = float(ok["events"].mean())
        out.append(rec)
    df = pd.DataFrame(out)
    # The paired change of L_beta from the next stiffer k_t of the same reading.
    df["l_beta_step_db"] = math.nan
    df["l_beta_step_db_ci_low"] = math.nan
    df["l_beta_step_db_ci_high"] = math.nan
    for _, sub in df.groupby("variant", sort=False):
        s = sub.sort_values("k_t_nm_per_deg", ascending=False)
        for (_, stiff), (i, soft) in zip(s.iloc[:-1].iterrows(), s.iloc[1:].iterrows()):
            e = ens.compare("rattle.l_beta", int(stiff.design), int(soft.design), kind="difference")
            df.loc[i, ["l_beta_step_db", "l_beta_step_db_ci_low", "l_beta_step_db_ci_high"]] = (
                e.mean,
                e.ci_low,
                e.ci_high,
            )
    paper = df["k_t_nm_per_deg"].map(lambda k: PAPER_TABLE_I_RESULTS.get(k, (math.nan,) * 3))
    df["paper_rattle_index"] = [p[0] for p in paper]
    df["paper_beta_rms"] = [p[1] for p in paper]
    df["paper_l_beta_db"] = [p[2] for p in paper]
    return df


def _table_iii(ens: Ensemble, conventional: int, pre_damper: int) -> pandas.DataFrame:
    """Per Table III metric: both clutches' means and intervals, the paired difference
    (pre-damper − conventional) with its interval and verdict, and the paper's."""
    import pandas as pd

    rows = []
    for name, (paper_conv, paper_pre) in TABLE_III_METRICS.items():
        column = METRICS[name]
        c, p = ens.estimate(column, conventional), ens.estimate(column, pre_damper)
        diff = ens.compare(column, conventional, pre_damper, kind="difference")
        rows.append(
            {
                "metric": name,
                **_ci_columns("conventional", c),
                **_ci_columns("pre_damper", p),
                **_ci_columns("difference", diff),
                "n_pairs": diff.n,
                "verdict": _difference_verdict(diff.ci_low, diff.ci_high),
                "paper_conventional": paper_conv,
                "paper_pre_damper": paper_pre,
                "paper_difference": paper_pre - paper_conv,
                "paper_in_ci": bool(diff.ci_low <= paper_pre - paper_conv <= diff.ci_high),
            }
        )
    return pd.DataFrame(rows)


def _paired_differences(ens: Ensemble, column: str, baseline: Any, variant: Any) -> np.ndarray:
    """variant − baseline, replicate by replicate (both runs succeeded)."""
    t = ens.table[ens.table["status"] == "ok"]
    a = t[t["design"] == ens.design(baseline)][["replicate", column]]
    b = t[t["design"] == ens.design(variant)][["replicate", column]]
    both = a.merge(b, on="replicate", suffixes=("_a", "_b")).dropna()
    return (both[f"{column}_b"] - both[f"{column}_a"]).to_numpy(float)


def _tolerance(
    by_rtol: dict[float, Ensemble],
    checked: dict[str, dict[str, Any]],
) -> pandas.DataFrame:
    """The tolerance check: L_beta of each checked design (with its count of rattling
    replicates) and Table III's paired differences, the mean at every rtol against the
    smallest rtol's interval (:func:`gearcore.analysis.uncertainty.tolerance_consistency`)."""
    import pandas as pd

    parts = []

    def add(label: str, metric: str, samples: dict[float, np.ndarray], rattling=None) -> None:
        t = uncertainty.tolerance_consistency(samples)
        t.insert(0, "metric", metric)
        t.insert(0, "design", label)
        t["rattling_replicates"] = [
            rattling[r] if rattling is not None else math.nan for r in t["rtol"]
        ]
        parts.append(t)

    for label, where in checked.items():
        add(
            label,
            "l_beta_db",
            {r: e.samples(METRICS["l_beta_db"], where) for r, e in by_rtol.items()},
            {r: int((e.samples("rattle.impacts", where) > 0).sum()) for r, e in by_rtol.items()},
        )
    if {"conventional", "pre-damper"} <= set(checked):
        for name in TABLE_III_METRICS:
            column = METRICS[name]
            samples = {
                r: _paired_differences(e, column, checked["conventional"], checked["pre-damper"])
                for r, e in by_rtol.items()
            }
            add("pre-damper − conventional", f"{name} difference", samples)
    return pd.concat(parts, ignore_index=True)


def clutch_stiffness_sweep(
    out: str | Path | None = None,
    *,
    stiffnesses: Sequence[float] = presets.PAPER_TABLE_I,
    variants: Iterable[tuple[str, int, str]] = VARIANTS,
    t_end: float = 2.0,
    window: tuple[float, float] | None = None,
    dt: float = 1e-4,
    replicates: int = REPLICATES,
    seed: int = SEED,
    rtols: Sequence[float] = RTOLS,
    threads: int | None = None,
    progress: bool = True,
) -> pandas.DataFrame:
    """Run Table I under every reading and Table III as ensembles; write the study into
    ``out``.

    Parameters
    ----------
    out : str or pathlib.Path, optional
        Folder for ``clutch_sweep.csv`` (the returned table), ``clutch_sweep.md`` (the
        report), ``clutch_headline.md`` (the paragraph the README quotes),
        ``clutch_ensemble.csv`` (one row per design × replicate × rtol),
        ``clutch_summary.csv`` (one row per design and metric: mean, std, sem, 95 %
        interval, n, regime), ``clutch_table3.csv``, ``clutch_tolerance.csv``,
        ``clutch_first_principles.csv``, the figures ``clutch_lbeta.png``,
        ``clutch_time.png``, ``clutch_spectra.png``, ``clutch_contact.png`` and the
        loose gear's acceleration as sound, ``clutch_conventional.wav`` and
        ``clutch_predamper.wav`` (one amplitude scale; time traces, spectra and sound
        from one unperturbed run of each clutch). Created if missing; ``None`` writes
        nothing.
    stiffnesses : sequence of float
        Idle-stage stiffnesses k_t, N m/deg (default: the paper's Table I).
    variants : iterable of (str, int, str)
        ``(label, dominant engine order, hysteresis reading)`` triples, the reading
        ``"loop_height"`` or ``"friction"`` (default: :data:`VARIANTS`, all four
        readings); the first also runs Table III (the conventional clutch against the
        0.2 N m/deg pre-damper).
    t_end, window, dt : float, (float, float), float
        Run length, the steady window ``(t_from, t_to)`` the metrics use (default: the
        second half) and the output step, all in s. Accelerations' RMS values are exact
        whatever ``dt``.
    replicates : int
        Runs per design (at least 2; default :data:`REPLICATES`).
    seed : int
        Seed of the replicates' perturbations (default :data:`SEED`).
    rtols : sequence of float
        Tolerances of the check, :data:`RTOL` among them (default :data:`RTOLS`); with
        :data:`RTOL` alone there is no check.
    threads : int, optional
        Simulations run concurrently in C++ threads; default: CPUs.
    progress : bool, default True
        A progress bar per ensemble on a terminal's stderr.

    Returns
    -------
    pandas.DataFrame
        One row per (variant, k_t) of Table I: ``variant``, ``dominant_order``,
        ``hysteresis_reading``, ``k_t_nm_per_deg`` (N m/deg), ``design`` (the
        ensemble's index), ``omega_ff_rad_s`` and ``omega_0_rad_s`` (rad/s), ``r``,
        ``transmissibility_linear``, ``replicates`` (runs that succeeded), ``regime``
        (``periodic``, ``coexisting`` or ``chaotic``), ``rattling_replicates``
        (replicates with impacts in the window); the means over the replicates of
        ``rattle_index``, ``beta_rms`` (dimensionless), ``l_beta_db`` (dB),
        ``impacts_per_s`` (1/s), ``free_flight_fraction``, ``isolation_order1_pct`` and
        ``isolation_order2_pct`` (%), each with ``_ci_low`` / ``_ci_high`` (95 %);
        ``l_beta_verdict`` (from the interval against 0 dB); the solver's mean
        ``steps`` and ``events``; ``l_beta_step_db`` with its interval (the paired
        change from the next stiffer k_t, dB; NaN on the stiffest) and the paper's
        ``paper_rattle_index``, ``paper_beta_rms``, ``paper_l_beta_db``.
        ``df.attrs`` holds ``"table3"`` (Table III with the paired differences),
        ``"summary"`` (:meth:`gearcore.simulation.ensembles.Ensemble.summary` with the labels),
        ``"tolerance"`` (the check, None without one), ``"first_principles"``
        (:func:`first_principles`) and ``"ensemble"`` (replicates, seed, perturbation,
        rtol, window).

    Raises
    ------
    ValueError
        If a model, run or metric refuses its arguments (e.g. a non-positive stiffness
        or a window outside the run), ``replicates`` is below 2, ``rtols`` lacks
        :data:`RTOL`, the stiffnesses or readings repeat, or a design has fewer than
        two successful replicates (a failed run is a row of the ensemble, not an
        exception; the message names the design and the failure).
    gearcore.IntegrationError
        If one of the two unperturbed runs behind the figures and the sound fails.
    """
    import pandas as pd

    # (*window,): tuple(window) (a list given for the pair becomes a tuple), typed as a pair.
    window = (0.5 * t_end, t_end) if window is None else (*window,)
    tolerances = sorted({float(r) for r in rtols}, reverse=True)
    if RTOL not in tolerances:
        raise ValueError(f"rtols must include the ensemble's rtol {RTOL:g}, got {rtols!r}")
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)  # fail before the runs, not after
    variants = list(variants)
    if not variants or len({v[0] for v in variants}) != len(variants):
        raise ValueError(f"variants must be readings with distinct labels, got {variants!r}")
    ks = [float(k) for k in stiffnesses]
    if not ks or len(set(ks)) != len(ks):
        raise ValueError(f"stiffnesses must be distinct values, got {list(stiffnesses)!r}")
    rows = [
        (label, "pre-damper", k, order, reading) for label, order, reading in variants for k in ks
    ]
    base_label, base_order, base_reading = variants[0]
    table_i = list(range(len(rows)))
    if SELECTED_K_T not in ks:  # Table III needs the selected pre-damper
        rows.append((base_label, "pre-damper", SELECTED_K_T, base_order, base_reading))
    # Table III's conventional clutch: the main spring throughout (k_t unused).
    rows.append((base_label, "conventional", SELECTED_K_T, base_order, base_reading))
    columns = ["variant", "clutch", "k_t_nm_per_deg", "dominant_order", "hysteresis_reading"]
    designs = pd.DataFrame(rows, columns=columns)
    run: dict[str, Any] = dict(
        t_end=t_end, dt=dt, window=window, seed=seed, threads=threads, progress=progress
    )
    ens = _run(designs, replicates, rtol=RTOL, section=_section(t_end, window), **run)
    _require_runs(ens)

    summary = ens.summary()
    df = _table_i(ens, summary, table_i)
    conventional: dict[str, Any] = {"variant": base_label, "clutch": "conventional"}
    pre_damper: dict[str, Any] = {
        "variant": base_label,
        "clutch": "pre-damper",
        "k_t_nm_per_deg": SELECTED_K_T,
    }
    table3 = _table_iii(ens, ens.design(conventional), ens.design(pre_damper))

    # The tolerance check: Table III's pair and the first reading's softest k_t, the
    # same replicates at every rtol (rtol RTOL: the rows above).
    checked: dict[str, dict[str, Any]] = {"conventional": conventional, "pre-damper": pre_damper}
    softest = min(ks)
    if softest != SELECTED_K_T:
        checked[f"k_t {softest:g}"] = {
            "variant": base_label,
            "clutch": "pre-damper",
            "k_t_nm_per_deg": softest,
        }
    by_rtol: dict[float, Ensemble] = {RTOL: ens}
    index = [ens.design(w) for w in checked.values()]
    if len(tolerances) > 1:
        subset = designs.iloc[index].reset_index(drop=True)
        for r in tolerances:
            if r != RTOL:
                by_rtol[r] = _run(subset, replicates, rtol=r, section=None, **run)
                _require_runs(by_rtol[r])
    tolerance = _tolerance(by_rtol, checked) if len(by_rtol) > 1 else None

    # The tidy runs: every design's replicates at rtol RTOL, the checked designs' at the
    # other tolerances, each row under the design's index in the main ensemble.
    parts = []
    for r in tolerances:
        t = by_rtol[r].table.assign(rtol=r)
        if r != RTOL:
            t["design"] = [index[d] for d in t["design"]]
        parts.append(t)
    runs = pd.concat(parts, ignore_index=True).rename_axis("run")
    df.attrs["table3"] = table3
    df.attrs["summary"] = summary
    df.attrs["tolerance"] = tolerance
    df.attrs["first_principles"] = first_principles()
    df.attrs["ensemble"] = {
        "replicates": replicates,
        "seed": ens.seed,
        "initial_velocity_rad_s": INITIAL_VELOCITY,
        "rtol": RTOL,
        "window": window,
        "section_cycles": ens.section.cycles if ens.section is not None else 0,
        "base_variant": base_label,
    }
    if out is not None:
        out = Path(out)
        runs.to_csv(out / "clutch_ensemble.csv")
        summary.to_csv(out / "clutch_summary.csv", index=False)
        if tolerance is not None:
            tolerance.to_csv(out / "clutch_tolerance.csv", index=False)
        # The unperturbed runs behind the time traces, spectra and sound: anti-aliased
        # (4x finer grid).
        nominal = {
            name: simulate(
                presets.neutral_rattle(
                    clutch_stiffness=SELECTED_K_T,
                    dominant_order=base_order,
                    hysteresis_reading=base_reading,
                    conventional=name == "conventional",
                ),
                t_end=t_end,
                dt=dt,
                oversample=4,
                rtol=RTOL,
            )
            for name in ("conventional", "pre-damper")
        }
        _write(out, df, ens, nominal, window, base_label)
    return df


# -- outputs ------------------------------------------------------------------------------
def _ci(mean: float, low: float, high: float) -> str:
    """``mean [low, high]`` to two significant digits of the interval's half-width (at
    most 4 decimals); the mean alone without an interval, "(no spread)" when every
    replicate gave the same value."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"{mean:.3g}"
    h = 0.5 * (high - low)
    if h <= 0:
        return f"{mean:.4g} (no spread)"
    d = max(0, min(4, 1 - math.floor(math.log10(h))))
    return f"{mean:.{d}f} [{low:.{d}f}, {high:.{d}f}]"


def _ci_of(row: Any, name: str) -> str:
    return _ci(row[name], row[f"{name}_ci_low"], row[f"{name}_ci_high"])


def _ks(values: Iterable[float]) -> str:
    return ", ".join(f"{k:g}" for k in values)


def _transition(sub: pandas.DataFrame) -> str:
    """Where L_beta's interval leaves the rattle side along decreasing k_t (the paper:
    below 0 dB from 0.4 N m/deg on)."""
    s = sub.sort_values("k_t_nm_per_deg", ascending=False)
    k = s["k_t_nm_per_deg"].to_numpy()
    quiet = (s["l_beta_db_ci_high"] < 0).to_numpy()
    loud = (s["l_beta_db_ci_low"] > 0).to_numpy()
    noise = ~(quiet | loud)
    if loud.all():
        return "L_beta significantly above 0 dB (rattle) at every k_t"
    if quiet.all():
        return "L_beta significantly below 0 dB (quiet) at every k_t"
    if quiet.any():
        first = int(np.argmax(quiet))
        stays = quiet[first:].all()
        text = (
            "significantly quiet from the stiffest clutch on"
            if first == 0
            else f"L_beta turns significantly negative between {k[first - 1]:g} and "
            f"{k[first]:g} N m/deg"
        ) + ("" if stays else " (not at every softer k_t)")
    else:
        text = "L_beta never significantly below 0 dB"
    if noise.any():
        text += f"; within the noise of 0 dB at k_t = {_ks(k[noise])} N m/deg"
    return text


def _largest_drop(sub: pandas.DataFrame) -> str | None:
    """The largest fall of L_beta between neighbouring k_t (paired, with its interval);
    None if it never falls."""
    s = sub.dropna(subset=["l_beta_step_db"])
    if s.empty or not (s["l_beta_step_db"] < 0).any():
        return None
    i = s["l_beta_step_db"].idxmin()
    row = s.loc[i]
    stiffer = sub[sub["k_t_nm_per_deg"] > row["k_t_nm_per_deg"]]["k_t_nm_per_deg"].min()
    verdict = _difference_verdict(row["l_beta_step_db_ci_low"], row["l_beta_step_db_ci_high"])
    return (
        f"{_ci_of(row, 'l_beta_step_db')} dB from {stiffer:g} to "
        f"{row['k_t_nm_per_deg']:g} N m/deg ({verdict})"
    )


def _regimes(sub: pandas.DataFrame) -> str:
    parts = []
    for name in ("periodic", "coexisting"):
        ks = sub[sub["regime"] == name]["k_t_nm_per_deg"]
        if len(ks):
            parts.append(f"{name} at k_t = {_ks(ks)}")
    n = sub["replicates"]
    mixed = sub[(sub["rattling_replicates"] > 0) & (sub["rattling_replicates"] < n)]
    if len(mixed):
        parts.append(
            "quiet and rattling replicates side by side at "
            + ", ".join(
                f"{r.k_t_nm_per_deg:g} ({r.rattling_replicates} of {r.replicates} rattle)"
                for r in mixed.itertuples()
            )
        )
    if not parts:
        return "chaotic at every k_t"
    rest = sub[~sub["regime"].isin(["periodic", "coexisting"])]
    return "; ".join(parts) + ("; chaotic elsewhere" if len(rest) else "")


def _markdown_table(df: pandas.DataFrame, columns: Sequence[str], fmt: str = "{:.3g}") -> list[str]:
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for _, row in df[list(columns)].iterrows():
        cells = [fmt.format(v) if isinstance(v, (float, np.floating)) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _at_selected(df: pandas.DataFrame) -> pandas.DataFrame:
    return df[np.isclose(df["k_t_nm_per_deg"], SELECTED_K_T)]


def _tolerance_text(tol: pandas.DataFrame | None) -> str | None:
    if tol is None:
        return None
    rtols = ", ".join(f"{r:g}" for r in sorted(tol["rtol"].unique(), reverse=True))
    if tol["within"].all():
        checked = ", ".join(str(d) for d in tol["design"].unique())
        return (
            f"at rtol {rtols} every checked mean ({checked}) lies within the tightest "
            "tolerance's interval"
        )
    moved = []
    for (design, metric), g in tol.groupby(["design", "metric"], sort=False):
        if g["within"].all():
            continue
        ref = g[g["reference"]].iloc[0]
        shift = float(g.loc[~g["within"], "shift"].abs().max())
        half = 0.5 * float(ref["ci_high"] - ref["ci_low"])
        counts = g["rattling_replicates"]
        basins = ""
        if counts.notna().all() and counts.nunique() > 1:
            basins = (
                "; "
                + ", ".join(f"{int(c)}" for c in counts)
                + f" of {int(ref['n'])} replicates rattle at rtol "
                + ", ".join(f"{r:g}" for r in g["rtol"])
            )
        moved.append(
            f"{metric} of {design} (by up to {shift:.2g}; its half-width {half:.2g}{basins})"
        )
    return (
        f"at rtol {rtols} the mean moves outside the tightest tolerance's interval for "
        + ", ".join(moved)
    )


def headline(df: pandas.DataFrame) -> str:
    """The paragraph the README quotes: Table III's paired differences, the selected
    pre-damper's L_beta under each reading, the first reading's largest fall of L_beta
    and the tolerance check, with intervals and verdicts.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`clutch_stiffness_sweep` returns (with its ``attrs``).

    Returns
    -------
    str
        One Markdown paragraph, ending in a newline.
    """
    info = df.attrs["ensemble"]
    t3 = df.attrs["table3"].set_index("metric")
    lb, i1, i2 = (t3.loc[m] for m in ("l_beta_db", "isolation_order1_pct", "isolation_order2_pct"))

    def diff(r: Any, unit: str) -> str:
        return (
            f"{_ci_of(r, 'difference')}{unit} ({r['verdict']}; paper "
            f"{r['paper_difference']:+.1f}{unit})"
        )

    text = (
        f"Clutch study, mean [95 % CI] over {info['replicates']} replicates per design "
        f"started {info['initial_velocity_rad_s']:g} rad/s apart (rtol {info['rtol']:g}), "
        f"{info['base_variant']}: the {SELECTED_K_T:g} N m/deg pre-damper against the "
        f"conventional clutch (Table III) changes L_beta from {_ci_of(lb, 'conventional')} "
        f"to {_ci_of(lb, 'pre_damper')} dB, by {diff(lb, ' dB')}, the isolation at engine "
        f"order 1 by {diff(i1, ' points')} and at order 2 by {diff(i2, ' points')}."
    )
    sel = _at_selected(df)
    if len(sel):
        counts = sel["l_beta_verdict"].value_counts()
        said = ", ".join(f"{v} under {c}" for v, c in counts.items())
        text += (
            f" L_beta at {SELECTED_K_T:g} N m/deg, {_ci_of(sel.iloc[0], 'l_beta_db')} dB "
            f"under {sel.iloc[0]['variant']} and {sel['l_beta_db'].min():.2f} to "
            f"{sel['l_beta_db'].max():.2f} dB over the {len(sel)} readings: {said} of "
            f"them (paper: {PAPER_TABLE_I_RESULTS[SELECTED_K_T][2]:g} dB, rattle-free)."
        )
    base = df[df["variant"] == info["base_variant"]]
    drop = _largest_drop(base) if len(base) else None
    if drop is not None:
        a, b, paper = PAPER_DROP
        text += (
            f" L_beta's largest fall between neighbouring k_t under {info['base_variant']} "
            f"is {drop}, against the paper's {paper:+.1f} dB from {a:g} to {b:g} N m/deg."
        )
    tol = _tolerance_text(df.attrs["tolerance"])
    if tol is not None:
        text += f" {tol[0].upper()}{tol[1:]}."
    return text + "\n"


def report(df: pandas.DataFrame, window: tuple[float, float]) -> str:
    """The study's Markdown report, generated from its DataFrame.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`clutch_stiffness_sweep` returns (with its ``attrs``
        ``"table3"``, ``"tolerance"``, ``"first_principles"`` and ``"ensemble"``).
    window : (float, float)
        The steady window ``(t_from, t_to)`` the metrics used, s (quoted in the text).

    Returns
    -------
    str
        The report, Markdown: the ensemble, the closed-form numbers, Table I per reading
        with intervals and verdicts, Table III with the paired differences, the
        tolerance check and the findings against the paper.
    """
    fp, t3 = df.attrs["first_principles"], df.attrs["table3"]
    info, tol = df.attrs["ensemble"], df.attrs["tolerance"]
    n = info["replicates"]
    lines = [
        "# Clutch pre-damper against neutral rattle (seeds/001, Tables I and III)",
        "",
        "Generated by `gearcore.studies.clutch_stiffness_sweep` from its DataFrame "
        "(`clutch_sweep.csv`); do not edit by hand. Model: `gearcore.presets.neutral_rattle` "
        "(paper values and documented choices in its docstring). Metrics over the steady "
        f"window {window[0]:g}–{window[1]:g} s; RMS of accelerations exact (quadrature on "
        "the solver steps).",
        "",
        "## The ensemble",
        "",
        f"The rattle is chaotic, so every number here is a statistic over {n} replicates "
        "per design: each starts with the initial velocities of flywheel, input and loose "
        f"gear moved by normal draws of {info['initial_velocity_rad_s']:g} rad/s (seed "
        f"{info['seed']}; replicate r of every design gets the same draw, so designs "
        f"compare pair by pair), at rtol {info['rtol']:g}. Cells are the mean with its "
        "95 % Student-t interval, `mean [low, high]` (the runs: `clutch_ensemble.csv`; "
        "per design and metric: `clutch_summary.csv`). Verdicts come from the intervals: "
        "L_beta *rattles (significant)* when its interval lies above 0 dB, *quiet "
        "(significant)* below, *within the noise* when it straddles 0 dB; a difference is "
        "*significant* when its interval excludes 0. The regime is read off a Poincaré "
        f"section (input and loose-gear velocities once per engine cycle, "
        f"{info['section_cycles']} cycles at the end of the run): *periodic* designs end "
        "on one orbit (one number: the interval is the solver's error), *chaotic* ones "
        "scatter (a distribution), *coexisting* ones settle on different orbits by "
        "replicate. The time traces, spectra and sound are one unperturbed run of each "
        "clutch.",
        "",
        "## The paper's closed-form numbers, recomputed",
        "",
        *_markdown_table(fp, ["quantity", "paper", "gearcore", "ratio", "how"]),
        "",
        "## Table I under each reading",
        "",
    ]
    header = [
        "k_t (N m/deg)",
        "r",
        "regime",
        "rattling replicates",
        "RI",
        "paper RI",
        "beta_rms",
        "paper beta_rms",
        "L_beta (dB)",
        "paper L_beta",
        "verdict",
        "change from stiffer (dB)",
        "impacts/s",
        "free flight",
        "isolation order 1 (%)",
        "isolation order 2 (%)",
    ]
    findings = []
    for label, sub in df.groupby("variant", sort=False):
        where = _transition(sub)
        drop = _largest_drop(sub)
        findings.append((label, sub, where))
        lines += [
            f"### {label}",
            "",
            f"Finding: {where} (paper: below 0 dB from 0.4 N m/deg on)"
            + (
                f"; the largest fall between neighbouring k_t (paper: "
                f"{PAPER_DROP[2]:+.1f} dB from {PAPER_DROP[0]:g} to {PAPER_DROP[1]:g} "
                f"N m/deg) is {drop}"
                if drop
                else ""
            )
            + f". Regime: {_regimes(sub)}.",
            "",
            "| " + " | ".join(header) + " |",
            "|" + "---|" * len(header),
        ]
        for _, r in sub.sort_values("k_t_nm_per_deg", ascending=False).iterrows():
            step = _ci_of(r, "l_beta_step_db") if math.isfinite(r["l_beta_step_db"]) else "–"
            cells = [
                f"{r['k_t_nm_per_deg']:g}",
                f"{r['r']:.3g}",
                str(r["regime"]),
                f"{r['rattling_replicates']} of {r['replicates']}",
                _ci_of(r, "rattle_index"),
                f"{r['paper_rattle_index']:g}",
                _ci_of(r, "beta_rms"),
                f"{r['paper_beta_rms']:g}",
                _ci_of(r, "l_beta_db"),
                f"{r['paper_l_beta_db']:g}",
                str(r["l_beta_verdict"]),
                step,
                _ci_of(r, "impacts_per_s"),
                _ci_of(r, "free_flight_fraction"),
                _ci_of(r, "isolation_order1_pct"),
                _ci_of(r, "isolation_order2_pct"),
            ]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    lines += [
        f"## Table III: conventional vs pre-damper ({SELECTED_K_T:g} N m/deg), "
        f"{info['base_variant']}",
        "",
        "The difference is pre-damper − conventional, paired by replicate. The paper's "
        "isolation is its vehicle measurement (Table III); its L_beta comes from its "
        "Table I (15.44 and 0.2 N m/deg).",
        "",
        "| metric | conventional | pre-damper | difference | verdict | paper conventional "
        "| paper pre-damper | paper difference | paper in CI |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in t3.iterrows():
        lines.append(
            f"| {r['metric']} | {_ci_of(r, 'conventional')} | {_ci_of(r, 'pre_damper')} | "
            f"{_ci_of(r, 'difference')} | {r['verdict']} | {r['paper_conventional']:g} | "
            f"{r['paper_pre_damper']:g} | {r['paper_difference']:+.2f} | "
            f"{'yes' if r['paper_in_ci'] else 'no'} |"
        )
    if tol is not None:
        rtols = sorted(tol["rtol"].unique(), reverse=True)
        lines += [
            "",
            "## The solver tolerance",
            "",
            "The same replicates at each tolerance: the mean [95 % CI], whether the mean "
            f"lies in the interval at rtol {min(rtols):g} (the reference) and, for L_beta, "
            "how many replicates rattle (impacts in the window); L_beta in dB, isolation "
            "in percentage points.",
            "",
            "| design | metric | " + " | ".join(f"rtol {r:g}" for r in rtols) + " |",
            "|---|---|" + "---|" * len(rtols),
        ]
        by = tol.set_index(["design", "metric", "rtol"])
        for (design, metric), _ in tol.groupby(["design", "metric"], sort=False):
            cells = []
            for r in rtols:
                x = by.loc[(design, metric, r)]
                mark = "" if x["within"] else f" (outside: {x['shift']:+.2g})"
                if math.isfinite(x["rattling_replicates"]):
                    mark += f"; {int(x['rattling_replicates'])} of {int(x['n'])} rattle"
                cells.append(_ci(x["mean"], x["ci_low"], x["ci_high"]) + mark)
            lines.append(f"| {design} | {metric} | " + " | ".join(cells) + " |")
    lines += ["", "## Agreement and disagreement with the paper (from the ensemble)", ""]
    reproduces = [label for label, _, where in findings if "negative between 0.5 and 0.4" in where]
    lines.append(
        "* The paper's fall below 0 dB between 0.5 and 0.4 N m/deg appears, significantly, "
        "under: " + (", ".join(reproduces) if reproduces else "none of the readings") + "."
    )
    sel = _at_selected(df)
    quiet = sel[sel["l_beta_db_ci_high"] < 0]["variant"].tolist()
    noise = sel[sel["l_beta_verdict"] == "within the noise"]["variant"].tolist()
    lines.append(
        f"* Its selected {SELECTED_K_T:g} N m/deg is rattle-free (L_beta significantly "
        "< 0 dB) under: "
        + (", ".join(quiet) if quiet else "none of the readings")
        + (f"; within the noise under: {', '.join(noise)}" if noise else "")
        + "."
    )
    by3 = t3.set_index("metric")
    parts = []
    for metric, what in (
        ("isolation_order1_pct", "isolation at order 1"),
        ("isolation_order2_pct", "isolation at order 2"),
        ("l_beta_db", "L_beta"),
    ):
        r = by3.loc[metric]
        unit = " dB" if metric == "l_beta_db" else " points"
        same = np.sign(r["difference"]) == np.sign(r["paper_difference"])
        parts.append(
            f"{what} {_ci_of(r, 'difference')}{unit} ({r['verdict']}"
            + ("; the paper's direction" if same and r["verdict"] == "significant" else "")
            + f"; paper {r['paper_difference']:+.1f}{unit})"
        )
    lines.append(
        "* The pre-damper against the conventional clutch (Table III): " + "; ".join(parts) + "."
    )
    silent = df[df["rattling_replicates"] == 0]
    if len(silent):
        where_silent = "; ".join(
            f"{label} at k_t = {_ks(sub['k_t_nm_per_deg'])} N m/deg"
            for label, sub in silent.groupby("variant", sort=False)
        )
        low, high = silent["l_beta_db"].min(), silent["l_beta_db"].max()
        level = f"{low:.2f} dB" if f"{low:.2f}" == f"{high:.2f}" else f"{low:.2f} to {high:.2f} dB"
        lines.append(
            f"* No replicate impacts in the window under {where_silent}, yet L_beta is "
            f"{level} there: beta compares the input gear's acceleration with the "
            "deceleration the drag alone gives the loose gear, so an L_beta slightly above "
            "0 dB does not by itself mean impacts."
        )
    tol_text = _tolerance_text(tol)
    if tol_text is not None:
        lines.append(f"* Solver tolerance: {tol_text}.")
    lines.append(
        "* The paper's RI and beta_rms are nearly constant for all stiff clutches (18–20) "
        "and drop by a factor 5 at once: a linear driveline cannot do that (its "
        "transmissibility changes smoothly with r). The jump comes from the nonlinear "
        "parts — the 9° idle stage running into the main spring, the friction locking the "
        "pre-damper — and depends on the excitation level, which the paper does not give; "
        "the excitation here is a documented choice, not a fit."
    )
    lines.append(
        "* The paper's natural frequencies are not reproducible from its own data (its "
        "20.15 rad/s for 0.2 N m/deg is √(k(J1+J2)/(J1J2)) = 51 rad/s; 20.15 rad/s "
        "follows with J2 = 0.047 kg m², ten times the stated 0.0047); its r = 0.18 → "
        "1.61 matches the free-free frequency at engine order 1 (0.19 → 1.64)."
    )
    lines.append("")
    return "\n".join(lines)


def _write(out: Path, df, ens: Ensemble, nominal: dict, window, base_label) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from scipy.io import wavfile

    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(out / "clutch_sweep.csv", index=False)
    df.attrs["table3"].to_csv(out / "clutch_table3.csv", index=False)
    df.attrs["first_principles"].to_csv(out / "clutch_first_principles.csv", index=False)
    (out / "clutch_sweep.md").write_text(report(df, window), encoding="utf-8")
    (out / "clutch_headline.md").write_text(headline(df), encoding="utf-8")

    def errorbars(ax, name: str, column: str, scale: float = 1.0) -> None:
        for k, (label, sub) in enumerate(df.groupby("variant", sort=False)):
            sub = sub.sort_values("k_t_nm_per_deg")
            color = f"C{k % 10}"
            for r in sub.itertuples():
                y = ens.samples(column, int(r.design)) * scale
                ax.plot(np.full(len(y), r.k_t_nm_per_deg), y, ".", color=color, ms=2, alpha=0.5)
            m = sub[name].to_numpy() * scale
            lo, hi = sub[f"{name}_ci_low"].to_numpy() * scale, sub[f"{name}_ci_high"] * scale
            ax.errorbar(
                sub.k_t_nm_per_deg,
                m,
                yerr=[np.nan_to_num(m - lo), np.nan_to_num(hi.to_numpy() - m)],
                fmt="o-",
                color=color,
                ms=4,
                capsize=3,
                lw=1,
                label=label,
            )

    # L_beta and RI against k_t, every reading (mean, 95 % CI, replicates as dots), with
    # the paper and the 0 dB line.
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    errorbars(ax1, "l_beta_db", METRICS["l_beta_db"])
    errorbars(ax2, "rattle_index", METRICS["rattle_index"])
    paper = df.drop_duplicates("k_t_nm_per_deg").sort_values("k_t_nm_per_deg")
    ax1.plot(paper.k_t_nm_per_deg, paper.paper_l_beta_db, "k*--", label="paper (Table I)")
    ax2.plot(paper.k_t_nm_per_deg, paper.paper_rattle_index, "k*--", label="paper (Table I)")
    ax1.set_xscale("log")
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax1.axhline(0.0, color="red", lw=1)
    n = df.attrs["ensemble"]["replicates"]
    ax1.set(
        xlabel="idle-stage stiffness k_t [N m/deg]",
        ylabel="L_beta [dB]",
        title=f"Rattle level (0 dB: threshold); mean, 95 % CI, {n} replicates",
    )
    ax2.set(
        xlabel="idle-stage stiffness k_t [N m/deg]",
        ylabel="rattle index RI [–]",
        title="Rattle index",
    )
    for ax in (ax1, ax2):
        ax.grid(True, which="both", lw=0.4, alpha=0.6)
    ax1.legend(fontsize=8)
    fig.savefig(out / "clutch_lbeta.png", dpi=110)
    plt.close(fig)

    # Contact: share of the window in free flight.
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    errorbars(ax, "free_flight_fraction", METRICS["free_flight_fraction"], 100.0)
    ax.set_xscale("log")
    ax.set(
        xlabel="idle-stage stiffness k_t [N m/deg]",
        ylabel="mesh out of contact [% of time]",
        title="Free flight of the loose gear (mean, 95 % CI)",
    )
    ax.grid(True, which="both", lw=0.4, alpha=0.6)
    ax.legend(fontsize=8)
    fig.savefig(out / "clutch_contact.png", dpi=110)
    plt.close(fig)

    # Accelerations in time (cf. the paper's Figs. 8-9) and their spectra (Figs. 13-14),
    # one unperturbed run of each clutch.
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True, layout="constrained")
    fig2, axes2 = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ax, ax2, name in zip(axes, axes2, ("conventional", "pre-damper")):
        sol = nominal[name]
        s = sol.window(window)
        t = sol.t[s]
        for dof in ("flywheel", "input"):
            ax.plot(t, sol.acceleration(dof)[s], lw=0.7, label=dof)
            x = sol.acceleration(dof)[s]
            f, spec = spectrum.amplitude_spectrum(x - x.mean(), 1.0 / (sol.t[1] - sol.t[0]))
            ax2.semilogy(f, spec, lw=0.8, label=dof)
        ax.set(ylabel="acceleration [rad/s²]", title=f"{name} clutch ({base_label})")
        ax.legend(fontsize=8)
        ax.grid(True, lw=0.4, alpha=0.6)
        f1 = presets.PAPER_IDLE_SPEED / (2 * math.pi)
        for k in (1, 2):
            ax2.axvline(k * f1, color="grey", lw=0.6, ls=":")
        ax2.set(
            xlim=(0, 100),
            xlabel="frequency [Hz] (dotted: engine orders 1, 2)",
            ylabel="amplitude [rad/s²]",
            title=f"{name}: spectrum",
        )
        ax2.legend(fontsize=8)
        ax2.grid(True, lw=0.4, alpha=0.6)
    axes[-1].set_xlabel("time [s]")
    fig.savefig(out / "clutch_time.png", dpi=110)
    fig2.savefig(out / "clutch_spectra.png", dpi=110)
    plt.close(fig)
    plt.close(fig2)

    # Listen: the loose gear with the conventional clutch and with the pre-damper, on one
    # amplitude scale so that the quieter one sounds quieter.
    pairs = [
        ("clutch_conventional.wav", nominal["conventional"]),
        ("clutch_predamper.wav", nominal["pre-damper"]),
    ]
    scale = max(float(np.max(np.abs(s.acceleration("loose")))) for _, s in pairs) or 1.0
    for name, sol in pairs:
        fs = int(round(1.0 / (sol.t[1] - sol.t[0])))
        x = sol.acceleration("loose") / scale
        wavfile.write(out / name, fs, (0.9 * 32767 * x).astype(np.int16))
