"""Involute gear geometry after ISO 21771:2007: gears, racks and gear pairs.

SI units throughout (m, rad); angles are radians: ``20 * gearcore.units.deg``.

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
from dataclasses import dataclass

from gearcore.gears._values import _angle, _positive, _real, teeth_count
from gearcore.gears.stiffness import (
    _ISO_C,
    ISO_STIFFNESS_UNIT,
    LIGHT_LOAD,
    PairStiffness,
    rectangular_wave,
)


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
        set_(self, "teeth", teeth_count(self.teeth))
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
