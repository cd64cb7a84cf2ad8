"""The result of :func:`gearcore.simulate`: signals by name, statistics, plots."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from gearcore import _checks, _core

if TYPE_CHECKING:  # pragma: no cover
    from pathlib import Path

    import pandas

    from gearcore.model import Model

_UNITS = {
    "rotational": {
        "position": "rad",
        "velocity": "rad/s",
        "acceleration": "rad/s²",
        "reaction": "N m",
    },
    "translational": {"position": "m", "velocity": "m/s", "acceleration": "m/s²", "reaction": "N"},
}


class ContactSummary(NamedTuple):
    """Impacts and free flight of a contact element over a window
    (:meth:`Solution.contact_summary`)."""

    impacts: int  #: contact onsets faster than the impact speed
    free_time: float  #: time out of contact, s
    span: float  #: the window's length, s
    approach_speed_sum: float  #: sum of the impacts' |δ'| (m/s or rad/s)
    approach_speed_square_sum: float  #: sum of the impacts' δ'²


class Solution:
    """Signals on the uniform output grid ``t`` (s), in absolute terms and SI units.

    Every DOF has position, velocity and acceleration (prescribed DOFs: their imposed
    motion); accelerations are evaluated from the model at the output points, not by
    differencing. After a failure (see :class:`gearcore.IntegrationError`) the arrays
    hold the samples computed before it.

    With ``simulate(..., oversample=k)`` the solver's output grid is k times finer and
    the signals here are decimated to ``dt`` through a zero-phase FIR low-pass
    (``scipy.signal.decimate``): anti-aliased for spectra and sound. Contact/stage states
    are the fine grid's every k-th sample; RMS values stay exact.

    Made by :func:`gearcore.simulate` and :func:`gearcore.load_solution`, not constructed
    directly.
    """

    def __init__(self, raw, model: Model, oversample: int = 1):
        self._raw = raw
        self._k = int(oversample)
        self._decimated: dict[tuple[str, int], np.ndarray] = {}
        self._dofs = list(raw.dof_names)
        self._elements = list(raw.element_names)
        # Snapshots, not references: the model may be edited after the run.
        self._kinds = dict(zip(self._dofs, model._core.dof_kinds))
        self._element_dofs = {e: model.element_dofs(e) for e in model.elements}
        self._dof_index = {d: i for i, d in enumerate(self._dofs)}
        self._element_index = {e: i for i, e in enumerate(self._elements)}
        self._element_kinds = list(model._core.element_kinds)
        # Elements with exact friction pack their slip state into the mode (3*stage + slip).
        exact = {
            spec.name
            for spec in model.specs
            if getattr(spec, "friction_law", "tanh") == "stick_slip"
        }
        self._stick_slip = [e in exact for e in self._elements]
        self._prescribed = dict(zip(self._dofs, raw.prescribed))
        self._model_specs = model.specs
        self._model_snapshot: Model | None = None

    @property
    def model(self) -> Model:
        """The model as it was when simulated (a copy rebuilt on first access)."""
        if self._model_snapshot is None:
            from gearcore.model import Model

            self._model_snapshot = Model.from_specs(self._model_specs)
        return self._model_snapshot

    def _signal(self, quantity: str, index: int) -> np.ndarray:
        """Row ``index`` of a raw channel, decimated when oversampled."""
        rows = getattr(self._raw, quantity)
        if self._k == 1:
            return rows[index]
        key = (quantity, index)
        if key not in self._decimated:
            from scipy.signal import firwin, resample_poly

            x = np.asarray(rows[index])
            if x.size < 2:
                raise ValueError(
                    f"oversample={self._k}: {x.size} samples are too few to decimate; "
                    "simulate longer or lower oversample"
                )
            # scipy.signal.decimate's zero-phase FIR (Hamming, 20 k + 1 taps), but the
            # signal is extended by its end lines, not by zeros: an angle that ramps
            # with the nominal speed would otherwise bend towards 0 at both ends.
            taps = firwin(20 * self._k + 1, 1.0 / self._k, window="hamming")
            y = resample_poly(x, 1, self._k, window=taps, padtype="line")
            y.setflags(write=False)
            self._decimated[key] = y
        return self._decimated[key]

    @property
    def oversample(self) -> int:
        """The oversampling factor of the solver's output grid (1: none)."""
        return self._k

    def _element_kind(self, element: str) -> str:
        """``"rotational"`` or ``"translational"``: the kind of the element's first DOF."""
        self._names(element, self._elements)  # ValueError naming an unknown element
        return self._kinds[self._element_dofs[element][0]]

    # -- signals ----------------------------------------------------------------------
    @property
    def t(self) -> np.ndarray:
        """Output times, s."""
        return self._raw.t if self._k == 1 else self._raw.t[:: self._k]

    @property
    def dofs(self) -> list[str]:
        """Names of the DOFs, in the model's order (a copy)."""
        return list(self._dofs)

    @property
    def elements(self) -> list[str]:
        """Names of the elements, in the model's order (a copy)."""
        return list(self._elements)

    def position(self, dof: str) -> np.ndarray:
        """Absolute position, rad or m.

        Parameters
        ----------
        dof : str
            Name of the DOF.

        Returns
        -------
        numpy.ndarray, shape (n_samples,)
            Position, rad (rotational) or m (translational), one value per output time
            :attr:`t` (read-only).

        Raises
        ------
        ValueError
            If ``dof`` is not a DOF of the model.
        """
        return self._signal("position", self._dof(dof))

    def velocity(self, dof: str) -> np.ndarray:
        """Absolute velocity, rad/s or m/s.

        Parameters
        ----------
        dof : str
            Name of the DOF.

        Returns
        -------
        numpy.ndarray, shape (n_samples,)
            Velocity, rad/s or m/s, one value per output time :attr:`t` (read-only).

        Raises
        ------
        ValueError
            If ``dof`` is not a DOF of the model.
        """
        return self._signal("velocity", self._dof(dof))

    def acceleration(self, dof: str) -> np.ndarray:
        """Acceleration, rad/s² or m/s², from the equations of motion at each sample.

        Parameters
        ----------
        dof : str
            Name of the DOF.

        Returns
        -------
        numpy.ndarray, shape (n_samples,)
            Acceleration, rad/s² or m/s², one value per output time :attr:`t` (read-only).

        Raises
        ------
        ValueError
            If ``dof`` is not a DOF of the model.
        """
        return self._signal("acceleration", self._dof(dof))

    def window(self, window: Sequence[float] | None = None) -> slice:
        """The samples of ``window = (t_from, t_to)`` in s (``None``: the whole run), as a
        slice of the output arrays. The edges are taken at the nearest output samples;
        a window outside the computed samples raises ValueError.

        Parameters
        ----------
        window : (float, float), optional
            ``(t_from, t_to)``, s, increasing; None for the whole run.

        Returns
        -------
        slice
            Indices of the window's samples in :attr:`t` and every signal (at least two).

        Raises
        ------
        ValueError
            If ``window`` is not a pair of numbers, not increasing, outside the computed
            samples, or holds fewer than two samples.
        """
        t = self.t
        n = len(t)
        if window is None:
            return slice(0, n)
        t_from, t_to = _checks.window(window)
        found = _core.sample_window(t, t_from, t_to)
        return _checks.window_slice(
            found, t_from, t_to, inside=f"the computed samples [{t[0]:g}, {t[n - 1]:g}] s"
        )

    def rms(
        self, dof: str, quantity: str = "acceleration", *, window: Sequence[float] | None = None
    ) -> float:
        """Root mean square of a DOF's ``quantity`` over ``window`` (see :meth:`window`).

        For accelerations it is exact: the solver integrates acceleration² on every step
        from its dense output, between events (prescribed DOFs in closed form), so
        impacts of 0.1 ms count in full whatever the output step ``dt``. Positions and velocities,
        which are continuous and smooth between events, use the output samples.

        Parameters
        ----------
        dof : str
            Name of the DOF.
        quantity : {"position", "velocity", "acceleration"}, default "acceleration"
            Which signal.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: the whole run; see :meth:`window`).

        Returns
        -------
        float
            The RMS, rad, rad/s or rad/s² (m, m/s or m/s² for a translational DOF).

        Raises
        ------
        ValueError
            If ``dof``, ``quantity`` or ``window`` is invalid.

        Warns
        -----
        RuntimeWarning
            For accelerations of a run simulated with ``exact_rms=False`` (the RMS then
            comes from the output samples).
        """
        i = self._dof(dof)
        s = self.window(window)
        if quantity == "acceleration" and not self._raw.exact_rms:
            import warnings

            warnings.warn(
                "rms: simulated with exact_rms=False, so this RMS comes from the "
                "output samples and misses what happens between them",
                RuntimeWarning,
                stacklevel=2,
            )
            from gearcore.analysis import signal

            return float(signal.rms(self.acceleration(dof)[s]))
        if quantity == "acceleration":
            # On the solver's grid: k samples per output sample when oversampled.
            return float(
                _core.exact_rms(
                    self._raw.acceleration_square_integral[i],
                    self._raw.t,
                    s.start * self._k,
                    (s.stop - 1) * self._k,
                )
            )
        if quantity not in ("position", "velocity"):
            raise ValueError(
                f"quantity must be position, velocity or acceleration, got {quantity!r}"
            )
        from gearcore.analysis import signal

        return float(signal.rms(getattr(self, quantity)(dof)[s]))

    def force(self, element: str) -> np.ndarray:
        """The element's force f (N m for rotational, N for translational deflections).

        Parameters
        ----------
        element : str
            Name of the element.

        Returns
        -------
        numpy.ndarray, shape (n_samples,)
            Force, N m or N, at each output time (read-only).

        Raises
        ------
        ValueError
            If ``element`` is not an element of the model.
        """
        if element not in self._element_index:
            raise ValueError(f"unknown element {element!r} (known: {self._elements})")
        return self._signal("force", self._element_index[element])

    def mode(self, element: str) -> np.ndarray:
        """The element's discrete state per sample: contact flank (+1, -1, 0 free) for a
        clearance, stage for a clutch damper (0 idle stage, +i drive stage i, -i coast
        stage i; the end stops beyond the last stage), 0 for elements without modes.

        With ``friction_law="stick_slip"`` the mode packs the slip state: ``3*stage +
        slip`` for a clutch damper, ``slip`` for a drag, with ``slip`` -1 sliding
        backwards (``delta' < 0``), 0 stuck, +1 sliding forwards. Decode with
        ``stage = np.round(mode / 3)``, ``slip = mode - 3*stage``.

        Parameters
        ----------
        element : str
            Name of the element.

        Returns
        -------
        numpy.ndarray of int, shape (n_samples,)
            The state at each output time.

        Raises
        ------
        ValueError
            If ``element`` is not an element of the model.
        """
        if element not in self._element_index:
            raise ValueError(f"unknown element {element!r} (known: {self._elements})")
        return self._raw.mode[self._element_index[element]][:: self._k]

    def contact_summary(
        self, element: str, *, window: Sequence[float] | None = None, impact_speed: float = 0.0
    ) -> ContactSummary:
        """Impacts and free flight of a contact element over ``window``, from its located
        events (the rule the sweep's ``impacts``, ``impact_rate``, ``impact_energy_rate``,
        ``impact_impulse_rate`` and ``free_flight`` reducers apply).

        Parameters
        ----------
        element : str
            A clearance or mesh.
        window : (float, float), optional
            ``(t_from, t_to)``, s, as :meth:`window`; None for the whole run.
        impact_speed : float
            Contact onsets at or below this approach speed (``|δ'|``) are not counted.

        Returns
        -------
        ContactSummary
            ``impacts``, ``free_time`` (mode 0, integrated exactly between the events, s),
            ``span`` (the window's, s), and over the impacts counted
            ``approach_speed_sum`` (of ``|δ'|``) and ``approach_speed_square_sum``.

        Raises
        ------
        ValueError
            If ``element`` is unknown or ``window`` is invalid.
        """
        s = self.window(window)
        t = self.t[s]
        first = int(self.mode(element)[s][0])
        ev = self._raw.event_table
        impacts, free, span, speeds, squares = _core.contact_summary(
            ev["t"],
            ev["element"],
            ev["to_mode"],
            ev["rate"],
            self._element_index[element],
            first,
            float(t[0]),
            float(t[-1]),
            float(impact_speed),
        )
        return ContactSummary(int(impacts), float(free), float(span), float(speeds), float(squares))

    def contact(self, element: str) -> np.ndarray:
        """Contact state per sample: +1 positive flank, -1 negative flank, 0 free.

        For elements without contact (springs, drag) it is 0 throughout.

        Parameters
        ----------
        element : str
            Name of the element.

        Returns
        -------
        numpy.ndarray of int, shape (n_samples,)
            The contact state at each output time (for a clutch damper, its stage, as
            :meth:`mode`).

        Raises
        ------
        ValueError
            If ``element`` is not an element of the model.
        """
        return self.mode(element)  # the same per-sample state, named for contacts

    @property
    def events(self) -> pandas.DataFrame:
        """Located events: time (s), element, kind, flank, from_mode, to_mode,
        approach_speed (|delta'| at the event, in m/s or rad/s of the element's deflection).

        kind is ``impact`` / ``separation`` for a clearance (flank +1 / -1 the side),
        ``stage`` for a clutch damper changing stage (flank: +1 drive side, -1 coast).
        An element with ``friction_law="stick_slip"`` also reports ``stick`` (sliding to
        stuck), ``slip`` (break-away, flank the sliding direction) and ``reversal``
        (sliding on with the opposite sign); its modes are packed as :meth:`mode` says.
        """
        import pandas as pd

        raw = self._raw.event_table
        from_mode, to_mode = np.asarray(raw["from_mode"]), np.asarray(raw["to_mode"])
        names = np.array(self._elements, dtype=object)
        index = np.asarray(raw["element"], dtype=int)
        is_stage = np.array([self._element_kinds[i] == "clutch_damper" for i in index], dtype=bool)
        contact_kind = np.where(to_mode != 0, "impact", "separation")
        exact = np.array([self._stick_slip[i] for i in index], dtype=bool)
        if exact.any():
            # Unpack 3*stage + slip: a stage change stays "stage", else the slip change.
            from_stage, to_stage = np.round(from_mode / 3), np.round(to_mode / 3)
            from_slip, to_slip = from_mode - 3 * from_stage, to_mode - 3 * to_stage
            friction_kind = np.where(
                to_slip == 0, "stick", np.where(from_slip == 0, "slip", "reversal")
            )
            friction_kind = np.where(from_stage != to_stage, "stage", friction_kind)
            is_stage = is_stage & ~exact
            contact_kind = np.where(exact, friction_kind, contact_kind)
            # The flank: the side of the stage for a stage change, else the slip's.
            stage_change = from_stage != to_stage
            to_side = np.where(exact, np.where(stage_change, to_stage, to_slip), to_mode)
            from_side = np.where(exact, np.where(stage_change, from_stage, from_slip), from_mode)
            to_side, from_side = to_side.astype(to_mode.dtype), from_side.astype(from_mode.dtype)
        else:
            to_side, from_side = to_mode, from_mode
        return pd.DataFrame(
            {
                "time": raw["t"],
                "element": names[index] if len(from_mode) else [],
                "kind": np.where(is_stage, "stage", contact_kind) if len(from_mode) else [],
                "flank": np.sign(np.where(to_side != 0, to_side, from_side)),
                "from_mode": from_mode,
                "to_mode": to_mode,
                "approach_speed": np.abs(raw["rate"]),
            }
        )

    def reaction(self, dof: str) -> np.ndarray:
        """Torque (N m) or force (N) the drive supplies to impose a prescribed motion.

        Parameters
        ----------
        dof : str
            Name of the DOF.

        Returns
        -------
        numpy.ndarray, shape (n_samples,)
            Reaction, N m (rotational) or N (translational), at each output time.

        Raises
        ------
        ValueError
            If ``dof`` is unknown or not prescribed.
        """
        i = self._dof(dof)
        if not self._prescribed[dof]:
            raise ValueError(f"reaction: DOF {dof!r} is not prescribed")
        return self._signal("reaction", i)

    # -- solver -----------------------------------------------------------------------
    @property
    def stats(self) -> dict:
        """Solver statistics: steps, rhs_evals, jac_evals, root_evals, events,
        error_test_failures, nonlinear_convergence_failures, reinitializations."""
        return self._raw.stats.as_dict()

    @property
    def t_reached(self) -> float:
        """Time the integration reached, s (``t_end`` unless it failed)."""
        return self._raw.t_reached

    @property
    def success(self) -> bool:
        """True when the integration reached ``t_end``."""
        return self._raw.status == 0

    def save(self, path) -> Path:
        """Write the solution (signals, events, statistics, the model) to an NPZ file;
        :func:`gearcore.load_solution` reads it back with the whole API.

        Parameters
        ----------
        path : str or os.PathLike
            File to write; ``.npz`` is appended when missing.

        Returns
        -------
        pathlib.Path
            The path written.
        """
        from gearcore.io.solution_file import save_solution

        return save_solution(self, path)

    def final_state(self) -> np.ndarray:
        """Deviation state at the last time reached, for ``simulate(..., initial_state=)``.

        Returns
        -------
        numpy.ndarray, shape (2 n_free,)
            The solver's state: the free DOFs' position deviations from the nominal
            motion (rad or m), then their velocity deviations (rad/s or m/s).
        """
        return np.array(self._raw.final_state)

    # -- export -----------------------------------------------------------------------
    def to_pandas(self) -> pandas.DataFrame:
        """All signals in one DataFrame indexed by time, columns ``<name>.<quantity>``.

        Returns
        -------
        pandas.DataFrame
            Index ``t`` (s); for each DOF ``.position``, ``.velocity``,
            ``.acceleration`` (and ``.reaction`` when prescribed), for each element
            ``.force``; SI units.
        """
        import pandas as pd

        cols: dict[str, np.ndarray] = {}
        for d in self._dofs:
            cols[f"{d}.position"] = self.position(d)
            cols[f"{d}.velocity"] = self.velocity(d)
            cols[f"{d}.acceleration"] = self.acceleration(d)
            if self._prescribed[d]:
                cols[f"{d}.reaction"] = self.reaction(d)
        for e in self._elements:
            cols[f"{e}.force"] = self.force(e)
        return pd.DataFrame(cols, index=pd.Index(self.t, name="t"))

    def to_csv(self, path) -> None:
        """Write :meth:`to_pandas` to ``path`` (SI units, header ``<name>.<quantity>``).

        Parameters
        ----------
        path : str or os.PathLike
            CSV file to write (overwritten).
        """
        self.to_pandas().to_csv(path)

    # -- plots ------------------------------------------------------------------------
    def plot_time(
        self,
        dofs: str | Sequence[str] | None = None,
        quantity: str = "velocity",
        *,
        t_range: tuple[float, float] | None = None,
        ax=None,
    ):
        """Time traces of ``quantity`` (position, velocity, acceleration) for ``dofs``.

        Returns the matplotlib Figure.

        Parameters
        ----------
        dofs : str or sequence of str, optional
            DOFs to draw (default: all).
        quantity : {"position", "velocity", "acceleration"}, default "velocity"
            Which signal; the axis shows its SI unit.
        t_range : (float, float), optional
            ``(t_from, t_to)``, s: the samples drawn (default: all).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes.

        Raises
        ------
        ValueError
            If ``quantity`` or a DOF name is unknown.
        """
        from gearcore.plotting.signals import plot_traces

        _check_quantity(quantity)
        names = self._names(dofs, self._dofs)
        mask = self._mask(t_range)
        units = {_UNITS[self._kinds[d]][quantity] for d in names}
        series = {d: getattr(self, quantity)(d)[mask] for d in names}
        return plot_traces(
            self.t[mask], series, ylabel=f"{quantity} [{', '.join(sorted(units))}]", ax=ax
        )

    def plot_force(self, elements: str | Sequence[str] | None = None, *, t_range=None, ax=None):
        """Element forces over time. Returns the matplotlib Figure.

        Parameters
        ----------
        elements : str or sequence of str, optional
            Elements to draw (default: all); forces in N m or N.
        t_range : (float, float), optional
            ``(t_from, t_to)``, s: the samples drawn (default: all).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes.

        Raises
        ------
        ValueError
            If an element name is unknown.
        """
        from gearcore.plotting.signals import plot_traces

        names = self._names(elements, self._elements)
        mask = self._mask(t_range)
        units = {"N m" if self._element_kind(e) == "rotational" else "N" for e in names}
        series = {e: self.force(e)[mask] for e in names}
        return plot_traces(
            self.t[mask], series, ylabel=f"force [{', '.join(sorted(units))}]", ax=ax
        )

    def plot_phase(self, dof: str, *, deviation: bool = True, t_range=None, ax=None):
        """Phase plane of ``dof``: velocity against position, both as deviations from
        the nominal motion (``deviation=False``: absolute). Returns the Figure.

        Parameters
        ----------
        dof : str
            Name of the DOF.
        deviation : bool, default True
            Subtract the nominal motion (rad and rad/s, or m and m/s).
        t_range : (float, float), optional
            ``(t_from, t_to)``, s: the samples drawn (default: all).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes.

        Raises
        ------
        ValueError
            If ``dof`` is unknown.
        """
        from gearcore.plotting.signals import plot_phase_plane

        i = self._dof(dof)
        mask = self._mask(t_range)
        x, v, t = self.position(dof)[mask], self.velocity(dof)[mask], self.t[mask]
        if deviation:
            # Nominal motion from the model snapshot (speed and acceleration at t = 0).
            speed = self.model.nominal_speed(dof)
            x = x - x[0] - speed * (t - t[0])
            v = v - speed
        units = _UNITS[self._kinds[self._dofs[i]]]
        which = "deviation" if deviation else "absolute"
        return plot_phase_plane(
            x,
            v,
            xlabel=f"{dof} position, {which} [{units['position']}]",
            ylabel=f"{dof} velocity, {which} [{units['velocity']}]",
            ax=ax,
        )

    def plot_spectrum(
        self,
        dofs: str | Sequence[str] | None = None,
        quantity: str = "acceleration",
        *,
        window: Sequence[float] | None = None,
        orders: Sequence[float] = (),
        speed: float | None = None,
        log: bool = True,
        fmax: float | None = None,
        ax=None,
    ):
        """Single-sided amplitude spectrum (Hann window, amplitude-correct) of ``quantity``
        over ``window``, with engine or mesh orders marked: ``orders`` multiples of
        ``speed`` (rad/s, e.g. the crank speed). Returns the Figure.

        Parameters
        ----------
        dofs : str or sequence of str, optional
            DOFs to draw (default: all).
        quantity : {"position", "velocity", "acceleration"}, default "acceleration"
            Which signal; amplitudes in its SI unit, its mean removed.
        window : (float, float), optional
            ``(t_from, t_to)``, s (default: the whole run; see :meth:`window`).
        orders : sequence of float, default ()
            Orders to mark, as multiples of ``speed``.
        speed : float, optional
            Reference speed of the orders, rad/s (required, positive, with ``orders``).
        log : bool, default True
            Logarithmic amplitude axis.
        fmax : float, optional
            Top of the frequency axis, Hz (default: the Nyquist frequency).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes.

        Raises
        ------
        ValueError
            If ``quantity``, a DOF or ``window`` is invalid, or ``orders`` come without a
            positive ``speed``.
        """
        from gearcore.analysis import spectrum
        from gearcore.plotting.signals import plot_spectra

        _check_quantity(quantity)
        if orders and not (speed and speed > 0):
            raise ValueError("plot_spectrum: orders need a positive speed (rad/s)")
        names = self._names(dofs, self._dofs)
        s = self.window(window)
        fs = 1.0 / (self.t[1] - self.t[0])
        spectra = {}
        for d in names:
            x = getattr(self, quantity)(d)[s]
            spectra[d] = spectrum.amplitude_spectrum(x - np.mean(x), fs)
        units = {_UNITS[self._kinds[d]][quantity] for d in names}
        return plot_spectra(
            spectra,
            xlabel="frequency [Hz]",
            ylabel=f"{quantity} amplitude [{', '.join(sorted(units))}]",
            xmax=fmax if fmax else fs / 2,
            log=log,
            marks=orders,
            mark_scale=(speed or 0.0) / (2 * np.pi),
            ax=ax,
        )

    def plot_spectrogram(
        self,
        dof: str,
        quantity: str = "acceleration",
        *,
        segment: float | None = None,
        fmax: float | None = None,
        ax=None,
    ):
        """Spectrogram (waterfall seen from above) of ``quantity`` of ``dof``, for
        run-ups: amplitude in dB over time and frequency; ``segment`` in s (default: a
        sixteenth of the run). Returns the Figure.

        Parameters
        ----------
        dof : str
            Name of the DOF.
        quantity : {"position", "velocity", "acceleration"}, default "acceleration"
            Which signal; levels in dB re 1 of its SI unit, its mean removed.
        segment : float, optional
            Length of each Hann-windowed segment, s (half overlapping; default a
            sixteenth of the run, at least 16 samples).
        fmax : float, optional
            Top of the frequency axis, Hz (default: the Nyquist frequency).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes and the colour bar.

        Raises
        ------
        ValueError
            If ``quantity`` or ``dof`` is unknown.
        """
        from gearcore.plotting.signals import plot_spectrogram

        _check_quantity(quantity)
        x = getattr(self, quantity)(dof)
        fs = 1.0 / (self.t[1] - self.t[0])
        nper = int(round((segment or (self.t[-1] - self.t[0]) / 16) * fs))
        return plot_spectrogram(
            x,
            fs,
            self.t[0],
            segment_samples=max(16, min(nper, x.size)),
            unit=_UNITS[self._kinds[dof]][quantity],
            fmax=fmax,
            ax=ax,
        )

    def plot_contact(self, element: str, *, t_range=None, ax=None):
        """An element's force with its mode (contact flank or clutch stage) on a second
        axis, as steps at the events. Returns the Figure.

        Parameters
        ----------
        element : str
            Name of the element.
        t_range : (float, float), optional
            ``(t_from, t_to)``, s: the samples drawn (default: all).
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.figure.Figure
            The figure holding the axes.
        """
        from gearcore.plotting.signals import plot_force_and_mode

        mask = self._mask(t_range)
        unit = "N m" if self._element_kind(element) == "rotational" else "N"
        index = self._element_index[element]
        if self._stick_slip[index]:
            kind = self._element_kinds[index]
            label = "3·stage + slip" if kind == "clutch_damper" else "slip (−1 / 0 stuck / +1)"
        elif self._element_kinds[index] == "clutch_damper":
            label = "stage"
        else:
            label = "contact flank (−1 / 0 free / +1)"
        return plot_force_and_mode(
            self.t[mask],
            self.force(element)[mask],
            self.mode(element)[mask],
            force_label=f"{element} force [{unit}]",
            mode_label=label,
            ax=ax,
        )

    def __repr__(self) -> str:
        t = self.t
        span = f"t = {t[0]:.6g} .. {t[-1]:.6g} s, {len(t)} samples" if len(t) else "no samples"
        s = self.stats
        status = (
            "ok" if self.success else f"FAILED ({self._raw.flag_name} at {self.t_reached:.6g} s)"
        )
        return (
            f"<gearcore.Solution {status}: {span}; {len(self._dofs)} DOFs, "
            f"{len(self._elements)} elements; {s['steps']} steps, {s['events']} events>"
        )

    # -- internals --------------------------------------------------------------------
    def _dof(self, dof: str) -> int:
        try:
            return self._dof_index[dof]
        except (KeyError, TypeError):
            raise ValueError(f"unknown DOF {dof!r} (known: {self._dofs})") from None

    def _mask(self, t_range):
        if t_range is None:
            return slice(None)
        lo, hi = t_range
        return (self.t >= lo) & (self.t <= hi)

    @staticmethod
    def _names(selection, known: Iterable[str]) -> list[str]:
        known = list(known)
        if selection is None:
            return known
        names = [selection] if isinstance(selection, str) else list(selection)
        for n in names:
            if n not in known:
                raise ValueError(f"unknown name {n!r} (known: {known})")
        return names


def _check_quantity(quantity: str) -> None:
    if quantity not in ("position", "velocity", "acceleration"):
        raise ValueError(f"quantity must be position, velocity or acceleration, got {quantity!r}")


def load_solution(path: str | Path) -> Solution:
    """A :class:`Solution` read from a file written by :meth:`Solution.save`.

    Parameters
    ----------
    path : str or pathlib.Path
        The NPZ file.

    Returns
    -------
    Solution
        The solution with its model, signals (read-only), events and statistics.

    Raises
    ------
    ValueError
        If the file cannot be read or is not a gearcore solution file
        (:func:`gearcore.io.solution_file.read_solution` says what it checks); the message
        names the file and the member.
    """
    from gearcore.io.solution_file import read_solution

    return Solution(*read_solution(path))
