"""Slider-crank kinematics of one cylinder, exact in the connecting-rod ratio.

The crank angle ``theta`` (rad) is measured from the cylinder's top dead centre (TDC) in
the direction of rotation. With crank radius ``r``, connecting-rod length ``l`` and rod
ratio ``lambda = r / l``, the piston's travel from TDC is

    s(theta) = r (1 - cos theta) + l (1 - sqrt(1 - lambda² sin² theta)),

and its derivatives in crank angle (at constant speed, piston velocity ``omega s'`` and
acceleration ``omega² s''``) are

    s'(theta)  = r sin theta (1 + lambda cos theta / R),
    s''(theta) = r (cos theta + lambda (cos 2 theta + lambda² sin⁴ theta) / R³),

``R = sqrt(1 - lambda² sin² theta)``. The usual truncated series (``s' ≈ r (sin theta +
lambda/2 sin 2 theta)``, Heywood, *Internal Combustion Engine Fundamentals*, 1988,
eq. 2.5; Den Hartog, *Mechanical Vibrations*, 1956, §5.5) is its first terms in lambda;
gearcore uses the exact forms, so every harmonic order is present.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from gearcore import _checks

__all__ = ["SliderCrank"]


@dataclasses.dataclass(frozen=True)
class SliderCrank:
    """One cylinder's crank train: bore, stroke, connecting rod, reciprocating mass.

    Parameters
    ----------
    bore : float
        Cylinder bore, m (> 0); give mm as ``86 * gc.units.mm``.
    stroke : float
        Piston stroke, m (> 0): twice the crank radius.
    rod_length : float
        Connecting-rod length between the pin centres, m (> stroke / 2).
    reciprocating_mass : float, default 0
        Mass moving with the piston, kg (>= 0): piston, rings, pin and the share of the
        connecting rod assigned to the small end.
    compression_ratio : float or None, default None
        Geometric compression ratio ``(V_c + V_d) / V_c`` (> 1); needed only for the
        cylinder volume (:meth:`volume`, the parametric pressure model).

    Raises
    ------
    ValueError
        Naming the argument: a length that is not positive and finite, a rod not longer
        than the crank radius, a negative mass, a compression ratio not above 1.
    """

    bore: float
    stroke: float
    rod_length: float
    reciprocating_mass: float = 0.0
    compression_ratio: float | None = None

    def __post_init__(self) -> None:
        for name in ("bore", "stroke", "rod_length"):
            object.__setattr__(self, name, _checks.positive(getattr(self, name), name))
        if self.rod_length <= 0.5 * self.stroke:
            raise ValueError(
                f"rod_length must exceed the crank radius stroke/2 = {0.5 * self.stroke!r} m, "
                f"got {self.rod_length!r}"
            )
        mass = _checks.real(self.reciprocating_mass, "reciprocating_mass")
        if not (math.isfinite(mass) and mass >= 0.0):
            raise ValueError(
                f"reciprocating_mass must be a finite mass >= 0 kg, got {self.reciprocating_mass!r}"
            )
        object.__setattr__(self, "reciprocating_mass", mass)
        if self.compression_ratio is not None:
            ratio = _checks.real(self.compression_ratio, "compression_ratio")
            if not (math.isfinite(ratio) and ratio > 1.0):
                raise ValueError(
                    f"compression_ratio must be a finite number > 1, got {self.compression_ratio!r}"
                )
            object.__setattr__(self, "compression_ratio", ratio)

    # -- geometry -------------------------------------------------------------------------
    @property
    def crank_radius(self) -> float:
        """Crank radius ``r = stroke / 2``, m."""
        return 0.5 * self.stroke

    @property
    def rod_ratio(self) -> float:
        """Connecting-rod ratio ``lambda = r / l``, dimensionless (0 < lambda < 1)."""
        return self.crank_radius / self.rod_length

    @property
    def piston_area(self) -> float:
        """Piston crown area ``pi bore² / 4``, m²."""
        return 0.25 * math.pi * self.bore**2

    @property
    def displacement(self) -> float:
        """Swept volume ``V_d = piston_area * stroke``, m³."""
        return self.piston_area * self.stroke

    @property
    def clearance_volume(self) -> float:
        """Clearance volume at TDC ``V_c = V_d / (compression_ratio - 1)``, m³.

        Raises
        ------
        ValueError
            If the crank has no ``compression_ratio``.
        """
        if self.compression_ratio is None:
            raise ValueError("this SliderCrank has no compression_ratio (needed for volumes)")
        return self.displacement / (self.compression_ratio - 1.0)

    # -- kinematics -----------------------------------------------------------------------
    def _root(self, theta: np.ndarray) -> np.ndarray:
        lam = self.rod_ratio
        return np.sqrt(1.0 - (lam * np.sin(theta)) ** 2)

    def piston_position(self, theta: Any) -> np.ndarray:
        """Piston travel from TDC ``s(theta)``, m (exact).

        Parameters
        ----------
        theta : float or array_like
            Crank angle from this cylinder's TDC, rad.

        Returns
        -------
        numpy.ndarray
            ``s``, m, 0 at TDC and ``stroke`` at BDC, the shape of ``theta``.
        """
        th = _angles(theta)
        r, l_rod = self.crank_radius, self.rod_length
        return r * (1.0 - np.cos(th)) + l_rod * (1.0 - self._root(th))

    def velocity_ratio(self, theta: Any) -> np.ndarray:
        """``ds/dtheta``, m/rad (exact): piston velocity per crank speed, and the lever arm
        turning a piston force into crank torque (virtual work: ``T = F ds/dtheta``).

        Parameters
        ----------
        theta : float or array_like
            Crank angle from this cylinder's TDC, rad.

        Returns
        -------
        numpy.ndarray
            ``s'(theta)``, m/rad, the shape of ``theta``.
        """
        th = _angles(theta)
        lam = self.rod_ratio
        return self.crank_radius * np.sin(th) * (1.0 + lam * np.cos(th) / self._root(th))

    def acceleration_ratio(self, theta: Any) -> np.ndarray:
        """``d²s/dtheta²``, m/rad² (exact): piston acceleration per crank speed squared at
        constant speed.

        Parameters
        ----------
        theta : float or array_like
            Crank angle from this cylinder's TDC, rad.

        Returns
        -------
        numpy.ndarray
            ``s''(theta)``, m/rad², the shape of ``theta``.
        """
        th = _angles(theta)
        lam = self.rod_ratio
        root = self._root(th)
        return self.crank_radius * (
            np.cos(th) + lam * (np.cos(2.0 * th) + lam**2 * np.sin(th) ** 4) / root**3
        )

    def volume(self, theta: Any) -> np.ndarray:
        """Cylinder volume ``V_c + piston_area * s(theta)``, m³.

        Parameters
        ----------
        theta : float or array_like
            Crank angle from this cylinder's TDC, rad.

        Returns
        -------
        numpy.ndarray
            Volume, m³, the shape of ``theta``.

        Raises
        ------
        ValueError
            If the crank has no ``compression_ratio``.
        """
        return self.clearance_volume + self.piston_area * self.piston_position(theta)

    def inertia_torque(self, theta: Any, speed: float) -> np.ndarray:
        """Crank torque of the reciprocating mass at constant crank speed, N m.

        ``T_i = -m omega² s'(theta) s''(theta)``: the inertia force ``-m omega² s''`` on
        the piston through the lever ``s'`` (Den Hartog 1956, §5.5, exact in lambda here).
        It averages to zero over a revolution. The mass's varying share of the crank's
        inertia (``m s'²``) is not part of it.

        Parameters
        ----------
        theta : float or array_like
            Crank angle from this cylinder's TDC, rad.
        speed : float
            Crank speed, rad/s (> 0); give rpm as ``800 * gc.units.rpm``.

        Returns
        -------
        numpy.ndarray
            Torque on the crank, N m (positive drives it), the shape of ``theta``.
        """
        omega = _checks.positive(speed, "speed")
        th = _angles(theta)
        return (
            -self.reciprocating_mass
            * omega**2
            * self.velocity_ratio(th)
            * self.acceleration_ratio(th)
        )


def _angles(theta: Any) -> np.ndarray:
    try:
        th = np.asarray(theta, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"theta must be crank angles in rad, got {_checks.brief(theta)}") from None
    if not np.all(np.isfinite(th)):
        raise ValueError(f"theta must be finite, got {_checks.brief(theta)}")
    return th
