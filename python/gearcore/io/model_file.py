"""Model files: a :class:`gearcore.Model` as TOML and back, exactly.

A file lists DOFs, elements and loads as arrays of tables, plus optional simulation
settings; every key is a keyword of the Model method it stands for, in SI units::

    [[dof]]
    name = "flywheel"
    inertia = 0.0707                 # kg m²  (a translational DOF: mass = ... kg)
    speed = 83.7758                  # rad/s, nominal motion (with acceleration, position)

    [[element]]
    name = "clutch"
    kind = "spring"                  # add_spring; also drag, clearance, clutch_damper, ...
    a = "flywheel"
    b = "input"                      # omit for ground
    stiffness = 11.459               # N m/rad
    damping = 0.05                   # N m s/rad

    [[load]]
    name = "engine"
    kind = "load"                    # or angle_load (engine orders of a DOF's angle)
    dof = "flywheel"
    mean = 0.04                      # N m
    harmonics = [[83.78, 22.6, 0.0]] # (omega rad/s, amplitude N m, phase rad)

    [simulation]
    t_end = 1.0                      # s
    dt = 1e-4                        # s

A gear mesh (``kind = "gear_mesh"``, :meth:`Model.add_gear_mesh`) names its DOFs
``pinion`` and ``gear`` and writes its objects as inline tables of their constructor
arguments: ``pair = { pinion = { teeth = 20, module = 0.003, pressure_angle = 0.349,
face_width = 0.023 }, gear = { ... }, centre_distance = ... }`` (:class:`gears.Gear`
fields, m and rad), ``stiffness = { period = ..., knots = [...], stiffness = [[c0, c1,
c2, c3], ...], error = [[...]] }`` (:class:`gears.PairStiffness`: rad of pinion angle,
cubics in N/m and m), ``defects = [{ gear = "pinion", tooth = 0, width = 0.004 }]``
(:class:`gears.ToothDefect`, m) and ``lateral = ["pinion_y", "gear_y"]`` (``""`` for
none), ``extra_terms = [["housing_x", -0.357], ...]`` (further DOFs of the deflection with
their coefficients). A rack mesh (``kind = "rack_mesh"``, :meth:`Model.add_rack_mesh`)
names its ``gear`` DOF and the optional ``rack``, ``carrier`` and ``normal`` DOFs; its
``pair`` has a ``rack = { module = ..., pressure_angle = ..., face_width = ... }`` table
(:class:`gears.Rack`) in place of the gear, and its ``errors`` are the
:class:`gears.RackErrors` table ``{ pitch = ..., pitch_deviations = [[tooth, m], ...],
centre_steps = [[position m, step m], ...], centre_drifts = [[start m, end m, change
m], ...] }``. Floats are written with ``repr``, so a file reads back to the same objects
bit for bit.

Reading never executes anything from the file (``tomllib`` data only; kinds map to a
fixed set of Model methods). Each problem is reported once, with the file, the key and
its line: all problems of a file together in one ValueError. Sizes are checked before
they cost anything (:mod:`gearcore.limits`): the file's size before it is read, the
parts of its dotted keys and the nesting of its arrays and tables before it is parsed
(a linear pre-scan; ``tomllib`` is quadratic in the first and recursive in the second),
array lengths and teeth before the model is built.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import os
import re
from pathlib import Path
from typing import Any, Callable, cast

import numpy as np
import tomllib

from gearcore import _checks, gears, limits
from gearcore.io.model_writer import (
    _DEFECT_FIELDS,
    _GEAR_FIELDS,
    _RACK_FIELDS,
    SIMULATION_KEYS,
    toml_of_specs,
)
from gearcore.model import Model

__all__ = ["SIMULATION_KEYS", "load_model", "read_model", "to_toml"]

_DOF_KEYS = {
    "name",
    "inertia",
    "mass",
    "speed",
    "acceleration",
    "position",
    "prescribe",
    "initial_position",
    "initial_velocity",
}
_PRESCRIBE_KEYS = {"position", "speed", "harmonics"}
_MAX_DEPTH = 4  # nesting of tables and arrays (a gear mesh's pair: table > table > value)
# Keys whose values name things (DOFs, elements, kinds): strings, checked before they are
# looked up (a table there is unhashable).
_NAME_KEYS = (
    "name",
    "kind",
    "a",
    "b",
    "pinion",
    "gear",
    "dof",
    "reference",
    "rack",
    "carrier",
    "normal",
)
#: Types of the [simulation] values (checked on reading; simulate checks their ranges).
_SIMULATION_TYPES = {
    "t_end": "number",
    "dt": "number",
    "t0": "number",
    "rtol": "number",
    "method": "string",
    "max_step": "number",
    "max_steps": "integer",
    "exact_rms": "boolean",
    "oversample": "integer",
}
_FLOAT_INT = 2**1024  # the smallest integer float() refuses
_MAX_PROBLEMS = 100  # reported of one file (the rest counted)


def _element_methods() -> dict[str, tuple[Any, tuple[str, ...]]]:
    """kind -> (Model method, its DOF keys) for every element builder: add_<kind>(name,
    dof, dof, *, ...) — ``a``, ``b`` for most, ``pinion``, ``gear`` for a gear mesh."""
    out = {}
    for name, fn in inspect.getmembers(Model, inspect.isfunction):
        if not name.startswith("add_") or name in (
            "add_inertia",
            "add_mass",
            "add_load",
            "add_angle_load",
        ):
            continue
        params = list(inspect.signature(fn).parameters.values())
        positional = [
            p.name for p in params[2:] if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD
        ]
        if len(positional) == 2:
            out[name[4:]] = (fn, tuple(positional))
    return out


_LOAD_METHODS = {"load": (Model.add_load, ("dof",)), "angle_load": (Model.add_angle_load, ("dof",))}


class _Problems:
    """Collects one message per problem, with the line of the key in the file."""

    def __init__(self, source: str, text: str):
        # TOML breaks lines at "\n" only (str.splitlines also at \x1c, \x85, \u2028, ...,
        # which may sit in strings and comments and would shift every later line).
        self.source, self.lines = source, text.split("\n")
        self.messages: list[str] = []
        self.count = 0
        # Line (1-based) of each [[table]] header occurrence, in order.
        self.headers: dict[str, list[int]] = {}
        for i, line in enumerate(self.lines, 1):
            m = re.match(r"\s*\[\[\s*([A-Za-z_]+)\s*\]\]", line)
            if m:
                self.headers.setdefault(m.group(1), []).append(i)
            m = re.match(r"\s*\[\s*([A-Za-z_.]+)\s*\]\s*(#.*)?$", line)
            if m:
                self.headers.setdefault(m.group(1), []).append(i)

    def line_of(self, table: str, index: int, key: str | None) -> int | None:
        starts = self.headers.get(table, [])
        if index >= len(starts):
            return None
        start = starts[index]
        if key is None:
            return start
        for i in range(start, len(self.lines)):
            text = self.lines[i]
            if i > start and re.match(r"\s*\[", text):
                break
            if re.match(rf"\s*{re.escape(key)}\s*=", text):
                return i + 1
        return start

    def add(self, table: str, index: int, key: str | None, message: str) -> None:
        self.count += 1
        if self.count > _MAX_PROBLEMS:  # a hostile file can have millions
            return
        line = self.line_of(table, index, key)
        where = f"{self.source}:{line}" if line else self.source
        label = f"{table}[{index}]" + (f".{key}" if key else "")
        self.messages.append(f"{where}: {label}: {message}")

    def raise_if_any(self) -> None:
        if self.messages:
            more = self.count - len(self.messages)
            tail = [f"{self.source}: ... and {more} more problem(s)"] if more else []
            raise ValueError("\n".join(self.messages + tail))


def _check_value(problems: _Problems, table: str, index: int, key: str, value: Any) -> bool:
    """Numbers finite, arrays bounded, no nested tables where values belong."""
    max_array = limits.get().max_model_array

    def walk(v, depth=0):
        if isinstance(v, bool) or isinstance(v, str):
            return True
        if isinstance(v, int) and not -_FLOAT_INT < v < _FLOAT_INT:
            # Every number of a model is a float or a small count: an integer beyond the
            # float range would raise OverflowError wherever it is converted.
            problems.add(table, index, key, f"integer {_checks.brief(v)} is beyond the float range")
            return False
        if isinstance(v, (int, float)):
            if not math.isfinite(v):
                problems.add(table, index, key, f"must be finite, got {v!r}")
                return False
            return True
        if depth > _MAX_DEPTH:
            problems.add(table, index, key, f"nested deeper than {_MAX_DEPTH} levels")
            return False
        if isinstance(v, list):
            if len(v) > max_array:
                problems.add(
                    table,
                    index,
                    key,
                    f"array of {len(v)} entries exceeds "
                    f"{max_array} (max_model_array, gearcore.limits)",
                )
                return False
            return all(walk(x, depth + 1) for x in v)
        if isinstance(v, dict):
            return all(walk(x, depth + 1) for x in v.values())
        problems.add(table, index, key, f"unsupported value {_checks.brief(v)}")
        return False

    return walk(value)


# -- the pre-scan: sizes checked before tomllib -------------------------------------------
# tomllib needs time and memory quadratic in the parts of a dotted key (a 40 KB key: 5 GB,
# 20 s) and recurses once per nested array or inline table (RecursionError). Both are
# measured first, on the text without its strings and comments: each alternative below
# matches from its opening quote to the closing one or, unterminated, to the end of its
# line (of the text for a multi-line string), so one pass is linear in the text, and the
# possessive quantifiers never backtrack.
_STRINGS_AND_COMMENTS = re.compile(
    r'"""(?:[^"\\]++|\\[\s\S]|"{1,2}+(?!"))*+(?:"{3,5}|\\?\Z)'  # multi-line basic string
    r"|'''(?:[^']++|'{1,2}+(?!'))*+(?:'{3,5}|\Z)"  # multi-line literal string
    r'|"(?:[^"\\\n]++|\\.)*+(?:"|\\?$)'  # basic string
    r"|'[^'\n]*+(?:'|$)"  # literal string
    r"|#[^\n]*+",  # comment
    re.M,
)
# A dotted key (or number): parts joined by dots. The look-behind starts a match only at
# the beginning of a part, so each character is visited a bounded number of times.
_DOTTED = re.compile(r"(?<![\w-])[\w-]++(?:[ \t]*+\.[ \t]*+[\w-]++)++")


def _structure(text: str) -> tuple[int, int]:
    """(most parts of a dotted key, deepest nesting of arrays, tables and inline tables)
    of a TOML text, strings and comments left out (each becomes one key part "S": a
    comment so only where TOML has no key, and a constant replacement is C-speed)."""
    bare = _STRINGS_AND_COMMENTS.sub("S", text)
    parts = max((m.group().count(".") + 1 for m in _DOTTED.finditer(bare)), default=1)
    # Brackets are ASCII, so their UTF-8 bytes are unambiguous. An unmatched closing
    # bracket (the running sum going negative) is a syntax error tomllib stops at.
    b = np.frombuffer(bare.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    opening = (b == ord("[")) | (b == ord("{"))
    at = np.flatnonzero(opening | (b == ord("]")) | (b == ord("}")))
    depth = np.cumsum(np.where(opening[at], 1, -1), dtype=np.int64)
    return parts, int(depth.max(initial=0))


def _parse(text: str, source: str) -> dict[str, Any]:
    """``tomllib.loads(text)`` after the size checks; every failure a ValueError naming
    ``source``."""
    lim = limits.get()
    if len(text) > lim.max_model_file_bytes:
        raise limits.refuse(
            f"{source}: the model file", len(text), "max_model_file_bytes", " characters"
        )
    parts, depth = _structure(text)
    if parts > lim.max_toml_depth:
        raise limits.refuse(f"{source}: a dotted key", parts, "max_toml_depth", " parts")
    if depth > lim.max_toml_depth:
        raise limits.refuse(
            f"{source}: nesting of arrays and tables", depth, "max_toml_depth", " levels"
        )
    try:
        return tomllib.loads(text)
    except ValueError as exc:  # TOMLDecodeError; also an integer of > 4300 digits
        raise ValueError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:  # should the pre-scan ever miss a nesting
        raise ValueError(f"{source}: not valid TOML: nested too deeply") from None


# -- gear meshes: objects as tables ------------------------------------------------------
_PAIR_KEYS = ("pinion", "gear", "rack", "centre_distance")
_RACK_ERROR_KEYS = ("pitch", "pitch_deviations", "centre_steps", "centre_drifts")
_STIFFNESS_KEYS = ("period", "knots", "stiffness", "error")


class _Bad(Exception):
    """A problem with one key of a gear mesh's table (the message names the sub-key)."""


def _table(value: Any, what: str, allowed: Any, required: Any) -> dict:
    if not isinstance(value, dict):
        raise _Bad(
            f"{what} must be a table {{ {', '.join(f'{k} = ...' for k in required)} }}, "
            f"got {value!r}"
        )
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise _Bad(f"{what}: unknown key(s) {unknown} (allowed: {sorted(allowed)})")
    missing = [k for k in required if k not in value]
    if missing:
        raise _Bad(f"{what}: missing key(s) {missing}")
    return value


def _build(cls: Any, what: str, *args: Any, **kwargs: Any) -> Any:
    try:
        return cls(*args, **kwargs)
    except (ValueError, TypeError) as exc:
        raise _Bad(f"{what}: {exc}") from None


def _gear_from(value: Any, what: str) -> gears.Gear:
    required = [k for k, d in _GEAR_FIELDS.items() if d is dataclasses.MISSING]
    d = _table(value, what, _GEAR_FIELDS, required)
    return _build(gears.Gear, what, **d)


def _pair_from(value: Any) -> gears.GearPair:
    d = _table(value, "pair", _PAIR_KEYS, ("pinion",))
    if ("gear" in d) == ("rack" in d):
        raise _Bad(
            "pair needs exactly one of gear = { ... } (a gear pair) or rack = { ... } (a rack pair)"
        )
    pinion = _gear_from(d["pinion"], "pair.pinion")
    if "gear" in d:
        mate = _gear_from(d["gear"], "pair.gear")
    else:
        required = [k for k, f in _RACK_FIELDS.items() if f is dataclasses.MISSING]
        mate = _build(
            gears.Rack, "pair.rack", **_table(d["rack"], "pair.rack", _RACK_FIELDS, required)
        )
    return _build(gears.GearPair, "pair", pinion, mate, d.get("centre_distance"))


def _rows(value: Any, what: str, width: int) -> list[tuple]:
    if not (
        isinstance(value, list) and all(isinstance(r, list) and len(r) == width for r in value)
    ):
        raise _Bad(f"{what} must be an array of {width}-element arrays, got {value!r}")
    return [tuple(r) for r in value]


def _rack_errors_from(value: Any) -> gears.RackErrors:
    d = _table(value, "errors", _RACK_ERROR_KEYS, ("pitch",))
    deviations = {}
    for tooth, f in _rows(d.get("pitch_deviations", []), "errors.pitch_deviations", 2):
        if isinstance(tooth, bool) or not isinstance(tooth, int):
            raise _Bad(f"errors.pitch_deviations: tooth must be an integer, got {tooth!r}")
        deviations[tooth] = f
    return _build(
        gears.RackErrors,
        "errors",
        d["pitch"],
        pitch_deviations=deviations,
        centre_steps=_rows(d.get("centre_steps", []), "errors.centre_steps", 2),
        centre_drifts=_rows(d.get("centre_drifts", []), "errors.centre_drifts", 3),
    )


def _terms_from(value: Any, dofs: set[str]) -> list[tuple[str, float]]:
    rows = _rows(value, "extra_terms", 2)
    for dof, _ in rows:
        if not isinstance(dof, str):
            raise _Bad(f"extra_terms: a DOF name must be a string, got {_checks.brief(dof)}")
        if dof not in dofs:
            raise _Bad(f"extra_terms: unknown DOF {dof!r} (known: {sorted(dofs)})")
    return rows


def _stiffness_from(value: Any) -> gears.PairStiffness:
    d = _table(value, "stiffness", _STIFFNESS_KEYS, ("period", "knots", "stiffness"))
    return _build(
        gears.PairStiffness, "stiffness", d["period"], d["knots"], d["stiffness"], d.get("error")
    )


def _defects_from(value: Any) -> list[gears.ToothDefect]:
    if not isinstance(value, list):
        raise _Bad(
            f'defects must be an array of tables [{{ gear = "pinion", tooth = 0, '
            f"width = ... }}], got {value!r}"
        )
    required = [k for k, d in _DEFECT_FIELDS.items() if d is dataclasses.MISSING]
    return [
        _build(
            gears.ToothDefect,
            f"defects[{j}]",
            **_table(d, f"defects[{j}]", _DEFECT_FIELDS, required),
        )
        for j, d in enumerate(value)
    ]


def _lateral_from(value: Any, dofs: set[str]) -> tuple[str | None, str | None]:
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, str) for v in value)):
        raise _Bad(f'lateral must be two DOF names [pinion, gear] ("" for none), got {value!r}')
    for v in value:
        if v and v not in dofs:
            raise _Bad(f"lateral: unknown DOF {v!r} (known: {sorted(dofs)})")
    return (value[0] or None, value[1] or None)


def _gear_mesh_objects(
    problems: _Problems, index: int, kw: dict[str, Any], dofs: set[str]
) -> dict[str, Any] | None:
    """A gear mesh's keyword arguments with its tables as :mod:`gearcore.gears` objects;
    None (after reporting, with the key's line) if one of them is malformed."""
    converters = {
        "pair": _pair_from,
        "stiffness": _stiffness_from,
        "defects": _defects_from,
        "lateral": lambda v: _lateral_from(v, dofs),
        "errors": _rack_errors_from,
        "extra_terms": lambda v: _terms_from(v, dofs),
    }
    out, ok = dict(kw), True
    for key, convert in converters.items():
        if key not in kw:
            continue
        try:
            out[key] = convert(kw[key])
        except _Bad as exc:
            problems.add("element", index, key, str(exc))
            ok = False
    return out if ok else None


def read_model(text: str, source: str = "<string>") -> tuple[Model, dict[str, Any]]:
    """Parse a model file's text: (model, simulation settings).

    Parameters
    ----------
    text : str
        The TOML text of a model file (format in the module docstring; SI units).
    source : str
        What to call the text in messages (a file name), default ``"<string>"``.

    Returns
    -------
    model : Model
        The model the file describes.
    settings : dict[str, Any]
        The ``[simulation]`` table (keys among :data:`SIMULATION_KEYS`, SI units), empty
        when the file has none.

    Raises
    ------
    ValueError
        If the text is longer than ``max_model_file_bytes`` or has dotted keys or
        nesting deeper than ``max_toml_depth`` (:mod:`gearcore.limits`; checked before
        parsing), is not valid TOML, or has unknown tables, kinds or keys, missing keys,
        values of the wrong type (a table where a name or number belongs, ...), unknown
        DOFs, non-finite numbers or integers beyond the float range, oversized
        (``max_model_array``) or too deeply nested arrays, or values a Model method
        rejects (teeth above ``max_teeth``, names with control characters, ...): every
        problem of the text in one message (the first 100 of them), each with the
        source, the key and its line.
    """
    if not isinstance(text, str):
        raise ValueError(f"text must be the model file's text (str), got {type(text).__name__}")
    data = _parse(text, source)
    problems = _Problems(source, text)
    unknown_tables = set(data) - {"dof", "element", "load", "simulation"}
    for key in sorted(unknown_tables):
        problems.add(key, 0, None, "unknown table (expected dof, element, load, simulation)")
    for table in ("dof", "element", "load"):
        if table in data and not isinstance(data[table], list):
            problems.add(table, 0, None, f"must be an array of tables: write [[{table}]]")
            data.pop(table)
        for i, entry in enumerate(data.get(table, [])):
            if not isinstance(entry, dict):
                problems.add(
                    table,
                    i,
                    None,
                    f"must be a table (write [[{table}]] and its keys), got {_checks.brief(entry)}",
                )
    if "simulation" in data and not isinstance(data["simulation"], dict):
        problems.add("simulation", 0, None, "must be a table: write [simulation]")
    problems.raise_if_any()
    for table in ("dof", "element", "load"):
        for i, entry in enumerate(data.get(table, [])):
            for key in _NAME_KEYS:
                if key in entry and not isinstance(entry[key], str):
                    problems.add(
                        table, i, key, f"must be a string (a name), got {_checks.brief(entry[key])}"
                    )
    problems.raise_if_any()

    model = Model()
    elements = _element_methods()
    # A rack mesh has one positional DOF (the gear); rack, carrier, normal are keywords.
    elements["rack_mesh"] = (Model.add_rack_mesh, ("gear",))
    _KEYWORD_DOFS = ("rack", "carrier", "normal")

    def call(table, index, key, fn, *args, **kwargs):
        try:
            fn(model, *args, **kwargs)
        except (ValueError, TypeError, OverflowError) as exc:
            problems.add(table, index, key, str(exc))

    names_seen: set[str] = set()
    for i, d in enumerate(data.get("dof", [])):
        unknown = set(d) - _DOF_KEYS
        for key in sorted(unknown):
            problems.add("dof", i, key, f"unknown key (allowed: {sorted(_DOF_KEYS)})")
        name = d.get("name")
        if not isinstance(name, str) or not name:
            problems.add("dof", i, "name", "a DOF needs a name (string)")
            continue
        if ("inertia" in d) == ("mass" in d):
            problems.add(
                "dof", i, None, f"DOF {name!r} needs exactly one of inertia (kg m²) or mass (kg)"
            )
            continue
        ok = all(_check_value(problems, "dof", i, k, v) for k, v in d.items())
        if not ok:
            continue
        names_seen.add(name)
        if "inertia" in d:
            call("dof", i, "inertia", Model.add_inertia, name, d["inertia"])
        else:
            call("dof", i, "mass", Model.add_mass, name, d["mass"])
        if any(k in d for k in ("speed", "acceleration", "position")):
            call(
                "dof",
                i,
                "speed",
                Model.set_speed,
                name,
                d.get("speed", 0.0),
                acceleration=d.get("acceleration", 0.0),
                position=d.get("position", 0.0),
            )
        if "prescribe" in d:
            p = d["prescribe"]
            if not isinstance(p, dict) or set(p) - _PRESCRIBE_KEYS:
                problems.add(
                    "dof",
                    i,
                    "prescribe",
                    f"must be a table with keys among {sorted(_PRESCRIBE_KEYS)}",
                )
            else:
                call("dof", i, "prescribe", Model.prescribe, name, **p)
        if "initial_position" in d or "initial_velocity" in d:
            call(
                "dof",
                i,
                "initial_position",
                Model.set_initial,
                name,
                position=d.get("initial_position"),
                velocity=d.get("initial_velocity"),
            )

    for table, methods in (("element", elements), ("load", _LOAD_METHODS)):
        for i, e in enumerate(data.get(table, [])):
            kind = e.get("kind")
            if kind not in methods:
                problems.add(table, i, "kind", f"unknown kind {kind!r} (known: {sorted(methods)})")
                continue
            fn, dof_keys = methods[kind]
            params = inspect.signature(cast(Callable[..., Any], fn)).parameters
            allowed = {p for p in params if p != "self"}
            for key in sorted(set(e) - allowed - {"kind"}):
                problems.add(
                    table, i, key, f"unknown key for kind {kind!r} (allowed: {sorted(allowed)})"
                )
            missing = [
                p
                for p, spec in params.items()
                if p != "self" and spec.default is inspect.Parameter.empty and p not in e
            ]
            for key in missing:
                problems.add(table, i, None, f"missing key {key!r} for kind {kind!r}")
            if missing or set(e) - allowed - {"kind"}:
                continue
            if not all(_check_value(problems, table, i, k, v) for k, v in e.items()):
                continue
            for key in dof_keys + (_KEYWORD_DOFS if kind == "rack_mesh" else ()):
                dof = e.get(key)
                if dof is not None and dof not in names_seen:
                    problems.add(
                        table, i, key, f"unknown DOF {dof!r} (known: {sorted(names_seen)})"
                    )
            positional = [e["name"]] + [e[k] for k in dof_keys if k in e]
            if table == "element" and len(dof_keys) > 1 and dof_keys[1] not in e:
                positional.append(None)
            kwargs = {k: v for k, v in e.items() if k not in ("kind", "name", *dof_keys)}
            if kind in ("gear_mesh", "rack_mesh"):
                objects = _gear_mesh_objects(problems, i, kwargs, names_seen)
                if objects is None:
                    continue
                kwargs = objects
            call(table, i, None, fn, *positional, **kwargs)

    settings = dict(data.get("simulation", {}))
    for key in sorted(set(settings) - set(SIMULATION_KEYS)):
        problems.add("simulation", 0, key, f"unknown key (allowed: {sorted(SIMULATION_KEYS)})")
    for key, kind in _SIMULATION_TYPES.items():
        if key in settings and not _is_a(settings[key], kind):
            problems.add(
                "simulation",
                0,
                key,
                f"must be {_ARTICLE[kind]} {kind}, got {_checks.brief(settings[key])}",
            )
        elif key in settings:
            _check_value(problems, "simulation", 0, key, settings[key])
    problems.raise_if_any()
    return model, settings


_ARTICLE = {"number": "a", "string": "a", "integer": "an", "boolean": "a"}


def _is_a(value: Any, kind: str) -> bool:
    if kind == "boolean":
        return isinstance(value, bool)
    if kind == "string":
        return isinstance(value, str)
    if isinstance(value, bool):
        return False
    if kind == "integer":  # 1e6 steps written as a float is a count too
        return isinstance(value, int) or (isinstance(value, float) and value.is_integer())
    return isinstance(value, (int, float))


def load_model(path: str | Path, *, with_settings: bool = False):
    """The model of a TOML file (see the module docstring); with ``with_settings`` the
    pair (model, the [simulation] table as a dict).

    Parameters
    ----------
    path : str or pathlib.Path
        The model file (UTF-8 TOML).
    with_settings : bool
        Return the ``[simulation]`` settings too (default False).

    Returns
    -------
    Model or tuple[Model, dict[str, Any]]
        The model; with ``with_settings`` the pair (model, settings), settings keyed as
        :data:`SIMULATION_KEYS` in SI units (empty when the file has no
        ``[simulation]`` table).

    Raises
    ------
    ValueError
        If the file cannot be read, is larger than ``max_model_file_bytes``
        (:mod:`gearcore.limits`, checked before it is read) or not UTF-8, or on any
        problem :func:`read_model` reports (all of them in one message, with the file
        name and each key's line).
    """
    path = Path(path)
    limit = limits.get().max_model_file_bytes
    try:
        with open(path, "rb") as f:
            size = os.fstat(f.fileno()).st_size
            if size > limit:
                raise limits.refuse(
                    f"{path}: the model file", size, "max_model_file_bytes", " bytes"
                )
            # At most one byte past the limit: a FIFO or /dev/zero has no size to stat.
            raw = f.read(limit + 1)
    except OSError as exc:
        raise ValueError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(raw) > limit:
        raise limits.refuse(
            f"{path}: the model file", f"more than {limit}", "max_model_file_bytes", " bytes"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ValueError(
            f"{path}:{line}: not UTF-8 text (byte {exc.start}: {raw[exc.start : exc.start + 1]!r})"
        ) from None
    model, settings = read_model(text, str(path))
    return (model, settings) if with_settings else model


def to_toml(model: Model, simulation: dict[str, Any] | None = None) -> str:
    """The model as a TOML model file; :func:`read_model` of it gives the same model.

    Parameters
    ----------
    model : Model
        The model to write (every DOF, element and load as it was built; SI units, each
        line commented with its unit).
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
        If ``model`` is not a :class:`gearcore.Model`, a ``simulation`` key is unknown,
        or a value has no TOML form.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    return toml_of_specs(model.specs, simulation)
