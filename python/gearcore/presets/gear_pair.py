"""The 6-DOF gear pair of Abd-elhalim et al. (*Dynamic Modeling of Vehicle Gearbox for Early
Detection of Localized Tooth Defect*).

Drive motor, pinion, gear and load inertias; two shafts (torsional spring-dampers);
pinion and gear lateral motion on their bearings along the line of action, coupled to
the rotations through the mesh; motor torque and load torque. The seed's own (Fiat-131)
values are not in its text, so the default parameters are a published set for the same
model class:

    Chaari, F., Bartelmus, W., Zimroz, R., Fakhfakh, T., Haddar, M. (2012). Gearbox
    vibration signal amplitude and frequency modulation. Shock and Vibration 19(4),
    635–652 — its 8-DOF single-stage spur gearbox (Table 1): inertias, bearing-block
    masses, bearing and shaft stiffnesses, 20/40 teeth, 3 mm module, 20°, 23 mm face.

Transcribed from public code implementing that model (two independent Python
implementations in the public code index agree on these values; their repository was
not identified), **not verified against the paper**. The paper gives no damping; the
damping ratios below are gearcore's choices. The 8-DOF model's two bearing directions
per gear are reduced to one along the line of action (the seed's 6 DOF), and the mesh
stiffness is ISO 6336-1's (:mod:`gearcore.gears`), not the paper's potential-energy one.
"""

from __future__ import annotations

import math
from typing import Any

from gearcore import gears, units
from gearcore.model import Model

GEAR_PAIR_6DOF: dict[str, Any] = {
    # Chaari et al. (2012), Table 1 (transcribed, see the module docstring).
    "motor_inertia": 4.3e-3,  # kg m²
    "pinion_inertia": 2.7e-4,  # kg m²
    "gear_inertia": 2.7e-3,  # kg m²
    "load_inertia": 4.5e-3,  # kg m²
    "pinion_mass": 1.8,  # kg, pinion with its bearing block (lateral DOF)
    "gear_mass": 2.5,  # kg
    "bearing_stiffness": 1e8,  # N/m, each gear's bearings along the line of action
    "shaft_stiffness": (1e5, 1e5),  # N m/rad, motor-pinion and gear-load shafts
    "teeth": (20, 40),
    "module": 3e-3,  # m
    "pressure_angle": 20 * units.deg,
    "face_width": 0.023,  # m
    # Operating point of the public implementations: 1500 rpm motor, 20 N m load.
    "speed": 1500 * units.rpm,  # rad/s, nominal motor and pinion speed
    "load_torque": 20.0,  # N m, on the load (braking)
    # gearcore's choices (the paper gives none).
    "mesh_damping_ratio": 0.07,  # of the mesh mode (the public code's "0.07 in literature")
    "bearing_damping_ratio": 0.05,  # of each bearing on its mass
    "shaft_damping_ratio": 0.02,  # of each shaft between its two inertias
    "motor_slope": 2.0,  # N m s/rad: motor torque falls as T0 - slope (w - w0)
    "backlash": 60e-6,  # m along the line of action
    "defects": (),  # gearcore.gears.ToothDefect, e.g. a pinion spall
    "stiffness": None,  # a gearcore.gears.PairStiffness; None: ISO rectangular wave
    "law": "elastobacklash",
    # The mesh's tooth ends: False, the lumped mesh (stiffness switching at the nominal
    # ends); True, from the tooth corners (Model.add_gear_mesh's geometric).
    "geometric": False,
}
"""Default parameters of :func:`gear_pair_6dof` (SI units); any of them is an override."""


def _reduced(a: float, b: float) -> float:
    return a * b / (a + b)


def gear_pair_6dof(**overrides: Any) -> Model:
    """The seed's 6-DOF gear pair model with :data:`GEAR_PAIR_6DOF`'s parameters.

    DOFs: ``motor``, ``pinion``, ``gear``, ``load`` (rotational) and ``pinion_y``,
    ``gear_y`` (translational, along the drive line of action). Elements: ``shaft_1``
    (motor–pinion), ``shaft_2`` (gear–load), ``bearing_p``, ``bearing_g`` (to ground),
    ``mesh`` (:meth:`Model.add_gear_mesh`: tooth pairs, backlash, defects),
    ``motor_slip`` (the motor's torque–speed slope as a drag to ground). Loads:
    ``motor_torque`` (its torque at the nominal speed plus the slope term) and
    ``load_torque``.

    The mesh stiffness defaults to the ISO 6336-1 rectangular wave of the pair with the
    light-load correction at this load; the mesh damping is ``2 ζ √(k_mean m_e)`` with
    m_e the mesh's equivalent mass (pinion and gear inertias over their base radii
    squared, in series). Nominal speeds are consistent (the motor and pinion at
    ``speed``, gear and load at ``speed z_p/z_g``) and the initial state is the static
    equilibrium under the load (the shafts twisted, the bearings deflected, the mesh
    closed by ``backlash/2 + F/k_mean``), so the run starts without a transient.

    Outputs: :func:`mesh_deflection` (the dynamic transmission error along the line
    of action), ``sol.force("mesh")``, ``sol.contact("mesh") == 0`` (contact loss),
    ``sol.acceleration("pinion_y")`` / ``("gear_y")`` (bearing accelerations).

    Parameters
    ----------
    **overrides
        Any of :data:`GEAR_PAIR_6DOF`'s parameters, in its units (SI): e.g.
        ``load_torque=40.0`` (N m), ``speed=1000 * units.rpm`` (rad/s),
        ``defects=defect(2e-3)``, ``geometric=True`` (tooth ends from the corners).

    Returns
    -------
    Model
        The model, at static equilibrium under the load.

    Raises
    ------
    ValueError
        An override that is not a parameter of :data:`GEAR_PAIR_6DOF`, or one the model
        refuses (e.g. a negative stiffness).
    """
    unknown = sorted(set(overrides) - set(GEAR_PAIR_6DOF))
    if unknown:
        raise ValueError(
            f"gear_pair_6dof: unknown parameter(s) {unknown} (known: {sorted(GEAR_PAIR_6DOF)})"
        )
    p = {**GEAR_PAIR_6DOF, **overrides}
    z1, z2 = p["teeth"]
    pinion = gears.Gear(z1, p["module"], p["pressure_angle"], p["face_width"])
    wheel = gears.Gear(z2, p["module"], p["pressure_angle"], p["face_width"])
    pair = gears.GearPair(pinion, wheel)
    rb1, rb2 = pair.base_radii
    w = float(p["speed"])
    w_g = w * rb1 / rb2
    t_load = float(p["load_torque"])
    force = t_load / rb2  # N along the line of action, static
    t_motor = force * rb1
    if p["stiffness"] is None:
        # ISO's light-load correction at this tangential load (K_A = 1).
        stiffness = pair.rectangular_wave(load_per_width=force / pair.face_width)
    else:
        stiffness = p["stiffness"]
    k_mean = stiffness.mean

    m = Model()
    for name, key in (
        ("motor", "motor_inertia"),
        ("pinion", "pinion_inertia"),
        ("gear", "gear_inertia"),
        ("load", "load_inertia"),
    ):
        m.add_inertia(name, float(p[key]))
    m.add_mass("pinion_y", float(p["pinion_mass"]))
    m.add_mass("gear_y", float(p["gear_mass"]))
    for name, speed in (("motor", w), ("pinion", w), ("gear", w_g), ("load", w_g)):
        m.set_speed(name, speed)

    k1, k2 = (float(v) for v in p["shaft_stiffness"])
    zs = float(p["shaft_damping_ratio"])
    j = {n: float(p[f"{n}_inertia"]) for n in ("motor", "pinion", "gear", "load")}
    m.add_spring(
        "shaft_1",
        "motor",
        "pinion",
        stiffness=k1,
        damping=2 * zs * math.sqrt(k1 * _reduced(j["motor"], j["pinion"])),
    )
    m.add_spring(
        "shaft_2",
        "gear",
        "load",
        stiffness=k2,
        damping=2 * zs * math.sqrt(k2 * _reduced(j["gear"], j["load"])),
    )
    kb, zb = float(p["bearing_stiffness"]), float(p["bearing_damping_ratio"])
    for dof, mass in (("pinion_y", "pinion_mass"), ("gear_y", "gear_mass")):
        m.add_spring(
            f"bearing_{dof[0]}", dof, stiffness=kb, damping=2 * zb * math.sqrt(kb * float(p[mass]))
        )
    m_e = _reduced(j["pinion"] / rb1**2, j["gear"] / rb2**2)
    c_mesh = 2 * float(p["mesh_damping_ratio"]) * math.sqrt(k_mean * m_e)
    b = float(p["backlash"])
    m.add_gear_mesh(
        "mesh",
        "pinion",
        "gear",
        pair=pair,
        stiffness=stiffness,
        backlash=b,
        damping=c_mesh,
        law=p["law"],
        defects=list(p["defects"]),
        lateral=("pinion_y", "gear_y"),
        geometric=p["geometric"],
    )
    slope = float(p["motor_slope"])
    m.add_drag("motor_slip", "motor", viscous=slope)
    m.add_load("motor_torque", "motor", mean=t_motor + slope * w)
    m.add_load("load_torque", "load", mean=-t_load)

    # Static equilibrium under the load (angles relative to the load's).
    y_p, y_g = -force / kb, force / kb
    theta_g = rb2 * force / k2
    theta_p = 0.0
    for _ in range(3):  # the mesh stiffness where the pinion stands (defects included)
        k_here = float(m.gear_mesh_stiffness("mesh", [theta_p])[0])
        theta_p = (0.5 * b + force / k_here + rb2 * theta_g - y_p + y_g) / rb1
    m.set_initial("gear", position=theta_g)
    m.set_initial("pinion", position=theta_p)
    m.set_initial("motor", position=theta_p + t_motor / k1)
    m.set_initial("pinion_y", position=y_p)
    m.set_initial("gear_y", position=y_g)
    return m


def mesh_deflection(sol: Any) -> Any:
    """The mesh deflection ``δ = r_b1 θ_p − r_b2 θ_g + y_p − y_g`` of a
    :func:`gear_pair_6dof` run (m along the line of action): its dynamic transmission
    error, backlash/2 included while in contact.

    Parameters
    ----------
    sol : gearcore.Solution
        A run of a :func:`gear_pair_6dof` model.

    Returns
    -------
    numpy.ndarray, shape (n_samples,)
        The deflection δ at each output time, m along the line of action.
    """
    pair = sol.model.parameters("mesh")["pair"]
    rb1, rb2 = pair.base_radii
    return (
        rb1 * sol.position("pinion")
        - rb2 * sol.position("gear")
        + sol.position("pinion_y")
        - sol.position("gear_y")
    )


def defect(width: float, tooth: int = 0, gear: str = "pinion") -> list[gears.ToothDefect]:
    """A one-element defect list for :func:`gear_pair_6dof` (width in m; [] for 0).

    Parameters
    ----------
    width : float
        Defect width across the face, m (0: no defect; else 0 < width <= face width).
    tooth : int, default 0
        Index of the damaged tooth (see :class:`gearcore.gears.ToothDefect`).
    gear : {"pinion", "gear"}, default "pinion"
        The member whose tooth is damaged.

    Returns
    -------
    list of gearcore.gears.ToothDefect
        ``[]`` for ``width == 0``, else one defect: the ``defects`` override.
    """
    return [] if width == 0 else [gears.ToothDefect(gear, tooth, width)]


__all__: list[str] = ["GEAR_PAIR_6DOF", "defect", "gear_pair_6dof", "mesh_deflection"]
