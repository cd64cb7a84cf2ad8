"""Linear picture at rest: matrices and natural frequencies."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gearcore import _core
from gearcore.model import Model


@dataclass(frozen=True)
class LinearModel:
    """The linearization at rest over the free DOFs (prescribed DOFs held fixed).

    ``M q'' + C q' + K q = 0``: ``mass`` (kg m^2 or kg) is the diagonal of M, ``stiffness``
    and ``damping`` are K and C in SI units; ``dofs`` names the rows.
    ``rigid_body_modes`` is counted from connectivity.
    """

    dofs: list[str]
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    rigid_body_modes: int


def linearize(model: Model) -> LinearModel:
    """Mass, stiffness and damping matrices of ``model`` linearized at rest."""
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    raw = _core.linearize_at_rest(model._core)
    names = model.dofs
    return LinearModel(
        dofs=[names[i] for i in raw["free_dofs"]],
        mass=np.asarray(raw["mass"]),
        stiffness=np.asarray(raw["stiffness"]),
        damping=np.asarray(raw["damping"]),
        rigid_body_modes=int(raw["rigid_body_modes"]),
    )


def natural_frequencies(model: Model) -> np.ndarray:
    """Undamped natural frequencies, rad/s, ascending.

    From the linearization at rest (:func:`linearize`) with prescribed DOFs held fixed.
    Rigid-body modes are excluded: their number comes from the model's connectivity
    (a group of DOFs joined by stiffness that admits a rigid motion and is tied neither
    to ground nor to a prescribed DOF), not from a threshold on small eigenvalues.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    return np.asarray(_core.natural_frequencies(model._core))
