"""Plots of ensembles (:class:`gearcore.simulation.ensembles.Ensemble`): a metric's mean with its
confidence interval against a swept parameter over the replicates' spread, and the
running interval against the number of replicates. matplotlib is imported only when a
plot is asked for (via :mod:`gearcore.plotting`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from gearcore import plotting


def metric(ens: Any, name: str, parameter: str | None = None, *, ax: Any = None) -> Any:
    """A metric's mean and interval per design (error bars), each replicate a dot.

    Parameters
    ----------
    ens : gearcore.simulation.ensembles.Ensemble
        The ensemble.
    name : str
        The metric column.
    parameter : str, optional
        The horizontal axis: a parameter of the ensemble (default the first one); the
        design index without parameters.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Raises
    ------
    ValueError
        If ``parameter`` is not a parameter of the ensemble.
    """
    if parameter is None:
        parameter = ens.parameters[0] if ens.parameters else None
    elif parameter not in ens.parameters:
        raise ValueError(f"parameter {parameter!r} is not one of {ens.parameters}")
    fig, ax = plotting.figure_axes(ax)
    designs = ens.designs()
    xs, means, lows, highs = [], [], [], []
    numeric = parameter is not None and all(
        isinstance(v, (int, float, np.integer, np.floating)) for v in designs[parameter]
    )
    for k, d in enumerate(designs.index):
        x = designs.loc[d, parameter] if numeric else k
        samples = ens.samples(name, int(d))
        if not len(samples):
            continue
        ax.plot(np.full(len(samples), x), samples, ".", color="0.6", ms=3, zorder=1)
        e = ens.estimate(name, int(d)) if len(samples) > 1 else None
        xs.append(x)
        means.append(float(np.mean(samples)))
        lows.append(e.ci_low if e is not None else means[-1])
        highs.append(e.ci_high if e is not None else means[-1])
    m, lo, hi = np.array(means), np.array(lows), np.array(highs)
    ax.errorbar(
        xs,
        m,
        yerr=[m - lo, hi - m],
        fmt="o-",
        color="C0",
        capsize=3,
        lw=1,
        zorder=2,
        label=f"mean, {100 * ens.confidence:g} % CI ({ens.replicates} replicates)",
    )
    ax.plot([], [], ".", color="0.6", label="replicates")
    if numeric:
        ax.set_xlabel(str(parameter))
    else:
        ax.set_xticks(range(len(designs)))
        labels = (
            [str(v) for v in designs[parameter]] if parameter is not None else list(designs.index)
        )
        ax.set_xticklabels(labels)
        ax.set_xlabel(str(parameter) if parameter is not None else "design")
    ax.set_ylabel(name)
    ax.legend(fontsize=8)
    plotting.finish(ax)
    return fig


def convergence(table: Any, name: str, confidence: float, *, ax: Any = None) -> Any:
    """The running mean and interval against the number of replicates.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`gearcore.analysis.uncertainty.running_estimates` output.
    name : str
        The metric's name (the axis label).
    confidence : float
        The interval's confidence level (the legend).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.
    """
    fig, ax = plotting.figure_axes(ax)
    n = table["n"].to_numpy()
    ax.fill_between(
        n,
        table["ci_low"].to_numpy(float),
        table["ci_high"].to_numpy(float),
        color="C0",
        alpha=0.25,
        label=f"{100 * confidence:g} % CI",
    )
    ax.plot(n, table["mean"].to_numpy(float), "-", color="C0", label="running mean")
    ax.set_xlabel("replicates")
    ax.set_ylabel(name)
    ax.legend(fontsize=8)
    plotting.finish(ax)
    return fig
