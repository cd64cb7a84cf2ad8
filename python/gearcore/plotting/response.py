"""Plots of nonlinear frequency responses: response curves (up/down sweeps, stable and
unstable branches, impact regimes), bifurcation diagrams, Poincaré maps and phase
portraits. matplotlib is imported only when a plot is asked for (via
:mod:`gearcore.plotting`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from gearcore import plotting

_QUANTITIES = {
    "h1": "first-harmonic amplitude",
    "half_pp": "half peak-to-peak",
    "rms": "RMS about the mean",
    "mean": "mean",
}
_REGIME_MARKERS = {"no_impact": "o", "single_sided": "s", "double_sided": "^"}
_DIRECTION_COLOURS = {"up": "C0", "down": "C3"}


def _quantity(quantity: str) -> str:
    if quantity not in _QUANTITIES:
        raise ValueError(f"quantity must be one of {sorted(_QUANTITIES)}, got {quantity!r}")
    return _QUANTITIES[quantity]


def plot_frequency_response(
    response, quantity: str = "h1", *, branch=None, xlabel: str | None = None, ax=None
):
    """Response of a :class:`gearcore.FrequencyResponse` against its parameter: the up
    sweep blue, the down sweep red, markers by impact regime (circle none, square
    single-sided, triangle double-sided; hollow: not settled), and a
    :class:`gearcore.dynamics.periodic.Branch` in black (solid stable, dashed unstable) if given.
    Returns the Figure.

    Parameters
    ----------
    response : gearcore.FrequencyResponse
        A result of :func:`gearcore.frequency_response`.
    quantity : {"h1", "half_pp", "rms", "mean"}, default "h1"
        The column plotted: first-harmonic amplitude, half peak-to-peak, RMS about the
        mean or mean of the output, in the output's unit (rad or m).
    branch : gearcore.dynamics.periodic.Branch, optional
        A branch of the same parameter and output (:func:`gearcore.dynamics.periodic.continuation`)
        drawn over the sweeps.
    xlabel : str, optional
        Horizontal axis label with its unit; default the parameter's name, with
        ``[rad/s]`` when that ends in ``omega`` (a harmonic's frequency; give
        ``xlabel`` for the unit of any other parameter).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (``ax.figure`` when ``ax`` is given).

    Raises
    ------
    ValueError
        If ``quantity`` is not one of the four.
    """
    label = _quantity(quantity)
    fig, ax = plotting.figure_axes(ax)
    p = response.parameter
    for direction, sub in response.table.groupby("direction", sort=False):
        colour = _DIRECTION_COLOURS[direction]
        ax.plot(sub[p], sub[quantity], "-", lw=0.8, color=colour, label=f"sweep {direction}")
        for regime, marker in _REGIME_MARKERS.items():
            for settled in (True, False):
                pts = sub[(sub["regime"] == regime) & ((sub["status"] == "settled") == settled)]
                if len(pts):
                    ax.plot(
                        pts[p],
                        pts[quantity],
                        marker,
                        ms=3.5,
                        color=colour,
                        mfc=colour if settled else "none",
                        ls="none",
                    )
    for regime, marker in _REGIME_MARKERS.items():
        ax.plot([], [], marker, color="grey", ls="none", label=regime.replace("_", " "))
    if branch is not None:
        _branch_lines(ax, branch, quantity)
    ax.set_xlabel(_xlabel(p, xlabel))
    ax.set_ylabel(f"{response.output} {label} [{response.unit}]")
    ax.legend(loc="best", fontsize="small")
    plotting.finish(ax)
    return fig


def _xlabel(parameter: str, xlabel: str | None) -> str:
    """The given label, or the parameter's name with rad/s for a frequency (other
    parameters' units are the model's SI unit of that argument: give ``xlabel``)."""
    if xlabel:
        return xlabel
    return f"{parameter} [rad/s]" if parameter.endswith("omega") else parameter


def _branch_lines(ax, branch, quantity: str) -> None:
    t = branch.table
    x, y, st = t[branch.parameter].to_numpy(), t[quantity].to_numpy(), t["stable"].to_numpy()
    # Each run of equal stability is one line, joined to the next point so the curve
    # stays connected through the change.
    start = 0
    labelled = {True: False, False: False}
    for i in range(1, len(st) + 1):
        if i == len(st) or st[i] != st[start]:
            stop = min(i + 1, len(st))
            s = bool(st[start])
            ax.plot(
                x[start:stop],
                y[start:stop],
                "-" if s else "--",
                color="k",
                lw=1.0,
                label=None if labelled[s] else ("stable orbits" if s else "unstable orbits"),
            )
            labelled[s] = True
            start = i


def plot_branch(branch, quantity: str = "h1", *, xlabel: str | None = None, ax=None):
    """A :class:`gearcore.dynamics.periodic.Branch`: solid stable, dashed unstable. Returns the
    Figure.

    Parameters
    ----------
    branch : gearcore.dynamics.periodic.Branch
        A result of :func:`gearcore.dynamics.periodic.continuation`.
    quantity : {"h1", "half_pp", "rms", "mean"}, default "h1"
        The column plotted: first-harmonic amplitude, half peak-to-peak, RMS about the
        mean or mean of the output, in the output's unit (rad or m).
    xlabel : str, optional
        Horizontal axis label with its unit; default the parameter's name, with
        ``[rad/s]`` when that ends in ``omega`` (a harmonic's frequency; give
        ``xlabel`` for the unit of any other parameter).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (``ax.figure`` when ``ax`` is given).

    Raises
    ------
    ValueError
        If ``quantity`` is not one of the four.
    """
    label = _quantity(quantity)
    fig, ax = plotting.figure_axes(ax)
    _branch_lines(ax, branch, quantity)
    p = branch.parameter
    ax.set_xlabel(_xlabel(p, xlabel))
    ax.set_ylabel(f"{branch.output} {label} [{branch.unit}]")
    ax.legend(loc="best", fontsize="small")
    plotting.finish(ax)
    return fig


def plot_bifurcation(response, *, direction: str | None = None, xlabel: str | None = None, ax=None):
    """Bifurcation diagram: the output's stroboscopic samples (one per forcing cycle
    over the measured cycles) against the parameter; one point per value for a 1T
    response, p points for pT, a cloud for an aperiodic one. Returns the Figure.

    Parameters
    ----------
    response : gearcore.FrequencyResponse
        A result of :func:`gearcore.frequency_response`; its output's unit (rad or m)
        labels the vertical axis.
    direction : {None, "up", "down"}, default None
        The sweep drawn; None draws both (up blue, down red).
    xlabel : str, optional
        Horizontal axis label with its unit; default the parameter's name, with
        ``[rad/s]`` when that ends in ``omega`` (a harmonic's frequency; give
        ``xlabel`` for the unit of any other parameter).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (``ax.figure`` when ``ax`` is given).

    Raises
    ------
    ValueError
        If ``direction`` is not None, ``"up"`` or ``"down"``.
    """
    if direction not in (None, "up", "down"):
        raise ValueError(f"direction must be None, 'up' or 'down', got {direction!r}")
    fig, ax = plotting.figure_axes(ax)
    p = response.parameter
    t = response.table
    for d in ("up", "down"):
        if direction not in (None, d):
            continue
        xs, ys = [], []
        for i in np.flatnonzero(t["direction"].to_numpy() == d):
            s = response.strobes[i]
            xs.append(np.full(len(s), t[p].iloc[i]))
            ys.append(s)
        if xs:
            ax.plot(
                np.concatenate(xs),
                np.concatenate(ys),
                ".",
                ms=2.0,
                color=_DIRECTION_COLOURS[d],
                label=f"sweep {d}",
            )
    ax.set_xlabel(_xlabel(p, xlabel))
    ax.set_ylabel(f"{response.output} at t = kT [{response.unit}]")
    ax.legend(loc="best", fontsize="small")
    plotting.finish(ax)
    return fig


def _check_solution(solution: Any, dof: str) -> None:
    from gearcore.results.solution import Solution

    if not isinstance(solution, Solution):
        raise ValueError(f"solution must be a gearcore.Solution, got {type(solution).__name__}")
    if dof not in solution.dofs:
        raise ValueError(f"unknown DOF {dof!r} (known: {solution.dofs})")


def plot_poincare(solution, dof: str, period: float, *, ax=None):
    """Poincaré map: (position, velocity) of ``dof`` at every forcing period ``period``
    (s) of ``solution``'s output (which must fall on its grid). Returns the Figure.

    Parameters
    ----------
    solution : gearcore.Solution
        A run on a uniform output grid; every ``k``-th sample from the first is drawn,
        ``k = period / dt``.
    dof : str
        The DOF drawn: position in rad or m, velocity in rad/s or m/s.
    period : float
        Forcing period T, s: a whole number (at least 1) of output steps ``dt``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (``ax.figure`` when ``ax`` is given).

    Raises
    ------
    ValueError
        If ``solution`` is not a :class:`gearcore.Solution`, ``dof`` is not one of its
        DOFs, or ``period`` is not positive and finite or not a whole number of output
        steps (within a relative 1e-6).
    """
    _check_solution(solution, dof)
    from gearcore import _checks

    T = _checks.positive(period, "period")
    t = solution.t
    dt = t[1] - t[0]
    per = T / dt
    if abs(per - round(per)) > 1e-6 * per or round(per) < 1:
        raise ValueError(f"period {T!r} s must be a whole number of output steps ({dt!r} s)")
    k = int(round(per))
    x, v = solution.position(dof)[::k], solution.velocity(dof)[::k]
    fig, ax = plotting.figure_axes(ax, figsize=(5.5, 4.5))
    ax.plot(x, v, ".", ms=3.0)
    units = _units(solution, dof)
    ax.set_xlabel(f"{dof} position at t = kT [{units[0]}]")
    ax.set_ylabel(f"{dof} velocity at t = kT [{units[1]}]")
    plotting.finish(ax)
    return fig


def plot_phase_portrait(solution, dof: str, *, period: float | None = None, ax=None):
    """Phase portrait (velocity against position) of ``dof``, with the stroboscopic
    points every ``period`` s marked if given. Returns the Figure.

    Parameters
    ----------
    solution : gearcore.Solution
        The run drawn (all its samples).
    dof : str
        The DOF drawn: position in rad or m, velocity in rad/s or m/s.
    period : float, optional
        Forcing period T, s; when given, the samples every T are marked in red, as in
        :func:`plot_poincare` (a whole number of output steps).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None makes a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (``ax.figure`` when ``ax`` is given).

    Raises
    ------
    ValueError
        If ``solution`` is not a :class:`gearcore.Solution`, ``dof`` is not one of its
        DOFs, or ``period`` fails :func:`plot_poincare`'s checks.
    """
    _check_solution(solution, dof)
    fig, ax = plotting.figure_axes(ax, figsize=(5.5, 4.5))
    x, v = solution.position(dof), solution.velocity(dof)
    ax.plot(x, v, lw=0.7)
    if period is not None:
        plot_poincare(solution, dof, period, ax=ax)
        ax.lines[-1].set_color("C3")
    units = _units(solution, dof)
    ax.set_xlabel(f"{dof} position [{units[0]}]")
    ax.set_ylabel(f"{dof} velocity [{units[1]}]")
    plotting.finish(ax)
    return fig


def _units(solution, dof: str) -> tuple[str, str]:
    rot = solution._kinds[dof] == "rotational"
    return ("rad", "rad/s") if rot else ("m", "m/s")
