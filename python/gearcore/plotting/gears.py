"""Figures of gear data: a rack's pitch and centre-distance errors along its length."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from gearcore.plotting import figure_axes

__all__ = ["plot_rack_errors"]


def plot_rack_errors(errors: Any, teeth: Sequence[int] | None = None, *, ax=None):
    """Tooth position error P_j and centre-distance deviation Δa (µm) along the rack (m).

    Parameters
    ----------
    errors : gearcore.gears.RackErrors
        The rack's errors.
    teeth : (int, int) or None
        First and last rack tooth shown; None: five teeth beyond the deviated teeth and
        the centre-distance knots.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None: a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure of ``ax``.
    """
    fig, ax = figure_axes(ax, figsize=(6.4, 4.8))
    lo, hi = (
        teeth
        if teeth is not None
        else ((errors.deviated_teeth or (0, 0))[0] - 5, (errors.deviated_teeth or (0, 0))[1] + 5)
    )
    knots = errors.centre_knots()
    if knots and teeth is None:
        lo = min(lo, int(knots[0] / errors.pitch) - 5)
        hi = max(hi, int(knots[-1] / errors.pitch) + 5)
    j = np.arange(lo, hi + 1)
    ax.step(
        j * errors.pitch,
        errors.tooth_position(j) * 1e6,
        where="mid",
        label="tooth position error P_j",
    )
    xi = np.linspace(lo * errors.pitch, hi * errors.pitch, 2000)
    ax.plot(xi, errors.centre_distance(xi) * 1e6, label="centre-distance deviation Δa")
    ax.set_xlabel("position along the rack ξ [m]")
    ax.set_ylabel("error [µm]")
    ax.legend()
    return fig
