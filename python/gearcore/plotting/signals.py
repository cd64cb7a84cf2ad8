"""Figures of signals, simulated or measured: time traces, amplitude and order spectra,
spectrograms, phase planes, a force with its contact mode.

:class:`gearcore.Solution` and :class:`gearcore.Recording` select and scale their signals
and hand the arrays here, so both draw with the same code and neither imports
matplotlib. Every function returns the Figure (``ax.figure`` when ``ax`` is given).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from gearcore.plotting import figure_axes, finish


def plot_traces(
    t: np.ndarray, series: Mapping[str, np.ndarray], *, ylabel: str, ax=None, lw: float = 1.0
):
    """Signals against time, one line each, labelled by name.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, s.
    series : mapping of str to numpy.ndarray
        Name -> samples at ``t``.
    ylabel : str
        Vertical axis label with its unit.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    lw : float, default 1.0
        Line width.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.
    """
    fig, ax = figure_axes(ax)
    for name, values in series.items():
        ax.plot(t, values, label=name, lw=lw)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.legend(loc="best", fontsize="small")
    finish(ax)
    return fig


def plot_spectra(
    spectra: Mapping[str, tuple[np.ndarray, np.ndarray]],
    *,
    xlabel: str,
    ylabel: str,
    xmax: float,
    log: bool = True,
    marks: Sequence[float] = (),
    mark_scale: float = 1.0,
    ax=None,
):
    """Spectra (frequency or order against amplitude), one line each, with orders marked.

    Parameters
    ----------
    spectra : mapping of str to (numpy.ndarray, numpy.ndarray)
        Name -> (abscissa, amplitude).
    xlabel, ylabel : str
        Axis labels with their units.
    xmax : float
        Right end of the horizontal axis.
    log : bool, default True
        Logarithmic amplitude axis.
    marks : sequence of float, default ()
        Orders to mark with a dotted line and an ``n×`` label.
    mark_scale : float, default 1.0
        Abscissa of order 1 (the reference speed in Hz for a frequency axis).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.
    """
    fig, ax = figure_axes(ax)
    for name, (x, a) in spectra.items():
        (ax.semilogy if log else ax.plot)(x, a, lw=0.8, label=name)
    mark_orders(ax, marks, mark_scale)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_xlim(0, xmax)
    ax.legend(loc="best", fontsize="small")
    finish(ax)
    return fig


def mark_orders(ax, orders: Sequence[float], scale: float) -> None:
    """Dotted vertical lines labelled ``n×`` at ``orders`` times ``scale``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes to mark.
    orders : sequence of float
        The orders.
    scale : float
        Abscissa of order 1.
    """
    for k in orders:
        x = k * scale
        ax.axvline(x, color="grey", lw=0.6, ls=":")
        ax.annotate(
            f"{k:g}×",
            (x, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, -10),
            textcoords="offset points",
            fontsize="small",
        )


def plot_spectrogram(
    x: np.ndarray,
    fs: float,
    t0: float,
    *,
    segment_samples: int,
    unit: str,
    fmax: float | None = None,
    ax=None,
):
    """Spectrogram of ``x``: amplitude in dB over time and frequency, Hann segments of
    ``segment_samples`` half overlapping, the mean removed, 80 dB below the maximum.

    Parameters
    ----------
    x : numpy.ndarray
        Uniformly sampled signal.
    fs : float
        Sampling rate, Hz.
    t0 : float
        Time of the first sample, s.
    segment_samples : int
        Samples per segment.
    unit : str
        The signal's unit (the colour bar reads dB re 1 of it).
    fmax : float, optional
        Top of the frequency axis, Hz (default: the Nyquist frequency).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes and the colour bar.
    """
    from scipy.signal import spectrogram

    f, tt, sxx = spectrogram(
        x - np.mean(x),
        fs=fs,
        window="hann",
        nperseg=segment_samples,
        noverlap=segment_samples // 2,
        scaling="spectrum",
        mode="magnitude",
    )
    fig, ax = figure_axes(ax)
    level = 20 * np.log10(np.maximum(2 * sxx, 1e-300))
    top = float(level.max())
    mesh = ax.pcolormesh(tt + t0, f, level, shading="auto", vmin=top - 80, vmax=top)
    fig.colorbar(mesh, ax=ax, label=f"amplitude [dB re 1 {unit}]")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("frequency [Hz]")
    if fmax:
        ax.set_ylim(0, fmax)
    return fig


def plot_phase_plane(x: np.ndarray, v: np.ndarray, *, xlabel: str, ylabel: str, ax=None):
    """Velocity against position.

    Parameters
    ----------
    x, v : numpy.ndarray
        Positions and velocities at the same samples.
    xlabel, ylabel : str
        Axis labels with their units.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new 5.5 x 4.5 in figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.
    """
    fig, ax = figure_axes(ax, figsize=(5.5, 4.5))
    ax.plot(x, v, lw=0.6)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    finish(ax)
    return fig


def plot_force_and_mode(
    t: np.ndarray,
    force: np.ndarray,
    mode: np.ndarray,
    *,
    force_label: str,
    mode_label: str,
    ax=None,
):
    """A force over time with a mode (contact flank, clutch stage) as steps on a second
    axis.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, s.
    force, mode : numpy.ndarray
        The force and the mode at ``t``.
    force_label, mode_label : str
        The two vertical axes' labels (the force's with its unit).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.
    """
    fig, ax = figure_axes(ax)
    ax.plot(t, force, lw=0.8, color="C0")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(force_label, color="C0")
    mode_ax = ax.twinx()
    mode_ax.step(t, mode, where="post", lw=0.8, color="C1")
    mode_ax.set_ylabel(mode_label, color="C1")
    finish(ax)
    return fig


def plot_synchronous_average(average, *, label: str, ylabel: str, ax=None):
    """A time-synchronous average over one revolution, against the shaft angle in deg.

    Parameters
    ----------
    average : gearcore.analysis.tsa.SynchronousAverage
        The average (its ``angle``, rad, ``signal`` and ``revolutions``).
    label : str
        The signal's name (the legend adds the revolutions averaged).
    ylabel : str
        Vertical axis label with its unit.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.
    """
    fig, ax = figure_axes(ax)
    ax.plot(
        np.degrees(average.angle),
        average.signal,
        lw=0.8,
        label=f"{label}, {average.revolutions} revolutions",
    )
    ax.set_xlabel("shaft angle [deg]")
    ax.set_ylabel(ylabel)
    ax.legend(loc="best", fontsize="small")
    finish(ax)
    return fig
