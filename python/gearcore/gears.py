"""Involute gear geometry and tooth-pair mesh stiffness.

SI units throughout: m, rad, N/m (a pair's stiffness along the line of action), N/m²
(stiffness per unit face width; ISO quotes N/(mm·µm) = :data:`ISO_STIFFNESS_UNIT` N/m²).
Angles are radians: ``20 * gearcore.units.deg``.

The geometry follows ISO 21771:2007 (cylindrical involute gears and gear pairs), the
stiffness ISO 6336-1:2006, clause 9 (Method B). A mesh stiffness is described per tooth
pair, :class:`PairStiffness`: the stiffness and error of one pair of teeth over its
contact, in the pinion angle from the pair's start of contact. The mesh stiffness is the
sum over the pairs in contact, the rectangular wave being the case of a constant pair
stiffness over ``ε_α`` mesh periods; :meth:`gearcore.Model.add_gear_mesh` gives every
pair its own contact, error and defects.

Examples
--------
>>> import gearcore as gc
>>> deg = gc.units.deg
>>> pinion = gc.gears.Gear(20, 3e-3, 20 * deg, 0.02)
>>> wheel = gc.gears.Gear(31, 3e-3, 20 * deg, 0.02)
>>> pair = gc.gears.GearPair(pinion, wheel)
>>> round(pair.contact_ratio, 4)
1.6088
>>> k = pair.rectangular_wave()           # mean = c_gamma_alpha * b
>>> round(k.mean / pair.mean_mesh_stiffness(), 12)
1.0
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt

from gearcore import _checks, limits

ISO_STIFFNESS_UNIT = 1e9
"""1 N/(mm·µm) in N/m²: the unit of ISO 6336's stiffness per unit face width."""

MIN_TEETH = 5
"""Fewest teeth accepted for a gear (below that no involute pinion is usable)."""

LIGHT_LOAD = 1e5
"""N/m (100 N/mm): below this line load ``F_t K_A / b`` ISO 6336-1 reduces ``c'``."""

# ISO 6336-1:2006, Table 9 (Eq. 73): coefficients of the minimum flexibility q' of a tooth
# pair, mm·µm/N.
_ISO_C = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)


# -- argument checks ----------------------------------------------------------------------
def _real(value: Any, name: str) -> float:
    """A finite real number (:func:`gearcore._checks.real` plus finiteness)."""
    out = _checks.real(value, name)
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def _positive(value: Any, name: str) -> float:
    out = _real(value, name)
    if not out > 0.0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return out


def _angle(value: Any, name: str, low: float, high: float, unit_hint: bool = True) -> float:
    out = _real(value, name)
    if not low <= out < high:
        hint = " (radians: use gearcore.units.deg)" if unit_hint else ""
        raise ValueError(f"{name} must lie in [{low:g}, {high:g}) rad{hint}, got {value!r}")
    return out


def _teeth(value: Any, name: str = "teeth") -> int:
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, numbers.Real)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, numbers.Integral):
        z = int(value)
    else:
        v = float(value)
        if not (math.isfinite(v) and v.is_integer()):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        z = int(v)
    if z < MIN_TEETH:
        raise ValueError(f"{name} must be at least {MIN_TEETH} (too few teeth), got {value!r}")
    if z > limits.get().max_teeth:  # the core allocates per tooth: 1e9 teeth is 15 GB
        raise limits.refuse(name, z, "max_teeth")
    return z


def involute(alpha: float) -> float:
    """The involute function ``inv α = tan α − α`` (ISO 21771, Eq. 21).

    Parameters
    ----------
    alpha : float
        Pressure angle, rad.

    Returns
    -------
    float
        ``inv α``, rad.
    """
    return math.tan(alpha) - alpha


def inverse_involute(value: float) -> float:
    """The angle α in [0, π/2) with ``inv α = value`` (Newton from the cube-root start).

    Parameters
    ----------
    value : float
        ``inv α``, rad (non-negative, finite).

    Returns
    -------
    float
        α, rad, converged to about 1e-15 relative.

    Raises
    ------
    ValueError
        If ``value`` is negative or not finite.
    """
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"inverse_involute: value must be a non-negative number, got {value!r}")
    if value == 0.0:
        return 0.0
    a = min((3.0 * value) ** (1.0 / 3.0), 1.5)  # inv α ≈ α³/3 for small α
    for _ in range(60):
        f = math.tan(a) - a - value
        step = f / math.tan(a) ** 2  # d(inv α)/dα = tan² α
        a -= step
        if abs(step) <= 1e-15 * max(a, 1.0):
            break
    return a


# -- the gears ----------------------------------------------------------------------------
class _Toothing:
    """Transverse quantities shared by gears and racks (needs module, pressure_angle,
    helix_angle)."""

    # Declared for the type checker: the dataclass fields of Gear and Rack (_Toothing is
    # no dataclass, so these add no fields).
    module: float
    pressure_angle: float
    helix_angle: float

    @property
    def transverse_module(self) -> float:
        """m_t = m_n / cos β, m (ISO 21771, Eq. 5)."""
        return self.module / math.cos(self.helix_angle)

    @property
    def transverse_pressure_angle(self) -> float:
        """α_t = atan(tan α_n / cos β), rad (ISO 21771, Eq. 4)."""
        return math.atan(math.tan(self.pressure_angle) / math.cos(self.helix_angle))


@dataclass(frozen=True)
class Gear(_Toothing):
    """An external involute spur or helical gear (ISO 21771:2007).

    Parameters
    ----------
    teeth : int
        Number of teeth, at least :data:`MIN_TEETH` and at most
        :mod:`gearcore.limits` ``max_teeth`` (100 000 by default).
    module : float
        Normal module m_n, m.
    pressure_angle : float
        Normal pressure angle α_n of the basic rack, rad.
    face_width : float
        b, m.
    helix_angle : float
        β at the reference circle, rad (its magnitude: the mating gear has the opposite
        hand). 0 for spur gears.
    profile_shift : float
        Profile shift coefficient x (the rack cutter moved by x·m_n away from the centre).
    addendum : float
        Addendum coefficient h_a* (tip radius ``r + m_n (h_a* + x)``; no tip shortening).
    dedendum : float
        Dedendum coefficient of the basic rack, h_fP/m_n (ISO 6336-1's C_B reads it).

    Raises
    ------
    ValueError
        If ``teeth`` is not an integer of at least :data:`MIN_TEETH` (at most
        ``max_teeth``, :mod:`gearcore.limits`), ``module``, ``face_width``, ``addendum``
        or ``dedendum`` is not positive and finite,
        ``pressure_angle`` is outside [1e-3, π/3) rad, ``helix_angle`` outside
        (−π/3, π/3) rad, or ``profile_shift`` is not finite.
    """

    teeth: int
    module: float
    pressure_angle: float
    face_width: float
    helix_angle: float = 0.0
    profile_shift: float = 0.0
    addendum: float = 1.0
    dedendum: float = 1.25

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "teeth", _teeth(self.teeth))
        set_(self, "module", _positive(self.module, "module"))
        set_(
            self, "pressure_angle", _angle(self.pressure_angle, "pressure_angle", 1e-3, math.pi / 3)
        )
        set_(self, "face_width", _positive(self.face_width, "face_width"))
        set_(
            self,
            "helix_angle",
            abs(_angle(self.helix_angle, "helix_angle", -math.pi / 3, math.pi / 3)),
        )
        set_(self, "profile_shift", _real(self.profile_shift, "profile_shift"))
        set_(self, "addendum", _positive(self.addendum, "addendum"))
        set_(self, "dedendum", _positive(self.dedendum, "dedendum"))

    @property
    def base_helix_angle(self) -> float:
        """β_b = asin(sin β cos α_n), rad (ISO 21771, Eq. 16)."""
        return math.asin(math.sin(self.helix_angle) * math.cos(self.pressure_angle))

    @property
    def pitch_radius(self) -> float:
        """Reference radius r = z m_t / 2, m (ISO 21771, Eq. 6)."""
        return 0.5 * self.teeth * self.transverse_module

    @property
    def base_radius(self) -> float:
        """r_b = r cos α_t, m (ISO 21771, Eq. 14)."""
        return self.pitch_radius * math.cos(self.transverse_pressure_angle)

    @property
    def tip_radius(self) -> float:
        """r_a = r + m_n (h_a* + x), m (ISO 21771, Eq. 49 without tip alteration)."""
        return self.pitch_radius + self.module * (self.addendum + self.profile_shift)

    @property
    def root_radius(self) -> float:
        """r_f = r − m_n (h_f* − x), m (ISO 21771, Eq. 52)."""
        return self.pitch_radius - self.module * (self.dedendum - self.profile_shift)

    @property
    def base_pitch(self) -> float:
        """Transverse base pitch p_bt = π m_t cos α_t = 2π r_b / z, m (ISO 21771, Eq. 19)."""
        return 2.0 * math.pi * self.base_radius / self.teeth

    @property
    def virtual_teeth(self) -> float:
        """z_n = z / (cos² β_b cos β) (ISO 21771, Eq. 22; ISO 6336-1 reads it for q')."""
        return self.teeth / (math.cos(self.base_helix_angle) ** 2 * math.cos(self.helix_angle))

    @property
    def transverse_thickness(self) -> float:
        """Reference transverse tooth thickness s_t = m_t (π/2 + 2 x tan α_n), m (no
        thinning for backlash; ISO 21771, Eq. 35)."""
        return self.transverse_module * (
            0.5 * math.pi + 2.0 * self.profile_shift * math.tan(self.pressure_angle)
        )

    def __repr__(self) -> str:
        extra = "".join(
            f", {f}={getattr(self, f)!r}"
            for f, d in (
                ("helix_angle", 0.0),
                ("profile_shift", 0.0),
                ("addendum", 1.0),
                ("dedendum", 1.25),
            )
            if getattr(self, f) != d
        )
        return (
            f"gearcore.gears.Gear({self.teeth!r}, {self.module!r}, {self.pressure_angle!r}, "
            f"{self.face_width!r}{extra})"
        )


@dataclass(frozen=True)
class Rack(_Toothing):
    """A straight involute rack: the basic rack profile of ``module`` and
    ``pressure_angle`` (ISO 53 for the defaults), mating with a :class:`Gear` in a
    :class:`GearPair` (the rack mesh's geometry; :meth:`gearcore.Model.add_rack_mesh`).

    Parameters
    ----------
    module : float
        Normal module m_n, m.
    pressure_angle : float
        Normal pressure angle α_n, rad.
    face_width : float
        b, m.
    helix_angle : float
        β, rad (its magnitude); 0 for a spur rack.
    addendum : float
        The rack's addendum coefficient (its tip line ``addendum·m_n`` from the
        reference line towards the pinion).
    dedendum : float
        Dedendum coefficient, h_fP/m_n (ISO 6336-1's C_B reads it).

    Raises
    ------
    ValueError
        As :class:`Gear` for the same fields.
    """

    module: float
    pressure_angle: float
    face_width: float
    helix_angle: float = 0.0
    addendum: float = 1.0
    dedendum: float = 1.25

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "module", _positive(self.module, "module"))
        set_(
            self, "pressure_angle", _angle(self.pressure_angle, "pressure_angle", 1e-3, math.pi / 3)
        )
        set_(self, "face_width", _positive(self.face_width, "face_width"))
        set_(
            self,
            "helix_angle",
            abs(_angle(self.helix_angle, "helix_angle", -math.pi / 3, math.pi / 3)),
        )
        set_(self, "addendum", _positive(self.addendum, "addendum"))
        set_(self, "dedendum", _positive(self.dedendum, "dedendum"))

    teeth = None
    profile_shift = 0.0

    @property
    def pitch(self) -> float:
        """Transverse pitch along the rack π m_t, m."""
        return math.pi * self.transverse_module

    def __repr__(self) -> str:
        extra = "".join(
            f", {f}={getattr(self, f)!r}"
            for f, d in (("helix_angle", 0.0), ("addendum", 1.0), ("dedendum", 1.25))
            if getattr(self, f) != d
        )
        return (
            f"gearcore.gears.Rack({self.module!r}, {self.pressure_angle!r}, "
            f"{self.face_width!r}{extra})"
        )


class GearPair:
    """A pinion meshing with a gear or a rack: working geometry and ISO 6336 stiffness.

    Parameters
    ----------
    pinion : Gear
        The driving gear (its angle is the mesh phase's).
    gear : Gear or Rack
        Same normal module, pressure angle and helix angle as the pinion.
    centre_distance : float or None
        Working centre distance a_w, m. ``None``: the zero-backlash distance of the
        profile shifts (ISO 21771, Eq. 61). A larger one opens backlash
        (:attr:`backlash`). Not for a rack (its reference line sits at x·m_n).

    Raises
    ------
    ValueError
        Mismatched module / pressure angle / helix angle, a centre distance below the
        zero-backlash one, interference (a tip beyond the other gear's base tangency
        point), or a transverse contact ratio ε_α < 1.
    """

    def __init__(self, pinion: Gear, gear: Gear | Rack, centre_distance: float | None = None):
        if not isinstance(pinion, Gear):
            raise ValueError(f"pinion must be a gearcore.gears.Gear, got {pinion!r}")
        if not isinstance(gear, (Gear, Rack)):
            raise ValueError(f"gear must be a gearcore.gears.Gear or Rack, got {gear!r}")
        for what in ("module", "pressure_angle", "helix_angle"):
            a, b = getattr(pinion, what), getattr(gear, what)
            if abs(a - b) > 1e-12 * max(abs(a), 1.0):
                raise ValueError(f"pinion and gear must have the same {what}, got {a!r} and {b!r}")
        self.pinion = pinion
        self.gear = gear
        self.is_rack = isinstance(gear, Rack)
        alpha_t = pinion.transverse_pressure_angle
        self._alpha_w: float
        self._a_w: float | None  # None exactly for a rack
        if isinstance(gear, Rack):
            if centre_distance is not None:
                raise ValueError(
                    f"centre_distance does not apply to a rack pair, got {centre_distance!r}"
                )
            self._alpha_w = alpha_t
            self._a_w = None
        else:
            z1, z2 = pinion.teeth, gear.teeth
            x1, x2 = pinion.profile_shift, gear.profile_shift
            inv_w = involute(alpha_t) + 2.0 * math.tan(pinion.pressure_angle) * (x1 + x2) / (
                z1 + z2
            )
            alpha_w0 = inverse_involute(inv_w)
            a_w0 = (pinion.base_radius + gear.base_radius) / math.cos(alpha_w0)
            if centre_distance is None:
                alpha_w, a_w = alpha_w0, a_w0
            else:
                a_w = _positive(centre_distance, "centre_distance")
                if a_w < a_w0 * (1.0 - 1e-12):
                    raise ValueError(
                        f"centre_distance must be at least the zero-backlash distance "
                        f"{a_w0!r} m of these profile shifts, got {centre_distance!r}"
                    )
                alpha_w = math.acos((pinion.base_radius + gear.base_radius) / a_w)
            self._alpha_w, self._a_w = alpha_w, a_w
        self._centre_distance_arg = centre_distance
        # Interference: the path of contact must stay between the base tangency points.
        sw = math.sin(self._alpha_w)
        ra1, rb1 = pinion.tip_radius, pinion.base_radius
        if isinstance(gear, Rack):
            rack_part = (gear.addendum - pinion.profile_shift) * pinion.module / math.sin(alpha_t)
            if rack_part > rb1 * math.tan(alpha_t) * (1.0 + 1e-12):
                raise ValueError(
                    f"the rack's tip line reaches below the pinion's base tangency point "
                    f"(undercut of a {pinion.teeth}-tooth pinion with profile_shift "
                    f"{pinion.profile_shift!r}): raise the pinion's profile_shift"
                )
        else:
            ra2, rb2 = gear.tip_radius, gear.base_radius
            line = a_w * sw
            for who, (ra, rb) in (("gear", (ra2, rb2)), ("pinion", (ra1, rb1))):
                if math.sqrt(ra * ra - rb * rb) > line * (1.0 + 1e-12):
                    other = "pinion" if who == "gear" else "gear"
                    raise ValueError(
                        f"interference: the {who}'s tip passes the {other}'s base tangency "
                        f"point ({who} teeth {getattr(self, who).teeth}, profile shifts "
                        f"{pinion.profile_shift!r}, {gear.profile_shift!r})"
                    )
        eps = self.contact_ratio
        if eps < 1.0:
            raise ValueError(
                f"transverse contact ratio eps_alpha = {eps:.4f} < 1: the teeth lose contact "
                f"between pairs (module {pinion.module!r}, teeth {pinion.teeth}/"
                f"{getattr(gear, 'teeth', 'rack')}, profile shifts {pinion.profile_shift!r}/"
                f"{gear.profile_shift!r}, addendum {pinion.addendum!r})"
            )

    # -- geometry ---------------------------------------------------------------------
    @property
    def face_width(self) -> float:
        """The common face width b = min(b_1, b_2), m."""
        return min(self.pinion.face_width, self.gear.face_width)

    @property
    def ratio(self) -> float:
        """Gear ratio z_2 / z_1 (infinite for a rack)."""
        gear = self.gear
        return math.inf if isinstance(gear, Rack) else gear.teeth / self.pinion.teeth

    @property
    def working_pressure_angle(self) -> float:
        """α_wt, rad: ``inv α_wt = inv α_t + 2 tan α_n (x_1 + x_2)/(z_1 + z_2)`` at the
        zero-backlash distance (ISO 21771, Eq. 59), ``cos α_wt = (r_b1 + r_b2)/a_w``
        otherwise; α_t for a rack."""
        return self._alpha_w

    @property
    def centre_distance(self) -> float | None:
        """Working centre distance a_w = (r_b1 + r_b2)/cos α_wt, m (None for a rack)."""
        return self._a_w

    @property
    def base_pitch(self) -> float:
        """Transverse base pitch p_bt, m."""
        return self.pinion.base_pitch

    @property
    def contact_ratio(self) -> float:
        """Transverse contact ratio ε_α = g_α / p_bt (ISO 21771, Eqs. 69–70):
        ``g_α = √(r_a1² − r_b1²) + √(r_a2² − r_b2²) − a_w sin α_wt``; for a rack the
        gear's part is ``(h_a,rack − x_1) m_n / sin α_t − r_b1 tan α_t`` replacing the
        second root and the centre-distance term."""
        return self.line_of_action_length / self.base_pitch

    @property
    def line_of_action_length(self) -> float:
        """Length of the path of contact g_α, m."""
        p, gear = self.pinion, self.gear
        ra1, rb1 = p.tip_radius, p.base_radius
        first = math.sqrt(ra1 * ra1 - rb1 * rb1)
        if isinstance(gear, Rack):
            alpha_t = p.transverse_pressure_angle
            return (
                first
                - rb1 * math.tan(alpha_t)
                + (gear.addendum - p.profile_shift) * p.module / math.sin(alpha_t)
            )
        a_w = self._a_w
        assert a_w is not None  # set in __init__ for every pair with a gear
        ra2, rb2 = gear.tip_radius, gear.base_radius
        return first + math.sqrt(ra2 * ra2 - rb2 * rb2) - a_w * math.sin(self._alpha_w)

    @property
    def overlap_ratio(self) -> float:
        """ε_β = b sin β / (π m_n) (ISO 21771, Eq. 71)."""
        return self.face_width * math.sin(self.pinion.helix_angle) / (math.pi * self.pinion.module)

    @property
    def total_contact_ratio(self) -> float:
        """ε_γ = ε_α + ε_β."""
        return self.contact_ratio + self.overlap_ratio

    @property
    def pitch_point_phase(self) -> float:
        """Local phase s_P (rad of pinion angle) at which a tooth pair passes the pitch
        point: the approach path (from the start of contact, where the gear's or rack's
        tip line crosses the line of action, to the pitch point) over r_b1. Approach
        ``√(r_a2² − r_b2²) − r_b2 tan α_wt`` for a gear, ``(h_a,rack − x_1) m_n / sin α_t``
        for a rack (ISO 21771's path of contact split at the pitch point)."""
        p, gear = self.pinion, self.gear
        if isinstance(gear, Rack):
            approach = (
                (gear.addendum - p.profile_shift) * p.module / math.sin(p.transverse_pressure_angle)
            )
        else:
            rb2 = gear.base_radius
            approach = math.sqrt(gear.tip_radius**2 - rb2**2) - rb2 * math.tan(self._alpha_w)
        return approach / p.base_radius

    @property
    def working_pitch_radii(self) -> tuple[float, float]:
        """(r_w1, r_w2) = r_b/cos α_wt, m (the rack's is infinite)."""
        r1 = self.pinion.base_radius / math.cos(self._alpha_w)
        gear = self.gear
        return r1, (
            math.inf if isinstance(gear, Rack) else gear.base_radius / math.cos(self._alpha_w)
        )

    @property
    def mesh_period(self) -> float:
        """Mesh period in pinion angle, 2π/z_1, rad."""
        return 2.0 * math.pi / self.pinion.teeth

    @property
    def base_radii(self) -> tuple[float, float]:
        """(r_b1, r_b2), m: the coefficients of δ = r_b1 θ_p − r_b2 θ_g."""
        gear = self.gear
        if isinstance(gear, Rack):
            raise ValueError("a rack has no base radius; the rack mesh is not a gear mesh")
        return self.pinion.base_radius, gear.base_radius

    def working_tooth_half_angle(self, member: int) -> float:
        """Half the tooth thickness on the working pitch circle as an angle,
        ``s_w/(2 r_w) = s_t/(2 r) + inv α_t − inv α_wt`` (ISO 21771, Eq. 36), rad, of the
        pinion (member 0) or gear (1).

        Parameters
        ----------
        member : int
            0 for the pinion, 1 for the gear (any other value is read as the gear).

        Returns
        -------
        float
            The half angle, rad.

        Raises
        ------
        ValueError
            If the gear (member 1) is a rack.
        """
        g = self.pinion if member == 0 else self.gear
        if isinstance(g, Rack):
            raise ValueError("a rack has no working pitch circle")
        return (
            g.transverse_thickness / (2.0 * g.pitch_radius)
            + involute(g.transverse_pressure_angle)
            - involute(self._alpha_w)
        )

    @property
    def backlash(self) -> float:
        """Backlash along the transverse line of action at the working centre distance, m
        (0 at the zero-backlash distance; the teeth carry no thinning). From the working
        circular backlash ``j_wt = p_wt − s_w1 − s_w2`` with
        ``s_wi = 2 r_wi (s_ti/(2 r_i) + inv α_t − inv α_wt)`` (ISO 21771, Eq. 36) as
        ``j_wt cos α_wt``."""
        gear = self.gear
        if isinstance(gear, Rack) or self._centre_distance_arg is None:
            return 0.0
        aw, at = self._alpha_w, self.pinion.transverse_pressure_angle
        total = 0.0
        for g in (self.pinion, gear):
            r_w = g.base_radius / math.cos(aw)
            total += (
                2.0
                * r_w
                * (g.transverse_thickness / (2.0 * g.pitch_radius) + involute(at) - involute(aw))
            )
        p_w = 2.0 * math.pi * (self.pinion.base_radius / math.cos(aw)) / self.pinion.teeth
        return max(p_w - total, 0.0) * math.cos(aw)

    # -- ISO 6336-1 stiffness ---------------------------------------------------------
    def theoretical_single_stiffness(self) -> float:
        """c'_th = 1/q', N/m² (ISO 6336-1:2006, Eqs. 72–73, Table 9):
        ``q' = C1 + C2/z_n1 + C3/z_n2 + C4 x_1 + C5 x_1/z_n1 + C6 x_2 + C7 x_2/z_n2
        + C8 x_1² + C9 x_2²`` in mm·µm/N, z_n the virtual numbers of teeth; a rack has
        ``1/z_n2 = 0`` and ``x_2 = 0``. ISO states the fit for x_1 ≥ x_2 and
        −0.5 ≤ x_1 + x_2 ≤ 2.

        Returns
        -------
        float
            c'_th, N/m².
        """
        c = _ISO_C
        zn1, x1 = self.pinion.virtual_teeth, self.pinion.profile_shift
        gear = self.gear
        inv_zn2 = 0.0 if isinstance(gear, Rack) else 1.0 / gear.virtual_teeth
        x2 = 0.0 if isinstance(gear, Rack) else gear.profile_shift
        q = (
            c[0]
            + c[1] / zn1
            + c[2] * inv_zn2
            + c[3] * x1
            + c[4] * x1 / zn1
            + c[5] * x2
            + c[6] * x2 * inv_zn2
            + c[7] * x1 * x1
            + c[8] * x2 * x2
        )
        return ISO_STIFFNESS_UNIT / q

    def basic_rack_factor(self) -> float:
        """C_B = ½ Σ [1 + 0.5 (1.2 − h_fP/m_n)] [1 − 0.02 (20° − α_Pn)] over both
        members (ISO 6336-1:2006, Eq. 76; α_Pn in degrees); 0.975 for the ISO 53 rack.

        Returns
        -------
        float
            C_B, 1.
        """
        out = 0.0
        for g in (self.pinion, self.gear):
            out += (1.0 + 0.5 * (1.2 - g.dedendum)) * (
                1.0 - 0.02 * (20.0 - math.degrees(g.pressure_angle))
            )
        return 0.5 * out

    def single_stiffness(
        self,
        load_per_width: float | None = None,
        *,
        C_M: float = 0.8,
        C_R: float = 1.0,
        C_B: float | None = None,
    ) -> float:
        """ISO 6336-1 Method B single stiffness c' (the maximum stiffness of one tooth
        pair per unit face width), N/m²:
        ``c' = c'_th C_M C_R C_B cos β`` (ISO 6336-1:2006, Eq. 71), with C_M = 0.8 (the
        theoretical-to-measured correction), C_R = 1 (solid gear blanks), C_B
        :meth:`basic_rack_factor`.

        Parameters
        ----------
        load_per_width : float or None
            The line load ``F_t K_A / b``, N/m. Below 100 N/mm (:data:`LIGHT_LOAD`) ISO
            reduces the stiffness: ``c' · ((F_t K_A/b) / 100 N/mm)^0.25`` (ISO
            6336-1:2006, Eq. 71's note; the 1996 edition's factor was linear). ``None``:
            no correction (a load of at least 100 N/mm).
        C_M : float
            Theoretical-to-measured correction, 1 (default 0.8).
        C_R : float
            Gear blank factor, 1 (default 1: solid blanks).
        C_B : float or None
            Basic rack factor, 1; None: :meth:`basic_rack_factor`.

        Returns
        -------
        float
            c', N/m².

        Raises
        ------
        ValueError
            If ``load_per_width``, ``C_M``, ``C_R`` or ``C_B`` is not positive and finite.
        """
        c = self.theoretical_single_stiffness() * _positive(C_M, "C_M") * _positive(C_R, "C_R")
        c *= self.basic_rack_factor() if C_B is None else _positive(C_B, "C_B")
        c *= math.cos(self.pinion.helix_angle)
        if load_per_width is not None:
            w = _positive(load_per_width, "load_per_width")
            if w < LIGHT_LOAD:
                c *= (w / LIGHT_LOAD) ** 0.25
        return c

    def mesh_stiffness_iso(self, load_per_width: float | None = None, **factors: float) -> float:
        """Mean mesh stiffness per unit face width ``c_γα = c'(0.75 ε_α + 0.25)``, N/m²
        (ISO 6336-1:2006, Eq. 74; ISO allows up to 10 % less for spur gears with
        ε_α < 1.2, not applied here). ``factors``: C_M, C_R, C_B of
        :meth:`single_stiffness`.

        Parameters
        ----------
        load_per_width : float or None
            The line load ``F_t K_A / b``, N/m; None: no light-load correction
            (:meth:`single_stiffness`).
        **factors : float
            ``C_M``, ``C_R``, ``C_B`` (1) of :meth:`single_stiffness`.

        Returns
        -------
        float
            c_γα, N/m².

        Raises
        ------
        ValueError
            If ``load_per_width`` or a factor is not positive and finite.
        TypeError
            If a keyword of ``factors`` is not ``C_M``, ``C_R`` or ``C_B``.
        """
        return self.single_stiffness(load_per_width, **factors) * (0.75 * self.contact_ratio + 0.25)

    def mean_mesh_stiffness(self, load_per_width: float | None = None, **factors: float) -> float:
        """``c_γα · b``, N/m: the mean mesh stiffness along the line of action.

        Parameters
        ----------
        load_per_width : float or None
            The line load ``F_t K_A / b``, N/m; None: no light-load correction
            (:meth:`single_stiffness`).
        **factors : float
            ``C_M``, ``C_R``, ``C_B`` (1) of :meth:`single_stiffness`.

        Returns
        -------
        float
            ``c_γα · b``, N/m.

        Raises
        ------
        ValueError
            If ``load_per_width`` or a factor is not positive and finite.
        TypeError
            If a keyword of ``factors`` is not ``C_M``, ``C_R`` or ``C_B``.
        """
        return self.mesh_stiffness_iso(load_per_width, **factors) * self.face_width

    def pair_stiffness(self, load_per_width: float | None = None, **factors: float) -> float:
        """``c' · b``, N/m: one tooth pair's (maximum) stiffness.

        Parameters
        ----------
        load_per_width : float or None
            The line load ``F_t K_A / b``, N/m; None: no light-load correction
            (:meth:`single_stiffness`).
        **factors : float
            ``C_M``, ``C_R``, ``C_B`` (1) of :meth:`single_stiffness`.

        Returns
        -------
        float
            ``c' · b``, N/m.

        Raises
        ------
        ValueError
            If ``load_per_width`` or a factor is not positive and finite.
        TypeError
            If a keyword of ``factors`` is not ``C_M``, ``C_R`` or ``C_B``.
        """
        return self.single_stiffness(load_per_width, **factors) * self.face_width

    # -- mesh stiffness models --------------------------------------------------------
    def rectangular_wave(
        self,
        ratio: float = 2.0,
        *,
        scaled: bool = True,
        load_per_width: float | None = None,
        **factors: float,
    ) -> PairStiffness:
        """The rectangular-wave mesh stiffness of ε_α, per tooth pair.

        Parameters
        ----------
        ratio : float
            Stiffness in double contact over that in single contact (2: two identical
            pairs). For ratio ≠ 2 a pair carries ``ratio/2`` of the single-contact
            stiffness while it shares the load (only for 1 ≤ ε_α < 2).
        scaled : bool
            True: the single-contact stiffness is chosen so that the mean mesh stiffness
            equals ``c_γα · b`` (ISO's mean). False: the single-contact stiffness is
            ``c' · b`` (ISO's single-pair maximum), the mean then ``c'·b·((ε_α−1)·ratio
            + 2 − ε_α)``.
        load_per_width : float or None
            The line load ``F_t K_A / b``, N/m; None: no light-load correction
            (:meth:`single_stiffness`).
        **factors : float
            ``C_M``, ``C_R``, ``C_B`` (1) of :meth:`single_stiffness`.

        Returns
        -------
        PairStiffness
            One pair's stiffness (N/m) over its contact of ε_α mesh periods, period
            :attr:`mesh_period` (rad of pinion angle), no error.

        Raises
        ------
        ValueError
            If ``load_per_width``, ``ratio`` or a factor is not positive and finite, or
            ``ratio`` is not 2 for ε_α ≥ 2 (:func:`rectangular_wave`).
        TypeError
            If a keyword of ``factors`` is not ``C_M``, ``C_R`` or ``C_B``.
        """
        single = None if scaled else self.pair_stiffness(load_per_width, **factors)
        mean = self.mean_mesh_stiffness(load_per_width, **factors) if scaled else None
        return rectangular_wave(
            self.contact_ratio, self.mesh_period, mean=mean, single=single, ratio=ratio
        )

    def sliced_stiffness(
        self,
        slices: int = 20,
        ratio: float = 2.0,
        *,
        scaled: bool = True,
        load_per_width: float | None = None,
        **factors: float,
    ) -> PairStiffness:
        """A helical pair as ``slices`` spur slices of width b/slices, slice j starting
        contact ``j ε_β p / slices`` later (the seed's phase-shifted spur stack): the sum
        of their rectangular waves, a staircase that converges to the trapezoid of the
        helical contact as slices grow. Its mean is that of :meth:`rectangular_wave`.
        The steps (1/slices of the pair stiffness) are below the mesh element's event
        threshold and are interpolated.

        Parameters
        ----------
        slices : int
            Number of spur slices (positive integer, default 20).
        ratio, scaled
            As :meth:`rectangular_wave`.
        load_per_width : float or None
            The line load ``F_t K_A / b``, N/m; None: no light-load correction
            (:meth:`single_stiffness`).
        **factors : float
            ``C_M``, ``C_R``, ``C_B`` (1) of :meth:`single_stiffness`.

        Returns
        -------
        PairStiffness
            One pair's stiffness, N/m, over rad of pinion angle, period
            :attr:`mesh_period`.

        Raises
        ------
        ValueError
            If ``slices`` is not a positive integer, or as :meth:`rectangular_wave`.
        TypeError
            If a keyword of ``factors`` is not ``C_M``, ``C_R`` or ``C_B``.
        """
        n = int(_positive(slices, "slices"))
        if n != slices:
            raise ValueError(f"slices must be a positive integer, got {slices!r}")
        spur = self.rectangular_wave(ratio, scaled=scaled, load_per_width=load_per_width, **factors)
        shift = self.overlap_ratio * self.mesh_period / n
        return PairStiffness.superpose([spur.scaled(1.0 / n)] * n, [j * shift for j in range(n)])

    def __repr__(self) -> str:
        cd = (
            ""
            if self._centre_distance_arg is None
            else f", centre_distance={self._centre_distance_arg!r}"
        )
        return f"gearcore.gears.GearPair({self.pinion!r}, {self.gear!r}{cd})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GearPair) and repr(self) == repr(other)

    def __hash__(self) -> int:
        return hash(repr(self))


# -- tooth-pair stiffness -------------------------------------------------------------------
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


# -- rack errors ---------------------------------------------------------------------------
RACK_PITCH_LIMIT = 0.05
"""Largest accepted |pitch deviation| of one rack tooth and |centre-distance deviation|,
as a fraction of the rack pitch (25.1327 mm: 1.26 mm). Beyond it a rack tooth no longer
meets its nominal gear tooth (the mesh's pairing of teeth would be wrong)."""

RACK_POSITION_LIMIT = 0.1
"""Largest accepted |cumulative tooth position error| as a fraction of the pitch."""


def _tooth(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer (a rack tooth index), got {value!r}")
    return int(value)


class RackErrors:
    """Manufacturing and installation errors of a straight rack, as functions of the
    position along it (the rack-and-pinion seed, ``seeds/002``, §3.2; DESIGN.md §1C).

    Positions ξ are in m along the rack, in the rack's own frame; rack tooth j sits
    nominally at ``ξ_j = j · pitch`` (its drive flank passes the pitch point when the
    gear centre is there). A joint "at tooth j" lies between teeth j − 1 and j, at
    ``(j − ½) · pitch`` (:meth:`joint_position`).

    Pitch errors. Tooth j's pitch deviation ``f_j`` (m) lengthens the pitch from tooth
    j − 1 to tooth j, so every later tooth moves with it: the tooth position error is
    cumulative, ``P_j = Σ_{i ≤ j} f_i`` (:meth:`tooth_position`). Projection: a tooth
    moved by P along the rack moves its flank by ``P cos α`` along the line of action;
    in the mesh deflection ``δ = r_b θ − cos α (x_rack − x_carrier)`` that is the
    tooth's error ``e = +P cos α`` (a tooth moved forward opens the drive flank).

    Centre-distance errors. ``Δa(ξ)`` (m, positive: the rack further from the gear),
    piecewise constant (steps at joints) plus smooth ramps (drifts). Moving the rack
    away by Δa moves each flank of the rack tooth by ``Δa sin α`` along its line of
    action, away from the gear tooth: the drive flank's deflection changes by
    ``−Δa sin α`` and the coast flank's by the same amount the other way, i.e. the
    backlash along the line of action grows by ``2 Δa sin α`` about an unchanged
    centre. The mesh element takes it as a backlash change ``b_o = 2 Δa sin α`` at the
    gear centre's position on the rack (the contact zone is within a pitch of it), and
    the steps as events.

    Build with the ``with_*`` methods (each returns a new object)::

        errs = (gc.gears.RackErrors(25.1327e-3)
                .with_pitch_gap(40, 0.3e-3, spread=(0.5,))
                .with_centre_distance_step(80, 0.2e-3))

    Limits: |f_j| and |Δa| at most :data:`RACK_PITCH_LIMIT` · pitch, |P_j| at most
    :data:`RACK_POSITION_LIMIT` · pitch (ValueError beyond); the mesh also refuses a
    Δa that closes its backlash (``b + 2 Δa sin α < 0``).

    Parameters
    ----------
    pitch : float
        The rack pitch, m (positive; the pair's rack pitch for a mesh).
    pitch_deviations : dict[int, float] or None
        ``{tooth: f_j}``, m; None: none.
    centre_steps : sequence of (position, step)
        Centre-distance steps: from rack position ξ = ``position`` (m) on, Δa grows by
        ``step`` (m).
    centre_drifts : sequence of (start, end, change)
        Smoothstep ramps of Δa by ``change`` (m) from ξ = ``start`` to ``end`` (m,
        ``end > start``).
    history : sequence of str
        Notes of the builder calls that made the object (for display).

    Raises
    ------
    ValueError
        If ``pitch`` is not positive, a tooth index is not an integer, a value is not
        finite, a drift's end does not lie beyond its start, or a limit above is
        exceeded.
    """

    def __init__(
        self,
        pitch: float,
        *,
        pitch_deviations: Any = None,
        centre_steps: Sequence[tuple[float, float]] = (),
        centre_drifts: Sequence[tuple[float, float, float]] = (),
        history: Sequence[str] = (),
    ):
        self.pitch = _positive(pitch, "pitch")
        dev: dict[int, float] = {}
        for j, f in dict(pitch_deviations or {}).items():
            j = _tooth(j, "pitch_deviations tooth")
            f = _real(f, f"pitch_deviations[{j}]")
            if abs(f) > RACK_PITCH_LIMIT * self.pitch:
                raise ValueError(
                    f"pitch_deviations[{j}] = {f!r} m exceeds the limit "
                    f"{RACK_PITCH_LIMIT} x pitch = {RACK_PITCH_LIMIT * self.pitch!r} m"
                )
            if f != 0.0:
                dev[j] = f
        self.pitch_deviations = dict(sorted(dev.items()))
        cum = np.cumsum(list(self.pitch_deviations.values())) if dev else np.zeros(0)
        if cum.size and np.max(np.abs(cum)) > RACK_POSITION_LIMIT * self.pitch:
            raise ValueError(
                f"the cumulative tooth position error reaches {float(np.max(np.abs(cum)))!r} m, "
                f"beyond the limit {RACK_POSITION_LIMIT} x pitch = "
                f"{RACK_POSITION_LIMIT * self.pitch!r} m"
            )
        steps = []
        for k, row in enumerate(centre_steps):
            pos, step = (_real(v, f"centre_steps[{k}]") for v in row)
            steps.append((pos, step))
        drifts = []
        for k, drift in enumerate(centre_drifts):
            a, b, change = (_real(v, f"centre_drifts[{k}]") for v in drift)
            if not b > a:
                raise ValueError(
                    f"centre_drifts[{k}]: the end {b!r} m must lie beyond the start {a!r} m"
                )
            drifts.append((a, b, change))
        self.centre_steps = tuple(steps)
        self.centre_drifts = tuple(drifts)
        self.history = tuple(history)
        worst = sum(abs(s) for _, s in steps) + sum(abs(c) for *_, c in drifts)
        if worst > RACK_PITCH_LIMIT * self.pitch:
            raise ValueError(
                f"the centre-distance deviation can reach {worst!r} m, beyond the limit "
                f"{RACK_PITCH_LIMIT} x pitch = {RACK_PITCH_LIMIT * self.pitch!r} m"
            )

    def _with(self, note: str, **changes: Any) -> RackErrors:
        kw: dict[str, Any] = {
            "pitch_deviations": self.pitch_deviations,
            "centre_steps": self.centre_steps,
            "centre_drifts": self.centre_drifts,
        }
        kw.update(changes)
        return RackErrors(self.pitch, history=self.history + (note,), **kw)

    # -- builders --------------------------------------------------------------------
    def with_pitch_deviations(self, deviations: Any) -> RackErrors:
        """Add per-tooth pitch deviations ``{tooth: f_j}`` (m).

        Parameters
        ----------
        deviations : dict[int, float]
            ``{tooth: f_j}``, m, added to any deviation the tooth already has.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If a tooth is not an integer, a deviation is not finite, or a limit of
            :class:`RackErrors` is exceeded.
        """
        out = dict(self.pitch_deviations)
        for j, f in dict(deviations).items():
            j = _tooth(j, "tooth")
            out[j] = out.get(j, 0.0) + _real(f, f"deviations[{j}]")
        return self._with(f"pitch_deviations({len(dict(deviations))} teeth)", pitch_deviations=out)

    def with_pitch_gap(self, tooth: int, gap: float, spread: Sequence[float] = ()) -> RackErrors:
        """A gap (m, > 0 opens) at the joint before ``tooth``: that tooth's pitch grows by
        ``gap``; ``spread[k]`` (fractions) adds ``spread[k] · gap`` to the pitches k + 1
        teeth on each side (wear spreading the gap to the neighbours, seed §3.2.2).

        Parameters
        ----------
        tooth : int
            The rack tooth after the joint.
        gap : float
            The gap, m (positive opens the joint).
        spread : sequence of float
            Fractions (1) of ``gap`` added to the pitches of the k + 1-th teeth on each
            side; empty: none.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If ``tooth`` is not an integer, a value is not finite, or a limit of
            :class:`RackErrors` is exceeded.
        """
        j = _tooth(tooth, "tooth")
        g = _real(gap, "gap")
        dev = {j: g}
        for k, frac in enumerate(spread):
            fr = _real(frac, f"spread[{k}]")
            for t in (j - k - 1, j + k + 1):
                dev[t] = dev.get(t, 0.0) + fr * g
        return self.with_pitch_deviations(dev)._rename(
            f"pitch_gap(tooth={j}, gap={g!r}, spread={tuple(spread)!r})"
        )

    def with_random_pitch(
        self, first_tooth: int, count: int, amplitude: float, seed: int
    ) -> RackErrors:
        """Random pitch micro-variation on teeth ``first_tooth .. first_tooth+count−1``:
        deviations uniform in [−amplitude, amplitude] (m) from
        ``numpy.random.default_rng(seed)`` (the same seed, the same rack).

        Parameters
        ----------
        first_tooth : int
            The first rack tooth varied.
        count : int
            How many consecutive teeth (positive).
        amplitude : float
            Largest |deviation|, m (non-negative).
        seed : int
            Seed of the random generator.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If a tooth, ``count`` or ``seed`` is not an integer, ``count`` is not
            positive, ``amplitude`` is negative or not finite, or a limit of
            :class:`RackErrors` is exceeded.
        """
        j0 = _tooth(first_tooth, "first_tooth")
        n = _tooth(count, "count")
        if n < 1:
            raise ValueError(f"count must be positive, got {count!r}")
        a = _real(amplitude, "amplitude")
        if a < 0:
            raise ValueError(f"amplitude must be non-negative, got {amplitude!r}")
        seed = _tooth(seed, "seed")
        values = np.random.default_rng(seed).uniform(-a, a, n)
        out = self.with_pitch_deviations({j0 + i: float(v) for i, v in enumerate(values)})
        return out._rename(
            f"random_pitch(first_tooth={j0}, count={n}, amplitude={a!r}, seed={seed})"
        )

    def with_centre_distance_step(self, tooth: int, step: float) -> RackErrors:
        """The rack beyond the joint before ``tooth`` sits ``step`` (m) further from the
        gear (a misaligned splice, seed §3.2.1).

        Parameters
        ----------
        tooth : int
            The rack tooth after the joint.
        step : float
            The centre-distance step, m (positive: further from the gear).

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If ``tooth`` is not an integer, ``step`` is not finite, or the
            centre-distance limit of :class:`RackErrors` is exceeded.
        """
        j = _tooth(tooth, "tooth")
        st = _real(step, "step")
        return self._with(
            f"centre_distance_step(tooth={j}, step={st!r})",
            centre_steps=self.centre_steps + ((self.joint_position(j), st),),
        )

    def with_centre_distance_drift(
        self, first_tooth: int, last_tooth: int, change: float
    ) -> RackErrors:
        """A gradual centre-distance change of ``change`` (m) from tooth ``first_tooth`` to
        ``last_tooth`` (a smoothstep ramp, C¹, staying at ``change`` beyond: bending or
        a sloping mounting surface, seed §3.2.1).

        Parameters
        ----------
        first_tooth, last_tooth : int
            The ramp runs from ξ = ``first_tooth · pitch`` to ``last_tooth · pitch``
            (m); ``last_tooth > first_tooth``.
        change : float
            The centre-distance change over the ramp, m.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If a tooth is not an integer, ``last_tooth`` does not exceed
            ``first_tooth``, ``change`` is not finite, or the centre-distance limit of
            :class:`RackErrors` is exceeded.
        """
        a, b = _tooth(first_tooth, "first_tooth"), _tooth(last_tooth, "last_tooth")
        if not b > a:
            raise ValueError(
                f"last_tooth must exceed first_tooth, got {first_tooth!r}, {last_tooth!r}"
            )
        c = _real(change, "change")
        return self._with(
            f"centre_distance_drift({a}, {b}, {c!r})",
            centre_drifts=self.centre_drifts + ((a * self.pitch, b * self.pitch, c),),
        )

    def _rename(self, note: str) -> RackErrors:
        out = RackErrors(
            self.pitch,
            pitch_deviations=self.pitch_deviations,
            centre_steps=self.centre_steps,
            centre_drifts=self.centre_drifts,
            history=self.history[:-1] + (note,),
        )
        return out

    # -- evaluation ------------------------------------------------------------------
    def joint_position(self, tooth: int) -> float:
        """Position of the joint before ``tooth``: ``(tooth − ½) · pitch``, m.

        Parameters
        ----------
        tooth : int
            A rack tooth index.

        Returns
        -------
        float
            ξ of the joint, m.

        Raises
        ------
        ValueError
            If ``tooth`` is not an integer.
        """
        return (_tooth(tooth, "tooth") - 0.5) * self.pitch

    def tooth_position(self, teeth: Any) -> np.ndarray:
        """Cumulative position error ``P_j`` (m) of rack teeth ``teeth``.

        Parameters
        ----------
        teeth : int or array_like of int
            Rack tooth indices; any shape.

        Returns
        -------
        numpy.ndarray
            ``P_j``, m, shape of ``teeth``.
        """
        j = np.asarray(teeth)
        if not self.pitch_deviations:
            return np.zeros(j.shape)
        idx = np.array(list(self.pitch_deviations), dtype=float)
        cum = np.cumsum(list(self.pitch_deviations.values()))
        k = np.searchsorted(idx, j, side="right") - 1
        return np.where(k >= 0, cum[np.clip(k, 0, None)], 0.0)

    def centre_distance(self, xi: Any) -> np.ndarray:
        """Centre-distance deviation ``Δa(ξ)`` (m) at rack positions ξ (m); a step
        counts from its joint on (``ξ ≥ joint``).

        Parameters
        ----------
        xi : float or array_like
            Positions along the rack, m; any shape.

        Returns
        -------
        numpy.ndarray
            Δa, m, shape of ``xi``.
        """
        x = np.asarray(xi, dtype=float)
        out = np.zeros(x.shape)
        for pos, step in self.centre_steps:
            out = out + np.where(x >= pos, step, 0.0)
        for a, b, c in self.centre_drifts:
            u = np.clip((x - a) / (b - a), 0.0, 1.0)
            out = out + c * u * u * (3.0 - 2.0 * u)
        return out

    def centre_knots(self) -> list[float]:
        """Positions (m) where Δa changes form: the steps and the drifts' ends.

        Returns
        -------
        list of float
            The positions, m, sorted, without repeats.
        """
        pts = [p for p, _ in self.centre_steps] + [
            v for a, b, _ in self.centre_drifts for v in (a, b)
        ]
        return sorted(set(pts))

    @property
    def deviated_teeth(self) -> tuple[int, int] | None:
        """(first, last) tooth with a pitch deviation, or None."""
        if not self.pitch_deviations:
            return None
        keys = list(self.pitch_deviations)
        return keys[0], keys[-1]

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, RackErrors)
            and self.pitch == other.pitch
            and self.pitch_deviations == other.pitch_deviations
            and self.centre_steps == other.centre_steps
            and self.centre_drifts == other.centre_drifts
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"gearcore.gears.RackErrors({self.pitch!r}, pitch_deviations="
            f"{self.pitch_deviations!r}, centre_steps={self.centre_steps!r}, "
            f"centre_drifts={self.centre_drifts!r})"
        )

    def plot(self, teeth: Sequence[int] | None = None, ax: Any = None):
        """Tooth position error P_j and centre-distance deviation Δa (µm) along the rack
        (m); returns the figure.

        Parameters
        ----------
        teeth : (int, int) or None
            First and last rack tooth shown; None: five teeth beyond the deviated teeth
            and the centre-distance knots.
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None: a new figure.

        Returns
        -------
        matplotlib.figure.Figure
            The figure of ``ax``.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        lo, hi = (
            teeth
            if teeth is not None
            else ((self.deviated_teeth or (0, 0))[0] - 5, (self.deviated_teeth or (0, 0))[1] + 5)
        )
        knots = self.centre_knots()
        if knots and teeth is None:
            lo = min(lo, int(knots[0] / self.pitch) - 5)
            hi = max(hi, int(knots[-1] / self.pitch) + 5)
        j = np.arange(lo, hi + 1)
        ax.step(
            j * self.pitch,
            self.tooth_position(j) * 1e6,
            where="mid",
            label="tooth position error P_j",
        )
        xi = np.linspace(lo * self.pitch, hi * self.pitch, 2000)
        ax.plot(xi, self.centre_distance(xi) * 1e6, label="centre-distance deviation Δa")
        ax.set_xlabel("position along the rack ξ [m]")
        ax.set_ylabel("error [µm]")
        ax.legend()
        return ax.figure


def rack_mesh_phase_offset(
    pair: GearPair, gear_angle: float, carrier_position: float, rack_tooth: int = 0
) -> float:
    """The ``phase_offset`` (rad) of a rack mesh such that rack tooth ``rack_tooth`` is
    pair 0's: with the gear at absolute angle ``gear_angle`` (rad) and its centre at
    ``carrier_position`` (m) in the rack's frame (ξ, :class:`RackErrors`), the mesh phase
    must satisfy ``ξ = rack_tooth · pitch − r (φ − s_P)`` (the rolling kinematics of
    :meth:`gearcore.Model.add_rack_mesh`), so ``φ = s_P + (rack_tooth · pitch − ξ)/r``
    and the offset is ``φ − gear_angle``.

    Parameters
    ----------
    pair : GearPair
        A gear with a :class:`Rack`.
    gear_angle : float
        The gear's absolute angle, rad.
    carrier_position : float
        The gear centre's position ξ in the rack's frame, m.
    rack_tooth : int
        The rack tooth that is pair 0's (default 0).

    Returns
    -------
    float
        The phase offset, rad of gear angle.

    Raises
    ------
    ValueError
        If ``pair`` is not a GearPair with a rack, ``rack_tooth`` is not an integer, or
        an angle or position is not finite.
    """
    if not isinstance(pair, GearPair) or not isinstance(pair.gear, Rack):
        raise ValueError(f"pair must be a gearcore.gears.GearPair with a rack, got {pair!r}")
    r = pair.pinion.pitch_radius
    phi = (
        pair.pitch_point_phase
        + (
            _tooth(rack_tooth, "rack_tooth") * pair.gear.pitch
            - _real(carrier_position, "carrier_position")
        )
        / r
    )
    return phi - _real(gear_angle, "gear_angle")


def gear_mesh_phase_offset(
    pair: GearPair, line_angle: float, tooth0_angle: float, sense: int = 1
) -> float:
    """The ``phase_offset`` (rad) of a gear mesh from the pinion's angular position.

    At pinion angle θ = 0 the centreline of the pinion's tooth 0 points at physical angle
    ``tooth0_angle`` (rad), at ``tooth0_angle + sense·θ`` later (``sense`` +1 if the
    pinion's positive rotation is counter-clockwise, −1 otherwise); the line of centres
    from pinion to gear points at ``line_angle``. Pair 0 passes the pitch point (local
    phase s_P, :attr:`GearPair.pitch_point_phase`) when tooth 0's leading (drive) flank,
    ``τ = s_w1/(2 r_w1)`` ahead of its centreline, lies on the line of centres: at
    ``θ* = sense·(line_angle − tooth0_angle) − τ``. The offset makes
    ``φ = θ + offset = s_P`` there, reduced into [0, 2π).

    Parameters
    ----------
    pair : GearPair
        A pair of two gears.
    line_angle : float
        Physical angle of the line of centres from pinion to gear, rad.
    tooth0_angle : float
        Physical angle of the centreline of pinion tooth 0 at θ = 0, rad.
    sense : int
        +1 if the pinion's positive rotation is counter-clockwise, −1 otherwise.

    Returns
    -------
    float
        The phase offset, rad of pinion angle, in [0, 2π).

    Raises
    ------
    ValueError
        If ``pair`` is not a GearPair of two gears, ``sense`` is not ±1, or an angle is
        not finite.
    """
    if not isinstance(pair, GearPair) or pair.is_rack:
        raise ValueError(f"pair must be a gearcore.gears.GearPair of two gears, got {pair!r}")
    if sense not in (1, -1):
        raise ValueError(f"sense must be +1 or -1, got {sense!r}")
    tau = pair.working_tooth_half_angle(0)
    theta = sense * (_real(line_angle, "line_angle") - _real(tooth0_angle, "tooth0_angle")) - tau
    return float(np.mod(pair.pitch_point_phase - theta, 2.0 * math.pi))


class _OfflineContact(TypedDict):
    """What :func:`offline_contact` returns (for the type checker)."""

    P: tuple[float, float]
    N1: tuple[float, float]
    radius_P: float
    engagement_angle: float
    normal_angle: float
    delta_v: float
    roll_length: float
    rotation_early: float


def offline_contact(pair: GearPair, shift: float, speed: float = 1.0) -> _OfflineContact:
    """Premature (off-line) contact of a gear driving a rack whose tooth is ``shift`` (m,
    > 0) ahead of its place, towards the incoming gear tooth (a pitch error; the seed's
    Fig. 2 and Eqs. 3–5, whose points are defined only in the figure: derived here).

    Frame: gear centre O at the origin, rotating counter-clockwise at ω = speed / r
    (r the pitch radius), the rack below moving at ``speed`` along +x; the drive line
    of action through the pitch point (0, −r) along n = (cos α, −sin α), tangent to the
    base circle at Q0 = r_b (−sin α, −cos α); the rack's tip line ``y_t = −r + (h_a −
    x_1) m``. Nominal contact starts at N1, where the tip line crosses the line of
    action. The gear's drive flank at rotation ψ is ``F(σ, ψ) = R(ψ − σ/r_b)(Q0 + σ n)``
    (σ the roll length; on the line of action when ψ = σ/r_b). The rack tooth's tip
    corner, shifted by ``shift`` against its travel, meets the flank at P on the tip line
    before N1: solved for (σ, ψ) from ``F(σ, ψ) = (x_N1 − shift + r (ψ − ψ_N1), y_t)``.

    Returns (SI units): ``P`` (x, y), ``N1`` (x, y), ``radius_P`` = |OP|;
    ``engagement_angle`` γ = π − atan(OK/KP) − asin(OQ/OP) (Eq. 3: K the foot of O on
    the tip line, Q the tangency point of P's flank normal on the base circle),
    ``normal_angle``, the same angle from the vectors (between the tip line's +x
    direction and the flank normal at P, the check of Eq. 3; both α at N1); ``delta_v``, the normal
    impact velocity ``n_P · (ω × OP − v_rack)`` (m/s; zero at N1, where the action is
    conjugate: the difference of Eq. 4's normal velocities at P and N1).

    Parameters
    ----------
    pair : GearPair
        A gear with a :class:`Rack`.
    shift : float
        How far the rack tooth is ahead of its place, m, in [0, :data:`RACK_PITCH_LIMIT`
        · pitch].
    speed : float
        Rack speed, m/s (positive; default 1); only ``delta_v`` depends on it, in
        proportion.

    Returns
    -------
    dict[str, float]
        ``P``, ``N1`` ((x, y), m), ``radius_P`` (m), ``engagement_angle`` and
        ``normal_angle`` (rad), ``delta_v`` (m/s) as above, plus ``roll_length`` (σ at
        P, m) and ``rotation_early`` (``ψ_N1 − ψ_P``, rad: how much earlier than
        nominal the gear meets the tooth).

    Raises
    ------
    ValueError
        If ``pair`` is not a GearPair with a rack, ``shift`` is outside its range,
        ``speed`` is not positive, or no contact point is found.
    """
    from scipy.optimize import fsolve

    if not isinstance(pair, GearPair) or not isinstance(pair.gear, Rack):
        raise ValueError(f"pair must be a gearcore.gears.GearPair with a rack, got {pair!r}")
    d = _real(shift, "shift")
    if not 0.0 <= d <= RACK_PITCH_LIMIT * pair.gear.pitch:
        raise ValueError(f"shift must lie in [0, {RACK_PITCH_LIMIT} x pitch], got {shift!r}")
    v = _positive(speed, "speed")
    g = pair.pinion
    a = g.transverse_pressure_angle
    r, rb = g.pitch_radius, g.base_radius
    w = v / r
    n = np.array([math.cos(a), -math.sin(a)])
    q0 = rb * np.array([-math.sin(a), -math.cos(a)])
    y_t = -r + (pair.gear.addendum - g.profile_shift) * g.module
    s_n1 = -(pair.gear.addendum - g.profile_shift) * g.module / math.sin(a)
    n1 = np.array([0.0, -r]) + s_n1 * n
    sig_n1 = s_n1 + r * math.sin(a)
    psi_n1 = sig_n1 / rb

    def rot(t: float) -> np.ndarray:
        return np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])

    def flank(sig: float, psi: float) -> np.ndarray:
        return rot(psi - sig / rb) @ (q0 + sig * n)

    def eqs(z: np.ndarray) -> np.ndarray:
        sig, psi = z
        corner = np.array([n1[0] - d + r * (psi - psi_n1), y_t])
        return flank(sig, psi) - corner

    guess = np.array([sig_n1, psi_n1 - d / r])
    sol, _, ok, msg = fsolve(eqs, guess, full_output=True, xtol=1e-14)
    if ok != 1 or np.max(np.abs(eqs(sol))) > 1e-12 * r:
        raise ValueError(f"offline_contact: no contact point found for shift {shift!r} m ({msg})")
    sig, psi = (float(x) for x in sol)
    p = flank(sig, psi)
    n_p = rot(psi - sig / rb) @ n
    v_gear = w * np.array([-p[1], p[0]])
    dv = float(n_p @ (v_gear - np.array([v, 0.0])))
    rho = float(np.hypot(*p))
    gamma = math.pi - math.atan2(abs(y_t), abs(p[0])) - math.asin(rb / rho)
    normal_angle = math.acos(float(np.clip(n_p[0], -1.0, 1.0)))
    return {
        "P": (float(p[0]), float(p[1])),
        "N1": (float(n1[0]), float(n1[1])),
        "radius_P": rho,
        "engagement_angle": gamma,
        "normal_angle": normal_angle,
        "delta_v": dv,
        "roll_length": sig,
        "rotation_early": psi_n1 - psi,
    }


# -- defects ------------------------------------------------------------------------------
@dataclass(frozen=True)
class ToothDefect:
    """A localized tooth defect (pit, spall) after the defect seed (DESIGN.md §1B,
    ``seeds/000``): while the damaged tooth is in contact its pair loses
    ``ΔK = width · k_unit`` of stiffness.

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


__all__ = [
    "Gear",
    "GearPair",
    "ISO_STIFFNESS_UNIT",
    "LIGHT_LOAD",
    "MIN_TEETH",
    "PairStiffness",
    "RACK_PITCH_LIMIT",
    "RACK_POSITION_LIMIT",
    "Rack",
    "RackErrors",
    "ToothDefect",
    "involute",
    "inverse_involute",
    "gear_mesh_phase_offset",
    "mesh_table",
    "offline_contact",
    "rack_mesh_phase_offset",
    "rectangular_wave",
]
