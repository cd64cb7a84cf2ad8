"""Gears: involute geometry (:mod:`~gearcore.gears.geometry`), tooth-pair mesh stiffness
(:mod:`~gearcore.gears.stiffness`), tooth and rack errors (:mod:`~gearcore.gears.errors`) and
localized defects (:mod:`~gearcore.gears.defects`).

The geometry follows ISO 21771:2007 (cylindrical involute gears and gear pairs), the
stiffness ISO 6336-1:2006, clause 9 (Method B). Every public name of the four is
available here: ``gc.gears.GearPair``.
"""

from gearcore.gears import defects, errors, geometry, stiffness
from gearcore.gears._values import MIN_TEETH, teeth_count, tooth_index
from gearcore.gears.defects import ToothDefect
from gearcore.gears.errors import (
    RACK_PITCH_LIMIT,
    RACK_POSITION_LIMIT,
    RackErrors,
    gear_mesh_phase_offset,
    offline_contact,
    rack_mesh_phase_offset,
)
from gearcore.gears.geometry import Gear, GearPair, Rack, inverse_involute, involute
from gearcore.gears.stiffness import (
    ISO_STIFFNESS_UNIT,
    LIGHT_LOAD,
    PairStiffness,
    mesh_table,
    rectangular_wave,
)

__all__ = [
    "ISO_STIFFNESS_UNIT",
    "LIGHT_LOAD",
    "MIN_TEETH",
    "RACK_PITCH_LIMIT",
    "RACK_POSITION_LIMIT",
    "Gear",
    "GearPair",
    "PairStiffness",
    "Rack",
    "RackErrors",
    "ToothDefect",
    "defects",
    "errors",
    "gear_mesh_phase_offset",
    "geometry",
    "inverse_involute",
    "involute",
    "mesh_table",
    "offline_contact",
    "rack_mesh_phase_offset",
    "rectangular_wave",
    "stiffness",
    "teeth_count",
    "tooth_index",
]
