"""Explicit unit helpers: multiply by a constant to get SI, divide to leave it.

gearcore works in SI units inside (rad, rad/s, m, kg m^2, N m, N m/rad). Engineers
quote degrees, rpm and N m/deg; these constants make the conversion visible::

    k = 0.2 * gc.units.nm_per_deg      # N m/rad
    omega = 800 * gc.units.rpm         # rad/s
    backlash = 0.18 * gc.units.deg     # rad
    p = 65 * gc.units.bar              # Pa
"""

from __future__ import annotations

import math

deg: float = math.pi / 180.0
"""One degree in radians."""

rpm: float = 2.0 * math.pi / 60.0
"""One revolution per minute in rad/s."""

hz: float = 2.0 * math.pi
"""One hertz as an angular frequency in rad/s."""

nm_per_deg: float = 180.0 / math.pi
"""One N m/deg in N m/rad."""

mm: float = 1e-3
"""One millimetre in metres."""

um: float = 1e-6
"""One micrometre in metres."""

bar: float = 1e5
"""One bar in pascals."""


def to_deg(rad: float) -> float:
    """Convert radians to degrees.

    Parameters
    ----------
    rad : float or numpy.ndarray
        Angle, rad.

    Returns
    -------
    float or numpy.ndarray
        The angle, deg, same shape as ``rad``.
    """
    return rad / deg


def to_rpm(rad_per_s: float) -> float:
    """Convert rad/s to rpm.

    Parameters
    ----------
    rad_per_s : float or numpy.ndarray
        Angular speed, rad/s.

    Returns
    -------
    float or numpy.ndarray
        The speed, rpm, same shape as ``rad_per_s``.
    """
    return rad_per_s / rpm


def to_nm_per_deg(nm_per_rad: float) -> float:
    """Convert N m/rad to N m/deg.

    Parameters
    ----------
    nm_per_rad : float or numpy.ndarray
        Torsional stiffness, N m/rad.

    Returns
    -------
    float or numpy.ndarray
        The stiffness, N m/deg, same shape as ``nm_per_rad``.
    """
    return nm_per_rad / nm_per_deg
