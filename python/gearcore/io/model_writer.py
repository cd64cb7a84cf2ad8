"""Writing model files: a model's records as TOML (the format: :mod:`gearcore.io.model_file`).

The writer needs only the records (:mod:`gearcore.model.specs`), so
:meth:`gearcore.Model.to_toml` uses it without depending on the reader, which builds
models through :class:`gearcore.Model`'s methods.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterable
from typing import Any

import numpy as np

from gearcore import gears
from gearcore.model import specs

__all__ = ["SIMULATION_KEYS", "toml_of_specs"]

#: Keys of the optional [simulation] table, passed to :func:`gearcore.simulate`.
SIMULATION_KEYS = {
    "t_end": "s",
    "dt": "s",
    "t0": "s",
    "rtol": "–",
    "method": "bdf|adams",
    "max_step": "s",
    "max_steps": "–",
    "exact_rms": "bool",
    "oversample": "–",
}
_UNITS = {
    "inertia": "kg m²",
    "mass": "kg",
    "speed": "rad/s or m/s",
    "acceleration": "rad/s² or m/s²",
    "position": "rad or m",
    "initial_position": "rad or m",
    "initial_velocity": "rad/s or m/s",
    "stiffness": "N m/rad or N/m (per unit of the deflection)",
    "damping": "N m s/rad or N s/m",
    "backlash": "rad or m (of the deflection)",
    "viscous": "N m s/rad or N s/m",
    "coulomb": "N m or N",
    "coulomb_speed": "rad/s or m/s",
    "arms": "m (or 1 for unit arms)",
    "mean": "N m or N",
    "harmonics": "(omega rad/s, amplitude, phase rad)",
    "orders": "(order, amplitude N m, phase rad)",
    "hysteresis": "N m",
    "friction_speed": "rad/s",
    "friction_law": '"tanh" or "stick_slip"',
    "end_stop_stiffness": "N m/rad",
    "drive_stages": "(end angle rad, stiffness N m/rad)",
    "coast_stages": "(end angle rad, stiffness N m/rad)",
    "pair": "gearcore.gears.GearPair: Gear fields, lengths m, angles rad",
    "base_radii": "m",
    "teeth": "(pinion, gear)",
    "face_width": "m",
    "phase_offset": "rad of pinion angle",
    "pinion_errors": "m per tooth",
    "gear_errors": "m per tooth",
    "defects": "ToothDefect: width m, depth m, k_unit N/m per m",
    "jump_threshold": "of the mean mesh stiffness",
    "jump_width": "of the mesh period",
    "lateral": 'DOFs along the line of action ("" for none)',
}
#: Units of a gear mesh's ``stiffness`` (a PairStiffness table, not a number).
_PAIR_STIFFNESS_UNIT = "PairStiffness: period, knots rad of pinion angle; cubics N/m, error m"


_GEAR_FIELDS = {f.name: f.default for f in dataclasses.fields(gears.Gear)}
_DEFECT_FIELDS = {f.name: f.default for f in dataclasses.fields(gears.ToothDefect)}
_RACK_FIELDS = {f.name: f.default for f in dataclasses.fields(gears.Rack)}


def _to_table(value: Any) -> Any:
    """A model argument as plain TOML data: gear objects as tables of their constructor
    arguments (defaults left out), tuples and arrays as lists, None in ``lateral`` as ""."""
    if isinstance(value, gears.GearPair):
        out = {
            "pinion": _to_table(value.pinion),
            "rack" if value.is_rack else "gear": _to_table(value.gear),
        }
        centre = getattr(value, "_centre_distance_arg", None)
        if centre is not None:
            out["centre_distance"] = centre
        return out
    if isinstance(value, gears.RackErrors):
        out = {"pitch": value.pitch}
        if value.pitch_deviations:
            out["pitch_deviations"] = [[j, f] for j, f in value.pitch_deviations.items()]
        if value.centre_steps:
            out["centre_steps"] = _to_table(value.centre_steps)
        if value.centre_drifts:
            out["centre_drifts"] = _to_table(value.centre_drifts)
        return out
    if isinstance(value, (gears.Gear, gears.Rack, gears.ToothDefect)):
        defaults = {
            gears.Gear: _GEAR_FIELDS,
            gears.Rack: _RACK_FIELDS,
            gears.ToothDefect: _DEFECT_FIELDS,
        }[type(value)]
        return {
            k: getattr(value, k)
            for k, d in defaults.items()
            if d is dataclasses.MISSING or getattr(value, k) != d
        }
    if isinstance(value, gears.PairStiffness):
        out = {
            "period": value.period,
            "knots": _to_table(value.knots),
            "stiffness": _to_table(value.stiffness),
        }
        if np.any(value.error):
            out["error"] = _to_table(value.error)
        return out
    if isinstance(value, np.ndarray):
        return _to_table(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _to_table(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_to_table(v) for v in value]
    return value


# -- ------------------------------------------------------------------------------
_TOML_ESCAPE = re.compile(r'[\\"\x00-\x1f\x7f]')
_TOML_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r"}


def _toml_escape(match: re.Match) -> str:
    c = match.group()
    return _TOML_ESCAPES.get(c, f"\\u{ord(c):04X}")


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        # Control characters escaped: TOML forbids them raw in a basic string.
        return '"' + _TOML_ESCAPE.sub(_toml_escape, v) + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise ValueError(f"to_toml: cannot write {v!r}")


def _line(key: str, value: Any) -> str:
    unit = (
        _PAIR_STIFFNESS_UNIT if key == "stiffness" and isinstance(value, dict) else _UNITS.get(key)
    )
    text = f"{key} = {_toml_value(value)}"
    return f"{text:<40s} # {unit}" if unit else text


def _non_default(record: Any, skip: tuple[str, ...]) -> dict[str, Any]:
    """A record's fields that are required or not at their defaults (``skip`` aside)."""
    out = {}
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if f.name not in skip and (f.default is dataclasses.MISSING or value != f.default):
            out[f.name] = value
    return out


def _dof_table(d: specs.Dof) -> dict[str, Any]:
    entry: dict[str, Any] = {"name": d.name, d.inertia_field: d.value}
    if d.prescribed:
        entry["prescribe"] = {
            "position": d.position,
            "speed": d.speed,
            "harmonics": [list(h) for h in d.harmonics],
        }
    elif d.speed != 0.0 or d.acceleration != 0.0 or d.position != 0.0:
        entry.update(speed=d.speed, acceleration=d.acceleration, position=d.position)
    entry["initial_position"] = d.initial_position
    entry["initial_velocity"] = d.initial_velocity
    return entry


def _element_table(e: Any) -> dict[str, Any]:
    skip = specs.identity_fields(e)
    kind = e.method[4:]
    if isinstance(e, (specs.GearMesh, specs.RackMesh)):
        entry: dict[str, Any] = {"name": e.name, "kind": kind}
        entry.update((k, getattr(e, k)) for k in skip[1:])
        for key, value in _non_default(e, skip).items():
            if key == "lateral":
                value = ["" if v is None else v for v in value]
            entry[key] = _to_table(value)
        return entry
    entry = {"name": e.name, "kind": kind, "a": e.a}
    if e.b is not None:
        entry["b"] = e.b
    entry.update(_non_default(e, skip))
    return entry


def toml_of_specs(records: Iterable[specs.Spec], simulation: dict[str, Any] | None = None) -> str:
    """A model's records (:attr:`gearcore.Model.specs`) as a TOML model file.

    Parameters
    ----------
    records : iterable of gearcore.model.specs.Spec
        The model's DOF, element and load records, in order (SI units; each line is
        commented with its unit).
    simulation : dict[str, Any] or None
        Optional ``[simulation]`` settings (keys among :data:`SIMULATION_KEYS`, SI
        units); None or empty writes no such table.

    Returns
    -------
    str
        The TOML text; floats written with ``repr`` so they read back bit for bit.

    Raises
    ------
    ValueError
        If a ``simulation`` key is unknown, or a value has no TOML form.
    """
    dofs: list[dict[str, Any]] = []
    elements: list[dict[str, Any]] = []
    loads: list[dict[str, Any]] = []
    for record in records:
        if isinstance(record, specs.Dof):
            dofs.append(_dof_table(record))
        elif isinstance(record, (specs.Load, specs.AngleLoad)):
            entry = {"name": record.name, "kind": record.method[4:], "dof": record.dof}
            entry.update(_non_default(record, ("name", "dof")))
            loads.append(entry)
        else:
            elements.append(_element_table(record))
    out = ["# gearcore model file (SI units; see gearcore.io.model_file)", ""]
    for table, entries in (("dof", dofs), ("element", elements), ("load", loads)):
        for e in entries:
            out.append(f"[[{table}]]")
            for key, value in e.items():
                if value is None:
                    continue
                value = (
                    [list(x) if isinstance(x, tuple) else x for x in value]
                    if isinstance(value, (list, tuple))
                    else value
                )
                out.append(_line(key, value))
            out.append("")
    if simulation:
        out.append("[simulation]")
        for key, value in simulation.items():
            if key not in SIMULATION_KEYS:
                raise ValueError(
                    f"to_toml: unknown simulation setting {key!r} "
                    f"(known: {sorted(SIMULATION_KEYS)})"
                )
            out.append(f"{f'{key} = {_toml_value(value)}':<40s} # {SIMULATION_KEYS[key]}")
        out.append("")
    return "\n".join(out)
