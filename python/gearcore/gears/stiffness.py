"""Tooth-pair mesh stiffness after ISO 6336-1:2006, clause 9 (Method B).

A mesh stiffness is described per tooth pair, :class:`PairStiffness`: the stiffness and
error of one pair of teeth over its contact, in the pinion angle from the pair's start of
contact. The mesh stiffness is the sum over the pairs in contact, the rectangular wave
being the case of a constant pair stiffness over ``ε_α`` mesh periods;
:meth:`gearcore.Model.add_gear_mesh` gives every pair its own contact, error and defects.
SI units: N/m (a pair's stiffness along the line of action), N/m² (per unit face width;
ISO quotes N/(mm·µm) = :data:`ISO_STIFFNESS_UNIT` N/m²).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from gearcore.gears._values import _positive, _real

ISO_STIFFNESS_UNIT = 1e9


"""1 N/(mm·µm) in N/m²: the unit of ISO 6336's stiffness per unit face width."""


LIGHT_LOAD = 1e5


"""N/m (100 N/mm): below this line load ``F_t K_A / b`` ISO 6336-1 reduces ``c'``."""


# ISO 6336-1:2006, Table 9 (Eq. 73): coefficients of the minimum flexibility q' of a tooth
# pair, mm·µm/N.
_ISO_C = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)


def _shift(coeffs: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Cubics (rows, ascending powers of u) re-expanded about u = d."""
    c0, c1, c2, c3 = coeffs.T
    return np.stack(
        [c0 + d * (c1 + d * (c2 + d * c3)), c1 + d * (2 * c2 + 3 * d * c3), c2 + 3 * d * c3, c3],
        axis=1,
    )


def _cubics(value: Any, n: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n, 4):
        raise ValueError(
            f"{what} must have one row of 4 cubic coefficients per segment "
            f"(shape ({n}, 4)), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite")
    return arr


class PairStiffness:
    """Stiffness and error of one tooth pair over its contact: the mesh element's input.

    Local phase s (rad of pinion angle) runs from 0, the pair's start of contact, to
    ``knots[-1] = L = ε·p``, ε the contact ratio of the profile and p the mesh period.
    Segment i covers ``[knots[i], knots[i+1]]`` with cubics in ``u = s − knots[i]``
    (ascending coefficients): the stiffness (N/m along the line of action; it may jump
    at knots, from and to zero at 0 and L) and the error (m, material missing on the
    pair's flanks: it opens the contact by e; continuous). The mesh stiffness is the sum
    over the pairs in contact, pair n starting at n·p: :meth:`mesh`.

    Build one with :meth:`GearPair.rectangular_wave`, :meth:`GearPair.sliced_stiffness`,
    :func:`rectangular_wave`, :func:`mesh_table`, or directly.

    Parameters
    ----------
    period : float
        The mesh period p, rad of pinion angle (2π/z_p; positive).
    knots : sequence of float, shape (n + 1,)
        Local phases of the segment ends, rad: from 0, increasing, to L ≥ p.
    stiffness : array_like, shape (n, 4)
        Ascending cubic coefficients of the stiffness per segment, N/m, N/m/rad,
        N/m/rad², N/m/rad³.
    error : array_like, shape (n, 4), or None
        The same for the error, m, m/rad, ...; None: no error.

    Raises
    ------
    ValueError
        If ``period`` is not positive, the knots do not start at 0 and increase, a
        coefficient array has another shape or is not finite, or ``L < p`` (contact
        ratio below 1).
    """

    def __init__(self, period: float, knots: npt.ArrayLike, stiffness: Any, error: Any = None):
        self.period = _positive(period, "period")
        k = np.asarray(knots, dtype=float)
        if k.ndim != 1 or k.size < 2:
            raise ValueError(f"knots must be a list of at least two phases, got {knots!r}")
        if k[0] != 0.0 or not np.all(np.diff(k) > 0) or not np.all(np.isfinite(k)):
            raise ValueError(
                f"knots must start at 0 (the start of contact) and increase, got {k.tolist()!r}"
            )
        n = k.size - 1
        self.knots = k
        self.stiffness = _cubics(stiffness, n, "stiffness")
        self.error = np.zeros((n, 4)) if error is None else _cubics(error, n, "error")
        eps = self.contact_ratio
        if eps < 1.0 - 1e-12:
            raise ValueError(
                f"the contact length covers {eps:.4f} mesh periods: the contact "
                "ratio must be at least 1"
            )
        for arr in (self.knots, self.stiffness, self.error):
            arr.setflags(write=False)

    # -- properties ------------------------------------------------------------------
    @property
    def contact_length(self) -> float:
        """L, rad of pinion angle."""
        return float(self.knots[-1])

    @property
    def contact_ratio(self) -> float:
        """L / p."""
        return self.contact_length / self.period

    @property
    def maximum(self) -> float:
        """The largest pair stiffness k_pair, N/m (sampled at 5 points per segment)."""
        s = np.linspace(0.0, 1.0, 5)
        h = np.diff(self.knots)
        return float(
            max(
                np.max(np.polynomial.polynomial.polyval(s * hi, c))
                for hi, c in zip(h, self.stiffness)
            )
        )

    @property
    def mean(self) -> float:
        """Mean mesh stiffness ``∫k ds / p``, N/m."""
        h = np.diff(self.knots)
        c = self.stiffness
        total = np.sum(h * (c[:, 0] + h * (c[:, 1] / 2 + h * (c[:, 2] / 3 + h * c[:, 3] / 4))))
        return float(total / self.period)

    # -- evaluation ------------------------------------------------------------------
    def _eval(self, coeffs: np.ndarray, s: Any, outside_zero: bool) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        i = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, len(self.knots) - 2)
        u = np.clip(s, 0.0, self.contact_length) - self.knots[i]
        c = coeffs[i]
        v = c[..., 0] + u * (c[..., 1] + u * (c[..., 2] + u * c[..., 3]))
        if outside_zero:
            v = np.where((s >= 0.0) & (s < self.contact_length), v, 0.0)
        return v

    def __call__(self, s: Any) -> np.ndarray:
        """Pair stiffness at local phase s, N/m (0 outside [0, L))."""
        return self._eval(self.stiffness, s, True)

    def error_at(self, s: Any) -> np.ndarray:
        """Pair error at local phase s, m (constant beyond the ends).

        Parameters
        ----------
        s : float or array_like
            Local phases from the pair's start of contact, rad of pinion angle; any shape.

        Returns
        -------
        numpy.ndarray
            The error, m, shape of ``s``.
        """
        return self._eval(self.error, s, False)

    def mesh(self, phi: Any) -> np.ndarray:
        """Mesh stiffness ``Σ_n k(φ − n p)`` at mesh phase φ, N/m (no defects; the
        element also interpolates small jumps, see :meth:`gearcore.Model.add_gear_mesh`).

        Parameters
        ----------
        phi : float or array_like
            Mesh phases, rad of pinion angle; any shape.

        Returns
        -------
        numpy.ndarray
            The mesh stiffness, N/m, shape of ``phi``.
        """
        phi = np.asarray(phi, dtype=float)
        frac = np.mod(phi, self.period)
        out = np.zeros_like(frac)
        for n in range(int(math.ceil(self.contact_ratio)) + 1):
            out = out + self(frac + n * self.period)
        return out

    def harmonics(self, orders: Iterable[int]) -> np.ndarray:
        """Complex Fourier coefficients ``c_n = (1/p) ∫_0^p k_m(φ) e^{−i 2π n φ/p} dφ`` of
        the mesh stiffness (c_0 is the mean), by 24-point Gauss–Legendre quadrature on
        every segment of the pair (exact to rounding for the orders of a few tens).

        Parameters
        ----------
        orders : iterable of int
            Harmonic orders n (per mesh period; 0 is the mean).

        Returns
        -------
        numpy.ndarray of complex, shape (len(orders),)
            ``c_n``, N/m, in the order of ``orders``.
        """
        x, w = np.polynomial.legendre.leggauss(24)
        orders = np.asarray(list(orders), dtype=float)
        out = np.zeros(orders.shape, dtype=complex)
        p = self.period
        for a, b, c in zip(self.knots[:-1], self.knots[1:], self.stiffness):
            # Each segment's contribution, its subintervals no longer than p/8.
            pieces = max(1, int(math.ceil((b - a) / (p / 8))))
            for j in range(pieces):
                lo = a + (b - a) * j / pieces
                hi = a + (b - a) * (j + 1) / pieces
                s = 0.5 * (hi + lo) + 0.5 * (hi - lo) * x
                k = np.polynomial.polynomial.polyval(s - a, c)
                phase = np.exp(-2j * math.pi * np.outer(orders, s) / p)
                out += 0.5 * (hi - lo) * phase @ (w * k)
        return out / p

    # -- building -------------------------------------------------------------------
    def scaled(self, factor: float) -> PairStiffness:
        """The same pair with the stiffness times ``factor``.

        Parameters
        ----------
        factor : float
            Multiplier of the stiffness, 1 (positive); the error is unchanged.

        Returns
        -------
        PairStiffness
            A new object.

        Raises
        ------
        ValueError
            If ``factor`` is not positive and finite.
        """
        return PairStiffness(
            self.period, self.knots, self.stiffness * _positive(factor, "factor"), self.error
        )

    def _resampled(self, knots: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Stiffness and error cubics on a finer set of knots inside [0, L]."""
        mid = 0.5 * (knots[:-1] + knots[1:])
        i = np.clip(np.searchsorted(self.knots, mid, side="right") - 1, 0, len(self.knots) - 2)
        d = knots[:-1] - self.knots[i]
        return _shift(self.stiffness[i], d), _shift(self.error[i], d)

    def with_error(self, s: Sequence[float], error: Sequence[float]) -> PairStiffness:
        """This stiffness with the error profile (transmission error, profile
        modification; m, positive where material is missing) given at local phases s in
        [0, L]: a not-a-knot cubic spline through the points (linear for two), constant
        beyond the first and last.

        Parameters
        ----------
        s : sequence of float, shape (n,)
            Local phases, rad of pinion angle, increasing within [0, L] (L the contact
            length); n ≥ 2.
        error : sequence of float, shape (n,)
            The error there, m (finite).

        Returns
        -------
        PairStiffness
            The same stiffness (N/m) on the knots merged with ``s``, with this error
            replacing the old one.

        Raises
        ------
        ValueError
            If ``s`` and ``error`` differ in length or have fewer than two values, ``s``
            does not increase within [0, L], or an error is not finite.
        """
        from scipy.interpolate import CubicSpline

        x = np.asarray(s, dtype=float)
        e = np.asarray(error, dtype=float)
        if x.ndim != 1 or x.shape != e.shape or x.size < 2:
            raise ValueError(
                f"s and error must be equal-length lists of at least two values, "
                f"got {x.size} and {e.size}"
            )
        if not (
            np.all(np.diff(x) > 0) and x[0] >= 0.0 and x[-1] <= self.contact_length * (1 + 1e-12)
        ):
            raise ValueError(
                f"s must increase within [0, L = {self.contact_length!r}], got {x.tolist()!r}"
            )
        if not np.all(np.isfinite(e)):
            raise ValueError("error must be finite")
        knots = np.unique(np.concatenate([self.knots, x]))
        k_c, _ = self._resampled(knots)
        spline = CubicSpline(x, e, bc_type="not-a-knot" if x.size > 3 else "natural")
        mid = 0.5 * (knots[:-1] + knots[1:])
        inside = (mid > x[0]) & (mid < x[-1])
        j = np.clip(np.searchsorted(x, mid, side="right") - 1, 0, x.size - 2)
        desc = spline.c[:, j].T  # descending powers about x[j]
        e_c = _shift(desc[:, ::-1], knots[:-1] - x[j])
        first, last = np.array([e[0], 0, 0, 0.0]), np.array([e[-1], 0, 0, 0.0])
        e_c = np.where(inside[:, None], e_c, np.where((mid <= x[0])[:, None], first, last))
        return PairStiffness(self.period, knots, k_c, e_c)

    @staticmethod
    def superpose(parts: Sequence[PairStiffness], shifts: Sequence[float]) -> PairStiffness:
        """The sum of pairs ``parts[j]`` starting contact ``shifts[j] >= 0`` later (all of
        the same period, the first shift 0): a sliced helical pair. Errors are taken
        from the first part.

        Parameters
        ----------
        parts : sequence of PairStiffness
            The pairs to add, all of one period.
        shifts : sequence of float
            Start of contact of each part, rad of pinion angle (one per part, the first
            0, none negative).

        Returns
        -------
        PairStiffness
            The summed stiffness, N/m, with the first part's error, m.

        Raises
        ------
        ValueError
            If the lengths differ or are zero, the shifts do not start at 0 or are
            negative, or the periods differ.
        """
        if not parts or len(parts) != len(shifts):
            raise ValueError("superpose needs one shift per part")
        p = parts[0].period
        if shifts[0] != 0 or any(d < 0 for d in shifts):
            raise ValueError(f"shifts must start at 0 and be non-negative, got {list(shifts)!r}")
        knots = np.unique(np.concatenate([part.knots + d for part, d in zip(parts, shifts)]))
        # Merge knots closer than rounding.
        knots = knots[np.concatenate([[True], np.diff(knots) > 1e-12 * knots[-1]])]
        mid = 0.5 * (knots[:-1] + knots[1:])
        k_c = np.zeros((len(knots) - 1, 4))
        for part, d in zip(parts, shifts):
            if abs(part.period - p) > 1e-12 * p:
                raise ValueError("superpose: all parts must have the same period")
            local = mid - d
            active = (local > 0) & (local < part.contact_length)
            i = np.clip(
                np.searchsorted(part.knots, local, side="right") - 1, 0, len(part.knots) - 2
            )
            shifted = _shift(part.stiffness[i], knots[:-1] - d - part.knots[i])
            k_c += np.where(active[:, None], shifted, 0.0)
        # The error of the first part, constant beyond its contact length.
        base = parts[0]
        start = np.minimum(knots[:-1], base.contact_length)
        i = np.clip(
            np.searchsorted(base.knots, np.minimum(mid, base.contact_length), side="right") - 1,
            0,
            len(base.knots) - 2,
        )
        e_c = _shift(base.error[i], start - base.knots[i])
        beyond = mid > base.contact_length
        e_c[beyond] = [float(base.error_at(base.contact_length)), 0.0, 0.0, 0.0]
        return PairStiffness(p, knots, k_c, e_c)

    # -- protocol ---------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, PairStiffness)
            and self.period == other.period
            and np.array_equal(self.knots, other.knots)
            and np.array_equal(self.stiffness, other.stiffness)
            and np.array_equal(self.error, other.error)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        def rows(a: np.ndarray) -> str:
            return (
                "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in a) + "]"
            )

        err = "" if not np.any(self.error) else f", error={rows(self.error)}"
        return (
            f"gearcore.gears.PairStiffness({self.period!r}, "
            f"{[float(v) for v in self.knots]!r}, {rows(self.stiffness)}{err})"
        )


def rectangular_wave(
    contact_ratio: float,
    period: float,
    *,
    mean: float | None = None,
    single: float | None = None,
    ratio: float = 2.0,
) -> PairStiffness:
    """The rectangular-wave mesh stiffness of contact ratio ε, as a tooth pair.

    The mesh stiffness alternates between ``ratio · k_s`` (double contact, a fraction
    ε − 1 of the period) and ``k_s`` (single contact); for ε ≥ 2 (ratio 2 only) between
    ``ceil(ε)`` and ``floor(ε)`` identical pairs. Give ``mean`` (N/m; then
    ``k_s = mean / ((ε − 1) ratio + 2 − ε)``) or ``single`` = k_s (N/m).

    Its Fourier coefficients are ``c_0 = mean``, ``|c_n| = (ratio − 1) k_s |sin(π n (ε−1))|
    / (π n)`` (a pulse train of duty ε − 1).

    Parameters
    ----------
    contact_ratio : float
        ε, 1 (at least 1).
    period : float
        Mesh period p, rad of pinion angle (2π/z_p; positive).
    mean : float or None
        Mean mesh stiffness, N/m (positive); give this or ``single``.
    single : float or None
        Single-contact stiffness k_s, N/m (positive); give this or ``mean``.
    ratio : float
        Double- over single-contact stiffness, 1 (positive; other than 2 only for
        1 ≤ ε < 2). Default 2.

    Returns
    -------
    PairStiffness
        One pair's stiffness, N/m, over its contact of ε·p, no error.

    Raises
    ------
    ValueError
        If ``contact_ratio`` is below 1, ``period``, ``ratio``, ``mean`` or ``single``
        is not positive, not exactly one of ``mean`` and ``single`` is given, or
        ``ratio`` is not 2 for ε ≥ 2.
    """
    eps = _real(contact_ratio, "contact_ratio")
    if eps < 1.0:
        raise ValueError(f"contact_ratio must be at least 1, got {contact_ratio!r}")
    p = _positive(period, "period")
    r = _positive(ratio, "ratio")
    if (mean is None) == (single is None):
        raise ValueError("give exactly one of mean and single")
    if eps >= 2.0 and r != 2.0:
        raise ValueError(
            f"ratio applies to 1 <= contact_ratio < 2 only (got contact_ratio "
            f"{eps!r}, ratio {ratio!r}); use ratio=2"
        )
    if single is None:
        k_s = _positive(mean, "mean") / ((eps - 1.0) * r + 2.0 - eps if eps < 2.0 else eps)
    else:
        k_s = _positive(single, "single")
    if r == 2.0 or eps == 1.0:
        return PairStiffness(p, [0.0, eps * p], [[k_s, 0.0, 0.0, 0.0]])
    # Shared (double contact) at the start and end of the pair's contact, alone between.
    shared = 0.5 * r * k_s
    knots = [0.0, (eps - 1.0) * p, p, eps * p]
    return PairStiffness(p, knots, [[shared, 0, 0, 0], [k_s, 0, 0, 0], [shared, 0, 0, 0]])


def mesh_table(
    phases: npt.ArrayLike,
    stiffness: npt.ArrayLike,
    period: float,
    *,
    contact_ratio: float | None = None,
) -> PairStiffness:
    """A mesh stiffness given over one mesh period, as tooth pairs.

    Parameters
    ----------
    phases : list of float
        Mesh phases in [0, period), increasing (rad of pinion angle; 0 = start of contact
        of pinion tooth 0); at least 3.
    stiffness : list of float
        The mesh stiffness there, N/m (> 0). Interpolated by a periodic cubic spline
        (smooth, C², periodic).
    period : float
        The mesh period p, rad of pinion angle (2π/z_p; positive).
    contact_ratio : float or None
        ``None``: one virtual pair per mesh period carries the whole mesh stiffness
        (pairs tile the period; their entry and exit jumps cancel, so no events). ε ≥ 1:
        pairs of contact length ε·p, sharing the mesh stiffness equally while several
        are in contact — per-pair separation and defects then act on the actual pairs.

    Returns
    -------
    PairStiffness
        One pair's stiffness, N/m, over its contact (p or ε·p), no error; its
        :meth:`PairStiffness.mesh` reproduces the spline.

    Raises
    ------
    ValueError
        If ``period`` is not positive, ``phases`` and ``stiffness`` differ in length or
        have fewer than 3 values, ``phases`` do not increase within [0, period), a
        stiffness is not positive and finite, or ``contact_ratio`` is below 1.
    """
    from scipy.interpolate import CubicSpline

    p = _positive(period, "period")
    x = np.asarray(phases, dtype=float)
    y = np.asarray(stiffness, dtype=float)
    if x.ndim != 1 or x.shape != y.shape or x.size < 3:
        raise ValueError(
            f"phases and stiffness must be equal-length lists of at least 3 values, "
            f"got {x.size} and {y.size}"
        )
    if not (np.all(np.diff(x) > 0) and x[0] >= 0.0 and x[-1] < p):
        raise ValueError(f"phases must increase within [0, period={p!r}), got {x.tolist()!r}")
    if not (np.all(np.isfinite(y)) and np.all(y > 0)):
        raise ValueError(f"stiffness must be positive, got {y.tolist()!r}")
    spline = CubicSpline(
        np.append(x, x[0] + p), np.append(y, y[0]), bc_type="periodic", extrapolate="periodic"
    )
    eps = 1.0 if contact_ratio is None else _real(contact_ratio, "contact_ratio")
    if eps < 1.0:
        raise ValueError(f"contact_ratio must be at least 1, got {contact_ratio!r}")
    L = eps * p
    m = int(math.ceil(eps)) + 1
    cand = [x + j * p for j in range(-1, m + 1)] + [
        np.arange(-1, m + 1) * p,
        L - np.arange(-1, m + 1) * p,
        [0.0, L],
    ]
    knots = np.unique(np.concatenate(cand))
    knots = knots[(knots >= 0.0) & (knots <= L)]
    knots = knots[np.concatenate([[True], np.diff(knots) > 1e-12 * L])]
    knots[-1] = L
    mid = 0.5 * (knots[:-1] + knots[1:])
    # The spline's own piece about each new knot (periodic), re-expanded there.
    local_mid = np.mod(mid - x[0], p) + x[0]
    j = np.clip(np.searchsorted(spline.x, local_mid, side="right") - 1, 0, len(spline.x) - 2)
    desc = spline.c[:, j].T
    # The start's offset in spline piece j, through the midpoint (no wrap-around).
    k_c = _shift(desc[:, ::-1], local_mid - spline.x[j] - 0.5 * np.diff(knots))
    # Pairs in contact at each piece: those d with 0 <= s - d p < L.
    counts = np.array([sum(1 for d in range(-m, m + 1) if 0 <= s - d * p < L) for s in mid])
    return PairStiffness(p, knots, k_c / counts[:, None])
