"""The clutch pre-damper study of the neutral-rattle paper (seeds/001, its Tables I, III).

Sweeps the idle-stage stiffness k_t over the paper's Table I under the readings the paper
leaves open — engine order 1 or order 2 dominating the excitation; "hysteresis 1.2 N m"
as loop height (friction ±0.6 N m) or as friction torque (±1.2 N m) — and reports which
of the paper's findings each reading reproduces. Everything in the report is computed
from the DataFrame it ships with.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, TypedDict

import numpy as np

from gearcore import driveline, metrics, presets, spectrum, units
from gearcore.simulate import simulate

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["clutch_stiffness_sweep", "first_principles", "PAPER_TABLE_I_RESULTS"]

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

VARIANTS = (
    # (label, dominant order, hysteresis reading)
    ("order 1, loop height", 1, "loop_height"),
    ("order 1, friction", 1, "friction"),
    ("order 2, loop height", 2, "loop_height"),
    ("order 2, friction", 2, "friction"),
)


class _Mesh(TypedDict):
    """The keyword arguments of :func:`gearcore.metrics.rattle` that name the mesh."""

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


def first_principles() -> pandas.DataFrame:
    """The paper's closed-form numbers recomputed: resonance stiffness, natural
    frequencies and frequency ratios, next to the values it prints.

    Returns
    -------
    pandas.DataFrame
        One row per quantity: ``quantity`` (its unit in the text: rad/s, N m/deg or
        dimensionless), ``paper`` (the printed value, NaN where it gives none),
        ``gearcore`` (recomputed from :mod:`gearcore.driveline`), ``how`` (formula or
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


def _run_case(
    k_t: float,
    order: int,
    reading: str,
    conventional: bool,
    t_end: float,
    dt: float,
    window: tuple[float, float],
    oversample: int = 1,
) -> dict:
    model = presets.neutral_rattle(
        clutch_stiffness=k_t,
        dominant_order=order,
        hysteresis_reading=reading,
        conventional=conventional,
    )
    sol = simulate(model, t_end=t_end, dt=dt, oversample=oversample)
    r = metrics.rattle(sol, **MESH, window=window)
    w = presets.PAPER_IDLE_SPEED
    iso = [
        metrics.isolation(sol, "flywheel", "input", n * w / (2 * math.pi), window=window)
        for n in (1, 2)
    ]
    k = (presets.PAPER_MAIN_STIFFNESS if conventional else k_t) * units.nm_per_deg
    w0 = driveline.base_frequency(k, presets.PAPER_J2)
    return {
        "k_t_nm_per_deg": k_t,
        "omega_ff_rad_s": driveline.free_free_frequency(k, presets.PAPER_J1, presets.PAPER_J2),
        "omega_0_rad_s": w0,
        "r": order * w / w0,
        "transmissibility_linear": driveline.transmissibility(order * w / w0),
        "rattle_index": r.rattle_index,
        "beta_rms": r.beta_rms,
        "l_beta_db": r.l_beta,
        "impacts_per_s": r.impacts_per_s,
        "free_flight_fraction": r.free_flight_fraction,
        "isolation_order1_pct": iso[0],
        "isolation_order2_pct": iso[1],
        "flywheel_acc_rms": sol.rms("flywheel", window=window),
        "input_acc_rms": sol.rms("input", window=window),
        "steps": sol.stats["steps"],
        "events": sol.stats["events"],
        "_solution": sol,
    }


def clutch_stiffness_sweep(
    out: str | Path | None = None,
    *,
    stiffnesses: Sequence[float] = presets.PAPER_TABLE_I,
    variants: Iterable[tuple[str, int, str]] = VARIANTS,
    t_end: float = 2.0,
    window: tuple[float, float] | None = None,
    dt: float = 1e-4,
    threads: int | None = None,
    progress: bool = True,
) -> pandas.DataFrame:
    """Run Table I under every reading and Table III; write the study into ``out``.

    Parameters
    ----------
    out : str or pathlib.Path, optional
        Folder for ``clutch_sweep.csv``, ``clutch_sweep.md`` (the report),
        ``clutch_first_principles.csv``, ``clutch_table3.csv`` and the figures
        ``clutch_lbeta.png``, ``clutch_time.png``, ``clutch_spectra.png``,
        ``clutch_contact.png`` and the loose gear's acceleration as sound,
        ``clutch_conventional.wav`` and ``clutch_predamper.wav`` (one amplitude scale).
        Created if missing; ``None`` writes nothing.
    stiffnesses : sequence of float
        Idle-stage stiffnesses k_t, N m/deg (default: the paper's Table I).
    variants : iterable of (str, int, str)
        ``(label, dominant engine order, hysteresis reading)`` triples, the reading
        ``"loop_height"`` or ``"friction"`` (default: :data:`VARIANTS`, all four
        readings); the first also runs Table III.
    t_end, window, dt : float, (float, float), float
        Run length, the steady window ``(t_from, t_to)`` the metrics use (default: the
        second half) and the output step, all in s. Accelerations' RMS values are exact
        whatever ``dt``.
    threads : int, optional
        Simulations run concurrently in threads (the GIL is released); default: CPUs.
    progress : bool, default True
        Print a count of finished simulations on stderr.

    Returns
    -------
    pandas.DataFrame
        One row per (variant, k_t) with the paper's RI, beta_rms, L_beta beside gearcore's:
        ``k_t_nm_per_deg`` (N m/deg), ``omega_ff_rad_s`` and ``omega_0_rad_s`` (rad/s),
        ``r``, ``transmissibility_linear``, ``rattle_index``, ``beta_rms`` (dimensionless),
        ``l_beta_db`` (dB), ``impacts_per_s`` (1/s), ``free_flight_fraction``,
        ``isolation_order1_pct`` and ``isolation_order2_pct`` (%), ``flywheel_acc_rms`` and
        ``input_acc_rms`` (rad/s²), solver ``steps`` and ``events``, and the ``paper_*``
        columns. ``df.attrs["table3"]`` holds Table III and ``df.attrs["first_principles"]``
        :func:`first_principles`.

    Raises
    ------
    ValueError
        If a model, run or metric refuses its arguments (e.g. a non-positive
        stiffness or a window outside the run).
    gearcore.IntegrationError
        If a run fails.
    """
    import pandas as pd

    # (*window,): tuple(window) (a list given for the pair becomes a tuple), typed as a pair.
    window = (0.5 * t_end, t_end) if window is None else (*window,)
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)  # fail before the runs, not after
    variants = list(variants)
    jobs = [
        (label, order, reading, float(k)) for label, order, reading in variants for k in stiffnesses
    ]
    # Table III: the conventional clutch against the selected 0.2 N m/deg pre-damper.
    base_label, base_order, base_reading = variants[0]
    jobs_iii = [
        ("conventional", base_order, base_reading, 0.2, True),
        ("pre-damper", base_order, base_reading, 0.2, False),
    ]
    workers = threads or os.cpu_count() or 1
    done = 0
    total = len(jobs) + len(jobs_iii)

    def tick() -> None:
        nonlocal done
        done += 1
        if not progress:
            return
        if sys.stderr.isatty():
            print(
                f"\rclutch study: {done}/{total} simulations", end="", file=sys.stderr, flush=True
            )
        elif done == total or done % 10 == 0:
            print(f"clutch study: {done}/{total} simulations", file=sys.stderr, flush=True)

    def run(job):
        label, order, reading, k = job[:4]
        conventional = job[4] if len(job) > 4 else False
        # Table III's runs feed the spectra and the sound: anti-aliased (4x finer grid).
        row = _run_case(
            k, order, reading, conventional, t_end, dt, window, oversample=4 if len(job) > 4 else 1
        )
        tick()
        return {"variant": label, "dominant_order": order, "hysteresis_reading": reading, **row}

    with ThreadPoolExecutor(max_workers=workers) as pool:
        rows = list(pool.map(run, jobs))
        rows_iii = list(pool.map(run, jobs_iii))
    if progress and sys.stderr.isatty():
        print(file=sys.stderr)
    solutions = {(r["variant"], r["k_t_nm_per_deg"]): r.pop("_solution") for r in rows}
    sol_iii = {r["variant"]: r.pop("_solution") for r in rows_iii}
    df = pd.DataFrame(rows)
    paper = df["k_t_nm_per_deg"].map(lambda k: PAPER_TABLE_I_RESULTS.get(k, (math.nan,) * 3))
    df["paper_rattle_index"] = [p[0] for p in paper]
    df["paper_beta_rms"] = [p[1] for p in paper]
    df["paper_l_beta_db"] = [p[2] for p in paper]
    table3 = pd.DataFrame(
        [
            {
                "clutch": r["variant"],
                "isolation_order1_pct": r["isolation_order1_pct"],
                "isolation_order2_pct": r["isolation_order2_pct"],
                "paper_order1_pct": PAPER_TABLE_III[r["variant"]][0],
                "paper_order2_pct": PAPER_TABLE_III[r["variant"]][1],
                "l_beta_db": r["l_beta_db"],
                "impacts_per_s": r["impacts_per_s"],
            }
            for r in rows_iii
        ]
    )
    df.attrs["table3"] = table3
    df.attrs["first_principles"] = first_principles()
    if out is not None:
        _write(Path(out), df, solutions, sol_iii, window, base_label)
    return df


# -- outputs ------------------------------------------------------------------------------
def _transition(sub: pandas.DataFrame) -> str:
    """Where L_beta changes sign along decreasing k_t (the paper: between 0.5 and 0.4)."""
    s = sub.sort_values("k_t_nm_per_deg", ascending=False)
    k, lb = s["k_t_nm_per_deg"].to_numpy(), s["l_beta_db"].to_numpy()
    quiet = lb < 0
    if quiet.all():
        return "quiet (L_beta < 0 dB) at every k_t"
    if not quiet.any():
        return "rattles (L_beta > 0 dB) at every k_t"
    first_quiet = int(np.argmax(quiet))
    stays = quiet[first_quiet:].all()
    if first_quiet == 0:
        return "quiet from the stiffest clutch on" + ("" if stays else ", not monotonically")
    return (
        f"L_beta turns negative between {k[first_quiet - 1]:g} and {k[first_quiet]:g} "
        f"N m/deg" + ("" if stays else " (and rises above 0 dB again for softer ones)")
    )


def _markdown_table(df: pandas.DataFrame, columns: Sequence[str], fmt: str = "{:.3g}") -> list[str]:
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for _, row in df[list(columns)].iterrows():
        cells = [fmt.format(v) if isinstance(v, (float, np.floating)) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def report(df: pandas.DataFrame, window: tuple[float, float]) -> str:
    """The study's Markdown report, generated from its DataFrame.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`clutch_stiffness_sweep` returns (with its ``attrs``
        ``"table3"`` and ``"first_principles"``).
    window : (float, float)
        The steady window ``(t_from, t_to)`` the metrics used, s (quoted in the text).

    Returns
    -------
    str
        The report, Markdown: the closed-form numbers, Table I per reading, Table III and
        the findings against the paper.
    """
    fp, t3 = df.attrs["first_principles"], df.attrs["table3"]
    lines = [
        "# Clutch pre-damper against neutral rattle (seeds/001, Tables I and III)",
        "",
        "Generated by `gearcore.studies.clutch_stiffness_sweep` from its DataFrame "
        "(`clutch_sweep.csv`); do not edit by hand. Model: `gearcore.presets.neutral_rattle` "
        "(paper values and documented choices in its docstring). Metrics over the steady "
        f"window {window[0]:g}–{window[1]:g} s; RMS of accelerations exact (quadrature on "
        "the solver steps).",
        "",
        "## The paper's closed-form numbers, recomputed",
        "",
        *_markdown_table(fp, ["quantity", "paper", "gearcore", "ratio", "how"]),
        "",
        "## Table I under each reading",
        "",
    ]
    paper_transition = "between 0.5 and 0.4 N m/deg"
    findings = []
    for label, sub in df.groupby("variant", sort=False):
        where = _transition(sub)
        findings.append((label, where))
        silent = sub[sub["impacts_per_s"] == 0]["k_t_nm_per_deg"].tolist()
        impacts = (
            "no impacts at k_t = " + ", ".join(f"{k:g}" for k in silent) + " N m/deg"
            if silent
            else "impacts at every k_t"
        )
        lines += [
            f"### {label}",
            "",
            f"Finding: {where}; {impacts} (paper: {paper_transition}).",
            "",
            *_markdown_table(
                sub,
                [
                    "k_t_nm_per_deg",
                    "r",
                    "rattle_index",
                    "paper_rattle_index",
                    "beta_rms",
                    "paper_beta_rms",
                    "l_beta_db",
                    "paper_l_beta_db",
                    "impacts_per_s",
                    "free_flight_fraction",
                    "isolation_order1_pct",
                    "isolation_order2_pct",
                ],
            ),
            "",
        ]
    lines += [
        f"## Table III: conventional vs pre-damper (0.2 N m/deg), {df['variant'].iloc[0]}",
        "",
        *_markdown_table(
            t3,
            [
                "clutch",
                "isolation_order1_pct",
                "paper_order1_pct",
                "isolation_order2_pct",
                "paper_order2_pct",
                "l_beta_db",
                "impacts_per_s",
            ],
        ),
        "",
        "## Agreement and disagreement with the paper",
        "",
    ]
    reproduces = [label for label, where in findings if "between 0.5 and 0.4" in where]
    quiet_02 = df[(df["k_t_nm_per_deg"] == 0.2) & (df["l_beta_db"] < 0)]["variant"].tolist()
    lines.append(
        "* The paper's transition between 0.5 and 0.4 N m/deg appears under: "
        + (", ".join(reproduces) if reproduces else "none of the four readings")
        + "."
    )
    lines.append(
        "* Its selected 0.2 N m/deg is rattle-free (L_beta < 0 dB) under: "
        + (", ".join(quiet_02) if quiet_02 else "none of the readings")
        + "."
    )
    conv = t3.set_index("clutch")
    lines.append(
        "* Isolation of the conventional clutch: "
        f"{conv.loc['conventional', 'isolation_order1_pct']:.1f} % "
        f"(order 1) and {conv.loc['conventional', 'isolation_order2_pct']:.1f} % (order 2) vs the "
        "measured −4.6 % / −4.8 %; the pre-damper: "
        f"{conv.loc['pre-damper', 'isolation_order1_pct']:.1f} % / "
        f"{conv.loc['pre-damper', 'isolation_order2_pct']:.1f} % vs 56 % / 63 %."
    )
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
        "20.15 rad/s for 0.2 N m/deg is √(k(J1+J2)/(J1J2)) = 51 rad/s); its r = 0.18 → "
        "1.61 matches the free-free frequency at engine order 1 (0.19 → 1.64)."
    )
    lines.append("")
    return "\n".join(lines)


def _write(out: Path, df, solutions, sol_iii, window, base_label) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.io import wavfile

    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(out / "clutch_sweep.csv", index=False)
    df.attrs["table3"].to_csv(out / "clutch_table3.csv", index=False)
    df.attrs["first_principles"].to_csv(out / "clutch_first_principles.csv", index=False)
    (out / "clutch_sweep.md").write_text(report(df, window), encoding="utf-8")

    # L_beta and RI against k_t, every reading, with the paper and the 0 dB line.
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for label, sub in df.groupby("variant", sort=False):
        sub = sub.sort_values("k_t_nm_per_deg")
        ax1.semilogx(sub.k_t_nm_per_deg, sub.l_beta_db, "o-", label=label, ms=4)
        ax2.loglog(sub.k_t_nm_per_deg, sub.rattle_index, "o-", label=label, ms=4)
    paper = df.drop_duplicates("k_t_nm_per_deg").sort_values("k_t_nm_per_deg")
    ax1.semilogx(paper.k_t_nm_per_deg, paper.paper_l_beta_db, "k*--", label="paper (Table I)")
    ax2.loglog(paper.k_t_nm_per_deg, paper.paper_rattle_index, "k*--", label="paper (Table I)")
    ax1.axhline(0.0, color="red", lw=1)
    ax1.set(
        xlabel="idle-stage stiffness k_t [N m/deg]",
        ylabel="L_beta [dB]",
        title="Rattle level (0 dB: threshold)",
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
    for label, sub in df.groupby("variant", sort=False):
        sub = sub.sort_values("k_t_nm_per_deg")
        ax.semilogx(sub.k_t_nm_per_deg, 100 * sub.free_flight_fraction, "o-", label=label, ms=4)
    ax.set(
        xlabel="idle-stage stiffness k_t [N m/deg]",
        ylabel="mesh out of contact [% of time]",
        title="Free flight of the loose gear",
    )
    ax.grid(True, which="both", lw=0.4, alpha=0.6)
    ax.legend(fontsize=8)
    fig.savefig(out / "clutch_contact.png", dpi=110)
    plt.close(fig)

    # Accelerations in time (cf. the paper's Figs. 8-9) and their spectra (Figs. 13-14).
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True, layout="constrained")
    fig2, axes2 = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ax, ax2, name in zip(axes, axes2, ("conventional", "pre-damper")):
        sol = sol_iii[name]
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
        for n in (1, 2):
            ax2.axvline(n * f1, color="grey", lw=0.6, ls=":")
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
        ("clutch_conventional.wav", sol_iii["conventional"]),
        ("clutch_predamper.wav", sol_iii["pre-damper"]),
    ]
    scale = max(float(np.max(np.abs(s.acceleration("loose")))) for _, s in pairs) or 1.0
    for name, sol in pairs:
        fs = int(round(1.0 / (sol.t[1] - sol.t[0])))
        x = sol.acceleration("loose") / scale
        wavfile.write(out / name, fs, (0.9 * 32767 * x).astype(np.int16))
