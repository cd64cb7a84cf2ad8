"""The model: records of DOFs, elements and loads (:mod:`~gearcore.model.specs`), the
:class:`Model` builder over them (:mod:`~gearcore.model.builder`), their assembly into
the C++ network (:mod:`~gearcore.model.assemble`) and parameter paths into them
(:mod:`~gearcore.model.paths`)."""

from gearcore.model import specs
from gearcore.model.builder import CLUTCH_END_STOP_STIFFNESS, CLUTCH_FRICTION_SPEED, Model

__all__ = ["CLUTCH_END_STOP_STIFFNESS", "CLUTCH_FRICTION_SPEED", "Model", "specs"]
