"""Crankshaft torque of an N-cylinder four-stroke engine, as crank-angle harmonics.

Each cylinder ``i`` reaches its firing TDC at crank angle ``theta_i`` (its firing angle)
and adds, at crank angle ``theta`` and local angle ``theta - theta_i``,

* the gas torque ``T_g = (p - p_crankcase) A s'``: the gas force on the piston through
  the slider-crank lever ``s' = ds/dtheta`` (virtual work), and
* the inertia torque ``T_i = -m omega² s' s''`` of its reciprocating mass at the constant
  crank speed ``omega``,

with the exact kinematics of :class:`~gearcore.excitation.crank.SliderCrank`. The crank
is rigid (one torque at the flywheel); the torque sum over the cylinders is decomposed over
one 720° cycle (:func:`~gearcore.excitation.harmonics.crank_harmonics`) into half orders
in the convention of :meth:`gearcore.Model.add_angle_load`: crank angle 0 is cylinder 1's
firing TDC, ``T = mean + sum A cos(q theta + phi)``. With equal firing intervals of
``720°/N`` only the orders that are multiples of ``N/2`` survive the sum.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from gearcore import _checks
from gearcore.excitation.crank import SliderCrank
from gearcore.excitation.harmonics import CYCLE, CrankHarmonics, crank_harmonics, cycle_angles
from gearcore.excitation.pressure import PressureTrace
from gearcore.model import Model, specs

__all__ = ["Engine", "EngineTorque", "engine_torque"]


@dataclasses.dataclass(frozen=True)
class Engine:
    """A four-stroke engine of identical cylinders on a rigid crankshaft.

    Parameters
    ----------
    crank : SliderCrank
        Every cylinder's crank train (bore, stroke, rod, reciprocating mass).
    cylinders : int
        Number of cylinders N (>= 1).
    firing_order : sequence of int, optional
        Cylinder numbers (1 .. N, each once) in firing order, at equal intervals of
        ``720°/N``: cylinder ``firing_order[k]`` fires at ``k 4 pi / N``. Default
        ``1, 2, ..., N``. Give this or ``firing_angles``.
    firing_angles : sequence of float, optional
        Each cylinder's firing-TDC crank angle, rad, in cylinder order (1 .. N), for
        unequal intervals (a V-twin, a big-bang crank); give degrees as ``np.array(...)
        * gc.units.deg``. Wrapped into [0, 4 pi).

    Raises
    ------
    ValueError
        Naming the argument: a crank that is not a SliderCrank, a cylinder count below
        1, a firing order that is not a permutation of 1 .. N, firing angles that are not
        N finite numbers, or both firing arguments.
    """

    crank: SliderCrank
    cylinders: int
    firing_order: tuple[int, ...] | None = None
    firing_angles: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.crank, SliderCrank):
            raise ValueError(f"crank must be a SliderCrank, got {type(self.crank).__name__}")
        n = self.cylinders
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"cylinders must be an integer >= 1, got {_checks.brief(n)}")
        n = int(n)
        object.__setattr__(self, "cylinders", n)
        if self.firing_order is not None and self.firing_angles is not None:
            raise ValueError("give firing_order (equal intervals) or firing_angles, not both")
        if self.firing_angles is not None:
            try:
                angles = np.array(self.firing_angles, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(
                    f"firing_angles must be {n} crank angles in rad, got "
                    f"{_checks.brief(self.firing_angles)}"
                ) from None
            if angles.shape != (n,) or not np.all(np.isfinite(angles)):
                raise ValueError(
                    f"firing_angles must be {n} finite crank angles in rad (one per "
                    f"cylinder), got {_checks.brief(self.firing_angles)}"
                )
            object.__setattr__(self, "firing_angles", tuple(float(a) for a in angles % CYCLE))
            return
        order = tuple(range(1, n + 1))
        if self.firing_order is not None:
            try:
                items = list(self.firing_order)
            except TypeError:
                items = []
            integers = all(
                isinstance(c, (int, np.integer)) and not isinstance(c, bool) for c in items
            )
            if not integers or sorted(int(c) for c in items) != list(order):
                raise ValueError(
                    f"firing_order must list the cylinders 1 .. {n} once each, got "
                    f"{_checks.brief(self.firing_order)}"
                )
            order = tuple(int(c) for c in items)
        angles_by_cylinder = [0.0] * n
        for k, cylinder in enumerate(order):
            angles_by_cylinder[cylinder - 1] = k * CYCLE / n
        object.__setattr__(self, "firing_order", order)
        object.__setattr__(self, "firing_angles", tuple(angles_by_cylinder))

    @property
    def displacement(self) -> float:
        """Total swept volume ``N V_d``, m³."""
        return self.cylinders * self.crank.displacement

    @property
    def firing_frequency_order(self) -> float:
        """The firing order ``N/2``: firings per crank revolution."""
        return self.cylinders / 2.0


@dataclasses.dataclass(frozen=True)
class EngineTorque:
    """The crankshaft torque of an :class:`Engine` over one 720° cycle, N m.

    Gas and inertia parts are kept apart (their harmonics add: the decomposition is
    linear). Crank angle 0 is cylinder 1's firing TDC; positive torque drives the crank.
    """

    engine: Engine  #: the engine
    speed: float  #: crank speed of the inertia torque, rad/s
    theta: np.ndarray = dataclasses.field(repr=False)  #: crank angles 4 pi j / M, rad
    gas: np.ndarray = dataclasses.field(repr=False)  #: gas torque at theta, N m
    inertia: np.ndarray = dataclasses.field(repr=False)  #: reciprocating inertia torque, N m
    cylinder_gas: np.ndarray = dataclasses.field(repr=False)  #: (N, M) per cylinder, N m
    sources: tuple[str, ...] = ()  #: the pressure traces' sources, per cylinder

    @property
    def total(self) -> np.ndarray:
        """Gas plus inertia torque at :attr:`theta`, N m."""
        return self.gas + self.inertia

    @property
    def mean(self) -> float:
        """Mean crank torque over the cycle, N m (the gas part: inertia averages to 0)."""
        return float(np.mean(self.total))

    @property
    def mean_gas(self) -> float:
        """Mean gas torque, N m: the net indicated work per cycle over 4 pi, summed over
        the cylinders."""
        return float(np.mean(self.gas))

    def harmonics(self, part: str = "total") -> CrankHarmonics:
        """Half-order harmonics of the torque (FFT over the 720° cycle).

        Parameters
        ----------
        part : {"total", "gas", "inertia"}
            Which torque.

        Returns
        -------
        CrankHarmonics
            Mean (N m), orders (cycles/rev), amplitudes (N m) and phases (rad) in the
            convention of :meth:`gearcore.Model.add_angle_load`.

        Raises
        ------
        ValueError
            If ``part`` is not one of the three.
        """
        signals = {"total": self.total, "gas": self.gas, "inertia": self.inertia}
        if part not in signals:
            raise ValueError(f"part must be 'total', 'gas' or 'inertia', got {part!r}")
        return crank_harmonics(signals[part])

    def orders(
        self, max_order: float = 12.0, *, min_amplitude: float = 0.0, part: str = "total"
    ) -> list[tuple[float, float, float]]:
        """``(order, amplitude, phase)`` triples for :meth:`gearcore.Model.add_angle_load`.

        Parameters
        ----------
        max_order : float, default 12
            Highest order kept, cycles per revolution (> 0).
        min_amplitude : float, default 0
            Orders with a smaller amplitude are left out, N m (>= 0); give e.g. 1e-9 of
            the largest to drop the orders an even firing cancels.
        part : {"total", "gas", "inertia"}
            Which torque.

        Returns
        -------
        list of (float, float, float)
            Order (cycles/rev), amplitude (N m), phase (rad).
        """
        return self.harmonics(part).rows(max_order, min_amplitude=min_amplitude)

    def add_to(
        self,
        model: Model,
        name: str,
        dof: str,
        *,
        reference: str | None = None,
        max_order: float = 12.0,
        min_amplitude: float = 0.0,
        mean: float | None = None,
    ) -> None:
        """Add this torque to ``model`` as a crank-angle load (:meth:`Model.add_angle_load`).

        Parameters
        ----------
        model : gearcore.Model
            The model (changed in place).
        name : str
            Name of the new load.
        dof : str
            The DOF it drives (the flywheel).
        reference : str, optional
            The DOF whose angle is the crank angle (default ``dof``). Its initial position
            places cylinder 1's firing TDC: angle 0.
        max_order, min_amplitude : float
            As :meth:`orders`.
        mean : float, optional
            Mean torque, N m. Default :attr:`mean`, the indicated torque: without the
            engine's friction in the model it accelerates the driveline; give the losses'
            balance (:func:`gearcore.driveline.mean_torque_for_balance`) instead to hold
            the speed.

        Raises
        ------
        ValueError
            As :meth:`gearcore.Model.add_angle_load`.
        """
        value = self.mean if mean is None else _checks.real(mean, "mean")
        model.add_angle_load(
            name,
            dof,
            reference=reference,
            mean=value,
            orders=self.orders(max_order, min_amplitude=min_amplitude),
        )

    def replace_in(
        self,
        model: Model,
        load: str = "engine",
        *,
        max_order: float = 12.0,
        min_amplitude: float = 0.0,
        mean: float | None = None,
    ) -> Model:
        """A copy of ``model`` whose crank-angle load ``load`` carries this torque's orders
        (a preset's engine load replaced by the engine model's).

        Parameters
        ----------
        model : gearcore.Model
            The model (not changed).
        load : str, default "engine"
            Its crank-angle load (:meth:`gearcore.Model.add_angle_load`).
        max_order, min_amplitude : float
            As :meth:`orders`.
        mean : float, optional
            Mean torque, N m. Default: the load's own mean (a preset's balances its
            losses at the nominal speed); give :attr:`mean` for the indicated torque.

        Returns
        -------
        gearcore.Model
            The new model, the load's reference DOF unchanged.

        Raises
        ------
        ValueError
            If ``load`` is not a crank-angle load of ``model``, or as :meth:`orders`.
        """
        if not isinstance(model, Model):
            raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
        if load not in model.loads:
            raise ValueError(f"load {load!r} is not a load of the model (loads: {model.loads})")
        record = model.spec(load)
        if not isinstance(record, specs.AngleLoad):
            raise ValueError(
                f"load {load!r} must be a crank-angle load (Model.add_angle_load), got a "
                f"{type(record).__name__}"
            )
        value = record.mean if mean is None else _checks.real(mean, "mean")
        rows = tuple(self.orders(max_order, min_amplitude=min_amplitude))
        new = dataclasses.replace(record, mean=value, orders=rows)
        return Model.from_specs(new if r.name == load else r for r in model.specs)

    def plot_torque(self, *, max_order: float = 12.0, ax=None):
        """Torque over the 720° cycle (gas, inertia, total) beside its harmonic amplitudes.

        Parameters
        ----------
        max_order : float, default 12
            Highest order shown in the bar chart, cycles per revolution.
        ax : sequence of two matplotlib.axes.Axes, optional
            Axes for the trace and the bars (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure: torque (N m) over crank angle (deg), amplitudes (N m) over order.
        """
        from gearcore.plotting import excitation

        return excitation.plot_engine_torque(self, max_order=max_order, ax=ax)


def engine_torque(
    engine: Engine,
    pressure: PressureTrace | Sequence[PressureTrace],
    speed: float,
    *,
    crankcase_pressure: float = 1.0e5,
    samples: int = 1440,
) -> EngineTorque:
    """Crankshaft torque of ``engine`` from cylinder pressure and reciprocating inertia.

    Parameters
    ----------
    engine : Engine
        Geometry, cylinder count and firing angles.
    pressure : PressureTrace or sequence of PressureTrace
        Absolute cylinder pressure from firing TDC over 720°: one trace for every
        cylinder, or one per cylinder in cylinder order (1 .. N; a cylinder-to-cylinder
        spread). Measured (:class:`PressureTrace`) or parametric
        (:func:`~gearcore.excitation.pressure.wiebe_cycle`). Each is interpolated
        linearly at the cylinder's local angles: sample it at 1° or finer.
    speed : float
        Crank speed for the inertia torque, rad/s (> 0; ``800 * gc.units.rpm``).
    crankcase_pressure : float, default 1e5
        Absolute pressure under the pistons, Pa (>= 0): the gas force is ``(p -
        p_crankcase) A``. It changes the harmonics (a constant pressure still turns the
        crank back and forth), not the mean.
    samples : int, default 1440
        Crank angles over the cycle (0.5° at 1440; >= 16): the harmonics resolve orders
        up to ``samples / 4``.

    Returns
    -------
    EngineTorque
        Gas, inertia and total torque at ``4 pi j / samples`` with their harmonics.

    Raises
    ------
    ValueError
        Naming the argument: not an Engine, the wrong number of pressure traces, a bad
        speed, crankcase pressure or sample count.
    """
    if not isinstance(engine, Engine):
        raise ValueError(f"engine must be an Engine, got {type(engine).__name__}")
    if isinstance(pressure, PressureTrace):
        traces: list[PressureTrace] = [pressure] * engine.cylinders
    else:
        try:
            traces = list(pressure)
        except TypeError:
            traces = []
        if len(traces) != engine.cylinders or not all(isinstance(t, PressureTrace) for t in traces):
            raise ValueError(
                f"pressure must be a PressureTrace or {engine.cylinders} of them (one per "
                f"cylinder), got {_checks.brief(pressure)}"
            )
    omega = _checks.positive(speed, "speed")
    p_cc = _checks.real(crankcase_pressure, "crankcase_pressure")
    if not (math.isfinite(p_cc) and p_cc >= 0.0):
        raise ValueError(
            f"crankcase_pressure must be finite and >= 0 Pa, got {crankcase_pressure!r}"
        )
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 16:
        raise ValueError(f"samples must be an integer >= 16, got {_checks.brief(samples)}")
    theta = cycle_angles(int(samples))
    crank = engine.crank
    area = crank.piston_area
    gas = np.zeros((engine.cylinders, theta.size))
    inertia = np.zeros_like(theta)
    for i, (fire, trace) in enumerate(zip(engine.firing_angles or (), traces)):
        local = np.mod(theta - fire, CYCLE)
        lever = crank.velocity_ratio(local)
        gas[i] = (trace.at(local) - p_cc) * area * lever
        inertia += crank.inertia_torque(local, omega)
    for arr in (theta, gas, inertia):
        arr.setflags(write=False)
    total_gas = gas.sum(axis=0)
    total_gas.setflags(write=False)
    return EngineTorque(
        engine=engine,
        speed=omega,
        theta=theta,
        gas=total_gas,
        inertia=inertia,
        cylinder_gas=gas,
        sources=tuple(t.source for t in traces),
    )
