"""The geometric gear mesh (Model.add_gear_mesh(geometric=True); gear_mesh.hpp): before a
pair's entry the gear's tip corner against the pinion's involute, beyond the pinion's tip
its tip corner against the gear's involute, with the corners' lever arm.

The references are independent of the core's involute parameter: the Euclidean distance
from the corner to an explicitly drawn involute, minimized over its roll angle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import gearcore as gc
from gearcore import gears

DEG = math.pi / 180


def _pair():
    return gears.GearPair(
        gears.Gear(20, 3e-3, 20 * DEG, 0.02), gears.Gear(31, 3e-3, 20 * DEG, 0.02)
    )


def _model(geometric=True, law="elastobacklash", backlash=1e-4, free_pinion=False):
    pair = _pair()
    m = gc.Model()
    m.add_inertia("pinion", 1e-4)
    m.add_inertia("wheel", 4e-4)
    m.add_gear_mesh(
        "mesh",
        "pinion",
        "wheel",
        pair=pair,
        stiffness=pair.rectangular_wave(),
        backlash=backlash,
        law=law,
        geometric=geometric,
    )
    return m, pair


def _frame(pair):
    """The pinion's centre at the origin, its base tangency point T1 = (r_b1, 0), the line
    of action along +y (a counter-clockwise pinion drives along it), the wheel's centre;
    the entry and the pinion tip's positions on the line from T1."""
    rb1, rb2 = pair.base_radii
    alpha = pair.working_pressure_angle
    t12 = pair.centre_distance * math.sin(alpha)
    o2 = np.array([rb1 + rb2, t12])
    ra2 = pair.gear.tip_radius
    l_start = t12 - math.sqrt(ra2**2 - rb2**2)
    l_end = math.sqrt(pair.pinion.tip_radius**2 - rb1**2)
    return rb1, rb2, t12, o2, l_start, l_end


def _rot(v, a):
    c, s = math.cos(a), math.sin(a)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _distance_to_involute(point, rb, l0):
    """Distance from `point` to the involute X(b) = rb m(b) + (l0 - rb b) k(b) of a base
    circle at the origin (k the counter-clockwise tangent; it passes (rb, l0) with normal
    +y), over the part above the base circle."""

    def dist2(b):
        x = rb * np.array([math.cos(b), math.sin(b)]) + (l0 - rb * b) * np.array(
            [-math.sin(b), math.cos(b)]
        )
        return float(np.sum((point - x) ** 2))

    grid = np.linspace(-0.4, l0 / rb, 8001)
    b0 = grid[int(np.argmin([dist2(b) for b in grid]))]
    h = grid[1] - grid[0]
    res = minimize_scalar(
        dist2, bounds=(b0 - h, b0 + h), method="bounded", options={"xatol": 1e-14}
    )
    return math.sqrt(res.fun)


def _entry_relief(pair, u):
    # The wheel's tip corner, on the line of action at l_start when u = 0, turned clockwise
    # about the wheel's centre by (r_b1/r_b2) u; the pinion turned by u.
    rb1, rb2, _, o2, l_start, _ = _frame(pair)
    q0 = np.array([rb1, l_start])
    q = o2 + _rot(q0 - o2, -rb1 / rb2 * u)
    return _distance_to_involute(_rot(q, -u), rb1, l_start)


def _tip_relief(pair, u):
    # The pinion's tip corner turned by u; the wheel's involute through the tip's contact
    # point, in the wheel's frame turned by pi (its tangency point at (r_b2, 0)).
    rb1, rb2, t12, o2, _, l_end = _frame(pair)
    k = _rot(np.array([rb1, l_end]), u)
    k_wheel = _rot(o2 - k, rb1 / rb2 * u)  # undo the wheel's clockwise turn
    return _distance_to_involute(k_wheel, rb2, t12 - l_end)


def test_contact_ends_are_the_tips():
    m, pair = _model()
    info = m.gear_mesh_info("mesh")
    rb1, _, _, _, l_start, l_end = _frame(pair)
    assert l_start + rb1 * info["contact_length"] == pytest.approx(l_end, rel=1e-12)


def test_corner_reliefs_match_the_geometry():
    # 1e-10 m: the minimizer's accuracy on lengths of 30-50 mm (reliefs 0.1-100 µm).
    m, pair = _model()
    info = m.gear_mesh_info("mesh")
    p, length = info["period"], info["contact_length"]
    u = np.linspace(0.01, 0.1, 10) * p
    entry = m.mesh_pair_clearance("mesh", 0, -u)[:, 0]
    tip = m.mesh_pair_clearance("mesh", 0, length + u)[:, 0]
    np.testing.assert_allclose(entry, [_entry_relief(pair, -x) for x in u], rtol=0, atol=1e-10)
    np.testing.assert_allclose(tip, [_tip_relief(pair, x) for x in u], rtol=0, atol=1e-10)
    assert np.all(np.diff(entry) > 0) and np.all(np.diff(tip) > 0)
    assert entry[-1] > 2e-5 and tip[-1] > 2e-5
    h = 1e-6
    for s in (-0.05 * p, length + 0.05 * p):
        w, dw, ddw = m.mesh_pair_clearance("mesh", 3, s)
        lo, hi = m.mesh_pair_clearance("mesh", 3, [s - h, s + h])
        assert dw == pytest.approx((hi[0] - lo[0]) / (2 * h), rel=1e-6)
        assert ddw == pytest.approx((hi[1] - lo[1]) / (2 * h), rel=1e-5)


def test_a_gear_pair_needs_its_pair_for_geometry():
    pair = _pair()
    m = gc.Model()
    m.add_inertia("pinion", 1e-4)
    m.add_inertia("wheel", 4e-4)
    with pytest.raises(ValueError, match="geometric tooth ends need pair"):
        m.add_gear_mesh(
            "mesh",
            "pinion",
            "wheel",
            base_radii=pair.base_radii,
            teeth=(20, 31),
            stiffness=pair.rectangular_wave(),
            geometric=True,
        )


@pytest.mark.parametrize("geometric", [True, False])
def test_undamped_gear_pair_energy_across_flank_and_corner_switches(geometric):
    # Both gears free, rolling at 50 rad/s with the pinion 1 rad/s ahead: it rattles in a
    # 20 µm backlash through ~50 mesh periods (~440 impacts). The geometric mesh conserves
    # the kinetic energy of the free flights (measured 2e-10); the lumped one's stiffness
    # jumps under load do not (9e-5).
    m, pair = _model(geometric=geometric, law="kelvin_voigt", backlash=20e-6)
    w = 50.0
    m.set_speed("pinion", w)
    m.set_speed("wheel", w * 20 / 31)
    m.set_initial("pinion", velocity=w + 1.0)
    sol = gc.simulate(m, t_end=0.3, dt=1e-5, rtol=1e-11)
    free = sol.mode("mesh") == 0
    e = 0.5 * 1e-4 * sol.velocity("pinion") ** 2 + 0.5 * 4e-4 * sol.velocity("wheel") ** 2
    change = np.max(np.abs(e[free] - e[0])) / e[0]
    assert int(np.sum(np.diff(free.astype(int)) < 0)) > 200
    if geometric:
        assert change < 1e-8
    else:
        assert change > 1e-6
