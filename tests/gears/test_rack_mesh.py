"""The rack mesh: the seed's SDOF mesh law ``M x'' + C x' + k0 x = k0 E2`` (seeds/002,
Eq. 2) against closed form, rack error profiles, a joint met when the travel speed says,
and bad input."""

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore import gears

deg = math.pi / 180
GEAR = gears.Gear(19, 8e-3, 20 * deg, 0.03)
RACK = gears.Rack(8e-3, 20 * deg, 0.03)
PAIR = gears.GearPair(GEAR, RACK)
ALPHA = PAIR.working_pressure_angle
K = PAIR.mean_mesh_stiffness()
P = PAIR.mesh_period
R = GEAR.pitch_radius
PITCH = RACK.pitch
V = 0.5  # m/s, carrier speed along the rack
M = 20.0  # kg, carrier
B = 1e-4  # m, backlash


def constant_stiffness():
    # One virtual pair per mesh period: entry and exit cancel, the mesh stiffness is K.
    return gears.PairStiffness(P, [0.0, P], [[K, 0.0, 0.0, 0.0]])


def carrier_model(*, zeta=0.1, force=2000.0, errors=None, harmonics=(), x0=None):
    """The gear prescribed at the rolling speed, the carrier (mass M) free along a fixed
    rack and pushed by ``force``: with θ imposed, δ' = cos α x' and the carrier obeys the
    SDOF law with M_eq = M / cos² α along the line of action."""
    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_mass("carrier", M)
    m.prescribe("gear", speed=-V / R)
    m.set_speed("carrier", V)
    m_eq = M / math.cos(ALPHA) ** 2
    c = 2 * zeta * math.sqrt(K * m_eq)
    off = gears.rack_mesh_phase_offset(PAIR, gear_angle=0.0, carrier_position=0.0)
    m.add_rack_mesh(
        "mesh",
        "gear",
        pair=PAIR,
        carrier="carrier",
        stiffness=constant_stiffness(),
        backlash=B,
        damping=c,
        errors=errors,
        phase_offset=off,
    )
    m.add_load("push", "carrier", mean=force, harmonics=harmonics)
    # Static equilibrium: f = F / cos α, δ = b/2 + f/k, δ = cos α x (θ on its nominal).
    x_static = (0.5 * B + force / math.cos(ALPHA) / K) / math.cos(ALPHA)
    m.set_initial("carrier", position=x_static if x0 is None else x0)
    return m, c


def test_static_offset_is_F_over_k_cos_alpha():
    # Closed form: the mesh force F/cos α, the carrier deviation (b/2 + F/(k cos α))/cos α.
    F = 2000.0
    m, _ = carrier_model(force=F, x0=0.0)  # start at zero deflection: a transient to rest
    sol = gc.simulate(m, t_end=0.05, dt=1e-5, rtol=1e-9)
    dev = sol.position("carrier")[-1] - V * sol.t[-1]
    expected = (0.5 * B + F / (K * math.cos(ALPHA))) / math.cos(ALPHA)
    # Damping ratio 0.1 at ω_n ≈ 5.4e3 rad/s: after 50 ms the transient is e^-27 of it;
    # 1e-6 relative is the solver tolerance level.
    assert dev == pytest.approx(expected, rel=1e-6)
    assert sol.force("mesh")[-1] == pytest.approx(F / math.cos(ALPHA), rel=1e-6)


@pytest.mark.parametrize("zeta", [0.05, 0.2])
def test_centre_distance_step_response_peak(zeta):
    # A centre-distance step Δa at a joint moves the drive flank by Δa sin α (the backlash
    # grows by 2 Δa sin α): a step of the SDOF's equilibrium, the damper on δ' only, so the
    # peak is 1 + exp(-ζπ/√(1-ζ²)) times the step. Δa < 0 keeps the preloaded contact
    # closed (the damper force stays below the spring's: the linear law).
    da = -0.2e-6
    errs = gears.RackErrors(PITCH).with_centre_distance_step(4, da)
    m, _ = carrier_model(zeta=zeta, errors=errs)
    t_end = 0.2
    sol = gc.simulate(m, t_end=t_end, dt=2e-6, rtol=1e-10)
    delta = math.cos(ALPHA) * (sol.position("carrier") - V * sol.t)
    t_joint = errs.joint_position(4) / V
    before = delta[sol.t < t_joint - 1e-4]
    after = delta[sol.t > t_joint]
    step = da * math.sin(ALPHA)
    assert before[-1] - before[0] == pytest.approx(0.0, abs=1e-6 * abs(step))
    overshoot = (after.min() - before[-1]) / step
    expected = 1 + math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    # The output grid (2 µs) samples the peak of a 1.2 ms period within 1e-4 relative;
    # 2e-3 covers that and the solver tolerance.
    assert overshoot == pytest.approx(expected, rel=2e-3)
    # Settles at the new equilibrium: one step further (the step is 68 pm; the default
    # absolute tolerance of the carrier, about 1e-11 m, limits this to ~1e-3 of it).
    assert (after[-1] - before[-1]) / step == pytest.approx(1.0, rel=2e-3)


def test_harmonic_response_amplitude_and_phase():
    # F0 cos(ωt) on the carrier: X = F0/(k cos² α) / √((1 − r²)² + (2ζr)²) (a single-DOF
    # oscillator on the line of action, k_x = k cos² α).
    zeta, F0 = 0.1, 200.0
    wn = math.sqrt(K * math.cos(ALPHA) ** 2 / M)
    for ratio in (0.6, 1.4):
        w = ratio * wn
        m, _ = carrier_model(zeta=zeta, harmonics=[(w, F0, 0.0)])
        period = 2 * math.pi / w
        dt = period / 200
        n_per = 40
        t_end = round(n_per * period / dt) * dt
        sol = gc.simulate(m, t_end=t_end, dt=dt, rtol=1e-10)
        dev = sol.position("carrier") - V * sol.t
        tail = sol.t > t_end - 5 * period  # the transient (e^-ζωt) is gone by then
        amp = 0.5 * (dev[tail].max() - dev[tail].min())
        X = (
            F0
            / (K * math.cos(ALPHA) ** 2)
            / math.sqrt((1 - ratio**2) ** 2 + (2 * zeta * ratio) ** 2)
        )
        # 200 samples per period catch the extremes within 1.3e-4 relative.
        assert amp == pytest.approx(X, rel=1e-3)


def test_joint_met_once_at_the_predicted_time():
    # A centre-distance step at the joint before tooth 6 is one event surface; the
    # carrier's centre reaches it at t = ξ_joint / v, where the mesh force jumps by
    # −k sin α Δa (the carrier cannot move instantly).
    da = 1e-6
    errs = gears.RackErrors(PITCH).with_centre_distance_step(6, da)
    m, _ = carrier_model(errors=errs)
    info = m.gear_mesh_info("mesh")
    assert len(info["offset_jumps"]) == 1
    dt = 1e-6
    sol = gc.simulate(m, t_end=0.5, dt=dt, rtol=1e-9)
    f = sol.force("mesh")
    jumps = np.flatnonzero(np.abs(np.diff(f)) > 0.5 * K * math.sin(ALPHA) * da)
    assert len(jumps) == 1  # once per pass
    t_pred = errs.joint_position(6) / V
    assert sol.t[jumps[0]] <= t_pred <= sol.t[jumps[0] + 1]
    assert f[jumps[0] + 1] - f[jumps[0]] == pytest.approx(-K * math.sin(ALPHA) * da, rel=2e-2)
    # Before and after: static, the same force (the carrier settles one step further).
    assert f[-1] == pytest.approx(f[0], rel=1e-5)
    assert sol.stats["reinitializations"] >= 1


def test_pitch_error_is_cos_alpha_P_per_tooth():
    # A pitch gap g before tooth 5: teeth from 5 on sit g further along; while the pair
    # of tooth 5 and beyond carries, the drive flank has moved g cos α: with the carrier
    # held the force drops by k g cos α (pure spring, no damper on the error).
    g = 0.5e-6
    errs = gears.RackErrors(PITCH).with_pitch_gap(5, g)
    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_mass("carrier", M)
    m.prescribe("gear", speed=-V / R)
    m.prescribe("carrier", speed=V, position=(0.5 * B + 5e-6) / math.cos(ALPHA))
    m.add_mass("probe", 1.0)  # the solver needs a state: an idle oscillator
    m.add_spring("probe_spring", "probe", stiffness=1.0)
    off = gears.rack_mesh_phase_offset(PAIR, 0.0, 0.0)
    m.add_rack_mesh(
        "mesh",
        "gear",
        pair=PAIR,
        carrier="carrier",
        stiffness=constant_stiffness(),
        backlash=B,
        damping=1e3,
        errors=errs,
        phase_offset=off,
    )
    sol = gc.simulate(m, t_end=0.4, dt=1e-4)
    f = sol.force("mesh")
    early = f[sol.t < 3 * PITCH / V]
    late = f[sol.t > 7 * PITCH / V]
    assert early == pytest.approx(K * 5e-6, rel=1e-9)
    assert late == pytest.approx(K * (5e-6 - g * math.cos(ALPHA)), rel=1e-9)


def test_error_profiles_reproduce_exactly():
    a = gears.RackErrors(PITCH).with_random_pitch(10, 20, 5e-6, seed=7)
    b = gears.RackErrors(PITCH).with_random_pitch(10, 20, 5e-6, seed=7)
    c = gears.RackErrors(PITCH).with_random_pitch(10, 20, 5e-6, seed=8)
    assert a == b and a != c
    assert list(a.pitch_deviations) == list(range(10, 30))
    expected = np.random.default_rng(7).uniform(-5e-6, 5e-6, 20)
    np.testing.assert_array_equal(list(a.pitch_deviations.values()), expected)
    # Cumulative: P_j is the sum of the deviations up to j, 0 before, the total after.
    j = np.arange(5, 40)
    P_j = a.tooth_position(j)
    assert P_j[0] == 0.0
    np.testing.assert_allclose(P_j[j >= 29], expected.sum(), rtol=0, atol=1e-18)
    np.testing.assert_allclose(P_j[(j >= 10) & (j < 30)], np.cumsum(expected), rtol=0, atol=1e-18)
    # A gap spreading to the neighbours: g at the joint, spread[k] g on each side.
    gap = gears.RackErrors(PITCH).with_pitch_gap(20, 1e-4, spread=(0.5, 0.25))
    assert gap.pitch_deviations == {18: 0.25e-4, 19: 0.5e-4, 20: 1e-4, 21: 0.5e-4, 22: 0.25e-4}
    # Centre distance: a step from its joint on, a smoothstep drift between its teeth.
    cd = (
        gears.RackErrors(PITCH)
        .with_centre_distance_step(8, 3e-5)
        .with_centre_distance_drift(20, 30, -2e-5)
    )
    xs = np.array([7.4, 7.6, 19.0, 25.0, 31.0]) * PITCH
    np.testing.assert_allclose(cd.centre_distance(xs), [0.0, 3e-5, 3e-5, 2e-5, 1e-5], rtol=1e-12)
    assert cd.centre_knots() == pytest.approx([7.5 * PITCH, 20 * PITCH, 30 * PITCH])


def test_mesh_offset_is_two_sin_alpha_delta_a_at_the_contact_position():
    cd = (
        gears.RackErrors(PITCH)
        .with_centre_distance_step(8, 3e-5)
        .with_centre_distance_drift(20, 30, -2e-5)
    )
    m, _ = carrier_model(errors=cd)
    off = gears.rack_mesh_phase_offset(PAIR, 0.0, 0.0)
    xi = np.linspace(0.0, 40 * PITCH, 401) + 1e-7  # off the joint itself
    phi = PAIR.pitch_point_phase - xi / R  # ξ = −r (φ − s_P)
    got = m.rack_mesh_offset("mesh", phi)
    np.testing.assert_allclose(
        got, 2 * math.sin(ALPHA) * cd.centre_distance(xi), rtol=1e-9, atol=1e-15
    )
    assert off == pytest.approx(PAIR.pitch_point_phase)


def test_rack_stiffness_iso_has_no_rack_teeth_term():
    # ISO 6336-1 Eq. 73 with 1/z_n2 = 0, x_2 = 0 (mm·µm/N).
    c = gears.stiffness._ISO_C
    zn1, x1 = GEAR.virtual_teeth, 0.0
    q = c[0] + c[1] / zn1 + c[3] * x1 + c[4] * x1 / zn1 + c[7] * x1**2
    assert PAIR.theoretical_single_stiffness() == pytest.approx(1e9 / q, rel=1e-12)


def test_bad_input():
    with pytest.raises(ValueError, match="pitch must be positive"):
        gears.RackErrors(-PITCH)
    with pytest.raises(ValueError, match="exceeds the limit"):
        gears.RackErrors(PITCH).with_pitch_gap(3, 0.1 * PITCH)
    with pytest.raises(ValueError, match="beyond the limit"):
        gears.RackErrors(PITCH).with_centre_distance_step(3, 0.06 * PITCH)
    with pytest.raises(ValueError, match="cumulative"):
        gears.RackErrors(PITCH).with_pitch_deviations({j: 0.04 * PITCH for j in range(4)})
    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_mass("carrier", M)
    m.add_inertia("wheel", 0.01)
    with pytest.raises(ValueError, match="closes the backlash"):
        m.add_rack_mesh(
            "mesh",
            "gear",
            pair=PAIR,
            carrier="carrier",
            backlash=1e-5,
            errors=gears.RackErrors(PITCH).with_centre_distance_step(2, -1e-4),
        )
    with pytest.raises(ValueError, match="must be the rack's pitch"):
        m.add_rack_mesh(
            "mesh", "gear", pair=PAIR, carrier="carrier", errors=gears.RackErrors(1.01 * PITCH)
        )
    with pytest.raises(ValueError, match="translational"):
        m.add_rack_mesh("mesh", "gear", pair=PAIR, carrier="wheel")
    with pytest.raises(ValueError, match="distinct"):
        m.add_rack_mesh("mesh", "gear", pair=PAIR, carrier="gear")
    with pytest.raises(ValueError, match="rotational"):
        m.add_rack_mesh("mesh", "carrier", pair=PAIR)
    with pytest.raises(ValueError, match="with a Rack"):
        m.add_rack_mesh("mesh", "gear", pair=gears.GearPair(GEAR, GEAR))
    with pytest.raises(ValueError, match="integer"):
        gears.RackErrors(PITCH).with_pitch_gap(2.5, 1e-6)


def test_offline_contact_geometry_by_hand():
    # Δ = 0: contact starts at N1 on the line of action, where the tip line
    # y = −r + h_a m crosses it; γ = α there and the action is conjugate (Δv = 0).
    o = gears.offline_contact(PAIR, 0.0, speed=V)
    y_t = -R + 8e-3
    x_n1 = -(R - abs(y_t)) / math.tan(ALPHA)  # the line of action through (0, −r), slope −tan α
    assert o["N1"] == pytest.approx((x_n1, y_t), abs=1e-15)
    assert o["P"] == pytest.approx(o["N1"], abs=1e-12)
    assert o["engagement_angle"] == pytest.approx(ALPHA, abs=1e-12)
    assert o["delta_v"] == pytest.approx(0.0, abs=1e-12)
    prev = 0.0
    for shift in (1e-6, 1e-5, 1e-4):
        o = gears.offline_contact(PAIR, shift, speed=V)
        px, py = o["P"]
        assert py == pytest.approx(y_t, abs=1e-15)  # on the rack's tip line, before N1
        assert px < x_n1
        # On the involute: |OP|² = r_b² + σ² (σ the roll length), off the line of action.
        assert o["radius_P"] ** 2 == pytest.approx(
            GEAR.base_radius**2 + o["roll_length"] ** 2, rel=1e-12
        )
        # Eq. 3 (γ = π − atan(OK/KP) − asin(OQ/OP)) equals the angle from the vectors.
        assert o["engagement_angle"] == pytest.approx(o["normal_angle"], abs=1e-9)
        # Δv by hand: the flank normal n_P at angle γ below +x, ω × OP − v.
        w = V / R
        n_p = (math.cos(o["normal_angle"]), -math.sin(o["normal_angle"]))
        dv = n_p[0] * (-w * py - V) + n_p[1] * (w * px)
        assert o["delta_v"] == pytest.approx(dv, rel=1e-9)
        assert o["delta_v"] > prev  # grows with the shift
        prev = o["delta_v"]
    with pytest.raises(ValueError, match="shift"):
        gears.offline_contact(PAIR, -1e-6)


def test_moving_rack_dof_static_force():
    # The rack as the moving member (gear centre fixed): δ = r_b θ − cos α x_rack; the
    # rack held back by F needs the mesh force F / cos α (exact static start, 1e-6: the
    # solver tolerance).
    F = 1500.0
    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_mass("rack", 30.0)
    m.prescribe("gear", speed=V / R)
    m.set_speed("rack", V)
    m.add_rack_mesh(
        "mesh",
        "gear",
        pair=PAIR,
        rack="rack",
        stiffness=constant_stiffness(),
        backlash=B,
        damping=2e3,
    )
    m.add_load("hold", "rack", mean=-F)
    m.set_initial("rack", position=-(0.5 * B + F / math.cos(ALPHA) / K) / math.cos(ALPHA))
    sol = gc.simulate(m, t_end=0.05, dt=1e-4)
    np.testing.assert_allclose(sol.force("mesh"), F / math.cos(ALPHA), rtol=1e-6)
    np.testing.assert_allclose(sol.velocity("rack"), V, rtol=1e-9)


def test_offset_event_logic_at_several_tolerances():
    # The joint's event against a tight reference: loose tolerances locate the same jump
    # and reach the same response (peak and final deflection within 1e-3 of the step;
    # rtol 1e-6 is CVODE's loosest usable setting here).
    da = -0.2e-6
    errs = gears.RackErrors(PITCH).with_centre_distance_step(4, da)
    out = {}
    for rtol in (1e-6, 1e-8, 1e-11):
        m, _ = carrier_model(zeta=0.1, errors=errs)
        sol = gc.simulate(m, t_end=0.1, dt=2e-6, rtol=rtol)
        d = math.cos(ALPHA) * (sol.position("carrier") - V * sol.t)
        out[rtol] = (d.min(), d[-1])
    step = abs(da * math.sin(ALPHA))
    ref = out[1e-11]
    for rtol in (1e-6, 1e-8):
        assert out[rtol][0] == pytest.approx(ref[0], abs=1e-3 * step)
        assert out[rtol][1] == pytest.approx(ref[1], abs=1e-3 * step)
