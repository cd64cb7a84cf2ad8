"""Localized tooth defects: a stiffness loss and missing material (a pit or spall) on one
tooth, over the face and, optionally, part of the path of contact.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

from gearcore.gears._values import _positive, _real


@dataclass(frozen=True)
class ToothDefect:
    """A localized tooth defect (pit, spall) after Abd-elhalim et al. (*Dynamic
    Modeling of Vehicle Gearbox for Early Detection of Localized Tooth Defect*): while the
    damaged tooth is in contact its pair loses ``ΔK = width · k_unit`` of stiffness.

    Parameters
    ----------
    gear : ``"pinion"`` or ``"gear"``
        The member whose tooth is damaged.
    tooth : int
        Its index: tooth 0 of each meets the other's tooth 0 at mesh phase 0; the teeth
        are counted in the order they enter the mesh.
    width : float
        Defect width across the face, m (0 < width ≤ face width).
    depth : float or None
        An optional profile deviation, m, added to the error of that tooth's pairs
        (material missing: the pair takes load later).
    k_unit : float or None
        Stiffness per unit face width lost, N/m per m; ``None``: ``k_pair / b`` (the
        pair's stiffness scaled by ``1 − width/b``).
    extent : (float, float) or None
        Where on the flank the depth lies: ``(start, end)`` as fractions of the path of
        contact (0: the start of contact, near the driving pinion's root and the gear's
        tip; 1: its end), ``0 ≤ start < end ≤ 1``; the depth ramps in and out (C1) over
        a tenth of the extent at each edge. A pit, then: the mating flank loses contact
        over it where the load's deflection is smaller than the depth. The stiffness
        loss ``width · k_unit`` holds over the same extent (same ramps): a pit across
        part of the face takes that part's stiffness only while the contact crosses it.
        None: the depth and the loss over the tooth's whole contact.

    Raises
    ------
    ValueError
        If ``gear`` is neither, ``tooth`` is not a non-negative integer, ``width`` or
        ``k_unit`` is not positive and finite, ``depth`` is not finite, or ``extent`` is
        not two fractions with ``0 ≤ start < end ≤ 1``. (The face width bound is checked
        by :meth:`gearcore.Model.add_gear_mesh`.)
    """

    gear: str
    tooth: int
    width: float
    depth: float | None = None
    k_unit: float | None = None
    extent: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.gear not in ("pinion", "gear"):
            raise ValueError(f"gear must be 'pinion' or 'gear', got {self.gear!r}")
        if (
            isinstance(self.tooth, bool)
            or not isinstance(self.tooth, numbers.Integral)
            or self.tooth < 0
        ):
            raise ValueError(f"tooth must be a non-negative integer, got {self.tooth!r}")
        object.__setattr__(self, "tooth", int(self.tooth))
        object.__setattr__(self, "width", _positive(self.width, "width"))
        if self.depth is not None:
            object.__setattr__(self, "depth", _real(self.depth, "depth"))
        if self.k_unit is not None:
            object.__setattr__(self, "k_unit", _positive(self.k_unit, "k_unit"))
        if self.extent is not None:
            try:
                start, end = (_real(v, "extent") for v in self.extent)
            except (TypeError, ValueError):
                raise ValueError(
                    f"extent must be (start, end), fractions of the path of contact, "
                    f"got {self.extent!r}"
                ) from None
            if not (0.0 <= start < end <= 1.0):
                raise ValueError(
                    f"extent must satisfy 0 <= start < end <= 1 (fractions of the path of "
                    f"contact), got {self.extent!r}"
                )
            object.__setattr__(self, "extent", (start, end))

    def row(self) -> tuple[str, int, float, float, float, float, float]:
        """(gear, tooth, width, k_unit or 0, depth or 0, start, end) for the core.

        Returns
        -------
        tuple[str, int, float, float, float, float, float]
            gear, tooth, width (m), k_unit (N/m per m; 0: the default), depth (m), and
            the depth's extent (fractions of the path of contact; 0, 0: all of it).
        """
        start, end = self.extent if self.extent is not None else (0.0, 0.0)
        return (
            self.gear,
            self.tooth,
            self.width,
            self.k_unit or 0.0,
            self.depth or 0.0,
            start,
            end,
        )

    def __repr__(self) -> str:
        extra = "".join(
            f", {f}={getattr(self, f)!r}"
            for f in ("depth", "k_unit", "extent")
            if getattr(self, f) is not None
        )
        return f"gearcore.gears.ToothDefect({self.gear!r}, {self.tooth!r}, {self.width!r}{extra})"
