"""The rack mesh built in C++ (``gearcore._core.RackMeshSpec``, ``Model.add_rack_mesh``,
which ``gearcore.Model.add_rack_mesh`` calls) against the Python assembly it replaced
(kept here as a fixed reference, ``_add_fitted``: the per-pair errors as explicit arrays
and the centre-distance cubics fitted by a 4 x 4 Vandermonde solve, through the
``add_mesh`` binding).

The C++ core computes the cubics in closed form. Where the centre distance is constant
on a piece both give the same numbers, so a rack without drifts simulates bit for bit
alike; inside a drift's smoothstep ramp the fit carries its round-off (measured below,
about 1e-14 of the piece), and the runs then differ by the integrator's own error, not
by that round-off (see ``test_drifts_differ_by_less_than_the_runs_own_error``).

Model B is built with the public Python API. Model A has the same records, its compiled
network rebuilt with the mesh assembled the old way. The closed form's own accuracy is
checked in cpp/tests/test_rack_mesh.cpp against a long-double reference.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore import _core, gears, limits
from gearcore.model import assemble

deg = math.pi / 180
# The seed's rack drive (seeds/002): module 8, 20 deg, a 19-tooth gear.
GEAR = gears.Gear(19, 8e-3, 20 * deg, 0.03)
RACK = gears.Rack(8e-3, 20 * deg, 0.03)
PAIR = gears.GearPair(GEAR, RACK)
ALPHA = PAIR.working_pressure_angle
PITCH = RACK.pitch
R = GEAR.pitch_radius
V = 0.5  # m/s along the rack
B = 1e-4  # m, backlash
PUSH = 2000.0  # N on the carrier
J0 = 2  # the rack tooth of pair 0
XI0 = -3 * PITCH  # the gear centre on the rack at t = 0
T_END = 0.5  # s: ten pitches, every error below


def seed_errors(drifts: bool = True) -> gears.RackErrors:
    """Every kind of rack error near pair 0: a pitch gap spread to its neighbours, random
    pitch, centre-distance steps inside and outside two overlapping drifts."""
    errs = (
        gears.RackErrors(PITCH)
        .with_pitch_gap(3, 2e-5, spread=(0.5,))
        .with_random_pitch(5, 4, 3e-6, seed=7)
        .with_centre_distance_step(2, 5e-6)
        .with_centre_distance_step(5, -4e-6)
        .with_centre_distance_step(-2, 3e-6)
    )
    if drifts:
        errs = errs.with_centre_distance_drift(0, 3, -8e-6).with_centre_distance_drift(2, 6, 1.1e-5)
    return errs


def base_model() -> gc.Model:
    """The gear rolling at V along a rack on a stiff guide; the carrier pushed after it,
    the gear centre's approach on a guide, a slider in the deflection."""
    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_mass("rack", 30.0)
    m.add_mass("carrier", 20.0)
    m.add_mass("normal", 5.0)
    m.add_mass("slider", 2.0)
    m.prescribe("gear", speed=-V / R)
    m.set_speed("carrier", V)
    m.add_spring("rack_guide", "rack", stiffness=5e8, damping=2e3)
    m.add_spring("normal_guide", "normal", stiffness=5e8, damping=2e3)
    m.add_spring("slider_spring", "slider", stiffness=1e6, damping=50.0)
    m.add_load("push", "carrier", mean=PUSH)
    k = PAIR.mean_mesh_stiffness()
    ca = math.cos(ALPHA)
    m.set_initial("carrier", position=(0.5 * B + PUSH / (ca * k)) / ca)
    return m


PHASE_OFFSET = gears.rack_mesh_phase_offset(
    PAIR, gear_angle=0.0, carrier_position=XI0, rack_tooth=J0
)
DAMPING = 2e3


def python_path(errors: gears.RackErrors | None) -> gc.Model:
    m = base_model()
    m.add_rack_mesh(
        "mesh",
        "gear",
        pair=PAIR,
        rack="rack",
        carrier="carrier",
        normal="normal",
        backlash=B,
        damping=DAMPING,
        phase_offset=PHASE_OFFSET,
        rack_tooth=J0,
        errors=errors,
        extra_terms=[("slider", 0.1)],
    )
    return m


def spec_for(errors: gears.RackErrors | None) -> _core.RackMeshSpec:
    """The same mesh, described physically."""
    prof = PAIR.rectangular_wave()  # the Python path's default stiffness
    return _core.RackMeshSpec(
        base_radius=GEAR.base_radius,
        pitch_radius=R,
        teeth=GEAR.teeth,
        pressure_angle=ALPHA,
        rack_pitch=PITCH,
        pitch_point_phase=PAIR.pitch_point_phase,
        face_width=PAIR.face_width,
        profile=_core.PairProfile(
            knots=prof.knots.tolist(), stiffness=prof.stiffness.tolist(), error=prof.error.tolist()
        ),
        backlash=B,
        damping=DAMPING,
        phase_offset=PHASE_OFFSET,
        rack_tooth=J0,
        pitch_deviations=[] if errors is None else list(errors.pitch_deviations.items()),
        centre_steps=[] if errors is None else list(errors.centre_steps),
        centre_drifts=[] if errors is None else list(errors.centre_drifts),
        rack="rack",
        carrier="carrier",
        normal="normal",
        extra_terms=[("slider", 0.1)],
    )


def core_path(errors: gears.RackErrors | None) -> gc.Model:
    """The public API: Model.add_rack_mesh, through the C++ RackMeshSpec."""
    m = python_path(errors)
    # The same network as the binding built directly from spec_for (the test's own
    # description of the fields).
    direct = base_model()
    direct._core.add_rack_mesh("mesh", "gear", spec_for(errors))
    assert direct._core.gear_mesh_offset_cubics("mesh") == m._core.gear_mesh_offset_cubics("mesh")
    return m


def fitted_path(errors: gears.RackErrors | None) -> gc.Model:
    """The same records; the compiled network rebuilt with the old Python assembly of the
    mesh (it is added last, so every element keeps its index)."""
    m = python_path(errors)
    core = assemble.build([r for r in m.specs if r.name != "mesh"])
    _add_fitted(core, m.spec("mesh"))
    m._core = core
    return m


def _add_fitted(core, e) -> None:
    """The rack mesh as gearcore's Python side assembled it before the C++ core took it
    over: per-pair errors as explicit arrays, each centre-distance cubic fitted by a 4 x 4
    Vandermonde solve through four points of its piece (kept here as the reference)."""

    if assemble._dof_kind(core, e.gear) != "rotational":
        raise ValueError(f"gear {e.gear!r} must be a rotational DOF (add_inertia)")
    for what in ("rack", "carrier", "normal"):
        dof = getattr(e, what)
        if dof is not None and assemble._dof_kind(core, dof) != "translational":
            raise ValueError(f"{what} {dof!r} must be a translational DOF (add_mass)")
    pair = e.pair
    alpha = pair.working_pressure_angle
    ca, sa = math.cos(alpha), math.sin(alpha)
    z = pair.pinion.teeth
    r = pair.pinion.pitch_radius
    assert isinstance(pair.gear, gears.Rack)  # the record checks pair.is_rack
    pitch = pair.gear.pitch
    prof = assemble._profile(e, z, "gear")
    j0 = e.rack_tooth
    rack_errors: list[float] = []
    first = 0
    off_knots: list[float] = []
    off_e: list[list[float]] = []
    off_b: list[list[float]] = []
    errors = e.errors
    if errors is not None:
        span = errors.deviated_teeth
        if span is not None and span[1] - span[0] + 3 > limits.get().max_teeth:
            # One error per rack tooth from the first to the last deviated one: two
            # deviations a billion teeth apart would be 8 GB.
            raise limits.refuse(
                f"errors: the deviated rack teeth {span[0]}..{span[1]}",
                span[1] - span[0] + 3,
                "max_teeth",
                " teeth",
            )
        if span is not None:
            teeth = np.arange(span[1] + 1, span[0] - 2, -1)  # pairs n ascending
            first = j0 - int(teeth[0])
            rack_errors = (ca * errors.tooth_position(teeth)).tolist()
        s_p = pair.pitch_point_phase
        xk = errors.centre_knots()
        if xk:
            phis = sorted(s_p + (j0 * pitch - x) / r for x in xk)
            p = prof.period
            off_knots = [phis[0] - p] + phis + [phis[-1] + p]
            for lo, hi in zip(off_knots[:-1], off_knots[1:]):
                h = hi - lo
                u = h * np.array([0.1, 0.4, 0.7, 0.95])
                xi = j0 * pitch - r * (lo + u - s_p)
                vals = 2.0 * sa * errors.centre_distance(xi)
                coef = np.linalg.solve(np.vander(u, 4, increasing=True), vals)
                off_b.append([float(c) for c in coef])
                off_e.append([0.0, 0.0, 0.0, 0.0])
    used = [d for d in (e.gear, e.rack, e.carrier, e.normal) if d is not None]
    terms = [(d, c) for d, c in ((e.rack, -ca), (e.carrier, ca), (e.normal, sa)) if d is not None]
    extra = assemble._mesh_terms(core, e.extra_terms, "extra_terms", list(used))
    spec = _core.GearMeshSpec(
        base_radius_pinion=pair.pinion.base_radius,
        teeth_pinion=z,
        teeth_gear=1,
        profile=_core.PairProfile(
            knots=[float(v) for v in prof.knots],
            stiffness=prof.stiffness.tolist(),
            error=prof.error.tolist(),
        ),
        backlash=e.backlash,
        damping=e.damping,
        law=e.law,
        phase_offset=e.phase_offset,
        rack=True,
        rack_errors=rack_errors,
        rack_first_tooth=first,
        offset=_core.MeshOffset(knots=off_knots, error=off_e, backlash=off_b),
        face_width=pair.face_width,
        error_in_damping=e.error_in_damping,
        jump_threshold=e.jump_threshold,
        jump_width=e.jump_width,
    )
    core.add_mesh(e.name, e.gear, "", spec, terms + extra)


DOFS = ("rack", "carrier", "normal", "slider")


def signals(sol) -> dict[str, np.ndarray]:
    out = {f"position {d}": sol.position(d) for d in DOFS}
    out.update({f"velocity {d}": sol.velocity(d) for d in DOFS})
    out["force mesh"] = sol.force("mesh")
    return out


# -- the spec ---------------------------------------------------------------------------
def test_spec_fields_are_keyword_constructible_and_settable():
    s = _core.RackMeshSpec()
    # The core's defaults.
    assert (s.law, s.jump_threshold, s.jump_width, s.max_teeth) == (
        "elastobacklash",
        0.05,
        0.02,
        100000,
    )
    assert (s.rack, s.carrier, s.normal, s.rack_tooth, s.error_in_damping) == ("", "", "", 0, False)
    assert s.pitch_deviations == [] and s.centre_steps == [] and s.extra_terms == []
    s = spec_for(seed_errors())
    assert s.teeth == 19 and s.pitch_radius == R and s.rack_pitch == PITCH
    assert s.pitch_deviations == list(seed_errors().pitch_deviations.items())
    assert s.centre_drifts == [(0.0, 3 * PITCH, -8e-6), (2 * PITCH, 6 * PITCH, 1.1e-5)]
    assert s.extra_terms == [("slider", 0.1)]
    s.law = "kelvin_voigt"
    s.centre_steps = [(0.1, 1e-6)]
    s.profile.knots = [0.0, 0.5]  # the spec's own profile, changed in place
    assert (s.law, s.centre_steps, s.profile.knots) == ("kelvin_voigt", [(0.1, 1e-6)], [0.0, 0.5])
    with pytest.raises(ValueError, match="law must be 'elastobacklash' or 'kelvin_voigt'"):
        s.law = "rigid"
    with pytest.raises(TypeError):
        _core.RackMeshSpec(19)  # keywords only


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("pitch_radius", -1.0, "pitch_radius must be a positive finite number, got -1"),
        (
            "rack_pitch",
            0.02,
            "rack_pitch 0.02 m must be the gear's pitch 2 pi pitch_radius / teeth",
        ),
        ("pressure_angle", 2.0, "pressure_angle must lie in \\(0, pi/2\\) rad, got 2"),
        ("centre_drifts", [(0.2, 0.1, 1e-6)], "centre_drifts\\[0\\]: the end 0.1"),
        ("pitch_deviations", [(4, 1e-6), (4, 2e-6)], "are both for tooth 4"),
        ("centre_steps", [(0.02, -2e-4)], "closes the backlash"),
        ("carrier", "gear", "carrier 'gear' must be a translational DOF"),
        ("normal", "nope", "unknown DOF 'nope'"),
    ],
)
def test_add_rack_mesh_refuses_bad_fields_with_a_message_naming_them(field, value, message):
    s = spec_for(None)
    setattr(s, field, value)
    m = base_model()
    with pytest.raises(ValueError, match=message):
        m._core.add_rack_mesh("mesh", "gear", s)


# -- the element ------------------------------------------------------------------------
def test_offset_cubics_against_the_vandermonde_fit():
    errs = seed_errors()
    a, b = fitted_path(errs), core_path(errs)
    ka, ea, ba = a._core.gear_mesh_offset_cubics("mesh")
    kb, eb, bb = b._core.gear_mesh_offset_cubics("mesh")
    assert ka == kb  # the same knots, bit for bit (the same formula)
    assert ea == eb == [[0.0] * 4] * len(ea)
    assert a.gear_mesh_info("mesh") == b.gear_mesh_info("mesh")  # events, period, stiffness
    ba_, bb_ = np.array(ba), np.array(bb)
    h = np.diff(ka)[:, None] ** np.arange(4)  # each coefficient's reach over its piece
    ramp = bb_[:, 3] != 0.0
    assert ramp.sum() == 5  # the drifts cover 5 of the 8 pieces
    # Constant pieces: a Vandermonde solve of four equal values is exact (pivot 1, every
    # elimination exactly 0), and both sum the steps and drifts in the same order.
    assert (ba_[~ramp] == bb_[~ramp]).all()
    assert (bb_[~ramp, 1:] == 0.0).all()
    # Ramp pieces: the fit's round-off (the closed form is within 1.4 ulp of the exact
    # values and slopes at the knots: cpp/tests/test_rack_mesh.cpp). Measured: 9e-15 of
    # the largest |c_k| h^k (5e-20 m); where the closed form has an exact zero (c1 at a
    # drift's start, c2 at its middle) the fit leaves up to 2e-19 m of noise.
    diff = np.abs(ba_ - bb_) * h
    scale = np.max(np.abs(bb_) * h)
    assert diff.max() <= 1e-13 * scale
    # The offsets themselves on a dense grid (off the knots); measured 6.6e-16 of the
    # largest offset (3e-21 m).
    phi = np.linspace(ka[0] - 0.1, ka[-1] + 0.1, 20001) + 1e-9
    oa, ob = a.rack_mesh_offset("mesh", phi), b.rack_mesh_offset("mesh", phi)
    assert np.max(np.abs(oa - ob)) <= 1e-14 * np.max(np.abs(ob))


def test_without_drifts_the_simulation_is_bit_identical():
    errs = seed_errors(drifts=False)
    a, b = fitted_path(errs), core_path(errs)
    assert a._core.gear_mesh_offset_cubics("mesh") == b._core.gear_mesh_offset_cubics("mesh")
    sa, sb = gc.simulate(a, T_END, 1e-4), gc.simulate(b, T_END, 1e-4)
    assert sa.stats == sb.stats
    for what, x in signals(sa).items():
        assert np.array_equal(x, signals(sb)[what]), what
    assert sa.events.equals(sb.events)


def test_a_perfect_rack_is_bit_identical():
    a, b = fitted_path(None), core_path(None)
    assert b._core.gear_mesh_offset_cubics("mesh") == ([], [], [])
    sa, sb = gc.simulate(a, 0.1, 1e-4), gc.simulate(b, 0.1, 1e-4)
    for what, x in signals(sa).items():
        assert np.array_equal(x, signals(sb)[what]), what


def test_drifts_differ_by_less_than_the_runs_own_error():
    # The offsets differ by ~1e-21 m inside the ramps (above): enough to tip some of
    # CVODE's step-size decisions (its error test compares estimates with tolerances, and
    # a borderline step may go the other way), after which the runs take different steps.
    # So they differ by the integration error, not by the round-off: every signal of the
    # two paths must differ by less than the run's own error, estimated as its distance
    # from the same model at 1/100 of the tolerance (measured: 100 to 300 times less;
    # positions within 1.4e-13 m, velocities 1.5e-9 m/s, the mesh force 7e-5 N).
    errs = seed_errors()
    a, b = fitted_path(errs), core_path(errs)
    sa, sb = gc.simulate(a, T_END, 1e-4), gc.simulate(b, T_END, 1e-4)
    ref = gc.simulate(b, T_END, 1e-4, rtol=1e-10)
    assert len(sa.events) == len(sb.events)
    xa, xb, xr = signals(sa), signals(sb), signals(ref)
    for what in xa:
        paths = np.max(np.abs(xa[what] - xb[what]))
        own = np.max(np.abs(xb[what] - xr[what]))
        assert paths <= own, f"{what}: the paths differ by {paths:.3g}, own error {own:.3g}"
