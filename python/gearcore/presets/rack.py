"""The dual-idler gear–rack safety device of Han et al. 2025, doi:10.59400/sv3284.

A housing travels along a fixed rack (x: along the rack, the direction of gravity; y:
normal to it, away from the rack). On it a safety gear (module 8, 15 teeth, profile shift
0.2951, 20°; seed Table 1) meshes with two idlers (19 teeth, no shift), and both idlers
mesh with the rack (module 8, 20°, pitch 25.1327 mm; seed Table 2), ``spacing`` pitches
apart (an integer, seed §3.1: otherwise the over-constrained pair cannot mesh).

Geometry (seed Fig. 4, derived here; the paper gives no dimensions beyond the tables):
the idler centres at ``(∓s/2, r_I)`` (r_I the idler's pitch radius, its reference line
on the rack's), the safety gear centre at ``(0, r_I + h)`` with ``h = √(a_w² − (s/2)²)``,
a_w the zero-backlash centre distance of the shifted pair (ISO 21771 Eq. 61).

Masses from steel (ρ = 7850 kg/m³) discs of the pitch radius and the face width
``face_width`` (30 mm: gearcore's choice, the paper gives none); the housing's own mass
``housing_mass`` (40 kg, gearcore's choice). Mesh damping: ``mesh_damping_ratio`` of each
mesh's own mode (gearcore's choice, the paper gives none); the housing's guide normal to
the rack: a spring-damper ``guide_stiffness``.

Drive (``drive``):

- ``"constant_speed"`` (default): the safety gear turns at the speed that moves the
  housing at ``speed`` (0.5 m/s downwards, +x): the drive/brake holds it, gravity on the
  housing is a constant preload through the rack meshes, the idlers and the gear meshes.
- ``"free_fall"``: nothing held, the seed's Adams case: the nominal motion accelerates at
  ``a = W / M_eq`` (W the weight, M_eq the mass with the gears' inertias reduced to the
  travel); the gears' inertia torques preload the meshes.

``floating=True``: idler 2's shaft on a cross slider (seed §4.1, Fig. 12): translational
DOFs ``float_x``, ``float_y`` tied to the housing by spring-dampers ``float_stiffness``
(N/m, x and y) with ``float_damping_ratio``; travel limits as end stops (clearances of
``float_travel`` either way, stiff). The slider's motion enters idler 2's rack mesh
(carrier and normal terms) and its gear mesh (projected onto that mesh's line of action).

The initial state is the static (quasi-static in free fall) equilibrium of the meshes
closed on their drive flanks with the mesh stiffness at the start phase, so the run starts
without a transient.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from gearcore import gears, units
from gearcore.model import Model, specs

STEEL_DENSITY = 7850.0  # kg/m³
GRAVITY = 9.81  # m/s²

DUAL_IDLER_RACK: dict[str, Any] = {
    # The seed's Tables 1–2.
    "module": 8e-3,  # m
    "pressure_angle": 20 * units.deg,
    "safety_teeth": 15,
    "safety_shift": 0.2951,
    "idler_teeth": 19,
    # gearcore's choices (not in the seed).
    "spacing": 8,  # idler spacing in rack pitches
    "exact_spacing": True,  # spacing must be an integer number of pitches
    "face_width": 0.03,  # m
    "housing_mass": 40.0,  # kg, without the gears
    "speed": 0.5,  # m/s, travel along the rack (+x, downwards)
    "drive": "constant_speed",  # or "free_fall"
    "mesh_model": "wave",  # ISO rectangular wave, or "constant" (its mean)
    "mesh_damping_ratio": 0.05,
    "backlash": 0.1e-3,  # m along the line of action, every mesh
    "guide_stiffness": 5e8,  # N/m, housing normal to the rack
    "guide_damping_ratio": 0.1,
    "float_stiffness": 2e6,  # N/m, x and y (floating idler)
    "float_damping_ratio": 0.3,
    "float_travel": 1e-3,  # m, slider travel either way (end stops)
    "errors": None,  # gearcore.gears.RackErrors (rack pitch)
    "law": "elastobacklash",
    # The meshes' tooth ends: "lumped" (the stiffness switching at the nominal ends, the
    # rack's centre distance at the idler's position applied to every pair) or
    # "geometric" (corner contact from the tooth geometry in the gear and rack meshes, the
    # centre distance per rack tooth; Model.add_gear_mesh's and add_rack_mesh's geometric).
    "tooth_contact": "lumped",
}
"""Default parameters of :func:`dual_idler_rack` (SI units); any of them is an override."""


def _disc(gear: gears.Gear) -> tuple[float, float]:
    """Mass (kg) and polar inertia (kg m²) of a steel disc of the pitch radius."""
    r = gear.pitch_radius
    mass = STEEL_DENSITY * math.pi * r * r * gear.face_width
    return mass, 0.5 * mass * r * r


def dual_idler_geometry(**overrides: Any) -> dict[str, Any]:
    """The device's geometry and mesh phase offsets (SI units, rad).

    Returns the gears and pairs, the centres ``centres`` {name: (x, y)} (m), the
    safety-to-idler centre distance ``a_w``, the height ``h``, the lines of centres
    from the safety gear ``line_angles``, and per mesh its ``phase_offsets``: for the
    gear meshes from the safety gear's tooth 0 pointing along −y at θ = 0
    (:func:`gearcore.gears.gear_mesh_phase_offset`; the safety gear's positive angle is
    clockwise, the drive sense of the chain), for the rack meshes from each idler
    centre's position on the rack (:func:`gearcore.gears.rack_mesh_phase_offset`, rack
    tooth 0 at ξ = 0).

    Parameters
    ----------
    **overrides
        Any of :data:`DUAL_IDLER_RACK`'s parameters (SI units); the geometry reads
        ``module`` (m), ``pressure_angle`` (rad), ``safety_teeth``, ``safety_shift``,
        ``idler_teeth``, ``face_width`` (m), ``spacing`` (rack pitches) and
        ``exact_spacing``; the others (and ``floating``) are accepted and unused.

    Returns
    -------
    dict
        ``safety``, ``idler`` (:class:`gearcore.gears.Gear`), ``rack``
        (:class:`gearcore.gears.Rack`), ``gear_pair`` (safety–idler) and ``rack_pair``
        (idler–rack, :class:`gearcore.gears.GearPair`); ``spacing``: the idler centres'
        distance along the rack, m; ``a_w``: the safety–idler centre distance, m;
        ``h``: the safety gear centre's height above the idler centres, m;
        ``centres``: {``"idler_1"``, ``"idler_2"``, ``"safety"``: (x, y)}, m;
        ``line_angles``: {``"idler_1"``, ``"idler_2"``: angle of the line from the
        safety gear's centre to that idler's, rad, from +x}; ``phase_offsets``:
        {``"gear_mesh_1"``, ``"gear_mesh_2"``, ``"rack_mesh_1"``, ``"rack_mesh_2"``:
        mesh phase offset at t = 0, rad}.

    Raises
    ------
    ValueError
        Unknown parameter; a non-integer ``spacing`` with ``exact_spacing``; idlers
        that overlap or a safety gear that cannot reach both.
    """
    p = _params(overrides)
    s_n = p["spacing"]
    if isinstance(s_n, bool) or not isinstance(s_n, (int, float)) or not s_n > 0:
        raise ValueError(f"spacing must be a positive number of rack pitches, got {s_n!r}")
    if p["exact_spacing"] and float(s_n) != int(s_n):
        raise ValueError(
            f"spacing must be an integer number of rack pitches when declared "
            f"exact (exact_spacing=True), got {s_n!r}"
        )
    m, a, b = float(p["module"]), float(p["pressure_angle"]), float(p["face_width"])
    safety = gears.Gear(p["safety_teeth"], m, a, b, profile_shift=p["safety_shift"])
    idler = gears.Gear(p["idler_teeth"], m, a, b)
    rack = gears.Rack(m, a, b)
    gear_pair = gears.GearPair(safety, idler)
    rack_pair = gears.GearPair(idler, rack)
    s = float(s_n) * rack.pitch
    if s < 2 * idler.tip_radius:
        raise ValueError(
            f"spacing {s_n!r} pitches ({s:.4f} m) lets the idlers' tips "
            f"({idler.tip_radius:.4f} m) overlap"
        )
    a_w = gear_pair.centre_distance
    assert a_w is not None  # a pair of two gears (no rack) has a centre distance
    if s / 2 >= a_w:
        raise ValueError(
            f"spacing {s_n!r} pitches ({s:.4f} m): the safety gear (centre "
            f"distance {a_w:.4f} m) cannot reach both idlers"
        )
    h = math.sqrt(a_w**2 - (s / 2) ** 2)
    r_i = idler.pitch_radius
    centres = {"idler_1": (-s / 2, r_i), "idler_2": (s / 2, r_i), "safety": (0.0, r_i + h)}
    lines = {
        k: math.atan2(centres[k][1] - centres["safety"][1], centres[k][0])
        for k in ("idler_1", "idler_2")
    }
    offsets = {}
    for k, idl in (("1", "idler_1"), ("2", "idler_2")):
        offsets[f"gear_mesh_{k}"] = gears.gear_mesh_phase_offset(
            gear_pair, line_angle=lines[idl], tooth0_angle=-math.pi / 2, sense=-1
        )
        offsets[f"rack_mesh_{k}"] = gears.rack_mesh_phase_offset(
            rack_pair, gear_angle=0.0, carrier_position=centres[idl][0]
        )
    return {
        "safety": safety,
        "idler": idler,
        "rack": rack,
        "gear_pair": gear_pair,
        "rack_pair": rack_pair,
        "spacing": s,
        "a_w": a_w,
        "h": h,
        "centres": centres,
        "line_angles": lines,
        "phase_offsets": offsets,
    }


def _params(overrides: dict[str, Any]) -> dict[str, Any]:
    unknown = sorted(set(overrides) - set(DUAL_IDLER_RACK) - {"floating"})
    if unknown:
        raise ValueError(
            f"dual_idler_rack: unknown parameter(s) {unknown} (known: {sorted(DUAL_IDLER_RACK)})"
        )
    out = {**DUAL_IDLER_RACK, **overrides}
    # Numeric settings are numbers: a clear error naming the one that is not (the
    # Model calls check the ranges).
    for key, default in DUAL_IDLER_RACK.items():
        if isinstance(default, float) and not isinstance(default, bool):
            value = out[key]
            if (
                isinstance(value, bool)
                or not isinstance(value, numbers.Real)
                or not math.isfinite(float(value))
            ):
                raise ValueError(f"dual_idler_rack: {key} must be a finite number, got {value!r}")
    return out


def dual_idler_rack(floating: bool = False, **overrides: Any) -> Model:
    """The dual-idler rack-and-pinion safety device (module docstring) as a Model.

    DOFs: ``housing_x``, ``housing_y`` (translational), ``safety``, ``idler_1``,
    ``idler_2`` (rotational); with ``floating`` also ``float_x``, ``float_y`` (idler 2's
    slider, absolute). Elements: ``gear_mesh_1``, ``gear_mesh_2`` (safety gear–idler,
    :meth:`Model.add_gear_mesh`), ``rack_mesh_1``, ``rack_mesh_2``
    (:meth:`Model.add_rack_mesh`, with ``errors``), ``guide`` (housing normal to the
    rack), and with ``floating`` ``float_spring_x/y`` and ``float_stop_x/y``. Loads:
    ``gravity`` on the housing (and the slider).

    Sign conventions: δ of every mesh is positive on its drive flank, which gravity
    loads; the idler angles are positive counter-clockwise, the safety gear's clockwise
    (each mesh's δ = r_b1 θ_1 − r_b2 θ_2); the housing moves at +``speed`` along x.

    Parameters
    ----------
    floating : bool, default False
        Mount idler 2 on the cross slider (seed §4.1; module docstring).
    **overrides
        Any of :data:`DUAL_IDLER_RACK`'s parameters, in its SI units: e.g. ``speed``
        (m/s), ``backlash`` (m along the line of action), ``housing_mass`` (kg),
        ``guide_stiffness``, ``float_stiffness`` (N/m), ``float_travel`` (m),
        ``drive`` (``"constant_speed"`` or ``"free_fall"``), ``mesh_model``
        (``"wave"`` or ``"constant"``), ``errors`` (a :class:`gearcore.gears.RackErrors`
        or None), ``law`` (the meshes' contact law, ``"elastobacklash"`` or
        ``"kelvin_voigt"``, :meth:`Model.add_gear_mesh`), ``tooth_contact``
        (``"lumped"`` or ``"geometric"``: the tooth ends of all four meshes,
        ``geometric`` of :meth:`Model.add_gear_mesh` and :meth:`Model.add_rack_mesh`).

    Returns
    -------
    Model
        The device, its initial deviations set to the static (free fall:
        quasi-static) equilibrium.

    Raises
    ------
    ValueError
        If ``floating`` is not a bool, a parameter is unknown, ``drive`` or
        ``mesh_model`` is not one of its choices, ``speed`` is not a positive finite
        number (m/s), or the geometry fails (:func:`dual_idler_geometry`); and from the
        :class:`Model` calls for out-of-range values (e.g. a negative mass).
    """
    if not isinstance(floating, bool):
        raise ValueError(f"floating must be True or False, got {floating!r}")
    p = _params(overrides)
    geo = dual_idler_geometry(**{k: v for k, v in overrides.items()})
    if p["drive"] not in ("constant_speed", "free_fall"):
        raise ValueError(f"drive must be 'constant_speed' or 'free_fall', got {p['drive']!r}")
    if p["mesh_model"] not in ("wave", "constant"):
        raise ValueError(f"mesh_model must be 'wave' or 'constant', got {p['mesh_model']!r}")
    if p["tooth_contact"] not in ("lumped", "geometric"):
        raise ValueError(
            f"tooth_contact must be 'lumped' or 'geometric', got {p['tooth_contact']!r}"
        )
    safety, idler = geo["safety"], geo["idler"]
    gp, rp = geo["gear_pair"], geo["rack_pair"]
    alpha_r = rp.working_pressure_angle
    ca, sa = math.cos(alpha_r), math.sin(alpha_r)
    rb_s, rb_i = safety.base_radius, idler.base_radius
    r_i = idler.pitch_radius
    m_s, j_s = _disc(safety)
    m_i, j_i = _disc(idler)
    v = float(p["speed"])
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"speed must be a positive number (m/s), got {p['speed']!r}")
    b = float(p["backlash"])

    # Nominal kinematics: housing at +v, idlers rolling (θ_I' = −v/r_I), the safety gear
    # kept in mesh (θ_S' = θ_I' r_bI/r_bS). Free fall: the same with an acceleration.
    w_i = -v / r_i
    w_s = w_i * rb_i / rb_s
    m_float = m_i if floating else 0.0
    m_housing = float(p["housing_mass"]) + m_s + 2 * m_i - m_float
    weight = (m_housing + m_float) * GRAVITY
    if p["drive"] == "free_fall":
        m_eq = m_housing + m_float + (2 * j_i + j_s * (rb_i / rb_s) ** 2) / r_i**2
        acc = weight / m_eq
    else:
        acc = 0.0

    m = Model()
    m.add_mass("housing_x", m_housing)
    m.add_mass("housing_y", m_housing)
    m.add_inertia("safety", j_s)
    m.add_inertia("idler_1", j_i)
    m.add_inertia("idler_2", j_i)
    m.set_speed("housing_x", v, acceleration=acc)
    m.set_speed("idler_1", w_i, acceleration=-acc / r_i)
    m.set_speed("idler_2", w_i, acceleration=-acc / r_i)
    if p["drive"] == "free_fall":
        m.set_speed("safety", w_s, acceleration=-acc / r_i * rb_i / rb_s)
    else:
        m.prescribe("safety", speed=w_s)
    if floating:
        m.add_mass("float_x", m_i)
        m.add_mass("float_y", m_i)
        m.set_speed("float_x", v, acceleration=acc)

    k_y = float(p["guide_stiffness"])
    m.add_spring(
        "guide",
        "housing_y",
        stiffness=k_y,
        damping=2 * float(p["guide_damping_ratio"]) * math.sqrt(k_y * m_housing),
    )
    springs: list[tuple[str, str | None, float]] = [("housing_y", None, k_y)]
    if floating:
        k_f = float(p["float_stiffness"])
        c_f = 2 * float(p["float_damping_ratio"]) * math.sqrt(k_f * m_i)
        travel = float(p["float_travel"])
        for ax in ("x", "y"):
            m.add_spring(
                f"float_spring_{ax}", f"float_{ax}", f"housing_{ax}", stiffness=k_f, damping=c_f
            )
            m.add_clearance(
                f"float_stop_{ax}",
                f"float_{ax}",
                f"housing_{ax}",
                backlash=2 * travel,
                stiffness=1e9,
                damping=2e3,
            )
            springs.append((f"float_{ax}", f"housing_{ax}", k_f))

    def stiffness_of(pair: gears.GearPair) -> gears.PairStiffness:
        wave = pair.rectangular_wave()
        if p["mesh_model"] == "constant":
            return gears.PairStiffness(wave.period, [0.0, wave.period], [[wave.mean, 0, 0, 0]])
        return wave

    def damping_of(k: float, m_e: float) -> float:
        return 2 * float(p["mesh_damping_ratio"]) * math.sqrt(k * m_e)

    k_g = stiffness_of(gp)
    k_r = stiffness_of(rp)
    # Each mesh's own mode: the gears' inertias reduced to the line of action (the
    # housing's mass for the rack meshes), in series.
    m_e_gear = 1.0 / (rb_s**2 / j_s + rb_i**2 / j_i)
    m_e_rack = 1.0 / (rb_i**2 / j_i + ca**2 / (m_housing + m_float))
    offs = geo["phase_offsets"]
    meshes = []  # (name, {dof: coef}, kind) for the static solution
    # Idler 2's gear mesh sees the slider's motion relative to the housing along that
    # mesh's drive line of action n (the direction of the safety gear's force on the
    # idler: the tangent that turns it counter-clockwise, tilted by α_w away from the
    # safety gear).
    xs, ys = geo["centres"]["safety"]
    x2, y2 = geo["centres"]["idler_2"]
    d = np.array([xs - x2, ys - y2]) / geo["a_w"]  # idler 2 towards the safety gear
    t = np.array([-d[1], d[0]])
    aw = gp.working_pressure_angle
    n = math.cos(aw) * t - math.sin(aw) * d
    for k in ("1", "2"):
        extra = []
        if floating and k == "2":
            extra = [
                ("float_x", -n[0]),
                ("housing_x", n[0]),
                ("float_y", -n[1]),
                ("housing_y", n[1]),
            ]
        m.add_gear_mesh(
            f"gear_mesh_{k}",
            "safety",
            f"idler_{k}",
            pair=gp,
            stiffness=k_g,
            backlash=b,
            damping=damping_of(k_g.mean, m_e_gear),
            law=p["law"],
            phase_offset=offs[f"gear_mesh_{k}"],
            extra_terms=extra,
            geometric=p["tooth_contact"] == "geometric",
        )
        terms = {"safety": rb_s, f"idler_{k}": -rb_i}
        terms.update({dof: c for dof, c in extra})
        meshes.append((f"gear_mesh_{k}", terms))
    for k in ("1", "2"):
        carrier, normal = (
            ("float_x", "float_y") if floating and k == "2" else ("housing_x", "housing_y")
        )
        m.add_rack_mesh(
            f"rack_mesh_{k}",
            f"idler_{k}",
            pair=rp,
            carrier=carrier,
            stiffness=k_r,
            backlash=b,
            damping=damping_of(k_r.mean, m_e_rack),
            law=p["law"],
            phase_offset=offs[f"rack_mesh_{k}"],
            errors=p["errors"],
            geometric=p["tooth_contact"] == "geometric",
            extra_terms=[(normal, -sa)],
        )
        meshes.append((f"rack_mesh_{k}", {f"idler_{k}": rb_i, carrier: ca, normal: -sa}))
    m.add_load("gravity", "housing_x", mean=m_housing * GRAVITY)
    if floating:
        m.add_load("gravity_float", "float_x", mean=m_float * GRAVITY)

    _static_start(m, meshes, springs, b, acc, r_i, rb_i, rb_s)
    return m


def _static_start(
    m: Model,
    meshes: list,
    springs: list,
    b: float,
    acc: float,
    r_i: float,
    rb_i: float,
    rb_s: float,
) -> None:
    """Set the initial deviations to the static equilibrium (d'Alembert loads in free
    fall) with every mesh closed on its drive flank at its start-phase stiffness."""
    free = m.free_dofs
    idx = {d: i for i, d in enumerate(free)}
    n = len(free)
    K = np.zeros((n, n))
    f = np.zeros(n)
    for name, terms in meshes:
        k = float(m.gear_mesh_stiffness(name, [_start_phase(m, name)])[0])
        c = np.zeros(n)
        for dof, coef in terms.items():
            if dof in idx:
                c[idx[dof]] += coef
        K += k * np.outer(c, c)
        f += k * c * 0.5 * b  # the contact starts at δ = b/2
        # A rack error already under the gear at t = 0 is left to the run.
    for a, bb, k in springs:
        c = np.zeros(n)
        c[idx[a]] += 1.0
        if bb is not None:
            c[idx[bb]] -= 1.0
        K += k * np.outer(c, c)
    for record in m.specs:
        if isinstance(record, specs.Load):
            f[idx[record.dof]] += record.mean
    # d'Alembert: the nominal acceleration's inertia forces.
    nominal_acc = {
        "housing_x": acc,
        "float_x": acc,
        "idler_1": -acc / r_i,
        "idler_2": -acc / r_i,
        "safety": -acc / r_i * rb_i / rb_s,
    }
    for dof in free:
        f[idx[dof]] -= m.inertia(dof) * nominal_acc.get(dof, 0.0)
    q = np.linalg.lstsq(K, f, rcond=None)[0]
    for dof in free:
        m.set_initial(dof, position=float(q[idx[dof]]))


def _start_phase(m: Model, name: str) -> float:
    # Every DOF starts at position 0 before the deviations: φ(0) is the phase offset.
    return float(m.parameters(name).get("phase_offset", 0.0))


def housing_severity(sol: Any, **kw: Any) -> dict[str, float]:
    """:func:`gearcore.analysis.severity.vibration_severity` of the housing's x and y.

    Parameters
    ----------
    sol : Solution
        A run of :func:`dual_idler_rack` (output step at most ``1/(20 f_high)`` s).
    **kw
        ``band`` (Hz) and ``window`` (s) of
        :func:`gearcore.analysis.severity.vibration_severity`.

    Returns
    -------
    dict of str to float
        ``housing_x``, ``housing_y`` (``V_rms`` per axis) and ``V_s`` (combined), mm/s.

    Raises
    ------
    ValueError
        As :func:`gearcore.analysis.severity.vibration_severity` (a bad ``band`` or ``window``,
        a model without the housing DOFs).
    """
    from gearcore.analysis.severity import vibration_severity

    return vibration_severity(sol, ("housing_x", "housing_y"), **kw)


__all__: list[str] = [
    "DUAL_IDLER_RACK",
    "dual_idler_geometry",
    "dual_idler_rack",
    "housing_severity",
]
