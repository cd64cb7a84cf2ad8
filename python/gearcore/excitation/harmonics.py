"""Crank-angle harmonics of a four-stroke cycle: the FFT over 720° of crank angle.

A signal sampled at ``M`` equally spaced crank angles ``theta_j = 4 pi j / M`` over one
cycle (two revolutions) is written as

    T(theta) = mean + sum_k A_k cos(q_k theta + phi_k),   q_k = k / 2,

with ``q_k`` in cycles per crank revolution (half orders: a four-stroke cycle lasts two
revolutions). This is exactly the convention of :meth:`gearcore.Model.add_angle_load`
(``T = mean + sum A cos(n theta + phase)``), so :meth:`CrankHarmonics.rows` can be passed
as its ``orders``. With ``c_k`` the discrete Fourier coefficients ``(1/M) sum_j T_j
exp(-2 pi i j k / M)`` (scipy.fft.rfft), ``A_k = 2 |c_k|`` and ``phi_k = arg c_k``; the
Nyquist coefficient (``M`` even) is ``A = |c_{M/2}|``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from gearcore import _checks

__all__ = ["CrankHarmonics", "crank_harmonics", "cycle_angles"]

CYCLE = 4.0 * math.pi
"""One four-stroke cycle, rad of crank angle (720°)."""


def cycle_angles(samples: int) -> np.ndarray:
    """The crank angles ``4 pi j / samples``, j = 0 .. samples-1, over one 720° cycle.

    Parameters
    ----------
    samples : int
        Number of angles (>= 4).

    Returns
    -------
    numpy.ndarray, shape (samples,)
        Crank angles, rad, in [0, 4 pi).
    """
    n = _samples(samples, "samples")
    return CYCLE * np.arange(n) / n


def _samples(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 4:
        raise ValueError(f"{name} must be an integer >= 4, got {_checks.brief(value)}")
    return int(value)


@dataclasses.dataclass(frozen=True)
class CrankHarmonics:
    """The harmonic content of a crank-angle-periodic signal over one 720° cycle.

    ``signal(theta) = mean + sum(amplitudes * cos(orders * theta + phases))``.
    """

    mean: float  #: the cycle mean, in the signal's unit
    orders: np.ndarray  #: q_k = k/2, cycles per crank revolution, k = 1 .. M/2
    amplitudes: np.ndarray  #: A_k >= 0, in the signal's unit (peak)
    phases: np.ndarray  #: phi_k, rad, in (-pi, pi]
    nyquist: bool = False  #: the last order is the Nyquist order of an even sample count

    def rows(
        self, max_order: float | None = None, *, min_amplitude: float = 0.0
    ) -> list[tuple[float, float, float]]:
        """``(order, amplitude, phase)`` triples for :meth:`gearcore.Model.add_angle_load`.

        Parameters
        ----------
        max_order : float, optional
            Highest order kept, cycles per revolution (default: all up to Nyquist).
        min_amplitude : float, default 0
            Orders with a smaller amplitude are left out, in the signal's unit (>= 0).

        Returns
        -------
        list of (float, float, float)
            The kept orders in ascending order: order (cycles/rev), amplitude, phase (rad).

        Raises
        ------
        ValueError
            If ``max_order`` is not positive or ``min_amplitude`` is negative.
        """
        top = math.inf if max_order is None else _checks.positive(max_order, "max_order")
        floor = _checks.real(min_amplitude, "min_amplitude")
        if not (math.isfinite(floor) and floor >= 0.0):
            raise ValueError(f"min_amplitude must be finite and >= 0, got {min_amplitude!r}")
        keep = (self.orders <= top + 1e-12) & (self.amplitudes > floor)
        return [
            (float(q), float(a), float(p))
            for q, a, p in zip(self.orders[keep], self.amplitudes[keep], self.phases[keep])
        ]

    def amplitude(self, order: float) -> float:
        """Amplitude at one half order, in the signal's unit.

        Parameters
        ----------
        order : float
            A multiple of 1/2 (cycles per revolution, > 0, at most Nyquist).

        Returns
        -------
        float
            ``A`` of that order (peak).

        Raises
        ------
        ValueError
            If ``order`` is not a positive multiple of 1/2 within the resolved orders.
        """
        return float(self.amplitudes[self._index(order)])

    def phase(self, order: float) -> float:
        """Phase at one half order, rad (``A cos(q theta + phase)``).

        Parameters
        ----------
        order : float
            A multiple of 1/2 (cycles per revolution, > 0, at most Nyquist).

        Returns
        -------
        float
            ``phi`` of that order, rad.

        Raises
        ------
        ValueError
            If ``order`` is not a positive multiple of 1/2 within the resolved orders.
        """
        return float(self.phases[self._index(order)])

    def _index(self, order: float) -> int:
        q = _checks.positive(order, "order")
        k = round(2.0 * q)
        if abs(2.0 * q - k) > 1e-9 or k > self.orders.size:
            raise ValueError(
                f"order must be a multiple of 1/2 up to {self.orders[-1]:g}, got {order!r}"
            )
        return k - 1

    def evaluate(self, theta: Any, max_order: float | None = None) -> np.ndarray:
        """The signal rebuilt from its harmonics at crank angles ``theta``.

        Parameters
        ----------
        theta : float or array_like
            Crank angles, rad.
        max_order : float, optional
            Highest order summed (default: all).

        Returns
        -------
        numpy.ndarray
            ``mean + sum A cos(q theta + phi)`` over the kept orders, the shape of
            ``theta``.

        Raises
        ------
        ValueError
            If ``theta`` is not finite or ``max_order`` is not positive.
        """
        try:
            th = np.asarray(theta, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(
                f"theta must be crank angles in rad, got {_checks.brief(theta)}"
            ) from None
        if not np.all(np.isfinite(th)):
            raise ValueError(f"theta must be finite, got {_checks.brief(theta)}")
        out = np.full(th.shape, self.mean)
        for q, a, p in self.rows(max_order):
            out = out + a * np.cos(q * th + p)
        return out

    def mean_square(self) -> float:
        """The cycle mean of the signal's square from the harmonics (Parseval).

        Returns
        -------
        float
            ``mean² + sum A²/2`` (the Nyquist term, a pure ``cos`` at the sample angles,
            counted as ``A²``), in the signal's unit squared.
        """
        half = self.amplitudes**2 / 2.0
        if self.nyquist:
            half = half.copy()
            half[-1] = self.amplitudes[-1] ** 2
        return float(self.mean**2 + half.sum())


def crank_harmonics(signal: Any) -> CrankHarmonics:
    """Harmonics of a signal sampled at :func:`cycle_angles` over one 720° cycle.

    Parameters
    ----------
    signal : array_like, shape (M,)
        Samples at ``theta_j = 4 pi j / M`` (M >= 4, finite), any unit (N m for a
        torque).

    Returns
    -------
    CrankHarmonics
        Mean and, per half order ``k/2`` (k = 1 .. M//2), amplitude and phase in the
        convention of :meth:`gearcore.Model.add_angle_load`.

    Raises
    ------
    ValueError
        If ``signal`` is not 1-D with at least 4 finite samples.
    """
    import scipy.fft

    try:
        x = np.asarray(signal, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"signal must hold real numbers, got {_checks.brief(signal)}") from None
    if x.ndim != 1 or x.size < 4:
        raise ValueError(f"signal must be 1-D with at least 4 samples, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("signal must be finite")
    m = x.size
    c = scipy.fft.rfft(x) / m
    amplitudes = 2.0 * np.abs(c[1:])
    even = m % 2 == 0
    if even:
        # The Nyquist bin is its own conjugate: cos(pi j) at the samples, not two halves.
        amplitudes[-1] = np.abs(c[-1])
    phases = np.angle(c[1:])
    out = CrankHarmonics(
        mean=float(c[0].real),
        orders=np.arange(1, c.size) / 2.0,
        amplitudes=amplitudes,
        phases=phases,
        nyquist=even,
    )
    for arr in (out.orders, out.amplitudes, out.phases):
        arr.setflags(write=False)
    return out
