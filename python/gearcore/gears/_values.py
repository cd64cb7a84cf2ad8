"""Argument checks shared by the gear modules (one clear message naming the argument)."""

from __future__ import annotations

import math
import numbers
from typing import Any

from gearcore import _checks, limits

MIN_TEETH = 5
"""Fewest teeth accepted for a gear (below that no involute pinion is usable)."""


def _real(value: Any, name: str) -> float:
    """A finite real number (:func:`gearcore._checks.real` plus finiteness)."""
    out = _checks.real(value, name)
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def _positive(value: Any, name: str) -> float:
    out = _real(value, name)
    if not out > 0.0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return out


def _angle(value: Any, name: str, low: float, high: float, unit_hint: bool = True) -> float:
    out = _real(value, name)
    if not low <= out < high:
        hint = " (radians: use gearcore.units.deg)" if unit_hint else ""
        raise ValueError(f"{name} must lie in [{low:g}, {high:g}) rad{hint}, got {value!r}")
    return out


def teeth_count(value: Any, name: str = "teeth") -> int:
    """A gear's tooth count: an integer of at least :data:`MIN_TEETH`, within the limits.

    Parameters
    ----------
    value : int or integral float
        The count to check.
    name : str
        The argument's name, for the error message.

    Returns
    -------
    int
        The count.

    Raises
    ------
    ValueError
        If ``value`` is not an integer, is below :data:`MIN_TEETH` or above
        ``gearcore.limits`` ``max_teeth``.
    """
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, numbers.Real)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, numbers.Integral):
        z = int(value)
    else:
        v = float(value)
        if not (math.isfinite(v) and v.is_integer()):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        z = int(v)
    if z < MIN_TEETH:
        raise ValueError(f"{name} must be at least {MIN_TEETH} (too few teeth), got {value!r}")
    if z > limits.get().max_teeth:  # the core allocates per tooth: 1e9 teeth is 15 GB
        raise limits.refuse(name, z, "max_teeth")
    return z


def tooth_index(value: Any, name: str) -> int:
    """A rack tooth index: any integer (teeth are numbered from the rack's datum).

    Parameters
    ----------
    value : int
        The index to check.
    name : str
        The argument's name, for the error message.

    Returns
    -------
    int
        The index.

    Raises
    ------
    ValueError
        If ``value`` is not an integer.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer (a rack tooth index), got {value!r}")
    return int(value)
