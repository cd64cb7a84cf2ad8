"""Engine excitation tied to what is measured: a two-cylinder four-stroke's crank torque
from cylinder pressure and reciprocating inertia, put on the neutral-rattle driveline,
and the order torques fitted to a measured flywheel speed fluctuation.

The engine data are typical values of a small two-cylinder diesel, not the pre-damper
paper's (it gives none); the pressure is the parametric polytrope + Wiebe model, labelled
as such.

Run: python examples/engine_excitation.py [OUT]   (writes engine_torque.png into OUT)
"""

import sys
from pathlib import Path

import gearcore as gc

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
units = gc.units
idle = gc.presets.PAPER_IDLE_SPEED  # 800 rpm, rad/s

crank = gc.excitation.SliderCrank(
    bore=83 * units.mm,
    stroke=92 * units.mm,
    rod_length=145 * units.mm,
    reciprocating_mass=0.75,  # kg per cylinder
    compression_ratio=18.0,
)
pressure = gc.excitation.wiebe_cycle(
    crank,
    heat_release=250.0,  # J per cycle and cylinder: a light idle load
    start_of_combustion=-4 * units.deg,
    combustion_duration=45 * units.deg,
    intake_pressure=1.0 * units.bar,
    exhaust_pressure=1.1 * units.bar,
)
engine = gc.excitation.Engine(crank, cylinders=2)  # fires every 360°: order 1
torque = gc.excitation.engine_torque(engine, pressure, idle)
print(f"pressure: {pressure.source}")
print(f"mean indicated torque {torque.mean:.2f} N m")
for q, a, phase in torque.orders(4.0, min_amplitude=1e-6):
    print(f"  order {q:3.1f}: {a:7.2f} N m at {phase:+.2f} rad")
torque.plot_torque(max_order=8).savefig(out / "engine_torque.png", dpi=100)

# The engine model on the paper's driveline (the preset's mean torque balances its drag).
model = torque.replace_in(gc.presets.neutral_rattle(crank_angle=True), max_order=6)
sol = gc.simulate(model, t_end=1.0, dt=1e-4)
predicted = gc.excitation.speed_fluctuation(sol, "flywheel", [1, 2, 3, 4, 5, 6], window=(0.5, 1.0))
# The paper's flywheel (J1 = 0.0707 kg m²) is light for a twin: the prediction is far
# above a typical measured idle fluctuation, which is why the orders are fitted below.
print("flywheel speed fluctuation from the engine model:")
for q, pp in zip(predicted.orders, predicted.peak_to_peak_rpm):
    print(f"  order {q:g}: {pp:6.2f} rpm peak-to-peak")

# A measured idle fluctuation (here a stated target): orders 1 and 2 refitted by simulation.
fit = gc.excitation.fit_speed_fluctuation(
    model, {1: 40 * units.rpm, 2: 8 * units.rpm}, t_end=1.0, dt=1e-4
)
print(f"fit to 40 / 8 rpm at orders 1 / 2: {fit.iterations} runs, converged {fit.converged}")
print(fit.table().round(4).to_string())
