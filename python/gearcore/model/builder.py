"""The model: DOFs, elements acting on linear combinations of DOFs, loads.

:class:`Model` is the ordered list of its records (:mod:`gearcore.model.specs`): each
``add_*`` method makes one and hands it to :mod:`gearcore.model.assemble`, which adds it
to the C++ network (``gearcore._core.Model``, which validates every value and owns the
physics). Copies, pickles, the executable ``repr``, model files and sweeps work on the
records. SI units throughout: rad, m, kg m^2, kg, N m, N, s; use :mod:`gearcore.units`
to convert degrees, rpm and N m/deg at the edge.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Union

import numpy as np

from gearcore import _checks, _core
from gearcore.model import assemble
from gearcore.model import specs as s
from gearcore.model.specs import CLUTCH_END_STOP_STIFFNESS, CLUTCH_FRICTION_SPEED

Harmonics = Iterable[Sequence[float]]
PerStage = Union[float, Sequence[float], Mapping[str, Union[float, Sequence[float]]]]

__all__ = ["CLUTCH_END_STOP_STIFFNESS", "CLUTCH_FRICTION_SPEED", "Model"]


class Model:
    """A lumped-parameter network of inertias and masses.

    Every DOF has a *nominal motion* ``q_nom(t) = position + speed*t + acceleration*t^2/2``
    (zero unless :meth:`set_speed` says otherwise). The solver integrates the deviation
    from it, so a shaft spinning at 800 rpm loses no precision to its growing angle.
    Initial conditions (:meth:`set_initial`) are absolute and independent of it.

    Examples
    --------
    >>> import gearcore as gc
    >>> m = gc.Model()
    >>> m.add_inertia("flywheel", 0.0707)
    >>> m.add_inertia("input", 0.0047)
    >>> m.add_spring("clutch", "flywheel", "input", stiffness=11.459, damping=0.05)
    """

    def __init__(self) -> None:
        self._core = assemble.new()
        # name -> record, in the order added (a DOF's record is replaced in place when its
        # motion or initial state is set).
        self._records: dict[str, s.Spec] = {}

    # -- records ----------------------------------------------------------------------
    @classmethod
    def from_specs(cls, specs: Iterable[s.Spec]) -> Model:
        """A model holding ``specs`` (:mod:`gearcore.model.specs` records), in order.

        Parameters
        ----------
        specs : iterable of records
            DOF (:class:`~gearcore.model.specs.Inertia`, ``Mass``), element and load
            records, each DOF before what acts on it (as :attr:`specs` lists them).

        Returns
        -------
        Model
            The model, checked by the core as if built call by call.

        Raises
        ------
        ValueError
            If a record does not fit the ones before it (a name taken or unknown, a
            value out of range) or is not a record.
        """
        m = cls()
        for record in specs:
            m.add(record)
        return m

    @property
    def specs(self) -> tuple[s.Spec, ...]:
        """The model's records (DOFs, elements, loads) in the order they were added."""
        return tuple(self._records.values())

    def spec(self, name: str) -> s.Spec:
        """The record of the DOF, element or load ``name``.

        Parameters
        ----------
        name : str
            A DOF, element or load name.

        Returns
        -------
        record
            Its :mod:`gearcore.model.specs` record (frozen; change a model through its
            methods, or build another with :meth:`from_specs`).

        Raises
        ------
        ValueError
            If no DOF, element or load has that name.
        """
        try:
            return self._records[name]
        except (KeyError, TypeError):
            known = list(self._records)
            raise ValueError(f"unknown name {_checks.brief(name)} (known: {known})") from None

    def add(self, spec: s.Spec) -> None:
        """Add a record (:mod:`gearcore.model.specs`): what every ``add_*`` method does.

        Parameters
        ----------
        spec : record
            A DOF, element or load record.

        Raises
        ------
        ValueError
            If the core refuses it (a name taken or unknown, a value out of range) or it
            is not a record.
        """
        assemble.add(self._core, spec)
        self._records[spec.name] = spec

    def _dof(self, dof: str) -> s.Dof:
        self._core.dof_index(_checks.name(dof, "dof"))  # the core's message if unknown
        record = self._records[dof]
        assert isinstance(record, s.Dof)
        return record

    # -- DOFs -------------------------------------------------------------------------
    def add_inertia(self, name: str, inertia: float) -> None:
        """Add a rotational DOF with polar moment of inertia ``inertia`` (kg m^2).

        Parameters
        ----------
        name : str
            DOF name, unique among DOFs, elements and loads.
        inertia : float
            Polar moment of inertia, kg m² (positive, finite).

        Raises
        ------
        ValueError
            If ``name`` is empty, taken or holds control characters, or ``inertia`` is
            not positive and finite.
        """
        self.add(s.Inertia(name=name, inertia=inertia))

    def add_mass(self, name: str, mass: float) -> None:
        """Add a translational DOF of mass ``mass`` (kg).

        Parameters
        ----------
        name : str
            DOF name, unique among DOFs, elements and loads.
        mass : float
            Mass, kg (positive, finite).

        Raises
        ------
        ValueError
            If ``name`` is empty, taken or holds control characters, or ``mass`` is not
            positive and finite.
        """
        self.add(s.Mass(name=name, mass=mass))

    def prescribe(
        self, dof: str, *, position: float = 0.0, speed: float = 0.0, harmonics: Harmonics = ()
    ) -> None:
        """Impose the motion ``q(t) = position + speed*t + sum(A*cos(omega*t + phase))``.

        Parameters
        ----------
        dof : str
            The DOF to drive. It is no longer a state; :meth:`Solution.reaction` gives
            the torque (force) needed to impose the motion.
        position : float
            rad or m at t = 0.
        speed : float
            rad/s or m/s.
        harmonics : list of (omega, amplitude, phase)
            omega in rad/s, amplitude in rad (m), phase in rad, *on position*: an angular
            acceleration amplitude ``a`` at ``omega`` is ``amplitude = a / omega**2``.

        Raises
        ------
        ValueError
            If ``dof`` is unknown, or a value is not a finite number or a harmonic not
            an (omega, amplitude, phase) triple.
        """
        p = _checks.real(position, "position")
        v = _checks.real(speed, "speed")
        rows = _checks.harmonics(harmonics, "harmonics")
        record = self._dof(dof)
        assemble.prescribe(self._core, dof, p, v, rows)
        self._records[dof] = dataclasses.replace(
            record, prescribed=True, position=p, speed=v, harmonics=rows
        )

    def set_speed(
        self, dof: str, speed: float, *, acceleration: float = 0.0, position: float = 0.0
    ) -> None:
        """Set the nominal motion of a free DOF (rad/s or m/s; rad/s^2 or m/s^2; rad or m).

        The nominal motion is the reference the solver integrates deviations from; the
        initial state stays on it unless :meth:`set_initial` moves it.

        Parameters
        ----------
        dof : str
            A free (not prescribed) DOF.
        speed : float
            Nominal speed at t = 0, rad/s (rotational) or m/s (translational).
        acceleration : float
            Constant nominal acceleration, rad/s² or m/s² (default 0).
        position : float
            Nominal position at t = 0, rad or m (default 0).

        Raises
        ------
        ValueError
            If ``dof`` is unknown or prescribed, or a value is not a finite number.
        """
        v = _checks.real(speed, "speed")
        a = _checks.real(acceleration, "acceleration")
        p = _checks.real(position, "position")
        record = self._dof(dof)
        assemble.set_speed(self._core, dof, v, a, p)
        self._records[dof] = dataclasses.replace(record, speed=v, acceleration=a, position=p)

    def set_initial(
        self, dof: str, *, position: float | None = None, velocity: float | None = None
    ) -> None:
        """Set the absolute initial position (rad, m) and/or velocity (rad/s, m/s).

        Parameters
        ----------
        dof : str
            A free (not prescribed) DOF.
        position : float or None
            Absolute position at t0, rad or m; None: on the nominal motion.
        velocity : float or None
            Absolute velocity at t0, rad/s or m/s; None: the nominal speed.

        Raises
        ------
        ValueError
            If ``dof`` is unknown or prescribed, or a value is not a finite number.
        """
        p = None if position is None else _checks.real(position, "position")
        v = None if velocity is None else _checks.real(velocity, "velocity")
        record = self._dof(dof)
        assemble.set_initial(self._core, dof, p, v)
        self._records[dof] = dataclasses.replace(
            record,
            initial_position=record.initial_position if p is None else p,
            initial_velocity=record.initial_velocity if v is None else v,
        )

    # -- elements ---------------------------------------------------------------------
    def add_spring(
        self,
        name: str,
        a: str,
        b: str | None = None,
        *,
        stiffness: float,
        damping: float = 0.0,
        arms: Sequence[float] = (1.0, 1.0),
    ) -> None:
        """Linear spring-damper ``f = stiffness*delta + damping*delta'``.

        ``delta = arms[0]*q_a - arms[1]*q_b`` (``b=None``: ground). Stiffness in N/m or
        N m/rad of ``delta``, damping in N s/m or N m s/rad; with arms in m (a gear's base
        radius) ``delta`` is a length along the line of action.

        Parameters
        ----------
        name : str
            Element name, unique among DOFs, elements and loads.
        a, b : str, str or None
            The DOFs on either side (``b=None``: ground).
        stiffness : float
            N/m or N m/rad of ``delta``.
        damping : float
            N s/m or N m s/rad of ``delta'`` (default 0).
        arms : (float, float)
            ``delta = arms[0]*q_a - arms[1]*q_b``; m (base radii) or 1 (default (1, 1)).

        Raises
        ------
        ValueError
            If a name is unknown, taken or holds control characters, ``a`` and ``b`` are
            the same DOF, or a value is negative, not finite, or (arms) not a pair of
            numbers.
        """
        self.add(s.Spring(name=name, a=a, b=b, stiffness=stiffness, damping=damping, arms=arms))

    def add_drag(
        self,
        name: str,
        a: str,
        b: str | None = None,
        *,
        viscous: float = 0.0,
        coulomb: float = 0.0,
        coulomb_speed: float = 0.1,
        arms: Sequence[float] = (1.0, 1.0),
        friction_law: str = "tanh",
    ) -> None:
        """Drag ``f = viscous*delta' + coulomb*tanh(delta'/coulomb_speed)``.

        viscous in N m s/rad (N s/m), coulomb in N m (N), coulomb_speed in rad/s (m/s):
        the relative speed over which the Coulomb part is smoothed. Acts on the absolute
        relative speed, so a drag to ground on a DOF spinning at its nominal speed brakes it.
        With ``friction_law="stick_slip"`` the Coulomb part is exact instead: ``±coulomb``
        while sliding, and while stuck whatever force within ``±coulomb`` holds
        ``delta'`` at zero (see ``add_clutch_damper``'s Notes for the modes).

        Parameters
        ----------
        name : str
            Element name, unique among DOFs, elements and loads.
        a, b : str, str or None
            The DOFs on either side (``b=None``: ground).
        viscous : float
            N m s/rad or N s/m of ``delta'`` (default 0).
        coulomb : float
            Coulomb torque (N m) or force (N) (default 0).
        coulomb_speed : float
            Smoothing speed of the Coulomb part, rad/s or m/s (default 0.1; positive).
        arms : (float, float)
            ``delta = arms[0]*q_a - arms[1]*q_b``; m (base radii) or 1 (default (1, 1)).
        friction_law : {"tanh", "stick_slip"}
            ``"tanh"`` (default): the smoothed Coulomb part above. ``"stick_slip"``:
            exact Coulomb friction (``coulomb_speed`` unused); the element's mode
            (``Solution.mode``) is then -1 sliding with ``delta' < 0``, 0 stuck, +1
            sliding with ``delta' > 0``.

        Raises
        ------
        ValueError
            If a name is unknown, taken or holds control characters, a value is
            negative, not finite, or (``coulomb_speed``) not positive, or
            ``friction_law`` is neither value.
        """
        self.add(
            s.Drag(
                name=name,
                a=a,
                b=b,
                viscous=viscous,
                coulomb=coulomb,
                coulomb_speed=coulomb_speed,
                arms=arms,
                friction_law=friction_law,
            )
        )

    def add_clearance(
        self,
        name: str,
        a: str,
        b: str | None = None,
        *,
        stiffness: float,
        backlash: float,
        damping: float = 0.0,
        arms: Sequence[float] = (1.0, 1.0),
        law: str = "elastobacklash",
    ) -> None:
        """Backlash (clearance) between ``a`` and ``b`` (``None``: ground).

        ``delta = arms[0]*q_a - arms[1]*q_b``; free inside ``|delta| < backlash/2``; in
        contact a spring-damper on the penetration ``p = delta - backlash/2`` (positive
        flank) or ``delta + backlash/2`` (negative flank), damping acting in contact only
        and the force never pulling. With arms the base radii (m), ``delta`` is a length
        on the line of action, ``stiffness`` in N/m, ``damping`` in N s/m and ``backlash``
        in m; with unit arms they are N m/rad, N m s/rad and rad.

        The contact laws (``law``): ``"elastobacklash"`` (default; Modelica's
        ElastoBacklash) is ``f = f_c + min(f_c, f_d)``, zero when ``f_c + f_d <= 0``
        (``f_c = k p``, ``f_d = c delta'``): continuous at contact onset.
        ``"kelvin_voigt"`` (Modelica's ElastoBacklash2) is ``f = max(0, f_c + f_d)``:
        it jumps by ``c delta'`` at onset.

        The contact surfaces ``delta = ±backlash/2`` are events located by the solver.

        Parameters
        ----------
        name : str
            Element name, unique among DOFs, elements and loads.
        a, b : str, str or None
            The DOFs on either side (``b=None``: ground).
        stiffness : float
            Contact stiffness, N/m (arms in m) or N m/rad (unit arms).
        backlash : float
            Total clearance of ``delta``, m or rad (non-negative).
        damping : float
            Contact damping, N s/m or N m s/rad (default 0).
        arms : (float, float)
            ``delta = arms[0]*q_a - arms[1]*q_b``; m (base radii) or 1 (default (1, 1)).
        law : str
            ``"elastobacklash"`` (default) or ``"kelvin_voigt"``, as above.

        Raises
        ------
        ValueError
            If ``law`` is neither, a name is unknown or taken, or a value is negative
            or not finite.
        """
        self.add(
            s.Clearance(
                name=name,
                a=a,
                b=b,
                stiffness=stiffness,
                backlash=backlash,
                damping=damping,
                arms=arms,
                law=law,
            )
        )

    def add_clutch_damper(
        self,
        name: str,
        a: str,
        b: str | None = None,
        *,
        drive_stages: Sequence[Sequence[float]],
        coast_stages: Sequence[Sequence[float]] | None = None,
        end_stop_stiffness: float = CLUTCH_END_STOP_STIFFNESS,
        hysteresis: PerStage | None = None,
        hysteresis_reading: str = "loop_height",
        friction: PerStage | None = None,
        friction_speed: float = CLUTCH_FRICTION_SPEED,
        damping: PerStage = 0.0,
        arms: Sequence[float] = (1.0, 1.0),
        friction_law: str = "tanh",
    ) -> None:
        """Multi-stage clutch torsional damper: piecewise-linear spring with hysteresis.

        Acts on the twist ``delta = arms[0]*theta_a - arms[1]*theta_b`` (``b=None``:
        ground), positive on the drive side. The torque is

            ``f = T_spring(delta) + c_i*delta' + T_f,i*tanh(delta'/friction_speed)``

        with ``T_spring`` the continuous piecewise-linear curve of the stages and ``i``
        the stage holding ``delta``. After the clutch pre-damper paper (*Design and
        Analysis of Clutch Pre Damper to Reduce Neural Gear Rattle*): a pre-damper (idle)
        stage of 9° travel with hysteresis 1.2 N m, then the main damper.

        Parameters
        ----------
        name, a, b : str
            Element name; the DOFs on either side (``b=None``: ground).
        drive_stages : list of (end_angle, stiffness)
            Stages for ``delta > 0`` from zero twist outwards: stage ``i`` spans
            ``end_angle[i-1] .. end_angle[i]`` (rad; the first starts at 0 and is the
            idle stage) with ``stiffness`` N m/rad. End angles positive and strictly
            increasing, stiffnesses positive. Convert with ``gearcore.units.deg`` and
            ``gearcore.units.nm_per_deg``.
        coast_stages : list of (end_angle, stiffness) or None
            The same for ``delta < 0``, end angles given as positive magnitudes;
            ``None``: the mirror image of ``drive_stages``.
        end_stop_stiffness : float
            N m/rad beyond the last stage on both sides. The default, 1e5 N m/rad
            (1745 N m/deg), is a hard stop: two orders above a passenger-car main
            damper (5–20 N m/deg).
        hysteresis : float, list or dict, optional
            Hysteresis ``H`` in N m, read as set by ``hysteresis_reading``. A float
            applies to every stage of both sides; a list gives one value per drive stage
            (the coast side takes the same list, which then needs as many stages); a
            dict ``{"drive": ..., "coast": ...}`` gives each side its own float or list.
        hysteresis_reading : {"loop_height", "friction"}
            ``"loop_height"`` (default): ``H`` is the height of the torque–angle loop,
            so the friction torque is ``T_f = H/2`` (the damper slides at
            ``T_spring ± H/2``) — the usual reading of a catalogue's or the paper's
            "hysteresis 1.2 N m". ``"friction"``: ``H`` is the friction torque itself,
            ``T_f = H``, a loop ``2H`` high.
        friction : float, list or dict, optional
            The friction torque ``T_f`` (N m) per stage directly, in the same forms as
            ``hysteresis``; give one of the two (neither: no friction).
        friction_speed : float
            ``v_reg`` in rad/s of ``delta'``: the relative speed over which the Coulomb
            friction is smoothed by ``tanh``. It must stay small against the relative
            speeds of the run, or hysteresis silently turns into viscous damping
            ``T_f/v_reg`` and the spring creeps where it should stick. The default,
            1e-3 rad/s, was measured on the paper's driveline (J1 = 0.0707,
            J2 = 0.0047 kg m², torque-driven flywheel at 800 rpm with 300 rad/s² at
            engine order 1 or 2, idle stage 9°, hysteresis 1.2 N m): the RMS twist speed
            is 1.0–3.0 rad/s with the 0.2 N m/deg pre-damper and 0.09–0.25 rad/s with
            the 15.44 N m/deg conventional clutch, which sticks about half the time.
            There the friction dissipation at 1e-3 rad/s is within 0.3 % of its
            ``v_reg -> 0`` limit, against 1.5–7 % off at 1e-2 and 13–14 % at 0.1
            (hysteresis turned viscous); ten times smaller costs about 10 % more steps
            for no visible change.
        damping : float, list or dict
            Viscous damping ``c_i`` in N m s/rad, in the same forms as ``hysteresis``.
        arms : (float, float)
            ``delta = arms[0]*theta_a - arms[1]*theta_b``.
        friction_law : {"tanh", "stick_slip"}
            ``"tanh"`` (default): the friction ``T_f,i*tanh(delta'/friction_speed)``
            above. ``"stick_slip"``: exact Coulomb friction with a Karnopp stick
            condition, ``friction_speed`` unused: ``±T_f,i`` while the damper slides;
            stuck, the friction is the torque that keeps ``delta''`` at zero, computed
            from every other force of the model, and the damper stays stuck while that
            torque is within ``±T_f,i`` (static = kinetic friction). Both switches are
            located as events. At most 39 stages per side.

        Notes
        -----
        The end stops keep the last stage's friction and damping. The stage boundaries
        (both sides, and the entries to the end stops) are switching surfaces located as
        events; between them the law is smooth. The element's mode (the solution's mode
        channel, see ``Solution.contact``) is the stage: 0 the idle stage, ``+i`` drive
        stage ``i``, ``+n_drive`` the drive end stop, ``-i`` coast stage ``i``,
        ``-n_coast`` the coast end stop. If the idle stage's stiffness, friction or
        damping differs between the sides, zero twist is a boundary too: 0 is then the
        drive half of the idle stage, -1 its coast half, and the coast modes shift by
        one. The linearization at rest (:func:`gearcore.linearize`) uses the idle
        stage's stiffness and viscous damping; friction is left out (stuck at rest, its
        regularized slope ``T_f/v_reg`` is an artefact of ``v_reg``).

        With ``friction_law="stick_slip"`` the mode packs the stage with the slip state:
        ``mode = 3*stage + slip``, ``slip`` -1 sliding with ``delta' < 0``, 0 stuck, +1
        sliding with ``delta' > 0`` (``stage = round(mode/3)``). So the idle stage reads
        -1 / 0 / +1, drive stage 1 reads 2 / 3 / 4, coast stage 1 -4 / -3 / -2. Every
        stick and break-away is an event. The loop of a sinusoidal twist of amplitude
        ``A`` inside one stage encloses exactly ``4*T_f*A``; a stuck damper couples its
        two sides rigidly.

        Raises
        ------
        ValueError
            If a name is unknown, taken or holds control characters, the stages are not
            positive and strictly increasing, ``hysteresis_reading`` is neither value,
            both ``hysteresis`` and ``friction`` are given, a per-stage list has the
            wrong length, or a value is negative or not finite.

        Examples
        --------
        >>> import gearcore as gc
        >>> from gearcore.units import deg, nm_per_deg
        >>> m = gc.Model()
        >>> m.add_inertia("flywheel", 0.0707)
        >>> m.add_inertia("input", 0.0047)
        >>> m.add_clutch_damper("clutch", "flywheel", "input",
        ...                     drive_stages=[(9 * deg, 0.2 * nm_per_deg),
        ...                                   (20 * deg, 15.44 * nm_per_deg)],
        ...                     hysteresis=1.2)
        """
        self.add(
            s.ClutchDamper(
                name=name,
                a=a,
                b=b,
                drive_stages=drive_stages,
                coast_stages=coast_stages,
                end_stop_stiffness=end_stop_stiffness,
                hysteresis=hysteresis,
                hysteresis_reading=hysteresis_reading,
                friction=friction,
                friction_speed=friction_speed,
                damping=damping,
                arms=arms,
                friction_law=friction_law,
            )
        )

    def add_gear_mesh(
        self,
        name: str,
        pinion: str,
        gear: str,
        *,
        pair: Any = None,
        stiffness: Any = None,
        base_radii: Sequence[float] | None = None,
        teeth: Sequence[int] | None = None,
        face_width: float | None = None,
        backlash: float | None = None,
        damping: float = 0.0,
        law: str = "elastobacklash",
        phase_offset: float = 0.0,
        pinion_errors: Sequence[float] | None = None,
        gear_errors: Sequence[float] | None = None,
        defects: Iterable[Any] = (),
        error_in_damping: bool = False,
        geometric: bool = False,
        jump_threshold: float = 0.05,
        jump_width: float = 0.02,
        lateral: Sequence[str | None] = (None, None),
        extra_terms: Iterable[Sequence[Any]] = (),
    ) -> None:
        """Gear mesh: the tooth pairs in contact, each with its own stiffness, error and
        flank contact, as functions of the pinion's simulated angle.

        The deflection along the (transverse, drive-flank) line of action is
        ``δ = r_b1·θ_pinion − r_b2·θ_gear + y_pinion − y_gear`` (m), with y the lateral
        DOFs of ``lateral``. Tooth pair j carries
        ``f_j = k_j(φ)·(δ − e_j − b/2) + c_j(φ)·δ'`` on the drive flank (contact while
        ``δ − e_j > b/2``), the mirror image on the coast flank (``δ − e_j < −b/2``),
        nothing in between, never pulling (the contact ``law`` of
        :meth:`add_clearance`). The mesh force (:meth:`Solution.force`, N) is the sum.

        The mesh phase is ``φ = θ_pinion + phase_offset`` with θ the *simulated* absolute
        pinion angle, so the stiffness follows the teeth when the speed varies. φ = 0 is
        the start of contact of pinion tooth 0 with gear tooth 0; pair n (any integer)
        starts contact at ``φ = n·2π/z_p`` and is pinion tooth ``n mod z_p`` with gear
        tooth ``n mod z_g``.

        Parameters
        ----------
        name, pinion, gear : str
            Element name; the pinion's and gear's rotational DOFs.
        pair : gearcore.gears.GearPair or None
            The geometry: base radii, teeth, face width, backlash at its centre distance
            and, unless ``stiffness`` is given, the ISO 6336 rectangular wave
            (:meth:`GearPair.rectangular_wave`: mean ``c_γα·b``).
        stiffness : gearcore.gears.PairStiffness or None
            One tooth pair's stiffness (N/m) and error (m) over its contact, in pinion
            angle (:func:`gearcore.gears.mesh_table`, :meth:`GearPair.sliced_stiffness`,
            ...). Required without ``pair``; its period must be 2π/z_p.
        base_radii, teeth : (float, float), (int, int)
            Without ``pair``: (r_b1, r_b2) in m and (z_p, z_g).
        face_width : float or None
            m; defaults to the pair's. Needed for ``defects``.
        backlash : float or None
            Total backlash along the line of action, m; ``None``: the pair's
            (:attr:`GearPair.backlash`, 0 at its zero-backlash distance), 0 without pair.
        damping : float
            Mean mesh damping, N s/m, on the DOF velocities (δ'). Pairs share it in
            proportion to their stiffness, so it varies with the mesh stiffness (the
            seed's time-varying mesh damping) and acts only in contact.
        law : str
            ``"elastobacklash"`` (default) or ``"kelvin_voigt"``, per pair.
        phase_offset : float
            rad of pinion angle added to θ_pinion (align meshes of a train).
        pinion_errors, gear_errors : list of float or None
            Per-tooth errors, m (pitch deviations: material missing on that tooth
            delays its contact by e), added to the pairs the tooth is in.
        defects : list of gearcore.gears.ToothDefect
            Localized defects: the damaged pair's stiffness drops by ``width·k_unit``
            (default ``k_unit = k_pair/face_width``: scaled by ``1 − width/b``); a depth
            adds to its error. A pair left below 5 % of k_pair is a ValueError.
        error_in_damping : bool
            False (default): the error enters through the spring only, so a step in it
            is no Dirac force. True: the damping acts on ``δ' − e_j'``.
        geometric : bool
            True (needs ``pair``): the tooth ends from geometry. A pair takes and sheds
            its load where the tooth corners touch, off the line of action (the gear's
            tip corner on the pinion's involute before the nominal start, the pinion's
            tip corner on the gear's involute beyond its tip), with the lever arm that
            gives, its stiffness continued beyond the profile's ends: premature and
            prolonged contact under load come out of the geometry. False: the lumped
            mesh, the stiffness switching at the nominal ends.
        jump_threshold, jump_width : float
            At every mesh phase where the pair stiffness jumps, the jumps of all pairs
            are summed; if that is at least ``jump_threshold`` times the mean mesh
            stiffness (allowing for defects), the phase is an event (CVODE stops and
            restarts there), otherwise each jump is interpolated by a C¹ cubic over
            ``jump_width`` of the mesh period (sliced helical gears: dozens of small
            steps, no events). The rectangular wave's entry and exit are events.
        lateral : (str or None, str or None)
            Translational DOFs of the pinion and gear along the drive line of action
            (positive in the direction of the force the pinion exerts on the gear). The
            coast flank's line of action is the mirror one (2·α_wt apart); with one
            lateral DOF per gear it is approximated by the drive line (the 6-DOF model of
            Abd-elhalim et al.).
        extra_terms : list of (str, float)
            Further translational DOFs of δ with their coefficients (m/m): the
            projection of a gear centre's motion in two directions (a floating shaft on
            a cross slider) onto the drive line of action.

        Notes
        -----
        :meth:`Solution.contact` / :meth:`Solution.mode` of a gear mesh is +1 while some
        pair in the contact zone touches on the drive flank, −1 on the coast flank, 0
        when no pair touches (contact loss); :attr:`Solution.events` lists those changes
        (``impact`` / ``separation``). Pair entries and exits are located and CVODE
        re-initialized there (``stats["reinitializations"]``), but they are not
        contact events.

        Raises
        ------
        ValueError
            If ``pair`` is not a GearPair of two gears, a name is unknown, taken or
            holds control characters, the DOFs are not rotational (``lateral``,
            ``extra_terms``: translational) or not distinct, neither ``pair`` nor
            ``stiffness`` (with ``base_radii`` and ``teeth``) is given, ``teeth`` exceed
            ``max_teeth`` (:mod:`gearcore.limits`), the stiffness period is not 2π/z_p,
            a defect's tooth is not one of its gear's, ``defects`` need a face width or
            leave a pair below 5 % of its stiffness, or a value is negative or not
            finite.

        Examples
        --------
        >>> import gearcore as gc
        >>> deg = gc.units.deg
        >>> pair = gc.gears.GearPair(gc.gears.Gear(20, 3e-3, 20 * deg, 0.02),
        ...                          gc.gears.Gear(31, 3e-3, 20 * deg, 0.02))
        >>> m = gc.Model()
        >>> m.add_inertia("pinion", 2e-4)
        >>> m.add_inertia("gear", 7e-4)
        >>> m.add_gear_mesh("mesh", "pinion", "gear", pair=pair, backlash=1e-4,
        ...                 damping=300.0,
        ...                 defects=[gc.gears.ToothDefect("pinion", 3, 0.004)])
        """
        self.add(
            s.GearMesh(
                name=name,
                pinion=pinion,
                gear=gear,
                pair=pair,
                stiffness=stiffness,
                base_radii=base_radii,
                teeth=teeth,
                face_width=face_width,
                backlash=backlash,
                damping=damping,
                law=law,
                phase_offset=phase_offset,
                pinion_errors=pinion_errors,
                gear_errors=gear_errors,
                defects=defects,
                error_in_damping=error_in_damping,
                geometric=geometric,
                jump_threshold=jump_threshold,
                jump_width=jump_width,
                lateral=lateral,
                extra_terms=extra_terms,
            )
        )

    def add_rack_mesh(
        self,
        name: str,
        gear: str,
        *,
        pair: Any,
        rack: str | None = None,
        carrier: str | None = None,
        normal: str | None = None,
        stiffness: Any = None,
        backlash: float = 0.0,
        damping: float = 0.0,
        law: str = "elastobacklash",
        phase_offset: float = 0.0,
        rack_tooth: int = 0,
        errors: Any = None,
        error_in_damping: bool = False,
        geometric: bool = False,
        jump_threshold: float = 0.05,
        jump_width: float = 0.02,
        extra_terms: Iterable[Sequence[Any]] = (),
    ) -> None:
        """Rack mesh: a gear (rotational DOF) meshing with a straight rack, the tooth pairs
        of :meth:`add_gear_mesh` with the rack's errors along its length.

        The deflection along the (drive-flank) line of action is
        ``δ = r_b θ_gear − cos α (x_rack − x_carrier) + sin α · y_normal`` (m): the rack's
        translation along its length (``rack``, None: a fixed rack), the translation of
        the gear centre along the rack (``carrier``: the housing or a slider, None: a
        fixed centre) and its approach towards the rack (``normal``: a smaller centre
        distance; its effect on the coast flank is approximated by the drive line's, as
        :meth:`add_gear_mesh`'s lateral DOFs). The rolling kinematics ``δ = 0`` give the
        gear centre's position in the rack frame ``ξ = x_carrier − x_rack = −r θ`` (r the
        pitch radius). Pair laws, contact law, damping on δ' (the errors enter through the
        spring only unless ``error_in_damping``) and events are those of
        :meth:`add_gear_mesh`; the mesh phase is ``φ = θ_gear + phase_offset``, period
        2π/z.

        Rack teeth. Pair n meets rack tooth ``j = rack_tooth − n`` (rack teeth are not
        periodic); it passes the pitch point at ``φ = n p + s_P``
        (:attr:`gearcore.gears.GearPair.pitch_point_phase`), where the gear centre is at
        ``ξ = j · pitch``: the contact position is ``ξ(φ) = rack_tooth · pitch − r (φ −
        s_P)``. :func:`gearcore.gears.rack_mesh_phase_offset` gives the offset that puts
        the gear at a chosen ξ.

        Errors (:class:`gearcore.gears.RackErrors`, same pitch as the rack). Pitch errors:
        pair n's error ``cos α · P_j`` (the cumulative tooth position error of its rack
        tooth; constant during the pair's contact, so a per-tooth step arrives with the
        pair). Centre distance: the backlash change ``2 sin α · Δa(ξ(φ))`` at the gear
        centre's position, each of its steps located as an event (the drive flank's
        deflection changes by ``−Δa sin α``, the coast flank's likewise).

        Parameters
        ----------
        name, gear : str
            Element name; the gear's rotational DOF.
        pair : gearcore.gears.GearPair
            The gear with a :class:`gearcore.gears.Rack` (its ISO 6336 stiffness has
            ``1/z_n2 = 0``); ``stiffness`` defaults to its rectangular wave.
        rack, carrier, normal : str or None
            Translational DOFs (see above).
        stiffness : gearcore.gears.PairStiffness or None
            One tooth pair's stiffness (N/m) and error (m) over its contact, in gear
            angle (rad), period 2π/z; None: the pair's rectangular wave. As
            :meth:`add_gear_mesh`.
        backlash : float
            Total backlash along the line of action, m (the rack pair has none of its own).
        damping : float
            Mean mesh damping, N s/m, on the DOF velocities.
        law : str
            ``"elastobacklash"`` (default) or ``"kelvin_voigt"``, per pair
            (:meth:`add_clearance`).
        phase_offset : float
            rad of gear angle added to θ_gear (:func:`gearcore.gears.rack_mesh_phase_offset`).
        rack_tooth : int
            The rack tooth of pair 0.
        errors : gearcore.gears.RackErrors or None
            The rack's pitch and centre-distance errors (m); None: a perfect rack.
        error_in_damping : bool
            As :meth:`add_gear_mesh`: True makes the damping act on ``δ' − e_j'``.
        geometric : bool
            True: the tooth ends from geometry. A pair takes and sheds load where the tooth
            corners touch (the rack's tip corner on the gear's involute before the
            nominal start, the gear's tip corner on the rack's flank beyond its tip: off
            the line of action, with the lever arm that gives), its stiffness continued
            beyond the profile's ends, and every rack tooth carries the centre distance
            at its own position, so only the teeth beyond a joint are offset. False: the
            lumped mesh (the stiffness switching at the nominal ends, the centre distance
            at the gear centre applied to every pair at once).
        jump_threshold, jump_width : float
            As :meth:`add_gear_mesh`: relative size of a stiffness jump (1, of the mean
            mesh stiffness) that is an event, and the fraction of the mesh period (1)
            over which smaller jumps are interpolated.
        extra_terms : list of (str, float)
            Further translational DOFs of δ with their coefficients (m/m).

        Raises
        ------
        ValueError
            If ``pair`` is not a GearPair with a Rack, ``gear`` is not rotational or
            ``rack``/``carrier``/``normal``/``extra_terms`` not translational, the DOFs
            are not distinct, ``errors`` has another pitch or deviated rack teeth
            spanning more than ``max_teeth`` (:mod:`gearcore.limits`), a name holds
            control characters, or a value is negative or not finite.
        """
        self.add(
            s.RackMesh(
                name=name,
                gear=gear,
                pair=pair,
                rack=rack,
                carrier=carrier,
                normal=normal,
                stiffness=stiffness,
                backlash=backlash,
                damping=damping,
                law=law,
                phase_offset=phase_offset,
                rack_tooth=rack_tooth,
                errors=errors,
                error_in_damping=error_in_damping,
                geometric=geometric,
                jump_threshold=jump_threshold,
                jump_width=jump_width,
                extra_terms=extra_terms,
            )
        )

    def rack_mesh_offset(self, element: str, phi: Any) -> Any:
        """The centre-distance backlash change ``2 sin α Δa`` (m) a rack mesh applies at
        mesh phases ``phi`` (rad), as an array.

        Parameters
        ----------
        element : str
            A rack mesh (:meth:`add_rack_mesh`).
        phi : float or array_like
            Mesh phases, rad (the gear angle plus the phase offset); any shape.

        Returns
        -------
        numpy.ndarray
            The backlash change, m, shape of ``phi`` (zeros without centre-distance
            errors).

        Raises
        ------
        ValueError
            If ``element`` is unknown.
        """
        x = np.asarray(phi, dtype=float)
        out = np.asarray(
            self._core.gear_mesh_offset(_checks.name(element, "element"), x.ravel().tolist())
        )
        return out[:, 1].reshape(x.shape) if out.size else np.zeros(x.shape)

    def mesh_pair_clearance(self, element: str, pair: int, s: Any) -> Any:
        """A geometric mesh's extra flank clearance of one tooth pair: the relief ``D(s)``
        of the tooth corner that carries the contact before its entry and beyond the
        pinion's (gear's) tip, plus, on a rack, ``sin α Δa_j`` of its rack tooth
        (``geometric`` of :meth:`add_gear_mesh` and :meth:`add_rack_mesh`), with its first
        two derivatives.

        Parameters
        ----------
        element : str
            A gear or rack mesh.
        pair : int
            The tooth pair n (pinion tooth n mod z; on a rack it meets rack tooth
            ``rack_tooth − n``).
        s : float or array_like
            The pair's local phase, rad of gear angle (0: the nominal start of contact).

        Returns
        -------
        numpy.ndarray
            Shape ``s.shape + (3,)``: the clearance (m) and its derivatives in s (m/rad,
            m/rad²); zeros for a lumped mesh.

        Raises
        ------
        ValueError
            If ``element`` is unknown or ``pair`` is not an integer.
        """
        x = np.asarray(s, dtype=float)
        if isinstance(pair, bool) or not isinstance(pair, (int, np.integer)):
            raise ValueError(f"pair must be an integer (a tooth pair), got {pair!r}")
        n = int(pair)
        out = np.asarray(
            self._core.gear_mesh_pair_clearance(
                _checks.name(element, "element"), n, x.ravel().tolist()
            ),
            dtype=float,
        )
        return out.reshape(x.shape + (3,))

    def gear_mesh_info(self, element: str) -> dict[str, Any]:
        """What the core made of a gear mesh: ``period`` (rad), ``contact_length``
        (rad), ``mean_stiffness`` and ``pair_stiffness`` (N/m), ``slots`` (pairs held),
        ``phase_points`` (events per mesh period, rad in [0, period)) and
        ``bridged_jumps`` (interpolated stiffness jumps per pair).

        Parameters
        ----------
        element : str
            A gear or rack mesh.

        Returns
        -------
        dict[str, Any]
            The entries above.

        Raises
        ------
        ValueError
            If ``element`` is unknown or not a mesh.
        """
        return dict(self._core.gear_mesh_info(_checks.name(element, "element")))

    def gear_mesh_stiffness(self, element: str, phi: Any) -> Any:
        """The mesh stiffness Σ k_j (defects and interpolated jumps included, N/m) of
        gear mesh ``element`` at mesh phases ``phi`` (rad; the pinion angle plus the
        phase offset).

        Parameters
        ----------
        element : str
            A gear or rack mesh.
        phi : float or array_like
            Mesh phases, rad; any shape.

        Returns
        -------
        numpy.ndarray
            The mesh stiffness, N/m, shape of ``phi``.

        Raises
        ------
        ValueError
            If ``element`` is unknown or not a mesh.
        """
        x = np.asarray(phi, dtype=float)
        out = np.asarray(
            self._core.gear_mesh_stiffness(_checks.name(element, "element"), x.ravel().tolist())
        )
        return out.reshape(x.shape)

    # -- loads ------------------------------------------------------------------------
    def add_load(
        self, name: str, dof: str, *, mean: float = 0.0, harmonics: Harmonics = ()
    ) -> None:
        """Torque (N m) or force (N) ``mean + sum(A*cos(omega*t + phase))`` on a free DOF.

        Parameters
        ----------
        name : str
            Load name, unique among DOFs, elements and loads.
        dof : str
            The free DOF the load acts on (rotational: N m; translational: N).
        mean : float
            Mean torque (N m) or force (N) (default 0).
        harmonics : list of (omega, amplitude, phase)
            omega in rad/s, amplitude in N m (N), phase in rad.

        Raises
        ------
        ValueError
            If a name is unknown, taken or holds control characters, ``dof`` is
            prescribed, or a value is not a finite number or a harmonic not a triple.
        """
        self.add(s.Load(name=name, dof=dof, mean=mean, harmonics=harmonics))

    def add_angle_load(
        self,
        name: str,
        dof: str,
        *,
        reference: str | None = None,
        mean: float = 0.0,
        orders: Iterable[Sequence[float]] = (),
    ) -> None:
        """Crank-angle-synchronous torque (N m) or force (N) on a free DOF.

        ``T = mean + sum(A_n*cos(n*theta_ref + phase_n))`` with ``theta_ref`` the
        *absolute* simulated angle of ``reference`` (nominal motion plus deviation,
        including the initial position), not time: when the speed fluctuates or ramps,
        the engine orders follow the crank. After the neutral-rattle paper's engine
        torque ``T_e = T_m + T_p`` (the pre-damper paper), whose two-cylinder
        four-stroke diesel fires at engine order 1 (13.3 Hz at 800 rpm), order 2 also
        present.

        Parameters
        ----------
        name : str
            Load name, unique among DOFs, elements and loads.
        dof : str
            The free DOF the load acts on (rotational: N m; translational: N).
        reference : str or None
            The rotational DOF whose angle (rad) is the crank angle; ``None``: ``dof``
            itself (the flywheel driven by its own crank angle). It may be another free
            DOF or a prescribed one.
        mean : float
            Mean torque ``T_m`` (N m) or force (N).
        orders : list of (order, amplitude, phase)
            ``order`` in cycles per revolution of ``reference`` (> 0; half orders, a
            four-stroke engine's, are allowed), ``amplitude`` in N m (N), ``phase`` in
            rad. With ``reference`` spinning steadily at ``Omega`` from angle 0, an order
            ``n`` is a time harmonic ``(n*Omega, amplitude, phase)`` of :meth:`add_load`.

        Notes
        -----
        The solver's Jacobian carries the load's slope ``dT/dtheta_ref`` (in the column
        of ``reference``'s angle when it is a free DOF). The linearization at rest
        (:func:`gearcore.linearize`, natural frequencies) leaves it out: the slope of
        every order averages to zero over a revolution, so it is a periodic (parametric)
        stiffness, not a constant one, and its value at one crank angle would make the
        stiffness matrix depend on where the crank stands and lose its symmetry when
        ``reference`` is not ``dof``.

        Examples
        --------
        >>> import gearcore as gc
        >>> m = gc.Model()
        >>> m.add_inertia("flywheel", 0.0707)
        >>> m.set_speed("flywheel", 800 * gc.units.rpm)
        >>> m.add_angle_load("engine", "flywheel", mean=0.5,
        ...                  orders=[(1, 21.0, 0.0), (2, 8.0, 0.3)])

        Raises
        ------
        ValueError
            If a name is unknown, taken or holds control characters, ``dof`` is
            prescribed, ``reference`` is not rotational, an order is not positive, or a
            value is not finite.
        """
        self.add(s.AngleLoad(name=name, dof=dof, reference=reference, mean=mean, orders=orders))

    # -- introspection ----------------------------------------------------------------
    @property
    def dofs(self) -> list[str]:
        """Names of all DOFs, in the order they were added."""
        return list(self._core.dof_names)

    @property
    def free_dofs(self) -> list[str]:
        """Names of the DOFs that are states (not prescribed)."""
        return [n for n, p in zip(self._core.dof_names, self._core.prescribed) if not p]

    @property
    def elements(self) -> list[str]:
        """Names of all elements, in the order they were added."""
        return list(self._core.element_names)

    @property
    def loads(self) -> list[str]:
        """Names of all loads, in the order they were added."""
        return list(self._core.load_names)

    def dof_kind(self, dof: str) -> str:
        """``"rotational"`` or ``"translational"``.

        Parameters
        ----------
        dof : str
            A DOF name.

        Returns
        -------
        str
            ``"rotational"`` (:meth:`add_inertia`) or ``"translational"``
            (:meth:`add_mass`).

        Raises
        ------
        ValueError
            If ``dof`` is unknown.
        """
        return self._core.dof_kinds[self._core.dof_index(dof)]

    def element_kind(self, element: str) -> str:
        """The kind of ``element`` as the core names it (e.g. ``"spring"``).

        Parameters
        ----------
        element : str
            An element name.

        Returns
        -------
        str
            The element's kind.

        Raises
        ------
        ValueError
            If ``element`` is unknown.
        """
        return self._core.element_kinds[self._core.element_index(element)]

    def element_dofs(self, element: str) -> tuple[str, str | None]:
        """The two DOFs ``element`` was added between.

        Parameters
        ----------
        element : str
            An element name.

        Returns
        -------
        tuple[str, str or None]
            ``(a, b)`` as given to the ``add_*`` method (``pinion, gear`` of a gear mesh,
            ``gear, rack`` of a rack mesh); None for ground or a fixed rack.

        Raises
        ------
        ValueError
            If ``element`` is unknown.
        """
        self._core.element_index(element)  # raises for an unknown name
        record = self._records[element]
        assert isinstance(record, s.Element)
        return record.dofs

    def nominal_drag_torque(self, dof: str) -> float:
        """The drag torque (N m) on ``dof`` from its drag elements at the nominal speeds
        (every DOF at its set speed): what the rattle criteria divide by.

        Parameters
        ----------
        dof : str
            A DOF name (the loose gear).

        Returns
        -------
        float
            The torque, N m (N on a translational DOF); 0.0 with no drag element on it.

        Raises
        ------
        ValueError
            If ``dof`` is unknown.
        """
        return float(_core.nominal_drag_torque(self._core, dof))

    def contact_effective_mass(self, element: str) -> float:
        """The mass an impact of ``element`` stops along its deflection
        ``delta = sum(arm_i q_i)``: ``1 / sum(arm_d² / m_d)`` over its free DOFs (a
        prescribed DOF is infinitely heavy). ``½ m_eff v²`` is an impact's approach
        kinetic energy, ``m_eff v`` its approach momentum.

        Parameters
        ----------
        element : str
            An element name (a clearance or mesh).

        Returns
        -------
        float
            kg with arms in metres (a gear mesh: the line of action), kg m² with unit
            arms; ``inf`` if every DOF of the element is prescribed.

        Raises
        ------
        ValueError
            If ``element`` is unknown.
        """
        if element not in self.elements:
            raise ValueError(f"unknown element {element!r} (known: {self.elements})")
        return float(_core.contact_effective_mass(self._core, element))

    def inertia(self, dof: str) -> float:
        """Inertia (kg m²) or mass (kg) of ``dof``.

        Parameters
        ----------
        dof : str
            A DOF name.

        Returns
        -------
        float
            kg m² (rotational) or kg (translational).

        Raises
        ------
        ValueError
            If ``dof`` is unknown.
        """
        record = self._records.get(dof) if isinstance(dof, str) else None
        if not isinstance(record, s.Dof):
            raise ValueError(f"unknown DOF {dof!r} (known: {self.dofs})")
        return record.value

    def nominal_speed(self, dof: str) -> float:
        """The speed (rad/s, m/s) of ``dof``'s nominal motion at t = 0.

        Parameters
        ----------
        dof : str
            A DOF name (free or prescribed).

        Returns
        -------
        float
            rad/s or m/s; 0 when never set.

        Raises
        ------
        ValueError
            If ``dof`` is unknown.
        """
        self.dof_kind(dof)  # raises for an unknown name
        return self._dof(dof).speed

    def parameters(self, element: str) -> dict[str, Any]:
        """The keyword parameters ``element`` was added with (SI units), e.g.
        ``{"stiffness": ..., "backlash": ..., "arms": (r_a, r_b), ...}``.

        Parameters
        ----------
        element : str
            An element name.

        Returns
        -------
        dict[str, Any]
            A copy of the keyword arguments, as validated (SI units).

        Raises
        ------
        ValueError
            If ``element`` is unknown.
        """
        record = self._records.get(element) if isinstance(element, str) else None
        if not isinstance(record, s.Element):
            raise ValueError(f"unknown element {element!r} (known: {self.elements})")
        skip = s.identity_fields(record)
        return {
            f.name: getattr(record, f.name)
            for f in dataclasses.fields(record)
            if f.name not in skip
        }

    def __reduce__(self):
        # Pickled as its records, rebuilt (and re-checked by the core) from them: the C++
        # model itself does not pickle (process pools, dask).
        return (Model.from_specs, (self.specs,))

    def to_toml(self, simulation: dict[str, Any] | None = None) -> str:
        """This model as a TOML model file (:mod:`gearcore.io.model_file`), optionally with
        a [simulation] table; :func:`gearcore.load_model` reads it back exactly.

        Parameters
        ----------
        simulation : dict[str, Any] or None
            Settings for the ``[simulation]`` table (keys among
            :data:`gearcore.io.model_file.SIMULATION_KEYS`, SI units); None: none.

        Returns
        -------
        str
            The TOML text.

        Raises
        ------
        ValueError
            If a ``simulation`` key is unknown or a value has no TOML form.
        """
        from gearcore.io.model_writer import toml_of_specs

        return toml_of_specs(self.specs, simulation)

    def copy(self) -> Model:
        """An independent copy (the C++ model is cloned).

        Returns
        -------
        Model
            A model with the same DOFs, elements and loads; changing one leaves the
            other alone.
        """
        other = Model.__new__(Model)
        other._core = self._core.copy()
        other._records = dict(self._records)  # records are frozen: shared, not copied
        return other

    def __repr__(self) -> str:
        n, free = len(self._core.dof_names), self._core.num_free
        head = (
            f"# gearcore.Model: {n} DOFs ({free} free), {len(self._core.element_names)} "
            f"elements, {len(self._core.load_names)} loads"
        )
        lines = [head, "m = gearcore.Model()"]
        for record in self._records.values():
            lines.extend(_source_lines(record))
        return "\n".join(lines)


# -- the executable repr ------------------------------------------------------------------
# Fields written as a pair (a tuple), not as a list of rows.
_PAIRS = frozenset({"arms", "base_radii", "teeth", "lateral"})


def _code(value: Any, pair: bool = False) -> str:
    """Python source for a record's value: rows as lists, pairs as tuples."""
    if isinstance(value, tuple) and not pair:
        return "[" + ", ".join(repr(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k!r}: {_code(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _changed(record: Any, names: Iterable[str]) -> list[tuple[str, Any]]:
    """(field, value) of ``record`` for ``names`` that are required or not at their
    defaults, in the order of ``names``."""
    fields = {f.name: f for f in dataclasses.fields(record)}
    out = []
    for n in names:
        f = fields[n]
        value = getattr(record, n)
        if f.default is dataclasses.MISSING or value != f.default:
            out.append((n, value))
    return out


def _call(method: str, args: Sequence[Any], kw: Iterable[tuple[str, Any]]) -> str:
    parts = [repr(a) for a in args] + [f"{k}={_code(v, k in _PAIRS)}" for k, v in kw]
    return f"m.{method}({', '.join(parts)})"


def _keywords(method: str) -> list[str]:
    """The keyword parameters of a Model method, in its signature's order."""
    sig = inspect.signature(getattr(Model, method))
    return [p.name for p in sig.parameters.values() if p.kind is p.KEYWORD_ONLY]


def _source_lines(record: s.Spec) -> list[str]:
    """The Model calls that make ``record``, as source lines."""
    if isinstance(record, s.Dof):
        field = record.inertia_field
        lines = [_call(f"add_{field}", (record.name, getattr(record, field)), ())]
        if record.prescribed:
            kw: list[tuple[str, Any]] = [("position", record.position), ("speed", record.speed)]
            kw.append(("harmonics", record.harmonics))
            lines.append(_call("prescribe", (record.name,), kw))
        elif record.speed != 0.0 or record.acceleration != 0.0 or record.position != 0.0:
            kw = [("acceleration", record.acceleration), ("position", record.position)]
            lines.append(_call("set_speed", (record.name, record.speed), kw))
        initial = [
            (k, v)
            for k, v in (
                ("position", record.initial_position),
                ("velocity", record.initial_velocity),
            )
            if v is not None
        ]
        if initial:
            lines.append(_call("set_initial", (record.name,), initial))
        return lines
    skip = s.identity_fields(record)
    args = [record.name] + [getattr(record, n) for n in skip[1:]]
    if isinstance(record, s.TwoPoint) and record.b is None:
        args.pop()
    kw = _changed(record, [n for n in _keywords(record.method) if n not in skip])
    return [_call(record.method, args, kw)]
