"""Size limits for files and models: what a reader or a model constructor accepts.

A 321-byte model file can ask for a billion teeth and a 3 MB NPZ file for 10 GB of
samples. So every reader (model files, recordings, saved solutions) and every model
constructor checks the sizes a file or an argument asks for against these limits
*before* it allocates, and refuses with a ``ValueError`` naming the field, its value and
the limit. The defaults are far above any real gear train or test-bench recording; raise
one for the rare file that needs it:

    >>> import gearcore as gc
    >>> gc.limits.get().max_teeth
    100000
    >>> with gc.limits.override(max_teeth=1_000_000):   # for a block
    ...     gear = gc.gears.Gear(200_000, 1e-3, 0.35, 0.01)
    >>> previous = gc.set_limits(max_channels=4096)     # for the rest of the process
    >>> _ = gc.set_limits(**previous.as_dict())

The limits are process-wide (threads share them), not per thread or per call.

================================  ==============  ==========================================
limit                             default         what it bounds
================================  ==============  ==========================================
``max_teeth``                     100 000         teeth of a gear (``gears.Gear``,
                                                  ``Model.add_gear_mesh(teeth=)``), and the
                                                  span of deviated rack teeth of a rack mesh
``max_model_file_bytes``          16 MiB          size of a model file (``load_model``,
                                                  ``read_model``), checked before parsing
``max_toml_depth``                32              parts of a dotted key and nesting of arrays
                                                  and inline tables in a model file, checked
                                                  by a linear pre-scan before parsing
``max_model_array``               100 000         entries of one array in a model file
``max_data_bytes``                4e9             the arrays of one recording or saved
                                                  solution file (NPZ, WAV) as float64, from
                                                  the file's headers before anything is read
``max_channels``                  65 535          channels of a WAV file (its format's own
                                                  maximum) and arrays of an NPZ file
================================  ==============  ==========================================
"""

from __future__ import annotations

import contextlib
import dataclasses
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["Limits", "get", "override", "set_limits"]


@dataclasses.dataclass(frozen=True)
class Limits:
    """The size limits (see the module docstring for what each bounds).

    Parameters
    ----------
    max_teeth : int
        Most teeth of a gear; also the widest span of deviated rack teeth of a rack mesh.
    max_model_file_bytes : int
        Largest model file, bytes (a text given to ``read_model``: characters).
    max_toml_depth : int
        Most parts of a dotted key, and deepest nesting of arrays and inline tables, in a
        model file.
    max_model_array : int
        Most entries of one array in a model file.
    max_data_bytes : int
        Largest total size of the arrays of a recording or saved-solution file, bytes,
        counted as float64 (8 bytes an element, or the element size if larger).
    max_channels : int
        Most channels of a WAV file, and arrays of an NPZ file.

    Raises
    ------
    ValueError
        If a limit is not a positive integer.
    """

    max_teeth: int = 100_000
    max_model_file_bytes: int = 16 * 2**20
    max_toml_depth: int = 32
    max_model_array: int = 100_000
    max_data_bytes: int = 4_000_000_000
    max_channels: int = 65_535

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{f.name} must be a positive integer, got {value!r}")

    def as_dict(self) -> dict[str, int]:
        """The limits by name.

        Returns
        -------
        dict of str to int
            Every field of the dataclass and its value.
        """
        return dataclasses.asdict(self)


_lock = threading.Lock()
_current = Limits()


def get() -> Limits:
    """The limits in force.

    Returns
    -------
    Limits
        The current (process-wide) limits.
    """
    return _current


def set_limits(**changes: Any) -> Limits:
    """Change some limits for the rest of the process; returns the previous ones.

    Parameters
    ----------
    **changes
        New values by name (``max_teeth=1_000_000``); the others stay as they are.

    Returns
    -------
    Limits
        The limits before the change (``set_limits(**previous.as_dict())`` restores
        them).

    Raises
    ------
    ValueError
        If a name is not a limit or a value is not a positive integer.
    """
    global _current
    known = [f.name for f in dataclasses.fields(Limits)]
    unknown = sorted(set(changes) - set(known))
    if unknown:
        raise ValueError(f"unknown limit(s) {unknown} (limits: {known})")
    with _lock:
        previous = _current
        _current = dataclasses.replace(previous, **changes)
    return previous


@contextlib.contextmanager
def override(**changes: Any) -> Iterator[Limits]:
    """Change some limits inside a ``with`` block, restoring the previous ones after it.

    Process-wide like :func:`set_limits`: other threads see the change while the block
    runs.

    Parameters
    ----------
    **changes
        New values by name, as :func:`set_limits`.

    Yields
    ------
    Limits
        The limits in force inside the block.

    Raises
    ------
    ValueError
        If a name is not a limit or a value is not a positive integer.
    """
    previous = set_limits(**changes)
    try:
        yield _current
    finally:
        set_limits(**previous.as_dict())


def refuse(what: str, value: Any, limit: str, unit: str = "") -> ValueError:
    """The ValueError for a size above a limit (for ``raise``), naming the field, its
    value and the limit.

    Parameters
    ----------
    what : str
        The field or the thing measured (``"teeth"``, ``"x.npz: array 'acc'"``).
    value : Any
        Its size.
    limit : str
        The name of the limit exceeded (a field of :class:`Limits`).
    unit : str
        Unit of the size, e.g. ``" bytes"`` (default none).

    Returns
    -------
    ValueError
        The error to raise.
    """
    bound = getattr(_current, limit)
    return ValueError(
        f"{what}: {value}{unit} is above the limit {limit} = {bound}{unit} "
        f"(gearcore.limits; gearcore.set_limits({limit}=...) raises it)"
    )
