"""Fuzz: runs started exactly on a contact surface behave as runs started a hair away
from it, where the surface is an ordinary located root (issue #21).

A mass on a soft spring with a clearance, started on a flank with a random velocity
(often zero) and a random load (often zero), backlash random or 0. The reference
starts 1e-12 of the motion's scale inside the gap (for backlash 0: on the coast side),
so CVODE sees a sign and locates the crossing itself. Before the start-mode fix, a
start on the surface with the motion going into contact stayed free."""

import math
import os

import hypothesis.strategies as hs
import numpy as np
from hypothesis import given, settings

import gearcore as gc

SCALE = int(os.environ.get("GEARCORE_FUZZ_SCALE", "1"))


def run(x0, v0, *, backlash, force, law, damping):
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_spring("soft", "x", stiffness=100.0)
    m.add_clearance("gap", "x", None, stiffness=1e4, backlash=backlash, damping=damping, law=law)
    m.add_load("push", "x", mean=force)
    m.set_initial("x", position=x0, velocity=v0)
    return gc.simulate(m, t_end=0.1, dt=1e-3, rtol=1e-10)


@settings(max_examples=30 * SCALE)
@given(
    backlash=hs.sampled_from([0.0, 1e-6, 1e-3, 0.1]),
    flank=hs.sampled_from([1.0, -1.0]),
    v0=hs.sampled_from([0.0, 0.0, 1e-3, -1e-3, 1.0, -1.0]),
    force=hs.sampled_from([0.0, 0.0, 1.0, -1.0, 100.0, -100.0]),
    law=hs.sampled_from(["elastobacklash", "kelvin_voigt"]),
    damping=hs.sampled_from([0.0, 5.0]),
)
def test_a_start_on_a_flank_equals_a_start_a_hair_inside(backlash, flank, v0, force, law, damping):
    on = flank * backlash / 2
    scale = backlash + abs(force) / 1e4 + abs(v0) * 0.01 + 1e-6
    inside = on - flank * 1e-12 * scale
    a = run(on, v0, backlash=backlash, force=force, law=law, damping=damping)
    b = run(inside, v0, backlash=backlash, force=force, law=law, damping=damping)
    assert a.success and b.success
    # 1e-12 of the scale apart at t0; the runs diverge only through the solver's error
    # (rtol 1e-10) and the separation band (1e-8 of the backlash, where no force acts).
    err = np.max(np.abs(a.position("x") - b.position("x")))
    assert err <= 1e-6 * scale + 1e-8 * backlash, (err, scale)
    assert math.isfinite(a.rms("x"))
