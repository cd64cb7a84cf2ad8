"""Slider-crank kinematics: exact forms against finite differences and the classical
series in the rod ratio (Den Hartog, *Mechanical Vibrations*, 1956, §5.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore.excitation import SliderCrank, crank_harmonics, cycle_angles

CRANK = SliderCrank(
    bore=86e-3, stroke=86e-3, rod_length=145e-3, reciprocating_mass=0.6, compression_ratio=17.0
)


def test_positions_at_the_dead_centres():
    s = CRANK.piston_position([0.0, math.pi, 2 * math.pi])
    np.testing.assert_allclose(s, [0.0, CRANK.stroke, 0.0], atol=1e-15)
    assert CRANK.volume(0.0) == pytest.approx(CRANK.clearance_volume, rel=1e-15)
    v_bdc = float(CRANK.volume(math.pi))
    assert v_bdc / CRANK.clearance_volume == pytest.approx(17.0, rel=1e-13)


def test_derivatives_against_central_differences():
    # Independent of the closed-form derivatives: 4th-order central differences of s.
    # Truncation ~ h^4 s^(5) ~ 1e-12 m at h = 1e-3: 1e-9 relative is a loose bound.
    theta = np.linspace(-7.0, 7.0, 301)
    h = 1e-3
    s = CRANK.piston_position
    d1 = (-s(theta + 2 * h) + 8 * s(theta + h) - 8 * s(theta - h) + s(theta - 2 * h)) / (12 * h)
    d2 = (
        -s(theta + 2 * h) + 16 * s(theta + h) - 30 * s(theta) + 16 * s(theta - h) - s(theta - 2 * h)
    ) / (12 * h**2)
    scale = CRANK.crank_radius
    np.testing.assert_allclose(CRANK.velocity_ratio(theta), d1, atol=1e-9 * scale)
    np.testing.assert_allclose(CRANK.acceleration_ratio(theta), d2, atol=1e-6 * scale)


def test_inertia_torque_is_minus_the_derivative_of_the_kinetic_energy():
    # At constant speed the reciprocating mass's kinetic energy is m (omega s')^2 / 2 and
    # the crank torque it takes is its angle derivative, with the sign reversed.
    omega = 800 * gc.units.rpm
    theta = np.linspace(0.0, 4 * math.pi, 97)
    h = 1e-4
    energy = lambda th: 0.5 * CRANK.reciprocating_mass * (omega * CRANK.velocity_ratio(th)) ** 2
    expected = -(energy(theta + h) - energy(theta - h)) / (2 * h)
    torque = CRANK.inertia_torque(theta, omega)
    np.testing.assert_allclose(torque, expected, atol=1e-6 * np.abs(torque).max())


@pytest.mark.parametrize("lam", [0.05, 0.1, 0.2, 0.3])
def test_inertia_torque_harmonics_follow_the_classical_series(lam):
    # T_i = m r² omega² (lam/4 sin θ - 1/2 sin 2θ - 3 lam/4 sin 3θ - lam²/4 sin 4θ + ...)
    # (Den Hartog 1956, §5.5), carried one power of lambda further (expanding s' s'' in
    # lambda: + lam³/16, - lam⁴/32, - 9 lam³/32, - lam⁴/8 and + 5 lam³/32 sin 5θ): the
    # exact torque's orders 1..5 agree with it up to the power after that, bounded with
    # coefficient 1 (the next coefficients are below 0.1). The first-term series alone
    # misses orders 1, 3 and 5 by lam³/16, 9 lam³/32, 5 lam³/32: more than the bound at
    # lam >= 0.1, so the test tells the exact form from the truncated one.
    r = 0.05
    crank = SliderCrank(bore=0.08, stroke=2 * r, rod_length=r / lam, reciprocating_mass=1.0)
    omega = 100.0
    scale = crank.reciprocating_mass * r**2 * omega**2
    theta = cycle_angles(1024)
    h = crank_harmonics(crank.inertia_torque(theta, omega))
    series = {
        1: (lam / 4 + lam**3 / 16, lam**5),
        2: (-0.5 - lam**4 / 32, lam**6),
        3: (-3 * lam / 4 - 9 * lam**3 / 32, lam**5),
        4: (-(lam**2) / 4 - lam**4 / 8, lam**6),
        5: (5 * lam**3 / 32, lam**5),
    }
    for order, (b, bound) in series.items():
        # sin x = cos(x - pi/2): coefficient b is amplitude |b| at phase -pi/2 (b > 0)
        # or +pi/2 (b < 0).
        a, phase = h.amplitude(order), h.phase(order)
        signed = a * math.copysign(1.0, -math.sin(phase))
        assert abs(signed / scale - b) <= bound, (order, signed / scale, b)
        assert abs(math.cos(phase)) < 1e-9  # a pure sine series: the motion is symmetric
    # Only whole orders: the inertia torque repeats every revolution.
    assert h.amplitudes[0::2].max() < 1e-12 * scale
    assert abs(h.mean) < 1e-12 * scale


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"bore": 0.0}, "bore must be a positive finite number, got 0.0"),
        ({"stroke": -1.0}, "stroke must be a positive finite number, got -1.0"),
        ({"rod_length": 0.04}, "rod_length must exceed the crank radius"),
        (
            {"reciprocating_mass": -0.1},
            "reciprocating_mass must be a finite mass >= 0 kg, got -0.1",
        ),
        ({"compression_ratio": 1.0}, "compression_ratio must be a finite number > 1, got 1.0"),
        ({"bore": "x"}, "bore must be a real number, got 'x'"),
    ],
)
def test_bad_geometry_is_refused_naming_the_argument(kwargs, message):
    base = {"bore": 0.08, "stroke": 0.09, "rod_length": 0.15}
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        SliderCrank(**{**base, **kwargs})


def test_volume_needs_a_compression_ratio_and_angles_must_be_finite():
    crank = SliderCrank(bore=0.08, stroke=0.09, rod_length=0.15)
    with pytest.raises(ValueError, match="no compression_ratio"):
        crank.volume(0.0)
    with pytest.raises(ValueError, match="theta must be finite"):
        crank.velocity_ratio([0.0, math.nan])
    with pytest.raises(ValueError, match="speed must be a positive finite number, got 0"):
        crank.inertia_torque(0.0, 0)
