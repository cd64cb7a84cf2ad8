"""gearcore: vibration of gear trains (backlash, clutch dampers, mesh stiffness, defects)
and the NVH and condition-monitoring numbers computed from it.

A C++17 core (Eigen, SUNDIALS CVODE) integrates a lumped-parameter network in deviation
coordinates; this package builds models, runs them and reads the results. SI units
everywhere; :mod:`gearcore.units` converts at the edge.
"""

from gearcore import (
    chaos,
    driveline,
    ensembles,
    gears,
    indicators,
    limits,
    metrics,
    modal,
    periodic,
    perturb,
    plotting,
    plotting_ensemble,
    plotting_response,
    presets,
    recording,
    severity,
    signal,
    spectrum,
    tsa,
    uncertainty,
    units,
)
from gearcore._version import __version__
from gearcore.ensembles import Ensemble, ensemble, tolerance_check
from gearcore.errors import IntegrationError, SweepInterrupted
from gearcore.frequency_response import (
    FrequencyResponse,
    Settle,
    frequency_response,
    frequency_responses,
)
from gearcore.limits import set_limits
from gearcore.linear import LinearModel, linearize, natural_frequencies
from gearcore.model import Model
from gearcore.modelfile import load_model
from gearcore.recording import Recording, read_recording
from gearcore.simulate import simulate
from gearcore.solution import Solution
from gearcore.solution_file import load_solution
from gearcore.sweep import sweep

__all__ = [
    "Ensemble",
    "FrequencyResponse",
    "IntegrationError",
    "LinearModel",
    "Model",
    "Recording",
    "Settle",
    "Solution",
    "SweepInterrupted",
    "__version__",
    "chaos",
    "driveline",
    "ensemble",
    "ensembles",
    "frequency_response",
    "frequency_responses",
    "gears",
    "limits",
    "linearize",
    "load_model",
    "load_solution",
    "metrics",
    "modal",
    "periodic",
    "perturb",
    "plotting",
    "plotting_ensemble",
    "plotting_response",
    "natural_frequencies",
    "simulate",
    "indicators",
    "presets",
    "read_recording",
    "recording",
    "set_limits",
    "severity",
    "signal",
    "spectrum",
    "sweep",
    "tolerance_check",
    "tsa",
    "uncertainty",
    "units",
]
