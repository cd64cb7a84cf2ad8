"""Wall-clock helpers shared by the benchmarks (``from timing import ...``: pytest puts
bench/ on sys.path, as it does for ``import bench_gear_pair``).

Medians, not means: the machine is shared and a run's outliers are other tenants. Where
two contenders are compared, :func:`race` interleaves them so they share the noise.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Hashable, Mapping
from typing import Any, TypeVar

T = TypeVar("T")
K = TypeVar("K", bound=Hashable)


def timed(fn: Callable[[], T]) -> tuple[float, T]:
    """One call: (seconds, result)."""
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def repeat_times(fn: Callable[[], T], repeats: int) -> tuple[list[float], T | None]:
    """`repeats` calls in a row: (the seconds of each, the last result)."""
    times: list[float] = []
    out = None
    for _ in range(repeats):
        t, out = timed(fn)
        times.append(t)
    return times, out


def median_time(fn: Callable[[], T], repeats: int) -> tuple[float, T | None]:
    """`repeats` calls in a row: (median seconds, the last result)."""
    times, out = repeat_times(fn, repeats)
    return statistics.median(times), out


def interleaved(
    contenders: Mapping[K, Callable[[], Any]], repeats: int
) -> tuple[dict[K, list[float]], dict[K, Any]]:
    """Every contender once per round, in turn, for `repeats` rounds (they share the
    machine's noise): (the seconds of each run per contender, the last outputs)."""
    times: dict[K, list[float]] = {k: [] for k in contenders}
    out: dict[K, Any] = {}
    for _ in range(repeats):
        for k, fn in contenders.items():
            t, out[k] = timed(fn)
            times[k].append(t)
    return times, out


def race(
    contenders: Mapping[K, Callable[[], Any]], repeats: int
) -> tuple[dict[K, float], dict[K, Any]]:
    """:func:`interleaved`, reduced to the median per contender."""
    times, out = interleaved(contenders, repeats)
    return {k: statistics.median(v) for k, v in times.items()}, out
