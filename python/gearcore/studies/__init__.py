"""The reference studies: each runs a seed paper's question end to end and writes its
figures (PNG), tables (CSV, Markdown), sounds (WAV) and a generated report."""

from gearcore.studies import rack_defects  # the module: rack_defects.run(out)
from gearcore.studies.clutch_stiffness import clutch_stiffness_sweep
from gearcore.studies.tooth_defect_severity import tooth_defect_severity

__all__ = ["clutch_stiffness_sweep", "rack_defects", "tooth_defect_severity"]
