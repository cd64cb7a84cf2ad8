"""Perturbations of an ensemble's replicates (:func:`gearcore.ensemble`).

A rattling driveline is chaotic: two runs that start a micrometre apart part ways within
tens of milliseconds, so one run's metric is one sample of a distribution. An ensemble
runs replicates of one design that differ only by a documented perturbation and reports
each metric as a statistic. Each perturbation here is a transform of the model's records
(:mod:`gearcore.model.specs`) driven by the replicate's random generator:

- :func:`initial` — a random deviation of the initial state (size given in SI units);
- :func:`excitation_phase` — the excitation started at a random instant of its cycle
  (a time shift of every load and prescribed motion), or every harmonic at an
  independent random phase (a random-phase multisine);
- :func:`rack_random_pitch` — a new random pitch realization of a rack mesh's teeth;
- :func:`custom` — any function ``f(records, rng) -> records``.

They are frozen dataclasses and pickle, so an ensemble runs on an executor (dask, a
process pool) exactly as it runs in the local threads.
"""

from __future__ import annotations

import abc
import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from gearcore import _checks, gears
from gearcore.model import specs as s

__all__ = [
    "Perturbation",
    "custom",
    "excitation_phase",
    "initial",
    "rack_random_pitch",
]

Records = list[s.Spec]


class Perturbation(abc.ABC):
    """Base of the perturbations: ``apply(records, rng) -> records``."""

    @abc.abstractmethod
    def apply(self, records: Sequence[s.Spec], rng: np.random.Generator) -> Records:
        """The records of one replicate.

        Parameters
        ----------
        records : list of specs
            The design's records (DOFs, elements, loads), not modified.
        rng : numpy.random.Generator
            The replicate's generator (the same for every design of an ensemble, so
            designs are compared on common random numbers).

        Returns
        -------
        list of specs
            The perturbed records.
        """


def _sizes(value: Any, what: str) -> float | dict[str, float]:
    if isinstance(value, Mapping):
        return {
            _checks.name(k, f"{what} key"): _non_negative(v, f"{what}[{k!r}]")
            for k, v in value.items()
        }
    return _non_negative(value, what)


def _non_negative(value: Any, what: str) -> float:
    v = _checks.real(value, what)
    if v < 0:
        raise ValueError(f"{what} must be non-negative, got {value!r}")
    return v


def _size_of(sizes: float | dict[str, float], dof: str) -> float:
    return sizes.get(dof, 0.0) if isinstance(sizes, dict) else sizes


@dataclasses.dataclass(frozen=True)
class Initial(Perturbation):
    """A normal deviation of the initial state (see :func:`initial`)."""

    position: float | dict[str, float] = 0.0
    velocity: float | dict[str, float] = 0.0
    dofs: tuple[str, ...] | None = None
    t0: float = 0.0

    def apply(self, records: Sequence[s.Spec], rng: np.random.Generator) -> Records:
        """The records with each chosen free DOF's initial state moved at random.

        Parameters
        ----------
        records : list of specs
            The design's records.
        rng : numpy.random.Generator
            The replicate's generator.

        Returns
        -------
        list of specs
            The records, the DOFs' initial position and velocity replaced.

        Raises
        ------
        ValueError
            If a DOF named in ``dofs`` or a size dict is not a free DOF of the model.
        """
        free = [r for r in records if isinstance(r, s.Dof) and not r.prescribed]
        names = [r.name for r in free]
        chosen = list(self.dofs) if self.dofs is not None else names
        named = set(chosen)
        for sizes in (self.position, self.velocity):
            if isinstance(sizes, dict):
                named |= set(sizes)
        unknown = sorted(named - set(names))
        if unknown:
            raise ValueError(
                f"perturb.initial: {unknown} are not free DOFs of the model; free DOFs: {names}"
            )
        out = []
        t = self.t0
        for r in records:
            if isinstance(r, s.Dof) and r.name in chosen and not r.prescribed:
                # Two draws per DOF, always, so one DOF's size never shifts another's draw.
                dq, dv = rng.standard_normal(2)
                q0 = (
                    r.initial_position
                    if r.initial_position is not None
                    else r.position + r.speed * t + 0.5 * r.acceleration * t * t
                )
                v0 = (
                    r.initial_velocity
                    if r.initial_velocity is not None
                    else r.speed + r.acceleration * t
                )
                r = dataclasses.replace(
                    r,
                    initial_position=q0 + _size_of(self.position, r.name) * dq,
                    initial_velocity=v0 + _size_of(self.velocity, r.name) * dv,
                )
            out.append(r)
        return out


def initial(
    *,
    position: float | Mapping[str, float] = 0.0,
    velocity: float | Mapping[str, float] = 1e-6,
    dofs: Sequence[str] | None = None,
    t0: float = 0.0,
) -> Initial:
    """Start each replicate at a random deviation from the design's initial state.

    Every chosen free DOF gets ``q0 + position·z1`` and ``v0 + velocity·z2`` with z1, z2
    standard normal draws, where ``q0, v0`` are the DOF's initial state (its nominal
    motion at ``t0`` unless :meth:`gearcore.Model.set_initial` set one). A size of 1e-6
    rad/s is far below anything a measurement resolves, and large enough that a chaotic
    run forgets it within a few hundred milliseconds; a periodic one returns to its orbit.

    Parameters
    ----------
    position, velocity : float or dict of str to float
        Standard deviation of the position (rad or m) and velocity (rad/s or m/s)
        deviations: one number for every chosen DOF, or ``{dof: size}`` (DOFs not
        named are not perturbed in that component); non-negative.
    dofs : list of str, optional
        The free DOFs perturbed (default: all).
    t0 : float
        The start time of the runs, s (where the nominal motion is evaluated).

    Returns
    -------
    Initial
        The perturbation.

    Raises
    ------
    ValueError
        If a size is negative or not finite, or ``dofs`` is not a list of names.
    """
    names = None
    if dofs is not None:
        if isinstance(dofs, str):
            dofs = [dofs]
        names = tuple(_checks.name(d, "dofs item") for d in dofs)
    return Initial(
        position=_sizes(position, "position"),
        velocity=_sizes(velocity, "velocity"),
        dofs=names,
        t0=_checks.real(t0, "t0"),
    )


@dataclasses.dataclass(frozen=True)
class ExcitationPhase(Perturbation):
    """The excitation at a random phase (see :func:`excitation_phase`)."""

    independent: bool = False
    loads: tuple[str, ...] | None = None

    def _targets(self, records: Sequence[s.Spec]) -> list[s.Spec]:
        excitations: list[s.Spec] = [
            r
            for r in records
            if (isinstance(r, s.Load) and r.harmonics)
            or (isinstance(r, s.AngleLoad) and r.orders)
            or (isinstance(r, s.Dof) and r.prescribed and r.harmonics)
        ]
        if self.loads is None:
            return excitations
        names = [r.name for r in excitations]
        unknown = sorted(set(self.loads) - set(names))
        if unknown:
            raise ValueError(
                f"perturb.excitation_phase: {unknown} are not loads or prescribed DOFs "
                f"with harmonics; those of the model: {names}"
            )
        return [r for r in excitations if r.name in self.loads]

    def apply(self, records: Sequence[s.Spec], rng: np.random.Generator) -> Records:
        """The records with the excitation's phases moved at random.

        Parameters
        ----------
        records : list of specs
            The design's records.
        rng : numpy.random.Generator
            The replicate's generator.

        Returns
        -------
        list of specs
            The records, the harmonics' phases replaced.

        Raises
        ------
        ValueError
            If a name in ``loads`` is not a load or prescribed DOF with harmonics.
        """
        targets = {id(r) for r in self._targets(records)}
        time_rows = [h for r in records if id(r) in targets for h in _time_rows(r)]
        angle_rows = [h for r in records if id(r) in targets for h in _angle_rows(r)]
        # One shift of time and one of the reference angle, over the slowest component's
        # period: the waveform is unchanged, only its start moves.
        omegas = [abs(h[0]) for h in time_rows if h[0] != 0]
        orders = [abs(h[0]) for h in angle_rows if h[0] != 0]
        tau = rng.uniform(0.0, 2 * math.pi / min(omegas)) if omegas else 0.0
        theta = rng.uniform(0.0, 2 * math.pi / min(orders)) if orders else 0.0

        def moved(rows: Any, shift: float) -> tuple:
            if self.independent:
                return tuple((w, a, float(rng.uniform(0.0, 2 * math.pi))) for w, a, _ in rows)
            return tuple((w, a, math.remainder(p + w * shift, 2 * math.pi)) for w, a, p in rows)

        out = []
        for r in records:
            if id(r) in targets:
                if isinstance(r, s.AngleLoad):
                    r = dataclasses.replace(r, orders=moved(r.orders, theta))
                else:
                    excited: Any = r  # a Load or a prescribed Dof (see _targets)
                    r = dataclasses.replace(excited, harmonics=moved(excited.harmonics, tau))
            out.append(r)
        return out


def _time_rows(r: Any) -> Any:
    return r.harmonics if isinstance(r, (s.Load, s.Dof)) else ()


def _angle_rows(r: Any) -> Any:
    return r.orders if isinstance(r, s.AngleLoad) else ()


def excitation_phase(
    *, independent: bool = False, loads: Sequence[str] | None = None
) -> ExcitationPhase:
    """Start each replicate's excitation at a random phase.

    By default the whole excitation is shifted: one instant τ, uniform over the period
    of the slowest time harmonic, is added to the time of every load's and prescribed
    motion's harmonics (``phase + omega·τ``), and one angle θ, uniform over the cycle of
    the lowest order, to the reference angle of every crank-angle load
    (``phase + order·θ``). The waveform is the design's; only where the run starts on it
    (relative to the gears' mesh phase and the initial state) changes. With
    ``independent=True`` every harmonic gets its own uniform phase instead: a
    random-phase multisine, whose mean square has the closed form a linear system's
    random-vibration theory gives.

    Parameters
    ----------
    independent : bool
        Draw every harmonic's phase independently (True) or shift the whole excitation
        (False).
    loads : list of str, optional
        The loads and prescribed DOFs perturbed (default: all with harmonics).

    Returns
    -------
    ExcitationPhase
        The perturbation.

    Raises
    ------
    ValueError
        If ``independent`` is not a bool or ``loads`` is not a list of names.
    """
    if not isinstance(independent, (bool, np.bool_)):
        raise ValueError(f"independent must be True or False, got {independent!r}")
    names = None
    if loads is not None:
        if isinstance(loads, str):
            loads = [loads]
        names = tuple(_checks.name(n, "loads item") for n in loads)
    return ExcitationPhase(independent=bool(independent), loads=names)


@dataclasses.dataclass(frozen=True)
class RackRandomPitch(Perturbation):
    """A new random pitch realization of the rack (see :func:`rack_random_pitch`)."""

    elements: tuple[str, ...] | None
    first_tooth: int
    count: int
    amplitude: float

    def apply(self, records: Sequence[s.Spec], rng: np.random.Generator) -> Records:
        """The records with the rack's pitch deviations redrawn, one rack for all the
        chosen meshes.

        Parameters
        ----------
        records : list of specs
            The design's records.
        rng : numpy.random.Generator
            The replicate's generator.

        Returns
        -------
        list of specs
            The records, the rack meshes' errors replaced.

        Raises
        ------
        ValueError
            If a name in ``elements`` is not a rack mesh of the model, or the model has
            no rack mesh.
        """
        meshes = [r.name for r in records if isinstance(r, s.RackMesh)]
        chosen = list(self.elements) if self.elements is not None else meshes
        unknown = sorted(set(chosen) - set(meshes))
        if unknown or not chosen:
            raise ValueError(
                f"perturb.rack_random_pitch: {unknown or chosen} are not rack meshes of "
                f"the model; its rack meshes: {meshes}"
            )
        # One seed: the meshes of one rack see the same realization.
        seed = int(rng.integers(0, 2**63 - 1))
        out = []
        for r in records:
            if isinstance(r, s.RackMesh) and r.name in chosen:
                rack = r.pair.gear
                assert isinstance(rack, gears.Rack)  # a RackMesh's pair has a Rack
                base = r.errors if r.errors is not None else gears.RackErrors(rack.pitch)
                errors = base.with_random_pitch(
                    self.first_tooth, self.count, self.amplitude, seed=seed
                )
                r = dataclasses.replace(r, errors=errors)
            out.append(r)
        return out


def rack_random_pitch(
    elements: str | Sequence[str] | None = None,
    *,
    first_tooth: int,
    count: int,
    amplitude: float,
) -> RackRandomPitch:
    """Give each replicate its own random pitch realization of the rack.

    The rack meshes' errors get :meth:`gearcore.gears.RackErrors.with_random_pitch` on
    teeth ``first_tooth .. first_tooth + count − 1`` (deviations uniform in
    ±``amplitude``, added to the design's), seeded once per replicate from its
    generator: every chosen mesh sees the same rack.

    Parameters
    ----------
    elements : str or list of str, optional
        The rack meshes on that rack (default: every rack mesh of the model).
    first_tooth, count : int
        The first rack tooth varied and how many.
    amplitude : float
        Largest |pitch deviation|, m.

    Returns
    -------
    RackRandomPitch
        The perturbation.

    Raises
    ------
    ValueError
        If a value is out of range (``count`` ≥ 1, ``amplitude`` ≥ 0).
    """
    names = None
    if elements is not None:
        if isinstance(elements, str):
            elements = [elements]
        names = tuple(_checks.name(e, "elements item") for e in elements)
    first = gears.tooth_index(first_tooth, "first_tooth")
    n = gears.tooth_index(count, "count")
    if n < 1:
        raise ValueError(f"count must be positive, got {count!r}")
    return RackRandomPitch(
        elements=names,
        first_tooth=first,
        count=n,
        amplitude=_non_negative(amplitude, "amplitude"),
    )


@dataclasses.dataclass(frozen=True)
class Custom(Perturbation):
    """A user's transform of the records (see :func:`custom`)."""

    function: Callable[[Records, np.random.Generator], Sequence[s.Spec]]

    def apply(self, records: Sequence[s.Spec], rng: np.random.Generator) -> Records:
        """The records the user's function returns.

        Parameters
        ----------
        records : list of specs
            The design's records.
        rng : numpy.random.Generator
            The replicate's generator.

        Returns
        -------
        list of specs
            What the function returned, as a list.

        Raises
        ------
        ValueError
            If the function does not return a sequence of records.
        """
        out = self.function(list(records), rng)
        if isinstance(out, (str, bytes)) or not isinstance(out, Sequence):
            raise ValueError(
                f"perturb.custom: the function must return a list of records, got "
                f"{type(out).__name__}"
            )
        return list(out)


def custom(function: Callable[[Records, np.random.Generator], Sequence[s.Spec]]) -> Custom:
    """Perturb replicates with your own function of the records.

    Parameters
    ----------
    function : callable
        ``function(records, rng) -> records``: the design's records (a list of
        :mod:`gearcore.model.specs` objects; change them with
        :func:`dataclasses.replace`) and the replicate's numpy Generator. It must be
        deterministic given ``rng`` and, for executors, picklable (a module-level
        function).

    Returns
    -------
    Custom
        The perturbation.

    Raises
    ------
    ValueError
        If ``function`` is not callable.
    """
    if not callable(function):
        raise ValueError(f"function must be callable, got {function!r}")
    return Custom(function=function)
