"""Multi-stage clutch damper: the static curve, the friction loop, located stage events,
a solve_ivp cross-check of a two-inertia driveline, argument errors."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid

import gearcore as gc
from gearcore.units import deg, nm_per_deg, rpm

# Drive: idle 9° at 0.2 N m/deg (the paper's pre-damper), main to 20° at 15.44 N m/deg
# (its conventional clutch); coast: idle 5°, main to 12° at 8 N m/deg. End stops 1e4.
DRIVE = [(9 * deg, 0.2 * nm_per_deg), (20 * deg, 15.44 * nm_per_deg)]
COAST = [(5 * deg, 0.2 * nm_per_deg), (12 * deg, 8.0 * nm_per_deg)]
K_STOP = 1e4


def curve(delta, drive=DRIVE, coast=COAST, k_stop=K_STOP):
    """The piecewise-linear spring torque, written out independently by its knots."""

    def knots(stages):
        x, y = [0.0], [0.0]
        for end, k in stages:
            y.append(y[-1] + k * (end - x[-1]))
            x.append(end)
        return np.array(x), np.array(y)

    def side(a, stages):
        x, y = knots(stages)
        inside = np.interp(a, x, y)
        return np.where(a > x[-1], y[-1] + k_stop * (a - x[-1]), inside)

    delta = np.asarray(delta, dtype=float)
    return np.where(delta >= 0, side(np.abs(delta), drive), -side(np.abs(delta), coast))


def twist_rig(amplitude, omega, **clutch):
    """DOF "a" prescribed to amplitude*cos(omega t); "b" so heavy (1e12 kg m^2) that it
    stays put (< 1e-8 rad under the ~900 N m end-stop torque within the runs here), so
    delta = theta_a - theta_b follows the prescribed twist."""
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_inertia("b", 1e12)
    m.prescribe("a", harmonics=[(omega, amplitude, 0.0)])
    m.add_clutch_damper("cd", "a", "b", **clutch)
    return m


def test_static_curve_of_a_slow_twist_through_both_end_stops():
    # 25° amplitude at 0.5 rad/s: through every stage and into both end stops.
    omega, amp = 0.5, 25 * deg
    m = twist_rig(amp, omega, drive_stages=DRIVE, coast_stages=COAST, end_stop_stiffness=K_STOP)
    sol = gc.simulate(m, t_end=2 * math.pi / omega, dt=2 * math.pi / omega / 5000)
    delta = sol.position("a") - sol.position("b")
    assert delta.max() > 24 * deg and delta.min() < -24 * deg
    f = sol.force("cd")
    # No friction, no damping: the force is the curve. 1e-9 of the largest torque covers
    # the rounding of k*delta in the anchored lines; a stage stiffness or boundary off by
    # 1e-6 would exceed it.
    np.testing.assert_allclose(f, curve(delta), rtol=0, atol=1e-9 * np.abs(f).max())
    assert sol.stats["events"] == 8  # 4 boundaries, crossed out and back


def test_hysteresis_loop_height_and_the_two_readings():
    omega, amp = 0.5, 7 * deg  # inside the idle stage
    for reading, friction in [("loop_height", 0.6), ("friction", 1.2)]:
        m = twist_rig(amp, omega, drive_stages=DRIVE, hysteresis=1.2, hysteresis_reading=reading)
        sol = gc.simulate(m, t_end=2 * math.pi / omega, dt=2 * math.pi / omega / 5000)
        delta = sol.position("a") - sol.position("b")
        rate = sol.velocity("a") - sol.velocity("b")
        f = sol.force("cd")
        v = gc.model.CLUTCH_FRICTION_SPEED
        np.testing.assert_allclose(
            f - friction * np.tanh(rate / v), curve(delta, DRIVE, DRIVE), rtol=0, atol=1e-9
        )
        # Sliding (|rate| >> v_reg) the curve is offset by exactly +-T_f: the loop is 2 T_f
        # high, i.e. H under "loop_height", 2H under "friction".
        sliding = np.abs(rate) > 100 * v
        np.testing.assert_allclose(
            np.abs(f - curve(delta, DRIVE, DRIVE))[sliding], friction, rtol=1e-12
        )


def loop_energy(sol):
    """Energy dissipated over the run, from the drive's torque: the integral of
    reaction * theta_a' (the heavy DOF's share is ~1e-12 of it)."""
    power = sol.reaction("a") * sol.velocity("a")
    return trapezoid(power, sol.t)


@pytest.mark.parametrize("form", ["friction", "hysteresis", "per_stage"])
def test_friction_loop_area_is_4_tf_a(form):
    """One cycle of delta = A cos(wt) inside the idle stage: the spring stores and returns,
    friction dissipates 4 T_f A (Coulomb); the regularization takes ~(pi^2/24)(v_reg/wA)^2
    of it, 1e-10 here (v_reg = 1e-4 against wA = 5.5 rad/s)."""
    omega, amp, tf = 2 * math.pi * 10, 5 * deg, 0.6
    clutch = {
        "friction": dict(friction=tf),
        "hysteresis": dict(hysteresis=2 * tf),
        "per_stage": dict(friction=[tf, 3.0]),
    }[form]
    m = twist_rig(amp, omega, drive_stages=DRIVE, friction_speed=1e-4, **clutch)
    period = 2 * math.pi / omega
    sol = gc.simulate(m, t_end=period, dt=period / 20000)
    energy = loop_energy(sol)
    # 1 % as asked; the sampled quadrature of the friction kinks at the two reversals is
    # ~1e-5 here, so a friction off by 1 % (or a loop read as H instead of H/2) fails.
    assert energy == pytest.approx(4 * tf * amp, rel=1e-2)
    # The spring part alone closes: the loop area is the friction's.
    f, delta = sol.force("cd"), sol.position("a") - sol.position("b")
    rate = sol.velocity("a") - sol.velocity("b")
    assert trapezoid(curve(delta, DRIVE, DRIVE) * rate, sol.t) == pytest.approx(0.0, abs=1e-6)
    assert trapezoid(f * rate, sol.t) == pytest.approx(energy, rel=1e-6)


def test_a_large_friction_speed_turns_hysteresis_into_viscous_damping():
    """The reason friction_speed must be small: at v_reg equal to the twist speed amplitude
    wA the loop is far from 4 T_f A (the default passes the same test)."""
    omega, amp, tf = 2 * math.pi * 10, 5 * deg, 0.6
    period = 2 * math.pi / omega
    errors = {}
    slow = omega * amp  # 5.5 rad/s
    for v in (gc.model.CLUTCH_FRICTION_SPEED, slow):
        m = twist_rig(amp, omega, drive_stages=DRIVE, friction=tf, friction_speed=v)
        sol = gc.simulate(m, t_end=period, dt=period / 20000)
        errors[v] = abs(loop_energy(sol) / (4 * tf * amp) - 1)
    assert errors[gc.model.CLUTCH_FRICTION_SPEED] < 1e-3
    assert errors[slow] > 0.2


def test_stage_boundaries_are_events_at_their_deflection():
    omega, amp = 2.0, 25 * deg
    m = twist_rig(
        amp, omega, drive_stages=DRIVE, coast_stages=COAST, end_stop_stiffness=K_STOP, friction=0.3
    )
    sol = gc.simulate(m, t_end=2 * math.pi / omega, dt=2 * math.pi / omega / 5000)
    ev = sol.events
    assert list(ev.element.unique()) == ["cd"]
    # delta = A cos(wt) (- the heavy DOF's < 1e-8 rad): out through the drive boundaries,
    # back through all four, out again through the coast ones.
    delta_at = amp * np.cos(omega * ev.time.to_numpy())
    boundary = {
        (0, 1): DRIVE[0][0],
        (1, 2): DRIVE[1][0],
        (0, -1): -COAST[0][0],
        (-1, -2): -COAST[1][0],
    }
    expected = [boundary[tuple(sorted((a, b), key=abs))] for a, b in zip(ev.from_mode, ev.to_mode)]
    # Located to ~1e-14 s; 1e-7 rad allows the heavy DOF's motion, a boundary or mode
    # mix-up is off by degrees.
    np.testing.assert_allclose(delta_at, expected, rtol=0, atol=1e-7)
    assert list(zip(ev.from_mode, ev.to_mode)) == [
        (2, 1),
        (1, 0),
        (0, -1),
        (-1, -2),
        (-2, -1),
        (-1, 0),
        (0, 1),
        (1, 2),
    ]
    # The mode channel is the stage of the sampled twist (samples within 1e-6 rad of a
    # boundary are left out: there either side is right).
    delta = sol.position("a") - sol.position("b")
    stage = np.select(
        [delta > DRIVE[1][0], delta > DRIVE[0][0], delta >= -COAST[0][0], delta >= -COAST[1][0]],
        [2, 1, 0, -1],
        -2,
    )
    edges = np.array([b for b in boundary.values()])
    clear = np.min(np.abs(delta[:, None] - edges[None, :]), axis=1) > 1e-6
    np.testing.assert_array_equal(sol.contact("cd")[clear], stage[clear])


def test_an_asymmetric_idle_stage_adds_an_event_at_zero_twist():
    omega, amp = 2.0, 3 * deg
    coast = [(5 * deg, 0.5 * nm_per_deg)]  # stiffer coast idle: a kink at zero twist
    m = twist_rig(amp, omega, drive_stages=DRIVE, coast_stages=coast)
    sol = gc.simulate(m, t_end=2 * math.pi / omega, dt=2 * math.pi / omega / 5000)
    ev = sol.events
    assert list(zip(ev.from_mode, ev.to_mode)) == [(0, -1), (-1, 0)]
    np.testing.assert_allclose(amp * np.cos(omega * ev.time.to_numpy()), 0.0, atol=1e-9)
    delta = sol.position("a") - sol.position("b")
    np.testing.assert_allclose(sol.force("cd"), curve(delta, DRIVE, coast), atol=1e-9)


# -- an independent solve_ivp implementation of a two-inertia driveline --------------------
J1, J2 = 0.0707, 0.0047  # kg m^2: the paper's flywheel and gearbox input
W = 800 * rpm
XSTAGES = [(2 * deg, 0.2 * nm_per_deg), (6 * deg, 2.0 * nm_per_deg)]
X_STOP, X_TF, X_C, X_V = 1e3, 0.6, 0.002, 0.01  # N m/rad, N m, N m s/rad, rad/s
X_TORQUE = J1 * 300.0  # N m at engine order 1: 300 rad/s^2 on the flywheel alone
X_END = 0.2


def driveline_rhs(t, y):
    """Absolute angles from rest, the curve by if/else, a scalar-Python right-hand side."""
    th1, th2, w1, w2 = y
    d, r = th1 - th2, w1 - w2
    a = abs(d)
    start = torque = 0.0
    for end, k in XSTAGES:
        if a <= end:
            torque += k * (a - start)
            break
        torque += k * (end - start)
        start = end
    else:
        torque += X_STOP * (a - start)
    f = math.copysign(torque, d) + X_C * r + X_TF * math.tanh(r / X_V)
    return [w1, w2, (X_TORQUE * math.cos(W * t) - f) / J1, f / J2]


def driveline():
    """Torque-driven flywheel (engine order 1 at 800 rpm, from rest), the two-stage clutch
    with hysteresis, the gearbox input: the twist swings into the main stage both ways."""
    m = gc.Model()
    m.add_inertia("flywheel", J1)
    m.add_inertia("input", J2)
    m.add_load("engine", "flywheel", harmonics=[(W, X_TORQUE, 0.0)])
    m.add_clutch_damper(
        "clutch",
        "flywheel",
        "input",
        drive_stages=XSTAGES,
        end_stop_stiffness=X_STOP,
        hysteresis=2 * X_TF,
        damping=X_C,
        friction_speed=X_V,
    )
    return m


def test_two_inertia_driveline_agrees_with_solve_ivp():
    sol = gc.simulate(driveline(), t_end=X_END, dt=1e-4, rtol=1e-10)
    ref = solve_ivp(
        driveline_rhs,
        (0, X_END),
        [0.0, 0.0, 0.0, 0.0],
        method="LSODA",
        t_eval=sol.t,
        rtol=1e-11,
        atol=1e-13,
    )
    assert ref.success
    twist = ref.y[0] - ref.y[1]
    assert twist.max() > XSTAGES[0][0] and twist.min() < -XSTAGES[0][0]  # main stage reached
    assert sol.stats["events"] >= 8
    for i, dof in enumerate(["flywheel", "input"]):
        scale = np.abs(ref.y[2 + i]).max()
        # Both integrators at rtol <= 1e-10: they differ by ~1e-8 of the speed range
        # (seen: 1.4e-8). 1e-6 leaves margin; a friction read as H instead of H/2, or a
        # boundary shifted by 0.01°, is off by 1e-3 or more.
        np.testing.assert_allclose(sol.velocity(dof), ref.y[2 + i], rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(
            sol.position(dof), ref.y[i], rtol=0, atol=1e-6 * np.abs(ref.y[i]).max()
        )


@pytest.mark.parametrize("rtol", [1e-5, 1e-7, 1e-9])
def test_stage_events_converge_with_the_tolerance(rtol):
    """The same sequence of stage changes at every tolerance, located within 10*rtol s of
    a tight (rtol 1e-12) reference (seen: at most 3*rtol over 20 events in 0.4 s)."""
    ref = gc.simulate(driveline(), t_end=0.4, dt=1e-4, rtol=1e-12).events
    ev = gc.simulate(driveline(), t_end=0.4, dt=1e-4, rtol=rtol).events
    assert len(ref) == 20
    assert list(zip(ev.from_mode, ev.to_mode)) == list(zip(ref.from_mode, ref.to_mode))
    np.testing.assert_allclose(ev.time.to_numpy(), ref.time.to_numpy(), rtol=0, atol=10 * rtol)


# -- the rest of the API ---------------------------------------------------------------------
def test_linearization_uses_the_idle_stage_and_leaves_friction_out():
    m = gc.Model()
    m.add_inertia("flywheel", J1)
    m.add_inertia("input", J2)
    m.add_clutch_damper(
        "clutch", "flywheel", "input", drive_stages=DRIVE, hysteresis=1.2, damping=0.05
    )
    lin = gc.linearize(m)
    k = 0.2 * nm_per_deg
    np.testing.assert_allclose(lin.stiffness, [[k, -k], [-k, k]])
    np.testing.assert_allclose(lin.damping, [[0.05, -0.05], [-0.05, 0.05]])
    # The paper's free-free resonance sqrt(k (J1+J2)/(J1 J2)) of the pre-damper.
    assert gc.natural_frequencies(m)[-1] == pytest.approx(math.sqrt(k * (J1 + J2) / (J1 * J2)))
    assert m.element_kind("clutch") == "clutch_damper"


def test_repr_rebuilds_the_clutch_damper():
    m = gc.Model()
    m.add_inertia("flywheel", J1)
    m.add_inertia("input", J2)
    m.add_clutch_damper(
        "clutch",
        "flywheel",
        "input",
        drive_stages=DRIVE,
        coast_stages=COAST,
        hysteresis={"drive": [1.2, 2.0], "coast": 1.0},
        damping=[0.0, 0.1],
    )
    text = repr(m)
    assert "m.add_clutch_damper('clutch', 'flywheel', 'input', drive_stages=[(" in text
    scope = {"gearcore": gc}
    exec(text, scope)
    assert repr(scope["m"]) == text


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (
            dict(drive_stages=[(10 * deg, 11.0), (5 * deg, 800.0)]),
            r"clutch_damper 'cd': drive_stages\[1\] end_angle must be greater",
        ),
        (dict(drive_stages=[(10 * deg, 11.0), (10 * deg, 800.0)]), r"drive_stages\[1\] end_angle"),
        (
            dict(drive_stages=[(-0.1, 11.0)]),
            r"drive_stages\[0\] end_angle must be a positive .* -0\.1",
        ),
        (
            dict(drive_stages=[(0.1, -11.0)]),
            r"drive_stages\[0\] stiffness must be a positive .* -11",
        ),
        (
            dict(drive_stages=[(0.1, 11.0)], coast_stages=[(0.1, 11.0), (0.2, -5.0)]),
            r"coast_stages\[1\] stiffness",
        ),
        (dict(drive_stages=[]), r"drive_stages needs at least one stage"),
        (dict(drive_stages=[(0.1,)]), r"drive_stages\[0\] must be a pair"),
        (
            dict(drive_stages=[(0.1, 11.0)], friction=-0.5),
            r"friction must be a non-negative .* -0\.5",
        ),
        (dict(drive_stages=DRIVE, friction=[0.5, -1.0]), r"friction\[1\] must be a non-negative"),
        (dict(drive_stages=[(0.1, 11.0)], hysteresis=-1.2), r"hysteresis must be a non-negative"),
        (dict(drive_stages=[(0.1, 11.0)], damping=-1.0), r"damping must be a non-negative"),
        (
            dict(drive_stages=DRIVE, hysteresis=[1.2]),
            r"hysteresis must have one value per stage \(2\)",
        ),
        (
            dict(drive_stages=DRIVE, hysteresis=1.2, friction=0.6),
            r"hysteresis or friction, not both",
        ),
        (
            dict(drive_stages=DRIVE, hysteresis=1.2, hysteresis_reading="height"),
            r"hysteresis_reading must be 'loop_height' or 'friction', got 'height'",
        ),
        (
            dict(drive_stages=DRIVE, coast_stages=COAST[:1], friction=[0.5, 0.6]),
            r"friction: a list applies to both sides",
        ),
        (dict(drive_stages=DRIVE, friction={"drive": 0.5}), r"keys 'drive' and 'coast'"),
        (dict(drive_stages=DRIVE, friction_speed=0.0), r"friction_speed must be a positive .* 0"),
        (
            dict(drive_stages=DRIVE, end_stop_stiffness=-1.0),
            r"end_stop_stiffness must be a positive",
        ),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_inertia("b", 1.0)
    with pytest.raises(ValueError, match=message):
        m.add_clutch_damper("cd", "a", "b", **kwargs)
    assert m.elements == []  # a rejected element leaves no trace


def test_unknown_dof_and_duplicate_name():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    with pytest.raises(ValueError, match="unknown DOF 'gearbox'"):
        m.add_clutch_damper("cd", "a", "gearbox", drive_stages=DRIVE)
    m.add_clutch_damper("cd", "a", drive_stages=DRIVE)  # to ground
    with pytest.raises(ValueError, match="already used by element"):
        m.add_clutch_damper("cd", "a", drive_stages=DRIVE)
