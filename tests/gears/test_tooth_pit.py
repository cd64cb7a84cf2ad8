"""A pit with material missing over part of the flank (gears.ToothDefect(extent=...)):
at light load the mating flank loses contact over the pit, the mesh force reaching zero
and never pulling, and only while the pitted tooth is there."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore import gears

DEG = math.pi / 180


def _pair():
    pinion = gears.Gear(20, 3e-3, 20 * DEG, 0.02)
    wheel = gears.Gear(31, 3e-3, 20 * DEG, 0.02)
    return gears.GearPair(pinion, wheel)


def _run(defects=(), torque=20.0):
    # The pinion turns at 50 rad/s; the wheel is held back by a light torque (its static
    # deflection ~2 µm against a 20 µm pit), the mesh damped (damping ratio ~0.1), the
    # wheel started on its static deflection.
    pair = _pair()
    m = gc.Model()
    m.add_inertia("pinion", 1e-4)
    m.add_inertia("wheel", 4e-4)
    w = 50.0
    m.prescribe("pinion", speed=w)
    m.set_speed("wheel", w * 20 / 31)
    m.add_gear_mesh(
        "mesh",
        "pinion",
        "wheel",
        pair=pair,
        stiffness=pair.rectangular_wave(),
        backlash=1e-4,
        damping=1500.0,
        defects=defects,
    )
    m.add_load("resist", "wheel", mean=-torque)
    rb2 = pair.gear.base_radius
    delta0 = 0.5e-4 + torque / rb2 / pair.mean_mesh_stiffness()
    m.set_initial("wheel", position=-delta0 / rb2)
    return m, gc.simulate(m, t_end=0.3, dt=2e-5)


def test_a_pit_in_single_contact_loses_contact_over_it_and_never_pulls():
    pair = _pair()
    eps = pair.contact_ratio
    # Single contact of a pair: local phases [(eps - 1) p, p), fractions [(eps-1)/eps, 1/eps].
    lo, hi = (eps - 1) / eps, 1 / eps
    extent = (lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo))
    pit = gears.ToothDefect("pinion", 3, 0.02, depth=20e-6, k_unit=1e-9, extent=extent)
    m, sol = _run([pit])
    _, healthy = _run()
    force, free = sol.force("mesh"), sol.mode("mesh") == 0
    assert np.all(force >= 0.0) and np.all(healthy.force("mesh") >= 0.0)  # never pulls
    assert not np.any(healthy.mode("mesh")[sol.t > 0.02] == 0)  # healthy: always in contact
    info = m.gear_mesh_info("mesh")
    p, length = info["period"], info["contact_length"]
    # Pinion tooth 3's pairs n = 3 + 20 k: local phase of the latest one at each sample.
    phi = 50.0 * sol.t
    k = np.floor((phi - 3 * p) / (20 * p))
    s = phi - (3 + 20 * k) * p
    in_pit = (s > extent[0] * length) & (s < extent[1] * length)
    late = sol.t > 0.02  # the start's transient
    assert np.any(free & late)
    assert np.all(force[free] == 0.0)
    # Contact is lost only where the pitted tooth carries the load, or while the wheel
    # flies across the backlash after it (within the next mesh period).
    after = (s >= extent[0] * length) & (s < extent[1] * length + p)
    assert np.all(after[free & late])
    # Every pass of the pitted tooth loses contact as the flank runs into the pit (the
    # wheel, held back, then drops onto the pit's floor: 20 µm at ~2000 m/s² take 0.14 ms
    # of the pit's 1.5 ms).
    passes = np.unique(k[in_pit & late])
    assert passes.size >= 2
    for kk in passes:
        assert np.any(free[in_pit & late & (k == kk)])


def test_a_pit_over_the_whole_contact_is_the_tooth_offset():
    # extent None: the depth is the tooth's offset over all of its contact (and its
    # neighbours' blend), as before; a full extent (0, 1) only differs by its ramps.
    pair = _pair()
    whole = gears.ToothDefect("pinion", 3, 0.002, depth=5e-6)
    _, a = _run([whole])
    rows = [whole.row()]
    assert rows[0][5:] == (0.0, 0.0)
    assert gears.ToothDefect("pinion", 3, 0.02, depth=5e-6, extent=(0, 1)).row()[5:] == (0.0, 1.0)
    assert a.force("mesh").size and pair.contact_ratio > 1


@pytest.mark.parametrize("extent", [(0.6, 0.4), (-0.1, 0.5), (0.2, 1.5), (0.3,), "ab"])
def test_the_extent_is_validated(extent):
    with pytest.raises(ValueError, match="extent"):
        gears.ToothDefect("pinion", 3, 0.01, depth=1e-5, extent=extent)


def test_a_pit_round_trips_through_a_model_file(tmp_path):
    pit = gears.ToothDefect("gear", 7, 0.01, depth=1e-5, extent=(0.25, 0.5))
    m, _ = _run([pit])
    path = tmp_path / "pit.toml"
    path.write_text(m.to_toml())
    back = gc.load_model(path)
    spec = back.spec("mesh")
    assert spec.defects == (pit,) or list(spec.defects) == [pit]
