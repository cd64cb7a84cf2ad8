"""Saving a :class:`gearcore.Solution` to NPZ and loading it back with its whole API.

The file holds every raw channel (at the solver's output grid, before any decimation),
the event table, the statistics and status, and the model as a TOML model file: a
loaded solution plots, computes exact RMS values and rattle metrics like a fresh one.
Nothing in the file is executed (``numpy.load`` with ``allow_pickle=False``).
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np

__all__ = ["load_solution", "save_solution"]

_CHANNELS = ("t", "position", "velocity", "acceleration", "acceleration_square_integral",
             "force", "reaction", "mode")
_FORMAT = 1


def save_solution(sol, path: str | Path) -> Path:
    """Write ``sol`` to ``path`` (``.npz`` appended if missing); returns the path.

    Parameters
    ----------
    sol : gearcore.Solution
        The solution (a partial one from an :class:`gearcore.IntegrationError` too).
    path : str or pathlib.Path
        File to write (overwritten); ``.npz`` is appended when it has another suffix.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    from gearcore.modelfile import to_toml

    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    raw = sol._raw
    meta = {
        "format": _FORMAT, "dof_names": list(raw.dof_names),
        "element_names": list(raw.element_names), "prescribed": [bool(p) for p in raw.prescribed],
        "status": int(raw.status), "flag_name": raw.flag_name, "message": raw.message,
        "t_reached": float(raw.t_reached), "stats": dict(raw.stats.as_dict()),
        "exact_rms": bool(raw.exact_rms), "oversample": sol.oversample,
    }
    arrays = {name: np.asarray(getattr(raw, name)) for name in _CHANNELS}
    events = raw.event_table
    arrays.update({f"event_{k}": np.asarray(v) for k, v in events.items()})
    arrays["final_state"] = np.asarray(raw.final_state, dtype=float)
    np.savez_compressed(path, meta=np.array(json.dumps(meta)),
                        model=np.array(to_toml(sol.model)), **arrays)
    return path


class _Stats(dict):
    def as_dict(self) -> dict:
        return dict(self)


def load_solution(path: str | Path):
    """A :class:`gearcore.Solution` read from a file written by :meth:`Solution.save`.

    Parameters
    ----------
    path : str or pathlib.Path
        The NPZ file.

    Returns
    -------
    gearcore.Solution
        The solution with its model, signals (read-only), events and statistics.

    Raises
    ------
    ValueError
        If the file cannot be read, is not a gearcore solution file, or has an
        unsupported format version.
    """
    from gearcore.modelfile import read_model
    from gearcore.solution import Solution

    path = Path(path)
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a gearcore solution file: {exc}") from None
    with data:
        try:
            meta = json.loads(str(data["meta"]))
            model, _ = read_model(str(data["model"]), f"{path}[model]")
            channels = {name: data[name] for name in _CHANNELS}
            events = {k: data[f"event_{k}"] for k in ("t", "element", "from_mode", "to_mode",
                                                      "rate")}
            final_state = data["final_state"]
        except KeyError as exc:
            raise ValueError(f"{path}: not a gearcore solution file (missing {exc})") from None
    if meta.get("format") != _FORMAT:
        raise ValueError(f"{path}: unsupported solution file format {meta.get('format')!r}")
    for value in channels.values():
        value.setflags(write=False)
    raw = SimpleNamespace(
        dof_names=meta["dof_names"], element_names=meta["element_names"],
        prescribed=meta["prescribed"], status=meta["status"], flag_name=meta["flag_name"],
        message=meta["message"], t_reached=meta["t_reached"], stats=_Stats(meta["stats"]),
        exact_rms=meta["exact_rms"], filled=len(channels["t"]), capacity=len(channels["t"]),
        final_state=list(final_state), event_table=events, **channels)
    return Solution(raw, model, meta["oversample"])
