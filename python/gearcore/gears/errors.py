"""Errors of the meshing teeth: rack pitch and position errors per rack tooth, the mesh
phase offsets that place a pair's contact, and the off-line (corner) contact of a rack
tooth displaced from the line of action.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, TypedDict

import numpy as np

from gearcore.gears._values import _positive, _real, tooth_index
from gearcore.gears.geometry import GearPair, Rack

RACK_PITCH_LIMIT = 0.05


"""Largest accepted |pitch deviation| of one rack tooth and |centre-distance deviation|,
as a fraction of the rack pitch (25.1327 mm: 1.26 mm). Beyond it a rack tooth no longer
meets its nominal gear tooth (the mesh's pairing of teeth would be wrong)."""


RACK_POSITION_LIMIT = 0.1


"""Largest accepted |cumulative tooth position error| as a fraction of the pitch."""


class RackErrors:
    """Manufacturing and installation errors of a straight rack, as functions of the
    position along it (Han et al. 2025, doi:10.59400/sv3284, §3.2).

    Positions ξ are in m along the rack, in the rack's own frame; rack tooth j sits
    nominally at ``ξ_j = j · pitch`` (its drive flank passes the pitch point when the
    gear centre is there). A joint "at tooth j" lies between teeth j − 1 and j, at
    ``(j − ½) · pitch`` (:meth:`joint_position`).

    Pitch errors. Tooth j's pitch deviation ``f_j`` (m) lengthens the pitch from tooth
    j − 1 to tooth j, so every later tooth moves with it: the tooth position error is
    cumulative, ``P_j = Σ_{i ≤ j} f_i`` (:meth:`tooth_position`). Projection: a tooth
    moved by P along the rack moves its flank by ``P cos α`` along the line of action;
    in the mesh deflection ``δ = r_b θ − cos α (x_rack − x_carrier)`` that is the
    tooth's error ``e = +P cos α`` (a tooth moved forward opens the drive flank).

    Centre-distance errors. ``Δa(ξ)`` (m, positive: the rack further from the gear),
    piecewise constant (steps at joints) plus smooth ramps (drifts). Moving the rack
    away by Δa moves each flank of the rack tooth by ``Δa sin α`` along its line of
    action, away from the gear tooth: the drive flank's deflection changes by
    ``−Δa sin α`` and the coast flank's by the same amount the other way, i.e. the
    backlash along the line of action grows by ``2 Δa sin α`` about an unchanged
    centre. The mesh element takes it as a backlash change ``b_o = 2 Δa sin α`` at the
    gear centre's position on the rack (the contact zone is within a pitch of it), and
    the steps as events.

    Build with the ``with_*`` methods (each returns a new object)::

        errs = (gc.gears.RackErrors(25.1327e-3)
                .with_pitch_gap(40, 0.3e-3, spread=(0.5,))
                .with_centre_distance_step(80, 0.2e-3))

    Limits: |f_j| and |Δa| at most :data:`RACK_PITCH_LIMIT` · pitch, |P_j| at most
    :data:`RACK_POSITION_LIMIT` · pitch (ValueError beyond); the mesh also refuses a
    Δa that closes its backlash (``b + 2 Δa sin α < 0``).

    Parameters
    ----------
    pitch : float
        The rack pitch, m (positive; the pair's rack pitch for a mesh).
    pitch_deviations : dict[int, float] or None
        ``{tooth: f_j}``, m; None: none.
    centre_steps : sequence of (position, step)
        Centre-distance steps: from rack position ξ = ``position`` (m) on, Δa grows by
        ``step`` (m).
    centre_drifts : sequence of (start, end, change)
        Smoothstep ramps of Δa by ``change`` (m) from ξ = ``start`` to ``end`` (m,
        ``end > start``).
    history : sequence of str
        Notes of the builder calls that made the object (for display).

    Raises
    ------
    ValueError
        If ``pitch`` is not positive, a tooth index is not an integer, a value is not
        finite, a drift's end does not lie beyond its start, or a limit above is
        exceeded.
    """

    def __init__(
        self,
        pitch: float,
        *,
        pitch_deviations: Any = None,
        centre_steps: Sequence[tuple[float, float]] = (),
        centre_drifts: Sequence[tuple[float, float, float]] = (),
        history: Sequence[str] = (),
    ):
        self.pitch = _positive(pitch, "pitch")
        dev: dict[int, float] = {}
        for j, f in dict(pitch_deviations or {}).items():
            j = tooth_index(j, "pitch_deviations tooth")
            f = _real(f, f"pitch_deviations[{j}]")
            if abs(f) > RACK_PITCH_LIMIT * self.pitch:
                raise ValueError(
                    f"pitch_deviations[{j}] = {f!r} m exceeds the limit "
                    f"{RACK_PITCH_LIMIT} x pitch = {RACK_PITCH_LIMIT * self.pitch!r} m"
                )
            if f != 0.0:
                dev[j] = f
        self.pitch_deviations = dict(sorted(dev.items()))
        cum = np.cumsum(list(self.pitch_deviations.values())) if dev else np.zeros(0)
        if cum.size and np.max(np.abs(cum)) > RACK_POSITION_LIMIT * self.pitch:
            raise ValueError(
                f"the cumulative tooth position error reaches {float(np.max(np.abs(cum)))!r} m, "
                f"beyond the limit {RACK_POSITION_LIMIT} x pitch = "
                f"{RACK_POSITION_LIMIT * self.pitch!r} m"
            )
        steps = []
        for k, row in enumerate(centre_steps):
            pos, step = (_real(v, f"centre_steps[{k}]") for v in row)
            steps.append((pos, step))
        drifts = []
        for k, drift in enumerate(centre_drifts):
            a, b, change = (_real(v, f"centre_drifts[{k}]") for v in drift)
            if not b > a:
                raise ValueError(
                    f"centre_drifts[{k}]: the end {b!r} m must lie beyond the start {a!r} m"
                )
            drifts.append((a, b, change))
        self.centre_steps = tuple(steps)
        self.centre_drifts = tuple(drifts)
        self.history = tuple(history)
        worst = sum(abs(s) for _, s in steps) + sum(abs(c) for *_, c in drifts)
        if worst > RACK_PITCH_LIMIT * self.pitch:
            raise ValueError(
                f"the centre-distance deviation can reach {worst!r} m, beyond the limit "
                f"{RACK_PITCH_LIMIT} x pitch = {RACK_PITCH_LIMIT * self.pitch!r} m"
            )

    def _with(self, note: str, **changes: Any) -> RackErrors:
        kw: dict[str, Any] = {
            "pitch_deviations": self.pitch_deviations,
            "centre_steps": self.centre_steps,
            "centre_drifts": self.centre_drifts,
        }
        kw.update(changes)
        return RackErrors(self.pitch, history=self.history + (note,), **kw)

    # -- builders --------------------------------------------------------------------
    def with_pitch_deviations(self, deviations: Any) -> RackErrors:
        """Add per-tooth pitch deviations ``{tooth: f_j}`` (m).

        Parameters
        ----------
        deviations : dict[int, float]
            ``{tooth: f_j}``, m, added to any deviation the tooth already has.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If a tooth is not an integer, a deviation is not finite, or a limit of
            :class:`RackErrors` is exceeded.
        """
        out = dict(self.pitch_deviations)
        for j, f in dict(deviations).items():
            j = tooth_index(j, "tooth")
            out[j] = out.get(j, 0.0) + _real(f, f"deviations[{j}]")
        return self._with(f"pitch_deviations({len(dict(deviations))} teeth)", pitch_deviations=out)

    def with_pitch_gap(self, tooth: int, gap: float, spread: Sequence[float] = ()) -> RackErrors:
        """A gap (m, > 0 opens) at the joint before ``tooth``: that tooth's pitch grows by
        ``gap``; ``spread[k]`` (fractions) adds ``spread[k] · gap`` to the pitches k + 1
        teeth on each side (wear spreading the gap to the neighbours, seed §3.2.2).

        Parameters
        ----------
        tooth : int
            The rack tooth after the joint.
        gap : float
            The gap, m (positive opens the joint).
        spread : sequence of float
            Fractions (1) of ``gap`` added to the pitches of the k + 1-th teeth on each
            side; empty: none.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If ``tooth`` is not an integer, a value is not finite, or a limit of
            :class:`RackErrors` is exceeded.
        """
        j = tooth_index(tooth, "tooth")
        g = _real(gap, "gap")
        dev = {j: g}
        for k, frac in enumerate(spread):
            fr = _real(frac, f"spread[{k}]")
            for t in (j - k - 1, j + k + 1):
                dev[t] = dev.get(t, 0.0) + fr * g
        return self.with_pitch_deviations(dev)._rename(
            f"pitch_gap(tooth={j}, gap={g!r}, spread={tuple(spread)!r})"
        )

    def with_random_pitch(
        self, first_tooth: int, count: int, amplitude: float, seed: int
    ) -> RackErrors:
        """Random pitch micro-variation on teeth ``first_tooth .. first_tooth+count−1``:
        deviations uniform in [−amplitude, amplitude] (m) from
        ``numpy.random.default_rng(seed)`` (the same seed, the same rack).

        Parameters
        ----------
        first_tooth : int
            The first rack tooth varied.
        count : int
            How many consecutive teeth (positive).
        amplitude : float
            Largest |deviation|, m (non-negative).
        seed : int
            Seed of the random generator.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If a tooth, ``count`` or ``seed`` is not an integer, ``count`` is not
            positive, ``amplitude`` is negative or not finite, or a limit of
            :class:`RackErrors` is exceeded.
        """
        j0 = tooth_index(first_tooth, "first_tooth")
        n = tooth_index(count, "count")
        if n < 1:
            raise ValueError(f"count must be positive, got {count!r}")
        a = _real(amplitude, "amplitude")
        if a < 0:
            raise ValueError(f"amplitude must be non-negative, got {amplitude!r}")
        seed = tooth_index(seed, "seed")
        values = np.random.default_rng(seed).uniform(-a, a, n)
        out = self.with_pitch_deviations({j0 + i: float(v) for i, v in enumerate(values)})
        return out._rename(
            f"random_pitch(first_tooth={j0}, count={n}, amplitude={a!r}, seed={seed})"
        )

    def with_centre_distance_step(self, tooth: int, step: float) -> RackErrors:
        """The rack beyond the joint before ``tooth`` sits ``step`` (m) further from the
        gear (a misaligned splice, seed §3.2.1).

        Parameters
        ----------
        tooth : int
            The rack tooth after the joint.
        step : float
            The centre-distance step, m (positive: further from the gear).

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If ``tooth`` is not an integer, ``step`` is not finite, or the
            centre-distance limit of :class:`RackErrors` is exceeded.
        """
        j = tooth_index(tooth, "tooth")
        st = _real(step, "step")
        return self._with(
            f"centre_distance_step(tooth={j}, step={st!r})",
            centre_steps=self.centre_steps + ((self.joint_position(j), st),),
        )

    def with_centre_distance_drift(
        self, first_tooth: int, last_tooth: int, change: float
    ) -> RackErrors:
        """A gradual centre-distance change of ``change`` (m) from tooth ``first_tooth`` to
        ``last_tooth`` (a smoothstep ramp, C¹, staying at ``change`` beyond: bending or
        a sloping mounting surface, seed §3.2.1).

        Parameters
        ----------
        first_tooth, last_tooth : int
            The ramp runs from ξ = ``first_tooth · pitch`` to ``last_tooth · pitch``
            (m); ``last_tooth > first_tooth``.
        change : float
            The centre-distance change over the ramp, m.

        Returns
        -------
        RackErrors
            A new object.

        Raises
        ------
        ValueError
            If a tooth is not an integer, ``last_tooth`` does not exceed
            ``first_tooth``, ``change`` is not finite, or the centre-distance limit of
            :class:`RackErrors` is exceeded.
        """
        a, b = tooth_index(first_tooth, "first_tooth"), tooth_index(last_tooth, "last_tooth")
        if not b > a:
            raise ValueError(
                f"last_tooth must exceed first_tooth, got {first_tooth!r}, {last_tooth!r}"
            )
        c = _real(change, "change")
        return self._with(
            f"centre_distance_drift({a}, {b}, {c!r})",
            centre_drifts=self.centre_drifts + ((a * self.pitch, b * self.pitch, c),),
        )

    def _rename(self, note: str) -> RackErrors:
        out = RackErrors(
            self.pitch,
            pitch_deviations=self.pitch_deviations,
            centre_steps=self.centre_steps,
            centre_drifts=self.centre_drifts,
            history=self.history[:-1] + (note,),
        )
        return out

    # -- evaluation ------------------------------------------------------------------
    def joint_position(self, tooth: int) -> float:
        """Position of the joint before ``tooth``: ``(tooth − ½) · pitch``, m.

        Parameters
        ----------
        tooth : int
            A rack tooth index.

        Returns
        -------
        float
            ξ of the joint, m.

        Raises
        ------
        ValueError
            If ``tooth`` is not an integer.
        """
        return (tooth_index(tooth, "tooth") - 0.5) * self.pitch

    def tooth_position(self, teeth: Any) -> np.ndarray:
        """Cumulative position error ``P_j`` (m) of rack teeth ``teeth``.

        Parameters
        ----------
        teeth : int or array_like of int
            Rack tooth indices; any shape.

        Returns
        -------
        numpy.ndarray
            ``P_j``, m, shape of ``teeth``.
        """
        j = np.asarray(teeth)
        if not self.pitch_deviations:
            return np.zeros(j.shape)
        idx = np.array(list(self.pitch_deviations), dtype=float)
        cum = np.cumsum(list(self.pitch_deviations.values()))
        k = np.searchsorted(idx, j, side="right") - 1
        return np.where(k >= 0, cum[np.clip(k, 0, None)], 0.0)

    def centre_distance(self, xi: Any) -> np.ndarray:
        """Centre-distance deviation ``Δa(ξ)`` (m) at rack positions ξ (m); a step
        counts from its joint on (``ξ ≥ joint``).

        Parameters
        ----------
        xi : float or array_like
            Positions along the rack, m; any shape.

        Returns
        -------
        numpy.ndarray
            Δa, m, shape of ``xi``.
        """
        x = np.asarray(xi, dtype=float)
        out = np.zeros(x.shape)
        for pos, step in self.centre_steps:
            out = out + np.where(x >= pos, step, 0.0)
        for a, b, c in self.centre_drifts:
            u = np.clip((x - a) / (b - a), 0.0, 1.0)
            out = out + c * u * u * (3.0 - 2.0 * u)
        return out

    def centre_knots(self) -> list[float]:
        """Positions (m) where Δa changes form: the steps and the drifts' ends.

        Returns
        -------
        list of float
            The positions, m, sorted, without repeats.
        """
        pts = [p for p, _ in self.centre_steps] + [
            v for a, b, _ in self.centre_drifts for v in (a, b)
        ]
        return sorted(set(pts))

    @property
    def deviated_teeth(self) -> tuple[int, int] | None:
        """(first, last) tooth with a pitch deviation, or None."""
        if not self.pitch_deviations:
            return None
        keys = list(self.pitch_deviations)
        return keys[0], keys[-1]

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, RackErrors)
            and self.pitch == other.pitch
            and self.pitch_deviations == other.pitch_deviations
            and self.centre_steps == other.centre_steps
            and self.centre_drifts == other.centre_drifts
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"gearcore.gears.RackErrors({self.pitch!r}, pitch_deviations="
            f"{self.pitch_deviations!r}, centre_steps={self.centre_steps!r}, "
            f"centre_drifts={self.centre_drifts!r})"
        )

    def plot(self, teeth: Sequence[int] | None = None, ax: Any = None):
        """Tooth position error P_j and centre-distance deviation Δa (µm) along the rack
        (m); returns the figure.

        Parameters
        ----------
        teeth : (int, int) or None
            First and last rack tooth shown; None: five teeth beyond the deviated teeth
            and the centre-distance knots.
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None: a new figure.

        Returns
        -------
        matplotlib.figure.Figure
            The figure of ``ax``.
        """
        from gearcore.plotting.gears import plot_rack_errors

        return plot_rack_errors(self, teeth, ax=ax)


def rack_mesh_phase_offset(
    pair: GearPair, gear_angle: float, carrier_position: float, rack_tooth: int = 0
) -> float:
    """The ``phase_offset`` (rad) of a rack mesh such that rack tooth ``rack_tooth`` is
    pair 0's: with the gear at absolute angle ``gear_angle`` (rad) and its centre at
    ``carrier_position`` (m) in the rack's frame (ξ, :class:`RackErrors`), the mesh phase
    must satisfy ``ξ = rack_tooth · pitch − r (φ − s_P)`` (the rolling kinematics of
    :meth:`gearcore.Model.add_rack_mesh`), so ``φ = s_P + (rack_tooth · pitch − ξ)/r``
    and the offset is ``φ − gear_angle``.

    Parameters
    ----------
    pair : GearPair
        A gear with a :class:`Rack`.
    gear_angle : float
        The gear's absolute angle, rad.
    carrier_position : float
        The gear centre's position ξ in the rack's frame, m.
    rack_tooth : int
        The rack tooth that is pair 0's (default 0).

    Returns
    -------
    float
        The phase offset, rad of gear angle.

    Raises
    ------
    ValueError
        If ``pair`` is not a GearPair with a rack, ``rack_tooth`` is not an integer, or
        an angle or position is not finite.
    """
    if not isinstance(pair, GearPair) or not isinstance(pair.gear, Rack):
        raise ValueError(f"pair must be a gearcore.gears.GearPair with a rack, got {pair!r}")
    r = pair.pinion.pitch_radius
    phi = (
        pair.pitch_point_phase
        + (
            tooth_index(rack_tooth, "rack_tooth") * pair.gear.pitch
            - _real(carrier_position, "carrier_position")
        )
        / r
    )
    return phi - _real(gear_angle, "gear_angle")


def gear_mesh_phase_offset(
    pair: GearPair, line_angle: float, tooth0_angle: float, sense: int = 1
) -> float:
    """The ``phase_offset`` (rad) of a gear mesh from the pinion's angular position.

    At pinion angle θ = 0 the centreline of the pinion's tooth 0 points at physical angle
    ``tooth0_angle`` (rad), at ``tooth0_angle + sense·θ`` later (``sense`` +1 if the
    pinion's positive rotation is counter-clockwise, −1 otherwise); the line of centres
    from pinion to gear points at ``line_angle``. Pair 0 passes the pitch point (local
    phase s_P, :attr:`GearPair.pitch_point_phase`) when tooth 0's leading (drive) flank,
    ``τ = s_w1/(2 r_w1)`` ahead of its centreline, lies on the line of centres: at
    ``θ* = sense·(line_angle − tooth0_angle) − τ``. The offset makes
    ``φ = θ + offset = s_P`` there, reduced into [0, 2π).

    Parameters
    ----------
    pair : GearPair
        A pair of two gears.
    line_angle : float
        Physical angle of the line of centres from pinion to gear, rad.
    tooth0_angle : float
        Physical angle of the centreline of pinion tooth 0 at θ = 0, rad.
    sense : int
        +1 if the pinion's positive rotation is counter-clockwise, −1 otherwise.

    Returns
    -------
    float
        The phase offset, rad of pinion angle, in [0, 2π).

    Raises
    ------
    ValueError
        If ``pair`` is not a GearPair of two gears, ``sense`` is not ±1, or an angle is
        not finite.
    """
    if not isinstance(pair, GearPair) or pair.is_rack:
        raise ValueError(f"pair must be a gearcore.gears.GearPair of two gears, got {pair!r}")
    if sense not in (1, -1):
        raise ValueError(f"sense must be +1 or -1, got {sense!r}")
    tau = pair.working_tooth_half_angle(0)
    theta = sense * (_real(line_angle, "line_angle") - _real(tooth0_angle, "tooth0_angle")) - tau
    return float(np.mod(pair.pitch_point_phase - theta, 2.0 * math.pi))


class _OfflineContact(TypedDict):
    """What :func:`offline_contact` returns (for the type checker)."""

    P: tuple[float, float]
    N1: tuple[float, float]
    radius_P: float
    engagement_angle: float
    normal_angle: float
    delta_v: float
    roll_length: float
    rotation_early: float


def offline_contact(pair: GearPair, shift: float, speed: float = 1.0) -> _OfflineContact:
    """Premature (off-line) contact of a gear driving a rack whose tooth is ``shift`` (m,
    > 0) ahead of its place, towards the incoming gear tooth (a pitch error; the seed's
    Fig. 2 and Eqs. 3–5, whose points are defined only in the figure: derived here).

    Frame: gear centre O at the origin, rotating counter-clockwise at ω = speed / r
    (r the pitch radius), the rack below moving at ``speed`` along +x; the drive line
    of action through the pitch point (0, −r) along n = (cos α, −sin α), tangent to the
    base circle at Q0 = r_b (−sin α, −cos α); the rack's tip line ``y_t = −r + (h_a −
    x_1) m``. Nominal contact starts at N1, where the tip line crosses the line of
    action. The gear's drive flank at rotation ψ is ``F(σ, ψ) = R(ψ − σ/r_b)(Q0 + σ n)``
    (σ the roll length; on the line of action when ψ = σ/r_b). The rack tooth's tip
    corner, shifted by ``shift`` against its travel, meets the flank at P on the tip line
    before N1: solved for (σ, ψ) from ``F(σ, ψ) = (x_N1 − shift + r (ψ − ψ_N1), y_t)``.

    Returns (SI units): ``P`` (x, y), ``N1`` (x, y), ``radius_P`` = |OP|;
    ``engagement_angle`` γ = π − atan(OK/KP) − asin(OQ/OP) (Eq. 3: K the foot of O on
    the tip line, Q the tangency point of P's flank normal on the base circle),
    ``normal_angle``, the same angle from the vectors (between the tip line's +x
    direction and the flank normal at P, the check of Eq. 3; both α at N1); ``delta_v``, the normal
    impact velocity ``n_P · (ω × OP − v_rack)`` (m/s; zero at N1, where the action is
    conjugate: the difference of Eq. 4's normal velocities at P and N1).

    Parameters
    ----------
    pair : GearPair
        A gear with a :class:`Rack`.
    shift : float
        How far the rack tooth is ahead of its place, m, in [0, :data:`RACK_PITCH_LIMIT`
        · pitch].
    speed : float
        Rack speed, m/s (positive; default 1); only ``delta_v`` depends on it, in
        proportion.

    Returns
    -------
    dict[str, float]
        ``P``, ``N1`` ((x, y), m), ``radius_P`` (m), ``engagement_angle`` and
        ``normal_angle`` (rad), ``delta_v`` (m/s) as above, plus ``roll_length`` (σ at
        P, m) and ``rotation_early`` (``ψ_N1 − ψ_P``, rad: how much earlier than
        nominal the gear meets the tooth).

    Raises
    ------
    ValueError
        If ``pair`` is not a GearPair with a rack, ``shift`` is outside its range,
        ``speed`` is not positive, or no contact point is found.
    """
    from scipy.optimize import fsolve

    if not isinstance(pair, GearPair) or not isinstance(pair.gear, Rack):
        raise ValueError(f"pair must be a gearcore.gears.GearPair with a rack, got {pair!r}")
    d = _real(shift, "shift")
    if not 0.0 <= d <= RACK_PITCH_LIMIT * pair.gear.pitch:
        raise ValueError(f"shift must lie in [0, {RACK_PITCH_LIMIT} x pitch], got {shift!r}")
    v = _positive(speed, "speed")
    g = pair.pinion
    a = g.transverse_pressure_angle
    r, rb = g.pitch_radius, g.base_radius
    w = v / r
    n = np.array([math.cos(a), -math.sin(a)])
    q0 = rb * np.array([-math.sin(a), -math.cos(a)])
    y_t = -r + (pair.gear.addendum - g.profile_shift) * g.module
    s_n1 = -(pair.gear.addendum - g.profile_shift) * g.module / math.sin(a)
    n1 = np.array([0.0, -r]) + s_n1 * n
    sig_n1 = s_n1 + r * math.sin(a)
    psi_n1 = sig_n1 / rb

    def rot(t: float) -> np.ndarray:
        return np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])

    def flank(sig: float, psi: float) -> np.ndarray:
        return rot(psi - sig / rb) @ (q0 + sig * n)

    def eqs(z: np.ndarray) -> np.ndarray:
        sig, psi = z
        corner = np.array([n1[0] - d + r * (psi - psi_n1), y_t])
        return flank(sig, psi) - corner

    guess = np.array([sig_n1, psi_n1 - d / r])
    sol, _, ok, msg = fsolve(eqs, guess, full_output=True, xtol=1e-14)
    if ok != 1 or np.max(np.abs(eqs(sol))) > 1e-12 * r:
        raise ValueError(f"offline_contact: no contact point found for shift {shift!r} m ({msg})")
    sig, psi = (float(x) for x in sol)
    p = flank(sig, psi)
    n_p = rot(psi - sig / rb) @ n
    v_gear = w * np.array([-p[1], p[0]])
    dv = float(n_p @ (v_gear - np.array([v, 0.0])))
    rho = float(np.hypot(*p))
    gamma = math.pi - math.atan2(abs(y_t), abs(p[0])) - math.asin(rb / rho)
    normal_angle = math.acos(float(np.clip(n_p[0], -1.0, 1.0)))
    return {
        "P": (float(p[0]), float(p[1])),
        "N1": (float(n1[0]), float(n1[1])),
        "radius_P": rho,
        "engagement_angle": gamma,
        "normal_angle": normal_angle,
        "delta_v": dv,
        "roll_length": sig,
        "rotation_early": psi_n1 - psi,
    }
