"""Gear condition indicators from a time-synchronous average: FM0, FM4, M6A, M8A, NA4, NA4*,
NB4, energy ratio, sideband level factor and sideband index.

Every indicator is computed from one averaged shaft revolution (a TSA, see
:mod:`gearcore.analysis.tsa`) or from its regular, residual or difference signal; the statistics
come from the C++ kernels of :mod:`gearcore.analysis.signal` (population moments, Pearson
kurtosis: a Gaussian reads 3). Amplitudes of orders are single-sided peak amplitudes of
the TSA's DFT (:func:`gearcore.analysis.spectrum.order_spectrum`): bin k is shaft order k, a gear
of z teeth meshes at order z.

The moment-based indicators are ratios of moments, so they do not depend on the unit or
the gain of the signal. Healthy-gear values: FM4, NA4, NA4*, NB4 ~ 3 (Gaussian), M6A ~ 15,
M8A ~ 105; a localized tooth fault (an impact once per revolution) raises them.

Sources (each function cites its own):

* R. M. Stewart, "Some useful data analysis techniques for gearbox diagnostics", Report
  MHM/R/10/77, Machine Health Monitoring Group, ISVR, University of Southampton, 1977
  (FM0, FM4).
* H. R. Martin, "Statistical moment analysis as a means of surface damage detection",
  Proc. 7th International Modal Analysis Conference, 1016-1021, 1989 (M6A, M8A).
* J. J. Zakrajsek, D. P. Townsend, H. J. Decker, "An analysis of gear fault detection
  methods as applied to pitting fatigue failure data", NASA Technical Memorandum,
  1993 (NA4).
* H. J. Decker, R. F. Handschuh, J. J. Zakrajsek, "An enhancement to the NA4 gear
  vibration diagnostic parameter", NASA Technical Memorandum, 1994 (NA4*).
* J. J. Zakrajsek, R. F. Handschuh, H. J. Decker, "Application of fault detection
  techniques to spiral bevel gear fatigue data", NASA Technical Memorandum, 1994 (NB4).
* N. S. Swansson, "Application of vibration signal analysis techniques to signal
  monitoring", Conference on Friction and Wear in Engineering, Barton, Australia, 1980
  (energy ratio).
* M. Lebold, K. McClintic, R. Campbell, C. Byington, K. Maynard, "Review of vibration
  analysis methods for gearbox diagnostics and prognostics", Proc. 54th MFPT, 623-634,
  2000 (all of the above; sideband level factor, sideband index).
* MathWorks, Predictive Maintenance Toolbox, ``gearConditionMetrics``.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from gearcore.analysis import signal as gs
from gearcore.analysis import spectrum, tsa
from gearcore.analysis.tsa import DEFAULT_SHAFT_HARMONICS, SynchronousAverage

__all__ = [
    "condition_indicators",
    "energy_ratio",
    "fm0",
    "fm4",
    "m6a",
    "m8a",
    "mesh_envelope",
    "na4",
    "na4_star",
    "nb4",
    "sideband_index",
    "sideband_level_factor",
]


# -- helpers ----------------------------------------------------------------------------


def _signal_1d(x: Any, name: str) -> np.ndarray:
    arr = tsa._tsa_array(x, name)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one signal (one-dimensional), got shape {arr.shape}")
    return arr


def _order_amplitudes(x: np.ndarray) -> np.ndarray:
    """Peak amplitude of every shaft order 0..N//2 of a TSA (last axis)."""
    return spectrum.order_spectrum(x, x.shape[-1], "boxcar")[1]


def _variances(history: Any, name: str) -> np.ndarray:
    """Variances of earlier records: given as variances (1-D) or as signals (2-D, a list)."""
    if history is None:
        return np.empty(0)
    if isinstance(history, (list, tuple)) and any(np.ndim(h) >= 1 for h in history):
        out = []
        for j, h in enumerate(history):
            arr = tsa._real_array(h, f"{name}[{j}]")
            if arr.ndim != 1:
                raise ValueError(
                    f"{name}[{j}] must be a one-dimensional signal, got shape {arr.shape}"
                )
            out.append(gs.var(arr))
        return np.asarray(out, dtype=np.float64)
    arr = tsa._real_array(history, name) if np.size(history) else np.empty(0)
    if arr.ndim == 1:
        if np.any(arr < 0.0):
            raise ValueError(f"{name} as variances must be non-negative, got {arr.min()!r}")
        return arr
    if arr.ndim == 2:
        return np.asarray(gs.var(arr, axis=-1), dtype=np.float64).reshape(-1)
    raise ValueError(
        f"{name} must be variances (1-D) or signals (2-D: records x samples), got shape {arr.shape}"
    )


def _normalized_fourth(x: np.ndarray, variances: np.ndarray, with_own: bool) -> float:
    """Fourth central moment of x over the squared mean of ``variances`` (and of x's own
    variance, with ``with_own``).

    Formed in units of x's variance, ``kurtosis / mean(v / var(x))^2``: m4 = kurtosis
    std^4 and the squared variances overflow (or underflow) far inside the range where
    the ratio is representable (a spread of 1e80 gives m4 ~ 1e320).
    """
    m = gs.moments(x)
    s = m.std
    if not s > 0.0:  # constant: the kurtosis is already NaN (with its warning)
        return float(m.kurtosis)
    relative = np.asarray(variances, dtype=np.float64) / s / s
    mean_relative = (np.sum(relative) + (1.0 if with_own else 0.0)) / (relative.size + with_own)
    return float(m.kurtosis / mean_relative**2)


def _mesh_order(teeth: Any, n: int) -> int:
    z = tsa._int(teeth, "teeth", 1)
    if z + 1 > n // 2:
        raise ValueError(
            f"teeth={z}: the mesh order and its upper sideband must be within the "
            f"Nyquist order {n // 2} of a TSA with {n} samples per revolution"
        )
    return z


# -- indicators on the TSA --------------------------------------------------------------


def fm0(x: Any, teeth: int, *, mesh_harmonics: int | None = None):
    """FM0: peak-to-peak of the TSA over the sum of its mesh-harmonic amplitudes.

    ``FM0 = (max x - min x) / sum_{k=1..H} P_k``, P_k the peak amplitude of mesh harmonic
    ``k z`` (Stewart 1977; Lebold et al. 2000). A pure mesh tone ``A sin(z theta)`` gives
    2. It rises with a major fault (a broken tooth: the peak-to-peak grows while the mesh
    harmonics do not), but is insensitive to minor damage.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        TSA, one revolution along the last axis (unit U).
    teeth : int
        Teeth z of the gear on the synchronized shaft.
    mesh_harmonics : int, optional
        H; default all mesh harmonics up to the Nyquist order N // 2.

    Returns
    -------
    float or ndarray
        Dimensionless, one per TSA.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples or non-finite values, or ``teeth`` or
        ``mesh_harmonics`` is not a positive integer or puts a mesh order above N // 2.
    """
    arr = tsa._tsa_array(x)
    _, _, mesh = tsa._order_sets(arr.shape[-1], teeth, 0, mesh_harmonics, 0)
    amps = _order_amplitudes(arr)
    return gs.peak_to_peak(arr) / np.sum(amps[..., mesh], axis=-1)


def fm4(difference: Any):
    """FM4: kurtosis of the difference signal.

    ``FM4 = N sum (d_i - dbar)^4 / (sum (d_i - dbar)^2)^2`` (Stewart 1977; Lebold et al.
    2000), Pearson's kurtosis of the difference signal (:func:`gearcore.analysis.tsa.difference`):
    ~3 for a healthy gear (what is left is Gaussian-like), higher when one or a few teeth
    are damaged; it falls back towards 3 when damage spreads to all teeth.

    Parameters
    ----------
    difference : array_like, shape (..., N)
        Difference signal(s), along the last axis.

    Returns
    -------
    float or ndarray
        Dimensionless.

    Raises
    ------
    ValueError
        If ``difference`` holds fewer than 4 samples or non-finite values.
    """
    return gs.kurtosis(tsa._tsa_array(difference, "difference"))


def m6a(difference: Any):
    """M6A: normalized sixth moment of the difference signal.

    ``M6A = N^2 sum (d_i - dbar)^6 / (sum (d_i - dbar)^2)^3`` (Martin 1989), more
    sensitive to peaks than FM4; 15 for a Gaussian, 2.5 for a sine.

    Parameters
    ----------
    difference : array_like, shape (..., N)
        Difference signal(s) (:func:`gearcore.analysis.tsa.difference`), along the last axis.

    Returns
    -------
    float or ndarray
        Dimensionless.

    Raises
    ------
    ValueError
        If ``difference`` holds fewer than 4 samples or non-finite values.
    """
    return gs.standardized_moment(tsa._tsa_array(difference, "difference"), 6)


def m8a(difference: Any):
    """M8A: normalized eighth moment of the difference signal.

    ``M8A = N^3 sum (d_i - dbar)^8 / (sum (d_i - dbar)^2)^4`` (Martin 1989); 105 for a
    Gaussian, 35/8 for a sine.

    Parameters
    ----------
    difference : array_like, shape (..., N)
        Difference signal(s) (:func:`gearcore.analysis.tsa.difference`), along the last axis.

    Returns
    -------
    float or ndarray
        Dimensionless.

    Raises
    ------
    ValueError
        If ``difference`` holds fewer than 4 samples or non-finite values.
    """
    return gs.standardized_moment(tsa._tsa_array(difference, "difference"), 8)


def na4(residual: Any, history: Any = None) -> float:
    """NA4: fourth moment of the residual signal over the run's mean variance squared.

    For record M of a run (Zakrajsek, Townsend & Decker 1993)::

        NA4 = N sum_i (r_i - rbar)^4 / ( (1/M) sum_{j=1..M} sum_i (r_ij - rbar_j)^2 )^2

    i.e. the current residual's fourth central moment divided by the square of the mean
    of the residual variances of all records so far, the current one included. A single
    record (no history) gives the residual's kurtosis. Because the variance is averaged
    over the run, NA4 keeps growing as damage spreads instead of falling back to 3 as
    FM4 does.

    Parameters
    ----------
    residual : array_like, shape (N,)
        Residual signal of the current record (:func:`gearcore.analysis.tsa.residual`).
    history : array_like or sequence of array_like, optional
        The run's earlier records 1..M-1: their residual variances (1-D), or their
        residual signals (2-D records x samples, or a list of 1-D signals). The current
        record's variance is added here.

    Returns
    -------
    float
        Dimensionless; ~3 for a healthy gear at a steady condition.

    Raises
    ------
    ValueError
        If ``residual`` is not one finite 1-D signal of at least 4 samples, or
        ``history`` is neither variances (non-negative, 1-D) nor signals.
    """
    r = _signal_1d(residual, "residual")
    earlier = _variances(history, "history")
    return _normalized_fourth(r, earlier, with_own=True)


def na4_star(residual: Any, baseline: Any) -> float:
    """NA4*: fourth moment of the residual over the squared variance of a healthy baseline.

    ``NA4* = N sum (r_i - rbar)^4 / ( mean_baseline var(r) )^2`` (Decker, Handschuh &
    Zakrajsek 1994): as NA4, but the denominator is the mean residual variance of the
    gearbox in good condition, not of the whole run, so it is not inflated by the damage
    it should reveal. Decker et al. kept updating the mean while each new variance stayed
    within a statistical limit of the previous ones and froze it afterwards; here the
    caller decides which records form the baseline.

    Parameters
    ----------
    residual : array_like, shape (N,)
        Residual signal of the current record.
    baseline : array_like or sequence of array_like
        Healthy records: residual variances (1-D) or residual signals (2-D or a list).

    Returns
    -------
    float
        Dimensionless; ~3 for a healthy gear whose load matches the baseline's.

    Raises
    ------
    ValueError
        If ``residual`` is not one finite 1-D signal of at least 4 samples, or
        ``baseline`` is empty or neither variances (non-negative, 1-D) nor signals.
    """
    r = _signal_1d(residual, "residual")
    base = _variances(baseline, "baseline")
    if base.size == 0:
        raise ValueError("baseline must hold at least one healthy record, got none")
    return _normalized_fourth(r, base, with_own=False)


def mesh_envelope(x: Any, teeth: int, *, half_width: int | None = None) -> np.ndarray:
    """Envelope of the TSA band-passed about the mesh order (the input of NB4).

    The TSA's orders ``z - half_width .. z + half_width`` are kept (whole DFT bins: exact
    and zero-phase for the periodic TSA) and the envelope is ``|hilbert(band)|``
    (``scipy.signal.hilbert``, also exact for a periodic signal).

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        TSA.
    teeth : int
        Teeth z of the gear.
    half_width : int, optional
        Band half-width in orders; default ``(z - 1) // 2``, the widest band that holds
        neither DC nor the second mesh harmonic.

    Returns
    -------
    ndarray
        The envelope, shaped like ``x``, in its unit.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples or non-finite values, or ``teeth`` or
        ``half_width`` is not a positive integer or puts the band outside orders 1..N // 2.
    """
    import scipy.signal  # here, not at import: see gearcore.analysis.tsa

    arr = tsa._tsa_array(x)
    n = arr.shape[-1]
    z = _mesh_order(teeth, n)
    if half_width is None:
        hw = max((z - 1) // 2, 1)
    else:
        hw = tsa._int(half_width, "half_width", 1)
        if hw >= z or z + hw > n // 2:
            raise ValueError(
                f"half_width={hw} must be below teeth={z} and keep z + half_width "
                f"within the Nyquist order {n // 2}"
            )
    orders = np.arange(n // 2 + 1)
    band = np.abs(orders - z) <= hw
    filtered = tsa._keep(tsa._rfft(arr), band, n)
    return np.abs(scipy.signal.hilbert(filtered, axis=-1))


def nb4(x: Any, teeth: int, *, history: Any = None, half_width: int | None = None) -> float:
    """NB4: NA4's statistic applied to the envelope of the mesh band.

    ``NB4 = N sum (s_i - sbar)^4 / ( (1/M) sum_{j=1..M} sum_i (s_ij - sbar_j)^2 )^2`` with
    ``s`` the envelope of the TSA band-passed about the mesh order
    (:func:`mesh_envelope`), normalized by the run's mean envelope variance as NA4 is
    (Zakrajsek, Handschuh & Decker 1994). Local tooth damage modulates the mesh tone's
    amplitude once per revolution and shows in the envelope's kurtosis.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (N,)
        TSA of the current record.
    teeth : int
        Teeth z of the gear.
    history : array_like or sequence of array_like, optional
        The run's earlier records: envelope variances (1-D) or envelopes (2-D or a list
        of 1-D), as :func:`na4`'s ``history``.
    half_width : int, optional
        Band half-width in orders (:func:`mesh_envelope`).

    Returns
    -------
    float
        Dimensionless; an envelope of a constant-amplitude mesh tone plus Gaussian noise
        reads ~3, a mesh tone amplitude-modulated by a sine 1.5.

    Raises
    ------
    ValueError
        If ``x`` is not one TSA, or ``teeth``, ``half_width`` or ``history`` is invalid
        (as :func:`mesh_envelope` and :func:`na4`).
    """
    env = mesh_envelope(_signal_1d(x, "x"), teeth, half_width=half_width)
    earlier = _variances(history, "history")
    return _normalized_fourth(env, earlier, with_own=True)


def energy_ratio(difference: Any, regular: Any):
    """Energy ratio: rms of the difference signal over the rms of the regular signal.

    ``ER = RMS(d) / RMS(r)`` (Swansson 1980; Lebold et al. 2000; MATLAB
    ``gearConditionMetrics``). Both rms are taken about the mean (the regular signal
    carries the TSA's mean, which is no vibration energy). Heavy uniform wear moves energy
    from the regular meshing components into the difference signal and raises it.

    Lebold et al. take ``r`` as the "regular meshing components" *with* the first-order
    sidebands (TSA - d); MATLAB, and :func:`condition_indicators`, use the regular signal
    of :func:`gearcore.analysis.tsa.regular`. Pass ``tsa - difference`` for Lebold's variant.

    Parameters
    ----------
    difference, regular : array_like, shape (..., N)
        Difference and regular signals (:func:`gearcore.analysis.tsa.decompose`) of the same
        TSA(s), along the last axis, same unit.

    Returns
    -------
    float or ndarray
        Dimensionless.

    Raises
    ------
    ValueError
        If the signals hold fewer than 4 samples or non-finite values, or their
        shapes differ.
    """
    d = tsa._tsa_array(difference, "difference")
    r = tsa._tsa_array(regular, "regular")
    if d.shape != r.shape:
        raise ValueError(
            f"difference and regular must have the same shape, got {d.shape} and {r.shape}"
        )
    return gs.std(d) / gs.std(r)


def _first_sidebands(x: Any, teeth: int) -> tuple[np.ndarray, Any]:
    arr = tsa._tsa_array(x)
    z = _mesh_order(teeth, arr.shape[-1])
    amps = _order_amplitudes(arr)
    return arr, amps[..., z - 1] + amps[..., z + 1]


def sideband_level_factor(x: Any, teeth: int):
    """Sideband level factor: first-order mesh sidebands over the TSA's standard deviation.

    ``SLF = (P_{z-1} + P_{z+1}) / std(TSA)``, the sum of the amplitudes of the first-order
    sidebands about the fundamental mesh order over the TSA's standard deviation (Lebold
    et al. 2000). A TSA ``A cos(z theta)(1 + m cos theta)`` gives
    ``m / sqrt(1/2 + m^2/4)``. Sensitive to a shaft or tooth fault that modulates the mesh.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        TSA.
    teeth : int
        Teeth z of the gear on the synchronized shaft.

    Returns
    -------
    float or ndarray
        Dimensionless.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples or non-finite values, or ``teeth``
        is not a positive integer with ``teeth + 1 <= N // 2``.
    """
    arr, sb = _first_sidebands(x, teeth)
    return sb / gs.std(arr)


def sideband_index(x: Any, teeth: int):
    """Sideband index: mean amplitude of the first-order sidebands of the mesh order.

    ``SI = (P_{z-1} + P_{z+1}) / 2`` (Lebold et al. 2000), in the unit of the TSA: a TSA
    ``A cos(z theta)(1 + m cos theta)`` gives ``A m / 2``.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        TSA.
    teeth : int
        Teeth z of the gear on the synchronized shaft.

    Returns
    -------
    float or ndarray
        Unit of ``x``.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples or non-finite values, or ``teeth``
        is not a positive integer with ``teeth + 1 <= N // 2``.
    """
    return 0.5 * _first_sidebands(x, teeth)[1]


# -- everything at once -----------------------------------------------------------------


def _informative(part: np.ndarray, scale: float, name: str) -> bool:
    if gs.std(part) > 1e-10 * scale:
        return True
    warnings.warn(
        f"the {name} signal is at rounding level (std {gs.std(part):.3g} against the TSA's "
        f"{scale:.3g}): its moment indicators are undefined and returned as NaN. A "
        "noise-free simulation of a healthy gear does this; add measurement noise to "
        "compare with measured indicators.",
        gs.DegenerateSignalWarning,
        stacklevel=3,
    )
    return False


_KEYS = (
    "rms",
    "crest_factor",
    "kurtosis",
    "fm0",
    "fm4",
    "m6a",
    "m8a",
    "na4",
    "na4_star",
    "nb4",
    "energy_ratio",
    "sideband_level_factor",
    "sideband_index",
    "residual_variance",
    "envelope_variance",
    "revolutions",
)


def condition_indicators(
    average: Any,
    teeth: int,
    *,
    raw: Any = None,
    history: Any = None,
    baseline: Any = None,
    envelope_history: Any = None,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    mesh_harmonics: int | None = None,
    sidebands: int = 1,
    half_width: int | None = None,
    as_frame: bool = False,
):
    """All condition indicators of one record (one TSA), as a dict or a one-row DataFrame.

    Parameters
    ----------
    average : SynchronousAverage or array_like, shape (N,)
        TSA of the record (:func:`gearcore.analysis.tsa.synchronous_average`).
    teeth : int
        Teeth z of the gear on the synchronized shaft.
    raw : array_like, optional
        The raw signal the TSA came from, for ``rms``, ``crest_factor`` and
        ``kurtosis`` (:func:`gearcore.analysis.signal.moments`); NaN without it.
    history : optional
        Earlier records' residual variances or signals, for NA4 (:func:`na4`).
    baseline : optional
        Healthy records' residual variances or signals, for NA4* (:func:`na4_star`);
        NaN without it.
    envelope_history : optional
        Earlier records' mesh-envelope variances or envelopes, for NB4 (:func:`nb4`).
    shaft_harmonics : int, default 2
        Shaft orders ``1..shaft_harmonics`` in the regular signal
        (:func:`gearcore.analysis.tsa.decompose`).
    mesh_harmonics : int, optional
        Mesh harmonics in the regular signal; default all up to N // 2.
    sidebands : int, default 1
        Orders ``k z +- 1..sidebands`` removed from the residual to form the difference
        signal.
    half_width : int, optional
        NB4's band half-width in orders (:func:`mesh_envelope`).
    as_frame : bool, default False
        Return a one-row ``pandas.DataFrame`` (rows of many records concatenate into a
        trend table) instead of a dict.

    Returns
    -------
    dict or pandas.DataFrame
        Keys: ``rms`` (U), ``crest_factor``, ``kurtosis`` of the raw signal; ``fm0``,
        ``fm4``, ``m6a``, ``m8a``, ``na4``, ``na4_star``, ``nb4``, ``energy_ratio``,
        ``sideband_level_factor`` (dimensionless), ``sideband_index`` (U);
        ``residual_variance`` (U^2) and ``envelope_variance`` (U^2), this record's
        contributions to the next record's ``history`` and ``envelope_history``; and
        ``revolutions`` averaged (0 if ``average`` is a bare array).
        FM4, M6A, M8A (NA4, NA4*) are NaN, with a
        :class:`~gearcore.analysis.signal.DegenerateSignalWarning`, when the difference (residual)
        signal is below 1e-10 of the TSA's standard deviation: nothing but rounding, as
        for a healthy gear simulated without noise.

    Raises
    ------
    ValueError
        If ``average``, ``teeth`` or an option is invalid (as the functions it
        calls).
    """
    arr = _signal_1d(average, "average")
    parts = tsa.decompose(
        arr,
        teeth,
        shaft_harmonics=shaft_harmonics,
        mesh_harmonics=mesh_harmonics,
        sidebands=sidebands,
    )
    env = mesh_envelope(arr, teeth, half_width=half_width)
    if raw is not None:
        stats = gs.moments(tsa._real_array(raw, "raw"))
        raw_values = (stats.rms, stats.crest_factor, stats.kurtosis)
    else:
        raw_values = (math.nan,) * 3
    has_baseline = baseline is not None and np.size(_variances(baseline, "baseline")) > 0
    # A noise-free simulation of a healthy gear can leave nothing but FFT rounding in the
    # difference (or residual) signal; its moments would be numbers without meaning.
    scale = gs.std(arr)
    diff_ok = _informative(parts.difference, scale, "difference")
    res_ok = _informative(parts.residual, scale, "residual")
    values = (
        *raw_values,
        fm0(arr, teeth, mesh_harmonics=mesh_harmonics),
        fm4(parts.difference) if diff_ok else math.nan,
        m6a(parts.difference) if diff_ok else math.nan,
        m8a(parts.difference) if diff_ok else math.nan,
        na4(parts.residual, history) if res_ok else math.nan,
        na4_star(parts.residual, baseline) if has_baseline and res_ok else math.nan,
        nb4(arr, teeth, history=envelope_history, half_width=half_width),
        energy_ratio(parts.difference, parts.regular),
        sideband_level_factor(arr, teeth),
        sideband_index(arr, teeth),
        gs.var(parts.residual),
        gs.var(env),
        average.revolutions if isinstance(average, SynchronousAverage) else 0,
    )
    out = {k: (int(v) if k == "revolutions" else float(v)) for k, v in zip(_KEYS, values)}
    if as_frame:
        import pandas as pd

        return pd.DataFrame([out])
    return out
