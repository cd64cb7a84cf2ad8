"""Measured signals: a :class:`Recording` of test-bench or vehicle channels, analysed with
the same functions as a simulation, and helpers to compare the two.

A recording is a set of uniformly sampled channels (SI units after reading, see
:mod:`gearcore.io.recording_files`), optionally with a shaft reference: a **tacho** channel (a
pulse train, ``pulses_per_rev`` pulses per revolution) or an **encoder angle** channel
(rad, wrapped or not). The shaft reference gives the shaft angle at every sample, and
with it order spectra, time-synchronous averages and harmonic amplitudes at engine
orders that stay sharp at varying speed.

The analyses reuse the simulation's: statistics from :mod:`gearcore.analysis.signal`, TSA from
:mod:`gearcore.analysis.tsa`, indicators from :mod:`gearcore.analysis.indicators`, spectra from
:mod:`gearcore.analysis.spectrum`, harmonic amplitudes from
:func:`gearcore.results.metrics.harmonic_amplitude` and the rattle criteria of
:mod:`gearcore.results.metrics`. Method names follow :class:`gearcore.Solution` where the analysis
is the same (``rms``, ``window``, ``plot_time``, ``plot_spectrum``); a simulation becomes
a recording with :meth:`Recording.from_solution`, so both go through one code path.

Choices, stated once:

* The shaft angle from a tacho is a not-a-knot cubic spline through the pulses (pulse k
  at ``2 pi k / pulses_per_rev``; the first pulse is angle 0), as
  :func:`gearcore.analysis.tsa.synchronous_average` does; outside the first and last pulse it is
  undefined (NaN), and analyses in angle use only the samples between them.
* Harmonic amplitudes at *orders* are least-squares fits in the shaft angle over the
  whole revolutions of the window, ``sum_k a_k cos(k theta) + b_k sin(k theta) + c``
  with all requested orders fitted jointly (exact for a signal of those orders, at any
  speed profile); at *frequencies*
  they are :func:`gearcore.results.metrics.harmonic_amplitude` (one frequency at a time, in time).
* Vibration isolation is ``100 (1 - A_target / A_source)`` %, as
  :func:`gearcore.results.metrics.isolation`.
* RMS values come from the samples (a recording has no dense output; a simulation's
  exact RMS is :meth:`gearcore.Solution.rms`).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearcore import _checks, _core
from gearcore.io import recording_files as recording_io
from gearcore.io.recording_files import G, RecordingData
from gearcore.results.metrics import _isolation_percent

__all__ = [
    "G",
    "MeasuredRattle",
    "Recording",
    "comparison_table",
    "read_recording",
    "to_markdown",
]

_TWO_PI = 2.0 * math.pi
_ANGULAR_ACCELERATION = ("", "rad/s²", "rad/s^2", "rad/s2")


@dataclasses.dataclass(frozen=True)
class MeasuredRattle:
    """Rattle criteria from measured accelerations (the pre-damper paper's criteria).

    Without the mesh's contact state a recording gives the acceleration criteria only:
    impacts and free flight need :func:`gearcore.results.metrics.rattle` on a simulation.
    """

    beta_rms: float  #: RMS of beta(t) = I4 R3 / (T_d4 R4) theta3'', dimensionless
    l_beta: float  #: 20 log10(beta_rms sqrt 2), dB; > 0 dB: rattle expected
    rattle_index: float  #: RMS(loose acc.) / RMS(reference acc.); NaN if not given
    drag_torque: float  #: T_d4, N m
    threshold_acceleration: float  #: driving-gear acceleration at beta = 1, rad/s²
    window: tuple[float, float]  #: (t_from, t_to) used, s
    t: np.ndarray = dataclasses.field(repr=False)  #: sample times of the window, s
    beta: np.ndarray = dataclasses.field(repr=False)  #: beta at those samples, dimensionless

    def as_dict(self) -> dict[str, Any]:
        """The scalar metrics (for a table row).

        Returns
        -------
        dict of str to float
            ``beta_rms`` (dimensionless), ``l_beta`` (dB), ``rattle_index``
            (dimensionless), ``drag_torque`` (N m) and ``threshold_acceleration``
            (rad/s²); the arrays ``t`` and ``beta`` and the ``window`` are left out.
        """
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name not in ("t", "beta", "window")
        }


def _count(value: Any, name: str, minimum: int) -> int:
    from gearcore.analysis import tsa

    return tsa._int(value, name, minimum)  # one integer check for the package


class Recording:
    """Uniformly sampled measured channels with units, metadata and a shaft reference.

    Parameters
    ----------
    data : mapping of str to array_like
        Channel name -> samples (1-D, all the same length >= 2, finite), in SI units.
    fs : float
        Sampling rate, Hz.
    units : mapping of str to str, optional
        Unit of each channel (for labels and tables), e.g. ``{"acc": "m/s²"}``.
    tacho : str, optional
        The channel holding a tacho pulse train (rising crossings of its mid level, with
        hysteresis: :func:`gearcore.analysis.tsa.synchronous_average`).
    angle : str, optional
        The channel holding an encoder shaft angle, rad (wrapped to a revolution or not;
        it is unwrapped and must increase). Give at most one of ``tacho`` and ``angle``.
    pulses_per_rev : int, default 1
        Tacho pulses per revolution of the shaft the analyses refer to.
    t0 : float, default 0
        Time of the first sample, s.
    metadata : mapping, optional
        Anything (source file, test conditions, ...), kept in :attr:`metadata`.

    Raises
    ------
    ValueError
        Naming the argument: no channels, unequal lengths, non-finite samples, a
        non-positive ``fs``, an unknown ``tacho``/``angle`` channel, a tacho without two
        pulses, an encoder angle that does not increase. Also: a channel name that is not
        a non-empty string, a channel that is not 1-D with at least 2 real samples,
        ``units`` naming an unknown channel, a non-finite ``t0``, both ``tacho`` and
        ``angle``, a ``pulses_per_rev`` that is not an integer >= 1.
    """

    def __init__(
        self,
        data: Mapping[str, Any],
        fs: float,
        *,
        units: Mapping[str, str] | None = None,
        tacho: str | None = None,
        angle: str | None = None,
        pulses_per_rev: int = 1,
        t0: float = 0.0,
        metadata: Mapping[str, Any] | None = None,
    ):
        if not isinstance(data, Mapping) or not data:
            raise ValueError(
                f"data must be a non-empty mapping of channel name to samples, "
                f"got {type(data).__name__}"
            )
        self._fs = _checks.positive(fs, "fs")
        self._data: dict[str, np.ndarray] = {}
        n = None
        for name, values in data.items():
            if not isinstance(name, str) or not name:
                raise ValueError(f"channel names must be non-empty strings, got {name!r}")
            try:
                arr = np.array(values, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"channel {name!r} must hold real numbers") from None
            if arr.ndim != 1 or arr.size < 2:
                raise ValueError(
                    f"channel {name!r} must be one-dimensional with at least 2 "
                    f"samples, got shape {arr.shape}"
                )
            if n is not None and arr.size != n:
                raise ValueError(f"channel {name!r} has {arr.size} samples, the others {n}")
            if not np.all(np.isfinite(arr)):
                i = int(np.flatnonzero(~np.isfinite(arr))[0])
                raise ValueError(f"channel {name!r} has {float(arr[i])!r} at sample {i}")
            arr.setflags(write=False)
            self._data[name] = arr
            n = arr.size
        assert n is not None  # at least one channel (checked above)
        self._n = int(n)
        units = dict(units or {})
        unknown = [k for k in units if k not in self._data]
        if unknown:
            raise ValueError(
                f"units names unknown channel(s) {unknown} (channels: {self.channels})"
            )
        self._units = {c: str(units.get(c, "")) for c in self._data}
        try:
            self._t0 = float(t0)
        except (TypeError, ValueError):
            raise ValueError(f"t0 must be a time in s, got {t0!r}") from None
        if not math.isfinite(self._t0):
            raise ValueError(f"t0 must be finite, got {t0!r}")
        if tacho is not None and angle is not None:
            raise ValueError("give a tacho channel or an angle channel, not both")
        for what, ref in (("tacho", tacho), ("angle", angle)):
            if ref is not None and ref not in self._data:
                raise ValueError(f"{what}={ref!r} is not a channel (channels: {self.channels})")
        self._tacho, self._angle_name = tacho, angle
        self._ppr = _count(pulses_per_rev, "pulses_per_rev", 1)
        self.metadata: dict[str, Any] = dict(metadata or {})
        self._pulses: np.ndarray | None = None
        self._theta: np.ndarray | None = None
        if tacho is not None:
            self.pulse_times()  # a tacho without pulses fails here, not later
        if angle is not None:
            self.shaft_angle()

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_data(cls, data: RecordingData) -> Recording:
        """The recording of what a reader of :mod:`gearcore.io.recording_files` found.

        Parameters
        ----------
        data : RecordingData
            The reader's result.

        Returns
        -------
        Recording
            The recording; a ValueError of the checks names the file (the data's
            ``metadata["source"]``).
        """
        if not isinstance(data, RecordingData):
            raise ValueError(f"data must be a RecordingData, got {type(data).__name__}")
        source = str(data.metadata.get("source", ""))
        try:
            return cls(**vars(data))
        except ValueError as exc:
            if not source or str(exc).startswith(source):
                raise
            raise ValueError(f"{source}: {exc}") from None

    @classmethod
    def from_csv(cls, path: str | Path, **options: Any) -> Recording:
        """A recording read from a CSV file (:func:`gearcore.io.recording_files.read_csv`).

        Parameters
        ----------
        path : str or Path
            The file.
        **options
            The reader's keyword arguments (``channels``, ``fs``, ``time``, ``units``, ...).

        Returns
        -------
        Recording
            The recording, in SI units.
        """
        return cls.from_data(recording_io.read_csv(path, **options))

    @classmethod
    def from_wav(cls, path: str | Path, **options: Any) -> Recording:
        """A recording read from a WAV file (:func:`gearcore.io.recording_files.read_wav`).

        Parameters
        ----------
        path : str or Path
            The file.
        **options
            The reader's keyword arguments (``names``, ``units``, ``full_scale``, ...).

        Returns
        -------
        Recording
            The recording, in SI units.
        """
        return cls.from_data(recording_io.read_wav(path, **options))

    @classmethod
    def from_npz(cls, path: str | Path, **options: Any) -> Recording:
        """A recording read from an NPZ file (:func:`gearcore.io.recording_files.read_npz`).

        Parameters
        ----------
        path : str or Path
            The file.
        **options
            The reader's keyword arguments (``channels``, ``fs``, ``units``, ...).

        Returns
        -------
        Recording
            The recording, in SI units.
        """
        return cls.from_data(recording_io.read_npz(path, **options))

    @classmethod
    def from_solution(
        cls,
        sol,
        dofs: str | Sequence[str] | None = None,
        quantity: str = "acceleration",
        *,
        angle: str | None = None,
        tacho: str | None = None,
        pulses_per_rev: int = 1,
        window: Sequence[float] | None = None,
    ) -> Recording:
        """A simulation as a recording: the like-for-like path to compare with a measurement.

        Parameters
        ----------
        sol : gearcore.Solution
            The simulation; its output samples become the recording's samples (``fs``
            from their mean step, ``t0`` the first output time).
        dofs : str or list of str, optional
            DOFs to record (default all); each becomes a channel of that name.
        quantity : {"acceleration", "velocity", "position"}
            What the "sensors" measure, SI units (rad/s² or m/s², ...).
        angle : str, optional
            A DOF whose position is recorded as an encoder angle channel
            ``"<dof>.angle"`` (rad): the exact shaft angle for order analyses.
        tacho : str, optional
            A DOF whose position drives a synthetic tacho channel ``"<dof>.tacho"``: a
            0/1 square wave rising at angles ``2 pi k / pulses_per_rev``, sampled like a
            real one. Analyses in its angle see what a bench tacho sees (a tacho once per
            revolution cannot resolve an order-1 speed fluctuation); compare a
            measurement with the simulation through the same kind of reference.
        pulses_per_rev : int, default 1
            Of the synthetic tacho.
        window : (t_from, t_to), optional
            Keep only these samples, s (:meth:`gearcore.Solution.window`).

        Returns
        -------
        Recording
            A channel per DOF (``quantity`` in its SI unit: rad/s², m/s², ... by the DOF's
            kind), plus ``"<dof>.angle"`` (rad, the shaft reference) or ``"<dof>.tacho"``
            (0/1, the shaft reference) when asked; metadata ``{"source": "simulation",
            "quantity": quantity}``.

        Raises
        ------
        ValueError
            If ``quantity`` is unknown, a DOF is unknown, ``window`` is invalid or holds
            fewer than 2 samples, ``pulses_per_rev`` is not an integer >= 1, or the
            synthetic tacho has fewer than 2 pulses.
        """
        if quantity not in ("position", "velocity", "acceleration"):
            raise ValueError(
                f"quantity must be position, velocity or acceleration, got {quantity!r}"
            )
        from gearcore.results.solution import _UNITS

        names = sol._names(dofs, sol.dofs)
        s = sol.window(window)
        t = sol.t[s]
        if t.size < 2:
            raise ValueError("from_solution: the solution holds fewer than 2 samples")
        model = sol.model
        data = {d: getattr(sol, quantity)(d)[s] for d in names}
        units = {d: _UNITS[model.dof_kind(d)][quantity] for d in names}
        angle_name = None
        if angle is not None:
            angle_name = f"{angle}.angle"
            data[angle_name] = sol.position(angle)[s]
            units[angle_name] = _UNITS[model.dof_kind(angle)]["position"]
        tacho_name = None
        if tacho is not None:
            pulses_per_rev = _count(pulses_per_rev, "pulses_per_rev", 1)
            tacho_name = f"{tacho}.tacho"
            phase = np.mod(pulses_per_rev * sol.position(tacho)[s], _TWO_PI)
            data[tacho_name] = (phase < math.pi).astype(np.float64)
            units[tacho_name] = ""
        fs = (t.size - 1) / (t[-1] - t[0])
        return cls(
            data,
            fs,
            units=units,
            angle=angle_name,
            tacho=tacho_name,
            pulses_per_rev=pulses_per_rev,
            t0=float(t[0]),
            metadata={"source": "simulation", "quantity": quantity},
        )

    def to_pandas(self):
        """All channels in one DataFrame indexed by time (s), as
        :meth:`gearcore.Solution.to_pandas`.

        Returns
        -------
        pandas.DataFrame
            Index ``t`` (s, shape (n,)); one column per channel (:attr:`channels`, the
            shaft reference included), each in its unit (:attr:`units`).
        """
        import pandas as pd

        return pd.DataFrame(
            {c: self._data[c] for c in self._data}, index=pd.Index(self.t, name="t")
        )

    def to_csv(self, path: str | Path) -> Path:
        """Write as CSV (column ``t`` then the channels; float64 exact).

        Parameters
        ----------
        path : str or Path
            File to write (overwritten). See :func:`gearcore.io.recording_files.write_csv`.

        Returns
        -------
        Path
            ``path``.
        """
        return recording_io.write_csv(self, path)

    def to_wav(self, path: str | Path, **options) -> Path:
        """Write as WAV (:func:`gearcore.io.recording_files.write_wav`).

        Parameters
        ----------
        path : str or Path
            File to write (overwritten).
        **options
            ``channels``, ``dtype`` ("float32" or "int16") and ``full_scale``, as
            :func:`gearcore.io.recording_files.write_wav`.

        Returns
        -------
        Path
            ``path``.

        Raises
        ------
        ValueError
            If the sampling rate is not an integer number of Hz, a channel or ``dtype``
            is unknown, or a channel exceeds its ``full_scale`` (int16).
        """
        return recording_io.write_wav(self, path, **options)

    def to_npz(self, path: str | Path) -> Path:
        """Write as NPZ with units, tacho and metadata
        (:func:`~gearcore.io.recording_files.write_npz`).

        Parameters
        ----------
        path : str or Path
            File to write (overwritten); ``.npz`` is appended unless it is the suffix.

        Returns
        -------
        Path
            The file written (with the ``.npz`` suffix).
        """
        return recording_io.write_npz(self, path)

    def select(self, channels: str | Sequence[str]) -> Recording:
        """A recording with only ``channels`` (and the shaft reference channel).

        Parameters
        ----------
        channels : str or sequence of str
            Name(s) of the channels to keep, in this order. The tacho or angle channel
            is appended when not among them.

        Returns
        -------
        Recording
            The same samples (copied), ``fs``, ``t0``, units, shaft reference,
            ``pulses_per_rev`` and a copy of the metadata.

        Raises
        ------
        ValueError
            If a channel is unknown, or nothing is left (no channels and no shaft
            reference).
        """
        if isinstance(channels, str):
            channels = [channels]
        names = [self._name(c) for c in channels]
        for ref in (self._tacho, self._angle_name):
            if ref is not None and ref not in names:
                names.append(ref)
        return Recording(
            {c: self._data[c] for c in names},
            self._fs,
            units={c: self._units[c] for c in names},
            tacho=self._tacho,
            angle=self._angle_name,
            pulses_per_rev=self._ppr,
            t0=self._t0,
            metadata=self.metadata,
        )

    # -- access -------------------------------------------------------------------------
    @property
    def channels(self) -> list[str]:
        """Every channel name, the shaft reference included."""
        return list(self._data)

    @property
    def signals(self) -> list[str]:
        """The channels the analyses default to: all but the tacho/angle channel."""
        return [c for c in self._data if c not in (self._tacho, self._angle_name)]

    @property
    def fs(self) -> float:
        """Sampling rate, Hz."""
        return self._fs

    @property
    def t0(self) -> float:
        """Time of the first sample, s."""
        return self._t0

    @property
    def t(self) -> np.ndarray:
        """Sample times, s."""
        return self._t0 + np.arange(self._n) / self._fs

    @property
    def duration(self) -> float:
        """Time from the first to the last sample, s."""
        return (self._n - 1) / self._fs

    @property
    def units(self) -> dict[str, str]:
        """Unit of each channel ("" if not known)."""
        return dict(self._units)

    @property
    def tacho(self) -> str | None:
        """Name of the tacho pulse-train channel, or None (no tacho)."""
        return self._tacho

    @property
    def angle_channel(self) -> str | None:
        """Name of the encoder shaft-angle channel (rad), or None (no encoder)."""
        return self._angle_name

    @property
    def pulses_per_rev(self) -> int:
        """Tacho pulses per revolution of the reference shaft (as given, default 1; only a
        tacho uses it)."""
        return self._ppr

    def __getitem__(self, channel: str) -> np.ndarray:
        """A channel's samples (read-only array)."""
        return self._data[self._name(channel)]

    def __contains__(self, channel: object) -> bool:
        return channel in self._data

    def __len__(self) -> int:
        return self._n

    def __repr__(self) -> str:
        ref = (
            f", tacho {self._tacho!r} ({self._ppr}/rev)"
            if self._tacho
            else f", angle {self._angle_name!r}"
            if self._angle_name
            else ""
        )
        return (
            f"<gearcore.Recording: {len(self._data)} channels {self.channels}, {self._n} "
            f"samples at {self._fs:.6g} Hz ({self.duration:.6g} s){ref}>"
        )

    def window(self, window: Sequence[float] | None = None) -> slice:
        """The samples of ``window = (t_from, t_to)`` in s as a slice (``None``: all), with
        the rules of :meth:`gearcore.Solution.window` (nearest samples; at least two).

        Parameters
        ----------
        window : (float, float), optional
            ``(t_from, t_to)``, s, increasing and inside the recording (within half a
            sample period of its ends); None for every sample.

        Returns
        -------
        slice
            Indices of the window's samples in :attr:`t` and every channel (at least two).

        Raises
        ------
        ValueError
            If ``window`` is not a pair of numbers, not increasing, outside the recording,
            or holds fewer than two samples.
        """
        if window is None:
            return slice(0, self._n)
        t_from, t_to = _checks.window(window)
        dt = 1.0 / self._fs
        t_last = self._t0 + (self._n - 1) * dt
        found = _core.sample_window_uniform(self._t0, dt, self._n, t_last, t_from, t_to)
        return _checks.window_slice(
            found, t_from, t_to, inside=f"the recording [{self._t0:g}, {t_last:g}] s"
        )

    # -- statistics ---------------------------------------------------------------------
    def rms(self, channel: str, *, window: Sequence[float] | None = None) -> float:
        """RMS of a channel over ``window`` (from the samples), in its unit.

        Parameters
        ----------
        channel : str
            Channel name.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).

        Returns
        -------
        float
            ``sqrt(mean(x²))`` of the window's samples (mean not removed), in the
            channel's unit.

        Raises
        ------
        ValueError
            If ``channel`` is unknown or ``window`` is invalid.
        """
        from gearcore.analysis import signal

        return float(signal.rms(self[channel][self.window(window)]))

    def statistics(
        self, channels: str | Sequence[str] | None = None, *, window: Sequence[float] | None = None
    ):
        """Statistics per channel (:func:`gearcore.analysis.signal.moments`): a DataFrame indexed
        by channel with mean, std, rms, min, max, peak, peak_to_peak (channel units),
        crest_factor, skewness, kurtosis (Pearson) and the unit.

        Parameters
        ----------
        channels : str or sequence of str, optional
            Channels (default: :attr:`signals`, every channel but the shaft reference).
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).

        Returns
        -------
        pandas.DataFrame
            Indexed by channel; columns ``unit``, ``count`` (samples used), ``mean``,
            ``std``, ``rms``, ``min``, ``max``, ``peak``, ``peak_to_peak`` (in the
            channel's unit), ``crest_factor``, ``skewness``, ``kurtosis``
            (dimensionless).

        Raises
        ------
        ValueError
            If a channel is unknown, ``channels`` is empty or ``window`` is invalid.
        """
        import pandas as pd

        from gearcore.analysis import signal

        names = self._names(channels)
        s = self.window(window)
        rows = []
        for c in names:
            m = signal.moments(self._data[c][s]).as_dict()
            m["count"] = int(m["count"])
            rows.append({"channel": c, "unit": self._units[c], **m})
        return pd.DataFrame(rows).set_index("channel")

    # -- the shaft reference --------------------------------------------------------------
    def pulse_times(self) -> np.ndarray:
        """Tacho pulse times, s (between samples by linear interpolation of the edge).

        Returns
        -------
        numpy.ndarray, shape (m,)
            Times of the m >= 2 rising crossings of the tacho's mid level, s, increasing
            (computed once, then cached).

        Raises
        ------
        ValueError
            If the recording has no tacho channel, or it is constant or has fewer than 2
            pulses.
        """
        if self._tacho is None:
            raise ValueError("this recording has no tacho channel (give tacho= when reading)")
        if self._pulses is None:
            from gearcore.analysis import tsa

            train = self._data[self._tacho]
            if float(train.max()) == float(train.min()):
                raise ValueError(
                    f"tacho channel {self._tacho!r} is constant ({float(train[0])!r}): no pulses"
                )
            pulses = tsa._pulse_times(train, self.t)
            if pulses.size < 2:
                raise ValueError(
                    f"tacho channel {self._tacho!r} has {pulses.size} pulse(s); "
                    "at least 2 are needed for a shaft speed"
                )
            self._pulses = pulses
        return self._pulses

    def shaft_angle(self) -> np.ndarray:
        """Shaft angle at each sample, rad: from the encoder channel (unwrapped), or a
        cubic spline through the tacho pulses (NaN before the first and after the last
        pulse, where it is not known).

        Returns
        -------
        numpy.ndarray, shape (n,)
            Read-only, rad, one per sample of :attr:`t`. From a tacho, pulse k is at
            ``2 pi k / pulses_per_rev`` (the first pulse is angle 0).

        Raises
        ------
        ValueError
            If the recording has no shaft reference, or the encoder angle does not
            increase after unwrapping (or the tacho has fewer than 2 pulses).
        """
        if self._theta is not None:
            return self._theta
        if self._angle_name is not None:
            theta = np.unwrap(self._data[self._angle_name])
            if np.any(np.diff(theta) <= 0.0):
                i = int(np.flatnonzero(np.diff(theta) <= 0.0)[0])
                raise ValueError(
                    f"angle channel {self._angle_name!r} must increase (after "
                    f"unwrapping), got {float(theta[i])!r} then "
                    f"{float(theta[i + 1])!r} rad at samples {i}, {i + 1}"
                )
        elif self._tacho is not None:
            import scipy.interpolate

            pulses = self.pulse_times()
            pulse_angle = _TWO_PI * np.arange(pulses.size) / self._ppr
            spline = scipy.interpolate.CubicSpline(pulses, pulse_angle)
            t = self.t
            inside = (t >= pulses[0]) & (t <= pulses[-1])
            theta = np.full(self._n, np.nan)
            theta[inside] = spline(t[inside])
        else:
            raise ValueError(
                "this recording has no shaft reference (give tacho= or angle= when reading)"
            )
        theta.setflags(write=False)
        self._theta = theta
        return theta

    def shaft_speed(self) -> np.ndarray:
        """Shaft speed at each sample, rad/s (the derivative of :meth:`shaft_angle`;
        NaN where the angle is not known).

        Returns
        -------
        numpy.ndarray, shape (n,)
            rad/s, one per sample of :attr:`t`: second-order central differences of the
            angle in time (``numpy.gradient``), one-sided at the ends of the known angle.

        Raises
        ------
        ValueError
            As :meth:`shaft_angle`.
        """
        theta = self.shaft_angle()
        speed = np.full(self._n, np.nan)
        ok = np.isfinite(theta)
        if ok.sum() >= 2:
            speed[ok] = np.gradient(theta[ok], self.t[ok])
        return speed

    def mean_speed(self, *, window: Sequence[float] | None = None) -> float:
        """Mean shaft speed over ``window``, rad/s (angle turned / time).

        Parameters
        ----------
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`). Only its
            samples with a known shaft angle count.

        Returns
        -------
        float
            ``(theta_last - theta_first) / (t_last - t_first)``, rad/s, over the
            window's samples with a known angle.

        Raises
        ------
        ValueError
            If the recording has no shaft reference, ``window`` is invalid, or the angle
            is known at fewer than 4 of its samples.
        """
        theta, t = self._angle_samples(window)
        return float((theta[-1] - theta[0]) / (t[-1] - t[0]))

    def _angle_samples(self, window) -> tuple[np.ndarray, np.ndarray]:
        s = self.window(window)
        theta = self.shaft_angle()[s]
        t = self.t[s]
        ok = np.isfinite(theta)
        if ok.sum() < 4:
            raise ValueError(
                "the shaft angle is known at fewer than 4 samples of the window "
                "(tacho pulses outside it)"
            )
        return theta[ok], t[ok]

    # -- spectra --------------------------------------------------------------------------
    def spectrum(
        self, channel: str, *, window: Sequence[float] | None = None, taper: Any = "hann"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Amplitude spectrum (:func:`gearcore.analysis.spectrum.amplitude_spectrum`, mean removed)
        of a channel over ``window``: (frequency Hz, amplitude in the channel's unit).

        Parameters
        ----------
        channel : str
            Channel name.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).
        taper : str, tuple or array_like, default "hann"
            The spectral window: anything ``scipy.signal.get_window`` accepts, or its
            samples (one per sample of ``window``); "boxcar" for none.

        Returns
        -------
        freq : numpy.ndarray, shape (m // 2 + 1,)
            Bin frequencies, Hz, for the m samples of ``window`` (resolution fs / m).
        amp : numpy.ndarray, shape (m // 2 + 1,)
            Amplitudes (peak, window gain corrected), in the channel's unit.

        Raises
        ------
        ValueError
            If ``channel`` is unknown, ``window`` is invalid or ``taper`` is not a window.
        """
        from gearcore.analysis import spectrum

        x = self[channel][self.window(window)]
        return spectrum.amplitude_spectrum(x - np.mean(x), self._fs, taper)

    def order_spectrum(
        self,
        channel: str,
        *,
        window: Sequence[float] | None = None,
        samples_per_rev: int | None = None,
        taper: Any = "hann",
    ) -> tuple[np.ndarray, np.ndarray]:
        """Order spectrum of a channel: the samples resampled in shaft angle over the
        whole revolutions of ``window`` (cubic spline), then
        :func:`gearcore.analysis.spectrum.order_spectrum`. Orders are in cycles per revolution of
        the reference shaft; the resolution is 1 / revolutions.

        Returns (orders, amplitude in the channel's unit). ``samples_per_rev`` defaults to
        the smallest power of two holding the densest revolution's samples (no decimation).

        Parameters
        ----------
        channel : str
            Channel name.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`); only its
            whole revolutions with a known shaft angle are used.
        samples_per_rev : int, optional
            Angle samples N per revolution of the resampled signal (>= 4); default as
            above (at least 8).
        taper : str, tuple or array_like, default "hann"
            The spectral window, as in :meth:`spectrum` (over the M * N resampled
            samples).

        Returns
        -------
        orders : numpy.ndarray, shape (M * N // 2 + 1,)
            Bin orders, cycles per revolution, in steps of 1 / M for M whole revolutions.
        amp : numpy.ndarray, shape (M * N // 2 + 1,)
            Amplitudes (peak), in the channel's unit.

        Raises
        ------
        ValueError
            If the recording has no shaft reference, ``channel`` is unknown, ``window`` is
            invalid, the angle is known at fewer than 4 of its samples, it covers no whole
            revolution, or ``samples_per_rev`` is not an integer >= 4.
        """
        from gearcore.analysis import spectrum

        grid, resampled, n_per_rev, _ = self._resample_in_angle(channel, window, samples_per_rev)
        x = resampled - np.mean(resampled)
        return spectrum.order_spectrum(x, n_per_rev, taper)

    def _resample_in_angle(self, channel, window, samples_per_rev):
        import scipy.interpolate

        s = self.window(window)
        x = self[channel][s]
        theta = self.shaft_angle()[s]
        ok = np.isfinite(theta)
        x, theta = x[ok], theta[ok]
        if theta.size < 4:
            raise ValueError("the shaft angle is known at fewer than 4 samples of the window")
        start, revs = _whole_revolutions(theta)
        if samples_per_rev is None:
            bounds = np.searchsorted(theta, start + _TWO_PI * np.arange(revs + 1))
            most = int(np.max(np.diff(bounds)))
            n_per_rev = 1 << max(3, math.ceil(math.log2(max(most, 1))))
        else:
            n_per_rev = _count(samples_per_rev, "samples_per_rev", 4)
        grid = start + _TWO_PI / n_per_rev * np.arange(revs * n_per_rev)
        resampled = scipy.interpolate.CubicSpline(theta, x)(grid)
        return grid, resampled, n_per_rev, revs

    def synchronous_average(
        self,
        channel: str,
        *,
        window: Sequence[float] | None = None,
        samples_per_rev: int | None = None,
        revolutions: int | None = None,
        method: str = "cubic",
    ):
        """Time-synchronous average of a channel over the whole shaft revolutions of
        ``window``: :func:`gearcore.analysis.tsa.synchronous_average` with the tacho pulses (or
        the encoder angle). Returns a :class:`gearcore.analysis.tsa.SynchronousAverage`.

        Parameters
        ----------
        channel : str
            Channel name.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`). With a
            tacho the average starts at the window's first once-per-revolution pulse
            (pulse index a multiple of ``pulses_per_rev``), so averages over different
            windows share the angle origin; with an encoder, at the first multiple of
            2 pi of the angle.
        samples_per_rev : int, optional
            Samples N per revolution of the average; default the smallest power of two
            without decimation (:func:`gearcore.analysis.tsa.synchronous_average`).
        revolutions : int, optional
            Average the first M whole revolutions; default all in the window.
        method : {"cubic", "linear"}, default "cubic"
            Interpolation in shaft angle.

        Returns
        -------
        gearcore.analysis.tsa.SynchronousAverage
            ``signal`` shape (N,) in the channel's unit, the angle grid (rad), M, N, the
            start angle (rad) and the mean shaft frequency (Hz).

        Raises
        ------
        ValueError
            If the recording has no shaft reference, ``channel`` is unknown, ``window`` is
            invalid, or :func:`gearcore.analysis.tsa.synchronous_average` refuses the rest (fewer
            whole revolutions than one or than ``revolutions``, an unknown ``method``, ...).
        """
        from gearcore.analysis import tsa

        s = self.window(window)
        x = self[channel][s]
        if self._tacho is not None:
            # Start at a once-per-revolution pulse (index a multiple of pulses_per_rev), so
            # averages over different windows share the angle origin of the first pulse.
            pulses = self.pulse_times()
            first = int(np.searchsorted(pulses, self.t[s][0]))
            first += (-first) % self._ppr
            return tsa.synchronous_average(
                x,
                t=self.t[s],
                tacho=pulses[first:],
                pulses_per_rev=self._ppr,
                samples_per_rev=samples_per_rev,
                revolutions=revolutions,
                method=method,
            )
        return tsa.synchronous_average(
            x,
            fs=self._fs,
            angle=self.shaft_angle()[s],
            samples_per_rev=samples_per_rev,
            revolutions=revolutions,
            method=method,
        )

    def condition_indicators(
        self,
        channel: str,
        teeth: int,
        *,
        window: Sequence[float] | None = None,
        samples_per_rev: int | None = None,
        **options,
    ) -> dict[str, Any]:
        """Gear condition indicators of a channel
        (:func:`~gearcore.analysis.indicators.condition_indicators` on its TSA, with the raw
        samples for rms, crest factor and kurtosis); ``teeth`` of the gear on the reference
        shaft; ``options`` go to the indicator function.

        Parameters
        ----------
        channel : str
            Channel name.
        teeth : int
            Teeth z of the gear on the reference shaft (its mesh is order z).
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`): the TSA's
            revolutions and the raw samples.
        samples_per_rev : int, optional
            Of the TSA (:meth:`synchronous_average`).
        **options
            ``history``, ``baseline``, ``envelope_history``, ``shaft_harmonics``,
            ``mesh_harmonics``, ``sidebands``, ``half_width``, ``as_frame`` of
            :func:`gearcore.analysis.indicators.condition_indicators`.

        Returns
        -------
        dict or pandas.DataFrame
            As :func:`gearcore.analysis.indicators.condition_indicators`: ``rms`` (channel unit U),
            ``crest_factor``, ``kurtosis``, ``fm0``, ``fm4``, ``m6a``, ``m8a``, ``na4``,
            ``na4_star``, ``nb4``, ``energy_ratio``, ``sideband_level_factor``
            (dimensionless), ``sideband_index`` (U), ``residual_variance`` and
            ``envelope_variance`` (U²); a one-row DataFrame with ``as_frame=True``.

        Raises
        ------
        ValueError
            As :meth:`synchronous_average`, or an invalid ``teeth`` or option value.
        """
        from gearcore.analysis import indicators

        avg = self.synchronous_average(channel, window=window, samples_per_rev=samples_per_rev)
        raw = self[channel][self.window(window)]
        return indicators.condition_indicators(avg, teeth, raw=raw, **options)

    def indicator_table(
        self,
        channels: str | Sequence[str] | None = None,
        *,
        teeth: int,
        window: Sequence[float] | None = None,
        **options,
    ):
        """:meth:`condition_indicators` of every channel: a DataFrame indexed by channel.

        Parameters
        ----------
        channels : str or sequence of str, optional
            Channels (default: :attr:`signals`, every channel but the shaft reference).
        teeth : int
            Teeth z of the gear on the reference shaft.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).
        **options
            Passed to :meth:`condition_indicators` (``samples_per_rev`` and the
            indicator options; ``as_frame`` is implied).

        Returns
        -------
        pandas.DataFrame
            A row per channel (index ``channel``), a column per indicator, units as
            :meth:`condition_indicators`.

        Raises
        ------
        ValueError
            If a channel is unknown or ``channels`` is empty, or as
            :meth:`condition_indicators`.
        """
        import pandas as pd

        names = self._names(channels)
        options.pop("as_frame", None)  # the table is the frame
        rows = [
            {"channel": c, **self.condition_indicators(c, teeth, window=window, **options)}
            for c in names
        ]
        return pd.DataFrame(rows).set_index("channel")

    # -- harmonics and isolation ----------------------------------------------------------
    def harmonic_amplitudes(
        self,
        channel: str,
        *,
        orders: Sequence[float] | None = None,
        frequencies: Sequence[float] | None = None,
        window: Sequence[float] | None = None,
    ) -> np.ndarray:
        """Amplitudes of a channel's components at shaft ``orders`` (a joint least-squares
        fit in the shaft angle over the window's whole revolutions) or at ``frequencies`` in Hz
        (:func:`gearcore.results.metrics.harmonic_amplitude` each), in the channel's unit.

        Give every strong order of the signal: at varying speed the orders are not
        orthogonal over the window, so an order fitted alone picks up the others' leakage.

        Parameters
        ----------
        channel : str
            Channel name.
        orders : float or sequence of float, optional
            Shaft orders (cycles per revolution, > 0, need not be integers), fitted
            jointly; needs a shaft reference. Give ``orders`` or ``frequencies``.
        frequencies : float or sequence of float, optional
            Frequencies, Hz (> 0), each fitted alone in time.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`). Orders use
            only its whole revolutions with a known shaft angle.

        Returns
        -------
        numpy.ndarray, shape (k,)
            Amplitude (peak) of each of the k orders or frequencies, in the channel's
            unit.

        Raises
        ------
        ValueError
            If both or neither of ``orders`` and ``frequencies`` are given, one is not
            positive and finite, ``channel`` is unknown, ``window`` is invalid or holds
            fewer than 4 samples (frequencies); for orders, if the recording has no shaft
            reference, the window covers no whole revolution, or has too few samples with
            a known angle for the fit (fewer than 2 k + 2).
        """
        from gearcore.results import metrics

        if (orders is None) == (frequencies is None):
            raise ValueError(
                "give orders (of the shaft, needs a tacho or angle) or frequencies (Hz), not both"
            )
        s = self.window(window)
        if frequencies is not None:
            freqs = [_checks.positive(f, "frequencies") for f in np.atleast_1d(frequencies)]
            return np.array(
                [metrics.harmonic_amplitude(self.t[s], self[channel][s], f) for f in freqs]
            )
        assert orders is not None  # exactly one of orders and frequencies (checked above)
        ks = np.array([_checks.positive(k, "orders") for k in np.atleast_1d(orders)])
        theta = self.shaft_angle()[s]
        x = self[channel][s]
        ok = np.isfinite(theta)
        theta, x = theta[ok], x[ok]
        if theta.size < 4:
            raise ValueError("the shaft angle is known at fewer than 4 samples of the window")
        # Whole revolutions only: integer orders are then orthogonal at constant speed,
        # and a tacho and an encoder of the same run fit the same revolutions.
        start, revs = _whole_revolutions(theta)
        keep = (theta >= start) & (theta < start + _TWO_PI * revs)
        theta, x = theta[keep], x[keep]
        if theta.size < 2 * ks.size + 2:
            raise ValueError(
                f"{theta.size} samples with a known shaft angle cannot fit {ks.size} orders"
            )
        phase = np.outer(theta - theta.mean(), ks)  # centred: conditioning
        basis = np.column_stack([np.cos(phase), np.sin(phase), np.ones_like(theta)])
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        return np.hypot(coef[: ks.size], coef[ks.size : 2 * ks.size])

    def harmonic_amplitude(
        self,
        channel: str,
        *,
        order: float | None = None,
        frequency: float | None = None,
        window: Sequence[float] | None = None,
    ) -> float:
        """Amplitude of one component (an ``order`` or a ``frequency`` in Hz), see
        :meth:`harmonic_amplitudes`.

        Parameters
        ----------
        channel : str
            Channel name.
        order : float, optional
            Shaft order, cycles per revolution (> 0). Give ``order`` or ``frequency``.
        frequency : float, optional
            Frequency, Hz (> 0).
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).

        Returns
        -------
        float
            The component's amplitude (peak), in the channel's unit. An order fitted
            alone picks up the leakage of other strong orders at varying speed.

        Raises
        ------
        ValueError
            As :meth:`harmonic_amplitudes`.
        """
        return float(
            self.harmonic_amplitudes(
                channel,
                orders=None if order is None else [order],
                frequencies=None if frequency is None else [frequency],
                window=window,
            )[0]
        )

    def harmonics(
        self,
        channels: str | Sequence[str] | None = None,
        *,
        orders: Sequence[float] | None = None,
        frequencies: Sequence[float] | None = None,
        window: Sequence[float] | None = None,
    ):
        """Harmonic amplitudes as a DataFrame: a row per channel, a column per order
        (``"order 2"``) or frequency (``"26.7 Hz"``), in the channels' units.

        Parameters
        ----------
        channels : str or sequence of str, optional
            Channels (default: :attr:`signals`, every channel but the shaft reference).
        orders : float or sequence of float, optional
            Shaft orders, cycles per revolution; give ``orders`` or ``frequencies``.
        frequencies : float or sequence of float, optional
            Frequencies, Hz.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).

        Returns
        -------
        pandas.DataFrame
            Indexed by ``channel``; column ``unit``, then one per order or frequency
            holding the amplitudes (peak, :meth:`harmonic_amplitudes`) in that unit.

        Raises
        ------
        ValueError
            If a channel is unknown or ``channels`` is empty, or as
            :meth:`harmonic_amplitudes`.
        """
        import pandas as pd

        names = self._names(channels)
        asked = orders if orders is not None else frequencies
        unit = "order {:g}" if orders is not None else "{:g} Hz"
        keys = [unit.format(k) for k in np.atleast_1d(np.asarray(asked, dtype=float))]
        rows = {
            c: self.harmonic_amplitudes(c, orders=orders, frequencies=frequencies, window=window)
            for c in names
        }
        frame = pd.DataFrame.from_dict(rows, orient="index", columns=keys)
        frame.index.name = "channel"
        frame.insert(0, "unit", [self._units[c] for c in names])
        return frame

    def isolation(
        self,
        source: str,
        target: str,
        *,
        orders: Sequence[float] | None = None,
        frequencies: Sequence[float] | None = None,
        window: Sequence[float] | None = None,
    ):
        """Vibration isolation in % from ``source`` to ``target`` at each order or
        frequency: ``100 (1 - A_target / A_source)`` (as :func:`gearcore.results.metrics.isolation`;
        100 % perfect isolation, negative values amplification). A float for a scalar
        order/frequency, else an array. NaN with a RuntimeWarning where the source has no
        such component (amplitude below 1e-9 of its RMS).

        Parameters
        ----------
        source, target : str
            Channels before and after the isolating element (same unit).
        orders : float or sequence of float, optional
            Shaft orders, cycles per revolution; give ``orders`` or ``frequencies``
            (:meth:`harmonic_amplitudes`).
        frequencies : float or sequence of float, optional
            Frequencies, Hz.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).

        Returns
        -------
        float or numpy.ndarray, shape (k,)
            Isolation, %, per order or frequency; a float when a single scalar order or
            frequency is given.

        Raises
        ------
        ValueError
            As :meth:`harmonic_amplitudes`, for either channel.

        Warns
        -----
        RuntimeWarning
            Where ``source`` has no component at a requested order or frequency.
        """
        scalar = np.ndim(np.asarray(orders if orders is not None else frequencies)) == 0
        a_in = self.harmonic_amplitudes(
            source, orders=orders, frequencies=frequencies, window=window
        )
        a_out = self.harmonic_amplitudes(
            target, orders=orders, frequencies=frequencies, window=window
        )
        out, weak = _isolation_percent(a_in, a_out, self[source][self.window(window)])
        if np.any(weak):
            warnings.warn(
                f"isolation: {source!r} has no component at some of the requested "
                "orders/frequencies; those results are NaN",
                RuntimeWarning,
                stacklevel=2,
            )
        return float(out[0]) if scalar else out

    # -- rattle ---------------------------------------------------------------------------
    def rattle(
        self,
        driving_gear: str,
        *,
        inertia: float,
        drag_torque: float,
        radii: tuple[float, float] = (1.0, 1.0),
        loose_gear: str | None = None,
        reference: str | None = None,
        window: Sequence[float] | None = None,
    ) -> MeasuredRattle:
        """Rattle criteria from angular accelerations (rad/s²), as
        :func:`~gearcore.results.metrics.rattle`.

        Parameters
        ----------
        driving_gear : str
            Channel of the driving gear's angular acceleration theta3'', rad/s² (a
            tangential accelerometer at radius r reads r theta'': scale it by 1/r).
        inertia : float
            I4 of the loose gear, kg m².
        drag_torque : float
            T_d4 on the loose gear, N m.
        radii : (R3, R4), m
            Pitch radii of the driving and the loose gear (only their ratio counts).
        loose_gear, reference : str, optional
            Channels for the rattle index RMS(loose) / RMS(reference).
        window : (t_from, t_to), optional
            Samples used, s (default: every sample; see :meth:`window`).

        Returns
        -------
        MeasuredRattle
            ``beta_rms``, ``l_beta`` (dB), ``rattle_index`` (NaN without ``loose_gear``),
            ``drag_torque`` (N m), ``threshold_acceleration`` (rad/s², the driving-gear
            acceleration at beta = 1), the window (s) and beta(t) at its samples.

        Raises
        ------
        ValueError
            If a channel is unknown or its unit is neither "" nor an angular acceleration
            (rad/s²), ``inertia`` or ``drag_torque`` is not positive and finite,
            ``radii`` is not a pair of positive numbers, only one of ``loose_gear`` and
            ``reference`` is given, or ``window`` is invalid.
        """
        for c in (driving_gear, loose_gear, reference):
            unit = self._units[self._name(c)] if c is not None else ""
            if unit not in _ANGULAR_ACCELERATION:
                raise ValueError(
                    f"rattle: channel {c!r} is in {unit!r}, not an angular "
                    "acceleration (rad/s²): divide a tangential acceleration by "
                    "its radius first"
                )
        i4 = _checks.positive(inertia, "inertia")
        td = _checks.positive(drag_torque, "drag_torque")
        try:
            pair = list(radii)
        except TypeError:
            pair = []
        if len(pair) != 2:
            raise ValueError(f"radii must be a pair (R3, R4) in m, got {radii!r}")
        r3, r4 = (_checks.positive(r, "radii") for r in pair)
        s = self.window(window)
        t = self.t[s]
        gain = _core.rattle_gain(i4, r3, td, r4)
        beta = gain * self[driving_gear][s]
        beta_rms = self.rms(driving_gear, window=window) * gain
        if (loose_gear is None) != (reference is None):
            raise ValueError("give both loose_gear and reference for the rattle index, or neither")
        ri = math.nan
        if loose_gear is not None and reference is not None:
            ref = self.rms(reference, window=window)
            ri = _core.rattle_index(self.rms(loose_gear, window=window), ref)
        l_beta = _core.rattle_level(beta_rms)
        return MeasuredRattle(
            beta_rms=beta_rms,
            l_beta=l_beta,
            rattle_index=ri,
            drag_torque=td,
            threshold_acceleration=1.0 / gain,
            window=(float(t[0]), float(t[-1])),
            t=t,
            beta=beta,
        )

    # -- plots ----------------------------------------------------------------------------
    def plot_time(
        self,
        channels: str | Sequence[str] | None = None,
        *,
        t_range: tuple[float, float] | None = None,
        ax=None,
    ):
        """Time traces of channels. Returns the matplotlib Figure.

        Parameters
        ----------
        channels : str or sequence of str, optional
            Channels to draw (default: :attr:`signals`, every channel but the shaft
            reference).
        t_range : (float, float), optional
            Draw only the samples with ``t_from <= t <= t_to``, s (default: all).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes (time in s, the signals in their units).

        Raises
        ------
        ValueError
            If a channel is unknown or ``channels`` is empty.
        """
        from gearcore.plotting.signals import plot_traces

        names = self._names(channels)
        if t_range is not None:
            try:
                lo, hi = (float(v) for v in t_range)
            except (TypeError, ValueError):
                raise ValueError(f"t_range must be (t_from, t_to) in s, got {t_range!r}") from None
            if not lo < hi:
                raise ValueError(f"t_range must have t_from < t_to, got {t_range!r}")
        t = self.t
        mask = slice(None) if t_range is None else (t >= lo) & (t <= hi)
        series = {c: self._data[c][mask] for c in names}
        return plot_traces(
            t[mask], series, ylabel=f"signal [{self._unit_label(names)}]", ax=ax, lw=0.8
        )

    def plot_spectrum(
        self,
        channels: str | Sequence[str] | None = None,
        *,
        window: Sequence[float] | None = None,
        orders: Sequence[float] = (),
        speed: float | None = None,
        log: bool = True,
        fmax: float | None = None,
        ax=None,
    ):
        """Amplitude spectra (Hann, amplitude-correct) over ``window`` with ``orders``
        marked at multiples of ``speed`` (rad/s; default the mean shaft speed). As
        :meth:`gearcore.Solution.plot_spectrum`. Returns the Figure.

        Parameters
        ----------
        channels : str or sequence of str, optional
            Channels to draw (default: :attr:`signals`, every channel but the shaft
            reference).
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).
        orders : sequence of float, default ()
            Orders to mark, as multiples of ``speed``.
        speed : float, optional
            Reference speed of the orders, rad/s; default :meth:`mean_speed` over
            ``window`` (needs a shaft reference).
        log : bool, default True
            Logarithmic amplitude axis.
        fmax : float, optional
            Top of the frequency axis, Hz (default: the Nyquist frequency fs / 2).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes (frequency in Hz, amplitude in the channels'
            units).

        Raises
        ------
        ValueError
            If a channel is unknown, ``channels`` is empty, ``window`` is invalid, or
            ``orders`` come without a positive ``speed`` (or a shaft reference to
            compute one).
        """
        from gearcore.plotting.signals import plot_spectra

        names = self._names(channels)
        if orders and speed is None:
            speed = self.mean_speed(window=window)
        if orders and not (speed and speed > 0):
            raise ValueError("plot_spectrum: orders need a positive speed (rad/s)")
        return plot_spectra(
            {c: self.spectrum(c, window=window) for c in names},
            xlabel="frequency [Hz]",
            ylabel=f"amplitude [{self._unit_label(names)}]",
            xmax=fmax if fmax else self._fs / 2,
            log=log,
            marks=orders,
            mark_scale=speed / _TWO_PI if orders and speed else 1.0,
            ax=ax,
        )

    def plot_order_spectrum(
        self,
        channels: str | Sequence[str] | None = None,
        *,
        window: Sequence[float] | None = None,
        max_order: float | None = None,
        orders: Sequence[float] = (),
        log: bool = True,
        ax=None,
    ):
        """Order spectra (:meth:`order_spectrum`) with ``orders`` marked. Returns the Figure.

        Parameters
        ----------
        channels : str or sequence of str, optional
            Channels to draw (default: :attr:`signals`, every channel but the shaft
            reference).
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).
        max_order : float, optional
            Top of the order axis, cycles per revolution (default: the highest order
            computed).
        orders : sequence of float, default ()
            Orders to mark, cycles per revolution.
        log : bool, default True
            Logarithmic amplitude axis.
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes (order in cycles per revolution, amplitude in
            the channels' units).

        Raises
        ------
        ValueError
            As :meth:`order_spectrum`, or a channel is unknown or ``channels`` is empty.
        """
        from gearcore.plotting.signals import plot_spectra

        names = self._names(channels)
        spectra = {c: self.order_spectrum(c, window=window) for c in names}
        top = max(float(o[-1]) for o, _ in spectra.values())
        return plot_spectra(
            spectra,
            xlabel="order [cycles per revolution]",
            ylabel=f"amplitude [{self._unit_label(names)}]",
            xmax=max_order if max_order else top,
            log=log,
            marks=orders,
            ax=ax,
        )

    def plot_spectrogram(
        self, channel: str, *, segment: float | None = None, fmax: float | None = None, ax=None
    ):
        """Spectrogram of a channel (amplitude in dB over time and frequency; Hann segments
        of ``segment`` s, default a sixteenth of the recording, half overlapping), as
        :meth:`gearcore.Solution.plot_spectrogram`: for run-ups. Returns the Figure.

        Parameters
        ----------
        channel : str
            Channel name; its mean is removed.
        segment : float, optional
            Length of each Hann-windowed segment, s (> 0; default a sixteenth of the
            recording; at least 16 samples, at most the recording).
        fmax : float, optional
            Top of the frequency axis, Hz (default: the Nyquist frequency fs / 2).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes (time in s, frequency in Hz) and the colour bar
            (dB re 1 of the channel's unit, 80 dB range below the maximum).

        Raises
        ------
        ValueError
            If ``channel`` is unknown or ``segment`` is not positive and finite.
        """
        from gearcore.plotting.signals import plot_spectrogram

        x = self[channel]
        seg = self.duration / 16 if segment is None else _checks.positive(segment, "segment")
        return plot_spectrogram(
            x,
            self._fs,
            self._t0,
            segment_samples=max(16, min(int(round(seg * self._fs)), x.size)),
            unit=self._units[channel] or "unit",
            fmax=fmax,
            ax=ax,
        )

    def plot_tsa(self, channel: str, *, window: Sequence[float] | None = None, ax=None):
        """The time-synchronous average of a channel over one revolution. Returns the Figure.

        Parameters
        ----------
        channel : str
            Channel name.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: every sample; see :meth:`window`).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes (shaft angle in deg, the TSA in the channel's
            unit).

        Raises
        ------
        ValueError
            As :meth:`synchronous_average`.
        """
        from gearcore.plotting.signals import plot_synchronous_average

        avg = self.synchronous_average(channel, window=window)
        return plot_synchronous_average(
            avg, label=channel, ylabel=f"TSA [{self._units[channel] or '-'}]", ax=ax
        )

    # -- internals ------------------------------------------------------------------------
    def _name(self, channel: Any) -> str:
        if isinstance(channel, str) and channel in self._data:
            return channel
        raise ValueError(f"unknown channel {channel!r} (channels: {self.channels})")

    def _names(self, selection) -> list[str]:
        if selection is None:
            return self.signals
        names = [selection] if isinstance(selection, str) else list(selection)
        if not names:
            raise ValueError("give at least one channel")
        return [self._name(c) for c in names]

    def _unit_label(self, names: Sequence[str]) -> str:
        return ", ".join(sorted({self._units[c] or "-" for c in names}))


def _whole_revolutions(theta: np.ndarray) -> tuple[float, int]:
    """(start angle, count) of the whole revolutions in an increasing angle, rad: from
    the first multiple of 2 pi reached (a tacho's first pulse is angle 0)."""
    start = _TWO_PI * math.ceil(theta[0] / _TWO_PI - 1e-9)
    revs = math.floor((theta[-1] - start) / _TWO_PI + 1e-9)
    if revs < 1:
        raise ValueError(
            f"the window covers no whole shaft revolution (angle "
            f"{theta[0]:.6g} .. {theta[-1]:.6g} rad)"
        )
    return start, revs


# -- comparison ---------------------------------------------------------------------------


def _as_series(values: Any, what: str):
    import pandas as pd

    if isinstance(values, pd.DataFrame):
        if len(values) != 1:
            raise ValueError(
                f"{what}: a DataFrame must have one row to compare as numbers, got "
                f"{len(values)} (pass frame.loc[row])"
            )
        values = values.iloc[0]
    if hasattr(values, "as_dict"):
        values = values.as_dict()
    if isinstance(values, Mapping):
        values = pd.Series(dict(values), dtype=object)
    if not isinstance(values, pd.Series):
        raise ValueError(
            f"{what} must be a mapping, a Series, a one-row DataFrame or an "
            f"object with as_dict(), got {type(values).__name__}"
        )
    return pd.to_numeric(values, errors="coerce").astype(float)


def comparison_table(
    simulated: Any, measured: Any, *, labels: tuple[str, str] = ("simulated", "measured")
):
    """Simulated vs measured numbers, one row per quantity both have.

    Parameters
    ----------
    simulated, measured : mapping, Series, one-row DataFrame or metrics object
        Named numbers, e.g. ``rec.condition_indicators(...)``, a row of
        ``rec.statistics()``, :class:`gearcore.results.metrics.RattleMetrics` or
        :class:`MeasuredRattle`. Non-numeric entries are dropped.
    labels : (str, str)
        Column names of the two.

    Returns
    -------
    pandas.DataFrame
        Columns ``labels[0]``, ``labels[1]``, ``difference`` (measured - simulated) and
        ``ratio`` (measured / simulated; NaN where the simulated value is 0), indexed by
        quantity in the order of ``simulated``. Values keep the units of the inputs;
        ``ratio`` is dimensionless.

    Raises
    ------
    ValueError
        If an input is none of the accepted kinds, a DataFrame has other than one row,
        or the two have no quantity in common.
    """
    import pandas as pd

    sim = _as_series(simulated, "simulated")
    meas = _as_series(measured, "measured")
    common = [
        k for k in sim.index if k in meas.index and not (math.isnan(sim[k]) and math.isnan(meas[k]))
    ]
    if not common:
        raise ValueError(
            f"simulated and measured have no quantity in common (simulated: "
            f"{list(sim.index)}, measured: {list(meas.index)})"
        )
    a, b = sim[common].to_numpy(), meas[common].to_numpy()
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(a != 0, b / np.where(a != 0, a, 1.0), np.nan)
    out = pd.DataFrame(
        {labels[0]: a, labels[1]: b, "difference": b - a, "ratio": ratio},
        index=pd.Index(common, name="quantity"),
    )
    return out


def to_markdown(frame, *, digits: int = 6) -> str:
    """A DataFrame as a Markdown table (numbers to ``digits`` significant digits), without
    the optional ``tabulate`` package.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table; its index becomes the first column (headed by the index name).
    digits : int, default 6
        Significant digits of float cells, 1..17 (other cells as ``str``).

    Returns
    -------
    str
        A header row, a separator row and a row per row of ``frame``, each line ending in
        a newline.
    """
    if (
        isinstance(digits, bool)
        or not isinstance(digits, (int, np.integer))
        or not 1 <= digits <= 17
    ):
        raise ValueError(f"digits must be an integer in 1..17, got {digits!r}")

    def cell(v):
        if isinstance(v, (float, np.floating)):
            return f"{float(v):.{digits}g}"
        return str(v)

    head = [str(frame.index.name or "")] + [str(c) for c in frame.columns]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for idx, row in frame.iterrows():
        lines.append("| " + " | ".join([cell(idx)] + [cell(v) for v in row]) + " |")
    return "\n".join(lines) + "\n"


def read_recording(path: str | Path, **options: Any) -> Recording:
    """A recording from a CSV/TXT, WAV or NPZ file, by its suffix
    (:func:`gearcore.io.recording_files.read_recording`).

    Parameters
    ----------
    path : str or Path
        The file; its suffix (any case) picks the reader.
    **options
        Keyword arguments of that reader (``channels``, ``fs``, ``tacho``, ``units``, ...).

    Returns
    -------
    Recording
        The recording, in SI units.

    Raises
    ------
    ValueError
        If the suffix is none of .csv, .txt, .wav, .npz, an option does not apply to that
        format, the file cannot be read, or :class:`Recording` refuses what it holds; the
        message names the file.
    """
    return Recording.from_data(recording_io.read_recording(path, **options))
