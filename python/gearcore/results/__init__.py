"""Results: a simulated :class:`Solution` and a measured :class:`Recording`, read by the same
names, and the NVH metrics computed from them (:mod:`~gearcore.results.metrics`).

File formats live in :mod:`gearcore.io`, figures in :mod:`gearcore.plotting`.
"""

from gearcore.results import metrics, recording, solution
from gearcore.results.recording import Recording
from gearcore.results.solution import Solution

__all__ = ["Recording", "Solution", "metrics", "recording", "solution"]
