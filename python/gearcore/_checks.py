"""Argument conversion with one clear message per problem (naming argument and value)."""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping


def real(value: Any, name: str) -> float:
    """``value`` as a float; ValueError naming ``name`` if it is not a real number."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    return out


def positive(value: Any, name: str) -> float:
    out = real(value, name)
    if not (math.isfinite(out) and out > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return out


def name(value: Any, what: str) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"{what} must be a non-empty string, got {value!r}")
    return value


def optional_name(value: Any, what: str) -> str | None:
    return None if value is None else name(value, what)


def triples(rows: Any, what: str, fields: tuple[str, str, str],
            units: tuple[str, str, str] = ("", "", "")) -> list[tuple[float, float, float]]:
    """A list of real triples, e.g. (omega, amplitude, phase); ValueError naming the row
    (``what[k]``) and the field."""
    form = ", ".join(f"{f} {u}".strip() for f, u in zip(fields, units))
    items = None
    if not isinstance(rows, (str, bytes, Mapping)):
        try:
            items = list(rows)
        except TypeError:
            pass
    if items is None:
        raise ValueError(f"{what} must be a list of ({form}), got {rows!r}")
    out = []
    for k, row in enumerate(items):
        try:
            triple = tuple(row)
        except TypeError:
            triple = ()
        if len(triple) != 3:
            raise ValueError(f"{what}[{k}] must be a triple ({form}), got {row!r}")
        out.append(tuple(real(v, f"{what}[{k}] {f}") for v, f in zip(triple, fields)))
    return out


def harmonics(rows: Iterable[Any] | None, what: str) -> list[tuple[float, float, float]]:
    """A list of (omega rad/s, amplitude, phase rad) triples; None: none."""
    if rows is None:
        return []
    return triples(rows, what, ("omega", "amplitude", "phase"), ("rad/s", "", "rad"))


def pair(value: Any, what: str, form: str) -> tuple[Any, Any]:
    """``value`` as a 2-tuple; ValueError naming ``what`` and its expected ``form``."""
    try:
        items = tuple(value)
    except TypeError:
        items = ()
    if len(items) != 2:
        raise ValueError(f"{what} must be a pair {form}, got {value!r}")
    return items[0], items[1]


def arms(value: Any, what: str = "arms") -> tuple[float, float]:
    a, b = pair(value, what, "(arm_a, arm_b)")
    return real(a, f"{what}[0]"), real(b, f"{what}[1]")
