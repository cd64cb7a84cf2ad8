"""The reference studies: each runs a seed paper's question end to end and writes its
figures (PNG), tables (CSV, Markdown), sounds (WAV) and a generated report.

- :mod:`~gearcore.studies.clutch_stiffness` (the pre-damper paper):
  :func:`~gearcore.studies.clutch_stiffness.clutch_stiffness_sweep`;
- :mod:`~gearcore.studies.rattle_map` (the pre-damper paper's question as a map):
  :func:`~gearcore.studies.rattle_map.run`;
- :mod:`~gearcore.studies.clutch_calibration` (the pre-damper paper's unknowns fitted to
  its Table I): :func:`~gearcore.studies.clutch_calibration.run`;
- :mod:`~gearcore.studies.tooth_defect_severity` (Abd-elhalim et al.):
  :func:`~gearcore.studies.tooth_defect_severity.run`;
- :mod:`~gearcore.studies.rack_defects` (Han et al. 2025, doi:10.59400/sv3284):
  :func:`~gearcore.studies.rack_defects.run`;
- :mod:`~gearcore.studies.demo`: the main job, the benchmark cases and the three studies.
"""

from gearcore.studies import (
    clutch_calibration,
    clutch_stiffness,
    demo,
    rack_defects,
    rattle_map,
    tooth_defect_severity,
)
from gearcore.studies.clutch_stiffness import clutch_stiffness_sweep

__all__ = [
    "clutch_calibration",
    "clutch_stiffness",
    "clutch_stiffness_sweep",
    "demo",
    "rack_defects",
    "rattle_map",
    "tooth_defect_severity",
]
