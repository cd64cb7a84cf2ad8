"""Running models: one time integration (:func:`simulate`), many variants on C++ threads
(:func:`sweep`), ensembles of perturbed replicates (:func:`ensemble`, with the
perturbations of :mod:`~gearcore.simulation.perturb`), and calibration of unknown
parameters against targets (:func:`calibrate`).
"""

from gearcore.simulation import calibration, ensembles, perturb, run, sweeps
from gearcore.simulation.calibration import Calibration, calibrate
from gearcore.simulation.ensembles import Ensemble, Section, ensemble, tolerance_check
from gearcore.simulation.run import simulate
from gearcore.simulation.sweeps import sweep

__all__ = [
    "Calibration",
    "Ensemble",
    "Section",
    "calibrate",
    "calibration",
    "ensemble",
    "ensembles",
    "perturb",
    "run",
    "simulate",
    "sweep",
    "sweeps",
    "tolerance_check",
]
