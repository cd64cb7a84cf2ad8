"""Analysis of signals, simulated or measured: statistics and their uncertainty, spectra,
time-synchronous averaging, gear condition indicators, vibration severity, chaos verdicts.

Every function takes arrays (or a :class:`~gearcore.Solution` / :class:`~gearcore.Recording`
where it says so) and knows nothing of how they were made.
"""

from gearcore.analysis import chaos, indicators, severity, signal, spectrum, tsa, uncertainty

__all__ = ["chaos", "indicators", "severity", "signal", "spectrum", "tsa", "uncertainty"]
