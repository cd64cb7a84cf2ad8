"""The model as data: one frozen, keyword-only record per DOF, element and load.

A :class:`gearcore.Model` is the ordered list of these records; everything else —
pickling, copies, the executable ``repr``, model files, a solution's model snapshot and
sweep parameters — reads or replaces them (:func:`dataclasses.replace`). Each record
checks the *types* of its fields and normalizes them (floats, tuples) when it is made;
the values' ranges, and everything that depends on the rest of the model (DOF kinds,
names taken), are checked by the core when the record is added
(:mod:`gearcore.model.assemble`). SI units throughout.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, ClassVar, Union

from gearcore import _checks

# Field types say what a record accepts; it stores tuples of floats (rows: triples).
Rows = Iterable[Sequence[float]]
PerStage = Union[float, Sequence[float], Mapping[str, Union[float, Sequence[float]]]]

CLUTCH_FRICTION_SPEED = 1e-3
"""Default ``friction_speed`` of :class:`ClutchDamper`, rad/s (see
:meth:`gearcore.Model.add_clutch_damper`)."""

FRICTION_LAWS = ("tanh", "stick_slip")
"""The ``friction_law`` values of :class:`ClutchDamper` and :class:`Drag`: ``"tanh"``
(regularized Coulomb friction, the default) and ``"stick_slip"`` (exact, with stuck and
sliding modes located as events)."""

CLUTCH_END_STOP_STIFFNESS = 1e5
"""Default ``end_stop_stiffness`` of :class:`ClutchDamper`, N m/rad."""


def _set(spec: Any, field: str, value: Any) -> None:
    """Normalize a field of a frozen record (only from its ``__post_init__``)."""
    object.__setattr__(spec, field, value)


def _rows(
    value: Any, what: str, fields: tuple[str, str, str], units=("", "", "")
) -> tuple[tuple[float, float, float], ...]:
    return tuple(_checks.triples(value, what, fields, units))


def _floats(value: Any, what: str, form: str) -> tuple[float, ...]:
    if isinstance(value, (str, bytes, Mapping)):
        items = None
    else:
        try:
            items = list(value)
        except TypeError:
            items = None
    if items is None:
        raise ValueError(f"{what} must be a list of {form}, got {_checks.brief(value)}")
    return tuple(_checks.real(v, f"{what}[{i}]") for i, v in enumerate(items))


def _flag(value: Any, what: str) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{what} must be True or False, got {value!r}")
    return value


def _friction_law(value: Any) -> str:
    if value not in FRICTION_LAWS:
        raise ValueError(f"friction_law must be 'tanh' or 'stick_slip', got {value!r}")
    return str(value)


def _law(value: Any) -> str:
    if value not in ("elastobacklash", "kelvin_voigt"):
        raise ValueError(f"law must be 'elastobacklash' or 'kelvin_voigt', got {value!r}")
    return str(value)


# -- DOFs -----------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True, kw_only=True)
class Dof:
    """What every DOF holds besides its inertia: its nominal motion
    ``q_nom(t) = position + speed*t + acceleration*t²/2`` (a prescribed DOF: the imposed
    motion, plus ``harmonics``) and its absolute initial state (None: on the nominal
    motion). See :meth:`gearcore.Model.set_speed`, :meth:`~gearcore.Model.prescribe`
    and :meth:`~gearcore.Model.set_initial`."""

    name: str
    speed: float = 0.0
    acceleration: float = 0.0
    position: float = 0.0
    prescribed: bool = False
    harmonics: Rows = ()
    initial_position: float | None = None
    initial_velocity: float | None = None

    kind: ClassVar[str] = ""
    inertia_field: ClassVar[str] = ""

    def __post_init__(self) -> None:
        _set(self, "name", _checks.name(self.name, "name"))
        for f in ("speed", "acceleration", "position"):
            _set(self, f, _checks.real(getattr(self, f), f))
        _set(self, "prescribed", _flag(self.prescribed, "prescribed"))
        _set(self, "harmonics", tuple(_checks.harmonics(self.harmonics, "harmonics")))
        for f in ("initial_position", "initial_velocity"):
            v = getattr(self, f)
            if v is not None:
                _set(self, f, _checks.real(v, f))
        if not self.prescribed and self.harmonics:
            raise ValueError(f"DOF {self.name!r}: harmonics need prescribed=True (prescribe)")

    @property
    def value(self) -> float:
        """The inertia (kg m²) or mass (kg)."""
        return float(getattr(self, self.inertia_field))


@dataclasses.dataclass(frozen=True, kw_only=True)
class Inertia(Dof):
    """A rotational DOF: polar moment of inertia ``inertia``, kg m²
    (:meth:`gearcore.Model.add_inertia`)."""

    inertia: float
    kind: ClassVar[str] = "rotational"
    inertia_field: ClassVar[str] = "inertia"

    def __post_init__(self) -> None:
        super().__post_init__()
        _set(self, "inertia", _checks.real(self.inertia, "inertia"))


@dataclasses.dataclass(frozen=True, kw_only=True)
class Mass(Dof):
    """A translational DOF of mass ``mass``, kg (:meth:`gearcore.Model.add_mass`)."""

    mass: float
    kind: ClassVar[str] = "translational"
    inertia_field: ClassVar[str] = "mass"

    def __post_init__(self) -> None:
        super().__post_init__()
        _set(self, "mass", _checks.real(self.mass, "mass"))


# -- elements -------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True, kw_only=True)
class Element:
    """What every element has: a name, unique among DOFs, elements and loads."""

    name: str

    method: ClassVar[str] = ""  # the Model method that adds it
    dof_fields: ClassVar[tuple[str, str]] = ("a", "b")  # its two DOFs, as element_dofs

    def __post_init__(self) -> None:
        _set(self, "name", _checks.name(self.name, "name"))

    @property
    def dofs(self) -> tuple[str, str | None]:
        """The two DOFs the element was added between (None: ground or a fixed rack)."""
        a, b = self.dof_fields
        return getattr(self, a), getattr(self, b)


@dataclasses.dataclass(frozen=True, kw_only=True)
class TwoPoint(Element):
    """An element on ``delta = arms[0]*q_a - arms[1]*q_b`` (``b=None``: ground)."""

    a: str
    b: str | None = None
    arms: Sequence[float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        _set(self, "a", _checks.name(self.a, "a"))
        _set(self, "b", _checks.optional_name(self.b, "b"))
        _set(self, "arms", _checks.arms(self.arms))


@dataclasses.dataclass(frozen=True, kw_only=True)
class Spring(TwoPoint):
    """Linear spring-damper (:meth:`gearcore.Model.add_spring`)."""

    stiffness: float
    damping: float = 0.0
    method: ClassVar[str] = "add_spring"

    def __post_init__(self) -> None:
        super().__post_init__()
        _set(self, "stiffness", _checks.real(self.stiffness, "stiffness"))
        _set(self, "damping", _checks.real(self.damping, "damping"))


@dataclasses.dataclass(frozen=True, kw_only=True)
class Drag(TwoPoint):
    """Viscous and Coulomb drag, smoothed or exact (:meth:`gearcore.Model.add_drag`)."""

    viscous: float = 0.0
    coulomb: float = 0.0
    coulomb_speed: float = 0.1
    friction_law: str = "tanh"
    method: ClassVar[str] = "add_drag"

    def __post_init__(self) -> None:
        super().__post_init__()
        for f in ("viscous", "coulomb", "coulomb_speed"):
            _set(self, f, _checks.real(getattr(self, f), f))
        _set(self, "friction_law", _friction_law(self.friction_law))


@dataclasses.dataclass(frozen=True, kw_only=True)
class Clearance(TwoPoint):
    """Backlash with a contact law (:meth:`gearcore.Model.add_clearance`)."""

    stiffness: float
    backlash: float
    damping: float = 0.0
    law: str = "elastobacklash"
    method: ClassVar[str] = "add_clearance"

    def __post_init__(self) -> None:
        super().__post_init__()
        _set(self, "law", _law(self.law))
        for f in ("stiffness", "backlash", "damping"):
            _set(self, f, _checks.real(getattr(self, f), f))


@dataclasses.dataclass(frozen=True, kw_only=True)
class ClutchDamper(TwoPoint):
    """Multi-stage clutch torsional damper (:meth:`gearcore.Model.add_clutch_damper`).

    ``hysteresis``, ``friction`` and ``damping`` are a float (every stage), a tuple (one
    per drive stage) or ``{"drive": ..., "coast": ...}``; :meth:`stage_rows` expands them.
    """

    drive_stages: Sequence[Sequence[float]]
    coast_stages: Sequence[Sequence[float]] | None = None
    end_stop_stiffness: float = CLUTCH_END_STOP_STIFFNESS
    hysteresis: PerStage | None = None
    hysteresis_reading: str = "loop_height"
    friction: PerStage | None = None
    friction_speed: float = CLUTCH_FRICTION_SPEED
    damping: PerStage = 0.0
    friction_law: str = "tanh"
    method: ClassVar[str] = "add_clutch_damper"

    def __post_init__(self) -> None:
        super().__post_init__()
        _set(self, "drive_stages", _stage_table(self.drive_stages, "drive_stages"))
        if self.coast_stages is not None:
            _set(self, "coast_stages", _stage_table(self.coast_stages, "coast_stages"))
        if self.hysteresis_reading not in ("loop_height", "friction"):
            raise ValueError(
                "hysteresis_reading must be 'loop_height' or 'friction', got "
                f"{self.hysteresis_reading!r}"
            )
        if self.hysteresis is not None and self.friction is not None:
            raise ValueError(
                "give hysteresis or friction, not both (got hysteresis="
                f"{self.hysteresis!r}, friction={self.friction!r})"
            )
        self.stage_rows()  # checks the per-stage forms against the stages
        _set(
            self,
            "end_stop_stiffness",
            _checks.real(self.end_stop_stiffness, "end_stop_stiffness"),
        )
        if self.hysteresis is not None:
            _set(self, "hysteresis", _plain(self.hysteresis))
        if self.friction is not None:
            _set(self, "friction", _plain(self.friction))
        _set(self, "friction_speed", _checks.real(self.friction_speed, "friction_speed"))
        _set(self, "damping", _plain(self.damping))
        _set(self, "friction_law", _friction_law(self.friction_law))

    def stage_rows(
        self,
    ) -> tuple[list[tuple[float, float, float, float]], list[tuple[float, float, float, float]]]:
        """The stages in the core's form, the coast side mirrored when not given.

        Returns
        -------
        drive, coast : list of (end_angle, stiffness, friction, damping)
            Rows of end angle [rad], stiffness [N m/rad], friction torque T_f [N m]
            and viscous damping [N m s/rad].
        """
        drive = list(self.drive_stages)
        coast = drive if self.coast_stages is None else list(self.coast_stages)
        sides = (len(drive), len(coast), self.coast_stages is not None)
        if self.hysteresis is not None:
            scale = 0.5 if self.hysteresis_reading == "loop_height" else 1.0
            h_drive, h_coast = _per_stage(self.hysteresis, "hysteresis", *sides)
            f_drive = [scale * h for h in h_drive]
            f_coast = [scale * h for h in h_coast]
        elif self.friction is not None:
            f_drive, f_coast = _per_stage(self.friction, "friction", *sides)
        else:
            f_drive, f_coast = [0.0] * len(drive), [0.0] * len(coast)
        c_drive, c_coast = _per_stage(self.damping, "damping", *sides)
        return (
            [(e, k, f, c) for (e, k), f, c in zip(drive, f_drive, c_drive)],
            [(e, k, f, c) for (e, k), f, c in zip(coast, f_coast, c_coast)],
        )


@dataclasses.dataclass(frozen=True, kw_only=True)
class GearMesh(Element):
    """Gear mesh between two rotational DOFs (:meth:`gearcore.Model.add_gear_mesh`)."""

    pinion: str
    gear: str
    pair: Any = None  # gearcore.gears.GearPair
    stiffness: Any = None  # gearcore.gears.PairStiffness
    base_radii: Sequence[float] | None = None
    teeth: Sequence[int] | None = None
    face_width: float | None = None
    backlash: float | None = None
    damping: float = 0.0
    law: str = "elastobacklash"
    phase_offset: float = 0.0
    pinion_errors: Sequence[float] | None = None
    gear_errors: Sequence[float] | None = None
    defects: Iterable[Any] = ()  # gearcore.gears.ToothDefect
    error_in_damping: bool = False
    geometric: bool = False
    jump_threshold: float = 0.05
    jump_width: float = 0.02
    lateral: Sequence[str | None] = (None, None)
    extra_terms: Iterable[Sequence[Any]] = ()
    method: ClassVar[str] = "add_gear_mesh"
    dof_fields: ClassVar[tuple[str, str]] = ("pinion", "gear")

    def __post_init__(self) -> None:
        from gearcore import gears

        super().__post_init__()
        _set(self, "pinion", _checks.name(self.pinion, "pinion"))
        _set(self, "gear", _checks.name(self.gear, "gear"))
        if self.pair is not None:
            if not isinstance(self.pair, gears.GearPair):
                raise ValueError(f"pair must be a gearcore.gears.GearPair, got {self.pair!r}")
            if self.pair.is_rack:
                raise ValueError(
                    "pair: a rack pair has no rotating gear; add_gear_mesh needs "
                    "two rotational DOFs"
                )
            if self.base_radii is not None or self.teeth is not None:
                raise ValueError("give base_radii and teeth only without pair (the pair sets them)")
        else:
            if self.base_radii is None or self.teeth is None or self.stiffness is None:
                raise ValueError(
                    "without pair, give base_radii=(r_b1, r_b2), teeth=(z_p, z_g) "
                    "and stiffness=PairStiffness(...)"
                )
            rr = _checks.pair(self.base_radii, "base_radii", "(r_b1, r_b2) in m")
            _set(
                self,
                "base_radii",
                (
                    _checks.positive(rr[0], "base_radii[0]"),
                    _checks.positive(rr[1], "base_radii[1]"),
                ),
            )
            zz = _checks.pair(self.teeth, "teeth", "(z_pinion, z_gear)")
            _set(
                self,
                "teeth",
                (gears.teeth_count(zz[0], "teeth[0]"), gears.teeth_count(zz[1], "teeth[1]")),
            )
        if self.stiffness is not None and not isinstance(self.stiffness, gears.PairStiffness):
            raise ValueError(
                f"stiffness must be a gearcore.gears.PairStiffness, got {self.stiffness!r}"
            )
        for f in ("face_width", "backlash"):
            if getattr(self, f) is not None:
                _set(self, f, _checks.real(getattr(self, f), f))
        _set(self, "damping", _checks.real(self.damping, "damping"))
        if not isinstance(self.law, str):
            raise ValueError(f"law must be 'elastobacklash' or 'kelvin_voigt', got {self.law!r}")
        _set(self, "phase_offset", _checks.real(self.phase_offset, "phase_offset"))
        for f in ("pinion_errors", "gear_errors"):
            if getattr(self, f) is not None:
                _set(self, f, _floats(getattr(self, f), f, "one error (m) per tooth"))
        try:
            defects = tuple(self.defects)
        except TypeError:
            raise ValueError(
                f"defects must be a list of gearcore.gears.ToothDefect, got {self.defects!r}"
            ) from None
        z1, z2 = self.tooth_counts
        for i, d in enumerate(defects):
            if not isinstance(d, gears.ToothDefect):
                raise ValueError(f"defects[{i}] must be a gearcore.gears.ToothDefect, got {d!r}")
            # The core checks the range too, but a tooth index beyond its integer type
            # would reach it as a pybind11 TypeError.
            z = z1 if d.gear == "pinion" else z2
            if d.tooth >= z:
                raise ValueError(
                    f"gear mesh {self.name!r}, defects[{i}]: tooth must lie in "
                    f"[0, {z - 1}] ({d.gear} teeth), got {_checks.brief(d.tooth)}"
                )
        _set(self, "defects", defects)
        _set(self, "error_in_damping", _flag(self.error_in_damping, "error_in_damping"))
        _set(self, "geometric", _flag(self.geometric, "geometric"))
        if self.geometric and self.pair is None:
            raise ValueError(
                "geometric tooth ends need pair (a gearcore.gears.GearPair: its tips and "
                "working pressure angle)"
            )
        _set(self, "jump_threshold", _checks.real(self.jump_threshold, "jump_threshold"))
        _set(self, "jump_width", _checks.real(self.jump_width, "jump_width"))
        try:
            lat = tuple(self.lateral)
        except TypeError:
            lat = ()
        if len(lat) != 2:
            raise ValueError(
                "lateral must be a pair (pinion DOF or None, gear DOF or None), got "
                f"{self.lateral!r}"
            )
        _set(
            self,
            "lateral",
            (
                _checks.optional_name(lat[0], "lateral[0]"),
                _checks.optional_name(lat[1], "lateral[1]"),
            ),
        )
        _set(self, "extra_terms", _terms(self.extra_terms, "extra_terms"))

    @property
    def tooth_counts(self) -> tuple[int, int]:
        """(z_pinion, z_gear), from the pair or ``teeth``."""
        if self.pair is not None:
            return self.pair.pinion.teeth, self.pair.gear.teeth
        assert self.teeth is not None  # __post_init__: teeth without pair
        return self.teeth[0], self.teeth[1]


@dataclasses.dataclass(frozen=True, kw_only=True)
class RackMesh(Element):
    """A gear meshing with a straight rack (:meth:`gearcore.Model.add_rack_mesh`)."""

    gear: str
    pair: Any  # gearcore.gears.GearPair with a Rack
    rack: str | None = None
    carrier: str | None = None
    normal: str | None = None
    stiffness: Any = None  # gearcore.gears.PairStiffness
    backlash: float = 0.0
    damping: float = 0.0
    law: str = "elastobacklash"
    phase_offset: float = 0.0
    rack_tooth: int = 0
    errors: Any = None  # gearcore.gears.RackErrors
    error_in_damping: bool = False
    geometric: bool = False
    jump_threshold: float = 0.05
    jump_width: float = 0.02
    extra_terms: Iterable[Sequence[Any]] = ()
    method: ClassVar[str] = "add_rack_mesh"
    dof_fields: ClassVar[tuple[str, str]] = ("gear", "rack")

    def __post_init__(self) -> None:
        from gearcore import gears

        super().__post_init__()
        if not isinstance(self.pair, gears.GearPair) or not self.pair.is_rack:
            raise ValueError(
                f"pair must be a gearcore.gears.GearPair of a gear with a Rack, got {self.pair!r}"
            )
        _set(self, "gear", _checks.name(self.gear, "gear"))
        for f in ("rack", "carrier", "normal"):
            _set(self, f, _checks.optional_name(getattr(self, f), f))
        used = [d for d in (self.gear, self.rack, self.carrier, self.normal) if d is not None]
        if len(set(used)) != len(used):
            raise ValueError(f"gear, rack, carrier and normal must be distinct DOFs, got {used!r}")
        if self.stiffness is not None and not isinstance(self.stiffness, gears.PairStiffness):
            raise ValueError(
                f"stiffness must be a gearcore.gears.PairStiffness, got {self.stiffness!r}"
            )
        b = _checks.real(self.backlash, "backlash")
        if not (math.isfinite(b) and b >= 0):
            raise ValueError(f"backlash must be a non-negative number (m), got {self.backlash!r}")
        _set(self, "backlash", b)
        _set(self, "damping", _checks.real(self.damping, "damping"))
        if not isinstance(self.law, str):
            raise ValueError(f"law must be 'elastobacklash' or 'kelvin_voigt', got {self.law!r}")
        _set(self, "phase_offset", _checks.real(self.phase_offset, "phase_offset"))
        _set(self, "rack_tooth", gears.tooth_index(self.rack_tooth, "rack_tooth"))
        _set(self, "error_in_damping", _flag(self.error_in_damping, "error_in_damping"))
        _set(self, "geometric", _flag(self.geometric, "geometric"))
        if self.errors is not None:
            if not isinstance(self.errors, gears.RackErrors):
                raise ValueError(f"errors must be a gearcore.gears.RackErrors, got {self.errors!r}")
            rack = self.pair.gear
            assert isinstance(rack, gears.Rack)  # checked above
            pitch = rack.pitch
            if abs(self.errors.pitch - pitch) > 1e-9 * pitch:
                raise ValueError(
                    f"errors: its pitch {self.errors.pitch!r} m must be the rack's pitch "
                    f"{pitch!r} m"
                )
        _set(self, "jump_threshold", _checks.real(self.jump_threshold, "jump_threshold"))
        _set(self, "jump_width", _checks.real(self.jump_width, "jump_width"))
        _set(self, "extra_terms", _terms(self.extra_terms, "extra_terms"))


# -- loads ----------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True, kw_only=True)
class Load:
    """Torque (N m) or force (N) ``mean + sum(A cos(omega t + phase))`` on a free DOF
    (:meth:`gearcore.Model.add_load`)."""

    name: str
    dof: str
    mean: float = 0.0
    harmonics: Rows = ()
    method: ClassVar[str] = "add_load"

    def __post_init__(self) -> None:
        _set(self, "name", _checks.name(self.name, "name"))
        _set(self, "dof", _checks.name(self.dof, "dof"))
        _set(self, "mean", _checks.real(self.mean, "mean"))
        _set(self, "harmonics", tuple(_checks.harmonics(self.harmonics, "harmonics")))


@dataclasses.dataclass(frozen=True, kw_only=True)
class AngleLoad:
    """Crank-angle-synchronous torque or force (:meth:`gearcore.Model.add_angle_load`);
    ``reference`` None is ``dof`` itself."""

    name: str
    dof: str
    reference: str | None = None
    mean: float = 0.0
    orders: Rows = ()
    method: ClassVar[str] = "add_angle_load"

    def __post_init__(self) -> None:
        _set(self, "name", _checks.name(self.name, "name"))
        _set(self, "dof", _checks.name(self.dof, "dof"))
        ref = self.dof if self.reference is None else _checks.name(self.reference, "reference")
        _set(self, "reference", ref)
        _set(self, "mean", _checks.real(self.mean, "mean"))
        _set(
            self,
            "orders",
            _rows(self.orders, "orders", ("order", "amplitude", "phase"), ("", "", "rad")),
        )


Spec = Union[Dof, Element, Load, AngleLoad]
ELEMENTS: tuple[type[Element], ...] = (Spring, Drag, Clearance, ClutchDamper, GearMesh, RackMesh)
LOADS = (Load, AngleLoad)


def identity_fields(spec: Any) -> tuple[str, ...]:
    """The fields that name things (the record and the DOFs it acts on), not values.

    Parameters
    ----------
    spec : record
        A DOF, element or load record.

    Returns
    -------
    tuple of str
        Field names a sweep parameter path may not address.
    """
    if isinstance(spec, Dof):
        return ("name",)
    if isinstance(spec, (Load, AngleLoad)):
        return ("name", "dof")
    if isinstance(spec, TwoPoint):
        return ("name", "a", "b")
    if isinstance(spec, GearMesh):
        return ("name", "pinion", "gear")
    return ("name", "gear")


# -- argument forms -------------------------------------------------------------------------
def _terms(rows: Any, what: str) -> tuple[tuple[str, float], ...]:
    """(DOF, coefficient) rows with their types checked (kinds: by the assembler)."""
    try:
        items = list(rows)
    except TypeError:
        raise ValueError(f"{what} must be a list of (DOF, coefficient), got {rows!r}") from None
    out = []
    for k, row in enumerate(items):
        dof, coef = _checks.pair(row, f"{what}[{k}]", "(DOF, coefficient)")
        dof = _checks.name(dof, f"{what}[{k}] DOF")
        c = _checks.real(coef, f"{what}[{k}] coefficient")
        if not math.isfinite(c):
            raise ValueError(f"{what}[{k}] coefficient must be finite, got {coef!r}")
        out.append((dof, c))
    return tuple(out)


def _stage_table(value: Any, what: str) -> tuple[tuple[float, float], ...]:
    """(end_angle rad, stiffness N m/rad) pairs; the core checks their values."""
    if isinstance(value, (str, bytes, Mapping)):
        items = None
    else:
        try:
            items = list(value)
        except TypeError:
            items = None
    if items is None:
        raise ValueError(
            f"{what} must be a list of (end_angle rad, stiffness N m/rad) pairs, got {value!r}"
        )
    if not items:
        raise ValueError(f"{what} needs at least one stage, got {value!r}")
    out = []
    for i, row in enumerate(items):
        try:
            pair = tuple(row)
        except TypeError:
            pair = ()
        if len(pair) != 2:
            raise ValueError(
                f"{what}[{i}] must be a pair (end_angle rad, stiffness N m/rad), got {row!r}"
            )
        out.append(
            (
                _checks.real(pair[0], f"{what}[{i}] end_angle"),
                _checks.real(pair[1], f"{what}[{i}] stiffness"),
            )
        )
    return tuple(out)


def _is_scalar(value: Any) -> bool:
    return not isinstance(value, (str, bytes, Mapping)) and not hasattr(value, "__iter__")


def _stage_values(value: Any, what: str, n: int) -> list[float]:
    """A float for every one of n stages, or a list of n non-negative floats."""
    if _is_scalar(value):
        labelled = [(what, value)] * n
    elif isinstance(value, (str, bytes, Mapping)):
        raise ValueError(f"{what} must be a float or a list of floats, got {value!r}")
    else:
        items = list(value)
        if len(items) != n:
            raise ValueError(
                f"{what} must have one value per stage ({n}), got {len(items)}: {value!r}"
            )
        labelled = [(f"{what}[{i}]", v) for i, v in enumerate(items)]
    out = []
    for label, v in labelled:
        x = _checks.real(v, label)
        if not (math.isfinite(x) and x >= 0.0):
            raise ValueError(f"{label} must be a non-negative finite number, got {v!r}")
        out.append(x)
    return out


def _per_stage(
    value: Any, what: str, n_drive: int, n_coast: int, coast_given: bool
) -> tuple[list[float], list[float]]:
    """(drive values, coast values) from a float, a per-stage list or {"drive", "coast"}."""
    if isinstance(value, Mapping):
        if set(value) != {"drive", "coast"}:
            raise ValueError(
                f"{what} as a dict must have exactly the keys 'drive' and 'coast', "
                f"got {sorted(map(str, value))}"
            )
        return (
            _stage_values(value["drive"], f"{what}['drive']", n_drive),
            _stage_values(value["coast"], f"{what}['coast']", n_coast),
        )
    if not _is_scalar(value) and coast_given and n_coast != n_drive:
        raise ValueError(
            f"{what}: a list applies to both sides, but drive_stages has {n_drive} stages and "
            f"coast_stages {n_coast}; give {{'drive': [...], 'coast': [...]}}"
        )
    drive = _stage_values(value, what, n_drive)
    return drive, (drive if n_coast == n_drive else _stage_values(value, what, n_coast))


def _plain(value: Any) -> Any:
    """A per-stage value as plain floats, tuples and dicts."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if _is_scalar(value):
        return float(value)
    return tuple(float(v) for v in value)
