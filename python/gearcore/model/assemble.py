"""Records (:mod:`gearcore.model.specs`) into the C++ network: the one caller of
``_core.Model``'s builders.

Each record becomes the core calls that add it; the core checks every value's range and
the names, and derives nothing the record does not say. What the core cannot take as
given, Python computes here, once: a gear pair's rectangular-wave stiffness, defects as
rows, and a rack's errors along its length as per-pair errors and centre-distance
offsets.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from gearcore import _core, limits
from gearcore.model import specs as s


def new() -> _core.Model:
    """An empty network.

    Returns
    -------
    gearcore._core.Model
        A network with no DOF, element or load.
    """
    return _core.Model()


def build(records: Iterable[s.Spec]) -> _core.Model:
    """A network holding ``records``, added in order (DOFs before what acts on them).

    Parameters
    ----------
    records : iterable of specs
        DOF, element and load records.

    Returns
    -------
    gearcore._core.Model
        The network.

    Raises
    ------
    ValueError
        If a record does not fit the ones before it (a name taken or unknown, a value
        out of range).
    """
    core = new()
    for record in records:
        add(core, record)
    return core


def add(core: _core.Model, record: s.Spec) -> None:
    """Add one record to ``core`` (a DOF with its motion and initial state).

    Parameters
    ----------
    core : gearcore._core.Model
        The network to extend.
    record : spec
        A DOF, element or load record.

    Raises
    ------
    ValueError
        If the core refuses a value or a name, or ``record`` is not a record.
    """
    if isinstance(record, s.Dof):
        _add_dof(core, record)
    elif isinstance(record, s.Element):
        _ELEMENT_BUILDERS[type(record)](core, record)
    elif isinstance(record, s.Load):
        core.add_load(record.name, record.dof, record.mean, _triples(record.harmonics))
    elif isinstance(record, s.AngleLoad):
        core.add_angle_load(
            record.name,
            record.dof,
            record.reference or record.dof,
            record.mean,
            _triples(record.orders),
        )
    else:
        raise ValueError(
            f"a model holds gearcore.model.specs records (DOFs, elements, loads), got {record!r}"
        )


def prescribe(
    core: _core.Model,
    dof: str,
    position: float,
    speed: float,
    harmonics: Iterable[Sequence[float]],
) -> None:
    """Impose a DOF's motion (the core checks it has no nominal speed, load or initial
    state).

    Parameters
    ----------
    core : gearcore._core.Model
        The network holding ``dof``.
    dof : str
        The DOF to drive.
    position, speed : float
        Position at t = 0 [rad or m] and mean speed [rad/s or m/s].
    harmonics : iterable of (order_or_frequency, amplitude, phase) rows
        Fluctuation of the imposed motion, as the DOF record holds it.

    Raises
    ------
    ValueError
        If the core refuses the DOF or a value.
    """
    core.prescribe(dof, position, speed, _triples(harmonics))


def _triples(rows: Iterable[Sequence[float]]) -> list[tuple[float, float, float]]:
    """A record's rows (tuples of floats already) in the core's form."""
    return [(r[0], r[1], r[2]) for r in rows]


def set_speed(
    core: _core.Model, dof: str, speed: float, acceleration: float, position: float
) -> None:
    """Set a free DOF's nominal motion.

    Parameters
    ----------
    core : gearcore._core.Model
        The network holding ``dof``.
    dof : str
        A free DOF.
    speed, acceleration, position : float
        Nominal speed, constant acceleration and position at t = 0 (SI).

    Raises
    ------
    ValueError
        If the core refuses the DOF or a value.
    """
    core.set_speed(dof, speed, acceleration, position)


def set_initial(
    core: _core.Model, dof: str, position: float | None, velocity: float | None
) -> None:
    """Set a free DOF's absolute initial position and/or velocity.

    Parameters
    ----------
    core : gearcore._core.Model
        The network holding ``dof``.
    dof : str
        A free DOF.
    position, velocity : float or None
        Absolute initial position and velocity (SI); None leaves one unchanged.

    Raises
    ------
    ValueError
        If the core refuses the DOF or a value.
    """
    core.set_initial(dof, position, velocity)


def _add_dof(core: _core.Model, d: s.Dof) -> None:
    if isinstance(d, s.Inertia):
        core.add_inertia(d.name, d.inertia)
    elif isinstance(d, s.Mass):
        core.add_mass(d.name, d.mass)
    else:
        raise ValueError(f"a DOF record is a gearcore.model.specs.Inertia or Mass, got {d!r}")
    if d.prescribed:
        prescribe(core, d.name, d.position, d.speed, d.harmonics)
    elif d.speed != 0.0 or d.acceleration != 0.0 or d.position != 0.0:
        set_speed(core, d.name, d.speed, d.acceleration, d.position)
    if d.initial_position is not None or d.initial_velocity is not None:
        set_initial(core, d.name, d.initial_position, d.initial_velocity)


def _dof_kind(core: _core.Model, dof: str) -> str:
    return core.dof_kinds[core.dof_index(dof)]


def _add_spring(core: _core.Model, e: s.Spring) -> None:
    core.add_spring(e.name, e.a, e.b, e.stiffness, e.damping, e.arms[0], e.arms[1])


def _add_drag(core: _core.Model, e: s.Drag) -> None:
    core.add_drag(
        e.name,
        e.a,
        e.b,
        e.viscous,
        e.coulomb,
        e.coulomb_speed,
        e.arms[0],
        e.arms[1],
        e.friction_law,
    )


def _add_clearance(core: _core.Model, e: s.Clearance) -> None:
    core.add_clearance(
        e.name, e.a, e.b, e.stiffness, e.backlash, e.damping, e.arms[0], e.arms[1], e.law
    )


def _add_clutch_damper(core: _core.Model, e: s.ClutchDamper) -> None:
    drive, coast = e.stage_rows()
    core.add_clutch_damper(
        e.name,
        e.a,
        e.b,
        drive,
        coast,
        e.end_stop_stiffness,
        e.friction_speed,
        e.arms[0],
        e.arms[1],
        e.friction_law,
    )


def _mesh_terms(
    core: _core.Model, rows: Iterable[Sequence[Any]], what: str, taken: list[str | None]
) -> list[tuple[str, float]]:
    """Extra (DOF, coefficient) terms: translational, distinct from ``taken`` and each
    other."""
    out: list[tuple[str, float]] = []
    seen = [t for t in taken if t]
    for k, (dof, c) in enumerate(rows):
        if _dof_kind(core, dof) != "translational":
            raise ValueError(f"{what}[{k}]: DOF {dof!r} must be translational (add_mass)")
        if dof in seen:
            raise ValueError(f"{what}[{k}]: DOF {dof!r} is already one of the mesh's DOFs")
        seen.append(dof)
        out.append((dof, c))
    return out


def _profile(e: s.GearMesh | s.RackMesh, teeth: int, who: str):
    prof = e.stiffness if e.stiffness is not None else e.pair.rectangular_wave()
    if abs(prof.period - 2 * math.pi / teeth) > 1e-9 * prof.period:
        raise ValueError(
            f"stiffness: its period {prof.period!r} rad must be the mesh period "
            f"2π/z{'_p' if who == 'pinion' else ''} = {2 * math.pi / teeth!r} rad of the "
            f"{teeth}-tooth {who}"
        )
    return prof


def _add_gear_mesh(core: _core.Model, e: s.GearMesh) -> None:
    if e.pair is not None:
        r1, r2 = e.pair.base_radii
    else:
        assert e.base_radii is not None  # the record checks: base_radii without pair
        r1, r2 = e.base_radii
    z1, z2 = e.tooth_counts
    prof = _profile(e, z1, "pinion")
    face = e.face_width if e.face_width is not None else (e.pair.face_width if e.pair else 0.0)
    b = e.backlash if e.backlash is not None else (e.pair.backlash if e.pair else 0.0)
    lat_p, lat_g = e.lateral
    defects = [d.row() for d in e.defects]
    pinion_errors = list(e.pinion_errors or ())
    gear_errors = list(e.gear_errors or ())
    terms = _mesh_terms(core, e.extra_terms, "extra_terms", [e.pinion, e.gear, lat_p, lat_g])
    profile = _core.PairProfile(
        knots=[float(v) for v in prof.knots],
        stiffness=prof.stiffness.tolist(),
        error=prof.error.tolist(),
    )
    geometry: dict[str, Any] = {}
    if e.geometric:
        pair = e.pair
        assert pair is not None  # the record checks: geometric needs pair
        alpha = pair.working_pressure_angle
        # The start of contact on the line of action from the pinion's base tangency point:
        # the pitch point (r_b1 tan alpha) less the approach (r_b1 s_P).
        geometry = {
            "geometric": True,
            "pressure_angle": alpha,
            "contact_start": r1 * (math.tan(alpha) - pair.pitch_point_phase),
        }
    spec = _core.GearMeshSpec(
        base_radius_pinion=r1,
        base_radius_gear=r2,
        teeth_pinion=z1,
        teeth_gear=z2,
        profile=profile,
        backlash=b,
        damping=e.damping,
        law=e.law,
        phase_offset=e.phase_offset,
        pinion_errors=pinion_errors,
        gear_errors=gear_errors,
        defects=defects,
        face_width=face,
        error_in_damping=e.error_in_damping,
        jump_threshold=e.jump_threshold,
        jump_width=e.jump_width,
        **geometry,
    )
    if terms:
        terms = terms + [(d, c) for d, c in ((lat_p, 1.0), (lat_g, -1.0)) if d]
        core.add_mesh(e.name, e.pinion, e.gear, spec, terms)
    else:
        core.add_gear_mesh(e.name, e.pinion, e.gear, spec, lat_p or "", lat_g or "")


def _add_rack_mesh(core: _core.Model, e: s.RackMesh) -> None:
    """The rack mesh, described physically: the core (gearcore/elements/rack_mesh.hpp) derives
    the per-pair errors and the centre-distance cubics from the rack's errors."""
    from gearcore import gears

    if _dof_kind(core, e.gear) != "rotational":
        raise ValueError(f"gear {e.gear!r} must be a rotational DOF (add_inertia)")
    for what in ("rack", "carrier", "normal"):
        dof = getattr(e, what)
        if dof is not None and _dof_kind(core, dof) != "translational":
            raise ValueError(f"{what} {dof!r} must be a translational DOF (add_mass)")
    pair = e.pair
    gear = pair.pinion
    rack = pair.gear
    assert isinstance(rack, gears.Rack)  # the record checks pair.is_rack
    prof = _profile(e, gear.teeth, "gear")
    used = [d for d in (e.gear, e.rack, e.carrier, e.normal) if d is not None]
    errors = e.errors
    spec = _core.RackMeshSpec(
        base_radius=gear.base_radius,
        pitch_radius=gear.pitch_radius,
        teeth=gear.teeth,
        pressure_angle=pair.working_pressure_angle,
        rack_pitch=rack.pitch,
        pitch_point_phase=pair.pitch_point_phase,
        face_width=pair.face_width,
        profile=_core.PairProfile(
            knots=[float(v) for v in prof.knots],
            stiffness=prof.stiffness.tolist(),
            error=prof.error.tolist(),
        ),
        backlash=e.backlash,
        damping=e.damping,
        law=e.law,
        phase_offset=e.phase_offset,
        rack_tooth=e.rack_tooth,
        error_in_damping=e.error_in_damping,
        geometric=e.geometric,
        jump_threshold=e.jump_threshold,
        jump_width=e.jump_width,
        pitch_deviations=list(errors.pitch_deviations.items()) if errors is not None else [],
        centre_steps=list(errors.centre_steps) if errors is not None else [],
        centre_drifts=list(errors.centre_drifts) if errors is not None else [],
        rack=e.rack or "",
        carrier=e.carrier or "",
        normal=e.normal or "",
        extra_terms=_mesh_terms(core, e.extra_terms, "extra_terms", list(used)),
        max_teeth=limits.get().max_teeth,
    )
    core.add_rack_mesh(e.name, e.gear, spec)


_ELEMENT_BUILDERS: dict[type, Callable[[_core.Model, Any], None]] = {
    s.Spring: _add_spring,
    s.Drag: _add_drag,
    s.Clearance: _add_clearance,
    s.ClutchDamper: _add_clutch_damper,
    s.GearMesh: _add_gear_mesh,
    s.RackMesh: _add_rack_mesh,
}
