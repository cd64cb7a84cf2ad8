"""Computations the dynamics modules take from the core instead of re-implementing them:
the drag power at the nominal speeds and the deviation states (nominal motion)."""

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore import _core
from gearcore.dynamics import driveline
from gearcore.dynamics.nonlinear_response import _deviations, _initial_state


def test_nominal_losses_equal_the_drag_law_at_the_nominal_speeds_bit_for_bit():
    m = gc.presets.neutral_rattle()
    total = 0.0
    for name in m.elements:
        if m.element_kind(name) != "drag":
            continue
        a, b = m.element_dofs(name)
        p = m.parameters(name)
        arm_a, arm_b = p["arms"]
        rate = arm_a * m.nominal_speed(a) - (arm_b * m.nominal_speed(b) if b else 0.0)
        force = p["viscous"] * rate + p["coulomb"] * math.tanh(rate / p["coulomb_speed"])
        total += force * rate
    assert total > 0 and driveline.nominal_losses(m) == total


def test_deviation_states_are_the_signals_minus_the_nominal_motion():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_inertia("b", 0.5)
    m.set_speed("a", 10.0, position=0.2)
    m.set_speed("b", 10.0)
    m.add_spring("s", "a", "b", stiffness=1e3, damping=0.5)
    m.set_initial("a", position=0.2 + 1e-3, velocity=9.0)
    x0 = _initial_state(m)
    np.testing.assert_array_equal(x0, [(0.2 + 1e-3) - 0.2, 0.0, 9.0 - 10.0, 0.0])
    sol = gc.simulate(m, 0.1, 1e-3)
    dev = _deviations(sol, m)
    assert dev.shape == (len(sol.t), 4)
    t = sol.t
    np.testing.assert_array_equal(dev[:, 0], sol.position("a") - (0.2 + t * 10.0))
    np.testing.assert_array_equal(dev[:, 3], sol.velocity("b") - 10.0)
    np.testing.assert_allclose(dev[-1], sol.final_state(), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="deviation_states: position and velocity"):
        _core.deviation_states(m._core, t, np.zeros((1, len(t))), np.zeros((2, len(t))))


def test_deviation_states_subtract_the_solvers_nominal_motion_with_acceleration():
    # The nominal motion the solver adds to its output, position + t (speed + a t / 2),
    # in that arithmetic order: its deviations are the solver's own.
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_mass("y", 2.0)
    m.set_speed("x", 3.0, acceleration=9.81, position=0.1)
    m.set_speed("y", 3.0, acceleration=9.81)
    m.add_spring("s", "x", "y", stiffness=1e4, damping=1.0)
    m.add_load("f", "x", mean=1.0, harmonics=[(50.0, 1.0, 0.0)])
    sol = gc.simulate(m, 0.5, 1e-3)
    dev = _deviations(sol, m)
    t = sol.t
    np.testing.assert_array_equal(dev[:, 0], sol.position("x") - (0.1 + t * (3.0 + 0.5 * 9.81 * t)))
    np.testing.assert_array_equal(dev[:, 2], sol.velocity("x") - (3.0 + 9.81 * t))
    np.testing.assert_allclose(dev[-1], sol.final_state(), rtol=0, atol=1e-12)
