"""Saving a :class:`gearcore.Solution` to NPZ and loading it back with its whole API.

The file holds every raw channel (at the solver's output grid, before any decimation),
the event table, the statistics and status, and the model as a TOML model file: a
loaded solution plots, computes exact RMS values and rattle metrics like a fresh one.
Nothing in the file is executed (``numpy.load`` with ``allow_pickle=False``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

from gearcore import _checks

if TYPE_CHECKING:
    from gearcore.model import Model

__all__ = ["read_solution", "save_solution"]

_CHANNELS = (
    "t",
    "position",
    "velocity",
    "acceleration",
    "acceleration_square_integral",
    "force",
    "reaction",
    "mode",
)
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
    from gearcore.io.model_file import to_toml

    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    raw = sol._raw
    meta = {
        "format": _FORMAT,
        "dof_names": list(raw.dof_names),
        "element_names": list(raw.element_names),
        "prescribed": [bool(p) for p in raw.prescribed],
        "status": int(raw.status),
        "flag_name": raw.flag_name,
        "message": raw.message,
        "t_reached": float(raw.t_reached),
        "stats": dict(raw.stats.as_dict()),
        "exact_rms": bool(raw.exact_rms),
        "oversample": sol.oversample,
    }
    arrays = {name: np.asarray(getattr(raw, name)) for name in _CHANNELS}
    events = raw.event_table
    arrays.update({f"event_{k}": np.asarray(v) for k, v in events.items()})
    arrays["final_state"] = np.asarray(raw.final_state, dtype=float)
    arrays["meta"] = np.array(json.dumps(meta))
    arrays["model"] = np.array(to_toml(sol.model))
    # numpy's stub checks **arrays against allow_pickle: bool as well; they are arrays.
    np.savez_compressed(path, **arrays)  # type: ignore[arg-type]
    return path


class _Stats(dict):
    def as_dict(self) -> dict:
        return dict(self)


def read_solution(path: str | Path) -> tuple[SimpleNamespace, Model, int]:
    """What a file written by :meth:`gearcore.Solution.save` holds: the solver's raw
    result, the model and the oversampling factor (:func:`gearcore.load_solution` makes
    the :class:`gearcore.Solution` of them).

    Parameters
    ----------
    path : str or pathlib.Path
        The NPZ file.

    Returns
    -------
    raw : types.SimpleNamespace
        The raw result as the C++ core returns it: signals (read-only), events,
        statistics, status.
    model : gearcore.Model
        The model the solution was computed from.
    oversample : int
        The decimation factor the solution was computed with.

    Raises
    ------
    ValueError
        If the file cannot be read (missing, corrupt, truncated, Python objects: never
        unpickled), its arrays exceed ``max_data_bytes`` (:mod:`gearcore.limits`,
        checked from the headers before any data is read), it is not a gearcore
        solution file (a member missing, of the wrong type or shape, or inconsistent
        with the others or the model), or has an unsupported format version; the
        message names the file and the member.
    """
    from gearcore.io import _safe_npz
    from gearcore.io.model_file import read_model

    path = Path(path)
    where = str(path)
    data = _safe_npz.read_arrays(path, "a gearcore solution file")
    missing = [
        k
        for k in ("meta", "model", *_CHANNELS, *(f"event_{k}" for k in _EVENTS), "final_state")
        if k not in data
    ]
    if missing:
        raise ValueError(f"{where}: not a gearcore solution file (missing {missing})")
    meta = _safe_npz.json_member(data, "meta", where)
    if meta.get("format") != _FORMAT:
        raise ValueError(
            f"{where}: unsupported solution file format {_checks.brief(meta.get('format'))}"
        )
    _check_meta(meta, where)
    text = data["model"]
    if text.shape != () or text.dtype.kind != "U":
        raise ValueError(
            f"{where}: 'model' must be a model file's text (a 0-d string array), "
            f"got dtype {text.dtype} shape {text.shape}"
        )
    model, _ = read_model(str(text), f"{where}[model]")
    if model.dofs != meta["dof_names"] or model.elements != meta["element_names"]:
        raise ValueError(
            f"{where}: meta names DOFs {_checks.brief(meta['dof_names'])} and "
            f"elements {_checks.brief(meta['element_names'])}, the model "
            f"{_checks.brief(model.dofs)} and {_checks.brief(model.elements)}"
        )
    channels = {name: data[name] for name in _CHANNELS}
    events = {k: data[f"event_{k}"] for k in _EVENTS}
    _check_arrays(channels, events, data["final_state"], meta, where)
    for value in channels.values():
        value.setflags(write=False)
    raw = SimpleNamespace(
        dof_names=meta["dof_names"],
        element_names=meta["element_names"],
        prescribed=meta["prescribed"],
        status=meta["status"],
        flag_name=meta["flag_name"],
        message=meta["message"],
        t_reached=meta["t_reached"],
        stats=_Stats(meta["stats"]),
        exact_rms=meta["exact_rms"],
        filled=len(channels["t"]),
        capacity=len(channels["t"]),
        final_state=list(data["final_state"]),
        event_table=events,
        **channels,
    )
    return raw, model, meta["oversample"]


_EVENTS = ("t", "element", "from_mode", "to_mode", "rate")
_KIND = {"i": "an integer", "f": "a float"}
# What save_solution writes in "meta" (key -> test, what it must be).
_META = {
    "dof_names": (
        lambda v: isinstance(v, list) and all(isinstance(x, str) for x in v),
        "a list of DOF names",
    ),
    "element_names": (
        lambda v: isinstance(v, list) and all(isinstance(x, str) for x in v),
        "a list of element names",
    ),
    "prescribed": (
        lambda v: isinstance(v, list) and all(isinstance(x, bool) for x in v),
        "a list of true/false",
    ),
    "status": (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
    "flag_name": (lambda v: isinstance(v, str), "a string"),
    "message": (lambda v: isinstance(v, str), "a string"),
    "t_reached": (
        lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v),
        "a finite number (s)",
    ),
    "stats": (
        lambda v: (
            isinstance(v, dict)
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v.values())
        ),
        "an object of numbers",
    ),
    "exact_rms": (lambda v: isinstance(v, bool), "true or false"),
    "oversample": (
        lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1,
        "an integer >= 1",
    ),
}


def _check_meta(meta: dict, where: str) -> None:
    for key, (ok, form) in _META.items():
        if key not in meta:
            raise ValueError(f"{where}: not a gearcore solution file (meta has no {key!r})")
        if not ok(meta[key]):
            raise ValueError(f"{where}: meta.{key} must be {form}, got {_checks.brief(meta[key])}")
    if len(meta["prescribed"]) != len(meta["dof_names"]):
        raise ValueError(
            f"{where}: meta.prescribed has {len(meta['prescribed'])} entries for "
            f"{len(meta['dof_names'])} DOFs"
        )


def _check_arrays(
    channels: dict, events: dict, final_state: np.ndarray, meta: dict, where: str
) -> None:
    """Kinds and shapes of the arrays, against the names in meta: every later access
    (``sol.velocity(dof)``, ``sol.events``) indexes them without further checks."""
    n_dof, n_el = len(meta["dof_names"]), len(meta["element_names"])
    t = channels["t"]
    if t.ndim != 1 or t.dtype.kind != "f":
        raise ValueError(
            f"{where}: 't' must be a 1-D float array, got dtype {t.dtype} shape {t.shape}"
        )
    n = t.size
    rows = {
        "position": n_dof,
        "velocity": n_dof,
        "acceleration": n_dof,
        "acceleration_square_integral": n_dof,
        "reaction": n_dof,
        "force": n_el,
        "mode": n_el,
    }
    for name, count in rows.items():
        a = channels[name]
        kind = "i" if name == "mode" else "f"
        if a.shape != (count, n) or a.dtype.kind != kind:
            raise ValueError(
                f"{where}: {name!r} must be {_KIND[kind]} array of shape "
                f"{(count, n)}, got dtype {a.dtype} shape {a.shape}"
            )
    m = events["t"].shape
    for k in _EVENTS:
        a = events[k]
        kind = "f" if k in ("t", "rate") else "i"
        if a.ndim != 1 or a.shape != m or a.dtype.kind != kind:
            raise ValueError(
                f"{where}: 'event_{k}' must be {_KIND[kind]} 1-D array of "
                f"shape {m} (as 'event_t'), got dtype {a.dtype} shape {a.shape}"
            )
    bad = (events["element"] < 0) | (events["element"] >= n_el)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{where}: event_element[{i}] = {int(events['element'][i])} is not an "
            f"element index (the model has {n_el} elements)"
        )
    if final_state.ndim != 1 or final_state.dtype.kind != "f":
        raise ValueError(
            f"{where}: 'final_state' must be a 1-D float array, got dtype "
            f"{final_state.dtype} shape {final_state.shape}"
        )
