"""Backlash contact: laws, energy, located events, no pulling, the rattle benchmark cases."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import gearcore as gc

MASS, K = 1.0, 1e6  # kg, N/m: contact frequency 1000 rad/s


def wall_model(law="elastobacklash", damping=0.0, backlash=2e-3, v0=0.5, k=K):
    """A mass flying between two walls (a clearance to ground), starting centred."""
    m = gc.Model()
    m.add_mass("x", MASS)
    m.add_clearance("gap", "x", stiffness=k, backlash=backlash, damping=damping, law=law)
    m.set_initial("x", velocity=v0)
    return m


def energy(sol, k, half):
    x, v = sol.position("x"), sol.velocity("x")
    pen = np.maximum(np.abs(x) - half, 0.0)
    return 0.5 * MASS * v**2 + 0.5 * k * pen**2


@pytest.mark.parametrize("law", ["elastobacklash", "kelvin_voigt"])
def test_undamped_clearance_conserves_energy_over_hundreds_of_impacts(law):
    sol = gc.simulate(wall_model(law), t_end=2.0, dt=1e-5, rtol=1e-10)
    impacts = (sol.events.kind == "impact").sum()
    assert impacts > 200
    e = energy(sol, K, 1e-3)
    # Each impact re-initializes CVODE at a located root; what drifts is BDF's numerical
    # dissipation, ~2e-8 of the energy per contact at rtol 1e-10 (~250 contacts here).
    # A law that dissipated physically would lose percent per impact.
    assert np.ptp(e) < 2e-5 * e[0]


def test_contact_times_are_located():
    """Free flight h/v0, contact pi/w (half an undamped period), flight b/v0, ..."""
    v0, b = 0.5, 2e-3
    sol = gc.simulate(wall_model(v0=v0, backlash=b), t_end=0.1, dt=1e-5, rtol=1e-10)
    ev = sol.events
    w = math.sqrt(K / MASS)
    period = math.pi / w + b / v0  # contact + crossing, per flank
    expected = []
    t = b / 2 / v0
    while t < 0.1:
        expected += [t, t + math.pi / w]
        t += period
    expected = np.array(expected[: len(ev)])
    assert len(ev) == len(expected) >= 20
    # Located far inside the 1e-5 s output step: 1e-8 s allows the integration error of
    # the trajectory accumulated over ~14 contacts at rtol 1e-10 (seen: 3e-9 s).
    np.testing.assert_allclose(ev.time.to_numpy(), expected, rtol=0, atol=1e-8)
    assert list(ev.kind[:4]) == ["impact", "separation", "impact", "separation"]
    assert list(ev.flank[:4]) == [1, 1, -1, -1]
    np.testing.assert_allclose(ev.approach_speed.to_numpy(), v0, rtol=1e-6)


def test_short_contacts_against_a_stiff_wall_are_never_missed():
    """1e10 N/m: contacts last pi/1e5 s = 31 us; the default max_step keeps ~4 steps in each."""
    k, v0, b = 1e10, 5.0, 1e-3
    sol = gc.simulate(wall_model(k=k, v0=v0, backlash=b), t_end=0.01, dt=1e-4, rtol=1e-8)
    w = math.sqrt(k / MASS)
    cycle = math.pi / w + b / v0
    expected_impacts = int((0.01 - b / 2 / v0) // cycle) + 1
    assert (sol.events.kind == "impact").sum() == expected_impacts
    # Elastic: the speed after every impact is still v0, up to BDF's numerical
    # dissipation (~5e-7 per impact at rtol 1e-8, ~50 impacts).
    assert abs(abs(sol.velocity("x")[-1]) - v0) < 1e-4 * v0


def kelvin_voigt_restitution(k, c, m):
    """Clamped Kelvin-Voigt, closed form: contact ends when k p + c p' = 0, not at p = 0."""
    s = c / (2 * m)
    wd = math.sqrt(k / m - s * s)
    ts = (math.pi - math.atan2(c * wd, k - c * s)) / wd
    # p = (v0/wd) e^(-s t) sin(wd t); restitution = |p'(ts)| / v0
    return abs(math.exp(-s * ts) * (wd * math.cos(wd * ts) - s * math.sin(wd * ts)) / wd)


def elastobacklash_restitution(k, c, m):
    """ElastoBacklash, piecewise closed form: f = 2kp while c p' >= k p, then k p + c p'
    until it reaches zero (contact then coasts out with constant speed)."""
    w2 = math.sqrt(2 * k / m)
    t1 = math.atan2(c * w2, k) / w2  # c v0 cos(w2 t) = k (v0/w2) sin(w2 t), v0 = 1
    p1, v1 = math.sin(w2 * t1) / w2, math.cos(w2 * t1)
    s = c / (2 * m)
    wd = math.sqrt(k / m - s * s)
    a_, b_ = p1, (v1 + s * p1) / wd

    def state(t):
        e = math.exp(-s * t)
        p = e * (a_ * math.cos(wd * t) + b_ * math.sin(wd * t))
        v = e * ((b_ * wd - s * a_) * math.cos(wd * t) - (a_ * wd + s * b_) * math.sin(wd * t))
        return p, v

    force = lambda t: k * state(t)[0] + c * state(t)[1]
    # The force falls to zero after the maximum compression, within half a period.
    grid = np.linspace(0, math.pi / wd, 2001)
    vals = np.array([force(t) for t in grid])
    j = np.argmax(vals <= 0)
    t_end = brentq(force, grid[j - 1], grid[j], xtol=1e-15)
    return abs(state(t_end)[1])


@pytest.mark.parametrize(
    "law, reference",
    [
        ("kelvin_voigt", kelvin_voigt_restitution),
        ("elastobacklash", elastobacklash_restitution),
    ],
)
@pytest.mark.parametrize("zeta", [0.02, 0.1, 0.3])
def test_energy_loss_of_a_single_impact_matches_the_law(law, reference, zeta):
    c = 2 * zeta * math.sqrt(K * MASS)
    v0 = 0.5
    # Wide gap: one impact on the positive flank, then free flight back.
    # Reaches the wall at 0.02 s, back at the centre by 0.045 s.
    sol = gc.simulate(
        wall_model(law, damping=c, backlash=0.02, v0=v0), t_end=0.03, dt=1e-5, rtol=1e-11
    )
    assert (sol.events.kind == "impact").sum() == 1
    e_out = abs(sol.velocity("x")[-1]) / v0
    assert e_out == pytest.approx(reference(K, c, MASS), rel=1e-6)
    assert e_out < 1.0


@pytest.mark.parametrize("case", ["R1", "R2"])
def test_the_mesh_force_never_pulls(case):
    sol = gc.simulate(gc.presets.rattle_benchmark(case), t_end=0.3, dt=1e-5)
    f, mode = sol.force("mesh"), sol.contact("mesh")
    assert np.all(f[mode > 0] >= 0) and np.all(f[mode < 0] <= 0)
    assert np.all(f[mode == 0] == 0)
    assert set(np.unique(mode)) <= {-1, 0, 1}


def test_elastobacklash_is_continuous_at_onset_and_kelvin_voigt_jumps():
    for law, jump in [("elastobacklash", False), ("kelvin_voigt", True)]:
        c = 2 * 0.1 * math.sqrt(K * MASS)
        sol = gc.simulate(
            wall_model(law, damping=c, backlash=0.02, v0=0.5), t_end=0.0205, dt=1e-7, rtol=1e-11
        )
        f = sol.force("gap")
        onset = np.argmax(sol.contact("gap") != 0)
        first = abs(f[onset])
        # One sample (1e-7 s) after onset: KV already carries ~c v0 = 100 N, EB ~2 k v0 dt.
        assert (first > 0.5 * c * 0.5) == jump


def test_r1_error_falls_as_rtol_tightens_and_r2_statistics_converge():
    m = gc.presets.rattle_benchmark("R1")
    ref = gc.simulate(m, t_end=1.0, dt=1e-4, rtol=1e-12).velocity("loose")
    errors = [
        np.max(np.abs(gc.simulate(m, t_end=1.0, dt=1e-4, rtol=r).velocity("loose") - ref))
        for r in (1e-7, 1e-8, 1e-9, 1e-10)
    ]
    assert all(a > b for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 1e-3  # rad/s on a 56 rad/s gear after ~90 start-up impacts

    m2 = gc.presets.rattle_benchmark("R2")
    stats = []
    for r in (1e-8, 1e-10):
        sol = gc.simulate(m2, t_end=1.0, dt=1e-4, rtol=r)
        imp = sol.events
        n = ((imp.kind == "impact") & (imp.time >= 0.2)).sum()
        stats.append((sol.rms("loose", window=(0.2, 1.0)), n / 0.8))
    # Chaotic: trajectories differ, statistics agree to their sampling noise. Over 3.8 s
    # the impact rate of runs at rtol 1e-7..1e-10 spreads over 158-174 /s and the exact
    # RMS over 1658-1772 rad/s² (±4 %); a 0.8 s window is noisier: 15 %.
    assert stats[0][0] == pytest.approx(stats[1][0], rel=0.15)
    assert stats[0][1] == pytest.approx(stats[1][1], rel=0.15)
    assert stats[1][1] > 100  # rattling: impacts all the time


def backlash_oscillator(omega, x0):
    """x'' + 2 zeta x' + f(x) = Fm + Fa cos(omega t), f the unit dead zone of half-width 1
    (Kahraman & Singh, J. Sound Vib. 142(1), 1990, their nondimensional gear pair)."""
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_clearance("gap", "x", stiffness=1.0, backlash=2.0)
    m.add_spring("damping", "x", stiffness=0.0, damping=2 * 0.05)
    m.add_load("F", "x", mean=0.1, harmonics=[(omega, 0.02, 0.0)])
    m.set_initial("x", position=x0)
    return m


def test_backlash_oscillator_has_two_coexisting_steady_states():
    omega = 0.87  # between the jump frequencies of the softening branch
    period = 2 * math.pi / omega
    results = []
    for x0 in (1.1, 1.35):
        sol = gc.simulate(
            backlash_oscillator(omega, x0), t_end=400 * period, dt=period / 50, rtol=1e-9
        )
        last = slice(-50 * 20, None)  # the last 20 periods
        t, x = sol.t[last], sol.position("x")[last]
        # First-harmonic amplitude by least squares (a sampled peak-to-peak is biased).
        basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
        coef = np.linalg.lstsq(basis, x, rcond=None)[0]
        results.append((math.hypot(coef[1], coef[2]), int((sol.contact("gap")[last] == 0).sum())))
    (a_linear, free_linear), (a_impact, free_impact) = results
    # The no-impact orbit is the linear response about x = 1.1 (k = 1 in contact).
    linear = 0.02 / math.hypot(1 - omega**2, 2 * 0.05 * omega)
    assert a_linear == pytest.approx(linear, rel=1e-4)
    assert free_linear == 0
    # The other orbit loses contact every cycle, with more than twice the amplitude.
    assert free_impact > 0
    assert a_impact > 2 * a_linear
    assert free_linear == 0 < free_impact


def test_clearance_validation():
    m = gc.Model()
    m.add_mass("x", 1.0)
    with pytest.raises(ValueError, match="clearance 'g': stiffness must be a positive"):
        m.add_clearance("g", "x", stiffness=0.0, backlash=1e-3)
    with pytest.raises(ValueError, match="clearance 'g': backlash must be a non-negative"):
        m.add_clearance("g", "x", stiffness=1.0, backlash=-1e-3)
    with pytest.raises(ValueError, match="law must be 'elastobacklash' or 'kelvin_voigt'"):
        m.add_clearance("g", "x", stiffness=1.0, backlash=1e-3, law="hertz")


def test_chattering_guard_raises_integration_error():
    """A ball bouncing on a damped floor under gravity: impacts accumulate (Zeno)."""
    m = gc.Model()
    m.add_mass("ball", 1.0)
    m.add_clearance("floor", "ball", stiffness=1e7, backlash=0.0, damping=2e3, law="kelvin_voigt")
    m.add_load("gravity", "ball", mean=-9.81)
    m.set_initial("ball", position=1e-3)
    # A guard this strict (3 events per 10 ms) turns the bouncing into a clear error.
    with pytest.raises(gc.IntegrationError, match="CHATTERING") as info:
        gc.simulate(m, t_end=1.0, dt=1e-4, max_window_events=3, event_window=1e-2)
    assert info.value.flag == "CHATTERING"
    assert len(info.value.solution.t) >= 1


def test_r1_matches_solve_ivp_over_the_whole_second():
    """R1 written out independently for scipy (gearcore.testing), DOP853 at
    rtol 1e-10, the same max_step."""
    from scipy.integrate import solve_ivp

    from gearcore.testing import r1_rhs

    rhs, w4n = r1_rhs()
    w = gc.presets.RATTLE_SPEED
    model = gc.presets.rattle_benchmark("R1")
    sol = gc.simulate(model, t_end=1.0, dt=1e-4, rtol=1e-11)
    max_step = gc._core.default_max_step(model._core)
    ref = solve_ivp(
        rhs,
        (0, 1),
        [0, 0, 0, 0],
        method="DOP853",
        rtol=1e-10,
        atol=1e-13,
        max_step=max_step,
        t_eval=sol.t,
    )
    assert ref.success
    err = np.max(np.abs(ref.y[3] + w4n - sol.velocity("loose")))
    # ~90 start-up impacts amplify differences; 1e-4 rad/s of 56 rad/s (2e-6) is the
    # agreement of two independent integrators at these tolerances (seen: 2e-6 rad/s).
    assert err < 1e-4
    assert np.max(np.abs(ref.y[2] + w - sol.velocity("input"))) < 1e-4


def test_adaptive_step_cap_skips_no_contact_and_saves_steps():
    # Undamped mass between walls 0.2 m apart at 0.5 m/s: long free flights (0.4 s)
    # between contacts of pi/1000 s. The default cap (T/8 of the contact mode) may grow
    # in free flight, never across a possible contact: every impact is found, at the
    # closed-form times, with fewer steps than the fixed cap takes.
    m = wall_model(backlash=0.2, v0=0.5)
    cap = gc._core.default_max_step(m._core)
    fixed = gc.simulate(m, t_end=2.0, dt=1e-3, rtol=1e-10, max_step=cap)
    adaptive = gc.simulate(m, t_end=2.0, dt=1e-3, rtol=1e-10)
    contact = math.pi / math.sqrt(K / MASS)  # half period of the contact oscillation
    flight = 0.2 / 0.5
    expected = [0.1 / 0.5 + i * (flight + contact) for i in range(5)]
    for sol in (fixed, adaptive):
        onsets = sol.events[sol.events.kind == "impact"].time.to_numpy()
        np.testing.assert_allclose(onsets, expected, rtol=0, atol=1e-7)
    assert adaptive.stats["steps"] < 0.5 * fixed.stats["steps"]
