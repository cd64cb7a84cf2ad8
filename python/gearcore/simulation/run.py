"""Time integration: :func:`simulate`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from gearcore import _checks, _core
from gearcore.errors import IntegrationError
from gearcore.model import Model
from gearcore.results.solution import Solution


def simulate(
    model: Model,
    t_end: float,
    dt: float,
    *,
    t0: float = 0.0,
    rtol: float = 1e-8,
    atol: float | Mapping[str, float | Sequence[float]] | None = None,
    method: str = "bdf",
    max_step: float | None = None,
    max_steps: int | None = None,
    initial_state: npt.ArrayLike | None = None,
    max_window_events: int = 200,
    event_window: float = 1e-5,
    exact_rms: bool = True,
    oversample: int = 1,
    max_output_bytes: float = 4e9,
) -> Solution:
    """Integrate ``model`` from ``t0`` to ``t_end`` with SUNDIALS CVODE.

    Parameters
    ----------
    model : Model
        The model to integrate; the solution keeps a snapshot of it (:attr:`Solution.model`).
    t_end, dt : float
        End time and output interval, s. Samples are ``t0 + k*dt``, ``k = 0..N`` with
        ``N = round((t_end - t0)/dt)``; ``t_end - t0`` must be a multiple of ``dt``
        within 1e-9 relative. The output comes from CVODE's dense output, so ``dt`` does
        not change the integration.
    t0 : float
        Start time, s (loads and prescribed motions are functions of absolute time).
    rtol : float
        Relative tolerance.
    atol : None, float or dict
        ``None``: per-state defaults, ``rtol`` times each state's physical scale (position
        scale: 1e-6 rad or m, or the smallest clearance on the DOF if smaller, since a
        loaded contact deflects far less than its backlash; velocity scale: position
        scale times the DOF's fastest local frequency with contacts closed, at least
        1 rad/s).
        A float: one absolute tolerance in SI units for every state, as in scipy.
        A dict ``{dof: value}`` or ``{dof: (position_atol, velocity_atol)}``: per DOF,
        the others keep the default.
    method : {"bdf", "adams"}
        CVODE's BDF (stiff, default) or Adams-Moulton; both with Newton iteration and the
        dense linear solver on the analytic Jacobian.
    max_step : float or None
        Step cap, s, fixed. ``None``: for a model with switching surfaces (contacts,
        clutch stages), one eighth of the period of the fastest undamped mode of the
        linearization at rest with contacts closed, so no contact (about half that
        period long) fits inside one step, while a contact is closed or a surface is
        near; in free flight the cap grows to half the time in which the nearest gap
        could close at the current speed under twice the current acceleration
        (re-evaluated after every step, at most 50 times the fixed cap), which halves
        the steps of a rattling gear. No cap for a model without surfaces.
    max_steps : int or None
        Total step budget; exceeding it raises :class:`IntegrationError`
        (``CV_TOO_MUCH_WORK``). ``None``: 5 000 000 per simulated second, at least
        500 000 (the 6-DOF gear pair takes ~550 000 per second at rtol 1e-8).
    initial_state : array or None
        Deviation state at ``t0`` (as returned by :meth:`Solution.final_state`), to
        continue a previous run; ``None`` uses the model's initial conditions.
    max_window_events, event_window : int, float
        Chattering guard: more than ``max_window_events`` located events (contact
        changes) within ``event_window`` seconds of simulated time raise
        :class:`IntegrationError` (flag ``CHATTERING``) instead of grinding on. The
        default (200 in 10 us) is far above any physical impact rate.
    exact_rms : bool
        Integrate every DOF's squared acceleration along the solver steps (the
        quadratic through the dense output at each step's 3 Radau nodes, integrated
        exactly; steps never straddle an event; prescribed DOFs in closed form), so that
        :meth:`Solution.rms` of accelerations is exact whatever ``dt``: impacts last
        ~0.1 ms and RMS from 1e-4 s samples is off by several %. Costs about 10 % more
        time on small models; turn off for runs that need no RMS.
    oversample : int
        Compute the output on a grid ``oversample`` times finer and decimate it to ``dt``
        with a zero-phase FIR low-pass (:class:`Solution` explains), so spectra and sound
        carry no aliases of the 0.1 ms impacts. 1 (default): plain samples.
    max_output_bytes : float
        Memory budget of the output arrays (default 4 GB): a run whose samples would need
        more is refused up front with a ValueError saying how much it needs, instead of
        exhausting the machine's memory (a typo in ``dt`` is the usual cause).

    Returns
    -------
    Solution
        The signals on the output grid, SI units.

    Raises
    ------
    ValueError
        Invalid arguments or an incomplete model.
    IntegrationError
        CVODE failed; carries the flag, the time reached, statistics and the partial
        solution.
    KeyboardInterrupt
        Ctrl-C during the run (polled every few hundred steps).
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    opt = checked_options(
        t0=t0,
        t_end=t_end,
        dt=dt,
        rtol=rtol,
        method=method,
        max_step=max_step,
        max_steps=max_steps,
        max_window_events=max_window_events,
        event_window=event_window,
        exact_rms=exact_rms,
    )
    if (
        isinstance(oversample, bool)
        or not isinstance(oversample, (int, np.integer))
        or not 1 <= oversample <= 64
    ):
        raise ValueError(f"oversample must be an integer in 1..64, got {oversample!r}")
    _check_output_size(model, opt.t0, opt.t_end, opt.dt, int(oversample), max_output_bytes)
    opt.atol = _absolute_tolerances(model, atol, opt.rtol)
    opt.initial_state = [] if initial_state is None else _state(initial_state)
    opt.dt = opt.dt / int(oversample)  # the solver's grid, decimated to dt by Solution

    raw = _core.simulate(model._core, opt)
    solution = Solution(raw, model, int(oversample))
    if raw.status != 0:
        stats = solution.stats
        raise IntegrationError(
            f"integration failed at t={raw.t_reached:.9g} s ({raw.flag_name}): {raw.message}",
            flag=raw.flag_name,
            t=raw.t_reached,
            stats=stats,
            solution=solution,
        )
    return solution


# The integration methods by the names the public API takes.
_METHODS = {"bdf": _core.Method.bdf, "adams": _core.Method.adams}

# The largest step budget and event-window count the core's C long takes on every
# platform it builds for (32-bit long on Windows).
_MAX_COUNT = 2**31 - 1


def _flag(value: object, name: str) -> bool:
    """A boolean option: True/False only (a string such as "false" is refused, not truthy)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {value!r}")


def _count(value: object, name: str, *, none_ok: bool = False) -> int:
    """A positive integer option, range-checked for the core (None: the core's default, 0)."""
    if value is None and none_ok:
        return 0
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or not 0 < value <= _MAX_COUNT
    ):
        extra = " or None" if none_ok else ""
        raise ValueError(
            f"{name} must be a positive integer{extra} (at most {_MAX_COUNT}), got {value!r}"
        )
    return int(value)


def checked_options(
    *,
    t0: object,
    t_end: object,
    dt: object,
    rtol: object,
    method: object,
    max_step: object,
    max_steps: object,
    max_window_events: object,
    event_window: object,
    exact_rms: object,
) -> _core.SimulationOptions:
    """The solver options of :func:`simulate` (and of every variant of a sweep), validated
    once, in the form the core takes: floats, ``max_step`` 0 and ``max_steps`` 0 for the
    defaults. The one place Python builds the core's options.

    Parameters
    ----------
    t0, t_end, dt, rtol, method, max_step, max_steps, max_window_events, event_window, exact_rms
        As :func:`simulate`.

    Returns
    -------
    gearcore._core.SimulationOptions
        The options, with no absolute tolerances (the core's defaults) and no initial
        state (the model's initial conditions); the caller sets those per model.

    Raises
    ------
    ValueError
        An option of the wrong type or out of range, named with its value.
    """
    if method not in ("bdf", "adams"):
        raise ValueError(f"method must be 'bdf' or 'adams', got {method!r}")
    return _core.SimulationOptions(
        t0=_checks.real(t0, "t0"),
        t_end=_checks.real(t_end, "t_end"),
        dt=_checks.real(dt, "dt"),
        rtol=_checks.positive(rtol, "rtol"),
        method=_METHODS[method],
        max_step=0.0 if max_step is None else _checks.positive(max_step, "max_step"),
        max_steps=_count(max_steps, "max_steps", none_ok=True),
        max_window_events=_count(max_window_events, "max_window_events"),
        event_window=_checks.positive(event_window, "event_window"),
        exact_rms=_flag(exact_rms, "exact_rms"),
    )


def output_bytes_per_sample(model: Model) -> int:
    """Bytes one output sample of ``model`` takes in a Solution.

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    int
        ``8 (1 + 5 n_dofs + n_elements) + n_elements`` bytes: time, five float64
        channels per DOF, the force (float64) and mode (one byte) per element.
    """
    return int(_core.output_bytes_per_sample(model._core))


def _check_output_size(
    model: Model, t0: float, t_end: float, dt: float, oversample: int, budget: float
) -> None:
    """Refuse outputs beyond the memory budget before allocating anything."""
    budget = _checks.positive(budget, "max_output_bytes")
    if not (math.isfinite(t_end) and math.isfinite(t0) and math.isfinite(dt) and dt > 0):
        return  # the core reports these with their own messages
    samples = (t_end - t0) / dt * oversample + 1
    per_sample = output_bytes_per_sample(model)
    need = samples * per_sample
    if need > budget:
        raise ValueError(
            f"the output would need {need / 1e9:.3g} GB ({samples:.3g} samples of "
            f"{per_sample} bytes), above max_output_bytes={budget:.3g}: raise dt, shorten "
            "t_end, or raise max_output_bytes"
        )


def _state(values: npt.ArrayLike) -> list[float]:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"initial_state must be a 1-D array, got shape {arr.shape}")
    return arr.tolist()


def _absolute_tolerances(model: Model, atol, rtol: float) -> list[float]:
    if atol is None:
        return []
    free = model.free_dofs
    n = len(free)
    if isinstance(atol, Mapping):
        values = list(_core.default_absolute_tolerances(model._core, rtol))
        for dof, value in atol.items():
            if dof not in free:
                why = "is prescribed" if dof in model.dofs else "is not a DOF of the model"
                raise ValueError(f"atol: {dof!r} {why}")
            if isinstance(value, (tuple, list)):
                if len(value) != 2:
                    raise ValueError(f"atol[{dof!r}] must be a float or a pair, got {value!r}")
                pos, vel = value
            else:
                pos = vel = value
            s = free.index(dof)
            values[s] = _checks.positive(pos, f"atol[{dof!r}]")
            values[n + s] = _checks.positive(vel, f"atol[{dof!r}]")
        return values
    value = _checks.real(atol, "atol")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"atol must be a positive finite number, got {atol!r}")
    return [value] * (2 * n)
