"""Running models: one time integration (:func:`simulate`), many variants on C++ threads
(:func:`sweep`), and ensembles of perturbed replicates (:func:`ensemble`, with the
perturbations of :mod:`~gearcore.simulation.perturb`).
"""

from gearcore.simulation import ensembles, perturb, run, sweeps
from gearcore.simulation.ensembles import Ensemble, Section, ensemble, tolerance_check
from gearcore.simulation.run import simulate
from gearcore.simulation.sweeps import sweep

__all__ = [
    "Ensemble",
    "Section",
    "ensemble",
    "ensembles",
    "perturb",
    "run",
    "simulate",
    "sweep",
    "sweeps",
    "tolerance_check",
]
