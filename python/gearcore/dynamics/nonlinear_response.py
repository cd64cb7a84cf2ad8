"""Nonlinear frequency response: stepped sweeps up and down a parameter, each step
continuing from the previous step's final state (the Kahraman & Singh picture: amplitude
against excitation frequency, jumps, impact regimes, subharmonics, chaos).

Each step restarts the clock at ``t = 0`` with the previous step's state at the end of a
whole number of forcing cycles, so the forcing phase is continuous across steps (a jump
in the forcing phase would be a kick that can throw the response onto another branch).
That needs a model that is periodic in time with the forcing period ``T``: every load and
prescribed harmonic repeats over ``T`` (mesh or angle-synchronous excitation on spinning
DOFs included).

Settling is detected, not guessed: the stroboscopic samples ``q(kT)`` (the deviation
state every forcing cycle) are compared with those ``p`` cycles earlier; the smallest
``p`` (up to :attr:`Settle.max_period`) whose samples repeat within the tolerance, with
the remaining transient extrapolated from its contraction rate (so that the slow
approach near a fold is not mistaken for an orbit), is the period ``pT``. A step that
does not repeat within :attr:`Settle.max_cycles` is reported ``not_settled`` (a slow
transient, or a quasi-periodic or chaotic response: "aperiodic").
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from gearcore import _checks, _core
from gearcore.errors import IntegrationError
from gearcore.model import Model, specs
from gearcore.model.paths import Parameters
from gearcore.results.solution import Solution
from gearcore.simulation.run import simulate
from gearcore.simulation.sweeps import STATS

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["FrequencyResponse", "Settle", "frequency_response", "frequency_responses"]

_CONTACT_KINDS = ("clearance", "gear_mesh")


@dataclasses.dataclass(frozen=True)
class Settle:
    """How a step is judged settled.

    Attributes
    ----------
    tol : float
        Relative periodicity tolerance of the stroboscopic samples: each state component's
        difference from its value ``p`` cycles earlier, divided by its range over the
        last block (at least ``1e-3 × |value|``) and by ``1 - ρ`` (ρ the transient's
        contraction per p cycles, from the previous differences), must stay below
        ``tol``. Keep it above about 100 × the integration ``rtol``.
    min_cycles : int
        Forcing cycles integrated before periodicity is looked for.
    max_cycles : int
        Cycles after which an unrepeating step is reported ``not_settled``.
    block : int
        Cycles per solver call while settling (the check runs after each block).
    max_period : int
        Largest subharmonic order ``p`` looked for (period ``pT``; a p needs five
        periods, 5p cycles, of samples before it is looked for).
    """

    tol: float = 1e-6
    min_cycles: int = 8
    max_cycles: int = 400
    block: int = 8
    max_period: int = 8

    def __post_init__(self):
        _checks.positive(self.tol, "settle.tol")
        for name in ("min_cycles", "max_cycles", "block", "max_period"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"settle.{name} must be a positive integer, got {v!r}")
        if self.max_cycles < self.min_cycles:
            raise ValueError(
                f"settle.max_cycles ({self.max_cycles}) must be at least "
                f"settle.min_cycles ({self.min_cycles})"
            )


# -- helpers shared with gearcore.dynamics.periodic ------------------------------------------------
class _Family:
    """A model family over one named parameter: the model and forcing period per value."""

    def __init__(self, model: Model, parameter: str, period: Any):
        if not isinstance(model, Model):
            raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
        self.model = model
        self.parameter = parameter
        self._params = Parameters(model.specs)
        self._target = self._params.resolve(parameter)
        is_omega = (
            self._target.field == "harmonics"
            and len(self._target.steps) == 2
            and self._target.steps[1] == 0
            and isinstance(model.spec(self._target.record), (specs.Load, specs.Dof))
        )
        if period is None:
            if is_omega:
                self._period: Callable[[float], float] = lambda v: 2.0 * math.pi / float(v)
            else:
                omegas = _forcing_omegas(model)
                if len(omegas) != 1:
                    raise ValueError(
                        f"period: cannot infer the forcing period (parameter {parameter!r} is "
                        f"not a harmonic's omega, and the model has forcing frequencies "
                        f"{sorted(omegas)} rad/s); give period= in s (a float or a function "
                        "of the parameter value)"
                    )
                fixed = 2.0 * math.pi / omegas.pop()
                self._period = lambda v: fixed
        elif callable(period):
            self._period = period
        else:
            fixed = _checks.positive(period, "period")
            self._period = lambda v: fixed

    def build(self, value: float) -> Model:
        return Model.from_specs(self._params.apply([self._target], [float(value)]))

    def period(self, value: float) -> float:
        try:
            T = self._period(value)
        except ZeroDivisionError:
            raise ValueError(f"{self.parameter} = {value!r} gives no forcing period") from None
        try:
            T = float(T)
        except (TypeError, ValueError):
            raise ValueError(f"period({value!r}) must return a number of s, got {T!r}") from None
        if not (math.isfinite(T) and T > 0):
            raise ValueError(
                f"the forcing period at {self.parameter} = {value!r} must be "
                f"positive and finite, got {T!r} s"
            )
        return T


def _forcing_omegas(model: Model) -> set[float]:
    out: set[float] = set()
    for record in model.specs:
        if isinstance(record, (specs.Load, specs.Dof)):
            out.update(float(w) for w, a, _ in record.harmonics if a != 0 and w != 0)
    return out


def _deviations(sol: Solution, model: Model) -> np.ndarray:
    """Deviation states (positions then velocities of the free DOFs) at every sample,
    shape (samples, 2 n_free): the absolute signals minus the nominal motion (the core's
    own, as the solver adds it to its output)."""
    free = model.free_dofs
    return _core.deviation_states(
        model._core,
        sol.t,
        np.array([sol.position(d) for d in free]),
        np.array([sol.velocity(d) for d in free]),
    )


def _period_of(strobes: np.ndarray, scale: np.ndarray, tol: float, max_period: int) -> int:
    """The smallest p <= max_period for which the stroboscopic samples have settled on a
    pT orbit within tol × scale; 0 if none (yet).

    The last p samples are compared with those p cycles earlier (difference d_0) and the
    three p-blocks before likewise (d_1..d_3). A transient contracting by ρ per p
    cycles, ρ = (d_0/d_3)^(1/3) (over three blocks: a decaying oscillation's differences
    swing from block to block), is still about d_0/(1 - ρ) from the orbit, and that must
    be below tol. Near a fold ρ → 1 (critical slowing down), where the difference alone
    would pass long before the response has settled or jumped. A difference far below
    tol passes outright, and so does one below tol that no longer contracts (ρ >= 1:
    the integration's noise floor) unless the samples drift one way (past a fold, by
    the ghost of the vanished orbit). A p whose
    difference is below tol but whose transient is not is "not yet", not a reason to
    try a longer period.
    """
    k = len(strobes)
    for p in range(1, max_period + 1):
        if k < 5 * p:
            break
        d = [
            float(
                np.max(
                    np.abs(
                        strobes[k - (j + 1) * p : k - j * p]
                        - strobes[k - (j + 2) * p : k - (j + 1) * p]
                    )
                    / scale
                )
            )
            for j in range(4)
        ]
        if d[0] <= 0.1 * tol:
            return p
        if d[0] > tol:
            continue
        rho = (d[0] / d[3]) ** (1.0 / 3.0) if d[3] > 0 else 0.0
        if rho < 1.0:
            return p if d[0] / (1.0 - rho) <= tol else 0
        # No measurable contraction within tol: the integration's noise floor (samples
        # scattered about the orbit: three blocks apart they differ as much as one
        # apart), unless they drift one way (the slow passage by a vanished orbit,
        # three blocks apart three times as far).
        d3 = float(np.max(np.abs(strobes[k - p :] - strobes[k - 4 * p : k - 3 * p]) / scale))
        return p if d3 < 2.0 * d[0] else 0
    return 0


def _signal(sol: Solution, model: Model, output: str) -> np.ndarray:
    """The measured output: a DOF's position or an element's deflection
    ``arms[0] q_a - arms[1] q_b``."""
    if output in model.dofs:
        return np.asarray(sol.position(output))
    a, b = model.element_dofs(output)
    arm_a, arm_b = model.parameters(output)["arms"]
    y = arm_a * np.asarray(sol.position(a))
    return y - arm_b * np.asarray(sol.position(b)) if b is not None else y


# -- the sweep ----------------------------------------------------------------------------
class FrequencyResponse:
    """The result of :func:`frequency_response`.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per step, in sweep order: ``direction`` (up/down), ``step``, the
        parameter value, ``forcing_period`` (T, s), ``status`` (``settled``,
        ``not_settled``, ``failed`` — an :class:`gearcore.IntegrationError` —,
        ``invalid`` — a value the model rejects),
        ``period`` (p of the period pT, 0 aperiodic) and ``period_label`` ("1T", "2T",
        ..., "aperiodic"), ``cycles`` (settling cycles), the output's ``mean``,
        ``half_pp`` (half peak-to-peak), ``h1`` (first-harmonic amplitude at the forcing
        frequency), ``rms`` (RMS about the mean), all in the output's unit, ``regime``
        (``no_impact``, ``single_sided``, ``double_sided``), ``impacts`` (contact onsets
        per measured cycle), ``message`` and the summed solver statistics.
    strobes : list of numpy.ndarray
        Per row, the output's stroboscopic samples over the measured cycles (bifurcation
        diagrams): shape (m + 1,) for m measured cycles, in the output's unit (the last
        sample closes the last cycle); shape (0,) for a ``failed`` or ``invalid`` row.
    states : list of numpy.ndarray
        Per row, the deviation state at the start of the measured cycles (a point of the
        attractor, for :func:`gearcore.dynamics.periodic.periodic_orbit`): shape (2 n_free,),
        positions then velocities of the free DOFs (SI: rad, m, rad/s, m/s) minus the
        nominal motion; None for a ``failed`` or ``invalid`` row.
    solutions : list of Solution or None
        Per row, the measured cycles' solution when ``keep=True`` (None for a
        ``failed`` or ``invalid`` row); the attribute is None without ``keep``.
    parameter, output, unit : str
        The swept parameter's name, the measured output (a DOF or an element) and the
        output's unit (``"rad"`` or ``"m"``).
    """

    def __init__(self, table, strobes, states, solutions, parameter, output, unit, jump_fraction):
        self.table = table
        self.strobes = strobes
        self.states = states
        self.solutions = solutions
        self.parameter = parameter
        self.output = output
        self.unit = unit
        self._jump_fraction = jump_fraction

    @property
    def jumps(self) -> pandas.DataFrame:
        """Jumps: consecutive settled steps of one sweep whose first-harmonic amplitude
        changes by more than ``jump_fraction`` of the sweep's amplitude range and more
        than three times the change of each neighbouring pair of steps (a discontinuity,
        not a steep flank). Columns ``direction``, ``kind`` (``jump_up`` / ``jump_down``
        in amplitude), ``from_value``, ``to_value``, ``from_h1``, ``to_h1``. The values
        are in the parameter's unit, the amplitudes in the output's (:attr:`unit`)."""
        import pandas as pd

        rows = []
        for direction, sub in self.table.groupby("direction", sort=False):
            sub = sub[sub["status"] == "settled"]
            v, a = sub[self.parameter].to_numpy(), sub["h1"].to_numpy()
            if len(a) < 2:
                continue
            span = float(a.max() - a.min())
            d = np.diff(a)
            for i, di in enumerate(d):
                near = [abs(d[j]) for j in (i - 1, i + 1) if 0 <= j < len(d)]
                if abs(di) > self._jump_fraction * span and all(abs(di) > 3 * n for n in near):
                    rows.append(
                        {
                            "direction": direction,
                            "kind": "jump_up" if di > 0 else "jump_down",
                            "from_value": v[i],
                            "to_value": v[i + 1],
                            "from_h1": a[i],
                            "to_h1": a[i + 1],
                        }
                    )
        return pd.DataFrame(
            rows, columns=["direction", "kind", "from_value", "to_value", "from_h1", "to_h1"]
        )

    def hysteresis(self, rtol: float = 1e-2) -> pandas.DataFrame:
        """Parameter values swept both ways where the up and down sweeps settled on
        different responses (first-harmonic amplitudes differing by more than ``rtol``
        of the larger): coexisting attractors. Columns: the parameter, ``h1_up``,
        ``h1_down``.

        Parameters
        ----------
        rtol : float, default 1e-2
            Relative difference of the two first-harmonic amplitudes above which the
            responses differ (a fraction of the larger, dimensionless).

        Returns
        -------
        pandas.DataFrame
            One row per differing value, sorted by the parameter: the parameter's
            column, ``h1_up`` and ``h1_down`` (in :attr:`unit`). Values settled in
            only one direction are left out.
        """
        import pandas as pd

        t = self.table[self.table["status"] == "settled"]
        up = t[t["direction"] == "up"].set_index(self.parameter)["h1"]
        down = t[t["direction"] == "down"].set_index(self.parameter)["h1"]
        both = pd.concat({"h1_up": up, "h1_down": down}, axis=1, join="inner")
        differ = (both["h1_up"] - both["h1_down"]).abs() > rtol * both.abs().max(axis=1)
        return both[differ].reset_index().sort_values(self.parameter)

    def plot_response(self, quantity: str = "h1", *, branch=None, xlabel=None, ax=None):
        """Response against the parameter: up and down sweeps, markers by impact regime,
        and optionally a :class:`gearcore.dynamics.periodic.Branch` (stable solid, unstable
        dashed). Returns the Figure.

        Parameters
        ----------
        quantity : {"h1", "half_pp", "rms", "mean"}, default "h1"
            The :attr:`table` column plotted, in the output's unit (:attr:`unit`).
        branch : gearcore.dynamics.periodic.Branch, optional
            A branch from :func:`gearcore.dynamics.periodic.continuation` drawn over the sweeps.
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

        return plotting_response.plot_frequency_response(
            self, quantity, branch=branch, xlabel=xlabel, ax=ax
        )

    def plot_bifurcation(self, *, direction: str | None = None, xlabel=None, ax=None):
        """Stroboscopic samples of the output against the parameter. Returns the Figure.

        Parameters
        ----------
        direction : {None, "up", "down"}, default None
            The sweep drawn; None draws both.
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
            If ``direction`` is not None, ``"up"`` or ``"down"``.
        """
        from gearcore.plotting import response as plotting_response

        return plotting_response.plot_bifurcation(self, direction=direction, xlabel=xlabel, ax=ax)

    def _kept(self, row: int):
        if self.solutions is None:
            raise ValueError(
                "this response kept no solutions: run frequency_response(..., keep=True)"
            )
        if (
            isinstance(row, bool)
            or not isinstance(row, (int, np.integer))
            or not 0 <= row < len(self.table)
            or self.solutions[row] is None
        ):
            raise ValueError(
                f"row must index a measured step (0..{len(self.table) - 1}), got {row!r}"
            )
        return self.solutions[row]

    def plot_phase(self, row: int, dof: str, *, ax=None):
        """Phase portrait of ``dof`` over step ``row``'s measured cycles (``keep=True``),
        its stroboscopic points marked. Returns the Figure.

        Parameters
        ----------
        row : int
            Index of a measured step in :attr:`table` (0-based, as its rows), one kept
            by ``keep=True`` (not a ``failed`` or ``invalid`` step).
        dof : str
            The DOF drawn: position in rad or m, velocity in rad/s or m/s.
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None makes a new figure.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on (``ax.figure`` when ``ax`` is given).

        Raises
        ------
        ValueError
            If the response kept no solutions (run with ``keep=True``), ``row`` is not
            the index of a measured step, or ``dof`` is not a DOF of the model.
        """
        from gearcore.plotting import response as plotting_response

        sol = self._kept(row)
        return plotting_response.plot_phase_portrait(sol, dof, period=self._period(row), ax=ax)

    def plot_poincare(self, row: int, dof: str, *, ax=None):
        """Poincaré map of ``dof`` over step ``row``'s measured cycles (``keep=True``; give
        a large ``measure`` for an aperiodic step). Returns the Figure.

        Parameters
        ----------
        row : int
            Index of a measured step in :attr:`table` (0-based, as its rows), one kept
            by ``keep=True`` (not a ``failed`` or ``invalid`` step).
        dof : str
            The DOF drawn: position in rad or m, velocity in rad/s or m/s.
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None makes a new figure.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on (``ax.figure`` when ``ax`` is given).

        Raises
        ------
        ValueError
            If the response kept no solutions (run with ``keep=True``), ``row`` is not
            the index of a measured step, or ``dof`` is not a DOF of the model.
        """
        from gearcore.plotting import response as plotting_response

        sol = self._kept(row)
        return plotting_response.plot_poincare(sol, dof, self._period(row), ax=ax)

    def _period(self, row: int) -> float:
        return float(self.table["forcing_period"].iloc[row])

    def __repr__(self) -> str:
        counts = self.table["status"].value_counts().to_dict()
        return (
            f"<gearcore.FrequencyResponse: {len(self.table)} steps of "
            f"{self.parameter!r}, {counts}; {len(self.jumps)} jumps>"
        )


def frequency_response(
    model: Model,
    *,
    parameter: str,
    values: Sequence[float],
    direction: str = "up",
    settle: Settle | Mapping[str, Any] | None = None,
    measure: int = 8,
    output: str | None = None,
    contact: str | None = None,
    period: float | Callable[[float], float] | None = None,
    samples_per_cycle: int = 64,
    initial_state: Sequence[float] | None = None,
    keep: bool = False,
    jump_fraction: float = 0.2,
    rtol: float = 1e-8,
    **simulate_kwargs: Any,
) -> FrequencyResponse:
    """Stepped sweep of ``parameter`` over ``values``, each step continuing from the
    previous one's final state, settled by periodicity and measured over whole cycles.

    Parameters
    ----------
    model : Model
        The model; each step rebuilds it with ``parameter`` set to the step's value.
        T-periodic in time with the forcing period (module docstring).
    parameter : str
        A parameter name as in :func:`gearcore.sweep` (``"force.harmonics[0].omega"``).
    values : sequence of float
        The parameter values of the "up" sweep, in the order given (rad/s for a
        frequency); "down" runs them in reverse.
    direction : {"up", "down", "both"}
        "both": up, then down starting from the up sweep's last state.
    settle : Settle or dict
        Settling criterion (:class:`Settle`; a dict of its fields).
    measure : int
        Cycles measured after settling, rounded up to a multiple of the period p.
    output : str
        The measured signal: a DOF's position (rad, m) or an element's deflection
        ``arms[0] q_a - arms[1] q_b``. Default: the contact element if there is one,
        else the only free DOF.
    contact : str
        The clearance (or gear mesh) whose contact events give the impact regime.
        Default: the model's only clearance or gear mesh (none: regime ``no_impact``).
    period : float or callable
        Forcing period T in s, or a function of the parameter value. Default: ``2π/Ω``
        when ``parameter`` is a harmonic's omega, else from the model's only forcing
        frequency.
    samples_per_cycle : int
        Output samples per cycle in the measurement (peak-to-peak and RMS come from them;
        the first harmonic is exact for the sampled signal).
    initial_state : array, shape (2 n_free,)
        Deviation state of the first step: positions then velocities of the free DOFs
        minus the nominal motion (rad, m, rad/s, m/s) (default: the model's initial
        conditions).
    keep : bool
        Keep each step's measured :class:`Solution` (``result.solutions``).
    jump_fraction : float
        See :attr:`FrequencyResponse.jumps` (a fraction of the amplitude range,
        dimensionless).
    rtol : float
        Relative tolerance of the integration (dimensionless).
    **simulate_kwargs
        ``atol``, ``method``, ``max_step``, ``max_steps`` (per solver call) of
        :func:`gearcore.simulate`.

    Returns
    -------
    FrequencyResponse
        One :attr:`FrequencyResponse.table` row per step, in sweep order.

    Raises
    ------
    ValueError
        Bad arguments. A value the model rejects, or a failed integration, is a row with
        status ``invalid`` / ``failed`` instead; the sweep goes on from the last good
        state. Bad arguments are: ``model`` not a Model; an unknown ``parameter``;
        ``values`` empty, not 1-D or not finite; an unknown ``direction``; a ``settle``
        that is neither a Settle nor a dict of its fields; ``measure`` < 1 or
        ``samples_per_cycle`` < 8 (or not integers); ``jump_fraction`` or ``rtol`` not
        positive; unknown ``simulate_kwargs``; an ``output`` or ``contact`` the model
        does not have (or none given where several fit); a ``period`` that cannot be
        inferred, or a fixed one that is not positive (a ``period`` function's bad
        value is an ``invalid`` row); an ``initial_state`` of the wrong shape or not
        finite.
    """
    family = _Family(model, parameter, period)
    try:
        vals = None if isinstance(values, (str, bytes)) else np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        vals = None
    if vals is None or vals.ndim != 1 or vals.size == 0:
        raise ValueError(f"values must be a non-empty 1-D sequence of numbers, got {values!r}")
    if not np.all(np.isfinite(vals)):
        raise ValueError(f"values must be finite, got {values!r}")
    if direction not in ("up", "down", "both"):
        raise ValueError(f"direction must be 'up', 'down' or 'both', got {direction!r}")
    if settle is None:
        settle = Settle()
    elif isinstance(settle, Mapping):
        try:
            settle = Settle(**settle)
        except TypeError as e:
            raise ValueError(
                f"settle: {e}; fields: tol, min_cycles, max_cycles, block, max_period"
            ) from None
    elif not isinstance(settle, Settle):
        raise ValueError(f"settle must be a gearcore.Settle or a dict, got {settle!r}")
    measure = _count(measure, "measure", 1)
    samples_per_cycle = _count(samples_per_cycle, "samples_per_cycle", 8)
    jump_fraction = _checks.positive(jump_fraction, "jump_fraction")
    rtol = _checks.positive(rtol, "rtol")
    allowed = {"atol", "method", "max_step", "max_steps"}
    bad = set(simulate_kwargs) - allowed
    if bad:
        raise ValueError(
            f"frequency_response: unknown arguments {sorted(bad)} (simulate options "
            f"accepted: {sorted(allowed)})"
        )
    output, contact, unit = _output_contact(model, output, contact)
    n_state = 2 * len(model.free_dofs)
    if initial_state is not None:
        state = np.asarray(initial_state, dtype=float)
        if state.shape != (n_state,) or not np.all(np.isfinite(state)):
            raise ValueError(
                f"initial_state must hold {n_state} finite numbers (positions then "
                f"velocities of {model.free_dofs}), got {initial_state!r}"
            )
    else:
        state = None

    plan = []
    if direction in ("up", "both"):
        plan += [("up", v) for v in vals]
    if direction in ("down", "both"):
        plan += [("down", v) for v in vals[::-1]]
    rows, strobes, states, sols = [], [], [], []
    step = {"up": 0, "down": 0}
    opts = dict(simulate_kwargs, rtol=rtol)
    for d, v in plan:
        row, strobe, start, sol, state = _step(
            family, v, state, settle, measure, output, contact, samples_per_cycle, opts
        )
        row = {"direction": d, "step": step[d], parameter: v, **row}
        step[d] += 1
        rows.append(row)
        strobes.append(strobe)
        states.append(start)
        sols.append(sol if keep else None)
    import pandas as pd

    columns = [
        "direction",
        "step",
        parameter,
        "forcing_period",
        "status",
        "period",
        "period_label",
        "cycles",
        "mean",
        "half_pp",
        "h1",
        "rms",
        "regime",
        "impacts",
        "message",
        *STATS,
    ]
    table = pd.DataFrame(rows, columns=columns)
    return FrequencyResponse(
        table, strobes, states, sols if keep else None, parameter, output, unit, jump_fraction
    )


def frequency_responses(
    model: Model,
    *,
    over: Mapping[str, Sequence[float]],
    threads: int | None = None,
    **options: Any,
) -> dict[float, FrequencyResponse]:
    """Independent stepped sweeps, one per value of a second parameter (e.g. the forcing
    amplitude of a family of frequency-response curves), run in threads.

    Each sweep is :func:`frequency_response` of the model with ``over``'s parameter set
    to one value; the sweeps share nothing, and :func:`gearcore.simulate` releases the
    GIL, so they run concurrently. Every result equals the one-by-one call exactly.

    Parameters
    ----------
    model : Model
        The model (as :func:`frequency_response`).
    over : dict
        ``{name: values}``: one parameter (a name as in :func:`gearcore.sweep`, e.g.
        ``"force.harmonics[0].amplitude"``) and its values (in the parameter's unit),
        one sweep each.
    threads : int, optional
        Sweeps run at once (default: all cores, at most the number of values).
    **options
        The arguments of :func:`frequency_response` (``parameter``, ``values``,
        ``direction``, ``settle``, ...), the same for every sweep.

    Returns
    -------
    dict of float to FrequencyResponse
        The sweep of each value of ``over``'s parameter, in the order given.

    Raises
    ------
    ValueError
        If ``over`` is not one name with a non-empty list of finite values, the name is
        unknown, ``threads`` is not a positive integer, or as :func:`frequency_response`
        (checked on the first sweep before the others start).
    """
    import os
    from concurrent.futures import ThreadPoolExecutor

    if not isinstance(model, Model):
        raise ValueError(f"model must be a gearcore.Model, got {type(model).__name__}")
    if not isinstance(over, Mapping) or len(over) != 1:
        raise ValueError(f"over must be one {{name: values}} pair, got {over!r}")
    ((name, raw),) = over.items()
    try:
        vals = [float(v) for v in raw]
    except (TypeError, ValueError):
        raise ValueError(f"over[{name!r}] must be a sequence of numbers, got {raw!r}") from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise ValueError(f"over[{name!r}] must hold finite numbers, got {raw!r}")
    if threads is not None and (
        isinstance(threads, bool) or not isinstance(threads, int) or threads < 1
    ):
        raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
    params = Parameters(model.specs)
    target = params.resolve(name)
    models = [Model.from_specs(params.apply([target], [v])) for v in vals]
    first = frequency_response(models[0], **options)  # bad options raise here, once
    workers = min(threads or os.cpu_count() or 1, len(vals))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        rest = list(pool.map(lambda m: frequency_response(m, **options), models[1:]))
    return dict(zip(vals, [first, *rest]))


def _output_contact(
    model: Model, output: str | None, contact: str | None
) -> tuple[str, str | None, str]:
    """The measured output, the regime's contact element and the output's unit."""
    contacts = [e for e in model.elements if model.element_kind(e) in _CONTACT_KINDS]
    if contact is None:
        if len(contacts) > 1:
            raise ValueError(
                f"contact: the model has several contact elements {contacts}; "
                "name the one whose impacts classify the regime"
            )
        contact = contacts[0] if contacts else None
    elif contact not in contacts:
        raise ValueError(
            f"contact must be one of the model's clearances or gear meshes "
            f"{contacts}, got {contact!r}"
        )
    if output is None:
        free = model.free_dofs
        if contact is not None:
            output = contact
        elif len(free) == 1:
            output = free[0]
        else:
            raise ValueError(f"output: name the DOF or element to measure (free DOFs {free})")
    if isinstance(output, str) and output in model.dofs:
        unit = "rad" if model.dof_kind(output) == "rotational" else "m"
    elif isinstance(output, str) and output in model.elements:
        if "arms" not in model.parameters(output):
            raise ValueError(f"output: element {output!r} has no deflection arms to measure")
        unit = "rad" if model.dof_kind(model.element_dofs(output)[0]) == "rotational" else "m"
    else:
        raise ValueError(
            f"output must be a DOF {model.dofs} or an element {model.elements}, got {output!r}"
        )
    return output, contact, unit


def _initial_state(model: Model) -> np.ndarray:
    """The model's initial deviation state: set_initial's absolute values minus the
    nominal motion at t = 0 (on the nominal motion where not set)."""
    return np.array(_core.initial_deviation_state(model._core, 0.0))


def _count(value: Any, name: str, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
        raise ValueError(f"{name} must be an integer >= {least}, got {value!r}")
    return int(value)


def _blank(status: str, message: str) -> dict:
    row = {
        "forcing_period": math.nan,
        "status": status,
        "period": 0,
        "period_label": "",
        "cycles": 0,
        "mean": math.nan,
        "half_pp": math.nan,
        "h1": math.nan,
        "rms": math.nan,
        "regime": "",
        "impacts": math.nan,
        "message": message,
    }
    row.update({s: 0 for s in STATS})
    return row


def _step(
    family: _Family,
    value: float,
    state,
    settle: Settle,
    measure: int,
    output: str,
    contact: str | None,
    n_per: int,
    opts: dict,
):
    """One step: settle, then measure. Returns (row, strobes, start state, solution,
    the state to continue from)."""
    try:
        model = family.build(value)
        T = family.period(value)
    except ValueError as e:
        return _blank("invalid", f"ValueError: {e}"), np.array([]), None, None, state
    stats = {s: 0 for s in STATS}

    def run(x, cycles, per):
        sol = simulate(model, cycles * T, T / per, initial_state=x, exact_rms=False, **opts)
        for s, n in sol.stats.items():
            if s in stats:
                stats[s] += n
        return sol

    x = state
    strobes: list[np.ndarray] = []
    cycles, p = 0, 0
    per_block = 8  # samples per cycle while settling: enough to gauge each state's range
    try:
        while cycles < settle.max_cycles:
            n = min(settle.block, settle.max_cycles - cycles)
            sol = run(x, n, per_block)
            dev = _deviations(sol, model)
            strobes.extend(dev[per_block::per_block] if strobes else dev[::per_block])
            x = sol.final_state()
            cycles += n
            if cycles < settle.min_cycles:
                continue
            span = dev.max(axis=0) - dev.min(axis=0)
            scale = np.maximum(np.maximum(span, 1e-3 * np.abs(dev).max(axis=0)), 1e-300)
            p = _period_of(np.asarray(strobes), scale, settle.tol, settle.max_period)
            if p:
                break
        m = measure if p == 0 else p * math.ceil(measure / p)
        start = np.array(x)
        sol = simulate(model, m * T, T / n_per, initial_state=x, exact_rms=False, **opts)
        for s, k in sol.stats.items():
            if s in stats:
                stats[s] += k
    except IntegrationError as e:
        row = _blank("failed", f"{e.flag}: {e}")
        row.update(stats, forcing_period=T)
        return row, np.array([]), None, None, state
    row = {
        "forcing_period": T,
        "status": "settled" if p else "not_settled",
        "period": p,
        "period_label": f"{p}T" if p else "aperiodic",
        "cycles": cycles,
        "message": ""
        if p
        else f"no period <= {settle.max_period}T repeated within {settle.max_cycles} cycles",
    }
    measured, y = _measure(sol, model, T, m, output, contact)
    row.update(measured)
    row.update(stats)
    return row, y[::n_per].copy(), start, sol, sol.final_state()


def _measure(
    sol: Solution, model: Model, T: float, cycles: int, output: str, contact: str | None
) -> tuple[dict, np.ndarray]:
    """Mean, half peak-to-peak, first-harmonic amplitude, RMS about the mean and impact
    regime of ``output`` over ``sol``, which spans whole forcing cycles; and the signal."""
    y = _signal(sol, model, output)
    body = y[:-1]  # whole cycles: the last sample repeats the first
    t = sol.t[:-1]
    omega = 2 * math.pi / T
    out = {
        "mean": float(body.mean()),
        "half_pp": 0.5 * float(y.max() - y.min()),
        "h1": 2.0 * abs(np.mean(body * np.exp(-1j * omega * t))),
        "rms": float(np.sqrt(np.mean((body - body.mean()) ** 2))),
    }
    out["regime"], out["impacts"] = _regime(sol, model, contact, cycles)
    return out, y


def _regime(sol: Solution, model: Model, contact: str | None, cycles: int) -> tuple[str, float]:
    """Impact regime over the measured cycles from the located contact onsets: none, on
    one flank, or on both flanks; and the onsets per cycle."""
    if contact is None:
        return "no_impact", 0.0
    # The raw event table, not Solution.events: no DataFrame per step.
    ev = sol._raw.event_table
    to_mode = np.asarray(ev["to_mode"])
    onsets = (np.asarray(ev["element"]) == model.elements.index(contact)) & (to_mode != 0)
    flanks = set(np.sign(to_mode[onsets]).astype(int).tolist())
    n = int(onsets.sum())
    if len(flanks) == 2:
        return "double_sided", n / cycles
    if n:
        return "single_sided", n / cycles
    return "no_impact", 0.0
