"""Engine excitation tied to what is measured (issue #24).

- :mod:`~gearcore.excitation.crank`: exact slider-crank kinematics of one cylinder;
- :mod:`~gearcore.excitation.pressure`: cylinder pressure over 720°, measured
  (:class:`PressureTrace`) or parametric (:func:`wiebe_cycle`);
- :mod:`~gearcore.excitation.harmonics`: the FFT over one 720° cycle into half orders, in
  the convention of :meth:`gearcore.Model.add_angle_load`;
- :mod:`~gearcore.excitation.engine`: the crank torque of an N-cylinder four-stroke from
  gas pressure and reciprocating inertia;
- :mod:`~gearcore.excitation.speed`: speed fluctuation Δn_pp per order of a simulation or
  a recording;
- :mod:`~gearcore.excitation.fit`: order torques fitted to a target or measured Δn_pp.

SI units throughout (rad, rad/s, Pa, m, kg, N m); convert at the edge with
:mod:`gearcore.units` (``gc.units.deg``, ``gc.units.rpm``, ``gc.units.bar``,
``gc.units.mm``). Every public name is available here: ``gc.excitation.engine_torque``.
"""

from gearcore.excitation import crank, engine, fit, harmonics, pressure, speed
from gearcore.excitation.crank import SliderCrank
from gearcore.excitation.engine import Engine, EngineTorque, engine_torque
from gearcore.excitation.fit import (
    SpeedFit,
    fit_speed_fluctuation,
    fit_speed_fluctuations,
    fit_speed_recording,
    linear_amplitudes,
)
from gearcore.excitation.harmonics import CrankHarmonics, crank_harmonics, cycle_angles
from gearcore.excitation.pressure import PressureTrace, wiebe_burned_fraction, wiebe_cycle
from gearcore.excitation.speed import SpeedFluctuation, speed_fluctuation

__all__ = [
    "CrankHarmonics",
    "Engine",
    "EngineTorque",
    "PressureTrace",
    "SliderCrank",
    "SpeedFit",
    "SpeedFluctuation",
    "crank",
    "crank_harmonics",
    "cycle_angles",
    "engine",
    "engine_torque",
    "fit",
    "fit_speed_fluctuation",
    "fit_speed_fluctuations",
    "fit_speed_recording",
    "harmonics",
    "linear_amplitudes",
    "pressure",
    "speed",
    "speed_fluctuation",
    "wiebe_burned_fraction",
    "wiebe_cycle",
]
