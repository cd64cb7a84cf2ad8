"""Figures comparing recordings, e.g. simulated against measured: grouped bars of a
comparison table and several recordings' spectra on one axes."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gearcore.plotting import figure_axes, finish
from gearcore.results.recording import Recording

__all__ = ["plot_comparison", "plot_spectra"]


def plot_comparison(table, *, relative: bool = True, ax=None):
    """Grouped bars of a :func:`~gearcore.results.recording.comparison_table` (or any
    table of numeric columns), one group per quantity. ``relative=True`` divides every
    value by the first column's (the simulation) so quantities of different units and
    sizes share one axis (simulated = 1); ``False`` plots the raw values. Returns the
    Figure.

    Parameters
    ----------
    table : pandas.DataFrame
        Rows are quantities; every column but ``difference`` and ``ratio`` is drawn
        (e.g. ``simulated`` and ``measured``).
    relative : bool, default True
        Divide each row by the absolute value of its first column (dimensionless).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.

    Raises
    ------
    ValueError
        If the table has no value columns.
    """
    columns = [c for c in table.columns if c not in ("difference", "ratio")]
    if not columns:
        raise ValueError("plot_comparison: the table has no value columns")
    values = table[columns].to_numpy(dtype=float)
    if relative:
        with np.errstate(divide="ignore", invalid="ignore"):
            values = values / np.abs(values[:, :1])
    fig, ax = figure_axes(ax)
    x = np.arange(len(table))
    width = 0.8 / len(columns)
    for j, c in enumerate(columns):
        ax.bar(x + (j - 0.5 * (len(columns) - 1)) * width, values[:, j], width, label=str(c))
    ax.set_xticks(x, [str(i) for i in table.index], rotation=30, ha="right")
    ax.set_xlabel("quantity")
    ax.set_ylabel(f"value / |{columns[0]}| [-]" if relative else "value [unit of the quantity]")
    ax.legend(loc="best", fontsize="small")
    finish(ax)
    return fig


def plot_spectra(
    entries: Sequence[tuple[Recording, str, str]],
    *,
    orders: bool = False,
    window: Sequence[float] | None = None,
    log: bool = True,
    xmax: float | None = None,
    ax=None,
):
    """Spectra of several recordings on one figure, e.g. simulated and measured.

    Parameters
    ----------
    entries : sequence of (Recording, channel, label)
        E.g. ``[(Recording.from_solution(sol, "gear", angle="crank"), "gear", "simulated"),
        (measured, "acc", "measured")]``.
    orders : bool, default False
        Order spectra (needs each recording's shaft reference) instead of frequency spectra.
    window, log
        As :meth:`gearcore.Recording.plot_spectrum`.
    xmax : float, optional
        Upper end of the abscissa, Hz or orders.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes (frequency in Hz or order in cycles per revolution;
        amplitude in the channels' units).

    Raises
    ------
    ValueError
        If ``entries`` is empty, an entry is not (Recording, channel, label), or a
        spectrum cannot be computed (an unknown channel, no shaft reference for
        ``orders``, an invalid ``window``).
    """
    if not entries:
        raise ValueError("plot_spectra: give at least one (recording, channel, label)")
    fig, ax = figure_axes(ax)
    units, top = set(), 0.0
    for entry in entries:
        try:
            rec, channel, label = entry
        except (TypeError, ValueError):
            raise ValueError(
                f"plot_spectra: each entry must be (recording, channel, label), got {entry!r:.80}"
            ) from None
        if not isinstance(rec, Recording):
            raise ValueError(
                f"plot_spectra: {label!r} is not a Recording "
                "(use Recording.from_solution for a simulation)"
            )
        f, a = (
            rec.order_spectrum(channel, window=window)
            if orders
            else rec.spectrum(channel, window=window)
        )
        (ax.semilogy if log else ax.plot)(f, a, lw=0.8, label=label)
        units.add(rec.units[channel] or "-")
        top = max(top, float(f[-1]))
    ax.set_xlabel("order [cycles per revolution]" if orders else "frequency [Hz]")
    ax.set_ylabel(f"amplitude [{', '.join(sorted(units))}]")
    ax.set_xlim(0, xmax if xmax else top)
    ax.legend(loc="best", fontsize="small")
    finish(ax)
    return fig
