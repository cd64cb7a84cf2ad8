"""The foundation's demo: a small idle driveline, simulated, plotted and tabulated.

Flywheel driven at 800 rpm with the order-2 firing fluctuation of the rattle benchmark
(300 rad/s² angular acceleration), a clutch torsional spring to the gearbox input shaft,
and a gear pair (here a linear mesh spring; backlash comes with the clearance element)
to a dragged countershaft gear.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gearcore import units
from gearcore.linear import natural_frequencies
from gearcore.model import Model
from gearcore.simulate import simulate

OMEGA = 800 * units.rpm  # rad/s
R_INPUT, R_LOOSE = 0.030, 0.045  # base radii, m


def demo_model(clutch_stiffness: float = 0.2 * units.nm_per_deg) -> Model:
    """The demo driveline (SI units; clutch stiffness in N m/rad)."""
    m = Model()
    m.add_inertia("flywheel", 0.0707)
    m.add_inertia("input", 0.0047)
    m.add_inertia("gear", 5e-4)
    accel = 300.0  # rad/s², order 2
    m.prescribe("flywheel", speed=OMEGA,
                harmonics=[(2 * OMEGA, accel / (2 * OMEGA) ** 2, math.pi / 2)])
    m.set_speed("input", OMEGA)
    m.set_speed("gear", OMEGA * R_INPUT / R_LOOSE)
    m.add_spring("clutch", "flywheel", "input", stiffness=clutch_stiffness, damping=0.05)
    m.add_spring("mesh", "input", "gear", stiffness=2e8, damping=200.0, arms=(R_INPUT, R_LOOSE))
    m.add_drag("drag", "gear", viscous=1e-4, coulomb=0.05, coulomb_speed=0.5)
    return m


def run_demo(out: str | Path) -> dict:
    """Simulate 1 s of the demo driveline; write demo.csv, demo.png and demo.md to ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    model = demo_model()
    sol = simulate(model, t_end=1.0, dt=1e-4)
    sol.to_csv(out / "demo.csv")

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, layout="constrained")
    sol.plot_time(["flywheel", "input"], "velocity", ax=axes[0])
    sol.plot_time(["gear"], "acceleration", ax=axes[1])
    sol.plot_force(["clutch"], ax=axes[2])
    axes[0].set_title("Demo driveline at 800 rpm: flywheel → clutch 0.2 N m/deg → gear pair")
    fig.savefig(out / "demo.png", dpi=120)
    plt.close(fig)

    steady = sol.t >= 0.5
    rms = {d: float(np.sqrt(np.mean(sol.acceleration(d)[steady] ** 2))) for d in model.dofs}
    freqs = natural_frequencies(model) / (2 * math.pi)
    summary = {
        "natural_frequencies_hz": freqs.tolist(),
        "rms_acceleration": rms,
        "rattle_index_like_ratio": rms["gear"] / rms["flywheel"],
        "stats": sol.stats,
    }
    lines = [
        "# gearcore demo driveline",
        "",
        "| quantity | value |",
        "|---|---|",
        *[f"| natural frequency {i + 1} | {f:.2f} Hz |" for i, f in enumerate(freqs)],
        *[f"| RMS acceleration {d} (0.5–1 s) | {v:.4g} rad/s² |" for d, v in rms.items()],
        f"| RMS gear / RMS flywheel | {summary['rattle_index_like_ratio']:.4g} |",
        f"| solver steps | {sol.stats['steps']} |",
        "",
    ]
    (out / "demo.md").write_text("\n".join(lines), encoding="utf-8")
    return summary
