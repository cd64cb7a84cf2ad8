"""Ready-made models: the benchmark cases used by the benchmarks, tests and studies.

- :mod:`~gearcore.presets.rattle`: the idle-rattle cases R1/R2 and the neutral-rattle
  paper's driveline;
- :mod:`~gearcore.presets.gear_pair`: the 6-DOF gear pair of Abd-elhalim et al.;
- :mod:`~gearcore.presets.rack`: the dual-idler gear–rack safety device (Han et al. 2025,
  doi:10.59400/sv3284).

Every public name of the three is available here.
"""

from gearcore.presets import gear_pair, rack, rattle
from gearcore.presets.gear_pair import GEAR_PAIR_6DOF, defect, gear_pair_6dof, mesh_deflection
from gearcore.presets.rack import (
    DUAL_IDLER_RACK,
    dual_idler_geometry,
    dual_idler_rack,
    housing_severity,
)
from gearcore.presets.rattle import (
    PAPER_BACKLASH_DEG,
    PAPER_HYSTERESIS,
    PAPER_IDLE_ANGLE_DEG,
    PAPER_IDLE_SPEED,
    PAPER_J1,
    PAPER_J2,
    PAPER_MAIN_STIFFNESS,
    PAPER_TABLE_I,
    R_INPUT,
    R_LOOSE,
    RATTLE_ACCEL,
    RATTLE_CLUTCH,
    RATTLE_SPEED,
    neutral_rattle,
    rattle_benchmark,
)

__all__ = [
    "DUAL_IDLER_RACK",
    "GEAR_PAIR_6DOF",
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
    "defect",
    "dual_idler_geometry",
    "dual_idler_rack",
    "gear_pair",
    "gear_pair_6dof",
    "housing_severity",
    "mesh_deflection",
    "neutral_rattle",
    "rack",
    "rattle",
    "rattle_benchmark",
]
