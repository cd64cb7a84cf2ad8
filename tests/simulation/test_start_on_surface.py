"""Runs that start exactly on a contact surface (issue #21): the contact the motion goes
into is engaged from t0, for a clearance, a rack mesh and a sweep row at backlash 0.
Before the fix each of these started free and stayed free (or slammed shut later), with
status ok. The C++ side (cpp/tests/test_start_on_surface.cpp) covers the gear mesh, the
clutch damper's stage boundaries and the derivative logic."""

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore import gears


def pushed_mass(backlash, *, force=100.0, damping=0.0):
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_clearance("gap", "x", None, stiffness=1e4, backlash=backlash, damping=damping)
    m.add_load("push", "x", mean=force)
    return m


@pytest.mark.parametrize("force", [100.0, -100.0])
def test_backlash_zero_contact_pushed_closed_is_a_spring(force):
    # Undamped on one flank the contact is a linear spring: x = F/k (1 - cos(100 t)).
    # Before the fix: free flight, x = F t^2 / 2 (50 m after 1 s), no event.
    sol = gc.simulate(pushed_mass(0.0, force=force), t_end=0.2, dt=1e-3, rtol=1e-10)
    exact = force / 1e4 * (1 - np.cos(100 * sol.t))
    # 1e-7 m of a 0.02 m swing: rtol 1e-10 and the tangential grazes at x = 0.
    np.testing.assert_allclose(sol.position("x"), exact, atol=1e-7)
    assert sol.contact("gap")[1] == np.sign(force)


def test_sweep_row_at_backlash_zero_agrees_with_backlash_1e_12():
    # A loaded gear with a prescribed, fluctuating driver: at backlash 0 and 1e-12 m the
    # pair stays in contact; the 1e-12 row closes its gap by an ordinary located event
    # within picoseconds, the 0 row starts on the flank. Before the fix the 0 row's gear
    # stayed decoupled for the whole run (RMS 6x off).
    m = gc.Model()
    m.add_inertia("driver", 0.01)
    m.add_inertia("gear", 5e-4)
    w = 100.0
    m.prescribe("driver", speed=w, harmonics=[(2 * w, 1e-4, 0.0)])
    m.set_speed("gear", w * 0.03 / 0.045)
    m.add_clearance(
        "mesh", "driver", "gear", stiffness=2e8, damping=200.0, backlash=1e-4, arms=(0.030, 0.045)
    )
    m.add_load("drag", "gear", mean=-2.0)
    table = gc.sweep(
        m,
        {"mesh.backlash": [0.0, 1e-12]},
        t_end=0.1,
        dt=1e-4,
        metrics=[gc.sweep.rms("gear")],
        progress=False,
        rtol=1e-9,
    )
    assert list(table["status"]) == ["ok", "ok"]
    rms = table.filter(like="rms").to_numpy()[:, 0]
    # 1e-12 m against a ~1e-7 m static deflection (2 N m / 0.045 m / 2e8 N/m): 1e-5
    # relative, plus rtol 1e-9.
    assert rms[0] == pytest.approx(rms[1], rel=1e-4)
    # and the contact carries the load: the gear follows the driver's 2w harmonic.
    assert rms[0] > 0.5 * (2 * w) ** 2 * 1e-4 * 0.03 / 0.045 / math.sqrt(2)


def test_rack_mesh_started_on_the_flank_under_load():
    # A carrier pushed along a fixed rack by 2 kN, started at delta = 0 with backlash 0
    # (on the drive flank): the mesh takes the load at once and the carrier settles at
    # F/(k cos^2 alpha). Before the fix the carrier ran free.
    deg = math.pi / 180
    pair = gears.GearPair(gears.Gear(19, 8e-3, 20 * deg, 0.03), gears.Rack(8e-3, 20 * deg, 0.03))
    alpha = pair.working_pressure_angle
    k = pair.mean_mesh_stiffness()
    p = pair.mesh_period
    radius = pair.pinion.pitch_radius
    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_mass("carrier", 20.0)
    v = 0.5
    m.prescribe("gear", speed=-v / radius)
    m.set_speed("carrier", v)
    off = gears.rack_mesh_phase_offset(pair, gear_angle=0.0, carrier_position=0.0)
    m_eq = 20.0 / math.cos(alpha) ** 2
    m.add_rack_mesh(
        "mesh",
        "gear",
        pair=pair,
        carrier="carrier",
        stiffness=gears.PairStiffness(p, [0.0, p], [[k, 0.0, 0.0, 0.0]]),
        backlash=0.0,
        damping=0.2 * math.sqrt(k * m_eq),
        phase_offset=off,
    )
    m.add_load("push", "carrier", mean=2000.0)
    sol = gc.simulate(m, t_end=0.02, dt=1e-5, rtol=1e-9)
    assert sol.success
    force = sol.force("mesh")
    assert force[1] > 0.0  # engaged from the first sample
    assert sol.contact("mesh")[1] == 1
    dev = sol.position("carrier")[-1] - v * sol.t[-1]
    # The damped transient (zeta 0.1 at ~5e3 rad/s) is e^-10 after 20 ms.
    assert dev == pytest.approx(2000.0 / (k * math.cos(alpha) ** 2), rel=1e-3)
    assert force.max() < 2.05 * 2000.0 / math.cos(alpha)
