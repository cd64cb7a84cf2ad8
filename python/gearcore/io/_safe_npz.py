"""Reading NPZ files that may be hostile (recordings, saved solutions).

``numpy.load`` of an NPZ allocates what each member's header claims before it reads a
byte of data (a 3 MB file of compressed zeros can claim 10 GB), returns members that are
not ``.npy`` arrays as raw bytes, and lets zipfile, zlib and the header parser raise
their own exception types. :func:`read_arrays` reads every header first, checks the
claimed sizes against :mod:`gearcore.limits` and the member's actual size, then loads
the arrays (``allow_pickle=False``: nothing in the file is ever unpickled); every
failure is one ValueError naming the file and the member.
"""

from __future__ import annotations

import inspect
import json
import lzma
import math
import struct
import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from gearcore import _checks, limits

# What zipfile, its decompressors and numpy's reader raise on corrupt input: a bad zip
# structure or CRC, a truncated stream, an unsupported or encrypted member, a bad header.
_CORRUPT = (
    ValueError,
    OSError,
    EOFError,
    zipfile.BadZipFile,
    zlib.error,
    lzma.LZMAError,
    NotImplementedError,
    RuntimeError,
    struct.error,
    OverflowError,
)
_MAX_HEADER = 10_000  # bytes of a .npy header (numpy's default limit)
# numpy < 1.24 has no max_header_size (and no limit).
_HEADER_KW: dict[str, Any] = (
    {"max_header_size": _MAX_HEADER}
    if "max_header_size" in inspect.signature(np.lib.format.read_array).parameters
    else {}
)
_EXTRA_MEMBERS = 8  # besides the channels: fs, t, metadata; a solution's fixed members


def _header(fp, name: str, where: str) -> tuple[tuple[int, ...], np.dtype]:
    """(shape, dtype) from the header of a .npy stream."""
    fmt = np.lib.format
    try:
        version = fmt.read_magic(fp)
        if version == (1, 0):
            shape, _, dtype = fmt.read_array_header_1_0(fp, **_HEADER_KW)
        elif version == (2, 0):
            shape, _, dtype = fmt.read_array_header_2_0(fp, **_HEADER_KW)
        elif version == (3, 0) and hasattr(fmt, "_read_array_header"):
            shape, _, dtype = fmt._read_array_header(fp, version, **_HEADER_KW)
        else:
            raise ValueError(f"unsupported .npy version {version}")
    except _CORRUPT as exc:
        raise ValueError(
            f"{where}: member {name!r} is not a readable .npy array ({_checks.brief(str(exc))})"
        ) from None
    except Exception as exc:  # noqa: BLE001 - numpy's header parser (ast, tokenize) on garbage
        raise ValueError(
            f"{where}: member {name!r} has a malformed .npy header ({type(exc).__name__})"
        ) from None
    if not all(isinstance(d, int) and d >= 0 for d in shape):
        raise ValueError(f"{where}: array {name!r} has an invalid shape {shape!r}")
    return shape, dtype


def read_arrays(path: str | Path, what: str = "a readable NPZ file") -> dict[str, np.ndarray]:
    """Every array of an NPZ file, by name, after checking the sizes its headers claim.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file should be, for messages ("a readable NPZ file", "a gearcore
        solution file").

    Returns
    -------
    dict of str to numpy.ndarray
        The arrays, by member name without ``.npy``, in the file's order.

    Raises
    ------
    ValueError
        If the file is missing or not a readable zip of ``.npy`` arrays (corrupt,
        truncated, duplicate or non-array members), an array holds Python objects, its
        data is shorter than its header claims, the arrays exceed ``max_data_bytes`` as
        float64 or the file has more than ``max_channels`` (+ 8) arrays
        (:mod:`gearcore.limits`), naming the file and the array.
    """
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ValueError(f"{where}: no such file")
    lim = limits.get()
    try:
        zf = zipfile.ZipFile(path)
    except _CORRUPT as exc:
        raise ValueError(f"{where}: not {what} ({_checks.brief(str(exc))})") from None
    with zf:
        members = zf.infolist()
        if len(members) > lim.max_channels + _EXTRA_MEMBERS:
            raise limits.refuse(f"{where}: arrays", len(members), "max_channels")
        for m in members:
            if not m.filename.endswith(".npy"):
                raise ValueError(f"{where}: member {m.filename!r} is not a .npy array (not {what})")
        names = [m.filename[:-4] for m in members]
        seen: set[str] = set()
        for name in names:
            if name in seen:
                raise ValueError(f"{where}: array {name!r} appears twice")
            seen.add(name)
        total = 0
        for m, name in zip(members, names):
            try:
                fp = zf.open(m)
            except _CORRUPT as exc:
                raise ValueError(
                    f"{where}: member {name!r} is unreadable ({_checks.brief(str(exc))})"
                ) from None
            with fp:
                shape, dtype = _header(fp, name, where)
                start = fp.tell()
            if dtype.hasobject:
                raise ValueError(
                    f"{where}: array {name!r} holds Python objects (dtype "
                    f"{dtype}); they are never unpickled"
                )
            count = math.prod(shape)
            total += count * max(dtype.itemsize, 8)
            if total > lim.max_data_bytes:
                raise limits.refuse(
                    f"{where}: array {name!r} (shape {shape}, {dtype}; "
                    "counted as float64, with the arrays before it)",
                    total,
                    "max_data_bytes",
                    " bytes",
                )
            if count * dtype.itemsize > m.file_size - start:
                raise ValueError(
                    f"{where}: array {name!r} is truncated: its header claims "
                    f"{count * dtype.itemsize} bytes of data, the member holds "
                    f"{max(m.file_size - start, 0)}"
                )
        out: dict[str, np.ndarray] = {}
        for m, name in zip(members, names):
            try:
                with zf.open(m) as fp:
                    out[name] = np.lib.format.read_array(fp, allow_pickle=False, **_HEADER_KW)
            except _CORRUPT as exc:
                raise ValueError(
                    f"{where}: array {name!r} is unreadable ({_checks.brief(str(exc))})"
                ) from None
    return out


def json_member(arrays: dict[str, np.ndarray], key: str, where: str) -> dict[str, Any]:
    """The JSON object stored as the 0-d string array ``key``.

    Parameters
    ----------
    arrays : dict of str to numpy.ndarray
        The file's arrays (:func:`read_arrays`).
    key : str
        The member holding the JSON text.
    where : str
        The file, for messages.

    Returns
    -------
    dict of str to Any
        The decoded object.

    Raises
    ------
    ValueError
        If the member is not a 0-d string, not JSON, nested too deeply or not an object.
    """
    value = arrays[key]
    if value.shape != () or value.dtype.kind != "U":
        raise ValueError(
            f"{where}: {key!r} must be a JSON text (a 0-d string array), got "
            f"dtype {value.dtype} shape {value.shape}"
        )
    try:
        out = json.loads(str(value))
    except ValueError as exc:
        raise ValueError(f"{where}: {key!r} is not valid JSON ({exc})") from None
    except RecursionError:
        raise ValueError(f"{where}: {key!r} is nested too deeply") from None
    if not isinstance(out, dict):
        raise ValueError(f"{where}: {key!r} must be a JSON object, got {_checks.brief(out)}")
    return out
