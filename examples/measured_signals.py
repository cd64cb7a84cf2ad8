"""Measured signals: a bench recording analysed like a simulation, and the two compared.

A stand-in for a bench file: the paper's idle driveline (pre-damper clutch, 0.2 N m/deg)
is simulated, and its flywheel, gearbox-input and loose-gear angular accelerations are
written to a CSV file as a data recorder would, in mV of a torsional sensor of
10 mV/(rad/s²) with sensor noise, together with a once-per-revolution tacho on the
crank. The file is read back with the sensitivity, analysed (engine-order harmonics,
isolation %, rattle criteria) and compared with the simulation taken through the same
code path (``Recording.from_solution``).

Run: python examples/measured_signals.py [OUT]   (writes bench.csv and two figures into OUT)
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import gearcore as gc
from gearcore.plotting.comparison import plot_comparison, plot_spectra
from gearcore.results.recording import comparison_table

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
window = (0.5, 1.0)  # s, after the start-up transient

model = gc.presets.neutral_rattle(clutch_stiffness=0.2)
sol = gc.simulate(model, t_end=1.0, dt=1e-4)

# -- the "bench file": mV at 10 mV/(rad/s²), noise, a 5 V tacho pulse per crank turn --
rng = np.random.default_rng(1)
s = sol.window(window)
t = sol.t[s]
crank = sol.position("flywheel")[s]
columns = {"t": t, "tacho": 5.0 * (np.mod(crank, 2 * np.pi) < 0.3)}
for dof in ("flywheel", "input", "loose"):
    acc = sol.acceleration(dof)[s]
    columns[dof] = 10.0 * (acc + 0.02 * np.std(acc) * rng.standard_normal(t.size))
path = out / "bench.csv"
header = ",".join(columns)
np.savetxt(
    path,
    np.column_stack(list(columns.values())),
    delimiter=",",
    header=header,
    comments="",
    fmt="%.9g",
)

# -- read and analyse it -----------------------------------------------------------------
sensitivity = {dof: "10 mV/rad/s²" for dof in ("flywheel", "input", "loose")}
measured = gc.read_recording(path, time="t", tacho="tacho", sensitivity=sensitivity)
# Like for like: the simulation through the same code path and the same kind of shaft
# reference (a synthetic once-per-revolution tacho on the crank).
simulated = gc.Recording.from_solution(
    sol, ["flywheel", "input", "loose"], tacho="flywheel", window=window
)
print(measured)
print(f"crank speed from the tacho: {gc.units.to_rpm(measured.mean_speed()):.1f} rpm")

orders = [1, 2]
r_sim = gc.metrics.rattle(
    sol, driving_gear="input", loose_gear="loose", reference="flywheel", mesh="mesh", window=window
)
numbers = {}
for label, rec in (("simulated", simulated), ("measured", measured)):
    iso = rec.isolation("flywheel", "input", orders=orders)
    amps = rec.harmonic_amplitudes("flywheel", orders=orders)
    r = rec.rattle(
        "input",
        inertia=model.inertia("loose"),
        drag_torque=r_sim.drag_torque,
        radii=(gc.presets.R_INPUT, gc.presets.R_LOOSE),
        loose_gear="loose",
        reference="flywheel",
    )
    numbers[label] = {
        "flywheel order 1 [rad/s²]": amps[0],
        "flywheel order 2 [rad/s²]": amps[1],
        "isolation order 1 [%]": iso[0],
        "isolation order 2 [%]": iso[1],
        "L_beta [dB]": r.l_beta,
        "rattle index [-]": r.rattle_index,
    }
table = comparison_table(numbers["simulated"], numbers["measured"])
print(table.to_string(float_format=lambda v: f"{v:.4g}"))
print(f"L_beta from the simulation's exact RMS: {r_sim.l_beta:+.2f} dB")
# The exact crank angle (an encoder) sees the order-1 speed fluctuation (~320 rad/s² at
# 800 rpm: 0.046 rad) that a tacho once per revolution cannot; the input's order 2 then
# reads differently (sidebands of its order 1): compare through the same kind of reference.
encoder = gc.Recording.from_solution(sol, ["flywheel", "input"], angle="flywheel", window=window)
print(
    f"input order 2: {encoder.harmonic_amplitudes('input', orders=orders)[1]:.4g} rad/s² in "
    f"the exact angle, {simulated.harmonic_amplitudes('input', orders=orders)[1]:.4g} in "
    "the tacho's"
)

fig = plot_spectra(
    [(simulated, "input", "simulated"), (measured, "input", "measured")], orders=True, xmax=20
)
fig.savefig(out / "measured_vs_simulated.png", dpi=100)
fig = plot_comparison(table)
fig.savefig(out / "comparison.png", dpi=100)
plt.close("all")
