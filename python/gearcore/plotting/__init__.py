"""Every figure gearcore draws; matplotlib is imported only when a plot is asked for.

Shared helpers and sweep plots here; :mod:`~gearcore.plotting.signals` (time traces,
spectra, spectrograms: what ``Solution.plot_*`` and ``Recording.plot_*`` draw with),
:mod:`~gearcore.plotting.comparison` (simulated against measured),
:mod:`~gearcore.plotting.ensemble`, :mod:`~gearcore.plotting.response` (frequency
responses, bifurcations, Poincaré maps) and :mod:`~gearcore.plotting.gears` (rack errors).
The classes' ``plot_*`` methods select their data and call these.
"""

from __future__ import annotations


def figure_axes(ax=None, *, figsize=(8.0, 4.0)):
    """(figure, axes): a new figure, or the figure owning ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure with one axes.
    figsize : (float, float), default (8.0, 4.0)
        Size of a new figure, inches (unused when ``ax`` is given).

    Returns
    -------
    fig : matplotlib.figure.Figure
        The new figure, or ``ax.figure``.
    ax : matplotlib.axes.Axes
        The new axes, or ``ax``.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, layout="constrained")
        return fig, ax
    return ax.figure, ax


def finish(ax) -> None:
    """Apply the house style's finishing touches (a light grid) to ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes already drawn on.
    """
    ax.grid(True, lw=0.4, alpha=0.6)


def plot_sweep(
    table,
    x: str,
    y: str,
    *,
    by: str | None = None,
    logx: bool = False,
    threshold: float | None = None,
    xlabel: str | None = None,
    ylabel: str | None = None,
    ax=None,
):
    """Curves of column ``y`` against ``x`` of a sweep table (pandas DataFrame), one per
    value of ``by``; an optional horizontal ``threshold`` line (e.g. L_beta = 0 dB).
    Label units through ``xlabel``/``ylabel``. Returns the Figure.

    Parameters
    ----------
    table : pandas.DataFrame
        A sweep table (one row per variant), e.g. from :func:`gearcore.sweep`.
    x, y : str
        Columns on the horizontal and vertical axes (their units are the table's).
    by : str, optional
        Column whose values split the rows into curves, one per value.
    logx : bool, default False
        Logarithmic horizontal axis.
    threshold : float, optional
        Height of a horizontal red line, in the unit of ``y``.
    xlabel, ylabel : str, optional
        Axis labels with units, e.g. ``"clutch stiffness [N m/deg]"`` (default: the
        column names).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.

    Raises
    ------
    ValueError
        If ``x``, ``y`` or ``by`` is not a column of ``table``.
    """
    for col in (x, y) + ((by,) if by else ()):
        if col not in table.columns:
            raise ValueError(f"plot_sweep: no column {col!r} (columns: {list(table.columns)})")
    fig, ax = figure_axes(ax)
    groups = table.groupby(by, sort=False) if by else [(None, table)]
    for key, sub in groups:
        sub = sub.sort_values(x)
        (ax.semilogx if logx else ax.plot)(
            sub[x], sub[y], "o-", ms=3, lw=1.0, label=None if key is None else f"{by} = {key}"
        )
    if threshold is not None:
        ax.axhline(threshold, color="red", lw=1.0)
    ax.set_xlabel(xlabel or x)
    ax.set_ylabel(ylabel or y)
    if by:
        ax.legend(loc="best", fontsize="small")
    finish(ax)
    return fig


def plot_map(
    table,
    x: str,
    y: str,
    z: str,
    *,
    logx: bool = False,
    logy: bool = False,
    label: str | None = None,
    contour: float | None = None,
    ax=None,
):
    """A 2-D map of column ``z`` over a grid sweep of ``x`` × ``y`` (e.g. L_beta over
    clutch stiffness × friction), with an optional contour line at ``contour`` (0 dB).
    Returns the Figure.

    Parameters
    ----------
    table : pandas.DataFrame
        A grid sweep table; rows sharing an (``x``, ``y``) cell are averaged.
    x, y, z : str
        Columns of the horizontal axis, the vertical axis and the colour; the axis
        labels are the column names, so name columns with their units.
    logx, logy : bool, default False
        Logarithmic horizontal / vertical axis.
    label : str, optional
        Colour bar label with unit, e.g. ``"L_beta [dB]"`` (default: ``z``).
    contour : float, optional
        Level of a white contour line, in the unit of ``z`` (drawn on grids of at least
        2 × 2).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes and the colour bar.

    Raises
    ------
    ValueError
        If ``x``, ``y`` or ``z`` is not a column of ``table``.
    """
    for col in (x, y, z):
        if col not in table.columns:
            raise ValueError(f"plot_map: no column {col!r} (columns: {list(table.columns)})")
    grid = table.pivot_table(index=y, columns=x, values=z, aggfunc="mean")
    fig, ax = figure_axes(ax, figsize=(7.0, 5.0))
    mesh = ax.pcolormesh(
        grid.columns.to_numpy(), grid.index.to_numpy(), grid.to_numpy(), shading="nearest"
    )
    fig.colorbar(mesh, ax=ax, label=label or z)
    if contour is not None and grid.shape[0] > 1 and grid.shape[1] > 1:
        ax.contour(
            grid.columns.to_numpy(),
            grid.index.to_numpy(),
            grid.to_numpy(),
            levels=[contour],
            colors="white",
            linewidths=1.2,
        )
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    return fig
