"""gearcore C++ core: network model, CVODE integration, linearization.

Type stub of the pybind11 module built from cpp/bindings/*.cpp. First generated with
pybind11-stubgen, then curated by hand: the dictionaries the bindings build are TypedDicts,
the arrays carry their dtype. ``tests/test_typing.py`` checks it against the built module
(``python -m mypy.stubtest gearcore._core``); change it with the bindings.

Scalar arguments are what pybind11's casters accept: a C++ ``double`` takes any object
with ``__float__`` or ``__index__`` (Python and numpy numbers), an integer any object with
``__int__`` or ``__index__``; a ``std::vector`` or ``std::array`` any sequence (its length
checked at the call for an array).
"""

from collections.abc import Callable, Sequence
from typing import SupportsFloat, SupportsIndex, SupportsInt, TypeAlias, TypedDict, type_check_only

import numpy as np
import numpy.typing as npt

_Float: TypeAlias = SupportsFloat | SupportsIndex  # a C++ double
_Int: TypeAlias = SupportsInt | SupportsIndex  # a C++ int or long
# std::vector<std::array<double, 3>> rows: (frequency rad/s or order, amplitude, phase rad).
_Harmonics: TypeAlias = Sequence[Sequence[_Float]]
# std::vector<std::array<double, 4>> rows: clutch stages (end_angle rad, stiffness N m/rad,
# friction N m, damping N m s/rad) or cubic spline pieces (c0, c1, c2, c3).
_Rows4: TypeAlias = Sequence[Sequence[_Float]]
# Tooth defects: (side "pinion" | "gear", tooth, width m, k_unit N/m/m (0: default), depth m,
# start, end: the depth's extent as fractions of the path of contact, 0, 0: all of it).
_Defect: TypeAlias = tuple[str, _Int, _Float, _Float, _Float, _Float, _Float]
# A 1-D input (a float statistic) or an N-D one (an array of the other axes).
_Values: TypeAlias = float | npt.NDArray[np.float64]
_Counts: TypeAlias = int | npt.NDArray[np.int64]

# Every bound class has pybind11's metaclass (pybind11_builtins.pybind11_type, a subclass of
# type that no stub can import): named here so that stubtest sees a metaclass.
@type_check_only
class _pybind11_type(type): ...

@type_check_only
class _GearMeshInfo(TypedDict):
    period: float
    contact_length: float
    mean_stiffness: float
    pair_stiffness: float
    slots: int
    phase_points: list[float]
    bridged_jumps: int
    offset_jumps: list[float]

@type_check_only
class _LinearMatrices(TypedDict):
    mass: npt.NDArray[np.float64]  # the diagonal of M, (n,)
    stiffness: npt.NDArray[np.float64]  # (n, n)
    damping: npt.NDArray[np.float64]  # (n, n)
    free_dofs: list[int]  # the model DOF index of each row
    rigid_body_modes: int
    element_stiffness: list[float]  # per element, model order

@type_check_only
class _StatsDict(TypedDict):
    steps: int
    rhs_evals: int
    jac_evals: int
    root_evals: int
    events: int
    error_test_failures: int
    nonlinear_convergence_failures: int
    reinitializations: int

@type_check_only
class _EventTable(TypedDict):
    t: npt.NDArray[np.float64]
    element: npt.NDArray[np.intc]
    from_mode: npt.NDArray[np.intc]
    to_mode: npt.NDArray[np.intc]
    rate: npt.NDArray[np.float64]

@type_check_only
class _BatchResult(TypedDict):
    done: npt.NDArray[np.bool_]  # (variants,)
    status: npt.NDArray[np.intc]  # (variants,)
    flag: list[str]
    message: list[str]
    t_reached: npt.NDArray[np.float64]  # (variants,)
    seconds: npt.NDArray[np.float64]  # (variants,)
    stats: npt.NDArray[np.longlong]  # (variants, 8), columns STATS_FIELDS
    values: npt.NDArray[np.float64]  # (variants, reducers)
    interrupted: bool

class PairProfile(metaclass=_pybind11_type):
    """One tooth pair's stiffness (N/m) and error (m) over its contact, in local phase
    (rad of gear angle): cubic pieces in ``u = s - knots[i]`` (gearcore::PairProfile)."""

    def __init__(
        self,
        *,
        knots: Sequence[_Float] = ...,
        stiffness: _Rows4 = ...,
        error: _Rows4 = ...,
    ) -> None: ...
    @property
    def knots(self) -> list[float]: ...
    @knots.setter
    def knots(self, value: Sequence[_Float]) -> None: ...
    @property
    def stiffness(self) -> list[list[float]]: ...
    @stiffness.setter
    def stiffness(self, value: _Rows4) -> None: ...
    @property
    def error(self) -> list[list[float]]: ...
    @error.setter
    def error(self, value: _Rows4) -> None: ...

class MeshOffset(metaclass=_pybind11_type):
    """A mesh offset: error and backlash-change cubics on knots in mesh phase
    (gearcore::MeshOffset)."""

    def __init__(
        self, *, knots: Sequence[_Float] = ..., error: _Rows4 = ..., backlash: _Rows4 = ...
    ) -> None: ...
    @property
    def knots(self) -> list[float]: ...
    @knots.setter
    def knots(self, value: Sequence[_Float]) -> None: ...
    @property
    def error(self) -> list[list[float]]: ...
    @error.setter
    def error(self, value: _Rows4) -> None: ...
    @property
    def backlash(self) -> list[list[float]]: ...
    @backlash.setter
    def backlash(self, value: _Rows4) -> None: ...

class GearMeshSpec(metaclass=_pybind11_type):
    """A gear (or rack) mesh's fields (gearcore::GearMeshSpec); its DOF terms are given
    to Model.add_gear_mesh / add_mesh by name."""

    def __init__(
        self,
        *,
        base_radius_pinion: _Float = ...,
        base_radius_gear: _Float = ...,
        teeth_pinion: _Int = ...,
        teeth_gear: _Int = ...,
        profile: PairProfile = ...,
        backlash: _Float = ...,
        damping: _Float = ...,
        law: str = ...,
        phase_offset: _Float = ...,
        pinion_errors: Sequence[_Float] = ...,
        gear_errors: Sequence[_Float] = ...,
        defects: Sequence[_Defect] = ...,
        face_width: _Float = ...,
        error_in_damping: bool = ...,
        jump_threshold: _Float = ...,
        jump_width: _Float = ...,
        rack: bool = ...,
        rack_errors: Sequence[_Float] = ...,
        rack_first_tooth: _Int = ...,
        offset: MeshOffset = ...,
        geometric: bool = ...,
        pressure_angle: _Float = ...,
        contact_start: _Float = ...,
    ) -> None: ...
    base_radius_pinion: float
    base_radius_gear: float
    teeth_pinion: int
    teeth_gear: int
    profile: PairProfile
    backlash: float
    damping: float
    law: str
    phase_offset: float
    pinion_errors: list[float]
    gear_errors: list[float]
    @property
    def defects(self) -> list[tuple[str, int, float, float, float, float, float]]: ...
    @defects.setter
    def defects(self, value: Sequence[_Defect]) -> None: ...
    face_width: float
    error_in_damping: bool
    jump_threshold: float
    jump_width: float
    rack: bool
    rack_errors: list[float]
    rack_first_tooth: int
    offset: MeshOffset
    geometric: bool
    pressure_angle: float
    contact_start: float

class RackMeshSpec(metaclass=_pybind11_type):
    """A rack mesh, described physically (gearcore/elements/rack_mesh.hpp; SI units): the gear,
    the rack, one pair's profile, the rack's errors and the DOFs of the deflection. Every
    field is keyword-settable; the core validates them in ``Model.add_rack_mesh``."""

    def __init__(
        self,
        *,
        base_radius: _Float = ...,
        pitch_radius: _Float = ...,
        teeth: _Int = ...,
        pressure_angle: _Float = ...,
        rack_pitch: _Float = ...,
        pitch_point_phase: _Float = ...,
        face_width: _Float = ...,
        profile: PairProfile = ...,
        backlash: _Float = ...,
        damping: _Float = ...,
        law: str = ...,
        phase_offset: _Float = ...,
        rack_tooth: _Int = ...,
        error_in_damping: bool = ...,
        geometric: bool = ...,
        jump_threshold: _Float = ...,
        jump_width: _Float = ...,
        pitch_deviations: Sequence[tuple[_Int, _Float]] = ...,
        centre_steps: Sequence[tuple[_Float, _Float]] = ...,
        centre_drifts: Sequence[tuple[_Float, _Float, _Float]] = ...,
        rack: str = ...,
        carrier: str = ...,
        normal: str = ...,
        extra_terms: Sequence[tuple[str, _Float]] = ...,
        max_teeth: _Int = ...,
    ) -> None: ...
    base_radius: float  # m
    pitch_radius: float  # m
    teeth: int
    pressure_angle: float  # rad
    rack_pitch: float  # m
    pitch_point_phase: float  # rad
    face_width: float  # m
    profile: PairProfile
    backlash: float  # m
    damping: float  # N s/m
    law: str  # "elastobacklash" | "kelvin_voigt"
    phase_offset: float  # rad
    rack_tooth: int
    error_in_damping: bool
    geometric: bool
    jump_threshold: float
    jump_width: float
    # (tooth, deviation m), (position m, step m), (start m, end m, change m).
    @property
    def pitch_deviations(self) -> list[tuple[int, float]]: ...
    @pitch_deviations.setter
    def pitch_deviations(self, value: Sequence[tuple[_Int, _Float]]) -> None: ...
    @property
    def centre_steps(self) -> list[tuple[float, float]]: ...
    @centre_steps.setter
    def centre_steps(self, value: Sequence[tuple[_Float, _Float]]) -> None: ...
    @property
    def centre_drifts(self) -> list[tuple[float, float, float]]: ...
    @centre_drifts.setter
    def centre_drifts(self, value: Sequence[tuple[_Float, _Float, _Float]]) -> None: ...
    rack: str  # "": none
    carrier: str
    normal: str
    @property
    def extra_terms(self) -> list[tuple[str, float]]: ...
    @extra_terms.setter
    def extra_terms(self, value: Sequence[tuple[str, _Float]]) -> None: ...
    max_teeth: int

class Model(metaclass=_pybind11_type):
    def __init__(self) -> None: ...
    def copy(self) -> Model: ...
    def add_inertia(self, name: str, inertia: _Float) -> int: ...
    def add_mass(self, name: str, mass: _Float) -> int: ...
    def prescribe(
        self, dof: str, position: _Float, speed: _Float, harmonics: _Harmonics
    ) -> None: ...
    def set_speed(
        self, dof: str, speed: _Float, acceleration: _Float, position: _Float
    ) -> None: ...
    def set_initial(self, dof: str, position: _Float | None, velocity: _Float | None) -> None: ...
    def add_spring(
        self,
        name: str,
        a: str,
        b: str | None,
        stiffness: _Float,
        damping: _Float,
        arm_a: _Float,
        arm_b: _Float,
    ) -> None: ...
    def add_drag(
        self,
        name: str,
        a: str,
        b: str | None,
        viscous: _Float,
        coulomb: _Float,
        coulomb_speed: _Float,
        arm_a: _Float,
        arm_b: _Float,
        friction_law: str = ...,
    ) -> None: ...
    def add_clearance(
        self,
        name: str,
        a: str,
        b: str | None,
        stiffness: _Float,
        backlash: _Float,
        damping: _Float,
        arm_a: _Float,
        arm_b: _Float,
        law: str,
    ) -> None: ...
    def add_clutch_damper(
        self,
        name: str,
        a: str,
        b: str | None,
        drive: _Rows4,
        coast: _Rows4,
        end_stop_stiffness: _Float,
        friction_speed: _Float,
        arm_a: _Float,
        arm_b: _Float,
        friction_law: str = ...,
    ) -> None: ...
    def add_gear_mesh(
        self,
        name: str,
        pinion: str,
        gear: str,
        spec: GearMeshSpec,
        lateral_pinion: str = ...,
        lateral_gear: str = ...,
    ) -> None: ...
    def add_mesh(
        self,
        name: str,
        pinion: str,
        gear: str,
        spec: GearMeshSpec,
        terms: Sequence[tuple[str, _Float]],
    ) -> None: ...
    def add_rack_mesh(self, name: str, gear: str, spec: RackMeshSpec) -> None: ...
    def gear_mesh_offset(self, name: str, phi: Sequence[_Float]) -> list[tuple[float, float]]: ...
    def gear_mesh_pair_clearance(
        self, name: str, pair: int, s: Sequence[_Float]
    ) -> list[list[float]]: ...
    # (knots rad, error cubics m, backlash cubics m) of the mesh offset, as held.
    def gear_mesh_offset_cubics(
        self, name: str
    ) -> tuple[list[float], list[list[float]], list[list[float]]]: ...
    def gear_mesh_info(self, name: str) -> _GearMeshInfo: ...
    def gear_mesh_stiffness(self, name: str, phi: Sequence[_Float]) -> list[float]: ...
    def add_load(self, name: str, dof: str, mean: _Float, harmonics: _Harmonics) -> None: ...
    def add_angle_load(
        self, name: str, dof: str, reference: str, mean: _Float, orders: _Harmonics
    ) -> None: ...
    def forcing_frequencies(self) -> list[float]: ...
    def dof_index(self, name: str) -> int: ...
    def element_index(self, name: str) -> int: ...
    @property
    def num_free(self) -> int: ...
    @property
    def dof_names(self) -> list[str]: ...
    @property
    def dof_kinds(self) -> list[str]: ...  # "rotational" | "translational"
    @property
    def prescribed(self) -> list[bool]: ...
    @property
    def element_names(self) -> list[str]: ...
    @property
    def element_kinds(self) -> list[str]: ...
    @property
    def load_names(self) -> list[str]: ...

class Method(metaclass=_pybind11_type):
    bdf: Method
    adams: Method
    __members__: dict[str, Method]
    def __init__(self, value: _Int) -> None: ...
    def __eq__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...
    def __index__(self) -> int: ...
    def __int__(self) -> int: ...
    def __ne__(self, other: object) -> bool: ...
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class SimulationOptions(metaclass=_pybind11_type):
    """gearcore::SimulationOptions: times s, tolerances, step controls (0: the core's
    default), the deviation state at t0 (empty: the model's initial conditions)."""

    t0: float
    t_end: float
    dt: float
    rtol: float
    atol: list[float]  # per state, positions then velocities; empty: the defaults
    method: Method
    max_step: float
    max_steps: int
    initial_state: list[float]
    max_window_events: int
    event_window: float
    exact_rms: bool
    def __init__(
        self,
        *,
        t0: _Float = 0.0,
        t_end: _Float = 1.0,
        dt: _Float = 0.0001,
        rtol: _Float = 1e-08,
        atol: Sequence[_Float] = [],
        method: Method = ...,
        max_step: _Float = 0.0,
        max_steps: _Int = 0,
        initial_state: Sequence[_Float] = [],
        max_window_events: _Int = 200,
        event_window: _Float = 1e-05,
        exact_rms: bool = True,
    ) -> None: ...
    def __getstate__(self) -> tuple[object, ...]: ...
    def __setstate__(self, state: tuple[object, ...]) -> None: ...

class SolverStats(metaclass=_pybind11_type):
    def as_dict(self) -> _StatsDict: ...

class Event(metaclass=_pybind11_type):
    @property
    def t(self) -> float: ...
    @property
    def element(self) -> int: ...
    @property
    def from_mode(self) -> int: ...
    @property
    def to_mode(self) -> int: ...
    @property
    def rate(self) -> float: ...

class Solution(metaclass=_pybind11_type):
    """Signals are read-only views into the C++ solution: (channels, filled) for the
    channel arrays, (filled,) for ``t``."""

    @property
    def dof_names(self) -> list[str]: ...
    @property
    def element_names(self) -> list[str]: ...
    @property
    def prescribed(self) -> list[bool]: ...
    @property
    def status(self) -> int: ...
    @property
    def flag_name(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def t_reached(self) -> float: ...
    @property
    def final_state(self) -> list[float]: ...
    @property
    def stats(self) -> SolverStats: ...
    @property
    def filled(self) -> int: ...
    @property
    def capacity(self) -> int: ...
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def position(self) -> npt.NDArray[np.float64]: ...
    @property
    def velocity(self) -> npt.NDArray[np.float64]: ...
    @property
    def acceleration(self) -> npt.NDArray[np.float64]: ...
    @property
    def exact_rms(self) -> bool: ...
    @property
    def acceleration_square_integral(self) -> npt.NDArray[np.float64]: ...
    @property
    def reaction(self) -> npt.NDArray[np.float64]: ...
    @property
    def mode(self) -> npt.NDArray[np.int8]: ...  # (elements, filled)
    @property
    def event_table(self) -> _EventTable: ...
    @property
    def force(self) -> npt.NDArray[np.float64]: ...  # (elements, filled)

class Reducer(metaclass=_pybind11_type):
    # window: (t_from, t_to) s, any sequence of two numbers; None: the whole run.
    def __init__(
        self,
        kind: str,
        target: str,
        window: Sequence[_Float] | None = None,
        threshold: _Float = 0.0,
        scale: _Float = 1.0,
    ) -> None: ...
    @property
    def target(self) -> str: ...
    @property
    def scale(self) -> float: ...

INTERRUPTED: int
VARIANT_ERROR: int
STATS_FIELDS: tuple[str, str, str, str, str, str, str, str]

def simulate(model: Model, options: SimulationOptions) -> Solution: ...
def run_batch(
    models: Sequence[Model],
    options: SimulationOptions,
    reducers: Sequence[Reducer],
    *,
    atol: Sequence[Sequence[_Float]] = [],  # per variant (0, 1 or n lists): options.atol's
    scales: npt.ArrayLike | None = None,
    threads: _Int = 0,
    keep: Sequence[bool] = [],
    on_done: Callable[[int, Solution | None], object] | None = None,
    poll_interval: _Float = 0.05,
) -> _BatchResult: ...
def linearize_at_rest(model: Model) -> _LinearMatrices: ...
def linearize(
    model: Model, open_clearances: bool, deflection: Sequence[_Float]
) -> _LinearMatrices: ...
def element_terms(model: Model) -> list[list[tuple[int, float]]]: ...
def natural_frequencies(model: Model) -> npt.NDArray[np.float64]: ...
def default_max_step(model: Model) -> float: ...
def default_absolute_tolerances(model: Model, rtol: _Float) -> list[float]: ...

# x: a native float32 or float64 array (checked at the call), any shape and strides.
def signal_stat(
    x: npt.NDArray[np.float32 | np.float64],
    axis: _Int,
    name: str,
    omit: bool,
    ddof: _Float,
    threads: _Int,
) -> tuple[_Values, int, int, int]:
    """One statistic per signal along axis; returns (values, n_with_nan, n_constant, n_empty)."""

def signal_moments(
    x: npt.NDArray[np.float32 | np.float64],
    axis: _Int,
    omit: bool,
    threads: _Int,
) -> tuple[
    tuple[
        _Counts,
        _Values,
        _Values,
        _Values,
        _Values,
        _Values,
        _Values,
        _Values,
        _Values,
        _Values,
        _Values,
    ],
    int,
    int,
    int,
]: ...
def signal_standardized_moment(
    x: npt.NDArray[np.float32 | np.float64], axis: _Int, k: _Int, omit: bool, threads: _Int
) -> tuple[_Values, int, int, int]: ...

# Solution queries (cpp/bindings/bind_queries.cpp): each computed once, in the core.
# sample_window*: (first, last, status), status "ok", "outside" or "too_few".
def sample_window(t: npt.ArrayLike, t_from: _Float, t_to: _Float) -> tuple[int, int, str]: ...
def sample_window_uniform(
    t0: _Float, dt: _Float, n: _Int, t_last: _Float, t_from: _Float, t_to: _Float
) -> tuple[int, int, str]: ...
def exact_rms(
    square_integral: npt.ArrayLike, t: npt.ArrayLike, first: _Int, last: _Int
) -> float: ...
def rattle_gain(
    loose_inertia: _Float, driving_radius: _Float, drag_torque: _Float, loose_radius: _Float
) -> float: ...
def rattle_level(beta_rms: _Float) -> float: ...
def rattle_index(loose_rms: _Float, reference_rms: _Float) -> float: ...
def nominal_drag_torque(model: Model, dof: str) -> float: ...
def nominal_drag_power(model: Model) -> float: ...
def output_bytes_per_sample(model: Model) -> float: ...

# Deviation states: the free DOFs' positions then velocities minus the nominal motion.
def initial_deviation_state(model: Model, t0: _Float) -> list[float]: ...

# position, velocity: (free DOFs, samples), absolute; returns (samples, 2 free DOFs).
def deviation_states(
    model: Model, t: npt.ArrayLike, position: npt.ArrayLike, velocity: npt.ArrayLike
) -> npt.NDArray[np.float64]: ...

# (impacts, free time s, span s) of element `which` over [t_from, t_to] from its events.
def contact_summary(
    t: npt.ArrayLike,
    element: npt.ArrayLike,
    to_mode: npt.ArrayLike,
    rate: npt.ArrayLike,
    which: _Int,
    mode_at_start: _Int,
    t_from: _Float,
    t_to: _Float,
    threshold: _Float,
) -> tuple[int, float, float, float, float]: ...
def contact_effective_mass(model: Model, element: str) -> float: ...
