"""Argument conversion with one clear message per problem (naming argument and value)."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from typing import Any

# Characters a name may not hold: C0 and C1 controls and DEL (a TOML model file cannot
# hold them unescaped, terminals and CSV headers mangle them), line and paragraph
# separators (str.splitlines breaks on them, so a model file's line numbers would shift)
# and lone surrogates (no UTF-8 form: such a model could be neither written nor saved).
_NOT_IN_NAMES = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\ud800-\udfff]")


def brief(value: Any, limit: int = 200) -> str:
    """``repr(value)`` cut to about ``limit`` characters, for messages: a hostile file's
    value can be megabytes long, and the repr of an int of more than 4300 digits raises."""
    if isinstance(value, int) and value.bit_length() > 128:
        # str() of an int is quadratic in its digits, and refused past 4300 of them.
        return f"<an integer of about {int(value.bit_length() * 0.30103) + 1} digits>"
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


def real(value: Any, name: str) -> float:
    """``value`` as a float; ValueError naming ``name`` if it is not a real number."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {brief(value)}") from None
    except OverflowError:  # an int beyond the float range (1e400 written as an integer)
        raise ValueError(
            f"{name} must be a real number in the float range, got {brief(value)}"
        ) from None
    return out


def positive(value: Any, name: str) -> float:
    out = real(value, name)
    if not (math.isfinite(out) and out > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return out


def name(value: Any, what: str) -> str:
    """``value`` as a name: a non-empty string without control characters (see
    ``_NOT_IN_NAMES``); ValueError naming ``what`` and the value otherwise."""
    if not isinstance(value, str) or not value:
        raise ValueError(f"{what} must be a non-empty string, got {brief(value)}")
    bad = _NOT_IN_NAMES.search(value)
    if bad:
        raise ValueError(
            f"{what} must not contain control characters (U+{ord(bad.group()):04X} "
            f"at index {bad.start()}), got {brief(value)}"
        )
    return value


def optional_name(value: Any, what: str) -> str | None:
    return None if value is None else name(value, what)


def triples(
    rows: Any, what: str, fields: tuple[str, str, str], units: tuple[str, str, str] = ("", "", "")
) -> list[tuple[float, float, float]]:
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
        a, b, c = (real(v, f"{what}[{k}] {f}") for v, f in zip(triple, fields))
        out.append((a, b, c))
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


def window(value: Any) -> tuple[float, float]:
    """A time window ``(t_from, t_to)`` in s as two floats; ValueError otherwise."""
    try:
        t_from, t_to = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"window must be a pair (t_from, t_to) in s, got {value!r}") from None
    return t_from, t_to


def window_slice(
    found: tuple[int, int, str], t_from: float, t_to: float, *, inside: str, what: str = "window"
) -> slice:
    """The slice of a window found by the core's rule (``_core.sample_window`` or
    ``_core.sample_window_uniform``: edges at the nearest samples, at least two), or the
    ValueError saying why there is none; ``inside`` names the span (e.g. "the computed
    samples [0, 1] s")."""
    first, last, status = found
    if status == "outside":
        raise ValueError(f"{what} ({t_from:g}, {t_to:g}) s must be increasing and inside {inside}")
    if status == "too_few":
        raise ValueError(f"{what} ({t_from:g}, {t_to:g}) s holds fewer than two samples")
    return slice(first, last + 1)
