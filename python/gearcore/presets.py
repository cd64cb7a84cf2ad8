"""Ready-made models: the benchmark cases used by the benchmarks, tests and studies."""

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

    After the neutral-rattle seed (DESIGN.md §1A): the flywheel is prescribed at 800 rpm
    with an order-2 angular acceleration of 300 rad/s² (position harmonic
    ``300/(2Ω)²`` at ``2Ω``, phase π/2); the clutch is a spring-damper (damping
    0.05 N m s/rad) to the input inertia J2 = 0.0047 kg m²; the gear mesh is a clearance
    on ``δ = 0.030·θ_input − 0.045·θ_loose`` (k = 2e8 N/m, c = 200 N s/m, backlash
    0.045 m × 0.18°, ElastoBacklash law); the loose gear (J4 = 5e-4 kg m²) has drag to
    ground (viscous 1e-4 N m s/rad, Coulomb 0.05 N m, tanh speed 0.5 rad/s). Nominal
    speeds Ω and Ω·0.030/0.045; zero initial deviations.

    case : ``"R1"`` (clutch 0.2 N m/deg: start-up impacts for about 0.2 s, then steady
        contact; not chaotic) or ``"R2"`` (15.44 N m/deg: double-sided impacts
        throughout, chaotic: compare statistics, not trajectories).
    """
    if case not in RATTLE_CLUTCH:
        raise ValueError(f"case must be one of {sorted(RATTLE_CLUTCH)}, got {case!r}")
    omega = RATTLE_SPEED
    m = Model()
    m.add_inertia("flywheel", 0.0707)
    m.add_inertia("input", 0.0047)
    m.add_inertia("loose", 5e-4)
    m.prescribe("flywheel", speed=omega,
                harmonics=[(2 * omega, RATTLE_ACCEL / (2 * omega) ** 2, math.pi / 2)])
    m.set_speed("input", omega)
    m.set_speed("loose", omega * R_INPUT / R_LOOSE)
    m.add_spring("clutch", "flywheel", "input",
                 stiffness=RATTLE_CLUTCH[case] * units.nm_per_deg, damping=0.05)
    m.add_clearance("mesh", "input", "loose", stiffness=2e8, damping=200.0,
                    backlash=R_LOOSE * 0.18 * units.deg, arms=(R_INPUT, R_LOOSE))
    m.add_drag("drag", "loose", viscous=1e-4, coulomb=0.05, coulomb_speed=0.5)
    return m
