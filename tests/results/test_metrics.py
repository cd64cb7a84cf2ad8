"""Exact RMS from the solver's quadrature, rattle criteria, harmonic isolation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, simpson

import gearcore as gc
from gearcore import presets
from gearcore.results import metrics


def test_exact_acceleration_rms_does_not_depend_on_dt():
    # R2 rattles: impacts last ~0.1 ms, so RMS from 1e-3 s samples is off by several %.
    m = presets.rattle_benchmark("R2")
    fine = gc.simulate(m, t_end=0.4, dt=1e-4)
    coarse = gc.simulate(m, t_end=0.4, dt=1e-3)
    w = (0.1, 0.4)
    exact_fine, exact_coarse = fine.rms("loose", window=w), coarse.rms("loose", window=w)
    # Same solver steps either way (output is interpolated), and the pieces an output time
    # cuts a step into add up to the whole step: equal to rounding.
    assert exact_coarse == pytest.approx(exact_fine, rel=1e-12)
    sampled = np.sqrt(np.mean(coarse.acceleration("loose")[coarse.window(w)] ** 2))
    assert abs(sampled / exact_fine - 1) > 5e-3  # the error the quadrature removes


def test_exact_rms_of_a_prescribed_harmonic():
    omega, amp = 2 * math.pi * 7.0, 1e-3
    m = gc.Model()
    m.add_inertia("shaft", 1.0)
    m.add_inertia("idler", 1.0)  # the solver needs a state
    m.prescribe("shaft", speed=10.0, harmonics=[(omega, amp, 0.3)])
    m.add_spring("s", "shaft", "idler", stiffness=1.0)
    sol = gc.simulate(m, t_end=1.0, dt=1e-2)
    # 7 whole periods: RMS of -A w^2 cos(wt + phi) is A w^2 / sqrt 2. Prescribed DOFs are
    # integrated in closed form: to rounding.
    assert sol.rms("shaft") == pytest.approx(amp * omega**2 / math.sqrt(2), rel=1e-13)


def test_exact_rms_of_prescribed_harmonics_against_scipy_quad():
    # Two terms at one frequency (their cross term has zero difference frequency), a
    # third at another, a window of no whole number of periods.
    terms = [
        (2 * math.pi * 7.0, 1e-3, 0.3),
        (2 * math.pi * 7.0, 4e-4, -1.1),
        (2 * math.pi * 31.0, 2e-5, 2.0),
    ]
    m = gc.Model()
    m.add_inertia("shaft", 1.0)
    m.add_inertia("idler", 1.0)
    m.prescribe("shaft", speed=10.0, harmonics=terms)
    m.add_spring("s", "shaft", "idler", stiffness=1.0)
    sol = gc.simulate(m, t_end=0.5, dt=1e-3)

    def accel(t):
        return sum(-a * w**2 * math.cos(w * t + p) for w, a, p in terms)

    t0, t1 = 0.013, 0.389
    mean_square = quad(lambda t: accel(t) ** 2, t0, t1, limit=200, epsabs=0, epsrel=1e-13)[0]
    # quad converges to ~1e-13 here; the closed form is exact to rounding.
    assert sol.rms("shaft", window=(t0, t1)) == pytest.approx(
        math.sqrt(mean_square / (t1 - t0)), rel=1e-11
    )


def test_exact_rms_of_a_free_oscillator_matches_its_own_fine_samples():
    # The quadrature integrates the solver's own solution: against Simpson on 1e-5 s
    # samples of the same run (smooth signal, w dt = 3e-3: Simpson's error ~1e-12), the
    # difference is the dense output's own error, which shrinks with rtol.
    w, x0 = 2 * math.pi * 50.0, 1e-3
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_spring("s", "x", stiffness=w * w)
    m.set_initial("x", position=x0)
    for rtol, tol in ((1e-6, 5e-6), (1e-10, 1e-9)):
        sol = gc.simulate(m, t_end=1.0, dt=1e-5, rtol=rtol)
        a = sol.acceleration("x")
        sampled = math.sqrt(simpson(a * a, x=sol.t) / 1.0)
        assert sol.rms("x") == pytest.approx(sampled, rel=tol)
        # and against the closed form, to the solver's own amplitude error
        assert sol.rms("x") == pytest.approx(x0 * w * w / math.sqrt(2), rel=3e3 * rtol)


def _threshold_model(gain_factor: float):
    """Driving gear prescribed with a sinusoidal acceleration of gain_factor times the
    rattle threshold T_d R4 / (I4 R3); loose gear held by Coulomb drag."""
    i4, r3, r4, omega = 5e-4, 0.030, 0.045, 80.0
    td = 0.05 * math.tanh(omega * r3 / r4 / 0.5)  # the drag at the nominal loose speed
    a_threshold = td * r4 / (i4 * r3)
    w = 2 * math.pi * 25.0
    m = gc.Model()
    m.add_inertia("input", 0.0047)
    m.add_inertia("loose", i4)
    m.prescribe("input", speed=omega, harmonics=[(w, gain_factor * a_threshold / w**2, 0.0)])
    m.set_speed("loose", omega * r3 / r4)
    # Mesh damping ratio ~0.2 so the start-up bounces die out within ~20 ms.
    m.add_clearance(
        "mesh",
        "input",
        "loose",
        stiffness=2e8,
        damping=3000.0,
        backlash=r4 * 0.18 * gc.units.deg,
        arms=(r3, r4),
    )
    m.add_drag("drag", "loose", coulomb=0.05, coulomb_speed=0.5)
    return m, td, a_threshold


def test_rattle_threshold_is_zero_db():
    m, td, a_threshold = _threshold_model(1.0)
    sol = gc.simulate(m, t_end=0.4, dt=1e-4)
    r = metrics.rattle(
        sol,
        driving_gear="input",
        loose_gear="loose",
        reference="input",
        mesh="mesh",
        window=(0.0, 0.4),
    )  # 10 whole periods
    assert r.drag_torque == pytest.approx(td, rel=1e-12)
    assert r.threshold_acceleration == pytest.approx(a_threshold, rel=1e-12)
    assert r.beta_rms == pytest.approx(1 / math.sqrt(2), rel=1e-8)
    assert r.l_beta == pytest.approx(0.0, abs=1e-7)
    assert r.beta.shape == r.t.shape


def test_rattle_above_and_below_threshold():
    quiet = gc.simulate(_threshold_model(0.5)[0], t_end=0.4, dt=1e-4)
    loud = gc.simulate(_threshold_model(3.0)[0], t_end=0.4, dt=1e-4)
    kw = dict(
        driving_gear="input", loose_gear="loose", reference="input", mesh="mesh", window=(0.1, 0.4)
    )
    rq, rl = metrics.rattle(quiet, **kw), metrics.rattle(loud, **kw)
    assert rq.l_beta == pytest.approx(20 * math.log10(0.5), abs=1e-6)
    assert rq.impacts == 0 and rq.free_flight_fraction < 0.01
    assert rl.l_beta > 9.0 and rl.impacts > 10
    # Free flight from the events agrees with the sampled contact state (dt = 1e-4 s).
    sampled = float(np.mean(loud.contact("mesh")[loud.window((0.1, 0.4))] == 0))
    assert rl.free_flight_fraction == pytest.approx(sampled, abs=0.01)
    assert 0 < rl.free_flight_fraction < 1
    assert rl.rattle_index > rq.rattle_index
    assert rq.impact_energy_per_s == 0.0 and rq.impact_impulse_per_s == 0.0


def test_impact_energy_and_impulse_from_the_located_events():
    """Independent: the impacts in the events table (onsets faster than the impact speed,
    inside the window) times the closed-form effective mass; the driving gear is
    prescribed, so m_eff = I4 / R4² (kg on the line of action)."""
    m, _, _ = _threshold_model(3.0)
    loud = gc.simulate(m, t_end=0.4, dt=1e-4)
    window = (0.1, 0.4)
    r = metrics.rattle(
        loud,
        driving_gear="input",
        loose_gear="loose",
        reference="input",
        mesh="mesh",
        window=window,
    )
    m_eff = 5e-4 / 0.045**2
    assert m.contact_effective_mass("mesh") == pytest.approx(m_eff, rel=1e-15)
    ev = loud.events
    t = loud.t[loud.window(window)]
    hits = ev[
        (ev.element == "mesh")
        & (ev.kind == "impact")
        & (ev.approach_speed > metrics.DEFAULT_IMPACT_SPEED)
        & (ev.time >= t[0])
        & (ev.time <= t[-1])
    ]
    span = t[-1] - t[0]
    assert len(hits) == r.impacts > 10
    assert r.impact_energy_per_s == pytest.approx(
        0.5 * m_eff * float((hits.approach_speed**2).sum()) / span, rel=1e-12
    )
    assert r.impact_impulse_per_s == pytest.approx(
        m_eff * float(hits.approach_speed.sum()) / span, rel=1e-12
    )


def test_contact_effective_mass_of_two_free_gears():
    m = gc.presets.neutral_rattle()
    r3, r4 = gc.presets.R_INPUT, gc.presets.R_LOOSE
    expected = 1 / (r3**2 / m.inertia("input") + r4**2 / m.inertia("loose"))
    assert m.contact_effective_mass("mesh") == pytest.approx(expected, rel=1e-15)
    with pytest.raises(ValueError, match="unknown element 'nope'"):
        m.contact_effective_mass("nope")


def test_isolation_matches_base_excitation_transmissibility():
    # J on a spring-damper to a prescribed base: T = sqrt((1+(2zr)^2)/((1-r^2)^2+(2zr)^2)).
    j, f0, zeta, f = 0.0047, 10.0, 0.1, 17.0
    k = j * (2 * math.pi * f0) ** 2
    c = 2 * zeta * math.sqrt(k * j)
    w = 2 * math.pi * f
    m = gc.Model()
    m.add_inertia("base", 1.0)
    m.add_inertia("mass", j)
    m.prescribe("base", harmonics=[(w, 1e-3, 0.0)])
    m.add_spring("s", "base", "mass", stiffness=k, damping=c)
    sol = gc.simulate(m, t_end=4.0, dt=1e-3, rtol=1e-9)  # transient decays as e^(-2.5 t)
    r = f / f0
    t_exact = math.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2))
    iso = metrics.isolation(sol, "base", "mass", f, window=(3.0, 4.0))
    # Leftover transient e^(-2.5*3) ~ 5e-4 of the start: 1e-3 relative on T.
    assert iso == pytest.approx(100 * (1 - t_exact), abs=100 * t_exact * 1e-3)
    still = gc.Model()
    still.add_inertia("a", 1.0)
    still.add_inertia("b", 1.0)
    still.add_spring("s", "a", "b", stiffness=1.0)
    calm = gc.simulate(still, t_end=1.0, dt=1e-2)
    with pytest.warns(RuntimeWarning, match="no component"):
        assert math.isnan(metrics.isolation(calm, "a", "b", 5.0))


def test_harmonic_amplitude_without_leakage():
    t = np.linspace(0, 0.37, 2000)  # not a whole number of periods
    x = 2.5 * np.cos(2 * np.pi * 13 * t + 0.4) + 0.7 * np.sin(2 * np.pi * 31 * t) + 1.0
    assert metrics.harmonic_amplitude(t, x, 13.0) == pytest.approx(2.5, rel=2e-2)
    clean = 2.5 * np.cos(2 * np.pi * 13 * t + 0.4) + 1.0
    assert metrics.harmonic_amplitude(t, clean, 13.0) == pytest.approx(2.5, rel=1e-12)


def test_bad_input():
    m, _, _ = _threshold_model(1.0)
    sol = gc.simulate(m, t_end=0.05, dt=1e-3)
    kw = dict(driving_gear="input", loose_gear="loose", reference="input", mesh="mesh")
    with pytest.raises(ValueError, match="two DOFs"):
        metrics.rattle(sol, **{**kw, "loose_gear": "nope"})
    with pytest.raises(ValueError, match="clearance"):
        metrics.rattle(sol, **{**kw, "mesh": "drag"})
    with pytest.raises(ValueError, match="window"):
        metrics.rattle(sol, **kw, window=(0.0, 1.0))
    with pytest.raises(ValueError, match="window"):
        sol.rms("loose", window=(0.04, 0.01))
    with pytest.raises(ValueError, match="drag_torque"):
        metrics.rattle(sol, **kw, drag_torque=-1.0)
    with pytest.raises(ValueError, match="quantity"):
        sol.rms("loose", "jerk")
    with pytest.raises(ValueError, match="frequency"):
        metrics.harmonic_amplitude([0, 1, 2, 3], [0, 1, 0, 1], 0.0)


def test_sampled_rms_without_quadrature_warns():
    m = presets.rattle_benchmark("R2")
    sol = gc.simulate(m, t_end=0.05, dt=1e-4, exact_rms=False)
    with pytest.warns(RuntimeWarning, match="exact_rms=False"):
        value = sol.rms("loose")
    assert value == pytest.approx(np.sqrt(np.mean(sol.acceleration("loose") ** 2)), rel=1e-12)


def test_oversample_removes_aliases_and_keeps_rms_exact():
    # A 50 Hz and a 700 Hz component sampled at dt = 1 ms (Nyquist 500 Hz): plain samples
    # fold 700 Hz onto 300 Hz; oversample=8 low-passes before decimating.
    m = gc.Model()
    m.add_inertia("shaft", 1.0)
    m.add_inertia("idler", 1.0)
    w1, w2 = 2 * math.pi * 50, 2 * math.pi * 700
    m.prescribe("shaft", harmonics=[(w1, 1.0 / w1**2, 0.0), (w2, 1.0 / w2**2, 0.0)])
    m.add_spring("s", "shaft", "idler", stiffness=1.0)
    plain = gc.simulate(m, t_end=1.0, dt=1e-3)
    over = gc.simulate(m, t_end=1.0, dt=1e-3, oversample=8)
    assert over.oversample == 8 and over.t.shape == plain.t.shape
    np.testing.assert_allclose(over.t, plain.t, rtol=0, atol=1e-12)

    def amplitude(sol, f):
        x = sol.acceleration("shaft")[100:-100]  # away from the filter's edges
        return metrics.harmonic_amplitude(sol.t[100:-100], x, f)

    # One-frequency fits leak ~3e-3 of the other component (the window is not whole
    # periods of both), and the FIR passband ripples by ~1e-3: 1 % tolerances.
    assert amplitude(plain, 300.0) == pytest.approx(1.0, rel=1e-2)  # the alias
    assert amplitude(over, 300.0) < 1e-2
    assert amplitude(over, 50.0) == pytest.approx(1.0, rel=1e-2)
    # The exact RMS sees both components, whatever the output grid.
    assert over.rms("shaft") == pytest.approx(1.0, rel=1e-6)
    assert plain.rms("shaft") == pytest.approx(1.0, rel=1e-6)
    with pytest.raises(ValueError, match="oversample"):
        gc.simulate(m, t_end=1.0, dt=1e-3, oversample=0)


def test_oversampled_signals_keep_their_ends():
    # A shaft spinning at 100 rad/s with a 5 Hz wobble: its decimated angle, speed and
    # acceleration equal the plain samples up to the ends (the FIR's padding follows
    # the signal's end lines). Tolerances: the 5 Hz wobble passes the low-pass with
    # ~1e-3 ripple of its amplitude (1e-3 rad, 3e-2 rad/s, 1 rad/s^2).
    m = gc.Model()
    m.add_inertia("shaft", 1.0)
    w = 2 * math.pi * 5
    m.prescribe("shaft", speed=100.0, harmonics=[(w, 1e-3, 0.0)])
    m.add_inertia("idler", 1.0)
    m.add_spring("s", "shaft", "idler", stiffness=1.0)
    plain = gc.simulate(m, t_end=0.2, dt=1e-3)
    over = gc.simulate(m, t_end=0.2, dt=1e-3, oversample=8)
    np.testing.assert_allclose(over.position("shaft"), plain.position("shaft"), rtol=0, atol=2e-6)
    np.testing.assert_allclose(over.velocity("shaft"), plain.velocity("shaft"), rtol=0, atol=1e-4)
    np.testing.assert_allclose(
        over.acceleration("shaft"), plain.acceleration("shaft"), rtol=0, atol=3e-3
    )
    assert np.all(np.diff(over.position("shaft")) > 0)  # the angle never runs back


def test_band_level_of_a_prescribed_tone():
    """A prescribed gear oscillating at 1 kHz, 1e-7 rad: tangential acceleration amplitude
    r w² A, its level in a band holding 1 kHz is 20 log10(r w² A / sqrt 2 / 1e-6) dB; a
    band without it reads -inf or far below."""
    w, amp, r = 2 * math.pi * 1000.0, 1e-7, 0.045
    m = gc.Model()
    m.add_inertia("gear", 1e-3)
    m.prescribe("gear", speed=10.0, harmonics=[(w, amp, 0.0)])
    m.add_inertia("free", 1.0)
    sol = gc.simulate(m, t_end=0.1, dt=1e-4)
    whole = (0.0, 0.0999)  # 1000 samples: 100 whole periods, the tone on a bin centre
    level = metrics.band_level(sol, "gear", band=(500.0, 4000.0), window=whole, radius=r)
    expected = 20 * math.log10(r * w**2 * amp / math.sqrt(2) / 1e-6)
    assert level == pytest.approx(expected, abs=1e-6)
    below = metrics.band_level(sol, "gear", band=(1500.0, 4000.0), window=whole, radius=r)
    assert below < expected - 100
    with pytest.raises(ValueError, match="radius"):
        metrics.band_level(sol, "gear", band=(500.0, 4000.0), radius=0.0)
    with pytest.raises(ValueError, match="fs/2"):
        metrics.band_level(sol, "gear", band=(500.0, 6000.0))
