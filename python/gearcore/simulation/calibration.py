"""Calibration: the unknown parameters of a model identified from measured or published
targets, by least squares over sweeps, with the confidence region of the fit.

:func:`calibrate` evaluates the model at a grid over the unknowns' bounds (every point
and condition one variant of one :func:`gearcore.ensemble`, in C++ threads), refines the
best point with :func:`scipy.optimize.least_squares` (each Jacobian one more ensemble of
the finite-difference points), and reports the estimate, its linearized covariance, and
the likelihood-ratio region among all the points it evaluated.

The objective is the sum of squared residuals ``r_i = (y_i(θ) - target_i) / σ_i`` over
the conditions ``i`` (for example Table I's ten clutch stiffnesses), ``y_i(θ)`` the mean
over the replicates of the metric. Replicates share their perturbations across points
(common random numbers, as :func:`gearcore.ensemble` draws them per replicate index), so
the difference between two points is not drowned in the replicates' spread. The region:

* ``sigma`` given (the targets' standard uncertainty, added in quadrature to the
  replicate mean's standard error): ``χ²(θ) - χ²_min <= χ²_p(confidence)``;
* ``sigma=None`` (unknown, common to all targets, estimated from the residuals):
  ``S(θ) <= S_min (1 + p / (n - p) F_{p, n-p}(confidence))`` (Beale 1960; Draper and
  Smith, *Applied Regression Analysis*, 3rd ed., Sec. 24.5).

Both regions are exact for a model linear in θ with normal errors and approximate
otherwise; the region among the evaluated points is limited by the grid's resolution,
and is reported as open where it touches a bound.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import _checks
from gearcore.model import Model
from gearcore.simulation.ensembles import ensemble
from gearcore.simulation.sweeps import sweep

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["Calibration", "calibrate"]

#: Finite-difference step of the refinement's Jacobian, in the unit-scaled unknowns
#: (each unknown mapped onto [0, 1] between its bounds): large against the replicate
#: noise of a chaotic objective, small against the bounds.
DIFF_STEP = 0.05


@dataclasses.dataclass(frozen=True)
class _Unknown:
    name: str
    low: float
    high: float
    log: bool

    def value(self, u: float) -> float:
        """The unknown at unit coordinate ``u`` in [0, 1]."""
        if self.log:
            return float(math.exp(math.log(self.low) + u * math.log(self.high / self.low)))
        return float(self.low + u * (self.high - self.low))

    def unit(self, value: float) -> float:
        if self.log:
            return math.log(value / self.low) / math.log(self.high / self.low)
        return (value - self.low) / (self.high - self.low)

    def span(self) -> float:
        """d(value)/du per unit value (log) or absolute (linear)."""
        return math.log(self.high / self.low) if self.log else self.high - self.low


@dataclasses.dataclass(frozen=True)
class Calibration:
    """The result of :func:`calibrate`.

    Attributes
    ----------
    values : dict
        The estimate: unknown name -> value.
    best_point : int
        The ``point`` of the estimate in :attr:`evaluations`: the lowest objective
        before the final Jacobian (whose finite-difference points may land lower; they
        are kept, inside the region, but the covariance is the estimate's).
    unknowns : pandas.DataFrame
        One row per unknown: ``unknown``, ``value``, ``low``/``high`` (the bounds),
        ``scale`` (``"log"`` or ``"linear"``), ``standard_error`` (linearized),
        ``ci_low``/``ci_high`` (the linearized interval at ``confidence``;
        multiplicative for a log-scaled unknown), ``region_low``/``region_high`` (the
        range of the unknown over the evaluated points inside the confidence region)
        and ``region_open`` (that range touches a bound: the region may extend beyond).
    evaluations : pandas.DataFrame
        One row per evaluated point: ``point``, the unknowns, ``source`` (``"grid"`` or
        ``"refine"``), ``objective`` (the sum of squared residuals), ``failed``
        (conditions without a value) and ``in_region``.
    predictions : pandas.DataFrame
        One row per point and condition: ``point``, the unknowns, the conditions,
        ``target``, ``sigma``, ``mean``, ``sem``, ``ci_low``, ``ci_high``, ``n`` and
        ``residual`` (weighted).
    covariance : numpy.ndarray
        Linearized covariance of the unit-scaled unknowns at the estimate, ``p × p``
        (``inf`` on the diagonal of an unknown the targets do not determine).
    objective : float
        The sum of squared residuals at the estimate.
    threshold : float
        The objective's rise that bounds the confidence region.
    confidence : float
        The confidence level of the intervals and the region.
    sigma_known : bool
        Whether ``sigma`` was given (χ² region) or estimated (F region).
    degrees_of_freedom : int
        Targets minus unknowns.
    metric : str
        The metric fitted.
    condition_names : list of str
        The condition columns.
    """

    values: dict[str, float]
    best_point: int
    unknowns: pandas.DataFrame
    evaluations: pandas.DataFrame
    predictions: pandas.DataFrame
    covariance: np.ndarray
    objective: float
    threshold: float
    confidence: float
    sigma_known: bool
    degrees_of_freedom: int
    metric: str
    condition_names: list[str]

    @property
    def region(self) -> pandas.DataFrame:
        """The evaluated points inside the confidence region."""
        return self.evaluations[self.evaluations["in_region"]]

    @property
    def fit(self) -> pandas.DataFrame:
        """The predictions at the estimate, one row per condition."""
        return self.predictions[self.predictions["point"] == self.best_point]

    @property
    def rms_residual(self) -> float:
        """sqrt(objective / targets): the typical weighted misfit at the estimate."""
        return math.sqrt(self.objective / len(self.fit))

    def to_markdown(self, digits: int = 4) -> str:
        """The unknowns' table as Markdown: estimate, interval and region range.

        Parameters
        ----------
        digits : int
            Significant digits of the values.

        Returns
        -------
        str
            A Markdown table, one row per unknown.
        """

        def g(x: float) -> str:
            return "open" if not math.isfinite(x) else f"{x:.{digits}g}"

        pct = f"{100 * self.confidence:g} %"
        lines = [
            f"| unknown | estimate | linearized {pct} interval | {pct} region "
            "(evaluated points) | bounds |",
            "|---|---|---|---|---|",
        ]
        for _, u in self.unknowns.iterrows():
            region = f"{g(u['region_low'])} … {g(u['region_high'])}"
            if u["region_open"]:
                region += " (reaches a bound)"
            lines.append(
                f"| {u['unknown']} | {g(u['value'])} | {g(u['ci_low'])} … {g(u['ci_high'])}"
                f" | {region} | {g(u['low'])} … {g(u['high'])} ({u['scale']}) |"
            )
        return "\n".join(lines) + "\n"

    def plot_fit(self, condition: str | None = None, **kwargs: Any):
        """Targets and the model's mean with its interval at the estimate, per condition.

        Parameters
        ----------
        condition : str, optional
            The condition on the x axis (default: the first).
        **kwargs
            Passed to :func:`gearcore.plotting.calibration.fit`.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        from gearcore.plotting import calibration

        return calibration.fit(self, condition, **kwargs)

    def plot_region(self, x: str | None = None, y: str | None = None, **kwargs: Any):
        """The objective over the evaluated points, the confidence region and the estimate.

        Parameters
        ----------
        x, y : str, optional
            The unknowns on the axes (default: the first two; one unknown: the
            objective against it).
        **kwargs
            Passed to :func:`gearcore.plotting.calibration.region`.

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        from gearcore.plotting import calibration

        return calibration.region(self, x, y, **kwargs)


def _unknowns(unknowns: Any, log: Any) -> list[_Unknown]:
    if not isinstance(unknowns, Mapping) or not unknowns:
        raise ValueError(
            f"unknowns must be a non-empty dict {{name: (low, high)}}, got {unknowns!r}"
        )
    logs = {str(n) for n in (log or ())}
    out = []
    for name, bounds in unknowns.items():
        name = _checks.name(name, "unknowns")
        low, high = _checks.pair(bounds, f"unknowns[{name!r}]", "(low, high)")
        low = _checks.real(low, f"unknowns[{name!r}] low")
        high = _checks.real(high, f"unknowns[{name!r}] high")
        if not high > low:
            raise ValueError(f"unknowns[{name!r}]: high must exceed low, got ({low}, {high})")
        if name in logs and not low > 0:
            raise ValueError(f"unknowns[{name!r}]: a log-scaled unknown needs low > 0, got {low}")
        out.append(_Unknown(name, low, high, name in logs))
    extra = logs - {u.name for u in out}
    if extra:
        raise ValueError(f"log names {sorted(extra)} are not unknowns")
    return out


def _conditions(conditions: Any, names: list[str]) -> pandas.DataFrame:
    import pandas as pd

    if isinstance(conditions, pd.DataFrame):
        table = conditions.reset_index(drop=True)
    elif isinstance(conditions, Mapping):
        try:
            table = pd.DataFrame({str(k): list(v) for k, v in conditions.items()})
        except (TypeError, ValueError) as e:
            raise ValueError(
                f"conditions must be a dict of equal-length lists or a DataFrame: {e}"
            ) from None
    else:
        raise ValueError(
            f"conditions must be a dict {{name: values}} or a DataFrame, got "
            f"{type(conditions).__name__}"
        )
    if table.empty or not len(table.columns):
        raise ValueError("conditions must hold at least one condition")
    clash = set(table.columns) & set(names)
    if clash:
        raise ValueError(f"conditions and unknowns share names {sorted(clash)}")
    return table


def _per_target(value: Any, n: int, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float) if value is not None else np.ones(n)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be {n} finite numbers (one per condition), got {value!r}")
    return arr


class _Evaluator:
    """Runs points (lists of unknown values) at every condition; keeps every result."""

    def __init__(
        self,
        model: Model | Callable[..., Model],
        unknowns: list[_Unknown],
        conditions: pandas.DataFrame,
        targets: np.ndarray,
        sigma: np.ndarray,
        sigma_known: bool,
        run_kwargs: dict[str, Any],
    ) -> None:
        self.model = model
        self.unknowns = unknowns
        self.conditions = conditions
        self.targets = targets
        self.sigma = sigma
        self.sigma_known = sigma_known
        self.kw = run_kwargs
        self.points: list[dict[str, Any]] = []
        self.frames: list[pandas.DataFrame] = []

    def run(self, values: list[list[float]], source: str) -> list[np.ndarray]:
        """Residual vectors of the points (failed conditions: NaN)."""
        import pandas as pd

        names = [u.name for u in self.unknowns]
        rows = [
            {**dict(zip(names, v)), **c} for v in values for c in self.conditions.to_dict("records")
        ]
        designs = pd.DataFrame(rows)
        metric, replicates = self.kw["metric"], self.kw["replicates"]
        common = {
            "t_end": self.kw["t_end"],
            "dt": self.kw["dt"],
            "metrics": self.kw["metrics"],
            "threads": self.kw["threads"],
            "progress": self.kw["progress"],
            **self.kw["simulate"],
        }
        n_c = len(self.conditions)
        if replicates >= 2:
            ens = ensemble(
                self.model,
                replicates,
                perturb=self.kw["perturb"],
                parameters=designs,
                grid=False,
                seed=self.kw["seed"],
                confidence=self.kw["confidence"],
                **common,
            )
            if metric not in ens.metrics:
                raise ValueError(f"metric {metric!r} is not among the metrics {ens.metrics}")
            s = ens.summary()
            s = s[s["metric"] == metric].set_index("design")
            stats = pd.DataFrame(index=range(len(designs)))
            for col in ("mean", "sem", "ci_low", "ci_high", "n"):
                stats[col] = s[col].reindex(stats.index).to_numpy(float) if col in s else math.nan
        else:
            table = sweep(self.model, designs, grid=False, **common)
            if metric not in table.columns:
                raise ValueError(
                    f"metric {metric!r} is not among the columns {list(table.columns)}"
                )
            ok = table["status"] == "ok" if "status" in table else True
            mean = table[metric].where(ok).to_numpy(float)
            stats = pd.DataFrame(
                {
                    "mean": mean,
                    "sem": 0.0,
                    "ci_low": mean,
                    "ci_high": mean,
                    "n": np.isfinite(mean).astype(float),
                }
            )
        stats["n"] = stats["n"].fillna(0.0)
        out = []
        for i, v in enumerate(values):
            block = stats.iloc[i * n_c : (i + 1) * n_c].reset_index(drop=True)
            sem = block["sem"].fillna(0.0).to_numpy()
            scale = np.sqrt(self.sigma**2 + sem**2) if self.sigma_known else self.sigma
            r = (block["mean"].to_numpy() - self.targets) / scale
            point = len(self.points)
            self.points.append(
                {
                    "point": point,
                    **dict(zip(names, v)),
                    "source": source,
                    "objective": float(np.sum(r**2)) if np.all(np.isfinite(r)) else math.inf,
                    "failed": int(np.sum(~np.isfinite(r))),
                }
            )
            frame = self.conditions.copy()
            for n, x in zip(reversed(names), reversed(v)):
                frame.insert(0, n, x)
            frame.insert(0, "point", point)
            frame["target"] = self.targets
            frame["sigma"] = self.sigma if self.sigma_known else math.nan
            for col in ("mean", "sem", "ci_low", "ci_high", "n"):
                frame[col] = block[col].to_numpy()
            frame["residual"] = r
            self.frames.append(frame)
            out.append(r)
        return out


def calibrate(
    model: Model | Callable[..., Model],
    unknowns: Mapping[str, Sequence[float]],
    conditions: Mapping[str, Sequence[Any]] | pandas.DataFrame,
    targets: Sequence[float],
    *,
    metric: str,
    metrics: Any,
    t_end: float,
    dt: float,
    sigma: float | Sequence[float] | None = None,
    log: Sequence[str] = (),
    grid: int = 5,
    refine: bool = True,
    max_evaluations: int = 12,
    replicates: int = 1,
    perturb: Any = None,
    seed: int = 0,
    confidence: float = 0.95,
    threads: int | None = None,
    progress: bool = True,
    **simulate_kwargs: Any,
) -> Calibration:
    """Identify the unknowns of a model from targets by least squares over sweeps.

    Parameters
    ----------
    model : Model or callable
        A factory ``f(**unknowns, **conditions) -> Model`` (e.g. a preset), or a base
        :class:`gearcore.Model` whose values the unknown and condition names address as
        :func:`gearcore.sweep`'s parameter names do.
    unknowns : dict
        ``{name: (low, high)}``: the parameters to identify, within their bounds.
    conditions : dict or DataFrame
        The settings of the targets, one per target: ``{name: values}`` (equal lengths)
        or a DataFrame, one row per target.
    targets : sequence of float
        The measured or published values of ``metric``, one per condition.
    metric : str
        The metric fitted: a name of the ensemble's metrics (e.g. ``"rattle.l_beta"``
        for ``metrics={"rattle": gc.sweep.rattle(...)}``), or, with ``replicates=1``,
        a column of :func:`gearcore.sweep`'s table.
    metrics : list or dict
        As :func:`gearcore.sweep`.
    t_end, dt : float
        End time and output interval of every run, s.
    sigma : float or sequence of float, optional
        The targets' standard uncertainty (one value or one per target), in the metric's
        unit; None: unknown and common, estimated from the residuals.
    log : sequence of str
        Unknowns searched and refined on a log scale (their ``low`` must be positive).
    grid : int
        Points per unknown of the initial grid (at least 2; ``grid**p`` points).
    refine : bool
        Refine the best grid point by :func:`scipy.optimize.least_squares`.
    max_evaluations : int
        The refinement's budget of objective evaluations (each one ensemble).
    replicates : int
        Runs per point and condition (default 1: one deterministic run, for a model
        that settles; a chaotic one, a rattling driveline, needs at least 2, and its
        metric is then the replicates' mean).
    perturb : perturbation or list of perturbations, optional
        How replicates differ (:mod:`gearcore.simulation.perturb`); required with
        ``replicates >= 2``.
    seed : int
        Seed of the perturbations: the same for every point (common random numbers).
    confidence : float
        Level of the intervals and the region, in (0, 1).
    threads : int, optional
        C++ threads of the sweeps; default: CPUs.
    progress : bool
        Progress bars on a terminal's stderr.
    **simulate_kwargs
        Simulate options (``rtol``, ``method``, ...), the same for every run.

    Returns
    -------
    Calibration
        The estimate, its interval and region, and every evaluated point.

    Raises
    ------
    ValueError
        If the unknowns, conditions, targets or ``sigma`` are malformed, ``metric`` is
        not computed, there are no more targets than unknowns with ``sigma=None``, or
        every grid point fails.
    """
    import pandas as pd
    from scipy import optimize, stats

    us = _unknowns(unknowns, log)
    names = [u.name for u in us]
    conds = _conditions(conditions, names)
    n, p = len(conds), len(us)
    y = _per_target(targets, n, "targets")
    sigma_known = sigma is not None
    sig = _per_target(sigma, n, "sigma")
    if sigma_known and not np.all(sig > 0):
        raise ValueError(f"sigma must be positive, got {sigma!r}")
    dof = n - p
    if not sigma_known and dof < 1:
        raise ValueError(
            f"{n} targets cannot determine {p} unknowns with an unknown sigma: give more "
            "targets than unknowns, or sigma"
        )
    if not isinstance(grid, int) or isinstance(grid, bool) or grid < 2:
        raise ValueError(f"grid must be an integer >= 2, got {grid!r}")
    if not isinstance(max_evaluations, int) or max_evaluations < 1:
        raise ValueError(f"max_evaluations must be a positive integer, got {max_evaluations!r}")
    if not isinstance(replicates, int) or isinstance(replicates, bool) or replicates < 1:
        raise ValueError(f"replicates must be a positive integer, got {replicates!r}")
    if replicates >= 2 and perturb is None:
        raise ValueError("replicates >= 2 need perturb= (how the replicates differ)")
    if not isinstance(metric, str):
        raise ValueError(f"metric must be a metric name, got {metric!r}")
    ev = _Evaluator(
        model,
        us,
        conds,
        y,
        sig,
        sigma_known,
        {
            "metric": metric,
            "metrics": metrics,
            "replicates": replicates,
            "perturb": perturb,
            "seed": seed,
            "confidence": confidence,
            "t_end": t_end,
            "dt": dt,
            "threads": threads,
            "progress": progress,
            "simulate": simulate_kwargs,
        },
    )

    axis = np.linspace(0.0, 1.0, grid)
    units_grid = [
        list(c) for c in np.array(np.meshgrid(*[axis] * p, indexing="ij")).reshape(p, -1).T
    ]
    residuals = ev.run([[u.value(c) for u, c in zip(us, cell)] for cell in units_grid], "grid")
    objectives = [float(np.sum(r**2)) if np.all(np.isfinite(r)) else math.inf for r in residuals]
    best = int(np.argmin(objectives))
    if not math.isfinite(objectives[best]):
        raise ValueError("every grid point failed at some condition: widen or move the bounds")
    u_best = np.array(units_grid[best])

    def values_at(u: np.ndarray) -> list[float]:
        return [x.value(float(np.clip(c, 0.0, 1.0))) for x, c in zip(us, u)]

    def key(u: np.ndarray) -> tuple[float, ...]:
        # Unit coordinates round-trip through the values with last-bit differences.
        return tuple(np.round(np.asarray(u, float), 12))

    def jacobian_at(u: np.ndarray, r0: np.ndarray) -> np.ndarray:
        """One ensemble for the p finite-difference points (steps inward at a bound)."""
        steps = np.where(u + DIFF_STEP <= 1.0, DIFF_STEP, -DIFF_STEP)
        shifted = [u + np.eye(p)[j] * steps[j] for j in range(p)]
        rs = ev.run([values_at(s) for s in shifted], "refine")
        cache.update({key(s): r for s, r in zip(shifted, rs)})
        penalty = 10.0 * (np.max(np.abs(r0)) + 1.0)
        cols = [(np.where(np.isfinite(r), r, penalty) - r0) / steps[j] for j, r in enumerate(rs)]
        return np.column_stack(cols)

    cache = {key(np.asarray(c)): r for c, r in zip(units_grid, residuals)}

    def fun(u: np.ndarray) -> np.ndarray:
        k = key(u)
        if k not in cache:
            cache[k] = ev.run([values_at(u)], "refine")[0]
        r = cache[k]
        penalty = 10.0 * (np.nanmax(np.abs(r)) if np.any(np.isfinite(r)) else 1.0) + 10.0
        return np.where(np.isfinite(r), r, penalty)

    jac: np.ndarray | None = None
    u_refined: np.ndarray | None = None
    if refine:
        res = optimize.least_squares(
            fun,
            u_best,
            jac=lambda u: jacobian_at(u, fun(u)),
            bounds=(0.0, 1.0),
            max_nfev=max_evaluations,
            x_scale=1.0,
        )
        jac, u_refined = np.asarray(res.jac), np.asarray(res.x)
    evaluations = pd.DataFrame(ev.points)
    predictions = pd.concat(ev.frames, ignore_index=True)
    i_best = int(evaluations["objective"].idxmin())
    s_min = float(evaluations.loc[i_best, "objective"])
    u_hat = np.array([u.unit(float(evaluations.loc[i_best, u.name])) for u in us])
    if jac is None or u_refined is None or not np.allclose(u_hat, u_refined):
        jac = jacobian_at(u_hat, fun(u_hat))
        evaluations = pd.DataFrame(ev.points)
        predictions = pd.concat(ev.frames, ignore_index=True)

    if sigma_known:
        threshold = float(stats.chi2.ppf(confidence, p))
        scale2 = 1.0
        quantile = float(stats.norm.ppf(0.5 + confidence / 2))
    else:
        threshold = float(s_min * p / dof * stats.f.ppf(confidence, p, dof))
        scale2 = s_min / dof
        quantile = float(stats.t.ppf(0.5 + confidence / 2, dof))
    jtj = jac.T @ jac
    w, v = np.linalg.eigh(jtj)
    tiny = w <= max(w.max(), 0.0) * 1e-10
    cov = scale2 * (v[:, ~tiny] / w[~tiny]) @ v[:, ~tiny].T
    undetermined = np.any(np.abs(v[:, tiny]) > 1e-6, axis=1) if tiny.any() else np.zeros(p, bool)
    for free in np.flatnonzero(undetermined):
        cov[free, :] = cov[:, free] = math.inf
    evaluations["in_region"] = evaluations["objective"] - s_min <= threshold
    region = evaluations[evaluations["in_region"]]
    rows = []
    for j, u in enumerate(us):
        value = float(evaluations.loc[i_best, u.name])
        se_u = math.sqrt(cov[j, j]) if math.isfinite(cov[j, j]) else math.inf
        if u.log:
            se = value * se_u * u.span()
            lo, hi = (
                value * math.exp(-quantile * se_u * u.span()),
                value * math.exp(quantile * se_u * u.span()),
            )
        else:
            se = se_u * u.span()
            lo, hi = value - quantile * se, value + quantile * se
        r_lo, r_hi = float(region[u.name].min()), float(region[u.name].max())
        rows.append(
            {
                "unknown": u.name,
                "value": value,
                "low": u.low,
                "high": u.high,
                "scale": "log" if u.log else "linear",
                "standard_error": se,
                "ci_low": lo,
                "ci_high": hi,
                "region_low": r_lo,
                "region_high": r_hi,
                "region_open": bool(
                    math.isclose(r_lo, u.low, rel_tol=1e-9)
                    or math.isclose(r_hi, u.high, rel_tol=1e-9)
                ),
            }
        )
    return Calibration(
        values={u.name: float(evaluations.loc[i_best, u.name]) for u in us},
        best_point=int(evaluations.loc[i_best, "point"]),
        unknowns=pd.DataFrame(rows),
        evaluations=evaluations,
        predictions=predictions,
        covariance=cov,
        objective=s_min,
        threshold=threshold,
        confidence=float(confidence),
        sigma_known=sigma_known,
        degrees_of_freedom=dof,
        metric=metric,
        condition_names=list(conds.columns),
    )
