"""The geometric rack mesh (Model.add_rack_mesh(geometric=True); gear_mesh.hpp): tooth
corners carry the contact off the line of action at a pair's entry and beyond the
gear's tip, and each rack tooth carries its own centre distance.

References are independent of the core's formulas: the corner relief is the Euclidean
distance from the corner to the other body's flank, found by minimizing over the
involute's parameter (scipy) and by plain vector geometry for the straight flank."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import gearcore as gc
from gearcore import gears, presets


def _geometry():
    geo = presets.dual_idler_geometry()
    return geo["idler"], geo["rack"], geo["rack_pair"]


def _mesh_model(errors=None, geometric=True, backlash=50e-6, law="elastobacklash", damping=0.0):
    idler, rack, pair = _geometry()
    m = gc.Model()
    m.add_inertia("gear", 1e-3)
    m.add_mass("rack", 1.0)
    m.add_rack_mesh(
        "mesh",
        "gear",
        pair=pair,
        rack="rack",
        stiffness=pair.rectangular_wave(),
        backlash=backlash,
        damping=damping,
        law=law,
        errors=errors,
        geometric=geometric,
    )
    return m, idler, pair


def _frame(idler, pair):
    """The line of action (base point T, unit direction n along which a counter-clockwise
    gear pushes the rack) with the gear centre at the origin and the rack's pitch line at
    y = -r; the contact's entry and tip positions on it (m from T)."""
    alpha = pair.working_pressure_angle
    r, rb = idler.pitch_radius, idler.base_radius
    n = np.array([math.cos(alpha), -math.sin(alpha)])
    pitch_point = np.array([0.0, -r])
    base_point = pitch_point - r * math.sin(alpha) * n
    l_entry = rb * (math.tan(alpha) - pair.pitch_point_phase)
    l_tip = math.sqrt(idler.tip_radius**2 - rb**2)
    return base_point, n, l_entry, l_tip


def _rotate(v, angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _entry_relief(idler, pair, u):
    """Distance from the rack's tip corner to the gear's involute, u rad of rolling
    before the corner reaches the line of action (zero flank penetration)."""
    base_point, n, l_entry, _ = _frame(idler, pair)
    r, rb = idler.pitch_radius, idler.base_radius
    corner = base_point + l_entry * n + np.array([r * u, 0.0])  # the rack rolls with it
    # Into the gear's frame at u = 0, where its involute passes through the entry point
    # with normal n: X(b) = rb m(b) + (l_entry - rb (b - b_T)) k(b), k the ccw tangent.
    local = _rotate(corner, -u)
    b_t = math.atan2(base_point[1], base_point[0])

    def involute(b):
        m = np.array([math.cos(b), math.sin(b)])
        k = np.array([-math.sin(b), math.cos(b)])
        return rb * m + (l_entry - rb * (b - b_t)) * k

    def dist2(b):
        return float(np.sum((local - involute(b)) ** 2))

    # The nearest point: a grid over the flank, then refined within one grid step.
    grid = np.linspace(b_t - 0.4, b_t + l_entry / rb, 8001)  # the involute above its base
    b0 = grid[int(np.argmin([dist2(b) for b in grid]))]
    step = grid[1] - grid[0]
    res = minimize_scalar(
        dist2, bounds=(b0 - step, b0 + step), method="bounded", options={"xatol": 1e-14}
    )
    return math.sqrt(res.fun)


def _tip_relief(idler, pair, u):
    """Distance from the gear's tip corner to the rack's straight flank, u rad past the
    instant the corner leaves the line of action."""
    base_point, n, _, l_tip = _frame(idler, pair)
    r = idler.pitch_radius
    corner = _rotate(base_point + l_tip * n, u)
    flank_point = base_point + l_tip * n + np.array([r * u, 0.0])
    return float((flank_point - corner) @ n)


def test_contact_ends_are_the_tooth_tips():
    # The profile's ends in the geometric frame: the rack's tip line and the gear's
    # tip circle on the line of action (ISO 21771's path of contact).
    m, idler, pair = _mesh_model()
    info = m.gear_mesh_info("mesh")
    _, _, l_entry, l_tip = _frame(idler, pair)
    assert l_entry + idler.base_radius * info["contact_length"] == pytest.approx(l_tip, rel=1e-12)


def test_corner_relief_matches_the_geometry():
    # Tolerance 1e-10 m (0.1 nm against reliefs of 0.1-100 µm): the bounded minimizer's
    # parameter accuracy and rounding of lengths of 40 mm.
    m, idler, pair = _mesh_model()
    info = m.gear_mesh_info("mesh")
    p, length = info["period"], info["contact_length"]
    # Entry: up to 0.1 periods, where the relief passes 0.1 mm (the nearest point of the
    # involute is still above the base circle; beyond, it is the flank's root end).
    u_entry = np.linspace(0.01, 0.1, 10) * p
    u = np.linspace(0.02, 0.2, 10) * p
    entry = m.mesh_pair_clearance("mesh", 0, -u_entry)[:, 0]
    tip = m.mesh_pair_clearance("mesh", 0, length + u)[:, 0]
    assert entry[-1] > 8e-5
    ref_entry = [_entry_relief(idler, pair, -x) for x in u_entry]
    ref_tip = [_tip_relief(idler, pair, x) for x in u]
    np.testing.assert_allclose(entry, ref_entry, rtol=0, atol=1e-10)
    np.testing.assert_allclose(tip, ref_tip, rtol=0, atol=1e-10)
    assert np.all(np.diff(entry) > 0) and np.all(np.diff(tip) > 0)  # grows off the line
    # On the line of action: no relief; continuous with zero slope at both switches.
    inside = m.mesh_pair_clearance("mesh", 0, [0.0, 0.5 * length, length])
    np.testing.assert_array_equal(inside[:, :2], 0.0)


def test_corner_relief_derivatives():
    # The core's analytic derivatives against central differences (h = 1e-5 rad:
    # truncation ~h^2 w''' ~ 1e-12 m/rad).
    m, _, _ = _mesh_model()
    info = m.gear_mesh_info("mesh")
    p, length = info["period"], info["contact_length"]
    h = 1e-5
    for s in (-0.15 * p, -0.05 * p, length + 0.05 * p, length + 0.15 * p):
        w, dw, ddw = m.mesh_pair_clearance("mesh", 0, s)
        lo, hi = m.mesh_pair_clearance("mesh", 0, [s - h, s + h])[:, 0]
        d_lo, d_hi = m.mesh_pair_clearance("mesh", 0, [s - h, s + h])[:, 1]
        assert dw == pytest.approx((hi - lo) / (2 * h), rel=1e-6, abs=1e-12)
        assert ddw == pytest.approx((d_hi - d_lo) / (2 * h), rel=1e-6, abs=1e-9)


def test_centre_distance_is_carried_per_rack_tooth():
    # A step at the joint before tooth -3: the pairs meeting teeth -3, -2, ... (pairs
    # n = 3, 2, ...; pair n meets rack tooth -n) sit further by the step, the others not;
    # their entry moves by step / (r_b sin alpha).
    _, rack, pair = _geometry()
    step = 0.1e-3
    errors = gears.RackErrors(rack.pitch).with_centre_distance_step(-3, step)
    m, idler, _ = _mesh_model(errors=errors)
    alpha = pair.working_pressure_angle
    length = m.gear_mesh_info("mesh")["contact_length"]
    mid = 0.5 * length
    for n, expected in ((-5, step), (0, step), (3, step), (4, 0.0), (9, 0.0)):
        w = m.mesh_pair_clearance("mesh", n, mid)[0]
        assert w == pytest.approx(math.sin(alpha) * expected, abs=1e-18)
    s0 = step / (idler.base_radius * math.sin(alpha))
    at_entry = m.mesh_pair_clearance("mesh", 3, [s0 - 1e-4, s0 + 1e-4])[:, 0]
    assert at_entry[0] > math.sin(alpha) * step and at_entry[1] == pytest.approx(
        math.sin(alpha) * step, abs=1e-18
    )


def test_a_displaced_tooth_excites_only_while_it_is_in_mesh():
    # The gear turns at a constant speed against a rack mass held back by a load; rack
    # tooth -3 alone sits 20 µm closer (a step at its joint, the opposite one after it).
    # Until its pair's tenancy begins (local phase -G/2) the run is the perfect rack's.
    _, rack, _ = _geometry()
    bump = gears.RackErrors(rack.pitch).with_centre_distance_step(-3, -20e-6)
    bump = bump.with_centre_distance_step(-2, 20e-6)
    runs = {}
    for name, errors in (("perfect", None), ("bump", bump)):
        m, idler, pair = _mesh_model(errors=errors, damping=2000.0)
        omega = 10.0
        m.prescribe("gear", speed=omega)
        m.set_speed("rack", idler.pitch_radius * omega)
        m.add_load("resist", "rack", mean=-200.0)
        runs[name] = (m, gc.simulate(m, t_end=0.3, dt=1e-5, rtol=1e-9))
    m, sol = runs["bump"]
    info = m.gear_mesh_info("mesh")
    p, length, slots = info["period"], info["contact_length"], info["slots"]
    gap = slots * p - length
    t = sol.t
    s = omega * t - 3 * p  # pair 3's local phase
    diff = np.abs(sol.force("mesh") - runs["perfect"][1].force("mesh"))
    before = s < -0.5 * gap
    during = (s > 0) & (s < length)
    assert before.any() and during.any()
    assert np.max(diff[before]) == 0.0
    assert np.max(diff[during]) > 5.0  # N, against a 200 N load


def _energy(sol, m):
    return (
        0.5 * m.inertia("gear") * sol.velocity("gear") ** 2
        + 0.5 * m.inertia("rack") * sol.velocity("rack") ** 2
    )


@pytest.mark.parametrize("geometric", [True, False])
def test_undamped_mesh_energy_across_flank_and_corner_switches(geometric):
    # Free gear and rack rolling at 10 rad/s, the gear 0.5 rad/s ahead: it rattles in
    # the backlash through ~10 mesh periods. Undamped, linear contact: the kinetic
    # energy in every free flight must equal the initial one. The geometric mesh's
    # constant pair stiffness and corner reliefs (with their lever arm) make it
    # conservative; the lumped mesh's stiffness jumps at the nominal ends, while a pair
    # is loaded, are not, and the check tells them apart.
    m, idler, _ = _mesh_model(geometric=geometric, law="kelvin_voigt", backlash=40e-6)
    omega = 10.0
    m.set_speed("gear", omega)
    m.set_speed("rack", idler.pitch_radius * omega)
    m.set_initial("gear", velocity=omega + 0.5)
    sol = gc.simulate(m, t_end=0.3, dt=1e-5, rtol=1e-11)
    free = sol.mode("mesh") == 0
    e = _energy(sol, m)
    change = np.max(np.abs(e[free] - e[0])) / e[0]
    impacts = int(np.sum(np.diff(free.astype(int)) < 0))
    assert impacts > 20
    if geometric:
        assert change < 1e-8
    else:
        assert change > 1e-6


def test_geometric_input_errors_name_their_argument():
    _, rack, pair = _geometry()
    m = gc.Model()
    m.add_inertia("gear", 1e-3)
    with pytest.raises(ValueError, match="geometric"):
        m.add_rack_mesh("mesh", "gear", pair=pair, stiffness=pair.rectangular_wave(), geometric=1)
    # A tooth moved towards the gear by more than the half backlash's share closes it.
    closer = gears.RackErrors(rack.pitch).with_centre_distance_step(3, -0.2e-3)
    with pytest.raises(ValueError, match="closes the backlash"):
        m.add_rack_mesh(
            "mesh",
            "gear",
            pair=pair,
            stiffness=pair.rectangular_wave(),
            backlash=50e-6,
            errors=closer,
            geometric=True,
        )
    with pytest.raises(ValueError, match="tooth_contact"):
        gc.presets.dual_idler_rack(tooth_contact="exact")
    with pytest.raises(ValueError, match="pair must be an integer"):
        _mesh_model()[0].mesh_pair_clearance("mesh", 1.5, 0.0)
