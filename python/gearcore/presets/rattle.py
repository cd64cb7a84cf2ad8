"""The idle-rattle presets: the benchmark cases R1/R2 and the neutral-rattle paper's driveline."""

from __future__ import annotations

import math

from gearcore import units
from gearcore.model import Model

RATTLE_SPEED = 800 * units.rpm  # 83.7758 rad/s
RATTLE_ACCEL = 300.0  # rad/s², order-2 flywheel angular acceleration amplitude
R_INPUT = 0.030  # m, input gear base radius
R_LOOSE = 0.045  # m, loose gear base radius
RATTLE_CLUTCH = {"R1": 0.2, "R2": 15.44}  # N m/deg


def rattle_benchmark(case: str = "R2") -> Model:
    """Idle-rattle benchmark: flywheel → clutch spring → gearbox input → backlash → loose gear.

    After the clutch pre-damper paper: the flywheel is prescribed at 800 rpm
    with an order-2 angular acceleration of 300 rad/s² (position harmonic
    ``300/(2Ω)²`` at ``2Ω``, phase π/2); the clutch is a spring-damper (damping
    0.05 N m s/rad) to the input inertia J2 = 0.0047 kg m²; the gear mesh is a clearance
    on ``δ = 0.030·θ_input − 0.045·θ_loose`` (k = 2e8 N/m, c = 200 N s/m, backlash
    0.045 m × 0.18°, ElastoBacklash law); the loose gear (J4 = 5e-4 kg m²) has drag to
    ground (viscous 1e-4 N m s/rad, Coulomb 0.05 N m, tanh speed 0.5 rad/s). Nominal
    speeds Ω and Ω·0.030/0.045; zero initial deviations.

    Parameters
    ----------
    case : str
        ``"R1"`` (clutch 0.2 N m/deg: start-up impacts for about 0.2 s, then steady
        contact; not chaotic) or ``"R2"`` (15.44 N m/deg: double-sided impacts
        throughout, chaotic: compare statistics, not trajectories).

    Returns
    -------
    Model
        DOFs ``flywheel`` (prescribed), ``input``, ``loose``; elements ``clutch``,
        ``mesh``, ``drag``.

    Raises
    ------
    ValueError
        If ``case`` is not ``"R1"`` or ``"R2"``.
    """
    if case not in RATTLE_CLUTCH:
        raise ValueError(f"case must be one of {sorted(RATTLE_CLUTCH)}, got {case!r}")
    omega = RATTLE_SPEED
    m = Model()
    m.add_inertia("flywheel", 0.0707)
    m.add_inertia("input", 0.0047)
    m.add_inertia("loose", 5e-4)
    m.prescribe(
        "flywheel",
        speed=omega,
        harmonics=[(2 * omega, RATTLE_ACCEL / (2 * omega) ** 2, math.pi / 2)],
    )
    m.set_speed("input", omega)
    m.set_speed("loose", omega * R_INPUT / R_LOOSE)
    m.add_spring(
        "clutch",
        "flywheel",
        "input",
        stiffness=RATTLE_CLUTCH[case] * units.nm_per_deg,
        damping=0.05,
    )
    m.add_clearance(
        "mesh",
        "input",
        "loose",
        stiffness=2e8,
        damping=200.0,
        backlash=R_LOOSE * 0.18 * units.deg,
        arms=(R_INPUT, R_LOOSE),
    )
    m.add_drag("drag", "loose", viscous=1e-4, coulomb=0.05, coulomb_speed=0.5)
    return m


# -- the neutral-rattle reference system of the pre-damper paper ------------------------
#: The paper's values.
PAPER_J1 = 0.0707  # kg m², flywheel
PAPER_J2 = 0.0047  # kg m², gearbox input (shaft + driving gear 3)
PAPER_IDLE_SPEED = 800 * units.rpm
PAPER_BACKLASH_DEG = 0.18
PAPER_HYSTERESIS = 1.2  # N m
PAPER_IDLE_ANGLE_DEG = 9.0
PAPER_MAIN_STIFFNESS = 15.44  # N m/deg, the conventional clutch's main damper spring
#: Table I's clutch stiffnesses, N m/deg.
PAPER_TABLE_I = (15.44, 7.5, 3.0, 1.5, 0.75, 0.5, 0.4, 0.3, 0.2, 0.1)


def neutral_rattle(
    *,
    clutch_stiffness: float = 0.2,
    idle_angle: float = PAPER_IDLE_ANGLE_DEG,
    main_stiffness: float = PAPER_MAIN_STIFFNESS,
    conventional: bool = False,
    hysteresis: float = PAPER_HYSTERESIS,
    hysteresis_reading: str = "loop_height",
    speed: float = PAPER_IDLE_SPEED,
    dominant_order: int = 1,
    acceleration: float = 300.0,
    secondary_ratio: float = 0.3,
    crank_angle: bool = False,
    j1: float = PAPER_J1,
    j2: float = PAPER_J2,
    loose_inertia: float = 5e-4,
    r_input: float = R_INPUT,
    r_loose: float = R_LOOSE,
    backlash: float = PAPER_BACKLASH_DEG,
    mesh_stiffness: float = 2e8,
    mesh_damping: float = 200.0,
    drag_coulomb: float = 0.05,
    drag_viscous: float = 1e-4,
) -> Model:
    """The neutral-gear rattle driveline of the clutch pre-damper paper (*Design and Analysis
    of Clutch Pre Damper to Reduce Neural Gear Rattle in Automotive Driveline*).

    A torque-driven flywheel (J1) → multi-stage clutch damper → gearbox input (J2, with
    the driving gear of radius ``r_input``) → backlash mesh → an unloaded loose gear
    (``loose_inertia``, radius ``r_loose``) held only by drag to ground. DOFs
    ``flywheel``, ``input``, ``loose``; elements ``clutch``, ``mesh``, ``drag``; load
    ``engine`` on the flywheel. Units at this edge are the paper's: N m/deg, degrees,
    N m; SI inside.

    From the paper: J1 = 0.0707, J2 = 0.0047 kg m², 800 rpm, backlash 0.18°, hysteresis
    1.2 N m, idle (pre-damper) stage 9° per side at ``clutch_stiffness`` N m/deg followed
    by the main spring 15.44 N m/deg (its conventional clutch; ``conventional=True``
    gives that single stage throughout), a torque-driven flywheel as in its Simulink
    model.

    Choices the paper leaves open (not fitted to any paper number):

    * Excitation: mean torque balancing the drag at the nominal speed plus engine orders
      1 and 2. The dominant order (1: the two-cylinder four-stroke's firing order, the
      paper's 83.8 rad/s forcing; or 2) has a torque amplitude ``(J1 + J2) *
      acceleration`` — the flywheel angular acceleration amplitude a rigid driveline
      would have (300 rad/s² ≈ 68 rpm peak-to-peak speed fluctuation at order 1, a
      typical diesel idle); the other order ``secondary_ratio`` of it. Time-based
      harmonics at the idle speed, or (``crank_angle=True``) harmonics of the flywheel's
      simulated angle.
    * ``hysteresis`` per stage, read as loop height (friction ±H/2) or, with
      ``hysteresis_reading="friction"``, as the friction torque; no viscous clutch damping.
    * Gears: base radii 30 mm / 45 mm, loose-gear inertia 5e-4 kg m² (a light commercial
      vehicle's 5-speed gearbox, typical values); mesh stiffness 2e8 N/m and damping
      200 N s/m (ElastoBacklash law); drag 0.05 N m Coulomb (tanh over 0.5 rad/s) plus
      1e-4 N m s/rad (oil churning at idle temperature, typical order).

    Parameters
    ----------
    clutch_stiffness : float
        Idle (pre-damper) stage stiffness, N m/deg (default 0.2; Table I's values are
        :data:`PAPER_TABLE_I`).
    idle_angle : float
        Travel of the idle stage per side, deg (default 9).
    main_stiffness : float
        Main damper spring stiffness, N m/deg (default 15.44).
    conventional : bool
        The conventional clutch: the main spring alone throughout, no idle stage.
    hysteresis : float
        Hysteresis per stage, N m (default 1.2), read as ``hysteresis_reading`` says.
    hysteresis_reading : str
        ``"loop_height"`` (friction ±H/2, default) or ``"friction"`` (friction ±H).
    speed : float
        Nominal idle speed of flywheel and input, rad/s (default 800 rpm =
        83.78 rad/s; the loose gear's is ``speed · r_input / r_loose``).
    dominant_order : int
        The engine order (1 or 2) with the main torque amplitude.
    acceleration : float
        Flywheel angular acceleration amplitude a rigid driveline would have, rad/s²
        (default 300); the dominant order's torque amplitude is ``(j1 + j2) ·
        acceleration``, N m.
    secondary_ratio : float
        The other order's torque amplitude as a fraction of the dominant one's, 1
        (default 0.3).
    crank_angle : bool
        Harmonics of the flywheel's simulated angle (:meth:`Model.add_angle_load`)
        instead of time-based harmonics at ``speed`` (:meth:`Model.add_load`).
    j1 : float
        Flywheel inertia, kg m² (default 0.0707).
    j2 : float
        Gearbox input inertia, kg m² (default 0.0047).
    loose_inertia : float
        Loose gear inertia, kg m² (default 5e-4).
    r_input : float
        Base radius of the driving gear on the input, m (default 0.030).
    r_loose : float
        Base radius of the loose gear, m (default 0.045).
    backlash : float
        Backlash as an angle of the loose gear, deg (default 0.18); the mesh
        clearance is ``r_loose · backlash`` along the line of action, m.
    mesh_stiffness : float
        Mesh stiffness along the line of action, N/m (default 2e8).
    mesh_damping : float
        Mesh damping along the line of action, N s/m (default 200).
    drag_coulomb : float
        Coulomb drag torque on the loose gear, N m (default 0.05; tanh over 0.5 rad/s).
    drag_viscous : float
        Viscous drag on the loose gear, N m s/rad (default 1e-4).

    Returns
    -------
    Model
        DOFs ``flywheel``, ``input``, ``loose``; elements ``clutch``, ``mesh``,
        ``drag``; load ``engine`` on the flywheel (mean torque balancing the drag at
        the nominal speed, N m, plus orders 1 and 2).

    Raises
    ------
    ValueError
        If ``speed``, ``clutch_stiffness``, ``main_stiffness``, ``idle_angle`` or
        ``acceleration`` is not positive, ``dominant_order`` is not 1 or 2, or a
        Model method rejects a value (naming the argument).
    """
    m = Model()
    omega = _checks_positive(speed, "speed")
    if dominant_order not in (1, 2):
        raise ValueError(f"dominant_order must be 1 or 2, got {dominant_order!r}")
    k_idle = _checks_positive(clutch_stiffness, "clutch_stiffness") * units.nm_per_deg
    k_main = _checks_positive(main_stiffness, "main_stiffness") * units.nm_per_deg
    travel = _checks_positive(idle_angle, "idle_angle") * units.deg
    m.add_inertia("flywheel", j1)
    m.add_inertia("input", j2)
    m.add_inertia("loose", loose_inertia)
    m.set_speed("flywheel", omega)
    m.set_speed("input", omega)
    m.set_speed("loose", omega * r_input / r_loose)
    if conventional:
        stages = [(60 * units.deg, k_main)]
    else:
        stages = [(travel, k_idle), (60 * units.deg, k_main)]
    m.add_clutch_damper(
        "clutch",
        "flywheel",
        "input",
        drive_stages=stages,
        hysteresis=hysteresis,
        hysteresis_reading=hysteresis_reading,
    )
    m.add_clearance(
        "mesh",
        "input",
        "loose",
        stiffness=mesh_stiffness,
        damping=mesh_damping,
        backlash=r_loose * backlash * units.deg,
        arms=(r_input, r_loose),
    )
    m.add_drag("drag", "loose", viscous=drag_viscous, coulomb=drag_coulomb, coulomb_speed=0.5)

    from gearcore.dynamics.driveline import mean_torque_for_balance

    mean = mean_torque_for_balance(m, "flywheel")
    main_amp = (j1 + j2) * _checks_positive(acceleration, "acceleration")
    amps = {dominant_order: main_amp, 3 - dominant_order: secondary_ratio * main_amp}
    if crank_angle:
        m.add_angle_load(
            "engine", "flywheel", mean=mean, orders=[(float(n), amps[n], 0.0) for n in (1, 2)]
        )
    else:
        m.add_load(
            "engine", "flywheel", mean=mean, harmonics=[(n * omega, amps[n], 0.0) for n in (1, 2)]
        )
    return m


def _checks_positive(value: float, name: str) -> float:
    from gearcore import _checks

    return _checks.positive(value, name)


__all__: list[str] = [
    "PAPER_BACKLASH_DEG",
    "PAPER_HYSTERESIS",
    "PAPER_IDLE_ANGLE_DEG",
    "PAPER_IDLE_SPEED",
    "PAPER_J1",
    "PAPER_J2",
    "PAPER_MAIN_STIFFNESS",
    "PAPER_TABLE_I",
    "RATTLE_ACCEL",
    "RATTLE_CLUTCH",
    "RATTLE_SPEED",
    "R_INPUT",
    "R_LOOSE",
    "neutral_rattle",
    "rattle_benchmark",
]
