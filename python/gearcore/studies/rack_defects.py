"""The rack-defect study of the dual-idler gear–rack paper (Han et al. 2025,
doi:10.59400/sv3284, §§3–4, Figs. 8, 10, 13, 14): four rack conditions × {rigid,
floating idler}, the housing's vibration severity, peak acceleration and impacts, and the
floating idler's reduction next to the paper's.

The device is :func:`gearcore.presets.dual_idler_rack` (constant-speed descent at
0.5 m/s, gravity preloading the meshes), all four meshes geometric
(:data:`TOOTH_CONTACT`: the tooth corners carry the contact off the line of action, each
rack tooth its own centre distance, as the paper's off-line meshing of §2.2). The
defect magnitudes are gearcore's choices (the paper plots them without numbers), fixed
before any comparison; they sit in the
middle section of the rack (seed Fig. 5: standard sections either side), ahead of both
idlers, so that both pass it during the run:

- centre-distance step: +0.1 mm at the joint before rack tooth 8;
- gradual centre distance: +0.1 mm over teeth 8–18 (smoothstep);
- pitch gap: 0.1 mm at the joint before tooth 8, half of it on each neighbouring pitch;
- random pitch: teeth 8–18, uniform ±20 µm (seed 2026).

The report also checks the seed's §5.2 (a centre-distance increase excites more than a
decrease) with ±0.1 mm steps on the rigid device.

Metrics over the whole run: ``V_s`` (:mod:`gearcore.analysis.severity`, housing x and y,
10–1000 Hz, mm/s), the peak |housing x acceleration| (m/s²), the number of contact
impacts of all meshes; ``reduction_pct = 100 (1 − floating/rigid)`` of V_s.

Most runs rattle, so one run's V_s is one sample: the headline numbers come from an
ensemble (:func:`gearcore.ensemble`) of :data:`REPLICATES` replicates per design, each
started 1e-3 (m/s, rad/s) off the static equilibrium's velocities (normal draws,
:func:`gearcore.simulation.perturb.initial`) and, under random pitch, on its own rack realization
(seeded from the replicate: rigid and floating replicate r share it). Reductions are
paired by replicate, with Fieller's 95 % interval (:mod:`gearcore.analysis.uncertainty`); a
reduction is *significant* when its interval excludes 0. The same ensemble at rtol
1e-6 and 1e-10 says whether a mean moves outside its interval with the tolerance.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import gears, presets
from gearcore.analysis.severity import vibration_severity
from gearcore.simulation import perturb
from gearcore.simulation.ensembles import Ensemble, ensemble
from gearcore.simulation.run import simulate

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "CONDITIONS",
    "PAPER_REDUCTION_PCT",
    "TOOTH_CONTACT",
    "REPLICATES",
    "RTOLS",
    "conditions",
    "consistency",
    "headline",
    "idler_passages",
    "lumped_centre_steps",
    "design_space",
    "design_space_lines",
    "reductions",
    "report",
    "run",
    "run_ensemble",
]

#: The paper's effective-vibration reductions by the floating idler (§5, Fig. 14), %.
PAPER_REDUCTION_PCT = {
    "centre_distance_step": 57.01,
    "gradual_centre_distance": 5.3,
    "pitch_gap": 23.4,
    "random_pitch": 60.5,
}
CONDITIONS = tuple(PAPER_REDUCTION_PCT)
PITCH_CONDITIONS = ("pitch_gap", "random_pitch")
CD_CONDITIONS = ("centre_distance_step", "gradual_centre_distance")

DEFECT_TOOTH = 8
SPEED = 0.5  # m/s
DT = 2e-5  # s: the severity band's upper edge (1 kHz) needs dt <= 50 µs
REPLICATES = 10  # per design: 95 % intervals of a few points on the reductions
SEED = 2026
RTOLS = (1e-6, 1e-8, 1e-10)  # the ensemble's default (1e-8) checked against both sides
# m/s or rad/s: the replicates' initial deviation (sd), about the device's own vibration
# (V_s 0.6-4 mm/s): a real start is not known better. 1e-6 left the replicates of a
# 1.2 s run too alike: their intervals missed the shift rtol 1e-6 -> 1e-10 causes.
INITIAL_VELOCITY = 1e-3
# The meshes' tooth ends (presets.dual_idler_rack's tooth_contact): a defect is off-line
# meshing, so geometry decides where a displaced tooth takes its load; and the healthy
# baseline is then not a prescribed stiffness wave.
TOOTH_CONTACT = "geometric"
RANDOM_PITCH_COUNT, RANDOM_PITCH_AMPLITUDE = 11, 20e-6  # teeth 8-18, uniform +-20 µm
#: The design space of the floating idler's springs (N/m, x and y; the preset's 2e6 in
#: the middle), each against the rigid device, :data:`DESIGN_REPLICATES` paired
#: replicates per design at rtol 1e-8.
FLOAT_STIFFNESS = (2e5, 6e5, 2e6, 6e6, 2e7)
DESIGN_REPLICATES = 4


def conditions() -> dict[str, gears.RackErrors]:
    """The four rack conditions (module docstring).

    Returns
    -------
    dict of str to gearcore.gears.RackErrors
        Keyed by :data:`CONDITIONS` (``centre_distance_step``,
        ``gradual_centre_distance``, ``pitch_gap``, ``random_pitch``): each condition's
        rack errors (m) on the default device's rack pitch (25.1327 mm), the defect
        from rack tooth :data:`DEFECT_TOOTH` on.
    """
    pitch = presets.dual_idler_geometry()["rack"].pitch
    base = gears.RackErrors(pitch)
    j = DEFECT_TOOTH
    return {
        "centre_distance_step": base.with_centre_distance_step(j, 0.1e-3),
        "gradual_centre_distance": base.with_centre_distance_drift(j, j + 10, 0.1e-3),
        "pitch_gap": base.with_pitch_gap(j, 0.1e-3, spread=(0.5,)),
        "random_pitch": base.with_random_pitch(
            j, RANDOM_PITCH_COUNT, RANDOM_PITCH_AMPLITUDE, seed=2026
        ),
    }


#: The ensemble's designs: the four conditions rigid and floating, and the §5.2 pair of
#: ±0.1 mm centre-distance steps on the rigid device.
DESIGNS = [(c, v) for c in CONDITIONS for v in ("rigid", "floating")] + [
    ("cd_increase", "rigid"),
    ("cd_decrease", "rigid"),
]


def _errors(condition: str, rng: Any) -> gears.RackErrors:
    pitch = presets.dual_idler_geometry()["rack"].pitch
    if condition == "random_pitch":  # the replicate's own rack
        seed = int(rng.integers(0, 2**31 - 1))
        return gears.RackErrors(pitch).with_random_pitch(
            DEFECT_TOOTH, RANDOM_PITCH_COUNT, RANDOM_PITCH_AMPLITUDE, seed=seed
        )
    if condition in ("cd_increase", "cd_decrease"):
        step = 0.1e-3 if condition == "cd_increase" else -0.1e-3
        return gears.RackErrors(pitch).with_centre_distance_step(DEFECT_TOOTH, step)
    return conditions()[condition]


def _device(condition: str, variant: str, rng: Any) -> Any:
    """One design of the ensemble (a module-level function: it pickles)."""
    errors = _errors(condition, rng)
    return presets.dual_idler_rack(
        floating=variant == "floating", errors=errors, speed=SPEED, tooth_contact=TOOTH_CONTACT
    )


def _severity(sol: Any) -> float:
    return float(vibration_severity(sol, ("housing_x", "housing_y"))["V_s"])


def _impacts(sol: Any) -> float:
    ev = sol.events
    return float(np.sum(ev["kind"] == "impact")) if len(ev) else 0.0


def _peak(sol: Any) -> float:
    return float(np.max(np.abs(sol.acceleration("housing_x"))))


def _run_time(quick: bool) -> float:
    # Idler 1 starts half the spacing behind the housing centre; the run lasts until it
    # has passed the defect section's end (tooth j + 10) by two pitches (quick: until
    # idler 2, half the spacing ahead, is three pitches past the defect's start).
    geo = presets.dual_idler_geometry()
    pitch, s = geo["rack"].pitch, geo["spacing"]
    end = (
        (DEFECT_TOOTH + 3) * pitch - 0.5 * s
        if quick  # idler 2 over the defect only
        else (DEFECT_TOOTH + 12) * pitch + 0.5 * s
    )
    return math.ceil(end / SPEED / 0.01) * 0.01


def _one(name: str, errors: gears.RackErrors, floating: bool, t_end: float) -> dict[str, Any]:
    m = presets.dual_idler_rack(
        floating=floating, errors=errors, speed=SPEED, tooth_contact=TOOTH_CONTACT
    )
    sol = simulate(m, t_end=t_end, dt=DT)
    sev = vibration_severity(sol, ("housing_x", "housing_y"))
    return {
        "condition": name,
        "variant": "floating" if floating else "rigid",
        "V_s_mm_s": sev["V_s"],
        "V_x_mm_s": sev["housing_x"],
        "V_y_mm_s": sev["housing_y"],
        "peak_accel_m_s2": _peak(sol),
        "impacts": int(_impacts(sol)),
        "_sol": sol,
    }


def run(
    out: str | Path,
    quick: bool = False,
    *,
    replicates: int | None = None,
    rtols: tuple[float, ...] | None = None,
    progress: bool = False,
) -> pandas.DataFrame:
    """Run the study, write ``rack_defects.csv``, ``rack_defects.md`` and the figures
    (``rack_acceleration.png``, ``rack_errors.png``, ``rack_severity.png``), the
    ensemble's ``rack_ensemble.csv`` (one row per design × replicate × rtol),
    ``rack_reductions.csv`` (per condition and rtol, with intervals), the floating
    idler's design space (:func:`design_space`: ``rack_design_space.csv`` and
    ``rack_design_space.png``, a section of the report) and ``rack_headline.md`` (the
    sentence the README quotes) under ``out``; return the
    nominal runs' DataFrame (one row per condition and variant, with the paper's
    reduction on the floating rows).

    Parameters
    ----------
    out : str or pathlib.Path
        Folder for the files, created (with its parents) if missing; existing files of
        the same names are overwritten.
    quick : bool, default False
        Run until idler 2 is three rack pitches past the defect's start instead of
        until idler 1 has passed the whole defect section (a shorter run for tests),
        with 3 replicates at rtol 1e-8 only unless given.
    replicates : int, optional
        Replicates per design (default :data:`REPLICATES`; quick: 3).
    rtols : tuple of float, optional
        The tolerances of the ensemble, 1e-8 among them (default :data:`RTOLS`; quick:
        ``(1e-8,)``). The smallest is the reference of the consistency check.
    progress : bool, default False
        Progress bars on a terminal.

    Returns
    -------
    pandas.DataFrame
        Eight rows, :data:`CONDITIONS` × (``rigid``, ``floating``), columns
        ``condition``, ``variant``, ``V_s_mm_s``, ``V_x_mm_s``, ``V_y_mm_s`` (housing
        vibration severity, mm/s), ``peak_accel_m_s2`` (largest |housing x
        acceleration|, m/s²), ``impacts`` (contact impacts of all meshes),
        ``reduction_pct`` and ``paper_reduction_pct`` (%, floating rows; NaN on the
        rigid ones), ``approach_speed_max_m_s`` (largest rack-mesh impact approach
        speed, m/s) and ``offline_delta_v_m_s`` (the off-line contact Δv, m/s; NaN
        without pitch errors): the nominal (unperturbed) runs. The same table is
        written to ``rack_defects.csv``; the ensemble's statistics are in
        ``df.attrs["reductions"]`` (``rack_reductions.csv``).

    Raises
    ------
    gearcore.IntegrationError
        If a nominal run's integration fails.
    ValueError
        If ``rtols`` lacks 1e-8 or ``replicates`` is below 2.
    """
    import pandas as pd

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_end = _run_time(quick)
    n_rep = (3 if quick else REPLICATES) if replicates is None else replicates
    tolerances = ((1e-8,) if quick else RTOLS) if rtols is None else tuple(rtols)
    if 1e-8 not in tolerances:
        raise ValueError(f"rtols must include the default 1e-8, got {rtols!r}")
    errs = conditions()
    rows = [_one(name, errs[name], fl, t_end) for name in CONDITIONS for fl in (False, True)]
    sols = {(r["condition"], r["variant"]): r.pop("_sol") for r in rows}
    df = pd.DataFrame(rows)
    rigid = df[df.variant == "rigid"].set_index("condition")["V_s_mm_s"]
    df["reduction_pct"] = [
        100.0 * (1.0 - r.V_s_mm_s / rigid[r.condition]) if r.variant == "floating" else float("nan")
        for r in df.itertuples()
    ]
    df["paper_reduction_pct"] = [
        PAPER_REDUCTION_PCT[r.condition] if r.variant == "floating" else float("nan")
        for r in df.itertuples()
    ]
    df["approach_speed_max_m_s"] = [
        _approach(sols[(r.condition, r.variant)]) for r in df.itertuples()
    ]
    df["offline_delta_v_m_s"] = [_offline(errs[r.condition]) for r in df.itertuples()]
    df.to_csv(out / "rack_defects.csv", index=False)
    _figures(out, sols, errs)

    runs = {r: run_ensemble(t_end, n_rep, rtol=r, progress=progress) for r in tolerances}
    table = pd.concat([e.table.assign(rtol=r) for r, e in runs.items()], ignore_index=True)
    table.to_csv(out / "rack_ensemble.csv", index=False)
    red = consistency({r: reductions(e) for r, e in runs.items()})
    red.to_csv(out / "rack_reductions.csv", index=False)
    _reduction_figure(out, red)
    main = runs[1e-8]
    cd = {
        label: main.estimate("V_s_mm_s", {"condition": f"cd_{label}", "variant": "rigid"})
        for label in ("increase", "decrease")
    }
    df.attrs["reductions"] = red
    lumped = lumped_centre_steps(t_end)
    # quick: the main ensemble's replicates and the preset's stiffness among two, so that
    # its row must equal the main ensemble's reduction (the same paired runs).
    space = design_space(
        t_end,
        n_rep if quick else DESIGN_REPLICATES,
        stiffness=FLOAT_STIFFNESS[2:4] if quick else FLOAT_STIFFNESS,
        progress=progress,
    )
    space.to_csv(out / "rack_design_space.csv", index=False)
    df.attrs["design_space"] = space
    _design_figure(out, space)
    text = report(df, t_end, red, cd, n_rep, lumped)
    (out / "rack_defects.md").write_text(text + "\n" + "\n".join(design_space_lines(space)))
    (out / "rack_headline.md").write_text(headline(red, n_rep))
    return df


def lumped_centre_steps(t_end: float) -> dict[str, float]:
    """The rigid device's V_s (mm/s) under the ±0.1 mm centre-distance steps with the
    lumped rack mesh (``tooth_contact="lumped"``), one nominal run each: the comparison
    that shows what the geometric mesh changes in §5.2.

    Parameters
    ----------
    t_end : float
        Duration of each run, s.

    Returns
    -------
    dict of str to float
        ``{"increase": V_s, "decrease": V_s}``.
    """
    out = {}
    for label in ("increase", "decrease"):
        m = presets.dual_idler_rack(
            errors=_errors(f"cd_{label}", None), speed=SPEED, tooth_contact="lumped"
        )
        out[label] = _severity(simulate(m, t_end=t_end, dt=DT))
    return out


def _spring_device(condition: str, variant: str, float_stiffness: float, rng: Any) -> Any:
    """One design of the design space (a module-level function: it pickles)."""
    kw = {"float_stiffness": float_stiffness} if variant == "floating" else {}
    return presets.dual_idler_rack(
        floating=variant == "floating",
        errors=_errors(condition, rng),
        speed=SPEED,
        tooth_contact=TOOTH_CONTACT,
        **kw,
    )


def design_space(
    t_end: float,
    replicates: int = DESIGN_REPLICATES,
    *,
    stiffness: tuple[float, ...] = FLOAT_STIFFNESS,
    conditions: tuple[str, ...] = CONDITIONS,
    seed: int = SEED,
    progress: bool = False,
) -> pandas.DataFrame:
    """The floating idler's reduction of V_s against its spring stiffness, per rack
    condition: which springs help, and how much (seed §4.1 gives none).

    Every stiffness runs against the rigid device on the same replicates (the
    perturbations of :func:`run_ensemble`, paired by replicate: with the same seed and
    the preset's 2e6 N/m the reduction is the main ensemble's).

    Parameters
    ----------
    t_end : float
        Duration of each run, s.
    replicates : int
        Replicates per design (at least 2).
    stiffness : tuple of float
        Spring stiffnesses, N/m (x and y).
    conditions : tuple of str
        Rack conditions, of :data:`CONDITIONS`.
    seed : int
        Seed of the perturbations.
    progress : bool
        A progress bar on a terminal.

    Returns
    -------
    pandas.DataFrame
        One row per condition × stiffness: ``condition``, ``float_stiffness`` (N/m),
        ``reduction_pct`` with ``reduction_ci_low``/``reduction_ci_high`` (paired,
        Fieller), ``significant`` (the interval excludes 0), ``best`` (the largest mean
        reduction of its condition), ``paper_reduction_pct``, ``n``.
    """
    import pandas as pd

    rows = []
    for c in conditions:
        rows.append((c, "rigid", float("nan")))
        rows += [(c, "floating", float(k)) for k in stiffness]
    designs = pd.DataFrame(rows, columns=["condition", "variant", "float_stiffness"])
    ens = ensemble(
        _spring_device,
        replicates,
        perturb=perturb.initial(velocity=INITIAL_VELOCITY),
        parameters=designs,
        t_end=t_end,
        dt=DT,
        metrics={"V_s_mm_s": _severity},
        seed=seed,
        progress=progress,
    )
    out = []
    for c in conditions:
        rigid = {"condition": c, "variant": "rigid"}
        for k in stiffness:
            red = ens.compare(
                "V_s_mm_s",
                rigid,
                {"condition": c, "variant": "floating", "float_stiffness": float(k)},
                kind="reduction",
            )
            out.append(
                {
                    "condition": c,
                    "float_stiffness": float(k),
                    "reduction_pct": red.mean,
                    "reduction_ci_low": red.ci_low,
                    "reduction_ci_high": red.ci_high,
                    "significant": not (red.ci_low <= 0.0 <= red.ci_high),
                    "paper_reduction_pct": PAPER_REDUCTION_PCT[c],
                    "n": red.n,
                }
            )
    df = pd.DataFrame(out)
    df["best"] = df.groupby("condition")["reduction_pct"].transform("max") == df["reduction_pct"]
    return df


def design_space_lines(space: pandas.DataFrame) -> list[str]:
    """The report's design-space section, generated from :func:`design_space`'s table.

    Parameters
    ----------
    space : pandas.DataFrame
        :func:`design_space`'s table.

    Returns
    -------
    list of str
        Markdown lines.
    """
    ks = sorted(space.float_stiffness.unique())
    lines = [
        "## Design space: the floating idler's springs",
        "",
        f"Reduction of V_s (%, mean [95 % CI], {int(space.n.min())} paired replicates per "
        "design, rtol 1e-8) against the springs' stiffness (x and y; the preset's "
        "2e6 N/m is the main ensemble's design); **bold**: the best of its condition.",
        "",
        "| condition | " + " | ".join(f"{k:.0e} N/m" for k in ks) + " | paper (%) |",
        "|---|" + "---|" * (len(ks) + 1),
    ]
    for c, rows in space.groupby("condition", sort=False):
        cells = []
        for k in ks:
            r = rows[rows.float_stiffness == k].iloc[0]
            text = _ci(r.reduction_pct, r.reduction_ci_low, r.reduction_ci_high)
            cells.append(f"**{text}**" if r.best else text)
        lines.append(
            f"| {c.replace('_', ' ')} | "
            + " | ".join(cells)
            + f" | {rows.paper_reduction_pct.iloc[0]:g} |"
        )
    lines.append("")
    helps = []
    for c, rows in space.groupby("condition", sort=False):
        best = rows[rows.best].iloc[0]
        sig = rows[rows.significant & (rows.reduction_pct > 0)]
        at = ", ".join(f"{k:.0e}" for k in sig.float_stiffness)
        helps.append(
            f"{c.replace('_', ' ')}: best {best.reduction_pct:.1f} % at "
            f"{best.float_stiffness:.0e} N/m"
            + (
                f", significant reductions at {at} N/m"
                if len(sig)
                else ", no significant reduction at any stiffness"
            )
        )
    lines += ["Per condition: " + "; ".join(helps) + ".", ""]
    return lines


def consistency(by_rtol: dict[float, pandas.DataFrame]) -> pandas.DataFrame:
    """The reductions of every tolerance in one table, each mean checked against the
    reference (smallest) tolerance's interval.

    Parameters
    ----------
    by_rtol : dict of float to DataFrame
        ``rtol -> reductions(ensemble at that rtol)``.

    Returns
    -------
    pandas.DataFrame
        The rows of :func:`reductions` with ``rtol``, ``shift_pct_points`` (the
        reduction's mean minus the reference's, percentage points) and
        ``within_reference_ci`` (the mean lies in the reference tolerance's interval;
        True on the reference rows) and ``consistent`` (the shift lies within the
        combined 95 % half-width √(h² + h_ref²) of the two means: the tolerance changes
        nothing the replicates can resolve).
    """
    import pandas as pd

    ref_rtol = min(by_rtol)
    ref = by_rtol[ref_rtol].set_index("condition")
    parts = []
    for r in sorted(by_rtol, reverse=True):
        part = by_rtol[r].copy()
        part.insert(1, "rtol", r)
        part["shift_pct_points"] = [
            float(m - ref.loc[c, "reduction_pct"])
            for c, m in zip(part["condition"], part["reduction_pct"])
        ]
        # Two ensembles' means differ by chance too: consistent when the shift lies
        # within the combined 95 % half-width sqrt(h^2 + h_ref^2) (each h the interval's
        # mean half-width; Fieller intervals are nearly symmetric here).
        half = (part["reduction_ci_high"] - part["reduction_ci_low"]) / 2
        ref_half = [
            (ref.loc[c, "reduction_ci_high"] - ref.loc[c, "reduction_ci_low"]) / 2
            for c in part["condition"]
        ]
        part["consistent"] = [
            bool(abs(d) <= math.hypot(h, hr)) or not math.isfinite(h + hr)
            for d, h, hr in zip(part["shift_pct_points"], half, ref_half)
        ]
        part["within_reference_ci"] = [
            bool(ref.loc[c, "reduction_ci_low"] <= m <= ref.loc[c, "reduction_ci_high"])
            for c, m in zip(part["condition"], part["reduction_pct"])
        ]
        parts.append(part)
    return pd.concat(parts, ignore_index=True)


def _ci(mean: float, low: float, high: float, digits: int = 1) -> str:
    return f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def headline(red: pandas.DataFrame, replicates: int) -> str:
    """The sentence the README quotes: the floating idler's reduction per condition at
    rtol 1e-8 with its interval and significance.

    Parameters
    ----------
    red : pandas.DataFrame
        :func:`consistency`'s table.
    replicates : int
        Replicates per design (stated).

    Returns
    -------
    str
        One Markdown paragraph, ending in a newline.
    """
    main = red[red.rtol == 1e-8].set_index("condition")
    parts = []
    for c in CONDITIONS:
        r = main.loc[c]
        verdict = "significant" if r.significant else "not significant"
        parts.append(
            f"{c.replace('_', ' ')} "
            f"{_ci(r.reduction_pct, r.reduction_ci_low, r.reduction_ci_high)} % "
            f"({verdict}; paper {PAPER_REDUCTION_PCT[c]:g} %)"
        )
    stable = red.groupby("condition")["consistent"].all()
    shift = red.groupby("condition")["shift_pct_points"].agg(lambda s: float(s.abs().max()))
    moved = [
        f"{c.replace('_', ' ')} (by up to {shift[c]:.2g} points)"
        for c in CONDITIONS
        if not stable.get(c, True)
    ]
    tolerances = ", ".join(f"{r:g}" for r in sorted(red.rtol.unique(), reverse=True))
    rtol_text = (
        f"at rtol {tolerances} every mean agrees with the tightest tolerance's within "
        "their combined 95 % half-width"
        if not moved
        else f"at rtol {tolerances} the mean moves beyond the combined 95 % half-width of "
        f"the tightest tolerance's for {', '.join(moved)}"
    )
    return (
        f"Floating idler's reduction of V_s, mean [95 % CI] over {replicates} paired "
        f"replicates per design: {'; '.join(parts)}; {rtol_text}.\n"
    )


def run_ensemble(
    t_end: float,
    replicates: int = REPLICATES,
    *,
    seed: int = SEED,
    rtol: float = 1e-8,
    progress: bool = True,
) -> Ensemble:
    """The study's ensemble: :data:`DESIGNS` × ``replicates`` perturbed runs.

    Parameters
    ----------
    t_end : float
        Duration of each run, s.
    replicates : int
        Replicates per design (at least 2).
    seed : int
        Seed of the perturbations (initial deviations, random pitch realizations).
    rtol : float
        Relative tolerance of every run.
    progress : bool
        A progress bar on a terminal.

    Returns
    -------
    gearcore.simulation.ensembles.Ensemble
        Parameters ``condition`` and ``variant``; metrics ``V_s_mm_s``, ``impacts``,
        ``peak_accel_m_s2``.
    """
    import pandas as pd

    designs = pd.DataFrame(DESIGNS, columns=["condition", "variant"])
    return ensemble(
        _device,
        replicates,
        perturb=perturb.initial(velocity=INITIAL_VELOCITY),
        parameters=designs,
        t_end=t_end,
        dt=DT,
        metrics={"V_s_mm_s": _severity, "impacts": _impacts, "peak_accel_m_s2": _peak},
        seed=seed,
        rtol=rtol,
        progress=progress,
    )


def reductions(ens: Ensemble) -> pandas.DataFrame:
    """Per condition: V_s of both variants and the floating idler's paired reduction,
    each with its 95 % interval.

    Parameters
    ----------
    ens : gearcore.simulation.ensembles.Ensemble
        :func:`run_ensemble`'s result.

    Returns
    -------
    pandas.DataFrame
        One row per condition of :data:`CONDITIONS`: ``V_s_rigid``, ``V_s_floating``
        (mean, mm/s) with ``_ci_low``/``_ci_high``, ``reduction_pct`` with
        ``reduction_ci_low``/``reduction_ci_high`` (paired, Fieller), ``significant``
        (the interval excludes 0), ``paper_reduction_pct``, ``paper_in_ci`` and ``n``
        (pairs).
    """
    import pandas as pd

    rows = []
    for c in CONDITIONS:
        rigid = {"condition": c, "variant": "rigid"}
        floating = {"condition": c, "variant": "floating"}
        r = ens.estimate("V_s_mm_s", rigid)
        f = ens.estimate("V_s_mm_s", floating)
        red = ens.compare("V_s_mm_s", rigid, floating, kind="reduction")
        paper = PAPER_REDUCTION_PCT[c]
        rows.append(
            {
                "condition": c,
                "V_s_rigid": r.mean,
                "V_s_rigid_ci_low": r.ci_low,
                "V_s_rigid_ci_high": r.ci_high,
                "V_s_floating": f.mean,
                "V_s_floating_ci_low": f.ci_low,
                "V_s_floating_ci_high": f.ci_high,
                "reduction_pct": red.mean,
                "reduction_ci_low": red.ci_low,
                "reduction_ci_high": red.ci_high,
                "significant": not (red.ci_low <= 0.0 <= red.ci_high),
                "paper_reduction_pct": paper,
                "paper_in_ci": bool(red.ci_low <= paper <= red.ci_high),
                "n": red.n,
            }
        )
    return pd.DataFrame(rows)


def _approach(sol: Any) -> float:
    """Largest normal approach speed |δ'| at the rack meshes' impacts, m/s (0: none)."""
    ev = sol.events
    if not len(ev):
        return 0.0
    hit = ev[(ev["kind"] == "impact") & ev["element"].str.startswith("rack_mesh")]
    return float(hit["approach_speed"].max()) if len(hit) else 0.0


def _offline(errors: gears.RackErrors) -> float:
    """Off-line contact Δv (:func:`gearcore.gears.offline_contact`, m/s) for the
    largest tooth-to-tooth step of the tooth position error (NaN without pitch errors)."""
    span = errors.deviated_teeth
    if span is None:
        return float("nan")
    j = np.arange(span[0] - 1, span[1] + 2)
    step = float(np.max(np.abs(np.diff(errors.tooth_position(j)))))
    geo = presets.dual_idler_geometry()
    return gears.offline_contact(geo["rack_pair"], step, speed=SPEED)["delta_v"]


def report(
    df: pandas.DataFrame,
    t_end: float,
    red: pandas.DataFrame,
    cd_sign: dict[str, Any] | None = None,
    replicates: int = REPLICATES,
    lumped: dict[str, float] | None = None,
) -> str:
    """The Markdown comparison with the paper's conclusions, computed from the
    ensemble's reductions ``red`` (the nominal runs ``df`` in a table of their own).

    Parameters
    ----------
    df : pandas.DataFrame
        The nominal runs as :func:`run` returns them: a ``rigid`` and a ``floating`` row
        for each of :data:`CONDITIONS`.
    t_end : float
        Duration of each run, s (stated in the report).
    red : pandas.DataFrame
        :func:`consistency`'s table (rows at rtol 1e-8 among them).
    cd_sign : dict of str to Estimate, optional
        Rigid ``V_s`` (mm/s, :class:`gearcore.analysis.uncertainty.Estimate` over the replicates)
        of a +0.1 mm (``"increase"``) and a −0.1 mm (``"decrease"``) centre-distance
        step; None leaves out the §5.2 conclusion.
    replicates : int
        Replicates per design (stated).
    lumped : dict of str to float, optional
        The same two steps' rigid ``V_s`` (mm/s) with the lumped rack mesh, one nominal
        run each (:func:`lumped_centre_steps`): what the geometric mesh changes.

    Returns
    -------
    str
        The report, Markdown, ending in a newline.

    Raises
    ------
    KeyError
        If ``df`` or ``red`` lacks a condition, or ``cd_sign`` lacks ``increase`` or
        ``decrease``.
    AttributeError
        If ``df`` lacks a column of :func:`run`'s table (read as row attributes).
    """
    rigid = df[df.variant == "rigid"].set_index("condition")
    flo = df[df.variant == "floating"].set_index("condition")
    main = red[red.rtol == 1e-8].set_index("condition")
    lines = [
        "# Rack defects: rigid vs floating idler",
        "",
        f"Dual-idler device, descent at {SPEED} m/s, {t_end:.2f} s per run; defect "
        "magnitudes are gearcore's choices (the paper gives none), fixed before comparing. "
        f"Gear and rack meshes: {TOOTH_CONTACT} (the ISO 6336 pair stiffness, constant over a "
        "pair's contact; which pairs carry load, and where each starts and ends, follows "
        "from the tooth corners' geometry, so a perfect rack's mesh stiffness is the "
        "physical alternation of one and two pairs, not a prescribed wave). Figures: "
        "`rack_acceleration.png` (the idlers' passages over the defect marked), "
        "`rack_reductions.png` (the reductions with their intervals beside the paper's), "
        "`rack_design_space.png`.",
        "",
        f"## Ensemble: {replicates} replicates per design (rtol 1e-8)",
        "",
        f"Each replicate starts {INITIAL_VELOCITY:g} (m/s, rad/s) off the static "
        "equilibrium's velocities (normal draws); under random pitch each replicate has "
        "its own rack (uniform ±20 µm on teeth 8–18), shared by its rigid and floating "
        "runs. Means with 95 % intervals; the reduction 100 (1 − floating/rigid) is "
        "paired by replicate (Fieller's interval), *significant* when its interval "
        "excludes 0.",
        "",
        "| condition | V_s rigid (mm/s) | V_s floating (mm/s) | reduction (%) | significant "
        "| paper (%) | paper in CI |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in CONDITIONS:
        r = main.loc[c]
        lines.append(
            f"| {c.replace('_', ' ')} | "
            f"{_ci(r.V_s_rigid, r.V_s_rigid_ci_low, r.V_s_rigid_ci_high, 3)} | "
            f"{_ci(r.V_s_floating, r.V_s_floating_ci_low, r.V_s_floating_ci_high, 3)} | "
            f"{_ci(r.reduction_pct, r.reduction_ci_low, r.reduction_ci_high)} | "
            f"{'yes' if r.significant else 'no'} | {PAPER_REDUCTION_PCT[c]:.2f} | "
            f"{'yes' if r.paper_in_ci else 'no'} |"
        )
    tolerances = sorted(red.rtol.unique(), reverse=True)
    if len(tolerances) > 1:
        lines += [
            "",
            "### The solver tolerance",
            "",
            "The same replicates at each tolerance: the reduction's mean [95 % CI]; "
            f"*outside*: the mean lies outside the interval at rtol {min(tolerances):g} "
            "(the reference), by the shift given; *inconsistent*: the shift exceeds the "
            "two means' combined 95 % half-width √(h² + h_ref²), i.e. the tolerance "
            "moves the result by more than the replicates can resolve.",
            "",
            "| condition | " + " | ".join(f"rtol {r:g}" for r in tolerances) + " |",
            "|---|" + "---|" * len(tolerances),
        ]
        by = red.set_index(["condition", "rtol"])
        for c in CONDITIONS:
            cells = []
            for r in tolerances:
                x = by.loc[(c, r)]
                mark = "" if x.within_reference_ci else f" (outside: {x.shift_pct_points:+.2g})"
                if not x.consistent:
                    mark += " inconsistent"
                cells.append(_ci(x.reduction_pct, x.reduction_ci_low, x.reduction_ci_high) + mark)
            lines.append(f"| {c.replace('_', ' ')} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "## The nominal runs (unperturbed, one run each)",
        "",
        "| condition | V_s rigid (mm/s) | V_s floating (mm/s) | reduction (%) | paper (%) "
        "| peak accel rigid / floating (m/s²) | impacts rigid / floating |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in CONDITIONS:
        r, f = rigid.loc[c], flo.loc[c]
        lines.append(
            f"| {c.replace('_', ' ')} | {r.V_s_mm_s:.3f} | {f.V_s_mm_s:.3f} | "
            f"{f.reduction_pct:.1f} | {PAPER_REDUCTION_PCT[c]:.2f} | "
            f"{r.peak_accel_m_s2:.2f} / {f.peak_accel_m_s2:.2f} | {r.impacts} / {f.impacts} |"
        )
    pitch_low = min(main.loc[c].V_s_rigid_ci_low for c in PITCH_CONDITIONS)
    pitch_min = min(main.loc[c].V_s_rigid for c in PITCH_CONDITIONS)
    cd_high = max(main.loc[c].V_s_rigid_ci_high for c in CD_CONDITIONS)
    cd_max = max(main.loc[c].V_s_rigid for c in CD_CONDITIONS)
    if pitch_low > cd_high:
        verdict1 = "holds, the intervals apart"
    elif pitch_min > cd_max:
        verdict1 = "holds for the means, but the intervals overlap"
    else:
        verdict1 = "does not hold"
    lines += [
        "",
        "## The paper's conclusions (from the ensemble)",
        "",
        f"1. *Pitch errors excite more than centre-distance errors* (§5.1): {verdict1} "
        f"— rigid V_s of the pitch conditions at least {pitch_min:.3f} mm/s (mean; "
        f"lowest interval bound {pitch_low:.3f}) against at most {cd_max:.3f} "
        f"(highest bound {cd_high:.3f}) for the centre-distance ones. "
        "A pitch error g moves the loaded drive flank by g cos α (0.94 g) and, while "
        "the idlers straddle it, strains the over-constrained loop of the two idlers "
        "and the safety gear; a centre-distance change Δa only opens the backlash, "
        "moving the drive flank by Δa sin α (0.34 Δa) without straining the loop.",
    ]
    red_mean = {c: float(main.loc[c].reduction_pct) for c in CONDITIONS}
    significant = [c for c in CONDITIONS if main.loc[c].significant]
    positive = [c for c in significant if red_mean[c] > 0]
    best = max(positive, key=red_mean.__getitem__) if positive else None
    paper_best = max(PAPER_REDUCTION_PCT, key=PAPER_REDUCTION_PCT.__getitem__)
    if best is None:
        text2 = "no condition shows a significant reduction"
    else:
        text2 = (
            f"the largest significant reduction is for {best.replace('_', ' ')} "
            f"({red_mean[best]:.1f} %): "
            f"{'holds' if best in PITCH_CONDITIONS else 'does not hold'}"
        )
    lines += [
        f"2. *The floating idler helps most against pitch errors* (§5.3; the paper: "
        f"{paper_best.replace('_', ' ')} {PAPER_REDUCTION_PCT[paper_best]} %): {text2}. "
        "The floating idler's springs take the loop's misfit (pitch) instead of the "
        "meshes; with soft springs idler 2 carries little of the static load, so the "
        "parametric excitation of the remaining rack mesh rises, which can outweigh "
        "the gain where the defect does not strain the loop (centre distance)."
    ]
    noise = [c.replace("_", " ") for c in CONDITIONS if not main.loc[c].significant]
    worse = [c.replace("_", " ") for c in significant if red_mean[c] < 0]
    lines += [
        f"3. *The floating idler reduces the vibration in all four conditions*: "
        f"significant reductions in {len(positive)} of 4"
        + (f"; within the noise: {', '.join(noise)}" if noise else "")
        + (f"; significantly worse: {', '.join(worse)}" if worse else "")
        + "."
    ]
    if cd_sign:
        up, down = cd_sign["increase"], cd_sign["decrease"]
        rp = presets.dual_idler_geometry()["rack_pair"]
        jam = rp.mean_mesh_stiffness() * 0.1e-3 * math.sin(rp.working_pressure_angle)
        apart = up.ci_low > down.ci_high or down.ci_low > up.ci_high
        lines += [
            f"4. *A centre-distance increase excites more than a decrease* (§5.2): "
            f"{'holds' if up.mean > down.mean else 'does not hold'}"
            f"{'' if apart else ' (the intervals overlap: within the noise)'} here — "
            f"rigid V_s {_ci(up.mean, up.ci_low, up.ci_high, 3)} mm/s for a +0.1 mm "
            f"step against {_ci(down.mean, down.ci_low, down.ci_high, 3)} mm/s for "
            "−0.1 mm. An increase opens the loaded flank of the teeth beyond the joint "
            "by Δa sin α: the tooth entering there takes no load until the housing has "
            "dropped onto it, and the loaded pair ahead leaves alone. A decrease moves "
            "the next tooth's flank Δa sin α into the gear's, but its tip corner meets "
            "the gear's flank early, off the line of action, and the load builds up "
            "over the corner's relief instead of as a step of k Δa sin α = "
            f"{jam / 1e3:.1f} kN, as in the lumped mesh"
            + (
                f" (one nominal run each there: {lumped['increase']:.3f} mm/s for +0.1 mm "
                f"against {lumped['decrease']:.3f} mm/s for −0.1 mm, the "
                f"{'increase' if lumped['increase'] > lumped['decrease'] else 'decrease'} "
                "exciting more)"
                if lumped
                else ""
            )
            + "."
        ]
    lines += [
        "",
        "## Off-line meshing (seed Eqs. 3–8)",
        "",
        "Normal impact velocity Δv of a rack tooth arriving early by the largest "
        "tooth-to-tooth step of its position error (corner contact off the line of "
        "action, :func:`gearcore.gears.offline_contact`), next to the largest normal "
        "approach speed |δ'| of the simulated rack-mesh impacts (rigid, nominal run):",
        "",
        "| condition | Δv off-line (m/s) | simulated approach (m/s) | ratio |",
        "|---|---|---|---|",
    ]
    for c in PITCH_CONDITIONS:
        dv, sim = rigid.loc[c].offline_delta_v_m_s, rigid.loc[c].approach_speed_max_m_s
        ratio = sim / dv if dv > 0 else float("nan")
        lines.append(f"| {c.replace('_', ' ')} | {dv:.4f} | {sim:.4f} | {ratio:.2f} |")
    lines += [
        "",
        "The geometric mesh has the corner contact: an early tooth's corner touches "
        "the gear's flank off the line of action and slides onto it, with the "
        "relief's lever arm. The simulated approach speed is that of the dynamics, "
        "not Eq. 4's rigid-body difference of normal velocities, which assumes the "
        "bodies keep their nominal speeds through the switch: the ratio is reported, "
        "not a validation.",
        "",
        "The paper's V_s comes from a finite-element housing excited by Adams joint "
        "loads (§3.3.3); here it is the lumped housing's own velocity, so the "
        "percentages compare, the absolute levels do not.",
        "",
    ]
    return "\n".join(lines)


def _design_figure(out: Path, space: pandas.DataFrame) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for c, rows in space.groupby("condition", sort=False):
        k = rows.float_stiffness.to_numpy()
        m = rows.reduction_pct.to_numpy()
        err = [m - rows.reduction_ci_low.to_numpy(), rows.reduction_ci_high.to_numpy() - m]
        line = ax.errorbar(k, m, yerr=err, marker="o", capsize=3, label=c.replace("_", " "))
        ax.axhline(PAPER_REDUCTION_PCT[c], ls=":", color=line[0].get_color(), lw=0.8)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("floating idler spring stiffness [N/m]")
    ax.set_ylabel("reduction of V_s [%] (95 % CI)")
    ax.set_title("floating idler against its springs (dotted: the paper)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "rack_design_space.png", dpi=110)
    plt.close(fig)


def idler_passages() -> dict[str, float]:
    """When each idler's centre passes the defect's joint (before rack tooth
    :data:`DEFECT_TOOTH`), s: the idler centres start at ∓spacing/2 from the housing's
    and travel at :data:`SPEED`.

    Returns
    -------
    dict of str to float
        ``{"idler_1": t, "idler_2": t}``.
    """
    geo = presets.dual_idler_geometry()
    joint = gears.RackErrors(geo["rack"].pitch).joint_position(DEFECT_TOOTH)
    half = 0.5 * geo["spacing"]
    return {"idler_1": (joint + half) / SPEED, "idler_2": (joint - half) / SPEED}


def _reduction_figure(out: Path, red: pandas.DataFrame) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    main = red[red.rtol == 1e-8].set_index("condition").loc[list(CONDITIONS)]
    x = np.arange(len(CONDITIONS))
    m = main.reduction_pct.to_numpy()
    err = [m - main.reduction_ci_low.to_numpy(), main.reduction_ci_high.to_numpy() - m]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.errorbar(x, m, yerr=err, fmt="o", capsize=4, label="gearcore, mean [95 % CI]")
    ax.scatter(
        x,
        [PAPER_REDUCTION_PCT[c] for c in CONDITIONS],
        marker="x",
        color="C3",
        label="paper",
        zorder=3,
    )
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xticks(x, [c.replace("_", "\n") for c in CONDITIONS], fontsize=8)
    ax.set_ylabel("floating idler's reduction of V_s [%]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "rack_reductions.png", dpi=110)
    plt.close(fig)


def _figures(out: Path, sols: dict, errs: dict) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    passages = idler_passages()
    fig, axes = plt.subplots(len(CONDITIONS), 1, figsize=(8, 9), sharex=True)
    for ax, c in zip(axes, CONDITIONS):
        for variant in ("rigid", "floating"):
            sol = sols[(c, variant)]
            ax.plot(sol.t, sol.acceleration("housing_x"), lw=0.6, label=variant)
        for idler, t_k in passages.items():
            if t_k > sol.t[-1]:
                continue  # a quick run ends before idler 1 gets there
            ax.axvline(t_k, color="k", ls="--", lw=0.7)
            ax.annotate(
                idler.replace("_", " ") + " at the defect",
                (t_k, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -3),
                textcoords="offset points",
                fontsize=7,
                ha="left",
                va="top",
            )
        ax.set_title(c.replace("_", " "), fontsize=9)
        ax.set_ylabel("a_x [m/s²]")
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(out / "rack_acceleration.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(len(CONDITIONS), 1, figsize=(8, 9), sharex=True)
    for ax, c in zip(axes, CONDITIONS):
        errs[c].plot(teeth=(0, DEFECT_TOOTH + 16), ax=ax)
        ax.set_title(c.replace("_", " "), fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "rack_errors.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    x = np.arange(len(CONDITIONS))
    for k, variant in enumerate(("rigid", "floating")):
        vals = [
            vibration_severity(sols[(c, variant)], ("housing_x", "housing_y"))["V_s"]
            for c in CONDITIONS
        ]
        ax.bar(x + (k - 0.5) * 0.38, vals, 0.38, label=variant)
    ax.set_xticks(x, [c.replace("_", "\n") for c in CONDITIONS], fontsize=8)
    ax.set_ylabel("V_s [mm/s]")
    ax.set_xlabel("rack condition")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "rack_severity.png", dpi=110)
    plt.close(fig)
