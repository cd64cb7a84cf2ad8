"""A 4-DOF driveline chain and the R1 rattle case's exact RMS against
scipy.integrate.solve_ivp on the same equations.

The scipy side is written independently in absolute coordinates (no nominal motion), so
it also checks the deviation-coordinate bookkeeping of the engine.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

import gearcore as gc
from gearcore.testing import rattle_rhs

J = [0.0707, 0.0047, 0.002, 5e-4]  # kg m^2
K = [11.459, 3e3, 800.0]  # N m/rad
C = [0.05, 0.2, 0.1]  # N m s/rad
RATIO = (0.030, 0.045)  # gear arms between DOF 2 and 3, m
W0 = 83.7758  # rad/s
T_DRIVE = (5.0, 167.55, 0.4)  # amplitude N m, omega rad/s, phase rad
DRAG = (1e-4, 0.05, 0.5)  # viscous, coulomb, coulomb speed


def gearcore_model():
    m = gc.Model()
    for i, j in enumerate(J):
        m.add_inertia(f"j{i}", j)
    speeds = [W0, W0, W0, W0 * RATIO[0] / RATIO[1]]
    for i, w in enumerate(speeds):
        m.set_speed(f"j{i}", w)
    m.add_spring("k0", "j0", "j1", stiffness=K[0], damping=C[0])
    m.add_spring("k1", "j1", "j2", stiffness=K[1], damping=C[1])
    m.add_spring(
        "mesh", "j2", "j3", stiffness=K[2] / RATIO[0] ** 2, damping=C[2] / RATIO[0] ** 2, arms=RATIO
    )
    m.add_drag("drag", "j3", viscous=DRAG[0], coulomb=DRAG[1], coulomb_speed=DRAG[2])
    amp, om, ph = T_DRIVE
    m.add_load("engine", "j0", mean=0.05, harmonics=[(om, amp, ph)])
    m.set_initial("j1", velocity=W0 + 0.5)
    return m


def scipy_rhs(t, y):
    q, w = y[:4], y[4:]
    amp, om, ph = T_DRIVE
    tq = np.zeros(4)
    tq[0] = 0.05 + amp * math.cos(om * t + ph)
    f0 = K[0] * (q[0] - q[1]) + C[0] * (w[0] - w[1])
    f1 = K[1] * (q[1] - q[2]) + C[1] * (w[1] - w[2])
    kb, cb = K[2] / RATIO[0] ** 2, C[2] / RATIO[0] ** 2
    d = RATIO[0] * q[2] - RATIO[1] * q[3]
    dd = RATIO[0] * w[2] - RATIO[1] * w[3]
    fm = kb * d + cb * dd
    fd = DRAG[0] * w[3] + DRAG[1] * math.tanh(w[3] / DRAG[2])
    tq[0] -= f0
    tq[1] += f0 - f1
    tq[2] += f1 - RATIO[0] * fm
    tq[3] += RATIO[1] * fm - fd
    return np.concatenate([w, tq / np.array(J)])


def test_chain_matches_solve_ivp():
    sol = gc.simulate(gearcore_model(), t_end=0.5, dt=1e-3, rtol=1e-10)
    y0 = np.zeros(8)
    y0[4:] = [W0, W0 + 0.5, W0, W0 * RATIO[0] / RATIO[1]]
    ref = solve_ivp(scipy_rhs, (0, 0.5), y0, method="DOP853", t_eval=sol.t, rtol=1e-12, atol=1e-12)
    assert ref.success
    for i in range(4):
        # Angles reach ~40 rad; both solvers run at rtol <= 1e-10, so 1e-8 rad absolute
        # (2.5e-10 relative) separates real differences from integration error.
        np.testing.assert_allclose(sol.position(f"j{i}"), ref.y[i], rtol=0, atol=1e-8)
        np.testing.assert_allclose(sol.velocity(f"j{i}"), ref.y[4 + i], rtol=0, atol=1e-6)
    # Accelerations: the model's own right-hand side at the samples.
    acc = np.array([scipy_rhs(t, ref.y[:, k])[4:] for k, t in enumerate(sol.t)]).T
    for i in range(4):
        np.testing.assert_allclose(
            sol.acceleration(f"j{i}"), acc[i], rtol=0, atol=1e-5 * np.max(np.abs(acc[i])) + 1e-6
        )


def test_exact_rms_matches_a_scipy_quadrature_state():
    """R1's exact RMS against an independent implementation: the same equations in
    scalar Python (gearcore.testing) with the squared accelerations appended as
    two quadrature states, integrated by DOP853 at rtol 1e-10 through every contact. At
    rtol 1e-10 both agree to ~1e-6 (measured 5e-7 and 8e-7 over 0.1..0.3 s); 1e-5 leaves
    room for scipy's own error. R1 is not chaotic, so the runs are comparable pointwise."""
    model = gc.presets.rattle_benchmark("R1")
    rhs, _ = rattle_rhs("R1")

    def with_squares(t, y):
        d = rhs(t, y[:4])
        return d + [d[2] ** 2, d[3] ** 2]

    t_end, window = 0.2, (0.05, 0.2)
    ref = solve_ivp(
        with_squares,
        (0.0, t_end),
        [0.0] * 6,
        method="DOP853",
        rtol=1e-10,
        atol=1e-14,
        max_step=gc._core.default_max_step(model._core),
        t_eval=window,
    )
    assert ref.success
    expected = np.sqrt((ref.y[4:, 1] - ref.y[4:, 0]) / (window[1] - window[0]))
    sol = gc.simulate(model, t_end, 1e-4, rtol=1e-10)
    got = [sol.rms("input", window=window), sol.rms("loose", window=window)]
    np.testing.assert_allclose(got, expected, rtol=1e-5)
    assert expected[1] > 100.0  # the loose gear's impacts are in it
