"""Periodic or chaotic: a verdict from replicates' Poincaré sections.

A quiet design settles on a periodic orbit: its replicates, started from perturbed
states, end on the same orbit, and each replicate's stroboscopic (Poincaré) samples,
one per forcing period T, repeat after p periods up to the integration error. Its
metrics are then one number. A rattling design is chaotic: the section points never
repeat and the replicates scatter over the attractor, so a metric is a distribution
(:mod:`gearcore.analysis.uncertainty`).

The criterion (:func:`classify`), with every distance measured in each state
component's ``scale`` (the signal's extent: its range over the run) and the largest
component taken (the max norm):

1. **Recurrence**: a replicate has period p (in forcing periods, 1 ≤ p ≤
   ``max_period``) when all its section points repeat after p periods within ``tol``:
   ``max_j |P_{j+p} - P_j| ≤ tol``. Its period is the smallest such p.
2. **One orbit**: replicates of equal period p are on the same orbit when the last p
   section points of each lie within ``tol`` of replicate 0's, in the best of the p
   phase alignments (replicates of a period-2 orbit may be half a cycle apart).

The verdict: "periodic" when every replicate recurs with the same period on one orbit
(a quiet design: report one number); "coexisting" when every replicate recurs but not
all on one orbit (multistability: the result depends on the initial state, e.g. an
impacting and a non-impacting orbit at the same forcing; a distribution over the
basins); "chaotic" when a replicate does not recur within ``max_period`` periods.
A quasi-periodic response (two incommensurate frequencies) and a transient not yet
decayed also give "chaotic": discard more cycles, or tell them apart with
:func:`gearcore.dynamics.periodic.lyapunov_exponent` (about zero for quasi-periodic, positive for
chaos).

Why ``tol = 1e-3`` by default: on a periodic orbit the section points repeat to the
integration error, below about 1e-5 of the extent at the tolerances gearcore runs
(rtol 1e-6 … 1e-10), while a chaotic attractor's section points spread over a fraction
of order 0.1 to 1 of the extent. 1e-3 leaves two decades to either side; a slowly
decaying transient must have fallen below it. Use a smaller ``tol`` at a tight rtol to
resolve a weakly chaotic response, a larger one for noisy (measured) signals.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from gearcore import _checks

__all__ = ["Classification", "classify", "classify_signal"]

VERDICTS = ("periodic", "coexisting", "chaotic")


# eq=False: the fields hold arrays, whose == is elementwise (identity compares instead).
@dataclasses.dataclass(frozen=True, eq=False)
class Classification:
    """The verdict of :func:`classify` on a set of replicates.

    Attributes
    ----------
    verdict : str
        "periodic", "coexisting" or "chaotic" (see :mod:`gearcore.analysis.chaos`).
    period : int or None
        The replicates' common period, in forcing periods, when the verdict is
        "periodic"; None otherwise.
    periods : numpy.ndarray
        Each replicate's smallest period (1 … ``max_period``), 0 where it does not
        recur. Shape (replicates,), int.
    recurrence : float
        The largest, over replicates, of a replicate's return distance at its period
        (for one that does not recur: its smallest over the periods tried), in units of
        ``scale`` (dimensionless): the integration error for a periodic orbit, of order
        0.1 to 1 for chaos.
    spread : float
        The largest distance of a replicate's last section points from replicate 0's
        (phase aligned over the common period, 1 when there is none), in units of
        ``scale``: how far apart the replicates end.
    scale : numpy.ndarray
        The scale of each state component used, shape (dims,), in its unit.
    tol : float
        The tolerance used, dimensionless.
    """

    verdict: str
    period: int | None
    periods: np.ndarray
    recurrence: float
    spread: float
    scale: np.ndarray
    tol: float

    @property
    def periodic(self) -> bool:
        """Whether the verdict is "periodic": the replicates converge to one orbit."""
        return self.verdict == "periodic"

    def to_dict(self) -> dict[str, Any]:
        """The verdict as a tidy table row.

        Returns
        -------
        dict
            Keys ``verdict, period, recurrence, spread`` (``period`` None unless
            periodic).
        """
        return {
            "verdict": self.verdict,
            "period": self.period,
            "recurrence": self.recurrence,
            "spread": self.spread,
        }


def _points(value: Any, name: str) -> np.ndarray:
    """A (replicates, cycles, dims) float array from 2-D or 3-D input, finite."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        arr = np.asarray(None)
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{name} must be an array of real numbers, got {_checks.brief(value)}")
    if arr.ndim not in (2, 3):
        raise ValueError(
            f"{name} must have shape (replicates, cycles) or (replicates, cycles, dims), "
            f"got shape {arr.shape}"
        )
    arr = arr.astype(float)
    if 0 in arr.shape:
        raise ValueError(
            f"{name} must hold at least one replicate, cycle and component, got shape {arr.shape}"
        )
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:  # the index in the caller's array
        where = tuple(int(i) for i in bad[0])
        raise ValueError(f"{name} must be finite, got {arr[where]} at {where}")
    return arr[:, :, None] if arr.ndim == 2 else arr


def _tol(value: Any) -> float:
    tol = _checks.positive(value, "tol")
    if tol >= 1.0:
        raise ValueError(f"tol must be below 1 (a fraction of the scale), got {value!r}")
    return tol


def _max_period(value: Any) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"max_period must be an integer, got {_checks.brief(value)}")
    if value < 1:
        raise ValueError(f"max_period must be at least 1, got {value}")
    return int(value)


def _aligned_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Max-norm distance of two orbits of p points (p, dims), in the best of the p
    cyclic alignments."""
    return min(float(np.max(np.abs(np.roll(a, s, axis=0) - b))) for s in range(a.shape[0]))


def classify(points: Any, *, scale: Any, tol: float = 1e-3, max_period: int = 8) -> Classification:
    """Periodic, coexisting orbits or chaotic, from each replicate's Poincaré section.

    The criterion and the default ``tol`` are described in :mod:`gearcore.analysis.chaos`.

    Parameters
    ----------
    points : array_like, shape (replicates, cycles) or (replicates, cycles, dims)
        Section points: the state (or an observable) of each replicate once per forcing
        period, at the same phase, after the transient, in time order; finite.
        ``cycles`` at least ``2 max_period`` (a period must repeat to be recognized).
    scale : float or array_like, shape (dims,)
        The extent of each component's signal (e.g. its range over the run, as
        :func:`classify_signal` takes it), positive, in the components' units; the
        distances are measured in it. The points alone cannot give it: on a periodic
        orbit they all coincide.
    tol : float, default 1e-3
        Distance (in units of ``scale``) within which section points count as equal,
        in (0, 1).
    max_period : int, default 8
        The longest period tried, in forcing periods, at least 1.

    Returns
    -------
    Classification
        The verdict with the periods, recurrence and spread behind it.

    Raises
    ------
    ValueError
        If ``points`` is not a finite 2-D or 3-D real array with at least
        ``2 max_period`` cycles, ``scale`` is not one positive finite number or one per
        component, ``tol`` is not in (0, 1) or ``max_period`` is not an integer ≥ 1.
    """
    p_max = _max_period(max_period)
    eps = _tol(tol)
    u = _points(points, "points")
    replicates, cycles, dims = u.shape
    if cycles < 2 * p_max:
        raise ValueError(
            f"points must hold at least 2 max_period = {2 * p_max} cycles, got {cycles}"
        )
    s = _scale(scale, dims)
    u = u / s
    periods = np.zeros(replicates, dtype=int)
    returns = np.empty(replicates)
    for r in range(replicates):
        dist = [float(np.max(np.abs(u[r, p:] - u[r, :-p]))) for p in range(1, p_max + 1)]
        hit = [p for p, d in zip(range(1, p_max + 1), dist) if d <= eps]
        periods[r] = hit[0] if hit else 0
        returns[r] = dist[hit[0] - 1] if hit else min(dist)
    common = int(periods[0]) if (periods > 0).all() and (periods == periods[0]).all() else 0
    p = common or 1
    last = u[:, cycles - p :, :]
    spread = max(_aligned_distance(last[r], last[0]) for r in range(replicates))
    if not (periods > 0).all():
        verdict = "chaotic"
    elif common and spread <= eps:
        verdict = "periodic"
    else:
        verdict = "coexisting"
    return Classification(
        verdict=verdict,
        period=common if verdict == "periodic" else None,
        periods=periods,
        recurrence=float(returns.max()),
        spread=float(spread),
        scale=s,
        tol=eps,
    )


def _scale(value: Any, dims: int) -> np.ndarray:
    try:
        s = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"scale must be a positive number or one per component, got {_checks.brief(value)}"
        ) from None
    if s.ndim == 0:
        s = np.full(dims, float(s))
    if s.shape != (dims,):
        raise ValueError(
            f"scale must be one number or {dims} (one per component), got shape {s.shape}"
        )
    if not (np.isfinite(s).all() and (s > 0).all()):
        raise ValueError(f"scale must be positive and finite, got {s.tolist()}")
    return s


def classify_signal(
    signal: Any,
    *,
    samples_per_period: int,
    offset: int = 0,
    tol: float = 1e-3,
    max_period: int = 8,
) -> Classification:
    """:func:`classify` on uniformly sampled signals of the replicates: the section is
    every ``samples_per_period``-th sample from ``offset``, the scale each component's
    range over all replicates and samples.

    A component that is constant over the signal (range 0) has scale 1: its section
    points coincide, whatever the scale. Give one observable, or components of
    comparable relevance: a component that is quiet but noisy (a range at rounding
    level) measures its noise against its own tiny range.

    Parameters
    ----------
    signal : array_like, shape (replicates, samples) or (replicates, samples, dims)
        The replicates' signals (e.g. a gear's relative displacement), on one uniform
        grid holding exactly ``samples_per_period`` samples per forcing period, the
        transient discarded; finite.
    samples_per_period : int
        Samples per forcing period, at least 1.
    offset : int, default 0
        Index of the first section sample (the phase of the section), from 0 to
        ``samples_per_period - 1``.
    tol : float, default 1e-3
        As :func:`classify`.
    max_period : int, default 8
        As :func:`classify`; the signal must span at least ``2 max_period`` periods.

    Returns
    -------
    Classification
        As :func:`classify`.

    Raises
    ------
    ValueError
        If ``signal`` is not a finite 2-D or 3-D real array, ``samples_per_period`` is
        not an integer ≥ 1, ``offset`` is not an integer in [0, samples_per_period),
        or as :func:`classify`.
    """
    x = _points(signal, "signal")
    spp = samples_per_period
    if isinstance(spp, (bool, np.bool_)) or not isinstance(spp, (int, np.integer)) or spp < 1:
        raise ValueError(f"samples_per_period must be an integer ≥ 1, got {_checks.brief(spp)}")
    if (
        isinstance(offset, (bool, np.bool_))
        or not isinstance(offset, (int, np.integer))
        or not 0 <= offset < spp
    ):
        raise ValueError(
            f"offset must be an integer from 0 to samples_per_period - 1 = {spp - 1}, got "
            f"{_checks.brief(offset)}"
        )
    span = np.ptp(x, axis=(0, 1))
    scale = np.where(span > 0, span, 1.0)
    section = x[:, int(offset) :: int(spp), :]
    return classify(section, scale=scale, tol=tol, max_period=max_period)
