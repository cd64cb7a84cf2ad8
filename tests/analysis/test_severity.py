"""Vibration severity (seeds/002 Eqs. 9–10, ISO 20816-1 band) against closed form."""

import math

import pytest

import gearcore as gc
from gearcore.analysis import severity


def shaken(amp_x=1e-5, amp_y=2e-5, f=120.0, slow=0.0, v=0.5):
    """Two prescribed axes: x travels at v with a harmonic of amplitude amp_x at f Hz
    (and a slow 2 Hz one of amplitude ``slow``), y shakes at f with amp_y."""
    m = gc.Model()
    m.add_mass("hx", 1.0)
    m.add_mass("hy", 1.0)
    w = 2 * math.pi * f
    harm = [(w, amp_x, 0.0)] + ([(2 * math.pi * 2.0, slow, 0.0)] if slow else [])
    m.prescribe("hx", speed=v, harmonics=harm)
    m.prescribe("hy", harmonics=[(w, amp_y, 0.3)])
    m.add_mass("probe", 1.0)  # the solver needs a state
    m.add_spring("probe_spring", "probe", stiffness=1.0)
    return gc.simulate(m, t_end=2.0, dt=2e-5), w


def test_rms_velocity_of_a_harmonic_is_a_omega_over_root_two():
    sol, w = shaken()
    vx = severity.velocity_rms(sol, "hx")
    # In band (120 Hz in 10–1000 Hz) the zero-phase Butterworth passes |H|² = 1 − 1e-5;
    # the filter's start/end transients over 2 s leave < 0.5 %.
    assert vx == pytest.approx(1e3 * 1e-5 * w / math.sqrt(2), rel=5e-3)


def test_combined_severity_is_the_root_sum_of_squares():
    sol, w = shaken()
    out = severity.vibration_severity(sol, ["hx", "hy"])
    assert out["V_s"] == pytest.approx(math.hypot(out["hx"], out["hy"]), rel=1e-12)
    assert out["hy"] == pytest.approx(1e3 * 2e-5 * w / math.sqrt(2), rel=5e-3)


def test_out_of_band_motion_and_the_nominal_travel_are_removed():
    # 2 Hz is below ISO's 10 Hz edge: a 4th-order filter applied twice leaves (2/10)^8.
    base, _ = shaken()
    slow, _ = shaken(slow=1e-3)  # 1 mm at 2 Hz: 12.6 mm/s of velocity amplitude
    assert severity.velocity_rms(slow, "hx") == pytest.approx(
        severity.velocity_rms(base, "hx"), rel=1e-2
    )
    # A mass on its nominal constant-acceleration motion (the free-fall form): V ≈ 0.
    m = gc.Model()
    m.add_mass("fall", 2.0)
    m.set_speed("fall", 0.5, acceleration=9.81)
    m.add_load("weight", "fall", mean=2.0 * 9.81)
    sol = gc.simulate(m, t_end=0.5, dt=1e-4)
    assert severity.velocity_rms(sol, "fall", band=(10, 400)) < 1e-9


def test_bad_input():
    sol, _ = shaken()
    with pytest.raises(ValueError, match="band"):
        severity.velocity_rms(sol, "hx", band=(100, 10))
    with pytest.raises(ValueError, match="dt <= "):
        severity.velocity_rms(sol, "hx", band=(10, 5000))
    with pytest.raises(ValueError, match="at least one"):
        severity.vibration_severity(sol, [])
    m = gc.Model()
    m.add_inertia("shaft", 1.0)
    m.prescribe("shaft", speed=10.0, harmonics=[(2 * math.pi * 50, 1e-3, 0.0)])
    m.add_inertia("probe", 1.0)
    m.add_spring("s", "shaft", "probe", stiffness=1.0)
    rotating = gc.simulate(m, t_end=0.1, dt=1e-4)
    with pytest.raises(ValueError, match="'shaft' must be a translational DOF"):
        severity.velocity_rms(rotating, "shaft")
