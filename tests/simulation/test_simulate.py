"""simulate() against closed-form solutions, and its argument checks and failure paths."""

import math

import numpy as np
import pytest

import gearcore as gc


def sdof(mass=2.0, k=8e4, c=40.0):
    m = gc.Model()
    m.add_mass("x", mass)
    m.add_spring("s", "x", stiffness=k, damping=c)
    return m


def test_damped_sdof_harmonic_load_full_closed_form():
    """x'' + 2 z wn x' + wn^2 x = (F/m) cos(w t), x(0) = x'(0) = 0: steady state plus the
    homogeneous part fitted to the initial conditions (any textbook, e.g. Rao,
    Mechanical Vibrations, 6th ed., eq. 3.35)."""
    mass, k, c, f0, w = 2.0, 8e4, 40.0, 10.0, 150.0
    m = sdof(mass, k, c)
    m.add_load("f", "x", harmonics=[(w, f0, 0.0)])
    sol = gc.simulate(m, t_end=0.5, dt=1e-4, rtol=1e-10)
    wn = math.sqrt(k / mass)
    z = c / (2 * math.sqrt(k * mass))
    wd = wn * math.sqrt(1 - z * z)
    amp = f0 / math.hypot(k - mass * w * w, c * w)
    lag = math.atan2(c * w, k - mass * w * w)
    t = sol.t
    xp = amp * np.cos(w * t - lag)
    # Homogeneous part cancels the particular one's initial position and velocity.
    a_ = -amp * math.cos(lag)
    b_ = (-amp * w * math.sin(lag) + z * wn * a_) / wd
    xh = np.exp(-z * wn * t) * (a_ * np.cos(wd * t) + b_ * np.sin(wd * t))
    exact = xp + xh
    # rtol 1e-10: the global error stays within ~1e-7 of the amplitude over 0.5 s.
    assert np.max(np.abs(sol.position("x") - exact)) < 1e-6 * amp
    # Accelerations come from the model at the output points: check the equation itself.
    acc = sol.acceleration("x")
    resid = mass * acc + c * sol.velocity("x") + k * sol.position("x") - f0 * np.cos(w * t)
    assert np.max(np.abs(resid)) < 1e-9 * f0


def test_free_vibration_of_two_inertias_conserves_energy_and_momentum():
    j1, j2, k = 0.0707, 0.0047, 11.459
    m = gc.Model()
    m.add_inertia("a", j1)
    m.add_inertia("b", j2)
    m.add_spring("k", "a", "b", stiffness=k)
    m.set_initial("a", position=0.01, velocity=1.0)
    sol = gc.simulate(m, t_end=2.0, dt=1e-3, rtol=1e-10)
    wa, wb = sol.velocity("a"), sol.velocity("b")
    d = sol.position("a") - sol.position("b")
    energy = 0.5 * j1 * wa**2 + 0.5 * j2 * wb**2 + 0.5 * k * d**2
    momentum = j1 * wa + j2 * wb
    # BDF is not symplectic: at rtol 1e-10 the energy drifts by ~1e-7 over these ~15
    # periods; 1e-6 still fails any wrong sign or factor in the spring or inertia terms.
    assert np.ptp(energy) < 1e-6 * energy[0]
    assert np.ptp(momentum) < 1e-9 * abs(momentum[0])
    # The relative angle oscillates at w = sqrt(k (J1+J2)/(J1 J2)) about zero.
    w = math.sqrt(k * (j1 + j2) / (j1 * j2))
    assert np.max(np.abs(d - 0.01 * np.cos(w * sol.t) - (1.0 / w) * np.sin(w * sol.t))) < 1e-7


def test_static_deflection_under_constant_load():
    m = sdof(k=5e4, c=300.0)
    m.add_load("f", "x", mean=25.0)
    sol = gc.simulate(m, t_end=1.0, dt=1e-3)
    # Critical damping ratio 0.47, settled to e^-70 by 1 s.
    assert sol.position("x")[-1] == pytest.approx(25.0 / 5e4, rel=1e-7)
    assert sol.force("s")[-1] == pytest.approx(25.0, rel=1e-7)


def test_spinning_inertia_with_drag_to_ground_decelerates_analytically():
    """J w' = -(c w + T) for w >> coulomb_speed: w(t) = (w0 + T/c) e^(-c t/J) - T/c."""
    j, c, tc, w0 = 0.01, 2e-3, 0.02, 80.0
    m = gc.Model()
    m.add_inertia("wheel", j)
    m.set_speed("wheel", w0)  # the nominal motion is the initial state: no deviation
    m.add_drag("drag", "wheel", viscous=c, coulomb=tc, coulomb_speed=1e-3)
    sol = gc.simulate(m, t_end=2.0, dt=1e-3, rtol=1e-10)
    exact = (w0 + tc / c) * np.exp(-c * sol.t / j) - tc / c
    assert np.max(np.abs(sol.velocity("wheel") - exact)) < 1e-7 * w0
    angle = (j / c) * (w0 + tc / c) * (1 - np.exp(-c * sol.t / j)) - tc / c * sol.t
    assert np.max(np.abs(sol.position("wheel") - angle)) < 1e-7 * angle[-1]


def test_inconsistent_initial_speed_equals_consistent_nominal_plus_deviation():
    """The nominal motion is a reference only: the physics must not depend on it."""

    def build(nominal):
        m = gc.Model()
        m.add_inertia("a", 0.02)
        m.add_inertia("b", 0.005)
        m.set_speed("a", nominal)
        m.set_speed("b", nominal)
        m.set_initial("a", velocity=12.0)
        m.set_initial("b", velocity=12.0)
        m.add_spring("shaft", "a", "b", stiffness=500.0, damping=0.1)
        m.add_spring("ground", "b", stiffness=50.0, damping=0.0)  # sees the absolute angle
        m.add_drag("drag", "a", viscous=1e-3)
        return m

    ref = gc.simulate(build(12.0), t_end=1.0, dt=1e-3, rtol=1e-10)
    other = gc.simulate(build(10.0), t_end=1.0, dt=1e-3, rtol=1e-10)
    for d in ("a", "b"):
        scale = np.max(np.abs(ref.position(d)))
        assert np.max(np.abs(other.position(d) - ref.position(d))) < 1e-7 * scale
        assert np.max(np.abs(other.velocity(d) - ref.velocity(d))) < 1e-6 * 12.0


def test_prescribed_dof_returns_imposed_motion_and_reaction():
    w, omega, amp = 50.0, 167.55, 1e-3
    m = gc.Model()
    m.add_inertia("drive", 0.07)
    m.add_inertia("load", 0.005)
    m.prescribe("drive", position=0.1, speed=w, harmonics=[(omega, amp, 0.3)])
    m.set_speed("load", w)
    m.set_initial("load", position=0.1)
    m.add_spring("shaft", "drive", "load", stiffness=300.0, damping=0.02)
    sol = gc.simulate(m, t_end=0.2, dt=1e-4)
    t = sol.t
    np.testing.assert_allclose(
        sol.position("drive"), 0.1 + w * t + amp * np.cos(omega * t + 0.3), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        sol.velocity("drive"), w - amp * omega * np.sin(omega * t + 0.3), rtol=0, atol=1e-10
    )
    np.testing.assert_allclose(
        sol.acceleration("drive"), -amp * omega**2 * np.cos(omega * t + 0.3), rtol=0, atol=1e-8
    )
    # Reaction = J q'' + shaft torque: what the drive must supply.
    expected = 0.07 * sol.acceleration("drive") + sol.force("shaft")
    np.testing.assert_allclose(sol.reaction("drive"), expected, rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="not prescribed"):
        sol.reaction("load")


def test_stats_and_output_grid():
    m = sdof()
    m.set_initial("x", position=1e-3)
    sol = gc.simulate(m, t_end=0.3, dt=0.1)
    assert len(sol.t) == 4
    assert sol.t[-1] == 0.3
    s = sol.stats
    for key in ("steps", "rhs_evals", "jac_evals", "root_evals", "events", "error_test_failures"):
        assert key in s
    assert s["steps"] > 10 and s["rhs_evals"] >= s["steps"] and s["jac_evals"] >= 1
    assert "4 samples" in repr(sol)


def test_continuation_from_final_state_matches_one_run():
    m = sdof(c=5.0)
    m.add_load("f", "x", harmonics=[(120.0, 3.0, 0.0)])
    whole = gc.simulate(m, t_end=0.4, dt=1e-3, rtol=1e-10)
    first = gc.simulate(m, t_end=0.2, dt=1e-3, rtol=1e-10)
    second = gc.simulate(
        m, t0=0.2, t_end=0.4, dt=1e-3, rtol=1e-10, initial_state=first.final_state()
    )
    scale = np.max(np.abs(whole.position("x")))
    assert second.t[0] == pytest.approx(0.2)
    assert np.max(np.abs(second.position("x") - whole.position("x")[200:])) < 1e-6 * scale


def test_adams_agrees_with_bdf():
    m = sdof(c=5.0)
    m.add_load("f", "x", harmonics=[(120.0, 3.0, 0.0)])
    bdf = gc.simulate(m, t_end=0.2, dt=1e-3, rtol=1e-10)
    adams = gc.simulate(m, t_end=0.2, dt=1e-3, rtol=1e-10, method="adams")
    scale = np.max(np.abs(bdf.position("x")))
    assert np.max(np.abs(adams.position("x") - bdf.position("x"))) < 1e-6 * scale


def test_atol_forms():
    m = sdof()
    m.set_initial("x", position=1e-3)
    a = gc.simulate(m, t_end=0.1, dt=1e-3, atol=1e-12)
    b = gc.simulate(m, t_end=0.1, dt=1e-3, atol={"x": (1e-12, 1e-9)})
    assert np.max(np.abs(a.position("x") - b.position("x"))) < 1e-8
    with pytest.raises(ValueError, match="atol: 'y' is not a DOF"):
        gc.simulate(m, t_end=0.1, dt=1e-3, atol={"y": 1e-9})
    with pytest.raises(ValueError, match="atol must be a positive finite number"):
        gc.simulate(m, t_end=0.1, dt=1e-3, atol=-1.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(t_end=1.0, dt=0.0), "dt must be a positive"),
        (dict(t_end=1.0, dt=-1e-3), "dt must be a positive"),
        (dict(t_end=1.0, dt=2.0), "dt must not exceed"),
        (dict(t_end=1.0, dt=0.3), "multiple of dt"),
        (dict(t_end=math.nan, dt=0.1), "t_end must be finite"),
        (dict(t_end=1.0, dt=0.1, rtol=0.0), "rtol must be a positive"),
        (dict(t_end=1.0, dt=0.1, rtol=math.nan), "rtol must be a positive"),
        (dict(t_end=1.0, dt=0.1, max_step=-1.0), "max_step must be a positive"),
        (dict(t_end=1.0, dt=0.1, max_steps=0), "max_steps must be a positive integer or None"),
        (dict(t_end=1.0, dt=0.1, method="rk4"), "method must be 'bdf' or 'adams'"),
        # Issue #21: a string is not a boolean ("false" was truthy), and a count beyond
        # the core's C long raised an OverflowError that named no argument.
        (dict(t_end=1.0, dt=0.1, exact_rms="false"), "exact_rms must be True or False"),
        (dict(t_end=1.0, dt=0.1, exact_rms=1), "exact_rms must be True or False"),
        (dict(t_end=1.0, dt=0.1, max_steps=2**63), r"max_steps must be a positive integer"),
        (dict(t_end=1.0, dt=0.1, max_steps=2**31), r"at most 2147483647\), got 2147483648"),
        (dict(t_end=1.0, dt=0.1, max_window_events=2**63), "max_window_events must be"),
        (dict(t_end=1.0, dt=0.1, initial_state=[0.0]), "initial_state must have 2 entries"),
    ],
)
def test_bad_simulate_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gc.simulate(sdof(), **kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(exact_rms="false"), "exact_rms must be True or False"),
        (dict(max_steps=2**63), "max_steps must be a positive integer"),
        (dict(max_window_events=True), "max_window_events must be a positive integer"),
    ],
)
def test_sweep_validates_the_simulate_options_the_same_way(kwargs, message):
    # One validator (simulation.run.checked_options) for simulate and every sweep.
    with pytest.raises(ValueError, match=message):
        gc.sweep(sdof(), {"x.mass": [1.0]}, t_end=0.1, dt=1e-2, progress=False, **kwargs)


def test_the_default_step_budget_grows_with_the_simulated_time():
    # 550 000 steps (a 1 us cap over 0.55 s): more than the 500 000 a fixed budget allowed
    # (the 6-DOF gear pair needs ~550 000 per simulated second at rtol 1e-8), within the
    # default 5e6 per second.
    m = sdof()
    m.set_initial("x", position=1e-3)
    sol = gc.simulate(m, t_end=0.55, dt=1e-2, max_step=1e-6, exact_rms=False)
    assert sol.stats["steps"] > 500_000
    assert sol.t[-1] == 0.55


def test_too_few_steps_raise_integration_error_with_partial_solution():
    m = sdof()
    m.set_initial("x", position=1e-3)
    with pytest.raises(gc.IntegrationError) as info:
        gc.simulate(m, t_end=1.0, dt=1e-3, max_steps=40)
    err = info.value
    assert err.flag == "CV_TOO_MUCH_WORK"
    assert 0.0 < err.t < 1.0
    assert err.stats["steps"] == 40
    part = err.solution
    assert 1 <= len(part.t) < 1001
    assert part.t[-1] <= err.t
    assert "t=" in str(err) and "CV_TOO_MUCH_WORK" in str(err)
    # The partial samples are the same as those of a complete run.
    full = gc.simulate(m, t_end=1.0, dt=1e-3)
    np.testing.assert_allclose(
        part.position("x"), full.position("x")[: len(part.t)], rtol=0, atol=1e-9
    )


def test_unknown_names_on_the_solution():
    sol = gc.simulate(sdof(), t_end=0.01, dt=1e-3)
    with pytest.raises(ValueError, match="unknown DOF 'nope'"):
        sol.position("nope")
    with pytest.raises(ValueError, match="unknown element 'nope'"):
        sol.force("nope")


def test_signals_are_read_only_views():
    sol = gc.simulate(sdof(), t_end=0.01, dt=1e-3)
    x = sol.position("x")
    with pytest.raises(ValueError):
        x[0] = 1.0
    del sol
    assert np.isfinite(x).all()  # the view keeps the solution alive


def test_ctrl_c_interrupts_a_long_run_promptly(python_sigint):
    """SIGINT (as Ctrl-C delivers it) during a run raises KeyboardInterrupt within a few
    hundred solver steps, not at the end of the 100 s simulation (~10 s of work)."""
    import _thread
    import threading
    import time

    model = gc.presets.rattle_benchmark("R2")
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            timer.start()  # inside the block: a stalled machine cannot fire it outside
            gc.simulate(model, t_end=100.0, dt=1e-3)
    finally:
        timer.cancel()
    assert time.perf_counter() - start < 5.0
    # The engine is usable afterwards.
    assert gc.simulate(model, t_end=0.01, dt=1e-3).success


def test_outputs_beyond_the_memory_budget_are_refused_up_front():
    import time

    model = gc.presets.rattle_benchmark("R2")
    start = time.perf_counter()
    with pytest.raises(ValueError, match="GB.*max_output_bytes"):
        gc.simulate(model, t_end=1e4, dt=1e-6)  # 1e10 samples: ~1.5 TB
    assert time.perf_counter() - start < 1.0  # refused, not attempted
    with pytest.raises(ValueError, match="max_output_bytes"):
        gc.simulate(model, t_end=0.01, dt=1e-4, max_output_bytes=1e3)
    assert gc.simulate(model, t_end=0.01, dt=1e-4, max_output_bytes=1e6).success
