"""Files, one module per format: model files (TOML: read by
:mod:`~gearcore.io.model_file`, written by :mod:`~gearcore.io.model_writer`), saved solutions
(NPZ, :mod:`~gearcore.io.solution_file`) and measured recordings (CSV, WAV, NPZ,
:mod:`~gearcore.io.recording_files`). Every reader refuses hostile input with a clear error
(NPZ members are checked from their headers before any data is read; sizes within
:mod:`gearcore.limits`).

The formats know the package's records and raw results, not its classes' file methods:
:meth:`gearcore.Solution.save`, :func:`gearcore.load_solution`,
:meth:`gearcore.Recording.from_csv` and :func:`gearcore.read_recording` call in here.
"""

from gearcore.io import model_file, model_writer, recording_files, solution_file
from gearcore.io.model_file import load_model

__all__ = [
    "load_model",
    "model_file",
    "model_writer",
    "recording_files",
    "solution_file",
]
