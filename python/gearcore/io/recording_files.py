"""Reading and writing measured recordings: CSV, WAV and NPZ, with unit scaling.

Every reader returns a :class:`RecordingData`: the arguments of a
:class:`gearcore.Recording` (uniformly sampled channels in SI units), which
:func:`gearcore.read_recording` and ``Recording.from_csv``/``from_wav``/``from_npz`` build.
This module knows the formats, not the class. The choices, stated once:

* **Channels** are chosen by name or by 0-based column index (``channels=["acc", 2]``);
  the time column and the tacho/encoder channel are chosen the same way.
* **Timing**: a sampling rate ``fs`` (Hz) or a time column (s). A time column must be
  uniform: every time within 1 % of a step of the grid ``t0 + i dt`` (``dt`` the mean
  step), which rounded times pass and a dropped sample fails. The analyses (spectra,
  filters) assume uniform sampling, so a non-uniform column is an error rather than a
  silent resampling.
* **Scaling**: ``physical = raw / sensitivity``, then the unit is converted to SI.
  ``sensitivity={"acc": "100 mV/g"}`` means the raw samples are in mV and 100 mV is 1 g;
  ``units={"acc": "g"}`` says a channel is in g. Known non-SI units (:data:`TO_SI`) are
  converted (g → m/s², rpm → rad/s, deg → rad, mm/s → m/s, ...); other unit names are
  kept as they are.
* **WAV** integer PCM is scaled to [-1, 1) full scale (int16 / 2^15, int32 and 24-bit
  / 2^31, uint8 (x - 128) / 2^7), then ``full_scale`` (the physical value of digital full
  scale, per channel) or the sensitivity applies. WAV has no channel names or units:
  give ``names=`` and ``units=``.
* **NPZ**: one array per channel plus ``fs`` (or a time array ``t``); files written by
  :meth:`gearcore.Recording.to_npz` also carry units, tacho and metadata as JSON.
  Read with ``allow_pickle=False``: nothing in the file is executed.
"""

from __future__ import annotations

import contextlib
import inspect
import json
import math
import re
import struct
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from gearcore import _checks, limits

__all__ = [
    "TO_SI",
    "RecordingData",
    "read_csv",
    "read_npz",
    "read_recording",
    "read_wav",
    "write_csv",
    "write_npz",
    "write_wav",
]

#: Standard gravity, m/s² (CGPM 1901): 1 g.
G = 9.80665

#: Non-SI units converted on reading: name -> (SI unit, factor to multiply by).
TO_SI: dict[str, tuple[str, float]] = {
    "g": ("m/s²", G),
    "mg": ("m/s²", 1e-3 * G),
    "mm/s²": ("m/s²", 1e-3),
    "mm/s": ("m/s", 1e-3),
    "mm": ("m", 1e-3),
    "um": ("m", 1e-6),
    "µm": ("m", 1e-6),
    "deg": ("rad", math.pi / 180.0),
    "deg/s": ("rad/s", math.pi / 180.0),
    "deg/s²": ("rad/s²", math.pi / 180.0),
    "rpm": ("rad/s", 2.0 * math.pi / 60.0),
    "rev": ("rad", 2.0 * math.pi),
    "mV": ("V", 1e-3),
    "kN": ("N", 1e3),
}

_ELECTRIC = {"V": 1.0, "mV": 1e-3, "uV": 1e-6, "µV": 1e-6}
_SENSITIVITY = re.compile(r"^\s*([-+0-9.eE]+)\s*([^/\s]+)\s*/\s*(\S+)\s*$")
_UNIFORM = 0.01  # allowed distance of a time from the uniform grid, in steps


def _si(unit: str | None) -> tuple[str, float]:
    if unit is None or unit == "":
        return "", 1.0
    return TO_SI.get(unit, (unit, 1.0))


def _sensitivity(value: Any, name: str) -> tuple[float, str | None]:
    """(raw units per physical unit, the physical unit or None) of a sensitivity."""
    if isinstance(value, str):
        match = _SENSITIVITY.match(value)
        if not match:
            raise ValueError(
                f"sensitivity of {name!r} must be a number or like '100 mV/g', got {value!r}"
            )
        number, _, unit = match.groups()
        try:
            factor = float(number)
        except ValueError:
            raise ValueError(
                f"sensitivity of {name!r} must start with a number, got {value!r}"
            ) from None
        return _positive(factor, f"sensitivity of {name!r}"), unit
    if isinstance(value, bool):
        raise ValueError(f"sensitivity of {name!r} must be a positive number, got {value!r}")
    try:
        factor = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"sensitivity of {name!r} must be a positive number or like '100 mV/g', got {value!r}"
        ) from None
    return _positive(factor, f"sensitivity of {name!r}"), None


def _positive(value: float, what: str) -> float:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{what} must be positive and finite, got {value!r}")
    return value


def _per_channel(option: Any, names: Sequence[str], what: str) -> dict[str, Any]:
    """A per-channel option given as a mapping (channel -> value) or one value for all."""
    if option is None:
        return {}
    if isinstance(option, Mapping):
        known = set(names)
        unknown = [k for k in option if k not in known]
        if unknown:
            raise ValueError(f"{what} names unknown channel(s) {unknown} (channels: {list(names)})")
        return dict(option)
    return {n: option for n in names}


def scale_channels(
    data: dict[str, np.ndarray], *, units: Any = None, sensitivity: Any = None
) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Apply sensitivities and convert to SI; returns the new data and their units.

    Parameters
    ----------
    data : dict of str to array_like
        Channel name -> raw samples (any shape, usually (n,)).
    units : mapping or str, optional
        Unit of each channel as recorded (``{"acc": "g"}``), or one unit for all; a unit
        in :data:`TO_SI` is converted to SI, others are kept. Default: none ("").
    sensitivity : mapping, float or str, optional
        Raw units per physical unit of each channel, or one for all: a positive number,
        or a string like ``"100 mV/g"`` (whose physical unit, here g, is the channel's
        unit). ``physical = raw / sensitivity``.

    Returns
    -------
    data : dict of str to numpy.ndarray
        The channels in SI units (float64), same names and shapes.
    units : dict of str to str
        The SI unit of each channel ("" where none was given).

    Raises
    ------
    ValueError
        If ``units`` or ``sensitivity`` names an unknown channel, a unit is not a string,
        a sensitivity is not a positive number or like "100 mV/g", or a sensitivity's
        unit contradicts the channel's ``units``.
    """
    names = list(data)
    unit_of = _per_channel(units, names, "units")
    sens_of = _per_channel(sensitivity, names, "sensitivity")
    out: dict[str, np.ndarray] = {}
    out_units: dict[str, str] = {}
    for name, x in data.items():
        unit = unit_of.get(name)
        if unit is not None and not isinstance(unit, str):
            raise ValueError(f"units of {name!r} must be a string, got {unit!r}")
        values = np.asarray(x, dtype=np.float64)
        if name in sens_of:
            factor, sens_unit = _sensitivity(sens_of[name], name)
            if sens_unit is not None:
                if unit is not None and unit != sens_unit:
                    raise ValueError(
                        f"channel {name!r}: sensitivity {sens_of[name]!r} is per "
                        f"{sens_unit} but units says {unit!r}"
                    )
                unit = sens_unit
            values = values / factor
        si_unit, factor = _si(unit)
        out[name] = values * factor if factor != 1.0 else values
        out_units[name] = si_unit
    return out, out_units


# -- column selection --------------------------------------------------------------------


def _listing(columns: Sequence[str], most: int = 20) -> str:
    """The column names for a message; the first ``most`` of a long list."""
    if len(columns) <= most:
        return str(list(columns))
    return "[" + ", ".join(map(repr, columns[:most])) + f", ... ({len(columns)} in all)]"


def _pick(spec: Any, columns: list[str], what: str, names: Mapping[str, int] | None = None) -> str:
    """A column by name or 0-based index; ``names`` (column -> index) makes the look-up
    O(1), for files with thousands of channels."""
    if isinstance(spec, (int, np.integer)) and not isinstance(spec, bool):
        if not 0 <= int(spec) < len(columns):
            raise ValueError(
                f"{what}: column index {spec} is out of range (the file has "
                f"{len(columns)} columns: {_listing(columns)})"
            )
        return columns[int(spec)]
    if isinstance(spec, str):
        known = names if names is not None else columns
        if spec in known:
            return spec
        if spec.isdigit() and int(spec) < len(columns):
            return columns[int(spec)]
        raise ValueError(f"{what}: no column {spec!r} (columns: {_listing(columns)})")
    raise ValueError(f"{what} must be a column name or index, got {_checks.brief(spec)}")


def _selection(
    channels: Any,
    columns: list[str],
    exclude: Sequence[str],
    names: Mapping[str, int] | None = None,
) -> list[str]:
    if channels is None:
        return [c for c in columns if c not in exclude]
    specs = [channels] if isinstance(channels, (str, int, np.integer)) else list(channels)
    if not specs:
        raise ValueError("channels must name at least one column")
    names = names if names is not None else {c: i for i, c in enumerate(columns)}
    picked = [_pick(s, columns, "channels", names) for s in specs]
    if len(set(picked)) != len(picked):
        counts: dict[Any, int] = {}
        for p in picked:
            counts[p] = counts.get(p, 0) + 1
        duplicated = sorted(p for p, k in counts.items() if k > 1)
        raise ValueError(f"channels lists {duplicated} more than once")
    return picked


def _timing(fs: Any, t: np.ndarray | None, n: int, source: str) -> tuple[float, float]:
    """(sampling rate Hz, start time s) from fs or a uniform time column."""
    if fs is not None and t is not None:
        raise ValueError(f"{source}: give the sampling rate fs or a time column, not both")
    if t is not None:
        if t.size < 2:
            raise ValueError(f"{source}: the time column needs at least 2 samples, got {t.size}")
        step = np.diff(t)
        mean = (t[-1] - t[0]) / (t.size - 1)
        if not (math.isfinite(mean) and mean > 0.0) or np.any(step <= 0.0):
            i = int(np.flatnonzero(step <= 0.0)[0]) if np.any(step <= 0.0) else 0
            raise ValueError(
                f"{source}: the time column must increase, got {float(t[i])!r} "
                f"then {float(t[i + 1])!r} at samples {i}, {i + 1}"
            )
        # Against the uniform grid, not step by step: times rounded in the file (to 1 µs,
        # say) stay within half their rounding of it, while a dropped sample moves every
        # later one by a whole step.
        off = np.abs(t - (t[0] + mean * np.arange(t.size)))
        if float(off.max()) > _UNIFORM * mean:
            i = int(np.argmax(off))
            raise ValueError(
                f"{source}: the time column is not uniform (sample {i} at "
                f"{float(t[i])!r} s is {float(off[i]) / mean:.3g} steps off the "
                f"grid of mean step {float(mean)!r} s); resample it first"
            )
        return 1.0 / mean, float(t[0])
    if fs is None:
        raise ValueError(f"{source}: give the sampling rate fs (Hz) or a time column")
    if isinstance(fs, bool):
        raise ValueError(f"fs must be a positive sampling rate in Hz, got {fs!r}")
    try:
        rate = float(fs)
    except (TypeError, ValueError):
        raise ValueError(f"fs must be a positive sampling rate in Hz, got {fs!r}") from None
    if not (math.isfinite(rate) and rate > 0.0):
        raise ValueError(f"fs must be a positive sampling rate in Hz, got {fs!r}")
    return rate, 0.0


@dataclass(frozen=True)
class RecordingData:
    """What a reader found: the arguments of :class:`gearcore.Recording`, in SI units.

    ``Recording(**vars(data))`` (what :meth:`gearcore.Recording.from_data` does) checks
    them as any recording's arguments are checked.
    """

    data: dict[str, np.ndarray]
    fs: float
    units: dict[str, str]
    tacho: str | None
    angle: str | None
    pulses_per_rev: int
    t0: float
    metadata: dict[str, Any]


def _build(
    data: dict[str, np.ndarray],
    rate: float,
    t0: float,
    *,
    units,
    sensitivity,
    tacho,
    angle,
    pulses_per_rev,
    metadata,
    source: str,
) -> RecordingData:
    columns = list(data)
    tacho_name = _pick(tacho, columns, "tacho") if tacho is not None else None
    angle_name = _pick(angle, columns, "angle") if angle is not None else None
    scaled, unit_of = scale_channels(data, units=units, sensitivity=sensitivity)
    meta = {"source": source}
    meta.update(metadata or {})
    return RecordingData(
        data=scaled,
        fs=rate,
        units=unit_of,
        tacho=tacho_name,
        angle=angle_name,
        pulses_per_rev=pulses_per_rev,
        t0=t0,
        metadata=meta,
    )


# -- CSV ---------------------------------------------------------------------------------


def read_csv(
    path: str | Path,
    *,
    channels: Any = None,
    time: Any = None,
    fs: float | None = None,
    tacho: Any = None,
    angle: Any = None,
    pulses_per_rev: int = 1,
    units: Any = None,
    sensitivity: Any = None,
    header: bool = True,
    units_row: bool = False,
    delimiter: str = ",",
    metadata: Mapping[str, Any] | None = None,
):
    """Read a CSV recording: one column per channel, one row per sample.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    channels : list of str or int, optional
        Columns to keep (by header name or 0-based index); default every column except
        the time column. The tacho and angle columns are kept as well.
    time : str or int, optional
        The time column, s (uniform). Give ``time`` or ``fs``.
    fs : float, optional
        Sampling rate, Hz; the first row is at t = 0.
    tacho, angle : str or int, optional
        A tacho pulse-train column (``pulses_per_rev`` pulses per revolution) or an
        encoder angle column (rad, or deg with ``units``); see :class:`gearcore.Recording`.
    pulses_per_rev : int, default 1
        Tacho pulses per revolution of the reference shaft.
    units, sensitivity : mapping or value, optional
        Per channel (``{"acc": "g"}``, ``{"acc": "100 mV/g"}``) or one value for all; see
        the module docstring.
    header : bool, default True
        The first row holds the column names; ``False``: columns are named "0", "1", ...
    units_row : bool, default False
        The row after the header holds each column's unit (as data recorders write it);
        those units are converted to SI as ``units`` are, which override them.
    delimiter : str, default ","
        The column separator.
    metadata : mapping, optional
        Stored in :attr:`Recording.metadata`.

    Returns
    -------
    RecordingData
        The kept columns as channels (shape (n,) each, n the data rows), in SI units;
        metadata ``source`` is the path.

    Raises
    ------
    ValueError
        A missing file, an unknown column, a non-numeric cell (with its line and column),
        a missing or non-positive ``fs``, a non-uniform time column. Also: an unreadable
        or empty file, both ``fs`` and ``time``, a units row of the wrong length, invalid
        ``units``/``sensitivity``, or what :class:`gearcore.Recording` refuses (a tacho
        without 2 pulses, a decreasing angle, ...).
    """
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    try:
        # Round-trip float conversion (exact for 17 digits): pandas 3's default, an option
        # before. A column with any non-numeric cell comes back as text and is checked
        # cell by cell below.
        exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
        skip = [1 if header else 0] if units_row else None
        frame = pd.read_csv(
            path,
            sep=delimiter,
            header=0 if header else None,
            skiprows=skip,
            skipinitialspace=True,
            keep_default_na=False,
            **exact,
        )
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: not a readable CSV file ({str(err).splitlines()[0]})") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    columns = list(frame.columns)
    if len(frame) == 0:
        raise ValueError(f"{path}: no data rows")
    time_name = _pick(time, columns, "time") if time is not None else None
    extra = [
        _pick(s, columns, what) for s, what in ((tacho, "tacho"), (angle, "angle")) if s is not None
    ]
    keep = _selection(channels, columns, [time_name] if time_name else [])
    keep += [e for e in extra if e not in keep]
    first_line = (2 if header else 1) + (1 if units_row else 0)
    if units_row:
        units = _units_row(path, delimiter, 1 if header else 0, columns, keep, units)
    numeric: dict[str, np.ndarray] = {}
    for name in ([time_name] if time_name else []) + keep:
        column = frame[name]
        if pd.api.types.is_numeric_dtype(column) and not pd.api.types.is_bool_dtype(column):
            values = column.to_numpy(dtype=np.float64)
        else:
            text = column.astype(str).str.strip()
            values = pd.to_numeric(text, errors="coerce").to_numpy(dtype=np.float64)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"{path}: line {i + first_line}, column {name!r}: "
                f"{frame[name].iloc[i]!r} is not a finite number"
            )
        numeric[name] = values
    t = numeric.pop(time_name) if time_name else None
    rate, t0 = _timing(fs, t, len(frame), str(path))
    return _build(
        numeric,
        rate,
        t0,
        units=units,
        sensitivity=sensitivity,
        tacho=tacho,
        angle=angle,
        pulses_per_rev=pulses_per_rev,
        metadata=metadata,
        source=str(path),
    )


def _units_row(
    path: Path, delimiter: str, line: int, columns: list[str], keep: list[str], units: Any
) -> dict[str, str]:
    """The units of the kept columns from row ``line`` (0-based), overridden by ``units``."""
    import csv

    with open(path, newline="", encoding="utf-8") as f:
        rows = csv.reader(f, delimiter=delimiter)
        for _ in range(line):
            next(rows, None)
        row = [cell.strip() for cell in next(rows, [])]
    if len(row) != len(columns):
        raise ValueError(
            f"{path}: line {line + 1}, the units row, has {len(row)} cells for "
            f"{len(columns)} columns"
        )
    out = {c: row[columns.index(c)] for c in keep}
    out.update(_per_channel(units, keep, "units"))
    return out


def write_csv(rec, path: str | Path) -> Path:
    """Write a recording as CSV: a time column ``t`` then one column per channel, with 17
    significant digits (float64 round-trips exactly).

    Parameters
    ----------
    rec : gearcore.Recording
        The recording; every channel is written (the shaft reference included), in its
        SI unit, without a units row.
    path : str or Path
        File to write (overwritten).

    Returns
    -------
    Path
        ``path``.
    """
    import pandas as pd

    path = Path(path)
    frame = pd.DataFrame({"t": rec.t, **{c: rec[c] for c in rec.channels}})
    frame.to_csv(path, index=False, float_format="%.17g")
    return path


# -- WAV ---------------------------------------------------------------------------------


def _pcm_to_float(data: np.ndarray) -> np.ndarray:
    if data.dtype == np.uint8:
        return (data.astype(np.float64) - 128.0) / 128.0
    if data.dtype == np.int16:
        return data.astype(np.float64) / 32768.0
    if data.dtype == np.int32:  # 32-bit, and 24-bit left-justified by scipy
        return data.astype(np.float64) / 2147483648.0
    return data.astype(np.float64)


def read_wav(
    path: str | Path,
    *,
    channels: Any = None,
    names: Sequence[str] | None = None,
    tacho: Any = None,
    angle: Any = None,
    pulses_per_rev: int = 1,
    units: Any = None,
    sensitivity: Any = None,
    full_scale: Any = None,
    metadata: Mapping[str, Any] | None = None,
):
    """Read a (multi-channel) WAV recording with ``scipy.io.wavfile``.

    Parameters
    ----------
    path : str or Path
        The WAV file (PCM uint8, int16, 24-bit, int32, or IEEE float).
    channels : list of str or int, optional
        Channels to keep (by name or index); default all.
    names : list of str, optional
        A name per channel of the file; default "ch0", "ch1", ...
    tacho, angle, pulses_per_rev, units, sensitivity, metadata
        As :func:`read_csv`.
    full_scale : mapping or float, optional
        The physical value (in the channel's unit, before the sensitivity) of digital full
        scale: samples are scaled to [-1, 1) and multiplied by it. Default 1.

    Returns
    -------
    RecordingData
        The kept channels (shape (n,) each) at the file's sampling rate, Hz, from t = 0,
        in SI units; metadata ``source`` (the path) and ``wav_dtype`` (the sample type).

    Raises
    ------
    ValueError
        A missing or unreadable file (no RIFF header, no fmt or data chunk, zero
        channels or block size, an unsupported format), more than ``max_channels``
        channels, a file or its kept channels as float64 above ``max_data_bytes``
        (:mod:`gearcore.limits`, checked before the samples are read), a wrong number
        of names, an unknown channel. Also: a non-positive ``full_scale``, invalid
        ``units``/``sensitivity``, or what :class:`gearcore.Recording` refuses. The
        message starts with the file name.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    with _in_file(path):
        return _read_wav(
            path,
            channels=channels,
            names=names,
            tacho=tacho,
            angle=angle,
            pulses_per_rev=pulses_per_rev,
            units=units,
            sensitivity=sensitivity,
            full_scale=full_scale,
            metadata=metadata,
        )


def _wav_format(raw: bytes, path: Path) -> tuple[int, int, int]:
    """(channels, block align, offset of the data chunk) of a WAV file, checked before
    scipy reads it: scipy divides by the first two (ZeroDivisionError on a zero) and
    returns unassigned locals (UnboundLocalError) when its chunk walk ends before a fmt
    or data chunk."""
    if len(raw) < 12 or raw[:4] not in (b"RIFF", b"RIFX", b"RF64") or raw[8:12] != b"WAVE":
        raise ValueError(f"{path}: not a WAV file (no RIFF/RIFX/RF64 WAVE header)")
    order = ">" if raw[:4] == b"RIFX" else "<"
    riff_end = (
        len(raw)
        if raw[:4] == b"RF64"
        else min(len(raw), struct.unpack(order + "I", raw[4:8])[0] + 8)
    )
    pos, fmt = 12, None
    while pos + 8 <= riff_end:
        chunk, size = raw[pos : pos + 4], struct.unpack(order + "I", raw[pos + 4 : pos + 8])[0]
        if chunk == b"fmt ":
            if size < 16 or pos + 24 > len(raw):
                raise ValueError(f"{path}: not a readable WAV file (fmt chunk of {size} bytes)")
            _, channels, _, _, align, bits = struct.unpack(
                order + "HHIIHH", raw[pos + 8 : pos + 24]
            )
            fmt = (channels, align, bits)
        elif chunk == b"data":
            if fmt is None:
                break
            channels, align, bits = fmt
            if channels < 1 or align < channels or bits < 1:
                raise ValueError(
                    f"{path}: not a readable WAV file ({channels} channels, block "
                    f"align {align} bytes, {bits} bits per sample)"
                )
            if channels > limits.get().max_channels:
                raise limits.refuse(f"{path}: channels", channels, "max_channels")
            return channels, align, pos
        pos += 8 + size + (size & 1)  # chunks are padded to an even size
    raise ValueError(
        f"{path}: not a readable WAV file (no {'fmt' if fmt is None else 'data'} chunk)"
    )


def _read_wav(
    path: Path,
    *,
    channels,
    names,
    tacho,
    angle,
    pulses_per_rev,
    units,
    sensitivity,
    full_scale,
    metadata,
):
    import io

    import scipy.io.wavfile

    lim = limits.get()
    size = path.stat().st_size
    if size > lim.max_data_bytes:
        raise limits.refuse(f"{path}: the WAV file", size, "max_data_bytes", " bytes")
    raw = path.read_bytes()
    count, align, at = _wav_format(raw, path)
    usable = (len(raw) - at - 8) // align * align  # whole sample frames in the file
    if raw[:4] != b"RF64":  # (its sizes are in the ds64 chunk; read as they are)
        # The data chunk as scipy should see it: whole sample frames, no more than the
        # file holds (a truncated recording, or a header claiming 4 GB, reads what is
        # there, as np.fromfile on the path did), and the RIFF size to match.
        order = ">" if raw[:4] == b"RIFX" else "<"
        claimed = struct.unpack(order + "I", raw[at + 4 : at + 8])[0]
        usable = min(claimed // align * align, usable)
        if usable != claimed:
            raw = (
                raw[:4]
                + struct.pack(order + "I", at + usable)
                + raw[8 : at + 4]
                + struct.pack(order + "I", usable)
                + raw[at + 8 : at + 8 + usable]
            )
    if names is None:
        columns = [f"ch{i}" for i in range(count)]
    else:
        columns = [str(n) for n in names]
        if len(columns) != count or len(set(columns)) != count:
            raise ValueError(
                f"names must give {count} distinct names (the file has {count} "
                f"channels), got {_checks.brief(list(names))}"
            )
    index = {c: i for i, c in enumerate(columns)}  # O(1) look-ups: linear in the channels
    extra = [
        _pick(s, columns, w, index)
        for s, w in ((tacho, "tacho"), (angle, "angle"))
        if s is not None
    ]
    keep = _selection(channels, columns, [], index)
    keep += [e for e in extra if e not in keep]
    # The float64 copies of the kept channels, bounded by the samples the file can hold.
    converted = (usable // align) * len(keep) * 8
    if converted > lim.max_data_bytes:
        raise limits.refuse(
            f"{path}: {len(keep)} channel(s) as float64", converted, "max_data_bytes", " bytes"
        )
    scale = _per_channel(full_scale, columns, "full_scale")
    factors = {
        name: _positive(
            _checks.real(scale.get(name, 1.0), f"full_scale of {name!r}"), f"full_scale of {name!r}"
        )
        for name in keep
    }
    try:
        # From memory, not the path: scipy sizes np.fromfile by the data chunk's header,
        # which can claim 4 GB (RF64: any size) in a small file; from a buffer it reads
        # only what is there.
        rate, data = scipy.io.wavfile.read(io.BytesIO(raw))
    except (ValueError, EOFError, struct.error, ZeroDivisionError, UnboundLocalError) as err:
        raise ValueError(f"{path}: not a readable WAV file ({err})") from None
    if data.ndim == 1:
        data = data[:, None]
    if data.shape[1] != count:
        raise ValueError(
            f"{path}: not a readable WAV file ({data.shape[1]} channels read, {count} declared)"
        )
    numeric = {}
    for name in keep:  # channel by channel: only the kept ones are converted
        factor = factors[name]
        samples = _pcm_to_float(np.ascontiguousarray(data[:, index[name]]))
        numeric[name] = samples * factor if factor != 1.0 else samples
    meta = {"wav_dtype": str(data.dtype)}
    meta.update(metadata or {})
    rate_checked, _ = _timing(rate, None, data.shape[0], str(path))
    return _build(
        numeric,
        rate_checked,
        0.0,
        units=units,
        sensitivity=sensitivity,
        tacho=tacho,
        angle=angle,
        pulses_per_rev=pulses_per_rev,
        metadata=meta,
        source=str(path),
    )


def write_wav(
    rec,
    path: str | Path,
    *,
    channels: Sequence[str] | None = None,
    dtype: str = "float32",
    full_scale: Any = None,
) -> Path:
    """Write channels as one multi-channel WAV file.

    ``dtype`` "float32" (IEEE float, 24-bit mantissa) or "int16" (16-bit PCM: each channel
    divided by its ``full_scale``, default its peak, times 2^15, rounded; +full scale
    itself is clipped to the largest code, 1 - 2^-15). The sampling
    rate is rounded to an integer Hz, as the format requires (ValueError otherwise).

    Parameters
    ----------
    rec : gearcore.Recording
        The recording.
    path : str or Path
        File to write (overwritten).
    channels : sequence of str, optional
        Channels to write, in this order (default: every channel, the shaft reference
        included).
    dtype : {"float32", "int16"}, default "float32"
        Sample format: the values in their SI unit, or 16-bit PCM scaled by
        ``full_scale``.
    full_scale : mapping or float, optional
        For "int16": the physical value, in the channel's unit, of digital full scale,
        per channel or one for all (default: each channel's peak; 1 for an all-zero
        channel). Read back with the same ``full_scale`` in :func:`read_wav`.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        If the sampling rate is not an integer number of Hz, a channel is unknown,
        ``dtype`` is neither "float32" nor "int16", a ``full_scale`` is not positive or
        names an unknown channel, or a channel exceeds its ``full_scale``.
    """
    import scipy.io.wavfile

    names = list(rec.channels) if channels is None else [rec._name(c) for c in channels]
    rate = int(round(rec.fs))
    if abs(rate - rec.fs) > 1e-9 * rec.fs:
        raise ValueError(f"WAV needs an integer sampling rate, the recording has {rec.fs!r} Hz")
    data = np.column_stack([rec[c] for c in names])
    if dtype == "float32":
        out = data.astype(np.float32)
    elif dtype == "int16":
        scale = _per_channel(full_scale, names, "full_scale")
        fs_values = np.array(
            [
                _positive(
                    float(scale.get(c, np.max(np.abs(rec[c])) or 1.0)), f"full_scale of {c!r}"
                )
                for c in names
            ]
        )
        if np.any(np.abs(data) > fs_values):
            raise ValueError("write_wav: a channel exceeds its full_scale")
        # The reader's scale (2^15 per full scale), clipped at the largest code 32767.
        out = np.clip(np.round(data / fs_values * 32768.0), -32768, 32767).astype(np.int16)
    else:
        raise ValueError(f"dtype must be 'float32' or 'int16', got {dtype!r}")
    path = Path(path)
    scipy.io.wavfile.write(path, rate, out)
    return path


# -- NPZ ---------------------------------------------------------------------------------

_META_KEY = "__gearcore_recording__"


def read_npz(
    path: str | Path,
    *,
    channels: Any = None,
    fs: float | None = None,
    time: str | None = None,
    tacho: Any = None,
    angle: Any = None,
    pulses_per_rev: int | None = None,
    units: Any = None,
    sensitivity: Any = None,
    metadata: Mapping[str, Any] | None = None,
):
    """Read an NPZ recording: one 1-D array per channel, all of the same length.

    The timing comes from ``fs``, or a scalar array ``fs`` in the file, or a time array
    (``time=`` name, or ``t`` in the file). A file written by
    :meth:`gearcore.Recording.to_npz` restores units, tacho, angle and metadata (the
    arguments override them). Other arguments as :func:`read_csv`.

    Parameters
    ----------
    path : str or Path
        The NPZ file (read with ``allow_pickle=False``).
    channels : list of str or int, optional
        Arrays to keep (by name or index among the channel arrays); default all but
        ``fs`` and the time array. The tacho and angle arrays are kept as well.
    fs : float, optional
        Sampling rate, Hz; overrides a scalar ``fs`` in the file.
    time : str, optional
        Name of the time array, s (uniform); default ``t`` when the file has it and no
        ``fs`` is known.
    tacho, angle : str or int, optional
        A tacho pulse-train array or an encoder angle array (rad); default the ones a
        file written by :meth:`gearcore.Recording.to_npz` names.
    pulses_per_rev : int, optional
        Tacho pulses per revolution; default the file's, else 1.
    units, sensitivity : mapping or value, optional
        As :func:`read_csv`; ``units`` default the file's.
    metadata : mapping, optional
        Added to (and overriding) the file's metadata.

    Returns
    -------
    RecordingData
        The kept arrays as channels (float64, shape (n,) each) in SI units; ``t0`` from
        the time array or the file (else 0); metadata ``source`` is the path.

    Raises
    ------
    ValueError
        If the file is missing or unreadable (corrupt, truncated, members that are not
        arrays, Python objects: never unpickled), its arrays exceed ``max_data_bytes``
        as float64 or number more than ``max_channels`` (:mod:`gearcore.limits`: checked
        from the headers, before any data is read), ``fs`` in it is not a real scalar,
        its metadata is not of the types :func:`write_npz` writes, an array is unknown,
        not 1-D real (integer or float) or not finite, the channels differ in length,
        the timing is missing, doubled or not uniform, or :class:`gearcore.Recording`
        refuses the rest. The message starts with the file name.
    """
    path = Path(path)
    with _in_file(path):
        return _read_npz(
            path,
            channels=channels,
            fs=fs,
            time=time,
            tacho=tacho,
            angle=angle,
            pulses_per_rev=pulses_per_rev,
            units=units,
            sensitivity=sensitivity,
            metadata=metadata,
        )


def _read_npz(
    path: Path, *, channels, fs, time, tacho, angle, pulses_per_rev, units, sensitivity, metadata
):
    from gearcore.io import _safe_npz

    arrays = _safe_npz.read_arrays(path)
    stored: dict[str, Any] = {}
    if _META_KEY in arrays:
        stored = _stored_metadata(_safe_npz.json_member(arrays, _META_KEY, str(path)), path)
        arrays.pop(_META_KEY)
    file_fs = arrays.pop("fs", None)
    if fs is None and file_fs is not None:
        if file_fs.shape != () or file_fs.dtype.kind not in "iuf":
            raise ValueError(
                f"{path}: 'fs' must be a real scalar (Hz), got dtype "
                f"{file_fs.dtype} shape {file_fs.shape}"
            )
        fs = float(file_fs)
    time_name = time if time is not None else ("t" if "t" in arrays and fs is None else None)
    columns = [k for k in arrays if k != time_name]
    for name in columns + ([time_name] if time_name else []):
        if name not in arrays:
            raise ValueError(f"{path}: no array {name!r} (arrays: {list(arrays)})")
        # Real numbers only: a complex channel would lose its imaginary part silently.
        if arrays[name].ndim != 1 or arrays[name].dtype.kind not in "iuf":
            raise ValueError(
                f"{path}: array {name!r} must be one-dimensional and numeric "
                f"(integer or float), got dtype {arrays[name].dtype} shape "
                f"{arrays[name].shape}"
            )
    if not columns:
        raise ValueError(f"{path}: no channel arrays (arrays: {list(arrays)})")
    keep = _selection(channels, columns, [])
    tacho = tacho if tacho is not None else stored.get("tacho")
    angle = angle if angle is not None else stored.get("angle")
    keep += [
        _pick(s, columns, w)
        for s, w in ((tacho, "tacho"), (angle, "angle"))
        if s is not None and s not in keep
    ]
    lengths = {arrays[k].size for k in keep}
    if len(lengths) != 1:
        raise ValueError(
            f"{path}: channels differ in length: "
            + ", ".join(f"{k} {arrays[k].size}" for k in keep)
        )
    numeric = {k: arrays[k].astype(np.float64) for k in keep}
    for name, values in numeric.items():
        if not np.all(np.isfinite(values)):
            i = int(np.flatnonzero(~np.isfinite(values))[0])
            raise ValueError(f"{path}: array {name!r} has {float(values[i])!r} at sample {i}")
    t = arrays[time_name].astype(np.float64) if time_name else None
    rate, t0 = _timing(fs, t, next(iter(lengths)), str(path))
    if t is None and "t0" in stored:
        t0 = float(stored["t0"])
    if units is None:
        units = {k: u for k, u in stored.get("units", {}).items() if k in keep}
    meta = dict(stored.get("metadata", {}))
    meta.update(metadata or {})
    ppr = pulses_per_rev if pulses_per_rev is not None else stored.get("pulses_per_rev", 1)
    return _build(
        numeric,
        rate,
        t0,
        units=units,
        sensitivity=sensitivity,
        tacho=tacho,
        angle=angle,
        pulses_per_rev=ppr,
        metadata=meta,
        source=str(path),
    )


# Types of the metadata a file written by write_npz carries (a hand-made or hostile one
# may carry anything): key -> (accepted types, what to say).
_STORED: dict[str, tuple[type | tuple[type, ...], str]] = {
    "units": (dict, "an object of unit strings"),
    "tacho": ((str, int, type(None)), "a channel name or index"),
    "angle": ((str, int, type(None)), "a channel name or index"),
    "pulses_per_rev": (int, "an integer"),
    "t0": ((int, float), "a number (s)"),
    "metadata": (dict, "an object"),
}


def _stored_metadata(stored: dict[str, Any], path: Path) -> dict[str, Any]:
    for key, (types, form) in _STORED.items():
        value = stored.get(key)
        if key not in stored or (value is None and key in ("tacho", "angle")):
            continue
        if isinstance(value, bool) or not isinstance(value, types):
            raise ValueError(
                f"{path}: {_META_KEY}.{key} must be {form}, got {_checks.brief(value)}"
            )
    for channel, unit in stored.get("units", {}).items():
        if not isinstance(unit, str):
            raise ValueError(
                f"{path}: {_META_KEY}.units[{channel!r}] must be a string, got "
                f"{_checks.brief(unit)}"
            )
    return stored


@contextlib.contextmanager
def _in_file(path: Path) -> Iterator[None]:
    """A ValueError raised inside names the file (once): the Recording constructor's and
    the option checks' messages do not."""
    try:
        yield
    except ValueError as exc:
        if str(exc).startswith(str(path)):
            raise
        raise ValueError(f"{path}: {exc}") from None


def write_npz(rec, path: str | Path) -> Path:
    """Write a recording to NPZ (float64 samples: exact), with units, tacho and metadata.

    Parameters
    ----------
    rec : gearcore.Recording
        The recording: every channel is an array of its name, with a scalar ``fs`` (Hz)
        and, as JSON, the units, shaft reference, ``pulses_per_rev``, ``t0`` (s) and the
        metadata entries that JSON can hold (others are dropped).
    path : str or Path
        File to write (overwritten); ``.npz`` is appended unless it is the suffix.

    Returns
    -------
    Path
        The file written (with the ``.npz`` suffix).
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    meta = {
        "units": rec.units,
        "tacho": rec.tacho,
        "angle": rec.angle_channel,
        "pulses_per_rev": rec.pulses_per_rev,
        "t0": rec.t0,
        "metadata": {k: v for k, v in rec.metadata.items() if _jsonable(v)},
    }
    arrays = {
        "fs": np.float64(rec.fs),
        **{c: rec[c] for c in rec.channels},
        _META_KEY: np.array(json.dumps(meta)),
    }
    np.savez(path, **arrays)
    return path


def _jsonable(value: Any) -> bool:
    try:
        json.dumps(value)
    except (TypeError, ValueError):
        return False
    return True


# -- any ---------------------------------------------------------------------------------

_READERS: dict[str, Callable[..., Any]] = {
    ".csv": read_csv,
    ".txt": read_csv,
    ".wav": read_wav,
    ".npz": read_npz,
}


def read_recording(path: str | Path, **options):
    """Read a recording, the format chosen by the file's suffix (.csv/.txt, .wav, .npz);
    ``options`` go to :func:`read_csv`, :func:`read_wav` or :func:`read_npz`.

    Parameters
    ----------
    path : str or Path
        The file; its suffix (any case) picks the reader.
    **options
        Keyword arguments of that reader (``channels``, ``fs``, ``tacho``, ``units``, ...).

    Returns
    -------
    RecordingData
        What the reader returns.

    Raises
    ------
    ValueError
        If the suffix is none of .csv, .txt, .wav, .npz, an option does not apply to
        that format (e.g. ``fs`` for a WAV file, which carries its rate), or as the
        reader.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in _READERS:
        raise ValueError(f"{path}: unknown recording format {suffix!r} (known: {sorted(_READERS)})")
    reader = _READERS[suffix]
    known = [p for p in inspect.signature(reader).parameters if p != "path"]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise ValueError(
            f"{path}: option(s) {unknown} do not apply to {suffix} files (options: {known})"
        )
    return reader(path, **options)
