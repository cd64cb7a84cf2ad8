"""Shared figure helpers. matplotlib is imported only when a plot is asked for."""

from __future__ import annotations


def figure_axes(ax=None, *, figsize=(8.0, 4.0)):
    """(figure, axes): a new figure, or the figure owning ``ax``."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, layout="constrained")
        return fig, ax
    return ax.figure, ax


def finish(ax) -> None:
    ax.grid(True, lw=0.4, alpha=0.6)
