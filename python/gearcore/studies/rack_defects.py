"""The rack-defect study of the dual-idler rack seed (``seeds/002``, §§3–4, Figs. 8, 10,
13, 14): four rack conditions × {rigid, floating idler}, the housing's vibration
severity, peak acceleration and impacts, and the floating idler's reduction next to the
paper's.

The device is :func:`gearcore.presets.dual_idler_rack` (constant-speed descent at
0.5 m/s, gravity preloading the meshes). The defect magnitudes are gearcore's choices
(the paper plots them without numbers), fixed before any comparison; they sit in the
middle section of the rack (seed Fig. 5: standard sections either side), ahead of both
idlers, so that both pass it during the run:

- centre-distance step: +0.1 mm at the joint before rack tooth 8;
- gradual centre distance: +0.1 mm over teeth 8–18 (smoothstep);
- pitch gap: 0.1 mm at the joint before tooth 8, half of it on each neighbouring pitch;
- random pitch: teeth 8–18, uniform ±20 µm (seed 2026).

The report also checks the seed's §5.2 (a centre-distance increase excites more than a
decrease) with ±0.1 mm steps on the rigid device.

Metrics over the whole run: ``V_s`` (:mod:`gearcore.severity`, housing x and y,
10–1000 Hz, mm/s), the peak |housing x acceleration| (m/s²), the number of contact
impacts of all meshes; ``reduction_pct = 100 (1 − floating/rigid)`` of V_s.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import gears, presets
from gearcore.severity import vibration_severity
from gearcore.simulate import simulate

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["CONDITIONS", "PAPER_REDUCTION_PCT", "conditions", "report", "run"]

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
        "random_pitch": base.with_random_pitch(j, 11, 20e-6, seed=2026),
    }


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
    m = presets.dual_idler_rack(floating=floating, errors=errors, speed=SPEED)
    sol = simulate(m, t_end=t_end, dt=DT)
    sev = vibration_severity(sol, ("housing_x", "housing_y"))
    ev = sol.events
    impacts = int(np.sum(ev["kind"] == "impact")) if len(ev) else 0
    return {
        "condition": name,
        "variant": "floating" if floating else "rigid",
        "V_s_mm_s": sev["V_s"],
        "V_x_mm_s": sev["housing_x"],
        "V_y_mm_s": sev["housing_y"],
        "peak_accel_m_s2": float(np.max(np.abs(sol.acceleration("housing_x")))),
        "impacts": impacts,
        "_sol": sol,
    }


def run(out: str | Path, quick: bool = False) -> pandas.DataFrame:
    """Run the study, write ``rack_defects.csv``, ``rack_defects.md`` and the figures
    (``rack_acceleration.png``, ``rack_errors.png``, ``rack_severity.png``) under
    ``out``; return the DataFrame (one row per condition and variant, with the paper's
    reduction on the floating rows). ``quick``: shorter runs (the defect's start only).

    Parameters
    ----------
    out : str or pathlib.Path
        Folder for the files, created (with its parents) if missing; existing files of
        the same names are overwritten.
    quick : bool, default False
        Run until idler 2 is three rack pitches past the defect's start instead of
        until idler 1 has passed the whole defect section (a shorter run for tests).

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
        without pitch errors). The same table is written to ``rack_defects.csv``.

    Raises
    ------
    gearcore.IntegrationError
        If a run's integration fails.
    """
    import pandas as pd

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_end = _run_time(quick)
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
    # Seed §5.2: a centre-distance increase excites more than a decrease (rigid).
    pitch = presets.dual_idler_geometry()["rack"].pitch
    sign = {}
    for label, step in (("increase", 0.1e-3), ("decrease", -0.1e-3)):
        e = gears.RackErrors(pitch).with_centre_distance_step(DEFECT_TOOTH, step)
        sign[label] = _one(label, e, False, t_end)["V_s_mm_s"]
    (out / "rack_defects.md").write_text(report(df, t_end, sign))
    return df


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


def report(df: pandas.DataFrame, t_end: float, cd_sign: dict[str, float] | None = None) -> str:
    """The Markdown comparison with the paper's conclusions, computed from ``df`` (and
    ``cd_sign``: rigid V_s of a ±0.1 mm centre-distance step, keys increase/decrease).

    Parameters
    ----------
    df : pandas.DataFrame
        The study's table as :func:`run` returns it: a ``rigid`` and a ``floating`` row
        for each of :data:`CONDITIONS`.
    t_end : float
        Duration of each run, s (stated in the report).
    cd_sign : dict of str to float, optional
        Rigid ``V_s`` (mm/s) of a +0.1 mm (``"increase"``) and a −0.1 mm
        (``"decrease"``) centre-distance step; None leaves out the §5.2 conclusion.

    Returns
    -------
    str
        The report, Markdown, ending in a newline.

    Raises
    ------
    KeyError
        If ``df`` lacks a condition of a variant, or ``cd_sign`` lacks ``increase`` or
        ``decrease``.
    AttributeError
        If ``df`` lacks a column of :func:`run`'s table (read as row attributes).
    """
    rigid = df[df.variant == "rigid"].set_index("condition")
    flo = df[df.variant == "floating"].set_index("condition")
    lines = [
        "# Rack defects: rigid vs floating idler",
        "",
        f"Dual-idler device, descent at {SPEED} m/s, {t_end:.2f} s per run; defect "
        "magnitudes are gearcore's choices (the paper gives none), fixed before comparing.",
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
    pitch_min = min(rigid.loc[c].V_s_mm_s for c in PITCH_CONDITIONS)
    cd_max = max(rigid.loc[c].V_s_mm_s for c in CD_CONDITIONS)
    pitch_mean = np.mean([rigid.loc[c].V_s_mm_s for c in PITCH_CONDITIONS])
    cd_mean = np.mean([rigid.loc[c].V_s_mm_s for c in CD_CONDITIONS])
    holds1 = pitch_min > cd_max
    lines += [
        "",
        "## The paper's conclusions",
        "",
        f"1. *Pitch errors excite more than centre-distance errors* (§5.1): "
        f"{'holds' if holds1 else 'does not hold'} here — rigid V_s of the pitch "
        f"conditions {pitch_mean:.3f} mm/s on average (least {pitch_min:.3f}) against "
        f"{cd_mean:.3f} (most {cd_max:.3f}) for the centre-distance ones. "
        "A pitch error g moves the loaded drive flank by g cos α (0.94 g) and, while "
        "the idlers straddle it, strains the over-constrained loop of the two idlers "
        "and the safety gear; a centre-distance change Δa only opens the backlash, "
        "moving the drive flank by Δa sin α (0.34 Δa) without straining the loop.",
    ]
    red = {c: flo.loc[c].reduction_pct for c in CONDITIONS}
    best = max(red, key=red.__getitem__)
    worst = min(red, key=red.__getitem__)
    paper_best = max(PAPER_REDUCTION_PCT, key=PAPER_REDUCTION_PCT.__getitem__)
    paper_worst = min(PAPER_REDUCTION_PCT, key=PAPER_REDUCTION_PCT.__getitem__)
    lines += [
        f"2. *The floating idler helps most against pitch errors* (§5.3; the paper: "
        f"{paper_best.replace('_', ' ')} {PAPER_REDUCTION_PCT[paper_best]} %, least "
        f"{paper_worst.replace('_', ' ')} {PAPER_REDUCTION_PCT[paper_worst]} %): here the "
        f"largest reduction is for {best.replace('_', ' ')} ({red[best]:.1f} %), the "
        f"smallest for {worst.replace('_', ' ')} ({red[worst]:.1f} %): "
        f"{'holds' if best in PITCH_CONDITIONS else 'does not hold'} for the largest, "
        f"{'matches' if worst == paper_worst else 'differs from'} the paper's least. "
        "The floating idler's springs take the loop's misfit (pitch) instead of the "
        "meshes; with soft springs idler 2 carries little of the static load, so the "
        "parametric excitation of the remaining rack mesh rises, which can outweigh "
        "the gain where the defect does not strain the loop (centre distance)."
    ]
    signs = sum(1 for c in CONDITIONS if (red[c] > 0) == (PAPER_REDUCTION_PCT[c] > 0))
    lines += [
        f"3. *The floating idler reduces the vibration in all four conditions*: "
        f"{signs} of 4 reductions have the paper's sign."
    ]
    if cd_sign:
        up, down = cd_sign["increase"], cd_sign["decrease"]
        rp = presets.dual_idler_geometry()["rack_pair"]
        jam = rp.mean_mesh_stiffness() * 0.1e-3 * math.sin(rp.working_pressure_angle)
        lines += [
            f"4. *A centre-distance increase excites more than a decrease* (§5.2): "
            f"{'holds' if up > down else 'does not hold'} here — rigid V_s "
            f"{up:.3f} mm/s for a +0.1 mm step against {down:.3f} mm/s for −0.1 mm. "
            "An increase opens the loaded flank by Δa sin α and the housing drops onto "
            "the next contact; a decrease drives the flank Δa sin α into the loaded "
            f"tooth at once, a force step of k Δa sin α = {jam / 1e3:.1f} kN in the "
            "lumped linear mesh (the paper's solid contact and rack compliance, absent "
            "here, would soften that interference)."
        ]
    lines += [
        "",
        "## Off-line meshing (seed Eqs. 3–8)",
        "",
        "Normal impact velocity Δv of a rack tooth arriving early by the largest "
        "tooth-to-tooth step of its position error (corner contact off the line of "
        "action, :func:`gearcore.gears.offline_contact`), next to the largest normal "
        "approach speed |δ'| of the simulated rack-mesh impacts (rigid):",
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
        "The lumped mesh has no corner contact: an early tooth enters its pair "
        "already loaded (a stiffness event), so its impacts are re-contacts after "
        "separation, whose speed the dynamics set (the loop's misfit and the "
        "backlash), not the corner geometry. The ratio is reported, not a "
        "validation: reproducing Δv needs a contact model of the tooth corner.",
        "",
        "Most runs rattle (the impact counts above): in that regime V_s is no smooth "
        "function of the parameters (on the pitch-gap floating run, rtol 1e-8 vs "
        "1e-10 moved it by 10 %), so reductions differing by a few points are not "
        "distinct.",
        "",
        "The paper's V_s comes from a finite-element housing excited by Adams joint "
        "loads (§3.3.3); here it is the lumped housing's own velocity, so the "
        "percentages compare, the absolute levels do not.",
        "",
    ]
    return "\n".join(lines)


def _figures(out: Path, sols: dict, errs: dict) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(CONDITIONS), 1, figsize=(8, 9), sharex=True)
    for ax, c in zip(axes, CONDITIONS):
        for variant in ("rigid", "floating"):
            sol = sols[(c, variant)]
            ax.plot(sol.t, sol.acceleration("housing_x"), lw=0.6, label=variant)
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
