"""The main job: the two idle-rattle benchmark cases and the seed studies.

R1 (clutch 0.2 N m/deg) and R2 (15.44 N m/deg) of :func:`gearcore.presets.rattle_benchmark`:
flywheel at 800 rpm with an order-2 fluctuation, clutch spring, gearbox input gear with
backlash against a dragged loose gear; then the clutch pre-damper study, the tooth
defect study and the rack-defect study, each in its own folder.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gearcore import presets
from gearcore.dynamics.linear import natural_frequencies
from gearcore.simulation.run import simulate

CASES = ("R1", "R2")


def run_demo(out: str | Path, *, t_end: float = 1.0, dt: float = 1e-4) -> dict:
    """Simulate R1 and R2; write rattle_<case>.csv, rattle.png and rattle.md into ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created if missing).
    t_end, dt : float
        End time and output step of each run, s.

    Returns
    -------
    dict
        Per case (``"R1"``, ``"R2"``): clutch stiffness (N m/deg), first natural
        frequency (Hz), rattle index (–, over the last 80 % of the run), impacts per
        second (1/s), solver steps and events.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True, layout="constrained")
    rows = {}
    for col, case in enumerate(CASES):
        model = presets.rattle_benchmark(case)
        sol = simulate(model, t_end=t_end, dt=dt)
        sol.to_csv(out / f"rattle_{case}.csv")
        late = sol.t >= 0.2 * t_end
        rms = lambda d, sol=sol, late=late: float(np.sqrt(np.mean(sol.acceleration(d)[late] ** 2)))
        events = sol.events
        impacts = int(((events.kind == "impact") & (events.time >= 0.2 * t_end)).sum())
        rows[case] = {
            "clutch_nm_per_deg": presets.RATTLE_CLUTCH[case],
            "first_mode_hz": float(natural_frequencies(model)[0] / (2 * np.pi)),
            "rattle_index": rms("loose") / rms("flywheel"),
            "impacts_per_s": impacts / (0.8 * t_end),
            "steps": sol.stats["steps"],
            "events": sol.stats["events"],
        }
        ax = axes[0, col]
        ax.plot(
            sol.t,
            sol.velocity("loose") - presets.RATTLE_SPEED * presets.R_INPUT / presets.R_LOOSE,
            lw=0.8,
        )
        ax.set_ylabel("loose gear speed − nominal [rad/s]")
        ax.set_title(f"{case}: clutch {presets.RATTLE_CLUTCH[case]} N m/deg")
        axes[1, col].plot(sol.t, sol.force("mesh"), lw=0.8)
        axes[1, col].set_ylabel("mesh force [N]")
        axes[2, col].step(sol.t, sol.contact("mesh"), where="post", lw=0.8)
        axes[2, col].set_ylabel("contact flank [−1/0/+1]")
        axes[2, col].set_xlabel("time [s]")
        for ax in axes[:, col]:
            ax.grid(True, lw=0.4, alpha=0.6)
    fig.suptitle("Idle rattle benchmark at 800 rpm: backlash contact with located events")
    fig.savefig(out / "rattle.png", dpi=110)
    plt.close(fig)

    lines = [
        "# gearcore demo: idle-rattle benchmark cases",
        "",
        "Rattle index RI = RMS(loose-gear acceleration) / RMS(flywheel acceleration) over "
        f"{0.2 * t_end:g}–{t_end:g} s, from the {dt:g} s output samples.",
        "",
        "| case | clutch [N m/deg] | 1st mode [Hz] | RI | impacts/s | steps | events |",
        "|---|---|---|---|---|---|---|",
        *[
            f"| {c} | {r['clutch_nm_per_deg']} | {r['first_mode_hz']:.2f} "
            f"| {r['rattle_index']:.3g} | {r['impacts_per_s']:.0f} | {r['steps']} "
            f"| {r['events']} |"
            for c, r in rows.items()
        ],
        "",
    ]
    (out / "rattle.md").write_text("\n".join(lines), encoding="utf-8")
    return rows


def run_main_job(out: str | Path, *, progress: bool = True) -> dict:
    """The README's main job: the benchmark cases, the clutch pre-damper study, the
    idle-rattle map and the calibration against Table I (into ``out/clutch``), the tooth
    defect study (into ``out/defect``) and the rack-defect study (into ``out/rack``).

    Parameters
    ----------
    out : str or Path
        Output folder (created if missing).
    progress : bool
        Progress lines on stderr from the studies that report progress.

    Returns
    -------
    dict
        ``"benchmark"``: the rows of :func:`run_demo`; ``"clutch"``, ``"map"``,
        ``"defect"``, ``"rack"``: the studies' DataFrames; ``"calibration"``: order ->
        :class:`gearcore.studies.clutch_calibration.OrderFit`.
    """
    from gearcore.studies import (
        clutch_calibration,
        clutch_stiffness,
        rack_defects,
        rattle_map,
        tooth_defect_severity,
    )

    rows = run_demo(out)
    clutch = clutch_stiffness.clutch_stiffness_sweep(Path(out) / "clutch", progress=progress)
    rattle = rattle_map.run(Path(out) / "clutch", progress=progress)
    calibration = clutch_calibration.run(Path(out) / "clutch", progress=progress)
    defect = tooth_defect_severity.run(Path(out) / "defect", progress=progress)
    rack = rack_defects.run(Path(out) / "rack", progress=progress)
    return {
        "benchmark": rows,
        "clutch": clutch,
        "map": rattle,
        "calibration": calibration,
        "defect": defect,
        "rack": rack,
    }
