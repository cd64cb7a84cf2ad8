"""Speed fluctuation per engine order: what a flywheel speed measurement reports.

The peak-to-peak speed fluctuation of an order, ``Δn_pp``, is twice the amplitude of that
order in the speed signal. Orders are counted in the crank angle (cycles per revolution),
so the analysis stays sharp when the speed itself fluctuates: the speed is fitted jointly
at all given orders by least squares over the whole revolutions of the window
(:meth:`gearcore.Recording.harmonic_amplitudes`). A simulation and a measurement go
through the same code path: a :class:`gearcore.Solution` becomes a recording with
:meth:`gearcore.Recording.from_solution`.

For a :class:`gearcore.Recording` the crank angle comes from its shaft reference (tacho
or encoder) when it has one, otherwise from the speed channel itself, integrated in time
(trapezoidal rule): a speed trace is its own angle reference.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from gearcore import _checks, units
from gearcore.results.recording import Recording
from gearcore.results.solution import Solution

__all__ = ["SpeedFluctuation", "speed_fluctuation"]


@dataclasses.dataclass(frozen=True)
class SpeedFluctuation:
    """Peak-to-peak speed fluctuation per crank order, with the mean speed."""

    orders: np.ndarray  #: crank orders, cycles per revolution
    peak_to_peak: np.ndarray  #: Δn_pp per order, rad/s (twice the order's amplitude)
    mean_speed: float  #: mean crank speed over the analysed revolutions, rad/s
    channel: str  #: the speed channel (a DOF name for a simulation)
    source: str  #: "simulation" or the recording's source

    @property
    def peak_to_peak_rpm(self) -> np.ndarray:
        """Δn_pp per order, rpm."""
        return self.peak_to_peak / units.rpm

    def as_dict(self) -> dict[float, float]:
        """``{order: Δn_pp}``, rad/s: a target for the fit.

        Returns
        -------
        dict of float to float
            Order (cycles/rev) -> peak-to-peak speed fluctuation, rad/s.
        """
        return {float(q): float(pp) for q, pp in zip(self.orders, self.peak_to_peak)}


def _orders(orders: Any) -> np.ndarray:
    try:
        values = [float(q) for q in np.atleast_1d(np.asarray(orders, dtype=object))]
    except (TypeError, ValueError):
        raise ValueError(
            f"orders must be positive crank orders, got {_checks.brief(orders)}"
        ) from None
    if not values:
        raise ValueError("orders must name at least one crank order")
    out = np.array([_checks.positive(q, "orders") for q in values])
    if np.unique(out).size != out.size:
        raise ValueError(f"orders must not repeat, got {_checks.brief(orders)}")
    return out


def speed_fluctuation(
    data: Solution | Recording,
    channel: str,
    orders: Sequence[float],
    *,
    reference: str | None = None,
    window: Sequence[float] | None = None,
) -> SpeedFluctuation:
    """Peak-to-peak speed fluctuation ``Δn_pp`` of ``channel`` at crank ``orders``.

    Parameters
    ----------
    data : gearcore.Solution or gearcore.Recording
        A simulation, or a measurement holding a speed channel (rad/s).
    channel : str
        The DOF (simulation) or channel (recording) whose speed is analysed.
    orders : sequence of float
        Crank orders, cycles per revolution (> 0, distinct). Give every strong order:
        they are fitted jointly, and an order left out leaks into the others at varying
        speed.
    reference : str, optional
        Simulation only: the DOF whose angle is the crank angle (default ``channel``).
    window : (float, float), optional
        ``(t_from, t_to)``, s; only its whole revolutions are analysed (default: every
        sample).

    Returns
    -------
    SpeedFluctuation
        Δn_pp per order (rad/s; ``.peak_to_peak_rpm`` in rpm) and the mean speed.

    Raises
    ------
    ValueError
        Naming the argument: ``data`` neither a Solution nor a Recording, an unknown
        DOF or channel, ``reference`` given with a recording, bad orders, a window
        without a whole revolution, a speed channel whose integral does not increase.
    """
    ks = _orders(orders)
    if isinstance(data, Solution):
        ref = channel if reference is None else reference
        for what, name in (("channel", channel), ("reference", ref)):
            if name not in data.dofs:
                raise ValueError(
                    f"{what} {name!r} is not a DOF of the solution (DOFs: {data.dofs})"
                )
        rec = Recording.from_solution(data, [channel], "velocity", angle=ref, window=window)
        source = "simulation"
        window = None
    elif isinstance(data, Recording):
        if reference is not None:
            raise ValueError(
                "reference is for a Solution; a Recording's crank angle is its tacho or "
                "angle channel, or the integral of its speed channel"
            )
        if channel not in data.channels:
            raise ValueError(
                f"channel {channel!r} is not in the recording (channels: {data.channels})"
            )
        rec = data
        if data.tacho is None and data.angle_channel is None:
            rec = _with_integrated_angle(data, channel)
        source = str(data.metadata.get("source", "recording"))
    else:
        raise ValueError(
            f"data must be a gearcore.Solution or gearcore.Recording, got {type(data).__name__}"
        )
    amplitudes = rec.harmonic_amplitudes(channel, orders=list(ks), window=window)
    return SpeedFluctuation(
        orders=ks,
        peak_to_peak=2.0 * np.asarray(amplitudes, dtype=np.float64),
        mean_speed=rec.mean_speed(window=window),
        channel=channel,
        source=source,
    )


def _with_integrated_angle(rec: Recording, channel: str) -> Recording:
    """The recording's channel with its time integral as the encoder angle."""
    speed = rec[channel]
    t = rec.t
    theta = np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))))
    name = f"{channel}.angle"
    while name in rec.channels:
        name += "_"
    if np.any(np.diff(theta) <= 0.0):
        raise ValueError(
            f"channel {channel!r} must be a positive speed (rad/s) to serve as its own angle "
            "reference; give the recording a tacho or angle channel otherwise"
        )
    return Recording(
        {channel: speed, name: theta},
        rec.fs,
        units={channel: rec.units.get(channel, ""), name: "rad"},
        angle=name,
        t0=rec.t0,
        metadata=rec.metadata,
    )
