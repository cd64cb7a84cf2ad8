"""The energy balance of an undamped gear mesh with a phase-varying stiffness (issue #21).

The mesh force acts along the line of action only (the standard lumped mesh model of the
literature, e.g. the defect seed's Eq. 1): the stiffness k(φ) is modulated by the pinion
angle but exerts no torque -∂V/∂φ on it. The modulation therefore does work of its own,
the parametric power ½ k'(φ) φ' δ², and an undamped mesh near parametric resonance gains
energy far beyond the drive's work. The balance that closes is (docs/concepts.md §4):

    d/dt (Σ ½ J q'² + ½ k(φ) δ²) = Σ_prescribed R q' + ½ k'(φ) φ' δ²
"""

import math

import numpy as np
from scipy.integrate import trapezoid

import gearcore as gc
from gearcore import gears

Z, RB1, RB2, JG = 20, 0.03, 0.06, 4e-3
K_MEAN = 1e8


def test_parametric_work_closes_the_energy_balance():
    p = 2 * math.pi / Z
    phases = np.linspace(0.0, p, 16, endpoint=False)
    table = gears.mesh_table(phases, K_MEAN * (1 + 0.2 * np.cos(2 * math.pi * phases / p)), p)
    wn = math.sqrt(K_MEAN * RB2**2 / JG)
    omega = 2 * wn / Z  # the tooth frequency at twice the natural one: parametric resonance
    m = gc.Model()
    m.add_inertia("pinion", 1e-3)
    m.add_inertia("gear", JG)
    m.prescribe("pinion", speed=omega)
    m.set_speed("gear", omega * RB1 / RB2)
    m.add_gear_mesh(
        "mesh",
        "pinion",
        "gear",
        base_radii=(RB1, RB2),
        teeth=(Z, 40),
        stiffness=table,
        backlash=0.0,
    )
    m.set_initial("gear", velocity=omega * RB1 / RB2 + 1e-3)  # a small disturbance
    sol = gc.simulate(m, t_end=0.02, dt=2e-7, rtol=1e-11)

    phi = sol.position("pinion")
    k = m.gear_mesh_stiffness("mesh", phi)
    h = 1e-6
    dk = (m.gear_mesh_stiffness("mesh", phi + h) - m.gear_mesh_stiffness("mesh", phi - h)) / (2 * h)
    f = sol.force("mesh")
    delta = f / k  # backlash 0, undamped: f = k δ on either flank
    energy = 0.5 * JG * sol.velocity("gear") ** 2 + 0.5 * k * delta**2
    drive = sol.reaction("pinion") * sol.velocity("pinion")
    parametric = 0.5 * dk * sol.velocity("pinion") * delta**2
    gain = energy[-1] - energy[0]
    w_drive = trapezoid(drive, sol.t)
    w_param = trapezoid(parametric, sol.t)
    disturbance = 0.5 * JG * 1e-3**2
    # Near parametric resonance the modulation's work grows the 2 nJ disturbance by
    # eight orders of magnitude (0.16 J in 20 ms), and without it the balance does not
    # close (the drive's work, 15 J, is mostly J w_mean v of the gear's oscillation v).
    assert w_param > 1e6 * disturbance
    assert abs(gain - w_drive) > 1e4 * abs(gain - w_drive - w_param)
    # Closed to 3e-6 J of 15 J (measured): the trapezoid error on 1e5 samples, rtol 1e-11.
    assert abs(gain - w_drive - w_param) < 1e-5 * (abs(w_drive) + abs(w_param))
