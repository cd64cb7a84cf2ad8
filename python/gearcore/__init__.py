"""gearcore: vibration of gear trains (backlash, clutch dampers, mesh stiffness, defects)
and the NVH and condition-monitoring numbers computed from it.

A C++17 core (Eigen, SUNDIALS CVODE) integrates a lumped-parameter network in deviation
coordinates; this package builds models, runs them and reads the results. SI units
everywhere; :mod:`gearcore.units` converts at the edge.

The package is laid out by role: :mod:`~gearcore.model` (the model as data),
:mod:`~gearcore.gears` (geometry, stiffness, errors, defects), :mod:`~gearcore.simulation`
(simulate, sweep, ensemble, calibrate), :mod:`~gearcore.results` (Solution, Recording, metrics),
:mod:`~gearcore.analysis` (statistics, spectra, TSA, indicators, severity),
:mod:`~gearcore.dynamics` (linear, modal, frequency response, periodic orbits),
:mod:`~gearcore.excitation` (engine torque from cylinder pressure, speed-fluctuation fits),
:mod:`~gearcore.io` (one module per file format), :mod:`~gearcore.plotting`,
:mod:`~gearcore.presets` and :mod:`~gearcore.studies`. The names below are the front door;
the analysis modules are also reachable by their short names (``gc.signal``,
``gc.spectrum``, ...).
"""

from gearcore import (
    analysis,
    dynamics,
    excitation,
    gears,
    io,
    limits,
    model,
    plotting,
    presets,
    results,
    simulation,
    units,
)
from gearcore._version import __version__
from gearcore.analysis import chaos, indicators, severity, signal, spectrum, tsa, uncertainty
from gearcore.dynamics import driveline, modal, periodic
from gearcore.dynamics.linear import LinearModel, linearize, natural_frequencies
from gearcore.dynamics.nonlinear_response import (
    FrequencyResponse,
    Settle,
    frequency_response,
    frequency_responses,
)
from gearcore.errors import IntegrationError, SweepInterrupted
from gearcore.io.model_file import load_model
from gearcore.limits import set_limits
from gearcore.model import Model
from gearcore.results import metrics
from gearcore.results.recording import Recording, read_recording
from gearcore.results.solution import Solution, load_solution
from gearcore.simulation import perturb
from gearcore.simulation.calibration import Calibration, calibrate
from gearcore.simulation.ensembles import Ensemble, ensemble, tolerance_check
from gearcore.simulation.run import simulate
from gearcore.simulation.sweeps import sweep

__all__ = [
    "Calibration",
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
    "analysis",
    "calibrate",
    "chaos",
    "driveline",
    "dynamics",
    "ensemble",
    "excitation",
    "frequency_response",
    "frequency_responses",
    "gears",
    "indicators",
    "io",
    "limits",
    "linearize",
    "load_model",
    "load_solution",
    "metrics",
    "modal",
    "model",
    "natural_frequencies",
    "periodic",
    "perturb",
    "plotting",
    "presets",
    "read_recording",
    "results",
    "set_limits",
    "severity",
    "signal",
    "simulate",
    "simulation",
    "spectrum",
    "sweep",
    "tolerance_check",
    "tsa",
    "uncertainty",
    "units",
]


def __dir__() -> list[str]:
    """The public names (what ``__all__`` lists), for tab completion."""
    return sorted(__all__)
