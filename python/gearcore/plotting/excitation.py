"""Figures of engine excitation: the crank torque over a cycle with its harmonics, and
the convergence of a speed-fluctuation fit."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import units
from gearcore.plotting import finish

if TYPE_CHECKING:  # pragma: no cover
    from gearcore.excitation.crank import SliderCrank
    from gearcore.excitation.engine import EngineTorque
    from gearcore.excitation.fit import SpeedFit
    from gearcore.excitation.pressure import PressureTrace

__all__ = ["plot_engine_torque", "plot_pressure", "plot_speed_fit"]


def plot_engine_torque(torque: EngineTorque, *, max_order: float = 12.0, ax: Any = None):
    """Gas, inertia and total torque over the 720° cycle, and the total's amplitudes per
    half order (bars), side by side.

    Parameters
    ----------
    torque : gearcore.excitation.EngineTorque
        The engine torque.
    max_order : float, default 12
        Highest order in the bar chart, cycles per revolution.
    ax : sequence of two matplotlib.axes.Axes, optional
        Axes for the trace and the bars (default: a new figure with both).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the two axes.

    Raises
    ------
    ValueError
        If ``max_order`` is not positive.
    """
    import matplotlib.pyplot as plt

    from gearcore import _checks

    max_order = _checks.positive(max_order, "max_order")
    if ax is None:
        fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.0), layout="constrained")
    else:
        left, right = ax
        fig = left.figure
    deg = torque.theta / units.deg
    left.plot(deg, torque.gas, lw=0.9, label="gas")
    left.plot(deg, torque.inertia, lw=0.9, label="reciprocating inertia")
    left.plot(deg, torque.total, color="black", lw=1.2, label="total")
    left.axhline(torque.mean, color="red", lw=0.8, ls="--", label=f"mean {torque.mean:.4g} N m")
    left.set_xlabel("crank angle from cylinder 1 firing TDC [deg]")
    left.set_ylabel("crank torque [N m]")
    left.set_xlim(0.0, 720.0)
    left.legend(loc="best", fontsize="small")
    finish(left)
    h = torque.harmonics()
    keep = h.orders <= max_order + 1e-12
    for part, colour in (("gas", "C0"), ("inertia", "C1")):
        ph = torque.harmonics(part)
        right.plot(ph.orders[keep], ph.amplitudes[keep], "_", ms=10, color=colour, label=part)
    right.bar(h.orders[keep], h.amplitudes[keep], width=0.35, color="black", label="total")
    right.set_xlabel("order [cycles / crank revolution]")
    right.set_ylabel("amplitude [N m]")
    right.set_xticks(np.arange(0.0, max_order + 0.5, 1.0 if max_order <= 12 else 2.0))
    right.legend(loc="best", fontsize="small")
    finish(right)
    return fig


def plot_speed_fit(fit: SpeedFit, *, ax: Any = None):
    """Δn_pp per order over the fit's iterations, with the targets dashed.

    Parameters
    ----------
    fit : gearcore.excitation.SpeedFit
        The fit.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure: Δn_pp (rpm) over iteration (1-based).
    """
    from gearcore.plotting import figure_axes

    fig, ax = figure_axes(ax)
    runs = np.arange(1, fit.iterations + 1)
    for j, q in enumerate(fit.orders):
        line = ax.plot(runs, fit.history[:, 1, j] / units.rpm, "o-", ms=3, label=f"order {q:g}")[0]
        ax.axhline(fit.target[j] / units.rpm, color=line.get_color(), ls="--", lw=0.8)
    ax.set_xlabel("simulation run")
    ax.set_ylabel("speed fluctuation Δn_pp [rpm]")
    ax.set_xticks(runs)
    ax.legend(loc="best", fontsize="small")
    finish(ax)
    return fig


def plot_pressure(trace: PressureTrace, crank: SliderCrank | None = None, *, ax: Any = None):
    """Cylinder pressure over crank angle, and over volume on log axes when ``crank`` is
    given.

    Parameters
    ----------
    trace : gearcore.excitation.PressureTrace
        The pressure.
    crank : gearcore.excitation.SliderCrank, optional
        The cylinder (with a compression ratio) for the log p - log V diagram.
    ax : matplotlib.axes.Axes or sequence of two, optional
        Axes to draw on (two with ``crank``); default: a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure: pressure (bar) over crank angle (deg) [and over volume (cm³)].
    """
    import matplotlib.pyplot as plt

    if ax is None:
        if crank is None:
            fig, left = plt.subplots(figsize=(7.0, 4.0), layout="constrained")
            right = None
        else:
            fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.0), layout="constrained")
    elif crank is None:
        left, right = ax, None
        fig = left.figure
    else:
        left, right = ax
        fig = left.figure
    left.plot(trace.theta / units.deg, trace.pressure / units.bar, lw=1.0)
    left.set_xlabel("crank angle from firing TDC [deg]")
    left.set_ylabel("cylinder pressure [bar]")
    left.set_title(
        trace.source if len(trace.source) <= 60 else trace.source[:57] + "...", fontsize="small"
    )
    finish(left)
    if right is not None and crank is not None:
        theta = np.append(trace.theta, trace.theta[0] + 4.0 * np.pi)
        p = np.append(trace.pressure, trace.pressure[0])
        from matplotlib.ticker import NullFormatter

        right.loglog(crank.volume(theta) * 1e6, p / units.bar, lw=1.0)
        right.xaxis.set_minor_formatter(NullFormatter())  # minor labels overlap
        right.set_xlabel("cylinder volume [cm³]")
        right.set_ylabel("cylinder pressure [bar]")
        finish(right)
    return fig
