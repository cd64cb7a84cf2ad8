"""Plots of calibrations (:class:`gearcore.simulation.calibration.Calibration`): the fit
against its targets, and the objective over the evaluated points with the confidence
region. matplotlib is imported only when a plot is asked for (via
:mod:`gearcore.plotting`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from gearcore import plotting


def fit(cal: Any, condition: str | None = None, *, ax: Any = None) -> Any:
    """Targets (with ``sigma`` where known) and the model's mean with its replicate
    interval at the estimate.

    Parameters
    ----------
    cal : gearcore.simulation.calibration.Calibration
        The calibration.
    condition : str, optional
        The condition on the horizontal axis (default: the first).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ValueError
        If ``condition`` is not a condition of the calibration.
    """
    if condition is None:
        condition = cal.condition_names[0]
    elif condition not in cal.condition_names:
        raise ValueError(f"condition {condition!r} is not one of {cal.condition_names}")
    fig, ax = plotting.figure_axes(ax)
    f = cal.fit.sort_values(condition)
    x = f[condition].to_numpy()
    numeric = np.issubdtype(x.dtype, np.number)
    xs = x if numeric else np.arange(len(x))
    if cal.sigma_known:
        ax.errorbar(xs, f["target"], yerr=f["sigma"], fmt="s", color="k", label="target ± σ")
    else:
        ax.plot(xs, f["target"], "s", color="k", label="target")
    mean = f["mean"].to_numpy(float)
    err = np.vstack([mean - f["ci_low"].to_numpy(float), f["ci_high"].to_numpy(float) - mean])
    ax.errorbar(xs, mean, yerr=np.nan_to_num(err), fmt="o-", capsize=3, label="calibrated model")
    if not numeric:
        ax.set_xticks(xs, [str(v) for v in x])
    ax.set_xlabel(condition)
    ax.set_ylabel(cal.metric)
    est = ", ".join(f"{k} = {v:.4g}" for k, v in cal.values.items())
    ax.set_title(f"Calibrated: {est}", fontsize="medium")
    ax.legend()
    plotting.finish(ax)
    return fig


def region(cal: Any, x: str | None = None, y: str | None = None, *, ax: Any = None) -> Any:
    """The objective over the evaluated points, the points inside the confidence region
    ringed, the estimate starred.

    Parameters
    ----------
    cal : gearcore.simulation.calibration.Calibration
        The calibration.
    x, y : str, optional
        The unknowns on the axes (default: the first two; with one unknown, the
        objective against it).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ValueError
        If ``x`` or ``y`` is not an unknown of the calibration.
    """
    names = list(cal.unknowns["unknown"])
    x = names[0] if x is None else x
    if y is None and len(names) > 1:
        y = names[1] if x != names[1] else names[0]
    for v in (x, y):
        if v is not None and v not in names:
            raise ValueError(f"{v!r} is not one of the unknowns {names}")
    fig, ax = plotting.figure_axes(ax, figsize=(6.5, 5.0))
    ev = cal.evaluations[np.isfinite(cal.evaluations["objective"])]
    inside = ev[ev["in_region"]]
    best = cal.evaluations[cal.evaluations["point"] == cal.best_point]
    scale = {u: s for u, s in zip(cal.unknowns["unknown"], cal.unknowns["scale"])}
    if y is None:
        ax.plot(ev[x], ev["objective"], "o", color="0.5", label="evaluated")
        ax.plot(
            inside[x],
            inside["objective"],
            "o",
            mfc="none",
            mec="C3",
            ms=10,
            label=f"{100 * cal.confidence:g} % region",
        )
        ax.plot(best[x], best["objective"], "*", color="C1", ms=14, label="estimate")
        ax.set_ylabel("objective (sum of squared residuals)")
        ax.set_yscale("log")
    else:
        sc = ax.scatter(ev[x], ev[y], c=np.log10(ev["objective"] + 1e-300), cmap="viridis")
        fig.colorbar(sc, ax=ax, label="log10 objective")
        ax.plot(
            inside[x],
            inside[y],
            "o",
            mfc="none",
            mec="C3",
            ms=12,
            label=f"{100 * cal.confidence:g} % region",
        )
        ax.plot(best[x], best[y], "*", color="C1", ms=16, label="estimate")
        ax.set_ylabel(y)
        if scale[y] == "log":
            ax.set_yscale("log")
    if scale[x] == "log":
        ax.set_xscale("log")
    ax.set_xlabel(x)
    ax.legend(fontsize="small")
    plotting.finish(ax)
    return fig
