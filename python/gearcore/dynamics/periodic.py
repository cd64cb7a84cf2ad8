"""Periodic orbits of forced models: shooting, Floquet multipliers, continuation.

A T-periodic forced model has a stroboscopic map ``Φ(q) = q(nT)`` from the deviation
state ``q`` at ``t = 0``. An orbit of period nT is a fixed point of it, found by Newton's
method (shooting); the monodromy matrix ``M = ∂Φ/∂q`` comes from central finite
differences of whole simulations. The simulation locates every contact event, so each
perturbed run switches at its own event times and the differences go *through* the
events: the saltation jumps are in M without being written down. The Floquet multipliers
are M's eigenvalues; the orbit is stable when all lie inside the unit circle.

:func:`continuation` follows an orbit through a parameter by pseudo-arclength
continuation (Keller's method: predictor along the branch tangent, Newton corrector on
the hyperplane normal to it), so it turns around folds and traces the unstable branch
between the jumps of a stepped sweep (:func:`gearcore.frequency_response`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import _checks
from gearcore.dynamics.nonlinear_response import (
    _count,
    _deviations,
    _Family,
    _initial_state,
    _measure,
    _output_contact,
)
from gearcore.errors import IntegrationError
from gearcore.model import Model
from gearcore.simulation.run import simulate

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["Branch", "PeriodicOrbit", "continuation", "lyapunov_exponent", "periodic_orbit"]


@dataclasses.dataclass
class PeriodicOrbit:
    """A periodic orbit found by :func:`periodic_orbit`.

    Attributes
    ----------
    state : numpy.ndarray
        Deviation state at t = 0 (positions then velocities of the free DOFs, SI).
        Shape (2 n_free,): rad or m, then rad/s or m/s, the nominal motion removed.
    period : float
        Forcing period T, s; the orbit repeats after ``periods × T``.
    periods : int
        n of the orbit's period nT (1: the forcing period, 2: period-doubled).
    monodromy : numpy.ndarray
        ``∂q(nT)/∂q(0)`` at the orbit. Shape (2 n_free, 2 n_free), in the state's SI
        units (entry (i, j): unit of state i over unit of state j).
    multipliers : numpy.ndarray
        Floquet multipliers (eigenvalues of the monodromy), by decreasing modulus.
        Shape (2 n_free,), dimensionless (a real dtype when all are real).
    converged : bool
        Whether the residual reached ``tol``; False: ``state`` is the last Newton
        iterate, not an orbit.
    iterations : int
        Newton iterations made (the converged one included).
    residual : float
        Final ``max |Φ(q) - q| / scale``.
        Dimensionless: each component relative to its range along the orbit.
    """

    state: np.ndarray
    period: float
    periods: int
    monodromy: np.ndarray
    multipliers: np.ndarray
    converged: bool
    iterations: int
    residual: float

    @property
    def stable(self) -> bool:
        """All Floquet multipliers inside the unit circle."""
        return bool(np.max(np.abs(self.multipliers)) < 1.0)

    def exponents(self) -> np.ndarray:
        """Floquet exponents ``log(μ)/(nT)``, 1/s (the principal branch).

        Returns
        -------
        numpy.ndarray, shape (2 n_free,)
            Complex exponents, 1/s, in the order of :attr:`multipliers`; the real part
            is the growth rate of its Floquet mode (negative: decaying).
        """
        return np.log(self.multipliers.astype(complex)) / (self.periods * self.period)


class _Map:
    """The n-period stroboscopic map of one model, with the scale of each state."""

    def __init__(self, model: Model, T: float, periods: int, opts: dict):
        self.model, self.T, self.n, self.opts = model, T, periods, opts
        self.runs = 0

    def __call__(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Φ(x), range of each state component along the orbit)."""
        self.runs += 1
        tau = self.n * self.T
        sol = simulate(
            self.model, tau, tau / (16 * self.n), initial_state=x, exact_rms=False, **self.opts
        )
        dev = _deviations(sol, self.model)
        return sol.final_state(), dev.max(axis=0) - dev.min(axis=0)


def _scale(x: np.ndarray, span: np.ndarray) -> np.ndarray:
    # Each state's own size along the orbit: positions in nm and speeds in rad/s differ
    # by orders of magnitude, so steps and residuals are measured per component.
    s = np.maximum(span, 1e-3 * np.abs(x))
    floor = 1e-12 * max(float(s.max()), 1e-300)
    return np.maximum(s, floor)


def _jacobian(f: _Map, x: np.ndarray, s: np.ndarray, h: float) -> np.ndarray:
    """Central differences of Φ at x, column j stepped by h·s_j."""
    n = len(x)
    M = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h * s[j]
        M[:, j] = (f(x + e)[0] - f(x - e)[0]) / (2 * e[j])
    return M


def _options(rtol: float, kwargs: dict) -> dict:
    allowed = {"atol", "method", "max_step", "max_steps"}
    bad = set(kwargs) - allowed
    if bad:
        raise ValueError(
            f"unknown arguments {sorted(bad)} (simulate options accepted: {sorted(allowed)})"
        )
    return dict(kwargs, rtol=_checks.positive(rtol, "rtol"))


def _guess(model: Model, guess: Any) -> np.ndarray:
    n = 2 * len(model.free_dofs)
    if guess is None:
        return _initial_state(model)
    x = np.asarray(guess, dtype=float)
    if x.shape != (n,) or not np.all(np.isfinite(x)):
        raise ValueError(
            f"guess must hold {n} finite numbers (positions then velocities of "
            f"{model.free_dofs}), got {guess!r}"
        )
    return x


def periodic_orbit(
    model: Model,
    *,
    period: float,
    guess: Sequence[float] | None = None,
    periods: int = 1,
    tol: float = 1e-8,
    max_iter: int = 25,
    fd_step: float = 1e-4,
    rtol: float = 1e-10,
    **simulate_kwargs: Any,
) -> PeriodicOrbit:
    """The periodic orbit of ``model`` near ``guess`` by shooting.

    Newton's method on ``Φ(q) - q = 0``, Φ the map over ``periods`` forcing cycles of
    ``period`` s, with the monodromy from central differences (steps ``fd_step`` times
    each state's range along the orbit).

    Parameters
    ----------
    model : Model
        T-periodic in time (loads and prescribed motions; see
        :mod:`gearcore.dynamics.nonlinear_response`).
    period : float
        Forcing period T, s.
    guess : array, optional
        Deviation state at t = 0 to start from (e.g. ``FrequencyResponse.states[i]``);
        default the model's initial conditions. Shape (2 n_free,): positions then
        velocities of the free DOFs minus the nominal motion (rad, m, rad/s, m/s).
    periods : int
        n of the period nT (2 for a period-doubled orbit).
    tol : float
        Convergence: ``max |Φ(q) - q|`` per component relative to its range
        (dimensionless).
    max_iter : int
        Largest number of Newton iterations, at least 1.
    fd_step : float
        Relative finite-difference step; its error is about ``fd_step²`` plus
        ``rtol / fd_step``, so keep ``rtol`` well below ``fd_step``.
    rtol : float
        Integration tolerance.
    **simulate_kwargs
        ``atol``, ``method``, ``max_step``, ``max_steps`` (per solver call) of
        :func:`gearcore.simulate`; no others.

    Returns
    -------
    PeriodicOrbit
        ``converged`` False when Newton did not converge within ``max_iter`` (the last
        iterate is returned, never silently as an orbit).

    Raises
    ------
    ValueError
        If ``model`` is not a Model, ``period``, ``tol``, ``fd_step`` or ``rtol`` is
        not a positive finite number, ``periods`` or ``max_iter`` is not an integer
        >= 1, ``simulate_kwargs`` holds another option, or ``guess`` is not 2 n_free
        finite numbers.
    gearcore.IntegrationError
        If a shooting run fails.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    T = _checks.positive(period, "period")
    periods = _count(periods, "periods", 1)
    max_iter = _count(max_iter, "max_iter", 1)
    tol = _checks.positive(tol, "tol")
    fd_step = _checks.positive(fd_step, "fd_step")
    opts = _options(rtol, simulate_kwargs)
    x = _guess(model, guess)
    _check_period(model, T)
    f = _Map(model, T, periods, opts)
    n = len(x)
    converged, residual, it = False, math.inf, 0
    M = np.eye(n)
    for it in range(1, max_iter + 1):  # noqa: B007 (the count is reported after the loop)
        fx, span = f(x)
        s = _scale(x, span)
        r = fx - x
        residual = float(np.max(np.abs(r) / s))
        M = _jacobian(f, x, s, fd_step)
        if residual <= tol:
            converged = True
            break
        # In scaled coordinates (the orbit's range per state), singular values of
        # M - I below 1e-9 are finite-difference noise, not directions to step along.
        dx = s * _newton_step((M - np.eye(n)) * s[None, :] / s[:, None], -r / s, rcond=1e-9)
        # Damped: no step larger than ten times the orbit's range (a far guess would
        # leave the basin in one jump).
        big = float(np.max(np.abs(dx) / s)) / 10.0
        x = x + (dx if big <= 1.0 else dx / big)
    mu = np.linalg.eigvals(M)
    mu = mu[np.argsort(-np.abs(mu))]
    return PeriodicOrbit(x, T, periods, M, mu, converged, it, residual)


def _check_period(model: Model, period: float) -> None:
    """Refuse a period that is not a whole number of cycles of every forcing frequency
    (a period of 1.2345 s on a model forced at 0.8 s once converged to a "stable orbit" of
    a map that is not the model's period map)."""
    for w in model._core.forcing_frequencies():
        cycles = period * w / (2 * math.pi)
        if abs(cycles - round(cycles)) > 1e-6 * max(1.0, cycles) or round(cycles) < 1:
            raise ValueError(
                f"period={period!r} s is not a whole number of cycles of the forcing at "
                f"{w / (2 * math.pi):.6g} Hz ({cycles:.6g} cycles; its period is "
                f"{2 * math.pi / w:.6g} s)"
            )


def _newton_step(A: np.ndarray, b: np.ndarray, rcond: float | None = None) -> np.ndarray:
    """Solve A dx = b. With ``rcond``, by least squares with singular values below
    ``rcond`` times the largest dropped (a Floquet multiplier at 1: a rigid-body drift,
    a fold), the minimum-norm step; a singular A always gets the least-squares step.
    The iteration's residual test decides (a non-converged orbit is reported as such,
    never as an orbit)."""
    if rcond is not None:
        return np.linalg.lstsq(A, b, rcond=rcond)[0]
    try:
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(A, b, rcond=None)[0]


# -- continuation -------------------------------------------------------------------------
class Branch:
    """A branch of periodic orbits from :func:`continuation`.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per orbit along the branch: the parameter, ``stable``,
        ``max_multiplier`` (largest |μ|), the output's ``mean``, ``half_pp``, ``h1``,
        ``rms`` (as :func:`gearcore.frequency_response`), ``regime``, ``impacts``,
        ``iterations``.
    states, multipliers : list of numpy.ndarray
        Per row, the orbit's state at t = 0 and its Floquet multipliers.
        Each of shape (2 n_free,): the deviation state in SI units (rad, m, rad/s,
        m/s), and the dimensionless multipliers by decreasing modulus.
    status : str
        Why the continuation stopped: ``"reached"`` (the parameter left the range),
        ``"max_points"``, ``"step_too_small"`` (the corrector failed at the smallest step).
    parameter, output, unit : str
        The continued parameter's name, the measured output (a DOF or an element) and
        the output's unit (``"rad"`` or ``"m"``).
    """

    def __init__(self, table, states, multipliers, status, parameter, output, unit):
        self.table = table
        self.states = states
        self.multipliers = multipliers
        self.status = status
        self.parameter = parameter
        self.output = output
        self.unit = unit

    @property
    def bifurcations(self) -> pandas.DataFrame:
        """Changes of stability between consecutive orbits: ``from_value``, ``to_value``
        and ``kind`` — ``fold`` (a real multiplier through +1: the branch turns),
        ``period_doubling`` (through −1) or ``torus`` (a complex pair). A further
        column ``multiplier`` holds the unstable side's largest Floquet multiplier
        (dimensionless). One row per change; values in the parameter's unit."""
        import pandas as pd

        rows = []
        st = self.table["stable"].to_numpy()
        v = self.table[self.parameter].to_numpy()
        for i in range(len(st) - 1):
            if st[i] == st[i + 1]:
                continue
            unstable = self.multipliers[i + 1] if st[i] else self.multipliers[i]
            mu = unstable[np.argmax(np.abs(unstable))]
            if abs(mu.imag) > 1e-6 * abs(mu):
                kind = "torus"
            else:
                kind = "fold" if mu.real > 0 else "period_doubling"
            rows.append({"from_value": v[i], "to_value": v[i + 1], "kind": kind, "multiplier": mu})
        return pd.DataFrame(rows, columns=["from_value", "to_value", "kind", "multiplier"])

    def plot(self, quantity: str = "h1", *, xlabel=None, ax=None):
        """The branch, stable solid and unstable dashed. Returns the Figure.

        Parameters
        ----------
        quantity : {"h1", "half_pp", "rms", "mean"}, default "h1"
            The :attr:`table` column plotted, in the output's unit (:attr:`unit`).
        xlabel : str, optional
            Horizontal axis label with its unit; default the parameter's name, with
            ``[rad/s]`` when that ends in ``omega``.
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None makes a new figure.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on (``ax.figure`` when ``ax`` is given).

        Raises
        ------
        ValueError
            If ``quantity`` is not one of the four.
        """
        from gearcore.plotting import response as plotting_response

        return plotting_response.plot_branch(self, quantity, xlabel=xlabel, ax=ax)

    def __repr__(self) -> str:
        n_unstable = int((~self.table["stable"]).sum()) if len(self.table) else 0
        return (
            f"<gearcore.dynamics.periodic.Branch: {len(self.table)} orbits of {self.parameter!r}, "
            f"{n_unstable} unstable; {self.status}>"
        )


def continuation(
    model: Model,
    *,
    parameter: str,
    start: float,
    stop: float,
    guess: Sequence[float] | None = None,
    period: Any = None,
    periods: int = 1,
    step: float | None = None,
    max_step: float | None = None,
    bounds: Sequence[float] | None = None,
    max_points: int = 400,
    tol: float = 1e-8,
    fd_step: float = 1e-4,
    rtol: float = 1e-10,
    output: str | None = None,
    contact: str | None = None,
    samples_per_cycle: int = 64,
    **simulate_kwargs: Any,
) -> Branch:
    """Follow a periodic orbit from ``parameter = start`` towards ``stop`` by
    pseudo-arclength continuation, through folds.

    Parameters
    ----------
    model : Model
        T-periodic in time with the forcing period at every parameter value
        (:mod:`gearcore.dynamics.nonlinear_response`).
    parameter : str
        Parameter name as in :func:`gearcore.sweep` (``"force.harmonics[0].omega"``).
    start, stop : float
        The branch starts at ``start`` (the orbit near ``guess``) heading towards
        ``stop``, and ends when the parameter leaves ``bounds``.
    bounds : (float, float), optional
        The parameter interval of the branch; default the one between start and stop.
        A branch that turns at folds may come back past ``start``: give bounds beyond
        it to follow it there.
    guess : array, optional
        State near the starting orbit (e.g. from :func:`gearcore.frequency_response`).
        Shape (2 n_free,), the deviation state in SI units, as in
        :func:`periodic_orbit`.
    period : float or callable
        Forcing period, as in :func:`gearcore.frequency_response`.
        In s, or a function of the parameter value returning s; default inferred.
    periods : int
        n of the orbit's period nT.
    step, max_step : float
        Initial and largest arclength step in the scaled space (parameter relative to
        ``|stop - start|``, states relative to their range on the first orbit); default
        1/50 and 1/10 of the interval.
    max_points : int
        Largest number of orbits on the branch, the starting one included (at least 2).
    tol, fd_step, rtol
        As in :func:`periodic_orbit`.
    output, contact, samples_per_cycle
        What each orbit's amplitudes and regime are measured on, as in
        :func:`gearcore.frequency_response`.
    **simulate_kwargs
        ``atol``, ``method``, ``max_step``, ``max_steps`` (per solver call) of
        :func:`gearcore.simulate`; no others.

    Returns
    -------
    Branch
        The orbits in order along the branch, with the reason it stopped
        (:attr:`Branch.status`).

    Raises
    ------
    ValueError
        If an argument is invalid (an unknown ``parameter``; ``start`` and ``stop`` not
        finite or equal; ``bounds`` not a pair holding ``start``; ``periods``,
        ``max_points`` or ``samples_per_cycle`` not an integer at or above its least
        (1, 2, 8); ``tol``, ``fd_step``, ``rtol``, ``step`` or ``max_step`` not
        positive; other ``simulate_kwargs``; a ``period`` that cannot be inferred; an
        ``output`` or ``contact`` the model does not have), or if no orbit converges at
        ``start`` from ``guess``.
    gearcore.IntegrationError
        If a run at the starting orbit, or a final measurement run of an orbit, fails
        (a failure inside the corrector halves the step instead).
    """
    family = _Family(model, parameter, period)
    p0 = _checks.real(start, "start")
    p1 = _checks.real(stop, "stop")
    if not (math.isfinite(p0) and math.isfinite(p1) and p0 != p1):
        raise ValueError(f"start and stop must be finite and different, got {start!r}, {stop!r}")
    periods = _count(periods, "periods", 1)
    max_points = _count(max_points, "max_points", 2)
    samples_per_cycle = _count(samples_per_cycle, "samples_per_cycle", 8)
    tol = _checks.positive(tol, "tol")
    fd_step = _checks.positive(fd_step, "fd_step")
    ds = 0.02 if step is None else _checks.positive(step, "step")
    ds_max = max(ds, 0.1 if max_step is None else _checks.positive(max_step, "max_step"))
    ds_min = ds * 1e-3
    opts = _options(rtol, simulate_kwargs)
    output, contact, unit = _output_contact(model, output, contact)
    width = abs(p1 - p0)
    lo, hi = min(p0, p1), max(p0, p1)
    if bounds is not None:
        b0, b1 = (_checks.real(v, "bounds") for v in _checks.pair(bounds, "bounds", "(low, high)"))
        if not (b0 <= p0 <= b1):
            raise ValueError(f"bounds {bounds!r} must be increasing and hold start = {p0!r}")
        lo, hi = b0, b1

    maps: dict[float, _Map] = {}

    def flow(p: float) -> _Map:
        if p not in maps:
            if len(maps) > 64:
                maps.clear()
            maps[p] = _Map(family.build(p), family.period(p), periods, opts)
        return maps[p]

    orbit = periodic_orbit(
        family.build(p0),
        period=family.period(p0),
        guess=guess,
        periods=periods,
        tol=tol,
        fd_step=fd_step,
        **opts,
    )
    if not orbit.converged:
        raise ValueError(
            f"continuation: no periodic orbit found at {parameter} = {p0!r} from "
            f"the guess (residual {orbit.residual:.3g}); start from a settled "
            "state, e.g. a frequency_response step's state"
        )
    _, span = flow(p0)(orbit.state)
    s = _scale(orbit.state, span)  # fixed state scale of the whole branch
    n = len(s)

    def residual_jacobian(u: np.ndarray, lam: float):
        """G(u, λ) = (Φ(s u; p) - s u)/s and its Jacobian [G_u | G_λ], p = p0 + λ·width."""
        p = p0 + lam * width
        f = flow(p)
        x = s * u
        fx, _ = f(x)
        G = (fx - x) / s
        M = _jacobian(f, x, s, fd_step)
        Gu = M / s[:, None] * s[None, :] - np.eye(n)
        dl = fd_step
        gp = (flow(p + dl * width)(x)[0] - flow(p - dl * width)(x)[0]) / (2 * dl) / s
        return G, np.column_stack([Gu, gp]), M

    def tangent(J: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
        t = np.linalg.svd(J)[2][-1]
        if previous is None:
            return t if t[-1] * (p1 - p0) > 0 else -t
        return t if t @ previous > 0 else -t

    z = np.append(orbit.state / s, 0.0)
    G, J, M = residual_jacobian(z[:-1], z[-1])
    t = tangent(J, None)
    points = [(z, M, orbit.iterations)]
    status = "max_points"
    while len(points) < max_points:
        pred = z + ds * t
        zk, ok, it = pred.copy(), False, 0
        for it in range(1, 9):  # noqa: B007 (the count is reported after the loop)
            try:
                G, J, M = residual_jacobian(zk[:-1], zk[-1])
            except (IntegrationError, ValueError):
                break
            if np.max(np.abs(G)) <= tol:
                ok = True
                break
            A = np.vstack([J, t])
            b = -np.append(G, t @ (zk - pred))
            zk = zk + _newton_step(A, b)
        if not ok:
            ds *= 0.5
            if ds < ds_min:
                status = "step_too_small"
                break
            continue
        t = tangent(J, t)
        z = zk
        points.append((z, M, it))
        p = p0 + z[-1] * width
        if not lo <= p <= hi:
            status = "reached"
            break
        if it <= 3:
            ds = min(ds * 1.5, ds_max)
    rows, states, mults = [], [], []
    import pandas as pd

    for z, M, it in points:
        p = p0 + z[-1] * width
        x = s * z[:-1]
        mu = np.linalg.eigvals(M)
        mu = mu[np.argsort(-np.abs(mu))]
        m_ = family.build(p)
        T = family.period(p)
        sol = simulate(
            m_, periods * T, T / samples_per_cycle, initial_state=x, exact_rms=False, **opts
        )
        measured, _ = _measure(sol, m_, T, periods, output, contact)
        rows.append(
            {
                parameter: p,
                "stable": bool(np.max(np.abs(mu)) < 1.0),
                "max_multiplier": float(np.max(np.abs(mu))),
                **measured,
                "iterations": it,
            }
        )
        states.append(x)
        mults.append(mu)
    table = pd.DataFrame(
        rows,
        columns=[
            parameter,
            "stable",
            "max_multiplier",
            "mean",
            "half_pp",
            "h1",
            "rms",
            "regime",
            "impacts",
            "iterations",
        ],
    )
    return Branch(table, states, mults, status, parameter, output, unit)


def lyapunov_exponent(
    model: Model,
    *,
    period: float,
    state: Sequence[float] | None = None,
    cycles: int = 200,
    transient: int = 0,
    separation: float = 1e-7,
    rtol: float = 1e-10,
    **simulate_kwargs: Any,
) -> float:
    """Largest Lyapunov exponent (1/s) of the response from ``state``, by Benettin's
    method: a neighbour ``separation`` (relative to each state's range) away is
    integrated alongside over every forcing cycle of ``period`` s and pulled back to
    that distance after each, and the logarithms of the growth are averaged.

    Negative for a stable periodic response (``log|μ_max|/T`` of its Floquet
    multipliers), about zero for a quasi-periodic one, positive for chaos. ``transient``
    cycles are run first and not counted.

    Parameters
    ----------
    model : Model
        T-periodic in time (:mod:`gearcore.dynamics.nonlinear_response`).
    period : float
        Forcing period T, s.
    state : array, optional
        Deviation state at t = 0 to start from, shape (2 n_free,) in SI units (as
        ``guess`` of :func:`periodic_orbit`); default the model's initial conditions.
    cycles : int, default 200
        Forcing cycles averaged over, at least 1.
    transient : int, default 0
        Forcing cycles run first and discarded, at least 0.
    separation : float, default 1e-7
        The neighbour's distance, relative to each state component's range over the
        first counted cycle (dimensionless); keep it well above ``rtol``.
    rtol : float, default 1e-10
        Integration tolerance (dimensionless).
    **simulate_kwargs
        ``atol``, ``method``, ``max_step``, ``max_steps`` (per solver call) of
        :func:`gearcore.simulate`; no others.

    Returns
    -------
    float
        The largest Lyapunov exponent, 1/s.

    Raises
    ------
    ValueError
        If ``model`` is not a Model, ``period``, ``separation`` or ``rtol`` is not a
        positive finite number, ``cycles`` < 1 or ``transient`` < 0 (or not integers),
        ``simulate_kwargs`` holds another option, ``state`` is not 2 n_free finite
        numbers, or the neighbour collapses onto the orbit (raise ``separation``).
    gearcore.IntegrationError
        If a run fails.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    T = _checks.positive(period, "period")
    cycles = _count(cycles, "cycles", 1)
    transient = _count(transient, "transient", 0)
    eps = _checks.positive(separation, "separation")
    opts = _options(rtol, simulate_kwargs)
    x = _guess(model, state)
    f = _Map(model, T, 1, opts)
    for _ in range(transient):
        x = f(x)[0]
    fx, span = f(x)
    s = _scale(x, span)
    rng = np.random.default_rng(0)  # a fixed direction: the estimate is reproducible
    v = rng.standard_normal(len(x))
    v /= np.linalg.norm(v)
    total = 0.0
    for _ in range(cycles):
        y = f(x + eps * s * v)[0]
        fx = f(x)[0]
        w = (y - fx) / (eps * s)  # in the scaled space, where the distance was eps
        growth = float(np.linalg.norm(w))
        if not (growth > 0 and math.isfinite(growth)):
            raise ValueError(
                "lyapunov_exponent: the neighbour collapsed onto the orbit; raise separation"
            )
        total += math.log(growth)
        v = w / growth
        x = fx
    return total / (cycles * T)
