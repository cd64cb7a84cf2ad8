"""gearcore.dynamics.periodic: shooting orbits and Floquet multipliers against the linear SDOF's
closed forms; the monodromy through impacts against Liouville's formula; the backlash
oscillator's branch through both folds, unstable between them; bad input."""

import math

import numpy as np
import pytest
from test_frequency_response import OMEGA, backlash_oscillator, linear_sdof

import gearcore as gc
from gearcore import gears
from gearcore.dynamics import periodic

M, K, ZETA = 2.0, 800.0, 0.05
WN = math.sqrt(K / M)
C = 2 * ZETA * math.sqrt(K * M)


def analytic_state(omega, force=1.0):
    """(x, v) at t = 0 of the periodic solution Re(X exp(i omega t))."""
    X = force / (K - M * omega**2 + 1j * C * omega)
    return np.array([X.real, (1j * omega * X).real]), abs(X)


@pytest.mark.parametrize("omega", [12.0, 19.0, 27.0])
def test_shooting_finds_the_analytic_periodic_solution(omega):
    T = 2 * np.pi / omega
    orbit = periodic.periodic_orbit(linear_sdof(omega), period=T, guess=[0.0, 0.0])
    exact, amp = analytic_state(omega)
    assert orbit.converged and orbit.iterations <= 4
    # Newton converged to 1e-8 of the range at rtol 1e-10: the state within 1e-7 of
    # the amplitude (position) and of amplitude x omega (velocity).
    np.testing.assert_allclose(orbit.state, exact, atol=1e-7 * amp * max(1.0, omega))
    # Floquet multipliers of the free oscillator: exp(lambda T), lambda = -zeta wn ± i wd.
    lam = -ZETA * WN + 1j * WN * math.sqrt(1 - ZETA**2)
    mu_exact = np.exp(np.array([lam, lam.conjugate()]) * T)
    got = sorted(orbit.multipliers, key=lambda z: z.imag)
    # Central differences with step 1e-4 of the range on rtol 1e-10 runs: the global
    # error (~10 rtol) over the step, 1e-5.
    np.testing.assert_allclose(got, sorted(mu_exact, key=lambda z: z.imag), atol=3e-5)
    assert orbit.stable
    np.testing.assert_allclose(orbit.exponents().real, -ZETA * WN, rtol=1e-3)


def test_two_period_orbit_multipliers_are_squared():
    omega = 15.0
    T = 2 * np.pi / omega
    one = periodic.periodic_orbit(linear_sdof(omega), period=T)
    two = periodic.periodic_orbit(linear_sdof(omega), period=T, periods=2, guess=one.state)
    np.testing.assert_allclose(two.state, one.state, atol=1e-8)
    # Over two periods the multipliers square: exp(2 lambda T), to the same 3e-5.
    lam = -ZETA * WN + 1j * WN * math.sqrt(1 - ZETA**2)
    exact = np.exp(np.array([lam, lam.conjugate()]) * 2 * T)
    np.testing.assert_allclose(np.sort_complex(two.multipliers), np.sort_complex(exact), atol=3e-5)


def test_monodromy_through_impacts_obeys_liouville():
    # On the impacting orbit at 0.85 (upper branch) the flow switches at every contact
    # change; the force is continuous there, so the saltation matrices have determinant
    # 1 and det M = exp(trace of the vector field's Jacobian x T) = exp(-2 zeta T) exactly.
    W = 0.85
    T = 2 * np.pi / W
    r = gc.frequency_response(
        backlash_oscillator(), parameter=OMEGA, values=[0.92, 0.88, 0.85], direction="up"
    )
    assert r.table["regime"].iloc[-1] == "single_sided"
    orbit = periodic.periodic_orbit(backlash_oscillator(W), period=T, guess=r.states[-1])
    assert orbit.converged and orbit.stable
    np.testing.assert_allclose(np.linalg.det(orbit.monodromy), math.exp(-0.1 * T), rtol=1e-4)
    # The shooting orbit is the settled sweep's: the same h1 within the sweep's settling.
    np.testing.assert_allclose(orbit.state, r.states[-1], atol=1e-5)
    # Finite differences are step-independent through the events (no event skipped).
    coarse = periodic.periodic_orbit(
        backlash_oscillator(W), period=T, guess=orbit.state, fd_step=1e-3
    )
    np.testing.assert_allclose(coarse.monodromy, orbit.monodromy, atol=1e-4)


@pytest.fixture(scope="module")
def branch():
    # Start on the no-impact orbit at 0.80 (contact throughout: linear, from the closed
    # form) and continue up: to the grazing point, back through the unstable impacting
    # orbits, around the lower fold, and up the stable resonant branch to 0.95.
    W = 0.80
    X = 0.02 / (1 - W**2 + 0.1j * W)
    return periodic.continuation(
        backlash_oscillator(),
        parameter=OMEGA,
        start=W,
        stop=0.95,
        bounds=(0.78, 0.95),
        guess=[1.1 + X.real, (1j * W * X).real],
        tol=1e-8,
    )


def test_the_branch_connects_the_stable_branches_through_an_unstable_one(branch):
    t = branch.table
    assert branch.status == "reached"
    assert t["stable"].iloc[0] and t["stable"].iloc[-1]
    unstable = t[~t["stable"]]
    assert len(unstable) >= 5
    # An unstable orbit has a real multiplier outside the unit circle (a saddle).
    for i in unstable.index:
        mu = branch.multipliers[i][0]
        assert abs(mu) > 1 and abs(mu.imag) < 1e-9
    # Two folds: the lower one inside the down sweep's jump (0.7975, 0.80), the upper
    # one inside the up sweep's jump (0.90, 0.91).
    b = branch.bifurcations
    assert list(b["kind"]) == ["fold", "fold"]
    folds = sorted((0.5 * (r.from_value + r.to_value)) for r in b.itertuples())
    assert 0.7975 < folds[0] < 0.80 and 0.90 < folds[1] < 0.91
    # The unstable orbits lie between the stable branches in amplitude.
    grid = t[(t[OMEGA] > 0.84) & (t[OMEGA] < 0.86)]
    assert set(grid["stable"]) == {True, False}
    low, high = grid[grid["regime"] == "no_impact"]["h1"], grid[grid["regime"] != "no_impact"]
    assert low.max() < high[~high["stable"]]["h1"].min()
    assert high[~high["stable"]]["h1"].max() < high[high["stable"]]["h1"].min()


def test_branch_orbits_are_orbits_and_the_unstable_one_departs(branch):
    t = branch.table
    i = int(t.index[~t["stable"]][len(t.index[~t["stable"]]) // 2])
    W = t[OMEGA].iloc[i]
    T = 2 * np.pi / W
    m = backlash_oscillator(W)
    x0 = branch.states[i]
    once = gc.simulate(m, T, T, initial_state=x0, rtol=1e-10).final_state()
    np.testing.assert_allclose(once, x0, atol=1e-6)
    # Thirty cycles later a 1e-6 perturbation along the unstable direction has grown by
    # |mu|^30 (> 1e3 here): the orbit is a saddle, which a stepped sweep never settles on.
    mu = branch.multipliers[i][0]
    later = gc.simulate(m, 30 * T, T, initial_state=x0 * (1 + 1e-6), rtol=1e-10)
    assert abs(mu) ** 30 > 1e3
    assert np.max(np.abs(later.final_state() - x0)) > 1e-3


def test_branch_matches_the_closed_form_and_the_stepped_sweep(branch):
    t = branch.table
    # The first orbit is the no-impact one: linear, amplitude F_a/|1 - W^2 + 2 i zeta W|.
    W = t[OMEGA].iloc[0]
    assert W == 0.80 and t["regime"].iloc[0] == "no_impact"
    assert t["h1"].iloc[0] == pytest.approx(0.02 / abs(1 - W**2 + 0.1j * W), rel=1e-6)
    # A stable resonant orbit equals the stepped sweep's at the same frequency, reached
    # from rest above the jump and stepped down (settled to 1e-6 of the range).
    upper = t[t["stable"] & (t["regime"] == "single_sided") & (t[OMEGA] < 0.87)]
    i = upper.index[np.argmin(np.abs(upper[OMEGA] - 0.85))]
    Wi = float(t[OMEGA].loc[i])
    r = gc.frequency_response(backlash_oscillator(), parameter=OMEGA, values=[0.92, 0.88, Wi])
    assert r.table["regime"].iloc[-1] == "single_sided"
    assert r.table["h1"].iloc[-1] == pytest.approx(t["h1"].loc[i], rel=1e-5)


def test_lyapunov_exponent_of_the_linear_oscillator_and_a_stable_orbit():
    # Linear: every separation decays with the real part of the eigenvalues, -zeta wn
    # (the rotating perturbation's norm oscillates within a cycle; 100 cycles average
    # it to within 1 %).
    omega = 15.0
    lam = periodic.lyapunov_exponent(linear_sdof(omega), period=2 * np.pi / omega, cycles=100)
    assert lam == pytest.approx(-ZETA * WN, rel=1e-2)
    # The impacting orbit at 0.85: log|mu_max|/T of its Floquet multipliers.
    W = 0.85
    T = 2 * np.pi / W
    r = gc.frequency_response(backlash_oscillator(), parameter=OMEGA, values=[0.92, 0.88, W])
    orbit = periodic.periodic_orbit(backlash_oscillator(W), period=T, guess=r.states[-1])
    lam = periodic.lyapunov_exponent(
        backlash_oscillator(W), period=T, state=orbit.state, cycles=300
    )
    assert lam < 0
    # A complex pair: |mu| = exp(-zeta T) (Liouville), lambda = -zeta; the norm of the
    # rotating separation biases a finite average by O(1/cycles): 3 % at 300 cycles.
    assert lam == pytest.approx(math.log(abs(orbit.multipliers[0])) / T, rel=3e-2)


def test_a_period_the_forcing_does_not_have_is_refused():
    # Issue #21: forced at 0.8 s, a shooting period of 1.2345 s was accepted and the
    # "orbit" reported stable. Two forcing cycles (a period-doubled orbit's T) are fine.
    w = 2 * math.pi / 0.8
    with pytest.raises(ValueError, match=r"period=1.2345 s is not a whole number of cycles"):
        periodic.periodic_orbit(linear_sdof(w), period=1.2345)
    orbit = periodic.periodic_orbit(linear_sdof(w), period=1.6)
    assert orbit.converged


def test_forcing_frequencies_of_loads_orders_and_meshes():
    m = gc.Model()
    m.add_inertia("crank", 0.1)
    m.add_inertia("pinion", 1e-3)
    m.add_inertia("gear", 4e-3)
    m.set_speed("crank", 80.0)
    m.set_speed("pinion", 80.0)
    m.set_speed("gear", 40.0)
    m.add_spring("shaft", "crank", "pinion", stiffness=1e4)
    m.add_load("ripple", "crank", mean=0.0, harmonics=[(7.0, 1.0, 0.0)])
    m.add_angle_load("engine", "crank", reference="crank", orders=[(1.5, 10.0, 0.0)])
    p = 2 * math.pi / 20
    m.add_gear_mesh(
        "mesh",
        "pinion",
        "gear",
        base_radii=(0.03, 0.06),
        teeth=(20, 40),
        stiffness=gears.PairStiffness(p, [0.0, p], [[2e8, 0.0, 0.0, 0.0]]),
        pinion_errors=[1e-6] + [0.0] * 19,
    )
    # The ripple (7 rad/s), order 1.5 of the crank (120), the tooth frequency 20 x 80 and
    # the pinion's rotation (80: its teeth carry errors).
    assert sorted(m._core.forcing_frequencies()) == pytest.approx([7.0, 80.0, 120.0, 1600.0])


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: periodic.periodic_orbit("m", period=1.0), "model"),
        (lambda: periodic.periodic_orbit(linear_sdof(), period=0.0), "period"),
        (lambda: periodic.periodic_orbit(linear_sdof(), period=1.0, guess=[1.0]), "guess"),
        (lambda: periodic.periodic_orbit(linear_sdof(), period=1.0, periods=0), "periods"),
        (lambda: periodic.periodic_orbit(linear_sdof(), period=1.0, t_end=2), "unknown arguments"),
        (lambda: periodic.lyapunov_exponent(linear_sdof(), period=1.0, cycles=0), "cycles"),
        (lambda: periodic.lyapunov_exponent(linear_sdof(), period=1.0, separation=0), "separation"),
        (
            lambda: periodic.continuation(linear_sdof(), parameter=OMEGA, start=15.0, stop=15.0),
            "different",
        ),
        (
            lambda: periodic.continuation(linear_sdof(), parameter="nope.x", start=15.0, stop=16.0),
            "unknown parameter",
        ),
        (
            lambda: periodic.continuation(
                linear_sdof(), parameter=OMEGA, start=15.0, stop=16.0, bounds=(16.0, 17.0)
            ),
            "bounds",
        ),
        (
            lambda: periodic.continuation(
                linear_sdof(), parameter=OMEGA, start=15.0, stop=16.0, max_iter=2
            ),
            "unknown arguments",
        ),
    ],
)
def test_bad_input_raises_a_clear_error(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_no_orbit_is_reported_not_returned():
    # A far guess with one Newton iteration: not converged, and continuation refuses it.
    far = periodic.periodic_orbit(
        backlash_oscillator(0.85), period=2 * np.pi / 0.85, guess=[-5.0, 3.0], max_iter=1
    )
    assert not far.converged and far.residual > 1e-9
    with pytest.raises(ValueError, match="no periodic orbit"):
        periodic.continuation(
            backlash_oscillator(),
            parameter=OMEGA,
            start=0.85,
            stop=0.9,
            guess=[-50.0, 30.0],
            tol=1e-14,
        )


def test_a_singular_newton_system_takes_the_least_squares_step():
    # A forced free mass, m x'' = F cos(w t): over T = 2 pi / w the monodromy is
    # [[1, T], [0, 1]], so M - I is singular (both multipliers exactly 1). The orbits are
    # v(0) = 0 with any x(0) (x = x0 + F/(m w^2) (1 - cos w t)). From a drifting guess
    # (v = 0.3 m/s) the least-squares Newton step removes the drift (the position stays
    # free: any x0 is an orbit).
    m = gc.Model()
    m.add_mass("x", 2.0)
    m.add_spring("none", "x", stiffness=0.0, damping=0.0)
    m.add_load("push", "x", harmonics=[(4.0, 1.0, 0.0)])
    orbit = periodic.periodic_orbit(m, period=2 * math.pi / 4.0, guess=[0.1, 0.3])
    assert orbit.converged and orbit.iterations <= 4
    assert abs(orbit.state[1]) < 1e-8  # no drift: m/s
    m.set_initial("x", position=float(orbit.state[0]), velocity=float(orbit.state[1]))
    sol = gc.simulate(m, t_end=2 * math.pi / 4.0, dt=math.pi / 200, rtol=1e-10)
    assert sol.position("x")[-1] == pytest.approx(orbit.state[0], abs=1e-8)  # periodic
    # The monodromy to finite-difference accuracy; its double multiplier 1 is a Jordan
    # block, whose eigenvalues move by sqrt(T * noise) ~ 5e-3 under 1e-5 noise.
    np.testing.assert_allclose(orbit.monodromy, [[1.0, 2 * math.pi / 4.0], [0.0, 1.0]], atol=1e-4)
    assert np.all(np.abs(orbit.multipliers - 1.0) < 2e-2)
