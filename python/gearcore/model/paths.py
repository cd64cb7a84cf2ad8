"""Parameter paths: names like ``"clutch.stiffness"``, ``"engine.harmonics[0].amplitude"``
or ``"mesh.pair.pinion.teeth"`` that address one value of a model's records
(:mod:`gearcore.model.specs`), and the records with new values put there.

A path is ``<record name>.<field>`` followed by steps into the value: ``[i]`` into a
list, ``.key`` or ``['key']`` into a dict, ``.field`` into a dataclass (a
:class:`~gearcore.gears.ToothDefect`, a :class:`~gearcore.gears.GearPair`), and the
friendly names of row fields (``harmonics[0].omega``, ``drive_stages[1].stiffness``).
Putting a value replaces the record with :func:`dataclasses.replace`, so it is checked
as when it was made.
"""

from __future__ import annotations

import dataclasses
import numbers
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from gearcore.model import specs as s

#: Friendly names of the fields of row-valued fields.
ROW_FIELDS = {
    "harmonics": ("omega", "amplitude", "phase"),
    "orders": ("order", "amplitude", "phase"),
    "drive_stages": ("end_angle", "stiffness"),
    "coast_stages": ("end_angle", "stiffness"),
}
_TOKEN = re.compile(r"\[(-?\d+)\]|\[['\"]([^'\"]+)['\"]\]|\.([A-Za-z_][A-Za-z0-9_]*)")
_FIELD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclasses.dataclass(frozen=True)
class Attribute:
    """A step into a dataclass value (a ToothDefect's width): its field's name."""

    name: str


@dataclasses.dataclass(frozen=True)
class Path:
    """One resolved parameter: the record's name, its field and the steps inside."""

    record: str
    field: str
    steps: tuple[Any, ...]  # ints (list items), str (dict keys), Attribute (dataclass fields)


def _is_dataclass_value(value: Any) -> bool:
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def _fields(record: Any) -> list[str]:
    """A record's value fields: every field but the names."""
    skip = s.identity_fields(record)
    return [f.name for f in dataclasses.fields(record) if f.name not in skip]


class Parameters:
    """Resolves parameter names against records and puts values at them.

    Parameters
    ----------
    records : iterable of records
        A model's records (:attr:`gearcore.Model.specs`).
    """

    def __init__(self, records: Iterable[s.Spec]):
        self.records = {r.name: r for r in records}

    def valid_names(self) -> list[str]:
        """Every numeric value's path (for messages).

        Returns
        -------
        list of str
            The paths, record by record.
        """
        out: list[str] = []
        for name, record in self.records.items():
            for field in _fields(record):
                _leaves(f"{name}.{field}", field, getattr(record, field), out)
        return out

    def resolve(self, name: str) -> Path:
        """The path ``name`` addresses.

        Parameters
        ----------
        name : str
            A parameter name (see the module).

        Returns
        -------
        Path
            The record, field and steps.

        Raises
        ------
        ValueError
            If ``name`` addresses nothing; the message lists the valid names.
        """
        if not isinstance(name, str):
            raise ValueError(f"parameter names must be strings, got {name!r}")
        target = max((t for t in self.records if name.startswith(t + ".")), key=len, default=None)
        try:
            if target is None:
                raise LookupError
            record = self.records[target]
            rest = name[len(target) + 1 :]
            m = _FIELD.match(rest)
            if not m or m.group(0) not in _fields(record):
                raise LookupError
            field = m.group(0)
            value = getattr(record, field)
            steps: list[Any] = []
            pos = m.end()
            while pos < len(rest):
                t = _TOKEN.match(rest, pos)
                if not t:
                    raise LookupError
                pos = t.end()
                step, value = _step(value, field, *t.groups())
                steps.append(step)
        except LookupError:
            raise ValueError(
                f"unknown parameter {name!r}; valid parameters: {', '.join(self.valid_names())}"
            ) from None
        return Path(target, field, tuple(steps))

    def apply(self, paths: Sequence[Path], values: Sequence[Any]) -> list[s.Spec]:
        """The records with ``values`` put at ``paths`` (the others shared).

        Parameters
        ----------
        paths : sequence of Path
            Resolved parameters.
        values : sequence
            One value per path.

        Returns
        -------
        list of records
            In the original order.

        Raises
        ------
        ValueError
            If a record refuses a value (its type).
        """
        records = dict(self.records)
        for path, value in zip(paths, values):
            record = records[path.record]
            new = _put(getattr(record, path.field), path.steps, value)
            records[path.record] = dataclasses.replace(record, **{path.field: new})
        return list(records.values())


def _step(value: Any, field: str, index: str | None, quoted: str | None, name: str | None):
    """(step, value inside) for one token of a path; LookupError if it leads nowhere."""
    if index is not None:
        if not isinstance(value, (list, tuple)) or not -len(value) <= int(index) < len(value):
            raise LookupError
        i = int(index) % len(value)
        return i, value[i]
    if isinstance(value, Mapping):
        key = quoted if quoted is not None else name
        if key not in value:
            raise LookupError
        return key, value[key]
    if name is not None and _is_dataclass_value(value):
        if name not in {f.name for f in dataclasses.fields(value)}:
            raise LookupError
        return Attribute(name), getattr(value, name)
    rows = ROW_FIELDS.get(field, ())
    if name is not None and isinstance(value, (list, tuple)) and name in rows:
        if len(value) != len(rows):
            raise LookupError
        i = rows.index(name)
        return i, value[i]
    raise LookupError


def _leaves(prefix: str, field: str, value: Any, out: list[str]) -> None:
    if value is None or isinstance(value, (str, bool)):
        return
    if _is_dataclass_value(value):
        for f in dataclasses.fields(value):
            v = getattr(value, f.name)
            if isinstance(v, numbers.Real) and not isinstance(v, bool):
                out.append(f"{prefix}.{f.name}")
    elif isinstance(value, Mapping):
        for k, v in value.items():
            _leaves(f"{prefix}.{k}", field, v, out)
    elif isinstance(value, (list, tuple)):
        rows = ROW_FIELDS.get(field)
        for i, v in enumerate(value):
            if rows and isinstance(v, (list, tuple)) and len(v) == len(rows):
                out.extend(f"{prefix}[{i}].{r}" for r in rows)
            else:
                _leaves(f"{prefix}[{i}]", field, v, out)
    else:
        out.append(prefix)


def _put(container: Any, steps: tuple, value: Any) -> Any:
    """``container`` with the item at ``steps`` replaced (copies along the path only)."""
    if not steps:
        return value.item() if isinstance(value, np.generic) else value
    head, rest = steps[0], steps[1:]
    if isinstance(head, Attribute):  # replace() runs the dataclass's own validation
        return dataclasses.replace(
            container, **{head.name: _put(getattr(container, head.name), rest, value)}
        )
    if isinstance(container, Mapping):
        out = dict(container)
        out[head] = _put(container[head], rest, value)
        return out
    items = list(container)
    items[head] = _put(items[head], rest, value)
    return tuple(items) if isinstance(container, tuple) else items
