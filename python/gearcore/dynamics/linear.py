"""Linear picture at rest: matrices and natural frequencies."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gearcore import _core
from gearcore.model import Model


@dataclass(frozen=True)
class LinearModel:
    """The linearization at rest over the free DOFs (prescribed DOFs held fixed).

    ``M q'' + C q' + K q = 0`` for the n free DOFs.

    Attributes
    ----------
    dofs : list of str, length n
        Names of the free DOFs, in row order.
    mass : numpy.ndarray, shape (n,)
        Diagonal of M: kg m² for rotations, kg for translations.
    stiffness : numpy.ndarray, shape (n, n)
        K in SI units: N m/rad between rotations, N/m between translations, N/rad
        across.
    damping : numpy.ndarray, shape (n, n)
        C, the units of K times s.
    rigid_body_modes : int
        Number of rigid-body (zero-frequency) modes, counted from connectivity.
    """

    dofs: list[str]
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    rigid_body_modes: int


def linearize(model: Model) -> LinearModel:
    """Mass, stiffness and damping matrices of ``model`` linearized at rest.

    Every element contributes its rest stiffness and damping (a clearance counts as
    closed); :func:`gearcore.dynamics.modal.modal` linearizes with open clearances or about a
    deflection.

    Parameters
    ----------
    model : gearcore.Model
        The model.

    Returns
    -------
    LinearModel
        The matrices over the free DOFs, SI units.

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`gearcore.Model` or is incomplete.
    """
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

    Parameters
    ----------
    model : gearcore.Model
        The model.

    Returns
    -------
    numpy.ndarray, shape (n_free - rigid_body_modes,)
        The undamped natural frequencies, rad/s, ascending.

    Raises
    ------
    ValueError
        If ``model`` is not a :class:`gearcore.Model` or is incomplete.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    return np.asarray(_core.natural_frequencies(model._core))
