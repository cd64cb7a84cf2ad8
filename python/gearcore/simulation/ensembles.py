"""Ensembles: every metric of a rattling run as a statistic with its uncertainty.

A rattling gear is chaotic, so the metric of one run is one sample. :func:`ensemble`
runs ``replicates`` runs of each design that differ by a documented perturbation
(:mod:`gearcore.simulation.perturb`), as one :func:`gearcore.sweep` (the C++ threads, or any
executor), and returns an :class:`Ensemble`: the tidy table (one row per design ×
replicate), the summary with confidence intervals, paired comparisons of designs, the
convergence of the interval with the number of replicates, and whether a design is
periodic (one number) or chaotic (a distribution). :func:`tolerance_check` runs the
same ensemble at several solver tolerances and says whether the mean moves outside
its interval.

Replicate ``r`` of every design draws its perturbation from the same generator,
``numpy.random.SeedSequence(seed, spawn_key=(r, 0))``: designs are compared on common
random numbers (paired replicates), and a replicate's draw does not depend on the
thread count, the executor or the other designs.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import _checks
from gearcore.analysis import chaos, uncertainty
from gearcore.model import Model
from gearcore.simulation.perturb import Perturbation
from gearcore.simulation.sweeps import STATS, STATUS_COLUMNS, sweep, variant_records

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

__all__ = ["Ensemble", "Section", "ensemble", "tolerance_check"]

_SECTION = "_section"


@dataclasses.dataclass(frozen=True)
class Section:
    """A Poincaré section of each replicate: the velocities of ``dofs`` once per
    ``period`` over the last ``cycles`` periods of the run, to tell a periodic design
    from a chaotic one (:func:`gearcore.analysis.chaos.classify`).

    Parameters
    ----------
    dofs : tuple of str
        The DOFs whose velocities are sampled (e.g. the loose gears).
    period : float
        The forcing period, s (e.g. ``2*pi/omega`` of the excitation, or of the engine
        order that excites the rattle).
    cycles : int
        Periods sampled, at the end of the run (at least 16 for ``max_period=8``).
    """

    dofs: tuple[str, ...]
    period: float
    cycles: int = 32

    def __post_init__(self) -> None:
        dofs = (self.dofs,) if isinstance(self.dofs, str) else tuple(self.dofs)
        if not dofs:
            raise ValueError("section: dofs must name at least one DOF")
        object.__setattr__(self, "dofs", tuple(_checks.name(d, "section dofs") for d in dofs))
        object.__setattr__(self, "period", _checks.positive(self.period, "section period"))
        c = self.cycles
        if isinstance(c, bool) or not isinstance(c, (int, np.integer)) or c < 2:
            raise ValueError(f"section cycles must be an integer >= 2, got {c!r}")
        object.__setattr__(self, "cycles", int(c))

    def __call__(self, solution: Any) -> dict[str, float]:
        """Section points and signal ranges of one solution (a sweep metric).

        Parameters
        ----------
        solution : gearcore.Solution
            One replicate's run.

        Returns
        -------
        dict of str to float
            ``"<j>.<k>"``: DOF j's velocity at cycle k; ``"<j>.range"``: its range
            over the sampled periods.
        """
        t = solution.t
        times = t[-1] - self.period * np.arange(self.cycles - 1, -1, -1)
        if times[0] < t[0]:
            raise ValueError(
                f"section: {self.cycles} periods of {self.period:g} s do not fit in the "
                f"run ({t[-1] - t[0]:g} s)"
            )
        out: dict[str, float] = {}
        inside = t >= times[0]
        for j, dof in enumerate(self.dofs):
            v = solution.velocity(dof)
            points = np.interp(times, t, v)
            out.update({f"{j}.{k}": float(p) for k, p in enumerate(points)})
            out[f"{j}.range"] = float(np.ptp(v[inside]))
        return out


class _Replicates:
    """The sweep's model factory: design values and a replicate index -> a Model
    (picklable when the model or factory and the perturbations are)."""

    def __init__(
        self,
        model: Model | Callable[..., Model],
        names: list[str],
        perturbations: tuple[Perturbation, ...],
        entropy: int,
    ):
        self.names = names
        self.perturbations = perturbations
        self.entropy = entropy
        self.variants = variant_records(model, names)  # unknown names raise here

    def generator(self, replicate: int, stream: int) -> np.random.Generator:
        """The replicate's generator (stream 0: perturbations, 1: the factory's rng)."""
        return np.random.default_rng(
            np.random.SeedSequence(self.entropy, spawn_key=(int(replicate), stream))
        )

    def __call__(self, replicate: int, **values: Any) -> Model:
        rng = self.generator(replicate, 1) if self.variants.wants_rng else None
        records = self.variants.records([values[n] for n in self.names], rng)
        draws = self.generator(replicate, 0)
        for p in self.perturbations:
            records = p.apply(list(records), draws)
        return Model.from_specs(records)


def _perturbations(perturb: Any) -> tuple[Perturbation, ...]:
    items = [perturb] if isinstance(perturb, Perturbation) else perturb
    if items is None or isinstance(items, (str, bytes)) or not isinstance(items, Sequence):
        raise ValueError(
            "perturb must be a gearcore.simulation.perturb perturbation or a list of them (e.g. "
            f"gearcore.simulation.perturb.initial()), got {perturb!r}"
        )
    out = tuple(items)
    if not out:
        raise ValueError("perturb: give at least one perturbation (replicates would be equal)")
    for p in out:
        if not isinstance(p, Perturbation):
            raise ValueError(
                f"perturb items must be gearcore.perturb perturbations, got {p!r} (wrap a "
                "function with gearcore.simulation.perturb.custom)"
            )
    return out


def _designs(parameters: Any, grid: bool) -> tuple[list[str], list[tuple]]:
    import pandas as pd

    if parameters is None:
        return [], [()]
    if isinstance(parameters, pd.DataFrame):
        names = [str(c) for c in parameters.columns]
        rows = [tuple(r) for r in parameters.itertuples(index=False, name=None)]
    elif isinstance(parameters, Mapping):
        names = [str(n) for n in parameters]
        lists = []
        for n, v in parameters.items():
            if callable(v) or isinstance(v, (str, bytes, Mapping)) or not hasattr(v, "__iter__"):
                raise ValueError(
                    f"parameters[{n!r}] must be a list of values (an ensemble's designs are "
                    f"fixed; randomness comes from perturb), got {v!r}"
                )
            lists.append(list(v))
            if not lists[-1]:
                raise ValueError(f"parameters[{n!r}] is empty")
        if grid:
            rows = list(itertools.product(*lists))
        else:
            lengths = {n: len(c) for n, c in zip(names, lists)}
            if len(set(lengths.values())) > 1:
                raise ValueError(
                    f"parameters with grid=False must all have the same length, got {lengths}"
                )
            rows = list(zip(*lists))
    else:
        raise ValueError(
            "parameters must be a dict {name: values} or a pandas DataFrame of designs, "
            f"got {type(parameters).__name__}"
        )
    for reserved in ("design", "replicate"):
        if reserved in names:
            raise ValueError(f"parameters: {reserved!r} is a column of the ensemble's table")
    if not rows:
        raise ValueError("parameters: no designs")
    return names, rows


def _count(value: Any, what: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ValueError(f"{what} must be an integer >= {low}, got {value!r}")
    return int(value)


def ensemble(
    model: Model | Callable[..., Model],
    replicates: int,
    *,
    perturb: Perturbation | Sequence[Perturbation],
    t_end: float,
    dt: float,
    metrics: Any,
    parameters: Mapping[str, Any] | pandas.DataFrame | None = None,
    grid: bool = True,
    seed: int | None = None,
    section: Section | None = None,
    confidence: float = 0.95,
    threads: int | None = None,
    executor: Any = None,
    progress: bool = True,
    chunk_size: int | None = None,
    max_output_bytes: float = 4e9,
    **simulate_kwargs: Any,
) -> Ensemble:
    """Run ``replicates`` perturbed runs of each design and report each metric as a
    statistic.

    Parameters
    ----------
    model : Model or callable
        The design, or the base whose values ``parameters`` address by name (as
        :func:`gearcore.sweep`); or a factory ``f(**design) -> Model`` (given ``rng=``,
        the replicate's generator, if it takes one).
    replicates : int
        Runs per design (at least 2: one run has no spread).
    perturb : perturbation or list of perturbations
        How replicates differ (:mod:`gearcore.simulation.perturb`: ``initial``,
        ``excitation_phase``, ``rack_random_pitch``, ``custom``), applied in order.
    t_end, dt : float
        End time and output interval of every run, s.
    metrics : list or dict
        As :func:`gearcore.sweep` (built-in C++ metrics and Python callables).
    parameters : dict or DataFrame, optional
        The designs: ``{name: values}`` (a grid, or zipped with ``grid=False``) or one
        design per DataFrame row. Default: ``model`` alone.
    grid : bool
        Cartesian product (True) or zip (False) of the dict's value lists.
    seed : int, optional
        Seed of the perturbations (default: fresh entropy, kept in
        :attr:`Ensemble.seed` so the ensemble can be rerun exactly).
    section : Section, optional
        Poincaré section points of every replicate, for :meth:`Ensemble.regime`.
    confidence : float
        Confidence level of the intervals, in (0, 1).
    threads, executor, progress, chunk_size, max_output_bytes
        As :func:`gearcore.sweep`.
    **simulate_kwargs
        Simulate options of :func:`gearcore.sweep` (``rtol``, ``method``, ...), the same
        for every run.

    Returns
    -------
    Ensemble
        The table of runs and the statistics over it.

    Raises
    ------
    ValueError
        Bad replicates, perturbations, parameters, seed or section; anything
        :func:`gearcore.sweep` refuses. A run that fails or a value a design rejects is
        a row with its status, never an exception.
    gearcore.SweepInterrupted
        Ctrl-C; ``.partial`` holds the rows finished.
    """
    import pandas as pd

    n_rep = _count(replicates, "replicates", 2)
    perturbations = _perturbations(perturb)
    confidence = uncertainty._confidence(confidence)
    if seed is None:
        entropy = int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    else:
        entropy = _count(seed, "seed", 0)
    if section is not None:
        if not isinstance(section, Section):
            raise ValueError(f"section must be a gearcore.simulation.Section, got {section!r}")
        span = _checks.real(t_end, "t_end") - _checks.real(simulate_kwargs.get("t0", 0.0), "t0")
        if (section.cycles - 1) * section.period > span:
            raise ValueError(
                f"section: {section.cycles} periods of {section.period:g} s do not fit in "
                f"the run ({span:g} s): take fewer cycles or a longer run"
            )
    if "initial_state" in simulate_kwargs and any(
        type(p).__name__ == "Initial" for p in perturbations
    ):
        raise ValueError(
            "perturb.initial moves the model's initial state, which initial_state= "
            "replaces: put the initial state on the model (Model.set_initial) instead"
        )
    if not isinstance(model, Model) and not callable(model):
        raise ValueError(
            f"model must be a gearcore.Model or a callable returning one, got "
            f"{type(model).__name__}"
        )
    names, designs = _designs(parameters, grid)
    factory = _Replicates(model, names, perturbations, entropy)
    rows = [(*d, r) for d in designs for r in range(n_rep)]
    table = pd.DataFrame(rows, columns=[*names, "replicate"])
    metric_arg = metrics
    if section is not None:
        metric_arg = _with_section(metrics, section)
    out = sweep(
        factory,
        table,
        t_end=t_end,
        dt=dt,
        metrics=metric_arg,
        threads=threads,
        executor=executor,
        progress=progress,
        chunk_size=chunk_size,
        max_output_bytes=max_output_bytes,
        **simulate_kwargs,
    )
    out.insert(0, "design", [d for d in range(len(designs)) for _ in range(n_rep)])
    out.index.name = "run"
    return Ensemble(out, names, n_rep, entropy, confidence, section)


class _PrefixedSection:
    """A section as a list metric: its columns carry the ``_section.`` prefix themselves
    (a list's callables name their dict's columns by the keys alone)."""

    __name__ = _SECTION

    def __init__(self, section: Section):
        self.section = section

    def __call__(self, solution: Any) -> dict[str, float]:
        return {f"{_SECTION}.{k}": v for k, v in self.section(solution).items()}


def _with_section(metrics: Any, section: Section) -> Any:
    """The user's metrics, untouched, plus the section's columns ``_section.<j>.<k>``."""
    if isinstance(metrics, Mapping):
        if _SECTION in metrics:
            raise ValueError(f"metrics: {_SECTION!r} is the section's column")
        return {**metrics, _SECTION: section}  # a dict's callables are prefixed by key
    items = [metrics] if callable(metrics) or not hasattr(metrics, "__iter__") else list(metrics)
    return [*items, _PrefixedSection(section)]


class Ensemble:
    """The runs of an ensemble and the statistics over them (see :func:`ensemble`).

    Parameters
    ----------
    table : pandas.DataFrame
        One row per design × replicate (the sweep's columns plus ``design`` and
        ``replicate``).
    parameters : list of str
        The design columns.
    replicates : int
        Runs per design.
    seed : int
        The perturbations' seed.
    confidence : float
        Confidence level of the intervals.
    section : Section or None
        The Poincaré section taken, if any.
    """

    def __init__(
        self,
        table: pandas.DataFrame,
        parameters: list[str],
        replicates: int,
        seed: int,
        confidence: float,
        section: Section | None = None,
    ):
        prefix = _SECTION + "."
        section_cols = [c for c in table.columns if str(c).startswith(prefix)]
        self._section_table = table[["design", "replicate", *section_cols]]
        self.table = table.drop(columns=section_cols)
        self.parameters = list(parameters)
        self.replicates = replicates
        self.seed = seed
        self.confidence = confidence
        self.section = section
        skip = {"design", "replicate", *self.parameters, *STATUS_COLUMNS, *STATS}
        self.metrics = [c for c in self.table.columns if c not in skip and c != "solution"]

    def __repr__(self) -> str:
        n_designs = len(self.designs())
        ok = int((self.table["status"] == "ok").sum())
        return (
            f"<Ensemble: {n_designs} design(s) x {self.replicates} replicates, "
            f"{ok}/{len(self.table)} runs ok, metrics {self.metrics}, seed {self.seed}>"
        )

    # -- selection ------------------------------------------------------------------------
    def designs(self) -> pandas.DataFrame:
        """The designs, one row each.

        Returns
        -------
        pandas.DataFrame
            Indexed by ``design``: the parameter values, ``runs_ok`` and ``runs_failed``.
        """
        g = self.table.groupby("design", sort=True)
        first = g.first()[self.parameters] if self.parameters else g.size().to_frame().iloc[:, :0]
        out = first.copy()
        ok = g["status"].agg(lambda s: int((s == "ok").sum()))
        out["runs_ok"] = ok
        out["runs_failed"] = g.size() - ok
        return out

    def design(self, which: int | Mapping[str, Any] = 0) -> int:
        """The index of a design.

        Parameters
        ----------
        which : int or dict
            A design index, or ``{parameter: value}`` matching exactly one design.

        Returns
        -------
        int
            The design index.

        Raises
        ------
        ValueError
            If no design, or several, match.
        """
        n = int(self.table["design"].max()) + 1
        if isinstance(which, (int, np.integer)) and not isinstance(which, bool):
            if not 0 <= which < n:
                raise ValueError(f"design {which!r} is outside 0..{n - 1}")
            return int(which)
        if not isinstance(which, Mapping):
            raise ValueError(
                f"design must be an index or a dict of parameter values, got {which!r}"
            )
        d = self.designs()
        unknown = sorted(set(which) - set(self.parameters))
        if unknown:
            raise ValueError(f"design: {unknown} are not parameters; parameters: {self.parameters}")
        mask = np.ones(len(d), dtype=bool)
        for k, v in which.items():
            mask &= np.array([_same(x, v) for x in d[k]])
        hits = list(d.index[mask])
        if len(hits) != 1:
            raise ValueError(f"design {dict(which)!r} matches {len(hits)} designs, not one")
        return int(hits[0])

    def _metric(self, metric: str) -> str:
        if metric not in self.metrics:
            raise ValueError(f"metric {metric!r} is not a column; metrics: {self.metrics}")
        return metric

    def samples(self, metric: str, design: int | Mapping[str, Any] = 0) -> np.ndarray:
        """A metric's values over the design's successful replicates, by replicate.

        Parameters
        ----------
        metric : str
            A metric column.
        design : int or dict
            The design (see :meth:`design`).

        Returns
        -------
        numpy.ndarray
            One value per replicate whose run succeeded, in replicate order.

        Raises
        ------
        ValueError
            If the metric or design is unknown.
        """
        rows = self._rows(self._metric(metric), self.design(design))
        return rows[metric].to_numpy(dtype=float)

    def _rows(self, metric: str, design: int) -> pandas.DataFrame:
        t = self.table
        sel = t[(t["design"] == design) & (t["status"] == "ok")]
        return sel[["replicate", metric]].dropna()

    # -- statistics -----------------------------------------------------------------------
    def estimate(self, metric: str, design: int | Mapping[str, Any] = 0) -> uncertainty.Estimate:
        """Mean, spread and confidence interval of a metric over a design's replicates.

        Parameters
        ----------
        metric : str
            A metric column.
        design : int or dict
            The design.

        Returns
        -------
        gearcore.analysis.uncertainty.Estimate
            Student-t interval at the ensemble's confidence level.

        Raises
        ------
        ValueError
            If the metric or design is unknown, or no replicate succeeded.
        """
        return uncertainty.estimate(self.samples(metric, design), self.confidence)

    def summary(self) -> pandas.DataFrame:
        """One row per design and metric: the statistics with their interval.

        Returns
        -------
        pandas.DataFrame
            ``design``, the parameters, ``metric``, ``mean, std, sem, ci_low, ci_high,
            n, n_eff``, ``failed`` (replicates without a value) and, with a section,
            ``regime`` (``periodic``, ``coexisting`` or ``chaotic``).
        """
        import pandas as pd

        designs = self.designs()
        rows = []
        for d in designs.index:
            regime = None
            if self.section is not None:
                has_runs = designs.loc[d, "runs_ok"] > 0
                regime = self.regime(int(d)).verdict if has_runs else "no runs"
            for metric in self.metrics:
                x = self.samples(metric, int(d))
                rec: dict[str, Any] = {"design": int(d)}
                rec.update({p: designs.loc[d, p] for p in self.parameters})
                rec["metric"] = metric
                if len(x):
                    rec.update(uncertainty.estimate(x, self.confidence).to_dict())
                    rec.pop("confidence", None)
                    rec.pop("method", None)
                rec["failed"] = self.replicates - len(x)
                if regime is not None:
                    rec["regime"] = regime
                rows.append(rec)
        return pd.DataFrame(rows)

    def _pairs(
        self, metric: str, baseline: int, variant: int, paired: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        a = self._rows(metric, baseline)
        b = self._rows(metric, variant)
        if paired:
            both = a.merge(b, on="replicate", suffixes=("_a", "_b"))
            return both[f"{metric}_a"].to_numpy(float), both[f"{metric}_b"].to_numpy(float)
        return a[metric].to_numpy(float), b[metric].to_numpy(float)

    def compare(
        self,
        metric: str,
        baseline: int | Mapping[str, Any],
        variant: int | Mapping[str, Any],
        *,
        kind: str = "reduction",
        paired: bool = True,
    ) -> uncertainty.Estimate:
        """A design against another, with the interval of the difference or ratio.

        Replicate r of both designs had the same perturbation, so ``paired=True`` (the
        default) compares them pair by pair, which removes the variance they share.

        Parameters
        ----------
        metric : str
            A metric column.
        baseline, variant : int or dict
            The two designs (see :meth:`design`).
        kind : {"reduction", "relative_change", "difference", "ratio"}
            ``100 (1 − variant/baseline)`` %, ``100 (variant/baseline − 1)`` %,
            ``variant − baseline`` (the metric's unit) or ``variant/baseline``
            (Fieller's interval).
        paired : bool
            Pair replicates by index (only those where both runs succeeded).

        Returns
        -------
        gearcore.analysis.uncertainty.Estimate
            The comparison with its interval at the ensemble's confidence level.

        Raises
        ------
        ValueError
            If the metric, a design or ``kind`` is unknown, or too few replicates
            succeeded.
        """
        kinds = ("reduction", "relative_change", "difference", "ratio")
        if kind not in kinds:
            raise ValueError(f"kind must be one of {kinds}, got {kind!r}")
        if not isinstance(paired, (bool, np.bool_)):
            raise ValueError(f"paired must be True or False, got {paired!r}")
        a, b = self._pairs(
            self._metric(metric), self.design(baseline), self.design(variant), paired
        )
        c = self.confidence
        if kind == "difference":
            return uncertainty.difference(b, a, paired=paired, confidence=c)
        if kind == "ratio":
            return uncertainty.ratio(b, a, paired=paired, confidence=c)
        if kind == "reduction":
            return uncertainty.reduction(a, b, paired=paired, confidence=c)
        return uncertainty.relative_change(a, b, paired=paired, confidence=c)

    def convergence(self, metric: str, design: int | Mapping[str, Any] = 0) -> pandas.DataFrame:
        """The estimate after the first 2, 3, ... replicates: does the interval settle?

        Parameters
        ----------
        metric : str
            A metric column.
        design : int or dict
            The design.

        Returns
        -------
        pandas.DataFrame
            :func:`gearcore.analysis.uncertainty.running_estimates` of the replicates in order.
        """
        return uncertainty.running_estimates(self.samples(metric, design), self.confidence)

    def replicates_for(
        self,
        metric: str,
        *,
        target_halfwidth: float | None = None,
        relative: float | None = None,
        design: int | Mapping[str, Any] = 0,
    ) -> int:
        """Replicates needed for a target interval half-width, from this ensemble as the
        pilot (:func:`gearcore.analysis.uncertainty.replicates_for`).

        Parameters
        ----------
        metric : str
            A metric column.
        target_halfwidth : float, optional
            Absolute half-width, the metric's unit.
        relative : float, optional
            Half-width as a fraction of the mean (exactly one of the two).
        design : int or dict
            The design.

        Returns
        -------
        int
            The number of replicates.
        """
        return uncertainty.replicates_for(
            self.samples(metric, design),
            target_halfwidth,
            relative=relative,
            confidence=self.confidence,
        )

    def regime(
        self,
        design: int | Mapping[str, Any] = 0,
        *,
        tol: float = 1e-3,
        max_period: int | None = None,
    ) -> chaos.Classification:
        """Periodic, coexisting orbits or chaotic, from the replicates' section points.

        Parameters
        ----------
        design : int or dict
            The design.
        tol : float
            Distance within which section points count as equal, as a fraction of the
            velocity's range (:func:`gearcore.analysis.chaos.classify`).
        max_period : int, optional
            The longest period tried, in forcing periods (default: 8, or half the
            section's cycles if fewer).

        Returns
        -------
        gearcore.analysis.chaos.Classification
            The verdict and what it rests on.

        Raises
        ------
        ValueError
            If the ensemble was run without ``section=``, or no replicate succeeded.
        """
        if self.section is None:
            raise ValueError("regime needs the ensemble run with section=Section(...)")
        d = self.design(design)
        ok = self.table[(self.table["design"] == d) & (self.table["status"] == "ok")]
        st = self._section_table.loc[ok.index]
        if st.empty:
            raise ValueError(f"design {d}: no replicate succeeded")
        sec = self.section
        points = np.empty((len(st), sec.cycles, len(sec.dofs)))
        ranges = np.empty(len(sec.dofs))
        for j in range(len(sec.dofs)):
            cols = [f"{_SECTION}.{j}.{k}" for k in range(sec.cycles)]
            points[:, :, j] = st[cols].to_numpy(float)
            ranges[j] = float(np.max(st[f"{_SECTION}.{j}.range"].to_numpy(float)))
        # A DOF that does not move at all has no range: any positive scale then reads it
        # as periodic, which it is.
        scale = np.where(ranges > 0, ranges, 1.0)
        if max_period is None:
            max_period = max(1, min(8, sec.cycles // 2))
        return chaos.classify(points, scale=scale, tol=tol, max_period=max_period)

    # -- plots ----------------------------------------------------------------------------
    def plot_metric(self, metric: str, parameter: str | None = None, *, ax: Any = None) -> Figure:
        """The metric's mean with its interval against a swept parameter, replicates
        drawn as dots.

        Parameters
        ----------
        metric : str
            A metric column.
        parameter : str, optional
            The x axis (default: the first parameter; designs by index without one).
        ax : matplotlib.axes.Axes, optional
            Axes to draw into.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        from gearcore.plotting import ensemble as plotting_ensemble

        return plotting_ensemble.metric(self, self._metric(metric), parameter, ax=ax)

    def plot_convergence(
        self, metric: str, design: int | Mapping[str, Any] = 0, *, ax: Any = None
    ) -> Figure:
        """The running mean and interval against the number of replicates.

        Parameters
        ----------
        metric : str
            A metric column.
        design : int or dict
            The design.
        ax : matplotlib.axes.Axes, optional
            Axes to draw into.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        from gearcore.plotting import ensemble as plotting_ensemble

        return plotting_ensemble.convergence(
            self.convergence(metric, design), metric, self.confidence, ax=ax
        )


def _same(x: Any, v: Any) -> bool:
    try:
        return bool(x == v) or (
            isinstance(x, float) and isinstance(v, (int, float)) and math.isclose(x, v)
        )
    except (TypeError, ValueError):
        return x is v


def tolerance_check(
    model: Model | Callable[..., Model],
    metric: str,
    *,
    rtols: Sequence[float] = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10),
    replicates: int,
    perturb: Perturbation | Sequence[Perturbation],
    t_end: float,
    dt: float,
    metrics: Any,
    seed: int = 0,
    reference: float | None = None,
    confidence: float = 0.95,
    **kwargs: Any,
) -> pandas.DataFrame:
    """Run one ensemble per solver tolerance and check that the metric's mean stays
    inside the reference tolerance's interval: that a result is physics, not ``rtol``.

    Parameters
    ----------
    model : Model or callable
        One design (as :func:`ensemble`).
    metric : str
        The metric column checked (one of the columns ``metrics`` writes).
    rtols : sequence of float
        The tolerances, at least two.
    replicates : int
        Replicates per tolerance (the same perturbations at every tolerance).
    perturb : perturbation or list of perturbations
        As :func:`ensemble`.
    t_end, dt : float
        As :func:`ensemble`.
    metrics : list or dict
        As :func:`ensemble`.
    seed : int
        The perturbations' seed.
    reference : float, optional
        The reference tolerance (default: the smallest).
    confidence : float
        Confidence level.
    **kwargs
        Further :func:`ensemble` options (``threads``, ``executor``, ``method``, ...;
        not ``rtol``).

    Returns
    -------
    pandas.DataFrame
        :func:`gearcore.analysis.uncertainty.tolerance_consistency`: one row per tolerance with
        its mean, interval, shift from the reference and ``within``.

    Raises
    ------
    ValueError
        Fewer than two tolerances, ``rtol`` among ``kwargs``, or what :func:`ensemble`
        refuses.
    """
    if "rtol" in kwargs:
        raise ValueError("tolerance_check sets rtol itself: give the tolerances as rtols")
    if "parameters" in kwargs:
        raise ValueError("tolerance_check checks one design: no parameters")
    values = [_checks.positive(r, "rtols item") for r in rtols]
    if len(set(values)) < 2:
        raise ValueError(f"rtols must hold at least two tolerances, got {list(rtols)!r}")
    by_rtol = {}
    for r in values:
        e = ensemble(
            model,
            replicates,
            perturb=perturb,
            t_end=t_end,
            dt=dt,
            metrics=metrics,
            seed=seed,
            confidence=confidence,
            rtol=r,
            **kwargs,
        )
        by_rtol[r] = e.samples(metric)
    return uncertainty.tolerance_consistency(by_rtol, reference=reference, confidence=confidence)
