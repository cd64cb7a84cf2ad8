"""Exact stick–slip friction (``friction_law="stick_slip"``, issue 24) against closed
forms and an independent ``scipy.integrate.solve_ivp`` implementation of the same
piecewise equations with events.

The friction is +-T_f while an element slides and, while it is stuck, the torque that
keeps its relative acceleration at zero; it sticks when its rate reaches zero with that
torque within +-T_f (Karnopp) and breaks away when the torque leaves it.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearcore as gc
from gearcore.io.model_file import read_model

J1, J2 = 0.0707, 0.0047  # kg m^2, the pre-damper paper's flywheel and gearbox input
K = 11.459  # N m/rad (0.2 N m/deg)
IDLE = 0.157  # rad (9 deg)


def coupled(torque, omega, phase, friction, law="stick_slip"):
    """Flywheel J1 driven by ``torque*cos(omega t + phase)``, a one-stage clutch to J2."""
    m = gc.Model()
    m.add_inertia("fly", J1)
    m.add_inertia("input", J2)
    m.add_clutch_damper(
        "clutch",
        "fly",
        "input",
        drive_stages=[(IDLE, K)],
        friction=friction,
        friction_law=law,
    )
    m.add_load("engine", "fly", harmonics=[(omega, torque, phase)])
    return m


def test_loop_area_of_a_prescribed_twist_is_4_tf_a():
    # delta = A sin(w t) imposed inside the idle stage. The trapezoid rule integrates the
    # spring's part of the loop to zero exactly (it telescopes); the friction's jumps by
    # 2 T_f fall between samples where delta moves by A w^2 dt^2 / 2 ~ 2e-9 rad: the
    # area is 4 T_f A to 1e-6 relative. The tanh law falls short of it (by ~ v_reg/(A w)).
    amplitude, omega, friction = 0.05, 2 * math.pi * 13.3, 0.6
    areas = {}
    for law in ("stick_slip", "tanh"):
        m = gc.Model()
        m.add_inertia("fly", J1)
        m.prescribe("fly", harmonics=[(omega, amplitude, -math.pi / 2)])
        m.add_inertia("spare", 1.0)  # a free DOF for the solver
        m.add_spring("hold", "spare", stiffness=100.0, damping=1.0)
        m.add_clutch_damper(
            "clutch",
            "fly",
            drive_stages=[(IDLE, K)],
            friction=friction,
            friction_law=law,
            friction_speed=0.1,
        )
        period = 2 * math.pi / omega
        sol = gc.simulate(m, t_end=2 * period, dt=period / 20000)
        delta, force = sol.position("fly")[20000:], sol.force("clutch")[20000:]
        areas[law] = float(np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(delta)))
        if law == "stick_slip":
            kinds = set(sol.events["kind"])
            assert kinds == {"reversal"}
            assert set(np.unique(sol.mode("clutch"))) == {-1, 1}
    assert areas["stick_slip"] == pytest.approx(4 * friction * amplitude, rel=1e-6)
    assert areas["tanh"] < (1 - 1e-4) * 4 * friction * amplitude


def test_stuck_pre_damper_is_a_rigid_coupling():
    # J2/(J1+J2) T0 = 0.31 N m < T_f = 1 N m: stuck throughout, the pair one inertia.
    torque, omega = 5.0, 2 * math.pi * 13.3
    t_end, dt = 0.5, 1e-4
    sol = gc.simulate(coupled(torque, omega, 0.0, 1.0), t_end=t_end, dt=dt, rtol=1e-10)
    one = gc.Model()
    one.add_inertia("both", J1 + J2)
    one.add_load("engine", "both", harmonics=[(omega, torque, 0.0)])
    rigid = gc.simulate(one, t_end=t_end, dt=dt, rtol=1e-10)
    t = sol.t
    exact = torque / ((J1 + J2) * omega**2) * (1 - np.cos(omega * t))
    scale = torque / ((J1 + J2) * omega**2)
    # rtol 1e-10 over 6.7 periods; the twist itself stays at rounding (no drift).
    np.testing.assert_allclose(sol.position("input"), exact, rtol=0, atol=2e-6 * scale)
    np.testing.assert_allclose(sol.position("input"), rigid.position("both"), atol=2e-6 * scale)
    assert np.max(np.abs(sol.position("fly") - sol.position("input"))) < 1e-12 * scale
    # The clutch transmits what accelerates J2: J2/(J1+J2) T(t).
    np.testing.assert_allclose(
        sol.force("clutch"),
        J2 / (J1 + J2) * torque * np.cos(omega * t),
        atol=1e-8 * torque,
    )
    assert len(sol.events) == 0
    assert set(np.unique(sol.mode("clutch"))) == {0}


def test_break_away_at_the_friction_torque():
    # T0 sin(w t): stuck, the clutch transmits J2/(J1+J2) T0 sin(w t), which reaches T_f at
    # t* = asin(T_f (J1+J2) / (J2 T0)) / w; the damper then slides forwards (mode +1).
    # Loads here are harmonic, so the "ramp" is the sine's rise (closed form all the same).
    torque, omega, friction = 40.0, 2 * math.pi * 5.0, 2.0
    sol = gc.simulate(
        coupled(torque, omega, -math.pi / 2, friction), t_end=0.03, dt=1e-5, rtol=1e-10
    )
    t_star = math.asin(friction * (J1 + J2) / (J2 * torque)) / omega
    first = sol.events.iloc[0]
    assert first["kind"] == "slip"
    assert first["flank"] == 1
    assert (first["from_mode"], first["to_mode"]) == (0, 1)
    assert first["time"] == pytest.approx(t_star, rel=1e-8)
    before = sol.t < t_star - 1e-4
    assert np.all(sol.mode("clutch")[before] == 0)
    assert np.all(np.abs(sol.force("clutch")[before]) <= friction)


def test_drag_slides_to_rest_and_holds():
    # J w' = L - T_c while sliding: the gear stops at t* = J v0 / (T_c - L), after
    # v0 t* / 2, and then sticks for good (the drag holds L < T_c). The tanh drag creeps
    # on at L v_c / T_c instead.
    inertia, v0, coulomb, load = 0.01, 2.0, 0.5, 0.2
    m = gc.Model()
    m.add_inertia("gear", inertia)
    m.set_initial("gear", velocity=v0)
    m.add_drag("drag", "gear", coulomb=coulomb, friction_law="stick_slip")
    m.add_load("push", "gear", mean=load)
    sol = gc.simulate(m, t_end=0.5, dt=1e-4, rtol=1e-10)
    t_star = inertia * v0 / (coulomb - load)
    ev = sol.events
    assert list(ev["kind"]) == ["stick"]
    assert ev["time"].iloc[0] == pytest.approx(t_star, rel=1e-9)
    after = sol.t > t_star + 1e-3
    np.testing.assert_allclose(sol.position("gear")[after], v0 * t_star / 2, rtol=1e-9)
    assert np.max(np.abs(sol.velocity("gear")[after])) < 1e-14
    np.testing.assert_allclose(sol.force("drag")[after], load, rtol=1e-12)
    assert np.all(sol.mode("drag")[after] == 0)
    assert np.all(sol.mode("drag")[sol.t < t_star - 1e-3] == 1)
    fig = sol.plot_contact("drag")
    assert "stuck" in fig.axes[-1].get_ylabel()


# -- scipy: the same piecewise equations, written independently ---------------------------
W0 = 83.78  # rad/s, 800 rpm: the flywheel's nominal speed
AMP, OMEGA = 0.03, 2 * math.pi * 13.3  # prescribed flywheel fluctuation, rad, rad/s
T_F, C_D, T_D = 0.6, 1e-3, 0.05  # clutch friction N m; input drag N m s/rad, N m


def fly(t):
    """Absolute flywheel angle, speed, acceleration."""
    s, c = math.sin(OMEGA * t), math.cos(OMEGA * t)
    return W0 * t + AMP * s, W0 + AMP * OMEGA * c, -AMP * OMEGA**2 * s


def prescribed_model():
    m = gc.Model()
    m.add_inertia("fly", J1)
    m.prescribe("fly", speed=W0, harmonics=[(OMEGA, AMP, -math.pi / 2)])
    m.add_inertia("input", J2)
    m.set_speed("input", W0)
    m.add_clutch_damper(
        "clutch", "fly", "input", drive_stages=[(IDLE, K)], friction=T_F, friction_law="stick_slip"
    )
    # Always sliding forwards at about W0: its Coulomb part is the constant T_D.
    m.add_drag("drag", "input", viscous=C_D, coulomb=T_D, friction_law="stick_slip")
    return m


def scipy_reference(t_end, grid):
    """theta_2 and the slip state on ``grid`` from solve_ivp, segment by segment."""

    def holding(t, y):  # the clutch torque that keeps delta'' = 0
        th1, _, a1 = fly(t)
        return J2 * a1 - K * (th1 - y[0]) + C_D * y[1] + T_D

    def sliding(slip):
        def rhs(t, y):
            th1, _, _ = fly(t)
            return [y[1], (K * (th1 - y[0]) + T_F * slip - C_D * y[1] - T_D) / J2]

        def rate_zero(t, y):  # the twist rate falling to zero from the sliding side
            return slip * (fly(t)[1] - y[1])

        rate_zero.terminal, rate_zero.direction = True, -1
        return rhs, [rate_zero]

    def stuck():
        def rhs(t, y):
            return [y[1], fly(t)[2]]

        def upper(t, y):
            return T_F - holding(t, y)

        def lower(t, y):
            return T_F + holding(t, y)

        upper.terminal = lower.terminal = True
        upper.direction = lower.direction = -1
        return rhs, [upper, lower]

    t, y = 0.0, [0.0, W0]
    slip = 1  # the flywheel starts A w = 2.5 rad/s ahead: sliding forwards
    theta = np.full(len(grid), np.nan)
    modes = np.zeros(len(grid), dtype=int)
    events = []
    while t < t_end:
        rhs, ev = stuck() if slip == 0 else sliding(slip)
        r = solve_ivp(
            rhs,
            (t, t_end),
            y,
            method="DOP853",
            rtol=1e-12,
            atol=1e-13,
            events=ev,
            dense_output=True,
        )
        t_next = r.t[-1]
        inside = (grid >= t) & (grid <= t_next)
        theta[inside] = r.sol(grid[inside])[0]
        modes[inside] = slip
        t, y = t_next, list(r.y[:, -1])
        if r.status != 1:
            break
        if slip == 0:
            slip = 1 if holding(t, y) > 0 else -1  # break away towards the holding torque
        else:
            y[1] = fly(t)[1]  # the rate is zero: stuck exactly, or sliding back
            lam = holding(t, y)
            slip = 0 if abs(lam) <= T_F else (1 if lam > 0 else -1)
        events.append((t, slip))
    return theta, modes, events


@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
def test_agrees_with_solve_ivp_on_the_piecewise_equations(rtol):
    # The reference at rtol 1e-12. Measured: event times agree to 0.16, 0.25, 0.26 rtol
    # (s), the twist to 1.1, 1.2, 0.9 rtol (rad) at rtol 1e-6, 1e-8, 1e-10.
    t_end, dt = 0.3, 1e-4
    sol = gc.simulate(prescribed_model(), t_end=t_end, dt=dt, rtol=rtol)
    theta, modes, events = scipy_reference(t_end, sol.t)
    ev = sol.events
    clutch = ev[ev["element"] == "clutch"]
    # Both alternate stuck and sliding phases: the same events at the same times.
    assert len(clutch) == len(events) >= 8
    np.testing.assert_allclose(clutch["time"], [e[0] for e in events], rtol=0, atol=2 * rtol)
    assert list(clutch["to_mode"]) == [e[1] for e in events]
    assert {"stick", "slip"} <= set(clutch["kind"])
    # The twist (of a 0.03 rad swing).
    twist = sol.position("fly") - sol.position("input")
    twist_ref = np.array([fly(t)[0] for t in sol.t]) - theta
    np.testing.assert_allclose(twist, twist_ref, rtol=0, atol=5 * rtol)
    # The mode channel, away from the switching instants.
    near = np.min(np.abs(sol.t[:, None] - np.array([e[0] for e in events])[None, :]), axis=1)
    far = near > 2 * dt
    np.testing.assert_array_equal(sol.mode("clutch")[far], modes[far])
    assert set(np.unique(sol.mode("drag"))) == {1}


def test_default_is_tanh_and_the_field_round_trips():
    m = coupled(5.0, 80.0, 0.0, 1.0, law="tanh")
    assert m.spec("clutch").friction_law == "tanh"
    default = gc.Model()
    default.add_inertia("a", 1.0)
    default.add_drag("d", "a", coulomb=0.1)
    assert default.spec("d").friction_law == "tanh"
    assert "friction_law" not in default.to_toml()  # defaults are not written
    exact = prescribed_model()
    text = exact.to_toml()
    assert 'friction_law = "stick_slip"' in text
    back, _ = read_model(text)
    assert back.specs == exact.specs
    a = gc.simulate(exact, t_end=0.05, dt=1e-4)
    b = gc.simulate(back, t_end=0.05, dt=1e-4)
    np.testing.assert_array_equal(a.position("input"), b.position("input"))


def test_bad_friction_law_names_the_argument():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    with pytest.raises(ValueError, match="friction_law must be 'tanh' or 'stick_slip', got 'x'"):
        m.add_drag("d", "a", coulomb=0.1, friction_law="x")
    with pytest.raises(ValueError, match="friction_law"):
        m.add_clutch_damper("c", "a", drive_stages=[(0.1, 1.0)], friction_law="coulomb")


def test_dependent_stuck_frictions_are_refused():
    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_drag("bearing", "gear", coulomb=1.0, friction_law="stick_slip")
    m.add_drag("churning", "gear", coulomb=0.5, friction_law="stick_slip")
    m.add_load("push", "gear", mean=0.1)
    with pytest.raises(ValueError, match="'bearing', 'churning'.*statically undetermined"):
        gc.simulate(m, t_end=0.01, dt=1e-3)
