"""Idle rattle of a loose gear: the paper's driveline with a stiff and a soft clutch.

Run: python examples/idle_rattle.py [OUT]   (writes idle_rattle.png into OUT, default .)
"""

import sys
from pathlib import Path

import gearcore as gc

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
window = (0.5, 1.0)  # s, after the start-up transient

for k_t in (15.44, 0.2):  # N m/deg: the conventional clutch and the pre-damper
    model = gc.presets.neutral_rattle(clutch_stiffness=k_t)
    sol = gc.simulate(model, t_end=1.0, dt=1e-4)
    r = gc.metrics.rattle(
        sol,
        driving_gear="input",
        loose_gear="loose",
        reference="flywheel",
        mesh="mesh",
        window=window,
    )
    print(
        f"k_t = {k_t:5.2f} N m/deg: L_beta {r.l_beta:+5.1f} dB, RI {r.rattle_index:5.2f}, "
        f"{r.impacts_per_s:4.0f} impacts/s, kurtosis of the loose-gear acceleration "
        f"{gc.signal.kurtosis(sol.acceleration('loose')[sol.window(window)]):.1f}"
    )

fig = sol.plot_spectrum(
    ["flywheel", "input"], window=window, orders=[1, 2], speed=gc.presets.PAPER_IDLE_SPEED, fmax=200
)
fig.savefig(out / "idle_rattle.png", dpi=100)
