"""Parameter sweeps: many variants of a model, one table row of metrics each.

:func:`sweep` runs every variant on a pool of C++ worker threads (one CVODE instance per
run, the GIL released for the whole batch) and reduces each run in C++ to the metrics
asked for before its signals are freed: exact RMS, peak, crest factor and kurtosis of a
DOF's acceleration, impacts and free flight of a contact, the rattle criteria of the
clutch pre-damper paper. Python callables run per variant as it completes.
With ``executor=`` the variants go in chunks to any :class:`concurrent.futures.Executor`
(a process pool, ``dask.distributed.Client.get_executor()``) with the same results.

Examples
--------
>>> import gearcore as gc
>>> m = gc.presets.rattle_benchmark("R2")
>>> table = gc.sweep(m, {"clutch.stiffness": [100.0, 300.0, 900.0]}, t_end=0.2, dt=1e-4,
...                  metrics=[gc.sweep.rms("loose", window=(0.1, 0.2)),
...                           gc.sweep.impacts("mesh")], progress=False)
>>> list(table.columns[:3])
['clutch.stiffness', 'loose.rms', 'mesh.impacts']

Beyond one machine: any executor whose tasks can import gearcore, e.g. a dask cluster
on a batch scheduler (``pip install 'gearcore-nvh[dask]' dask-jobqueue``) or on
Kubernetes (``dask-kubernetes``); each task runs one chunk of variants on one thread,
so give every worker process one core::

    from dask.distributed import Client
    from dask_jobqueue import SLURMCluster  # or dask_kubernetes.operator.KubeCluster

    cluster = SLURMCluster(cores=1, processes=1, memory="2GB", walltime="02:00:00")
    cluster.scale(jobs=64)
    with Client(cluster) as client:
        table = gc.sweep(m, {"clutch.stiffness": ks, "drag.coulomb": cs}, t_end=1.0,
                         dt=1e-4, metrics=[gc.sweep.rattle(...)],
                         executor=client.get_executor())

The rows are the same as a local run's, bit for bit, on the same build and machine
type: every variant is one deterministic simulation whatever the chunk it ran in.
"""

from __future__ import annotations

import abc
import concurrent.futures as cf
import dataclasses
import inspect
import itertools
import math
import numbers
import os
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from typing import (
    TYPE_CHECKING,
    Any,
    Callable,
    Generic,
    ParamSpec,
    TypeVar,
    Union,
    cast,
)

import numpy as np

from gearcore import _checks, _core
from gearcore.errors import SweepInterrupted
from gearcore.model import Model
from gearcore.model.paths import Parameters, Path
from gearcore.results.metrics import DEFAULT_IMPACT_SPEED
from gearcore.results.solution import Solution
from gearcore.simulation.run import (
    _absolute_tolerances,
    _state,
    checked_options,
    output_bytes_per_sample,
)

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["crest_factor", "free_flight", "impacts", "kurtosis", "peak", "rattle", "rms", "sweep"]

STATS = tuple(_core.STATS_FIELDS)
#: Columns every row has after the parameters and metrics.
STATUS_COLUMNS = ("status", "flag", "message", "t_reached") + STATS
#: Target wall time of one executor task (a chunk of variants).
TASK_SECONDS = 0.1
# Variants per block of a local run (models are built block by block).
LOCAL_BLOCK = 1024

Window = Union[Sequence[float], None]


# -- metric specifications ----------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class _Spec(abc.ABC):
    """A built-in metric: C++ reducers and how their values become columns."""

    @abc.abstractmethod
    def reducers(self) -> list[tuple[str, str, Window, float]]:  # (kind, target, window, threshold)
        """The C++ reducers this metric needs."""

    @abc.abstractmethod
    def columns(self) -> tuple[str, ...]:
        """The table columns it fills."""

    @abc.abstractmethod
    def default_prefix(self) -> str:
        """The column prefix when the metric is given in a list."""

    def check(self, model: Model) -> None:  # noqa: B027 (an optional hook: no check by default)
        """ValueError if the spec does not fit ``model`` (unknown names, wrong kinds)."""

    def prepare(self, model: Model) -> tuple[list[float], Any]:
        """For one variant's model: the scale of each reducer (NaN: none) and the
        constants :meth:`finish` needs."""
        return [math.nan] * len(self.reducers()), None

    def finish(self, values: Sequence[float], context: Any) -> list[Any]:
        return list(values)


def _check_dof(model: Model, dof: str, what: str) -> None:
    if dof not in model.dofs:
        raise ValueError(f"{what}: unknown DOF {dof!r} (known: {model.dofs})")


def _check_contact(model: Model, element: str, what: str) -> None:
    if element not in model.elements:
        raise ValueError(f"{what}: unknown element {element!r} (known: {model.elements})")
    kind = model.element_kind(element)
    if kind in ("spring", "drag", "clutch_damper"):
        raise ValueError(f"{what}: element {element!r} is a {kind}, which has no contact")


@dataclasses.dataclass(frozen=True)
class _DofStat(_Spec):
    kind: str
    dof: str
    window: Window = None

    def reducers(self):
        return [(self.kind, self.dof, self.window, 0.0)]

    def columns(self):
        return (self.kind,)

    def default_prefix(self):
        return self.dof

    def check(self, model):
        _check_dof(model, self.dof, self.kind)


@dataclasses.dataclass(frozen=True)
class _Impacts(_Spec):
    element: str
    window: Window = None
    impact_speed: float = DEFAULT_IMPACT_SPEED

    def reducers(self):
        return [
            ("impacts", self.element, self.window, self.impact_speed),
            ("impact_rate", self.element, self.window, self.impact_speed),
        ]

    def columns(self):
        return ("impacts", "impacts_per_s")

    def default_prefix(self):
        return self.element

    def check(self, model):
        _check_contact(model, self.element, "impacts")

    def finish(self, values, context):
        n, rate = values
        return [int(n) if math.isfinite(n) else n, rate]


@dataclasses.dataclass(frozen=True)
class _FreeFlight(_Spec):
    element: str
    window: Window = None

    def reducers(self):
        return [("free_flight_fraction", self.element, self.window, 0.0)]

    def columns(self):
        return ("free_flight_fraction",)

    def default_prefix(self):
        return self.element

    def check(self, model):
        _check_contact(model, self.element, "free_flight")


@dataclasses.dataclass(frozen=True)
class _Rattle(_Spec):
    driving_gear: str
    loose_gear: str
    reference: str
    mesh: str
    window: Window = None
    drag_torque: float | None = None
    impact_speed: float = DEFAULT_IMPACT_SPEED

    def reducers(self):
        w, v = self.window, self.impact_speed
        return [
            ("scaled_rms", self.driving_gear, w, 0.0),
            ("rms", self.loose_gear, w, 0.0),
            ("rms", self.reference, w, 0.0),
            ("impacts", self.mesh, w, v),
            ("impact_rate", self.mesh, w, v),
            ("free_flight_fraction", self.mesh, w, 0.0),
            ("impact_energy_rate", self.mesh, w, v),
            ("impact_impulse_rate", self.mesh, w, v),
        ]

    def columns(self):
        return (
            "beta_rms",
            "l_beta",
            "rattle_index",
            "impacts",
            "impacts_per_s",
            "free_flight_fraction",
            "drag_torque",
            "threshold_acceleration",
            "impact_energy_per_s",
            "impact_impulse_per_s",
        )

    def default_prefix(self):
        return ""

    def check(self, model):
        if self.mesh not in model.elements:
            raise ValueError(f"rattle: unknown mesh {self.mesh!r} (known: {model.elements})")
        if model.element_kind(self.mesh) != "clearance":
            raise ValueError(
                f"rattle: mesh {self.mesh!r} is a {model.element_kind(self.mesh)}, not a clearance"
            )
        a, b = model.element_dofs(self.mesh)
        if {self.driving_gear, self.loose_gear} != {a, b}:
            raise ValueError(
                f"rattle: driving_gear {self.driving_gear!r} and loose_gear {self.loose_gear!r} "
                f"must be the two DOFs of mesh {self.mesh!r} ({a!r}, {b!r})"
            )
        _check_dof(model, self.reference, "rattle reference")

    def gain(self, model: Model) -> tuple[float, float]:
        """(I4 R3/(T_d4 R4), T_d4) of ``model``, as metrics.rattle computes them."""
        a, _ = model.element_dofs(self.mesh)
        arm_a, arm_b = model.parameters(self.mesh)["arms"]
        r3, r4 = (arm_a, arm_b) if self.driving_gear == a else (arm_b, arm_a)
        i4 = model.inertia(self.loose_gear)
        td = (
            model.nominal_drag_torque(self.loose_gear)
            if self.drag_torque is None
            else float(self.drag_torque)
        )
        if not (math.isfinite(td) and td > 0):
            raise ValueError(f"rattle: drag_torque must be positive, got {td!r}")
        return _core.rattle_gain(i4, r3, td, r4), td

    def prepare(self, model):
        gain, td = self.gain(model)
        m_eff = model.contact_effective_mass(self.mesh)
        return [gain] + [math.nan] * 5 + [0.5 * m_eff, m_eff], (gain, td)

    def finish(self, values, context):
        # The arithmetic of gearcore.results.metrics.rattle, on the same numbers.
        beta_rms, loose, ref, n, rate, free, energy, impulse = values
        gain, td = context
        if not math.isfinite(beta_rms):
            l_beta = ri = math.nan
        else:
            l_beta = _core.rattle_level(beta_rms)
            ri = _core.rattle_index(loose, ref)
        count = int(n) if math.isfinite(n) else n
        return [beta_rms, l_beta, ri, count, rate, free, td, 1.0 / gain, energy, impulse]


def _window(window: Window, what: str) -> Window:
    if window is None:
        return None
    try:
        t_from, t_to = (float(v) for v in window)
    except (TypeError, ValueError):
        raise ValueError(
            f"{what}: window must be a pair (t_from, t_to) in s, got {window!r}"
        ) from None
    if not (math.isfinite(t_from) and math.isfinite(t_to) and t_from < t_to):
        raise ValueError(f"{what}: window must be increasing and finite, got {window!r}")
    return (t_from, t_to)


def _speed(value: float, what: str) -> float:
    v = _checks.real(value, f"{what}: impact_speed")
    if not (v >= 0 and math.isfinite(v)):
        raise ValueError(f"{what}: impact_speed must be non-negative, got {value!r}")
    return v


def rms(dof: str, *, window: Window = None) -> _Spec:
    """Exact RMS of ``dof``'s acceleration over ``window`` (s; default the whole run):
    the solver's quadrature of a², as :meth:`gearcore.Solution.rms`. Column ``<dof>.rms``.

    Parameters
    ----------
    dof : str
        DOF whose acceleration is reduced (checked against each variant's model).
    window : (float, float), optional
        ``(t_from, t_to)``, s, increasing and finite (default: the whole run); a window
        outside a run's samples makes that variant's metric fail.

    Returns
    -------
    metric spec
        An entry for ``sweep(metrics=...)``: the RMS, rad/s² (m/s² for a translational DOF).

    Raises
    ------
    ValueError
        If ``dof`` is not a non-empty string or ``window`` is not an increasing pair.
    """
    return _DofStat("rms", _checks.name(dof, "rms: dof"), _window(window, "rms"))


def peak(dof: str, *, window: Window = None) -> _Spec:
    """Largest ``|acceleration|`` of ``dof`` over the window's output samples
    (:func:`gearcore.analysis.signal.peak`). Column ``<dof>.peak``.

    Parameters
    ----------
    dof : str
        DOF whose acceleration is reduced (checked against each variant's model).
    window : (float, float), optional
        ``(t_from, t_to)``, s, increasing and finite (default: the whole run); a window
        outside a run's samples makes that variant's metric fail.

    Returns
    -------
    metric spec
        An entry for ``sweep(metrics=...)``: the peak, rad/s² (m/s² for a translational DOF).

    Raises
    ------
    ValueError
        If ``dof`` is not a non-empty string or ``window`` is not an increasing pair.
    """
    return _DofStat("peak", _checks.name(dof, "peak: dof"), _window(window, "peak"))


def crest_factor(dof: str, *, window: Window = None) -> _Spec:
    """Crest factor (peak / RMS of the samples) of ``dof``'s acceleration over the window
    (:func:`gearcore.analysis.signal.crest_factor`). Column ``<dof>.crest_factor``.

    Parameters
    ----------
    dof : str
        DOF whose acceleration is reduced (checked against each variant's model).
    window : (float, float), optional
        ``(t_from, t_to)``, s, increasing and finite (default: the whole run); a window
        outside a run's samples makes that variant's metric fail.

    Returns
    -------
    metric spec
        An entry for ``sweep(metrics=...)``: the crest factor, dimensionless.

    Raises
    ------
    ValueError
        If ``dof`` is not a non-empty string or ``window`` is not an increasing pair.
    """
    return _DofStat(
        "crest_factor", _checks.name(dof, "crest_factor: dof"), _window(window, "crest_factor")
    )


def kurtosis(dof: str, *, window: Window = None) -> _Spec:
    """Pearson kurtosis (Gaussian 3) of ``dof``'s acceleration samples over the window
    (:func:`gearcore.analysis.signal.kurtosis`; NaN for a constant signal). Column
    ``<dof>.kurtosis``.

    Parameters
    ----------
    dof : str
        DOF whose acceleration is reduced (checked against each variant's model).
    window : (float, float), optional
        ``(t_from, t_to)``, s, increasing and finite (default: the whole run); a window
        outside a run's samples makes that variant's metric fail.

    Returns
    -------
    metric spec
        An entry for ``sweep(metrics=...)``: the kurtosis, dimensionless.

    Raises
    ------
    ValueError
        If ``dof`` is not a non-empty string or ``window`` is not an increasing pair.
    """
    return _DofStat("kurtosis", _checks.name(dof, "kurtosis: dof"), _window(window, "kurtosis"))


def impacts(
    element: str, *, window: Window = None, impact_speed: float = DEFAULT_IMPACT_SPEED
) -> _Spec:
    """Contact onsets of ``element`` inside the window faster than ``impact_speed``
    (``|δ'|``, as :func:`gearcore.results.metrics.rattle` counts them). Columns
    ``<element>.impacts`` and ``<element>.impacts_per_s``.

    Parameters
    ----------
    element : str
        A clearance (contact) element (checked against each variant's model).
    window : (float, float), optional
        ``(t_from, t_to)``, s, increasing and finite (default: the whole run); a window
        outside a run's samples makes that variant's metric fail.
    impact_speed : float, default ``DEFAULT_IMPACT_SPEED`` (1e-3)
        Minimum approach speed ``|δ'|`` counted: m/s on the line of action for arms in
        metres, rad/s for unit arms.

    Returns
    -------
    metric spec
        An entry for ``sweep(metrics=...)``: the count and the rate (1/s).

    Raises
    ------
    ValueError
        If ``element`` is not a non-empty string, ``window`` is not an increasing pair, or
        ``impact_speed`` is negative or not finite.
    """
    return _Impacts(
        _checks.name(element, "impacts: element"),
        _window(window, "impacts"),
        _speed(impact_speed, "impacts"),
    )


def free_flight(element: str, *, window: Window = None) -> _Spec:
    """Share of the window ``element`` spends out of contact, integrated exactly between
    its located events. Column ``<element>.free_flight_fraction``.

    Parameters
    ----------
    element : str
        A clearance (contact) element (checked against each variant's model).
    window : (float, float), optional
        ``(t_from, t_to)``, s, increasing and finite (default: the whole run); a window
        outside a run's samples makes that variant's metric fail.

    Returns
    -------
    metric spec
        An entry for ``sweep(metrics=...)``: the fraction, 0 to 1.

    Raises
    ------
    ValueError
        If ``element`` is not a non-empty string or ``window`` is not an increasing pair.
    """
    return _FreeFlight(
        _checks.name(element, "free_flight: element"), _window(window, "free_flight")
    )


def rattle(
    *,
    driving_gear: str,
    loose_gear: str,
    reference: str,
    mesh: str,
    window: Window = None,
    drag_torque: float | None = None,
    impact_speed: float = DEFAULT_IMPACT_SPEED,
) -> _Spec:
    """The rattle criteria of :func:`gearcore.results.metrics.rattle` (same arguments), per
    variant: columns ``beta_rms``, ``l_beta``, ``rattle_index``, ``impacts``,
    ``impacts_per_s``, ``free_flight_fraction``, ``drag_torque``,
    ``threshold_acceleration``, ``impact_energy_per_s``, ``impact_impulse_per_s``
    (prefixed ``<key>.`` when given in a dict). The gain
    ``I4 R3/(T_d4 R4)`` comes from each variant's own model, so sweeping the drag, the
    radii or the inertia moves it too.

    Parameters
    ----------
    driving_gear, loose_gear : str
        The two DOFs of the clearance element ``mesh``.
    reference : str
        The DOF whose acceleration normalizes the rattle index.
    mesh : str
        The clearance element between the two gears (its arms are R3 and R4, m).
    window : (float, float), optional
        ``(t_from, t_to)``, s, increasing and finite (default: the whole run); a window
        outside a run's samples makes that variant's metric fail.
    drag_torque : float, optional
        T_d4, N m (> 0); None evaluates each variant's drag elements on the loose gear at
        the nominal speeds.
    impact_speed : float, default ``DEFAULT_IMPACT_SPEED`` (1e-3)
        Minimum approach speed of a counted impact: m/s on the line of action for arms
        in metres, rad/s for unit arms.

    Returns
    -------
    metric spec
        An entry for ``sweep(metrics=...)``: the columns above, in the units of
        :class:`gearcore.results.metrics.RattleMetrics`.

    Raises
    ------
    ValueError
        If a name is not a non-empty string, ``window`` is not an increasing pair,
        ``drag_torque`` is not positive or ``impact_speed`` is negative.
    """
    for v, what in (
        (driving_gear, "driving_gear"),
        (loose_gear, "loose_gear"),
        (reference, "reference"),
        (mesh, "mesh"),
    ):
        _checks.name(v, f"rattle: {what}")
    td = None if drag_torque is None else _checks.positive(drag_torque, "rattle: drag_torque")
    return _Rattle(
        driving_gear,
        loose_gear,
        reference,
        mesh,
        _window(window, "rattle"),
        td,
        _speed(impact_speed, "rattle"),
    )


_P = ParamSpec("_P")
_R = TypeVar("_R")


class _WithMetrics(Generic[_P, _R]):
    """The type of :func:`sweep` for the type checker: the function, with the metric
    constructors above attached (``gc.sweep.rms(...)``). Only a cast target: no instance
    is made; the attributes take the constructors' own signatures."""

    rms = staticmethod(rms)
    peak = staticmethod(peak)
    crest_factor = staticmethod(crest_factor)
    kurtosis = staticmethod(kurtosis)
    impacts = staticmethod(impacts)
    free_flight = staticmethod(free_flight)
    rattle = staticmethod(rattle)

    def __call__(self, *args: _P.args, **kwargs: _P.kwargs) -> _R:
        # Never called: the object typed by this class is the sweep function itself.
        raise TypeError("_WithMetrics is a type for the checker, not a callable")


def _with_metrics(f: Callable[_P, _R]) -> _WithMetrics[_P, _R]:
    """``f`` with the metric constructors attached as attributes (the decorator of
    :func:`sweep`)."""
    for g in (rms, peak, crest_factor, kurtosis, impacts, free_flight, rattle):
        setattr(f, g.__name__, g)
    return cast("_WithMetrics[_P, _R]", f)


@dataclasses.dataclass(frozen=True)
class _Metric:
    """A metric with its column names: a built-in spec or a Python callable."""

    spec: Any  # _Spec or callable
    names: tuple[str, ...]  # built-in: one per spec column; callable: (key or name,)
    prefixed: bool  # callable in a dict: a returned dict's keys become "<key>.<k>"


def _metrics(metrics: Any) -> list[_Metric]:
    if metrics is None:
        return []
    if isinstance(metrics, (_Spec,)) or callable(metrics):
        metrics = [metrics]
    out: list[_Metric] = []
    if isinstance(metrics, Mapping):
        for key, spec in metrics.items():
            key = _checks.name(key, "metrics key")
            if isinstance(spec, _Spec):
                cols = spec.columns()
                names = (key,) if len(cols) == 1 else tuple(f"{key}.{c}" for c in cols)
                out.append(_Metric(spec, names, True))
            elif callable(spec):
                out.append(_Metric(spec, (key,), True))
            else:
                raise ValueError(
                    f"metrics[{key!r}] must be a gearcore.sweep metric (rms, peak, "
                    f"...) or a callable f(solution), got {spec!r}"
                )
    else:
        try:
            items = list(metrics)
        except TypeError:
            raise ValueError(
                "metrics must be a list or dict of gearcore.sweep metrics or "
                f"callables, got {metrics!r}"
            ) from None
        for spec in items:
            if isinstance(spec, _Spec):
                p = spec.default_prefix()
                out.append(
                    _Metric(spec, tuple(f"{p}.{c}" if p else c for c in spec.columns()), False)
                )
            elif callable(spec):
                out.append(_Metric(spec, (getattr(spec, "__name__", "metric"),), False))
            else:
                raise ValueError(
                    "metrics must hold gearcore.sweep metrics (rms, peak, ...) or "
                    f"callables f(solution), got {spec!r}"
                )
    seen: set[str] = set()
    for m in out:
        for n in m.names:
            if n in seen:
                raise ValueError(
                    f"metrics: column {n!r} appears twice; name them with a dict {{column: metric}}"
                )
            seen.add(n)
    return out


# -- variants -----------------------------------------------------------------------------
def _values(name: str, values: Any) -> Any:
    """A parameter's values: a list, or a callable g(rng) drawn per variant."""
    if callable(values):
        return values
    if isinstance(values, (str, bytes, Mapping)) or not hasattr(values, "__iter__"):
        raise ValueError(
            f"parameters[{name!r}] must be a sequence of values (or a callable "
            f"g(rng) drawing one), got {values!r}; for one value give [{values!r}]"
        )
    out = list(values)
    if not out:
        raise ValueError(f"parameters[{name!r}] is empty")
    return out


def row_bytes(n_columns: int) -> int:
    """Rough bytes per variant of the parameter table and the result rows (Python objects
    and the DataFrame): the parameter values, metrics and status columns, ~100 B each.

    Parameters
    ----------
    n_columns : int
        Parameter and metric columns of a row (the status columns are added here).

    Returns
    -------
    int
        Estimated bytes per variant.
    """
    return 100 * (n_columns + len(STATUS_COLUMNS) + 4)


def _variant_table(
    parameters: Any, grid: bool, budget: float = math.inf
) -> tuple[list[str], list[tuple], list[int]]:
    """(names, rows of values with callables in place, indices of the callable columns).
    A grid whose table alone would exceed ``budget`` bytes is refused before it is built."""
    try:
        import pandas as pd

        is_frame = isinstance(parameters, pd.DataFrame)
    except ImportError:  # pragma: no cover
        is_frame = False
    if is_frame:
        names = [str(c) for c in parameters.columns]
        rows = [tuple(r) for r in parameters.itertuples(index=False, name=None)]
        return names, rows, []
    if parameters is None:
        parameters = {}
    if not isinstance(parameters, Mapping):
        raise ValueError(
            "parameters must be a dict {name: values} or a pandas DataFrame of "
            f"rows, got {type(parameters).__name__}"
        )
    names = list(parameters)
    columns = [_values(n, v) for n, v in parameters.items()]
    random = [j for j, c in enumerate(columns) if callable(c)]
    fixed = [j for j, c in enumerate(columns) if not callable(c)]
    if random and not fixed:
        raise ValueError(
            "parameters: the number of variants comes from the listed values; "
            "give at least one parameter as a list (e.g. a list of repeated "
            "values) beside the random ones"
        )
    lists = [columns[j] for j in fixed]
    if grid:
        count = math.prod(len(c) for c in lists)
        if count * row_bytes(len(names)) > budget:
            sizes = " x ".join(str(len(c)) for c in lists)
            raise ValueError(
                f"parameters: the grid has {count:,} variants ({sizes}); their "
                f"table alone would need about "
                f"{count * row_bytes(len(names)) / 1e9:.3g} GB, above "
                f"max_output_bytes={budget:.3g}: sweep fewer values, split the "
                "sweep, or raise max_output_bytes"
            )
        combos = list(itertools.product(*lists))
    else:
        lengths = {n: len(c) for n, c in zip((names[j] for j in fixed), lists)}
        if len(set(lengths.values())) > 1:
            raise ValueError(
                f"parameters with grid=False must all have the same length, got {lengths}"
            )
        combos = list(zip(*lists))
    rows = []
    for combo in combos:
        row: list[Any] = [None] * len(names)
        for j, v in zip(fixed, combo):
            row[j] = v
        for j in random:
            row[j] = columns[j]
        rows.append(tuple(row))
    return names, rows, random


class _Job:
    """Everything a worker needs to run variants (picklable when its parts are)."""

    def __init__(
        self,
        model: Any,
        names: list[str],
        metrics: list[_Metric],
        options: _core.SimulationOptions | None,
        atol: Any,
    ):
        self.model: Model | None  # exactly one of model and factory is set
        self.factory: Callable[..., Any] | None
        self.names = names
        self.metrics = metrics
        self.options = options
        self.atol = atol
        if isinstance(model, Model):
            self.model = model
            self.factory = None
            self.wants_rng = False
            params = Parameters(model.specs)
            targets = [params.resolve(n) for n in names]
            canonical: dict[Path, str] = {}
            for n, t in zip(names, targets):
                if t in canonical:
                    raise ValueError(f"parameters {canonical[t]!r} and {n!r} name the same value")
                canonical[t] = n
            self.targets = targets
        else:
            self.model = None
            self.factory = model
            self.targets = []
            try:
                sig = inspect.signature(model)
            except (TypeError, ValueError):
                sig = None
            self.wants_rng = sig is not None and "rng" in sig.parameters
            if sig is not None:
                try:
                    sig.bind(
                        **{n: None for n in names}, **({"rng": None} if self.wants_rng else {})
                    )
                except TypeError as e:
                    valid = [p for p in sig.parameters if p != "rng"]
                    raise ValueError(
                        f"parameters {names} do not fit the model factory "
                        f"{getattr(model, '__name__', model)!r} ({e}); its "
                        f"parameters: {valid}"
                    ) from None
        self._params: Parameters | None = None

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_params"] = None
        return state

    def build(self, values: Sequence[Any], seed: Any) -> Model:
        if self.factory is None and not self.names:
            assert self.model is not None  # __init__ sets exactly one of model and factory
            return self.model
        if self.factory is None:
            return Model.from_specs(self.records(values, seed))
        return self._from_factory(values, seed)

    def records(self, values: Sequence[Any], seed: Any) -> Sequence[Any]:
        """The variant's records (the base model's with ``values`` at their paths, or
        the factory's model's), without compiling a network from them."""
        if self.factory is None:
            model = self.model
            assert model is not None  # __init__ sets exactly one of model and factory
            if self._params is None:
                self._params = Parameters(model.specs)
            return self._params.apply(self.targets, values) if self.names else model.specs
        return self._from_factory(values, seed).specs

    def _from_factory(self, values: Sequence[Any], seed: Any) -> Model:
        assert self.factory is not None
        kwargs = dict(zip(self.names, values))
        if self.wants_rng:
            kwargs["rng"] = seed  # the variant's numpy Generator
        model = self.factory(**kwargs)
        if not isinstance(model, Model):
            raise ValueError(
                f"the model factory must return a gearcore.Model, got {type(model).__name__}"
            )
        return model


def variant_records(model: Model | Callable[..., Model], names: list[str]) -> _Job:
    """What turns a sweep's parameter values into a variant's records, as the sweep does
    it (for runners built on the sweep, such as :func:`gearcore.ensemble`).

    Parameters
    ----------
    model : Model or callable
        A base model whose values ``names`` address, or a factory ``f(**values)``
        (given ``rng=`` if it takes one).
    names : list of str
        The parameter names.

    Returns
    -------
    object
        With ``records(values, rng) -> records`` (picklable when ``model`` is) and
        ``wants_rng`` (the factory takes ``rng``).

    Raises
    ------
    ValueError
        If a name is unknown, two name one value, or the names do not fit the factory.
    """
    return _Job(model, names, [], None, None)


def _blank_row(status: str, flag: str, message: str) -> dict:
    row = {"status": status, "flag": flag, "message": message, "t_reached": math.nan}
    row.update({s: 0 for s in STATS})
    return row


def _run_variants(
    job: _Job,
    indices: Sequence[int],
    values: Sequence[tuple],
    seeds: Sequence[Any],
    threads: int | None,
    *,
    keep: frozenset = frozenset(),
    progress: Any = None,
) -> tuple[dict[int, dict], dict[int, Solution], bool]:
    """Run variants ``indices`` (their parameter ``values``): rows by variant index, kept
    solutions, and whether Ctrl-C stopped the run (the rows then hold the finished ones)."""
    rows: dict[int, dict] = {}
    models: list[Model] = []
    built: list[int] = []  # positions in `indices` of the variants that built
    scales: list[list[float]] = []
    contexts: list[list[Any]] = []
    atols: list[list[float]] = []
    options = job.options
    assert options is not None  # a sweep's job (variant_records' jobs run nothing)
    specs = [mt.spec for mt in job.metrics if isinstance(mt.spec, _Spec)]
    for pos, (i, vals, seed) in enumerate(zip(indices, values, seeds)):
        try:
            m = job.build(vals, seed)
            sc: list[float] = []
            ctx: list[Any] = []
            for spec in specs:
                spec_scales, c = spec.prepare(m)
                sc.extend(spec_scales)
                ctx.append(c)
            atol = None if job.atol is None else _absolute_tolerances(m, job.atol, options.rtol)
        except Exception as e:  # an invalid value for this variant: a row, not an error
            rows[i] = _blank_row("invalid", "INVALID", f"{type(e).__name__}: {e}")
            if progress is not None:
                progress(1)
            continue
        models.append(m)
        built.append(pos)
        scales.append(sc)
        contexts.append(ctx)
        if atol is not None:
            atols.append(atol)
    reducers = [
        _core.Reducer(kind, target, window, threshold)
        for spec in specs
        for kind, target, window, threshold in spec.reducers()
    ]
    callables = [mt for mt in job.metrics if not isinstance(mt.spec, _Spec)]
    keep_flags = [bool(callables) or indices[pos] in keep for pos in built]
    extra: dict[int, tuple[dict, str]] = {}
    solutions: dict[int, Solution] = {}

    def on_done(k: int, raw: Any) -> None:
        i = indices[built[k]]
        if raw is not None:
            sol = Solution(raw, models[k])
            if raw.status == 0:
                extra[k] = _call_metrics(callables, sol)
            if i in keep:
                solutions[i] = sol
        if progress is not None:
            progress(1)

    need_callback = bool(callables) or bool(keep) or progress is not None
    out = _core.run_batch(
        [m._core for m in models],
        options,
        reducers,
        atol=atols,
        scales=np.array(scales, dtype=float).reshape(len(models), len(reducers))
        if reducers
        else None,
        threads=0 if threads is None else int(threads),
        keep=keep_flags,
        on_done=on_done if need_callback else None,
    )
    # Plain Python numbers, converted once (numpy scalars per item cost microseconds).
    done, status_out = out["done"].tolist(), out["status"].tolist()
    t_reached, stats_out = out["t_reached"].tolist(), out["stats"].tolist()
    values_out = out["values"].tolist()
    builtin = [(mt, len(mt.spec.reducers())) for mt in job.metrics if isinstance(mt.spec, _Spec)]
    for k, pos in enumerate(built):
        if not done[k]:
            continue
        i = indices[pos]
        status = status_out[k]
        if status == 0:
            state = "ok"
        elif status == _core.VARIANT_ERROR:
            state = "invalid"
        else:
            state = "failed"
        row = {
            "status": state,
            "flag": out["flag"][k],
            "message": out["message"][k],
            "t_reached": t_reached[k],
        }
        row.update(zip(STATS, stats_out[k]))
        metrics: dict[str, Any] = {}
        col = 0
        for si, (metric, n) in enumerate(builtin):
            vals = values_out[k][col : col + n]
            metrics.update(zip(metric.names, metric.spec.finish(vals, contexts[k][si])))
            col += n
        if k in extra:
            more, error = extra[k]
            metrics.update(more)
            if error and state == "ok":
                row["status"], row["message"] = "metric_error", error
        rows[i] = {**metrics, **row}
    return rows, solutions, bool(out["interrupted"])


def _call_metrics(callables: list[_Metric], sol: Solution) -> tuple[dict, str]:
    """Columns from the Python metrics of one solution, and the first error's text."""
    out: dict[str, Any] = {}
    error = ""
    for metric in callables:
        name = metric.names[0]
        try:
            value = metric.spec(sol)
        except Exception as e:  # a metric that fails on one variant: reported in its row
            error = error or f"metric {name!r} raised {type(e).__name__}: {e}"
            continue
        if isinstance(value, Mapping):
            for k, v in value.items():
                out[f"{name}.{k}" if metric.prefixed else str(k)] = v
        elif isinstance(value, (numbers.Real, np.floating, np.integer)) and not isinstance(
            value, bool
        ):
            out[name] = value
        else:
            error = error or (
                f"metric {name!r} must return a float or a dict, got {type(value).__name__}"
            )
    return out, error


# -- progress -----------------------------------------------------------------------------
class _Progress:
    def __init__(self, total: int, enabled: bool):
        self.bar = None
        if enabled and total > 1 and sys.stderr.isatty():
            try:
                from tqdm.auto import tqdm
            except ImportError:  # pragma: no cover - tqdm is a dependency
                return
            self.bar = tqdm(total=total, desc="sweep", unit="variant", file=sys.stderr)

    def __call__(self, n: int) -> None:
        if self.bar is not None:
            self.bar.update(n)

    @property
    def active(self) -> bool:
        return self.bar is not None

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# -- the sweep ------------------------------------------------------------------------------
_SIMULATE_OPTIONS = (
    "t0",
    "rtol",
    "atol",
    "method",
    "max_step",
    "max_steps",
    "initial_state",
    "max_window_events",
    "event_window",
    "exact_rms",
    "oversample",
)


def _options(t_end: Any, dt: Any, kw: dict) -> tuple[_core.SimulationOptions, Any, int]:
    unknown = sorted(set(kw) - set(_SIMULATE_OPTIONS))
    if unknown:
        raise TypeError(
            f"sweep() got unexpected keyword argument(s) {unknown}; simulate "
            f"options are {list(_SIMULATE_OPTIONS)}"
        )
    if kw.get("oversample", 1) != 1:
        raise ValueError(
            "sweep: oversample is not supported (peak, crest factor and kurtosis "
            "read the solver's grid); simulate the variants you need anti-aliased "
            "with gearcore.simulate(..., oversample=k)"
        )
    options = checked_options(
        t0=kw.get("t0", 0.0),
        t_end=t_end,
        dt=dt,
        rtol=kw.get("rtol", 1e-8),
        method=kw.get("method", "bdf"),
        max_step=kw.get("max_step"),
        max_steps=kw.get("max_steps"),
        max_window_events=kw.get("max_window_events", 200),
        event_window=kw.get("event_window", 1e-5),
        exact_rms=kw.get("exact_rms", True),
    )
    options.dt = _checks.positive(dt, "dt")
    initial = kw.get("initial_state")
    options.initial_state = [] if initial is None else _state(initial)
    # The output grid must exist (checked once here, not per variant).
    samples = _core_output_samples(options.t0, options.t_end, options.dt)
    return options, kw.get("atol"), samples


def _core_output_samples(t0: float, t_end: float, dt: float) -> int:
    n = (t_end - t0) / dt
    k = round(n)
    if not (k >= 1 and abs(n - k) <= 1e-9 * max(1.0, abs(n))):
        raise ValueError(
            f"t_end - t0 = {t_end - t0!r} s must be a positive multiple of dt = {dt!r} s"
        )
    return int(k) + 1


def _check_windows(metrics: list[_Metric], options: _core.SimulationOptions, samples: int) -> None:
    """Every window inside the output grid with at least two samples (Solution.window)."""
    n = samples
    t0, dt = options.t0, options.dt
    t_last = options.t_end
    for metric in metrics:
        if not isinstance(metric.spec, _Spec):
            continue
        w = getattr(metric.spec, "window", None)
        if w is None:
            continue
        found = _core.sample_window_uniform(t0, dt, n, t_last, w[0], w[1])
        _checks.window_slice(
            found,
            w[0],
            w[1],
            what=f"metric {metric.names[0]!r}: window",
            inside=f"the run [{t0:g}, {t_last:g}] s",
        )


def _keep(keep: Any, n: int) -> frozenset:
    if keep is None or keep is False:
        return frozenset()
    if keep is True:
        return frozenset(range(n))
    try:
        out = frozenset(int(i) for i in keep)
    except (TypeError, ValueError):
        raise ValueError(
            f"keep must be None, True or a list of variant indices, got {keep!r}"
        ) from None
    bad = [i for i in out if not 0 <= i < n]
    if bad:
        raise ValueError(f"keep: variant indices {sorted(bad)} are outside 0..{n - 1}")
    return out


def _frame(
    names: list[str],
    values: list[tuple],
    rows: dict[int, dict],
    solutions: dict[int, Solution] | None,
    metric_columns: list[str],
) -> pandas.DataFrame:
    import pandas as pd

    order = sorted(rows)
    records = []
    for i in order:
        rec = dict(zip(names, values[i]))
        rec.update(rows[i])
        if solutions is not None:
            rec["solution"] = solutions.get(i)
        records.append(rec)
    columns = list(names) + list(metric_columns)
    extra = []
    for rec in records:
        for k in rec:
            if k not in columns and k not in extra and k not in STATUS_COLUMNS and k != "solution":
                extra.append(k)
    columns += extra + list(STATUS_COLUMNS) + (["solution"] if solutions is not None else [])
    df = (
        pd.DataFrame.from_records(records, columns=columns, index=None)
        if records
        else pd.DataFrame(columns=columns)
    )
    df.index = pd.Index(order, name="variant")
    return df


@_with_metrics
def sweep(
    model: Model | Callable[..., Model],
    parameters: Mapping[str, Any] | pandas.DataFrame | None = None,
    *,
    t_end: float,
    dt: float,
    metrics: Any = None,
    grid: bool = True,
    threads: int | None = None,
    executor: cf.Executor | None = None,
    progress: bool = True,
    seed: int | np.random.SeedSequence | None = None,
    keep: bool | Iterable[int] | None = None,
    chunk_size: int | None = None,
    max_output_bytes: float = 4e9,
    **simulate_kwargs: Any,
) -> pandas.DataFrame:
    """Simulate every variant of ``model`` and tabulate its metrics, one row per variant.

    Parameters
    ----------
    model : Model or callable
        A :class:`gearcore.Model`, whose values ``parameters`` address by name; or a
        factory ``f(**row) -> Model`` (e.g. a preset), called with each variant's
        parameters as keyword arguments (and ``rng=`` if it takes one, see ``seed``).
    parameters : dict or DataFrame
        ``{name: values}``: a grid (``grid=True``, the Cartesian product, first name
        slowest) or rows zipped (``grid=False``); or a DataFrame, one variant per row.
        Names address a model's recorded values: ``"<element or load>.<argument>"``
        (``"clutch.stiffness"``, ``"mesh.backlash"``, ``"mesh.arms[1]"``), items of list
        arguments by index or field (``"engine.harmonics[0][1]"`` or
        ``"engine.harmonics[0].amplitude"``; fields omega/amplitude/phase of harmonics,
        order/amplitude/phase of engine orders, end_angle/stiffness of clutch stages; dict
        keys as ``"clutch.hysteresis.drive[0]"``; fields of defects as
        ``"mesh.defects[0].width"``) and DOF values ``"<dof>.inertia"`` (or
        ``.mass``), ``.speed``, ``.acceleration``, ``.position`` (nominal motion or
        prescribed motion), ``.harmonics[i].amplitude`` (prescribed),
        ``.initial_position``, ``.initial_velocity``. An unknown name raises ValueError
        listing the valid ones. A value may also be a callable ``g(rng)``, drawn once per
        variant (see ``seed``).
    t_end, dt : float
        End time and output interval of every run, s (as :func:`gearcore.simulate`).
    metrics : list or dict
        Built-in metrics computed in C++ before a run's signals are freed:
        :func:`rms`, :func:`peak`, :func:`crest_factor`, :func:`kurtosis` (of a DOF's
        acceleration over a window), :func:`impacts`, :func:`free_flight` (of a contact),
        :func:`rattle` (the criteria of :func:`gearcore.results.metrics.rattle`); and Python
        callables ``f(solution) -> float | dict``, run on this process's main thread as
        each variant completes, its solution released after. A list names the columns
        after the metric (``"loose.rms"``, ``"mesh.impacts"``, a callable's
        ``__name__`` or its dict's keys); a dict ``{column: metric}`` names them itself.
    grid : bool
        Cartesian product (True) or zip (False) of the dict's value lists.
    threads : int, optional
        Worker threads of the local run (default: all cores). With an executor, each task
        runs on one thread unless given.
    executor : concurrent.futures.Executor, optional
        Run chunks of variants as tasks of this executor (a ``ProcessPoolExecutor``,
        ``dask.distributed.Client(...).get_executor()``, ...), sized from a first variant
        run locally so that each task takes about 0.1 s (``chunk_size`` overrides).
        The model (or factory), parameters and metrics must pickle. The rows are
        identical to a local run's.
    progress : bool
        A progress bar (tqdm) on stderr when it is a terminal.
    seed : int or SeedSequence, optional
        Randomness for parameter generators and factories: variant ``i`` gets
        ``numpy.random.default_rng(numpy.random.SeedSequence(seed).spawn(n)[i])``,
        indexed by variant (not by chunk or thread), so a sweep is reproducible and a
        variant's draw does not depend on how the sweep was split. Callable parameter
        values ``g(rng)`` draw from it in the order of ``parameters``; a factory taking
        ``rng`` gets it after those draws. ``None``: fresh entropy.
    keep : True or list of int, optional
        Variants whose :class:`gearcore.Solution` is kept, in a ``solution`` column
        (local runs only; a solution holds every signal).
    chunk_size : int, optional
        Variants per executor task.
    max_output_bytes : float
        Memory budget, bytes (default 4e9): a sweep whose result table, kept solutions
        and in-flight signals (one run per worker thread) would exceed it is refused up
        front with a ValueError, before anything runs. Local runs are fed to the threads
        in blocks of variants, so the built models never all sit in memory at once.
    **simulate_kwargs
        ``t0``, ``rtol``, ``atol``, ``method``, ``max_step``, ``max_steps``,
        ``initial_state``, ``max_window_events``, ``event_window``, ``exact_rms`` of
        :func:`gearcore.simulate` (the same for every variant).

    Returns
    -------
    pandas.DataFrame
        Indexed by ``variant`` (0..n-1): the parameter values, the metrics (NaN where a
        variant failed), ``status`` (``"ok"``, ``"failed"`` — an integration error,
        ``flag`` naming it —, ``"invalid"`` — a parameter value the model rejects — or
        ``"metric_error"`` — a Python metric raised), ``flag`` (CVODE's flag name),
        ``message``, ``t_reached`` and the solver statistics (``steps``, ``rhs_evals``,
        ``jac_evals``, ``root_evals``, ``events``, ``error_test_failures``,
        ``nonlinear_convergence_failures``, ``reinitializations``). A failing variant
        never stops the sweep.

    Raises
    ------
    ValueError
        Unknown parameter names, bad metrics or windows, bad options.
    gearcore.SweepInterrupted
        Ctrl-C; ``.partial`` holds the rows finished before it.

    Notes
    -----
    A variant's row does not depend on the thread count, the executor or the chunking:
    each variant is one independent, deterministic simulation, the same as
    ``gearcore.simulate`` with the same arguments, and its metrics equal those of
    :meth:`gearcore.Solution.rms` and :func:`gearcore.results.metrics.rattle` on that solution
    bit for bit.
    """
    options, atol, samples = _options(t_end, dt, simulate_kwargs)
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
    if chunk_size is not None:
        if (
            isinstance(chunk_size, bool)
            or not isinstance(chunk_size, (int, np.integer))
            or chunk_size < 1
        ):
            raise ValueError(f"chunk_size must be a positive integer or None, got {chunk_size!r}")
    if executor is not None and not isinstance(executor, cf.Executor):
        raise ValueError(
            "executor must be a concurrent.futures.Executor (e.g. "
            "ProcessPoolExecutor, dask's Client.get_executor()), got "
            f"{type(executor).__name__}"
        )
    if not isinstance(model, Model) and not callable(model):
        raise ValueError(
            f"model must be a gearcore.Model or a callable returning one, got "
            f"{type(model).__name__}"
        )
    budget = _checks.positive(max_output_bytes, "max_output_bytes")
    metric_list = _metrics(metrics)
    _check_windows(metric_list, options, samples)
    names, table, random = _variant_table(parameters, grid, budget)
    n = len(table)
    kept = _keep(keep, n)
    if kept and executor is not None:
        raise ValueError(
            "keep is not supported with an executor (solutions stay where they "
            "were computed); run those variants locally"
        )
    job = _Job(model, names, metric_list, options, atol)
    metric_columns = [c for m in metric_list if isinstance(m.spec, _Spec) for c in m.names]

    # Randomness by variant index, not by chunk or thread: variant i's generator is
    # seeded from child i of SeedSequence(seed); the callable values draw from it first,
    # then the factory gets it (a Generator pickles with its state, so a remote build
    # draws exactly what a local one does).
    rngs: list[Any] = [None] * n
    if random or job.wants_rng:
        root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        rngs = [np.random.default_rng(child) for child in root.spawn(n)]
    values: list[tuple] = []
    for row, rng in zip(table, rngs):
        if random:
            row = tuple(v(rng) if j in random else v for j, v in enumerate(row))
        values.append(row)
    seeds = rngs if job.wants_rng else [None] * n

    # Structure checks of the built-in metrics against the base model (or variant 0).
    probe = None
    if n:
        probe = job.model if job.model is not None else _probe(job, values[0], seeds[0])
    if probe is not None:
        for m in metric_list:
            if isinstance(m.spec, _Spec):
                m.spec.check(probe)
    n_columns = len(names) + len(metric_columns)
    workers = (threads or os.cpu_count() or 1) if executor is None else 1
    _check_budget(n, n_columns, probe, samples, workers, len(kept), budget)

    bar = _Progress(n, progress)
    rows: dict[int, dict] = {}
    solutions: dict[int, Solution] = {}
    try:
        if executor is None:
            # Blocks of variants: their models are built per block, not all at once.
            block = max(LOCAL_BLOCK, 4 * workers)
            for lo in range(0, n, block):
                idx = list(range(lo, min(lo + block, n)))
                part, kept_part, interrupted = _run_variants(
                    job,
                    idx,
                    values[lo : idx[-1] + 1],
                    seeds[lo : idx[-1] + 1],
                    threads,
                    keep=kept,
                    progress=bar if bar.active else None,
                )
                rows.update(part)
                solutions.update(kept_part)
                if interrupted:
                    raise KeyboardInterrupt
        else:
            _run_on_executor(job, values, seeds, executor, threads, chunk_size, bar, rows)
    except KeyboardInterrupt:
        bar.close()
        partial = _frame(names, values, rows, solutions if kept else None, metric_columns)
        raise SweepInterrupted(
            f"sweep interrupted: {len(rows)} of {n} variants finished (see .partial)",
            partial=partial,
        ) from None
    bar.close()
    return _frame(names, values, rows, solutions if kept else None, metric_columns)


def _check_budget(
    n: int,
    n_columns: int,
    model: Model | None,
    samples: int,
    workers: int,
    kept: int,
    budget: float,
) -> None:
    """Refuse a sweep whose table, kept solutions and in-flight signals exceed the budget."""
    table = n * row_bytes(n_columns)
    run = samples * output_bytes_per_sample(model) if model is not None else 0
    signals = (min(workers, n) + kept) * run
    if table + signals > budget:
        raise ValueError(
            f"the sweep would need about {(table + signals) / 1e9:.3g} GB ({n:,} result rows: "
            f"{table / 1e9:.3g} GB; {min(workers, n)} runs in flight + {kept} kept solutions "
            f"of {run / 1e9:.3g} GB each), above max_output_bytes={budget:.3g}: keep fewer "
            "solutions, raise dt, shorten t_end, split the sweep, or raise max_output_bytes"
        )


def _probe(job: _Job, values: tuple, rng: Any) -> Model | None:
    import copy

    try:
        return job.build(values, copy.deepcopy(rng))  # the variant's own draws stay unused
    except Exception:  # reported in the variant's row
        return None


def _run_on_executor(
    job: _Job,
    values: list[tuple],
    seeds: list[Any],
    executor: cf.Executor,
    threads: int | None,
    chunk_size: int | None,
    bar: _Progress,
    rows: dict[int, dict],
) -> None:
    n = len(values)
    if n == 0:
        return
    start = 0
    if chunk_size is None:
        # Time a first variant here to size the tasks (its row is the one a worker would
        # compute: the same deterministic run).
        t = time.perf_counter()
        first, _, interrupted = _run_variants(job, [0], values[:1], seeds[:1], 1)
        elapsed = time.perf_counter() - t
        rows.update(first)
        bar(1)
        if interrupted:
            raise KeyboardInterrupt
        chunk_size = max(1, math.ceil(TASK_SECONDS / max(elapsed, 1e-6)))
        start = 1
    futures = {}
    try:
        for lo in range(start, n, chunk_size):
            idx = list(range(lo, min(lo + chunk_size, n)))
            fut = executor.submit(
                _run_chunk_threads,
                job,
                idx,
                [values[i] for i in idx],
                [seeds[i] for i in idx],
                threads,
            )
            futures[fut] = len(idx)
        for fut in cf.as_completed(futures):
            rows.update(fut.result())
            bar(futures[fut])
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


def _run_chunk_threads(
    job: _Job, indices: list[int], values: list[tuple], seeds: list[Any], threads: int | None
) -> dict[int, dict]:
    rows, _, interrupted = _run_variants(
        job, indices, values, seeds, 1 if threads is None else threads
    )
    if interrupted:
        raise KeyboardInterrupt
    return rows
