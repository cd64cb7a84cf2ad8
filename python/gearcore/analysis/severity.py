"""Vibration severity: RMS vibration velocity per axis and combined (Han et al. 2025,
doi:10.59400/sv3284, Eqs. 9–10, §3.3.3; ISO 20816-1 convention).

Vibration velocity of a DOF: its simulated velocity with the nominal motion removed
(the least-squares straight line of the velocity over the window: the constant travel
speed, or the constant-acceleration ramp of a free fall), band-limited by a zero-phase
4th-order Butterworth band-pass (``scipy.signal``, second-order sections, applied forward
and backward) to the ISO 20816-1 broadband range, 10–1000 Hz by default (2–1000 Hz is
ISO's range for machines below 600 rpm). ``V_rms = √(1/T ∫ V² dt)`` (Eq. 10) by the
trapezoidal rule on the output grid (the filtered velocity is smooth, so the grid only
needs to resolve the upper band edge: dt ≤ 1/(20 f_high) is checked). Per axis one
measuring point, so Eq. 9 reads ``V_s = √(V_x² + V_y² + V_z²)``, in mm/s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

ISO_BAND = (10.0, 1000.0)
"""Hz: the ISO 20816-1 broadband range for machines above 600 rpm."""


def vibration_velocity(
    sol: Any, dof: str, band: Sequence[float] = ISO_BAND, window: Sequence[float] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(t, v): the band-limited vibration velocity of ``dof`` (m/s) over ``window``
    (s; None: the whole run), the nominal motion removed (module docstring).

    Parameters
    ----------
    sol : Solution
        A simulation result (:func:`gearcore.simulate`) on a uniform output grid.
    dof : str
        The DOF whose velocity is measured (m/s for a translational DOF; a rotational
        one gives rad/s throughout).
    band : (float, float), default ``ISO_BAND`` (10, 1000)
        ``(f_low, f_high)`` of the band-pass, Hz, ``0 < f_low < f_high``; the output
        step must satisfy ``dt <= 1/(20 f_high)``.
    window : (float, float), optional
        ``(t_from, t_to)``, s, as in :meth:`gearcore.Solution.window`; None for the
        whole run. The trend is fitted and the filter applied over this window only.

    Returns
    -------
    t : numpy.ndarray, shape (n,)
        Output times of the window, s.
    v : numpy.ndarray, shape (n,)
        Vibration velocity at those times, m/s: the velocity minus its least-squares
        straight line, band-passed (zero phase).

    Raises
    ------
    ValueError
        If ``band`` is not ``(f_low, f_high)`` with ``0 < f_low < f_high`` (finite), its
        upper edge needs a finer output step than ``sol``'s, ``window`` holds fewer than
        16 samples or is invalid (:meth:`gearcore.Solution.window`), or ``dof`` is not a
        DOF of the model.
    """
    from scipy import signal

    lo, hi = _band(band)
    sl = sol.window(window) if window is not None else slice(None)
    t = np.asarray(sol.t[sl], dtype=float)
    v = np.asarray(sol.velocity(dof)[sl], dtype=float)
    if t.size < 16:
        raise ValueError(f"window must hold at least 16 samples, got {t.size}")
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    if hi > fs / 20:
        raise ValueError(
            f"band: the upper edge {hi!r} Hz needs dt <= 1/(20 f_high) = "
            f"{1 / (20 * hi):.3g} s, got dt = {dt:.3g} s"
        )
    trend = np.polyval(np.polyfit(t - t[0], v, 1), t - t[0])
    sos = signal.butter(4, [lo, hi], btype="bandpass", fs=fs, output="sos")
    return t, signal.sosfiltfilt(sos, v - trend)


def velocity_rms(
    sol: Any, dof: str, band: Sequence[float] = ISO_BAND, window: Sequence[float] | None = None
) -> float:
    """``V_rms`` (Eq. 10) of ``dof``'s vibration velocity, mm/s.

    Parameters
    ----------
    sol : Solution
        A simulation result (:func:`gearcore.simulate`) on a uniform output grid.
    dof : str
        The DOF measured (a translational DOF: m/s, reported in mm/s).
    band : (float, float), default ``ISO_BAND`` (10, 1000)
        ``(f_low, f_high)`` of the band-pass, Hz (:func:`vibration_velocity`).
    window : (float, float), optional
        ``(t_from, t_to)``, s, the averaging time T of Eq. 10; None for the whole run.

    Returns
    -------
    float
        ``√(1/T ∫ V² dt)`` of the vibration velocity over the window, mm/s (the
        trapezoidal rule on the output grid).

    Raises
    ------
    ValueError
        If ``dof`` is not a translational DOF; as :func:`vibration_velocity`: a bad
        ``band``, a too coarse output step for it, a ``window`` of fewer than 16
        samples, an unknown ``dof``.
    """
    if sol.model.dof_kind(dof) != "translational":
        raise ValueError(f"dof: {dof!r} must be a translational DOF (vibration velocity in mm/s)")
    t, v = vibration_velocity(sol, dof, band, window)
    v2 = v * v  # the trapezoidal rule (np.trapezoid is numpy >= 2 only)
    mean_sq = float(np.sum(0.5 * (v2[1:] + v2[:-1]) * np.diff(t))) / (t[-1] - t[0])
    return 1e3 * math.sqrt(mean_sq)


def vibration_severity(
    sol: Any,
    dofs: Sequence[str],
    band: Sequence[float] = ISO_BAND,
    window: Sequence[float] | None = None,
) -> dict[str, float]:
    """Per-axis ``V_rms`` of ``dofs`` (mm/s, keyed by DOF name) and the combined
    ``"V_s" = √(Σ V_rms²)`` (Eq. 9 with one measuring point per axis).

    Parameters
    ----------
    sol : Solution
        A simulation result (:func:`gearcore.simulate`) on a uniform output grid.
    dofs : str or sequence of str
        The translational DOFs measured, one per axis (e.g. ``("housing_x",
        "housing_y")``); a single name is one axis.
    band : (float, float), default ``ISO_BAND`` (10, 1000)
        ``(f_low, f_high)`` of the band-pass, Hz (:func:`vibration_velocity`).
    window : (float, float), optional
        ``(t_from, t_to)``, s; None for the whole run.

    Returns
    -------
    dict of str to float
        ``{dof: V_rms}`` for each of ``dofs`` in order, then ``"V_s"``, all in mm/s.

    Raises
    ------
    ValueError
        If ``dofs`` is empty or names a DOF that is not translational (or not in the
        model), and as :func:`vibration_velocity` for ``band`` and ``window``.
    """
    names = [dofs] if isinstance(dofs, str) else list(dofs)
    if not names:
        raise ValueError("dofs must name at least one translational DOF")
    for d in names:
        if sol.model.dof_kind(d) != "translational":
            raise ValueError(f"dofs: {d!r} must be a translational DOF (a housing axis)")
    out = {d: velocity_rms(sol, d, band, window) for d in names}
    out["V_s"] = math.sqrt(sum(x * x for x in out.values()))
    return out


def _band(band: Sequence[float]) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in band)
    except (TypeError, ValueError):
        raise ValueError(f"band must be (f_low, f_high) in Hz, got {band!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"band must satisfy 0 < f_low < f_high (Hz), got {band!r}")
    return lo, hi


__all__ = ["ISO_BAND", "velocity_rms", "vibration_severity", "vibration_velocity"]
