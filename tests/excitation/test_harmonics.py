"""The FFT over 720° of crank angle: exact on sampled harmonics, Parseval, and the sign
and phase convention of Model.add_angle_load checked by a simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore.excitation import crank_harmonics, cycle_angles


def test_known_half_orders_are_recovered_exactly():
    # Orders at or below Nyquist of the samples are exact up to rounding (1e-12).
    theta = cycle_angles(96)
    rows = [(0.5, 3.0, 0.4), (1.0, 1.5, -2.0), (2.5, 0.25, 3.0), (6.0, 2.0, -0.1)]
    signal = 7.0 + sum(a * np.cos(q * theta + p) for q, a, p in rows)
    h = crank_harmonics(signal)
    assert h.mean == pytest.approx(7.0, abs=1e-12)
    got = h.rows(min_amplitude=1e-9)
    assert len(got) == len(rows)
    for (q, a, p), (q2, a2, p2) in zip(rows, got):
        assert q2 == q and a2 == pytest.approx(a, rel=1e-12)
        assert math.remainder(p2 - p, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    assert h.amplitude(2.5) == pytest.approx(0.25, rel=1e-12)
    assert h.phase(1.0) == pytest.approx(-2.0, abs=1e-12)


def test_parseval_and_rebuilding_the_samples():
    rng = np.random.default_rng(3)
    for m in (64, 65):  # even (a Nyquist term) and odd
        x = rng.normal(size=m) + 2.0
        h = crank_harmonics(x)
        assert h.nyquist == (m % 2 == 0)
        assert h.mean_square() == pytest.approx(float(np.mean(x**2)), rel=1e-12)
        np.testing.assert_allclose(h.evaluate(cycle_angles(m)), x, atol=1e-12)


def test_rows_filter_and_bad_arguments():
    h = crank_harmonics(np.cos(cycle_angles(32)) + 1e-3 * np.cos(4 * cycle_angles(32)))
    assert [r[0] for r in h.rows(max_order=2.0, min_amplitude=1e-6)] == [1.0]
    assert [r[0] for r in h.rows(min_amplitude=1e-6)] == [1.0, 4.0]
    with pytest.raises(ValueError, match="max_order must be a positive finite number, got -1"):
        h.rows(-1)
    with pytest.raises(ValueError, match="min_amplitude must be finite and >= 0, got -1.0"):
        h.rows(min_amplitude=-1.0)
    with pytest.raises(ValueError, match="order must be a multiple of 1/2 up to 8, got 0.3"):
        h.amplitude(0.3)
    with pytest.raises(ValueError, match="signal must be 1-D with at least 4 samples"):
        crank_harmonics([1.0, 2.0])
    with pytest.raises(ValueError, match="signal must be finite"):
        crank_harmonics([1.0, 2.0, math.inf, 0.0])
    with pytest.raises(ValueError, match="samples must be an integer >= 4, got 2.5"):
        cycle_angles(2.5)


def test_the_convention_is_add_angle_loads():
    # A heavy flywheel spinning almost steadily: J theta'' equals the load at the crank
    # angle the solver reached, T(theta) = mean + sum A cos(q theta + phi). Rebuilding
    # the torque from the harmonics at the simulated angle checks the sign and phase
    # convention through the engine (the solver's exact load evaluation: rtol 1e-10).
    theta = cycle_angles(64)
    signal = (
        5.0
        + 40.0 * np.sin(0.5 * theta + 0.3)
        - 25.0 * np.cos(3.0 * theta)
        + 10 * np.sin(2.5 * theta - 1.0)
    )
    h = crank_harmonics(signal)
    m = gc.Model()
    m.add_inertia("flywheel", 50.0)
    m.set_speed("flywheel", 80.0)
    m.set_initial("flywheel", position=0.7)
    m.add_angle_load("engine", "flywheel", mean=h.mean, orders=h.rows(min_amplitude=1e-9))
    sol = gc.simulate(m, t_end=0.3, dt=1e-3)
    torque = 50.0 * sol.acceleration("flywheel")
    angle = sol.position("flywheel")
    expected = (
        5.0
        + 40.0 * np.sin(0.5 * angle + 0.3)
        - 25.0 * np.cos(3.0 * angle)
        + 10 * np.sin(2.5 * angle - 1.0)
    )
    np.testing.assert_allclose(torque, expected, atol=1e-9 * 80.0)
