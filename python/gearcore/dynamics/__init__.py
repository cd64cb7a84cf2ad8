"""Dynamics beyond one time integration: the linear picture (matrices, modes, Campbell
diagrams), closed-form driveline relations, nonlinear frequency responses and periodic
orbits with their stability.
"""

from gearcore.dynamics import driveline, linear, modal, nonlinear_response, periodic
from gearcore.dynamics.linear import LinearModel, linearize, natural_frequencies
from gearcore.dynamics.nonlinear_response import (
    FrequencyResponse,
    Settle,
    frequency_response,
    frequency_responses,
)

__all__ = [
    "FrequencyResponse",
    "LinearModel",
    "Settle",
    "driveline",
    "frequency_response",
    "frequency_responses",
    "linear",
    "linearize",
    "modal",
    "natural_frequencies",
    "nonlinear_response",
    "periodic",
]
