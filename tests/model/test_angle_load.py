"""Crank-angle-synchronous loads (Model.add_angle_load): time-load equivalence at a steady
reference, an independent solve_ivp cross-check of a self-referenced engine torque, order
tracking through a speed ramp, the linearization, bad input and the executable repr."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearcore as gc

J1, J2 = 0.0707, 0.0047  # flywheel, gearbox input, kg m^2 (DESIGN.md §1A)
K, C = 11.459, 0.05  # clutch: 0.2 N m/deg, N m s/rad
C_DRAG = 0.01  # viscous loss on the input, N m s/rad
OMEGA = 800 * gc.units.rpm  # 83.78 rad/s
T_MEAN = C_DRAG * OMEGA  # balances the loss at the nominal speed
# (order, amplitude N m, phase rad): order 1 ~ J1 * 300 rad/s^2, as in the rattle preset.
ORDERS = [(1.0, 21.0, 0.4), (2.0, 8.0, -1.2), (0.5, 2.0, 2.0), (3.0, 3.0, 0.5)]


def driveline(excite):
    m = gc.Model()
    m.add_inertia("flywheel", J1)
    m.add_inertia("input", J2)
    m.set_speed("flywheel", OMEGA)
    m.set_speed("input", OMEGA)
    m.add_spring("clutch", "flywheel", "input", stiffness=K, damping=C)
    m.add_drag("loss", "input", viscous=C_DRAG)
    excite(m)
    return m


def test_prescribed_reference_equals_time_load_at_order_frequencies():
    def by_angle(m):
        m.add_inertia("crank", 1.0)
        m.prescribe("crank", speed=OMEGA)
        m.add_angle_load("engine", "flywheel", reference="crank", mean=T_MEAN, orders=ORDERS)

    def by_time(m):
        m.add_load(
            "engine", "flywheel", mean=T_MEAN, harmonics=[(n * OMEGA, a, ph) for n, a, ph in ORDERS]
        )

    kw = dict(t_end=0.3, dt=1e-3, rtol=1e-10)
    a = gc.simulate(driveline(by_angle), **kw)
    b = gc.simulate(driveline(by_time), **kw)
    for dof in ("flywheel", "input"):
        # The same equations up to rounding in the cosine's argument: n*(Omega t) against
        # (n Omega) t, exact for orders 1, 2, 0.5 (the runs are then bit-identical), not
        # for order 3, whose ulp-level differences change CVODE's step sequence. Both
        # runs then carry their own integration error, ~2e-8 rad at rtol 1e-10 (see the
        # convergence figures in the solve_ivp test); measured difference 1.5e-9 rad on a
        # 0.4 rad deviation, 6e-9 of the peak acceleration. Deviations from the nominal
        # angle keep the comparison off the 25 rad absolute angle; a wrong phase origin,
        # order scaling or angle (deviation only) is off by 1e-2 rad or more.
        dev_a = a.position(dof) - OMEGA * a.t
        dev_b = b.position(dof) - OMEGA * b.t
        assert np.max(np.abs(dev_b)) > 0.1  # the excitation is there
        np.testing.assert_allclose(dev_a, dev_b, rtol=0, atol=1e-8)
        np.testing.assert_allclose(
            a.acceleration(dof),
            b.acceleration(dof),
            rtol=0,
            atol=1e-7 * np.max(np.abs(b.acceleration(dof))),
        )


def scipy_rhs(t, y, mean, orders):
    """Absolute coordinates, written independently of the engine's bookkeeping."""
    th1, th2, w1, w2 = y
    torque = mean + sum(a * math.cos(n * th1 + ph) for n, a, ph in orders)
    f = K * (th1 - th2) + C * (w1 - w2)
    return [w1, w2, (torque - f) / J1, (f - C_DRAG * w2) / J2]


def test_self_referenced_engine_torque_matches_solve_ivp():
    # The flywheel driven by its own crank angle, started off its nominal motion (angle
    # and speed), so the deviation feeds the torque's phase: the angle fluctuation
    # (~0.05 rad) shifts the order-1 torque by ~1 N m against a time load.
    def by_angle(m):
        m.add_angle_load("engine", "flywheel", mean=T_MEAN, orders=ORDERS)
        m.set_initial("flywheel", position=0.3, velocity=OMEGA + 2.0)

    t_end = 0.5
    sol = gc.simulate(driveline(by_angle), t_end=t_end, dt=1e-3, rtol=1e-11)
    ref = solve_ivp(
        scipy_rhs,
        (0, t_end),
        [0.3, 0.0, OMEGA + 2.0, OMEGA],
        method="DOP853",
        t_eval=sol.t,
        rtol=1e-12,
        atol=1e-12,
        args=(T_MEAN, ORDERS),
    )
    assert ref.success
    for i, dof in enumerate(("flywheel", "input")):
        # Angles reach ~42 rad. gearcore's error here is proportional to its rtol
        # (measured max flywheel error 3e-7, 2e-7, 2e-8, 2.4e-9, 8e-10 rad at rtol 1e-8 ..
        # 1e-12; DOP853 at 1e-12 is 6e-12 from itself at 1e-13), so at rtol 1e-11 the
        # bounds 3e-8 rad and 3e-7 rad/s hold with a >10x margin, while a time load in
        # place of the angle load is 1e-3 rad off (checked below).
        np.testing.assert_allclose(sol.position(dof), ref.y[i], rtol=0, atol=3e-8)
        np.testing.assert_allclose(sol.velocity(dof), ref.y[2 + i], rtol=0, atol=3e-7)
    acc = np.array([scipy_rhs(t, ref.y[:, k], T_MEAN, ORDERS)[2] for k, t in enumerate(sol.t)])
    np.testing.assert_allclose(
        sol.acceleration("flywheel"), acc, rtol=0, atol=1e-6 * np.max(np.abs(acc))
    )
    # Sanity of the test: a time load at n*Omega gives a visibly different answer.
    timed = gc.simulate(
        driveline(
            lambda m: (
                m.add_load(
                    "engine",
                    "flywheel",
                    mean=T_MEAN,
                    harmonics=[(n * OMEGA, a, ph + n * 0.3) for n, a, ph in ORDERS],
                ),
                m.set_initial("flywheel", position=0.3, velocity=OMEGA + 2.0),
            )
        ),
        t_end=t_end,
        dt=1e-3,
        rtol=1e-10,
    )
    assert np.max(np.abs(timed.position("flywheel") - ref.y[0])) > 1e-3


@pytest.mark.parametrize("ramp", ["nominal", "prescribed"])
def test_load_follows_the_reference_angle_through_a_speed_ramp(ramp):
    # A crank ramping from 10 to ~100 rad/s; a free probe inertia carries only the angle
    # load, so its acceleration is the load / J_probe. Zero crossings of cos(n theta + ph)
    # sit at n theta + ph = pi/2 + k pi whatever the speed history.
    n, amp, ph, j_probe = 4.0, 3.0, 0.7, 0.5
    w0, alpha, t_end = 10.0, 360.0, 0.5
    m = gc.Model()
    m.add_inertia("crank", 0.2)
    if ramp == "nominal":
        # The nominal motion carries the ramp (mean torque J alpha keeps it on it), the
        # initial speed puts a growing deviation on top: theta = nominal + deviation.
        m.set_speed("crank", w0, acceleration=alpha, position=0.1)
        m.add_load("drive", "crank", mean=0.2 * alpha)
        m.set_initial("crank", velocity=w0 + 5.0)
    else:
        # A prescribed reference: steady speed plus a large speed fluctuation.
        m.prescribe("crank", position=0.1, speed=55.0, harmonics=[(8.0, 4.0, 0.0)])
    m.add_inertia("probe", j_probe)
    m.add_angle_load("order", "probe", reference="crank", orders=[(n, amp, ph)])
    sol = gc.simulate(m, t_end=t_end, dt=1e-4, rtol=1e-10)
    load = sol.acceleration("probe") * j_probe
    theta = sol.position("crank")
    if ramp == "nominal":
        np.testing.assert_allclose(
            theta, 0.1 + (w0 + 5.0) * sol.t + 0.5 * alpha * sol.t**2, rtol=0, atol=1e-9
        )
    np.testing.assert_allclose(load, amp * np.cos(n * theta + ph), rtol=0, atol=1e-9 * amp)
    k = np.nonzero(np.sign(load[:-1]) * np.sign(load[1:]) < 0)[0]
    frac = load[k] / (load[k] - load[k + 1])
    theta_zero = theta[k] + frac * (theta[k + 1] - theta[k])
    # Half-periods in angle are pi/n however fast the crank turns: 67 crossings while
    # the speed ramps from 15 to 195 rad/s (nominal), 27 while it swings 23..87 rad/s
    # (prescribed).
    assert len(k) >= 25
    assert np.isclose(len(k), n * (theta[-1] - theta[0]) / math.pi, atol=1.5)
    resid = np.mod(n * theta_zero + ph - math.pi / 2 + math.pi / 2, math.pi) - math.pi / 2
    # Linear interpolation between samples 1e-4 s apart: the load's phase moves at most
    # n * 195 rad/s * 1e-4 s = 0.08 rad per sample and a cosine is near-linear at its
    # zeros, so the located phase is off by O(0.08^3 / 24) ~ 2e-5 rad plus the ramp's
    # curvature n alpha dt^2 / 8 ~ 2e-6; 1e-4 rad still fails for any load not locked
    # to the angle (a time load at the initial order frequency drifts by radians).
    assert np.max(np.abs(resid)) < 1e-4


def test_linearization_leaves_the_angle_load_out():
    plain = driveline(lambda m: None)
    loaded = driveline(lambda m: m.add_angle_load("engine", "flywheel", orders=ORDERS))
    np.testing.assert_array_equal(gc.natural_frequencies(loaded), gc.natural_frequencies(plain))
    np.testing.assert_array_equal(gc.linearize(loaded).stiffness, gc.linearize(plain).stiffness)


def test_repr_round_trips_and_reference_defaults_to_the_dof():
    m = gc.Model()
    m.add_inertia("flywheel", J1)
    m.add_inertia("crank", 1.0)
    m.prescribe("crank", speed=OMEGA)
    m.add_angle_load("engine", "flywheel", mean=1.0, orders=[(1, 21.0, 0.4), (0.5, 2, 0)])
    m.add_angle_load("driven", "flywheel", reference="crank", orders=[(2, 3.0, 0.0)])
    assert m.loads == ["engine", "driven"]
    text = repr(m)
    assert (
        "m.add_angle_load('engine', 'flywheel', reference='flywheel', mean=1.0, "
        "orders=[(1.0, 21.0, 0.4), (0.5, 2.0, 0.0)])"
    ) in text
    scope = {"gearcore": gc}
    exec(text, scope)
    assert repr(scope["m"]) == text
    with pytest.raises(ValueError, match="unknown element 'engine'"):
        m.parameters("engine")
    # The solution's model snapshot replays the calls too.
    m.set_speed("flywheel", OMEGA)
    sol = gc.simulate(m, t_end=0.01, dt=1e-3)
    assert repr(sol.model) == repr(m)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (
            dict(orders=[(0.0, 1.0, 0.0)]),
            r"orders\[0\]: order must be a positive finite number, got 0",
        ),
        (dict(orders=[(1, 1, 0), (-1.0, 1.0, 0.0)]), r"orders\[1\]: order must be a positive"),
        (dict(orders=[(math.nan, 1.0, 0.0)]), r"order must be a positive finite number, got nan"),
        (dict(orders=[(1.0, math.inf, 0.0)]), r"orders\[0\]: amplitude must be finite, got inf"),
        (dict(orders=[(1.0, 1.0, math.nan)]), r"orders\[0\]: phase must be finite, got nan"),
        (dict(orders=[(1.0, 1.0)]), r"orders\[0\] must be a triple \(order, amplitude, phase"),
        (dict(orders=5.0), r"orders must be a list of \(order, amplitude, phase"),
        (dict(orders=[(1.0, "big", 0.0)]), r"orders\[0\] amplitude must be a real number"),
        (dict(mean=math.nan), r"add_angle_load 'e': mean must be finite, got nan"),
        (dict(mean="x"), r"mean must be a real number, got 'x'"),
        (dict(reference="nope"), r"unknown DOF 'nope'"),
        (dict(reference="slider"), r"reference 'slider' is translational"),
        (dict(reference=3), r"reference must be a non-empty string, got 3"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    m = gc.Model()
    m.add_inertia("flywheel", J1)
    m.add_mass("slider", 1.0)
    with pytest.raises(ValueError, match=message):
        m.add_angle_load("e", "flywheel", **kwargs)
    assert m.loads == [] and "add_angle_load" not in repr(m)  # no trace


def test_bad_dofs_and_names():
    m = gc.Model()
    m.add_inertia("flywheel", J1)
    m.add_inertia("crank", 1.0)
    m.prescribe("crank", speed=1.0)
    with pytest.raises(ValueError, match="DOF 'crank' is prescribed; a load on it"):
        m.add_angle_load("e", "crank")
    with pytest.raises(ValueError, match="unknown DOF 'x'"):
        m.add_angle_load("e", "x")
    with pytest.raises(ValueError, match="name 'flywheel' is already used by a DOF"):
        m.add_angle_load("flywheel", "flywheel")
    m.add_angle_load("e", "flywheel", orders=[(1, 1, 0)])
    with pytest.raises(ValueError, match="name 'e' is already used by a load"):
        m.add_load("e", "flywheel")
    with pytest.raises(ValueError, match="carries load 'e'"):
        m.prescribe("flywheel", speed=1.0)
