"""Speed fluctuation per order: a synthetic trace built in crank angle, a recording with
and without a shaft reference, and a flywheel whose fluctuation has a closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore.excitation import speed_fluctuation

OMEGA = 800 * gc.units.rpm
ROWS = [(0.5, 2.0, 0.3), (1.0, 6.0, -1.2), (2.0, 3.0, 2.0)]  # order, rad/s, rad


def _trace(fs=5000.0, duration=1.2):
    """omega(theta) = OMEGA + sum a cos(q theta + phi), exactly in the crank angle: time
    from t(theta) = ∫ dtheta / omega on a fine angle grid, then resampled uniformly."""
    theta = np.linspace(0.0, OMEGA * duration * 1.1, 400_001)
    omega = OMEGA + sum(a * np.cos(q * theta + p) for q, a, p in ROWS)
    inv = 1.0 / omega
    t = np.concatenate(([0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(theta))))
    ts = np.arange(0.0, duration, 1.0 / fs)
    th = np.interp(ts, t, theta)
    return ts, th, OMEGA + sum(a * np.cos(q * th + p) for q, a, p in ROWS)


@pytest.mark.parametrize("reference", ["integrated speed", "encoder"])
def test_a_recordings_orders_are_twice_their_amplitudes(reference):
    # Bound 1e-4 relative: the integrated speed's trapezoidal angle error (~(dt ω)² ω''/12
    # per sample, accumulated) and the resampling are far below it.
    ts, th, w = _trace()
    if reference == "encoder":
        rec = gc.Recording({"speed": w, "angle": th}, 5000.0, angle="angle")
    else:
        rec = gc.Recording({"speed": w}, 5000.0, units={"speed": "rad/s"})
    found = speed_fluctuation(rec, "speed", [q for q, _, _ in ROWS])
    np.testing.assert_allclose(found.peak_to_peak, [2 * a for _, a, _ in ROWS], rtol=1e-4)
    np.testing.assert_allclose(found.peak_to_peak_rpm, found.peak_to_peak / gc.units.rpm)
    # The mean speed in time is the angle turned over the time taken (not OMEGA, the
    # mean over the angle): over the analysed whole revolutions, within 1e-5.
    assert found.mean_speed == pytest.approx((th[-1] - th[0]) / (ts[-1] - ts[0]), rel=1e-4)
    assert found.as_dict() == {q: pytest.approx(2 * a, rel=1e-4) for q, a, _ in ROWS}


def test_a_flywheel_under_an_order_torque_has_the_closed_form_fluctuation():
    # A free flywheel under T(theta) = sum A_q cos(q theta + phi_q) keeps its energy
    # balance exactly: J omega² / 2 = J Omega0² / 2 + sum (A_q / q) (sin(q theta + phi_q)
    # - sin phi_q). Its speed as a function of the angle, rebuilt from that and analysed by
    # an FFT over one revolution, gives the orders' Δn_pp independently of the solver and
    # of the least-squares fit. Bound 1e-5 relative: the solver's rtol 1e-8 and the output
    # sampling are far below it.
    j = 0.5
    rows = [(1.0, 20.0, 0.0), (2.0, 10.0, 1.0)]
    m = gc.Model()
    m.add_inertia("flywheel", j)
    m.set_speed("flywheel", OMEGA)
    m.add_angle_load("engine", "flywheel", orders=rows)
    sol = gc.simulate(m, t_end=0.6, dt=2e-4)
    found = speed_fluctuation(sol, "flywheel", [1.0, 2.0], window=(0.1, 0.6))
    theta = 2 * math.pi * np.arange(4096) / 4096
    work = sum(a / q * (np.sin(q * theta + p) - math.sin(p)) for q, a, p in rows)
    omega = np.sqrt(OMEGA**2 + 2 * work / j)
    c = np.fft.rfft(omega) / theta.size
    np.testing.assert_allclose(found.peak_to_peak, [4 * abs(c[1]), 4 * abs(c[2])], rtol=1e-5)
    # To first order that is 2 A / (J q Omega): the first-order reading is 0.6 % off here.
    np.testing.assert_allclose(
        found.peak_to_peak, [2 * a / (j * q * OMEGA) for q, a, _ in rows], rtol=1e-2
    )
    assert found.source == "simulation" and found.channel == "flywheel"


def test_a_tacho_reference_reads_what_the_encoder_reads():
    # The same run through a synthetic 60-pulse tacho (the angle a cubic spline through
    # the pulses, as on a bench) and through the exact encoder angle. Bound 1e-3: the
    # spline's error between pulses over a 6° pitch at this speed fluctuation.
    m = gc.Model()
    m.add_inertia("flywheel", 0.2)
    m.set_speed("flywheel", OMEGA)
    m.add_angle_load("engine", "flywheel", orders=[(0.5, 8.0, 0.0), (1.0, 20.0, 1.0)])
    sol = gc.simulate(m, t_end=0.8, dt=1e-4)
    encoder = speed_fluctuation(sol, "flywheel", [0.5, 1.0], window=(0.1, 0.8))
    rec = gc.Recording.from_solution(
        sol, ["flywheel"], "velocity", tacho="flywheel", pulses_per_rev=60, window=(0.1, 0.8)
    )
    tacho = speed_fluctuation(rec, "flywheel", [0.5, 1.0])
    np.testing.assert_allclose(tacho.peak_to_peak, encoder.peak_to_peak, rtol=1e-3)


def test_bad_input_names_the_argument():
    ts, th, w = _trace(duration=0.3)
    rec = gc.Recording({"speed": w}, 5000.0)
    with pytest.raises(ValueError, match="channel 'rpm' is not in the recording"):
        speed_fluctuation(rec, "rpm", [1.0])
    with pytest.raises(ValueError, match="orders must be a positive finite number, got -1.0"):
        speed_fluctuation(rec, "speed", [-1.0])
    with pytest.raises(ValueError, match="orders must not repeat"):
        speed_fluctuation(rec, "speed", [1.0, 1.0])
    with pytest.raises(ValueError, match="reference is for a Solution"):
        speed_fluctuation(rec, "speed", [1.0], reference="x")
    with pytest.raises(ValueError, match="data must be a gearcore.Solution or gearcore.Recording"):
        speed_fluctuation({"speed": w}, "speed", [1.0])
    back = gc.Recording({"speed": -w}, 5000.0)
    with pytest.raises(ValueError, match="must be a positive speed"):
        speed_fluctuation(back, "speed", [1.0])
    m = gc.Model()
    m.add_inertia("flywheel", 1.0)
    m.set_speed("flywheel", 10.0)
    sol = gc.simulate(m, t_end=1.0, dt=1e-2)
    with pytest.raises(ValueError, match="reference 'crank' is not a DOF of the solution"):
        speed_fluctuation(sol, "flywheel", [1.0], reference="crank")
    assert math.isfinite(speed_fluctuation(sol, "flywheel", [1.0]).mean_speed)
