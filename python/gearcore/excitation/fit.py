"""Engine-order torque amplitudes fitted to a measured flywheel speed fluctuation.

What an engineer measures at idle is the flywheel's speed fluctuation per engine order
(``Δn_pp`` in rpm peak-to-peak), not the engine torque. :func:`fit_speed_fluctuation`
finds the amplitudes of a model's crank-angle load (:meth:`gearcore.Model.add_angle_load`)
at which a DOF's simulated speed fluctuation matches a target per order:

1. a linear estimate from the linearized model (:func:`gearcore.modal.state_space`): the
   velocity response per unit torque ``H(i q Omega)`` at each order ``q`` and the nominal
   crank speed ``Omega``, so ``A_q = Δn_pp,q / (2 |H|)``;
2. refinement by simulation, since the driveline is nonlinear (clutch friction and
   stages, backlash): each iteration runs the model with the current amplitudes (through
   :func:`gearcore.sweep`, several models in C++ threads at once), measures ``Δn_pp``
   per order (:func:`~gearcore.excitation.speed.speed_fluctuation`) and updates each
   order by a secant step (the first through the origin: no torque, no fluctuation),
   until every order is within ``rtol`` of its target.

The phases of the load's orders are kept; orders of the load without a target keep their
amplitudes. :func:`fit_speed_recording` does the same to the orders measured in a
:class:`gearcore.Recording`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from gearcore import _checks, units
from gearcore.excitation.speed import SpeedFluctuation, speed_fluctuation
from gearcore.model import Model
from gearcore.model import specs as s
from gearcore.results.recording import Recording

__all__ = [
    "SpeedFit",
    "fit_speed_fluctuation",
    "fit_speed_fluctuations",
    "fit_speed_recording",
    "linear_amplitudes",
]

#: Largest factor one iteration may change an amplitude by (a guard against a secant
#: through two nearly equal responses).
MAX_STEP_FACTOR = 4.0


@dataclasses.dataclass(frozen=True)
class SpeedFit:
    """The fitted engine-order torques and how well they reproduce the target."""

    model: Model = dataclasses.field(repr=False)  #: the model with the fitted load
    load: str  #: the crank-angle load fitted
    dof: str  #: the DOF whose speed fluctuation is matched
    orders: np.ndarray  #: the target orders, cycles per revolution
    target: np.ndarray  #: target Δn_pp per order, rad/s
    achieved: np.ndarray  #: simulated Δn_pp per order with :attr:`amplitudes`, rad/s
    amplitudes: np.ndarray  #: fitted torque amplitudes per order, N m
    phases: np.ndarray  #: the orders' phases (kept), rad
    linear_amplitudes: np.ndarray  #: the linear estimate, N m
    iterations: int  #: simulations run
    converged: bool  #: every order within ``rtol`` of its target
    rtol: float  #: the relative tolerance asked
    history: np.ndarray = dataclasses.field(repr=False)  #: (iterations, 2, k): A, Δn_pp
    measured: SpeedFluctuation | None = None  #: the recording's analysis, if fitted to one

    @property
    def residual(self) -> np.ndarray:
        """``achieved / target - 1`` per order, dimensionless."""
        return self.achieved / self.target - 1.0

    @property
    def target_rpm(self) -> np.ndarray:
        """Target Δn_pp per order, rpm."""
        return self.target / units.rpm

    @property
    def achieved_rpm(self) -> np.ndarray:
        """Achieved Δn_pp per order, rpm."""
        return self.achieved / units.rpm

    def orders_rows(self) -> list[tuple[float, float, float]]:
        """The fitted load's ``(order, amplitude, phase)`` rows (every order of the load).

        Returns
        -------
        list of (float, float, float)
            As :meth:`gearcore.Model.add_angle_load` takes them: order (cycles/rev),
            amplitude (N m), phase (rad).
        """
        record = self.model.spec(self.load)
        assert isinstance(record, s.AngleLoad)
        return [tuple(row) for row in record.orders]  # type: ignore[misc]

    def table(self):
        """The fit per order as a DataFrame.

        Returns
        -------
        pandas.DataFrame
            Indexed by ``order``: ``target_rpm``, ``achieved_rpm``, ``residual``,
            ``amplitude_nm``, ``linear_amplitude_nm``, ``phase_rad``.
        """
        import pandas as pd

        frame = pd.DataFrame(
            {
                "target_rpm": self.target_rpm,
                "achieved_rpm": self.achieved_rpm,
                "residual": self.residual,
                "amplitude_nm": self.amplitudes,
                "linear_amplitude_nm": self.linear_amplitudes,
                "phase_rad": self.phases,
            },
            index=pd.Index(self.orders, name="order"),
        )
        return frame

    def plot_convergence(self, *, ax=None):
        """Δn_pp per order over the iterations, against its target.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure: Δn_pp (rpm) over iteration, one line per order, targets dashed.
        """
        from gearcore.plotting import excitation

        return excitation.plot_speed_fit(self, ax=ax)


def _angle_load(model: Model, load: str) -> s.AngleLoad:
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    _checks.name(load, "load")
    if load not in model.loads:
        raise ValueError(f"load {load!r} is not a load of the model (loads: {model.loads})")
    record = model.spec(load)
    if not isinstance(record, s.AngleLoad):
        raise ValueError(
            f"load {load!r} must be a crank-angle load (Model.add_angle_load), got a "
            f"{type(record).__name__}"
        )
    return record


def _targets(target: Any) -> tuple[np.ndarray, np.ndarray]:
    if not isinstance(target, Mapping) or not target:
        raise ValueError(
            "target must be a non-empty mapping {order: peak-to-peak speed in rad/s} (give "
            f"rpm as 30 * gc.units.rpm), got {_checks.brief(target)}"
        )
    orders = np.array([_checks.positive(q, "target order") for q in target])
    values = np.array([_checks.positive(v, f"target[{q!r}]") for q, v in target.items()])
    if np.unique(orders).size != orders.size:
        raise ValueError(f"target orders must not repeat, got {sorted(orders.tolist())}")
    order = np.argsort(orders)
    return orders[order], values[order]


Row = tuple[float, float, float]


@dataclasses.dataclass
class _State:
    """One model's fit in progress."""

    model: Model  # the model as given
    rows: list[Row]  # the load's (order, amplitude, phase) rows, every target order present
    index: list[int]  # the row of each target order
    orders: np.ndarray  # target orders, ascending
    target: np.ndarray  # target Δn_pp, rad/s
    dof: str  # the DOF matched
    linear: np.ndarray  # the linear estimate, N m
    amps: np.ndarray  # the next run's amplitudes, N m
    built: Model  # the model of the last run
    history: list[tuple[np.ndarray, np.ndarray]] = dataclasses.field(default_factory=list)
    done: bool = False


class _Pick:
    """The sweep's model factory: this iteration's model of a variant."""

    def __init__(self, models: dict[int, Model]):
        self.models = models

    def __call__(self, variant: int) -> Model:
        return self.models[variant]


def _with_orders(model: Model, load: str, rows: Sequence[Row]) -> Model:
    def fitted(record: s.Spec) -> s.Spec:
        if isinstance(record, s.AngleLoad) and record.name == load:
            return dataclasses.replace(record, orders=tuple(rows))
        return record

    return Model.from_specs(fitted(r) for r in model.specs)


def _match(rows: Sequence[Row], q: float) -> int | None:
    for i, row in enumerate(rows):
        if abs(row[0] - q) <= 1e-9 * max(1.0, q):
            return i
    return None


def _index(rows: Sequence[Row], q: float) -> int:
    found = _match(rows, q)
    assert found is not None  # every target order was added
    return found


def linear_amplitudes(
    model: Model,
    target: Mapping[float, float],
    *,
    load: str = "engine",
    dof: str | None = None,
    clearances: str = "contact",
) -> np.ndarray:
    """Torque amplitudes giving ``target`` Δn_pp per order in the linearized model.

    ``A_q = Δn_pp,q / (2 |H(i q Omega)|)`` with ``H`` the velocity of ``dof`` per unit
    torque on the load's DOF (:func:`gearcore.modal.state_space`, at rest) and ``Omega``
    the nominal speed of the load's reference DOF.

    Parameters
    ----------
    model : gearcore.Model
        A model with a crank-angle load ``load``.
    target : mapping of float to float
        ``{order: Δn_pp}``, orders in cycles per revolution, Δn_pp in rad/s (> 0).
    load : str, default "engine"
        The crank-angle load (:meth:`gearcore.Model.add_angle_load`).
    dof : str, optional
        The free DOF whose speed is matched (default: the load's DOF).
    clearances : {"contact", "open"}, default "contact"
        Clearances in the linearization (:func:`gearcore.modal.state_space`).

    Returns
    -------
    numpy.ndarray
        N m, one per target order in ascending order.

    Raises
    ------
    ValueError
        Naming the argument: a missing or non-angle load, an unknown or prescribed DOF, a
        reference DOF not spinning, a bad target, or a model with no response at an
        order.
    """
    from gearcore.dynamics import modal

    record = _angle_load(model, load)
    orders, values = _targets(target)
    out_dof = record.dof if dof is None else _checks.name(dof, "dof")
    if out_dof not in model.free_dofs:
        raise ValueError(
            f"dof {out_dof!r} must be a free DOF of the model (free: {model.free_dofs})"
        )
    assert record.reference is not None  # the record fills it in
    speed = model.nominal_speed(record.reference)
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(
            f"the load's reference DOF {record.reference!r} must spin (nominal speed > 0), "
            f"got {speed!r} rad/s"
        )
    a, b, c, d, _ = modal.state_space(
        model, inputs=[record.dof], outputs=[(out_dof, "velocity")], clearances=clearances
    )
    eye = np.eye(a.shape[0])
    gains = []
    for q in orders:
        w = q * speed
        h = complex((c @ np.linalg.solve(1j * w * eye - a, b) + d)[0, 0])
        if not (math.isfinite(abs(h)) and abs(h) > 0.0):
            raise ValueError(f"the linearized model has no response of {out_dof!r} at order {q:g}")
        gains.append(abs(h))
    return values / (2.0 * np.array(gains))


def fit_speed_fluctuation(
    model: Model,
    target: Mapping[float, float],
    *,
    load: str = "engine",
    dof: str | None = None,
    t_end: float = 1.0,
    dt: float = 1e-4,
    window: Sequence[float] | None = None,
    rtol: float = 2e-3,
    max_iterations: int = 15,
    clearances: str = "contact",
    threads: int | None = None,
    **simulate_kwargs: Any,
) -> SpeedFit:
    """Fit a crank-angle load's order amplitudes to a target speed fluctuation per order.

    Parameters
    ----------
    model : gearcore.Model
        A model with a crank-angle load ``load`` on a free DOF; it is not changed (the
        fitted one is :attr:`SpeedFit.model`). Target orders missing from the load are
        added at phase 0.
    target : mapping of float to float
        ``{order: Δn_pp}``: orders in cycles per revolution of the load's reference,
        peak-to-peak speed fluctuations in rad/s (``{2: 30 * gc.units.rpm}``).
    load : str, default "engine"
        The crank-angle load to fit.
    dof : str, optional
        The DOF whose speed is matched (default: the load's DOF, the flywheel).
    t_end, dt : float, default 1.0, 1e-4
        Length and output step of every run, s (:func:`gearcore.simulate`).
    window : (float, float), optional
        The analysed part, s (default: the second half, ``(t_end / 2, t_end)``: the
        start transient left out). Its whole revolutions of the reference are analysed.
    rtol : float, default 2e-3
        Every order must come within this relative distance of its target (> 0).
    max_iterations : int, default 15
        Simulation runs at most (>= 1); not converged by then: a warning, and the last
        iterate is returned with ``converged=False``.
    clearances : {"contact", "open"}, default "contact"
        Clearances in the linear estimate (:func:`linear_amplitudes`).
    threads : int, optional
        Worker threads of the runs (:func:`gearcore.sweep`).
    **simulate_kwargs
        Further options of every run (``rtol`` is the fit's: pass the solver's as
        ``solver_rtol``; ``atol``, ``max_step``, ...).

    Returns
    -------
    SpeedFit
        Fitted amplitudes (N m), achieved and target Δn_pp, iterations, residuals and the
        fitted model.

    Raises
    ------
    ValueError
        Naming the argument (see :func:`linear_amplitudes`; also a bad ``rtol``,
        ``max_iterations``, window or run option).
    RuntimeError
        If a run fails (the solver's flag and message).
    """
    return fit_speed_fluctuations(
        [model],
        [target],
        load=load,
        dof=dof,
        t_end=t_end,
        dt=dt,
        window=window,
        rtol=rtol,
        max_iterations=max_iterations,
        clearances=clearances,
        threads=threads,
        **simulate_kwargs,
    )[0]


def fit_speed_fluctuations(
    models: Sequence[Model],
    targets: Sequence[Mapping[float, float]],
    *,
    load: str = "engine",
    dof: str | None = None,
    t_end: float = 1.0,
    dt: float = 1e-4,
    window: Sequence[float] | None = None,
    rtol: float = 2e-3,
    max_iterations: int = 15,
    clearances: str = "contact",
    threads: int | None = None,
    **simulate_kwargs: Any,
) -> list[SpeedFit]:
    """:func:`fit_speed_fluctuation` of several models at once, each iteration's runs in
    one :func:`gearcore.sweep` (C++ threads): e.g. every idle-stage stiffness of a rattle
    map excited to the same measured fluctuation.

    Parameters
    ----------
    models : sequence of gearcore.Model
        The models, each with the load ``load``.
    targets : sequence of mapping
        One target ``{order: Δn_pp in rad/s}`` per model.
    load, dof, t_end, dt, window, rtol, max_iterations, clearances, threads
        As :func:`fit_speed_fluctuation`, the same for every model.
    **simulate_kwargs
        As :func:`fit_speed_fluctuation`.

    Returns
    -------
    list of SpeedFit
        One per model, in order.

    Raises
    ------
    ValueError
        As :func:`fit_speed_fluctuation`; also when ``models`` and ``targets`` differ in
        length or are empty.
    RuntimeError
        If a run fails.
    """
    from gearcore.simulation.sweeps import sweep

    try:
        models = [models] if isinstance(models, Model) else list(models)
        targets = [targets] if isinstance(targets, Mapping) else list(targets)
    except TypeError:
        raise ValueError(
            "models and targets must be sequences (of gearcore.Model, of {order: Δn_pp}), "
            f"got {type(models).__name__} and {type(targets).__name__}"
        ) from None
    if not models or len(models) != len(targets):
        raise ValueError(
            f"models and targets must be non-empty and of equal length, got {len(models)} "
            f"and {len(targets)}"
        )
    tol = _checks.positive(rtol, "rtol")
    if (
        isinstance(max_iterations, bool)
        or not isinstance(max_iterations, (int, np.integer))
        or max_iterations < 1
    ):
        raise ValueError(
            f"max_iterations must be an integer >= 1, got {_checks.brief(max_iterations)}"
        )
    t_stop = _checks.positive(t_end, "t_end")
    span = (0.5 * t_stop, t_stop) if window is None else _checks.window(window)
    t_start = _checks.real(simulate_kwargs.get("t0", 0.0), "t0")
    if not (t_start <= span[0] < span[1] <= t_stop):
        raise ValueError(
            f"window ({span[0]:g}, {span[1]:g}) s must be increasing and inside the run "
            f"[{t_start:g}, {t_stop:g}] s"
        )
    if "solver_rtol" in simulate_kwargs:
        simulate_kwargs["rtol"] = simulate_kwargs.pop("solver_rtol")

    # Per model: the load's rows with every target order present, the target indices.
    states = []
    for model, target in zip(models, targets):
        record = _angle_load(model, load)
        orders, values = _targets(target)
        out_dof = record.dof if dof is None else _checks.name(dof, "dof")
        rows: list[Row] = [(float(r[0]), float(r[1]), float(r[2])) for r in record.orders]
        for q in orders:
            if _match(rows, q) is None:
                rows.append((float(q), 0.0, 0.0))
        rows.sort(key=lambda r: r[0])
        start = linear_amplitudes(model, target, load=load, dof=out_dof, clearances=clearances)
        states.append(
            _State(
                model=model,
                rows=rows,
                index=[_index(rows, q) for q in orders],
                orders=orders,
                target=values,
                dof=out_dof,
                linear=start,
                amps=start.copy(),
                built=model,
            )
        )

    def measure(sol) -> dict[str, float]:
        # Every order of the load, fitted jointly (an order left out would leak).
        record = sol.model.spec(load)
        found = speed_fluctuation(
            sol,
            record.dof if dof is None else dof,
            [r[0] for r in record.orders],
            reference=record.reference,
            window=span,
        ).peak_to_peak
        return {f"pp{j}": float(v) for j, v in enumerate(found)}

    for _iteration in range(int(max_iterations)):
        active = [i for i, st in enumerate(states) if not st.done]
        if not active:
            break
        built: dict[int, Model] = {}
        for i in active:
            st = states[i]
            for j, k in enumerate(st.index):
                q, _, phase = st.rows[k]
                st.rows[k] = (q, float(st.amps[j]), phase)
            built[i] = _with_orders(st.model, load, st.rows)
        table = sweep(
            _Pick(built),
            {"variant": active},
            grid=False,
            t_end=t_stop,
            dt=dt,
            metrics=[measure],
            threads=threads,
            progress=False,
            **simulate_kwargs,
        )
        for i in active:
            st = states[i]
            row = table[table["variant"] == i].iloc[0]
            if row["status"] != "ok":
                raise RuntimeError(
                    f"fit: the run of model {i} at amplitudes {st.amps.tolist()} N m failed "
                    f"({row['status']}, {row['flag']}): {row['message']}"
                )
            achieved = np.array([row[f"pp{k}"] for k in st.index], dtype=np.float64)
            st.history.append((st.amps.copy(), achieved))
            st.built = built[i]
            if np.all(np.abs(achieved / st.target - 1.0) <= tol):
                st.done = True
                continue
            st.amps = _step(st.history, st.target)
    out = []
    for i, st in enumerate(states):
        amps, achieved = st.history[-1]
        if not st.done:
            warnings.warn(
                f"fit_speed_fluctuation: model {i} not within rtol={tol:g} after "
                f"{len(st.history)} runs (residuals {(achieved / st.target - 1).tolist()})",
                RuntimeWarning,
                stacklevel=2,
            )
        out.append(
            SpeedFit(
                model=st.built,
                load=load,
                dof=st.dof,
                orders=st.orders,
                target=st.target,
                achieved=achieved,
                amplitudes=amps,
                phases=np.array([st.rows[k][2] for k in st.index]),
                linear_amplitudes=st.linear,
                iterations=len(st.history),
                converged=st.done,
                rtol=tol,
                history=np.array([[a, y] for a, y in st.history]),
            )
        )
    return out


def _step(history: list[tuple[np.ndarray, np.ndarray]], target: np.ndarray) -> np.ndarray:
    """The next amplitudes: per order a secant through the last two runs, or through the
    origin after one run or when the secant's slope is not positive."""
    amps, achieved = history[-1]
    new = np.empty_like(amps)
    for j in range(amps.size):
        a, y = amps[j], achieved[j]
        slope = y / a if a > 0.0 else math.nan
        if len(history) >= 2:
            a0, y0 = history[-2][0][j], history[-2][1][j]
            if abs(a - a0) > 1e-12 * max(abs(a), 1e-300):
                secant = (y - y0) / (a - a0)
                if math.isfinite(secant) and secant > 0.0:
                    slope = secant
        if not (math.isfinite(slope) and slope > 0.0):
            new[j] = a * MAX_STEP_FACTOR
            continue
        step = a + (target[j] - y) / slope
        new[j] = min(max(step, a / MAX_STEP_FACTOR), a * MAX_STEP_FACTOR)
    return new


def fit_speed_recording(
    model: Model,
    recording: Recording,
    channel: str,
    orders: Sequence[float],
    *,
    recording_window: Sequence[float] | None = None,
    **fit_kwargs: Any,
) -> SpeedFit:
    """Fit a model's crank-angle load to the speed fluctuation measured in a recording.

    The recording's ``channel`` (a flywheel speed, rad/s) is order-analysed over its crank
    angle (:func:`~gearcore.excitation.speed.speed_fluctuation`: its tacho or encoder, or
    the integral of the speed itself), and the per-order Δn_pp become the target of
    :func:`fit_speed_fluctuation`.

    Parameters
    ----------
    model : gearcore.Model
        The model with a crank-angle load (``load``, default ``"engine"``).
    recording : gearcore.Recording
        The measurement.
    channel : str
        Its flywheel speed channel, rad/s.
    orders : sequence of float
        The orders to match, cycles per revolution (analysed jointly; give every strong
        one).
    recording_window : (float, float), optional
        The recording's analysed part, s (default: all of it).
    **fit_kwargs
        :func:`fit_speed_fluctuation`'s options (``load``, ``dof``, ``t_end``, ...).

    Returns
    -------
    SpeedFit
        As :func:`fit_speed_fluctuation`, with :attr:`SpeedFit.measured` the recording's
        analysis.

    Raises
    ------
    ValueError
        Naming the argument: not a Recording, an unknown channel, bad orders or window,
        or as :func:`fit_speed_fluctuation`.
    """
    if not isinstance(recording, Recording):
        raise ValueError(f"recording must be a gearcore.Recording, got {type(recording).__name__}")
    measured = speed_fluctuation(recording, channel, orders, window=recording_window)
    record = _angle_load(model, fit_kwargs.get("load", "engine"))
    assert record.reference is not None
    nominal = model.nominal_speed(record.reference)
    if nominal > 0.0 and abs(measured.mean_speed / nominal - 1.0) > 0.02:
        warnings.warn(
            f"fit_speed_recording: the recording's mean speed {measured.mean_speed:.6g} rad/s "
            f"differs from the model's nominal {nominal:.6g} rad/s by more than 2 %",
            RuntimeWarning,
            stacklevel=2,
        )
    fit = fit_speed_fluctuation(model, measured.as_dict(), **fit_kwargs)
    return dataclasses.replace(fit, measured=measured)
