"""Order torques fitted to a speed fluctuation: the linear estimate against the closed
form of a free flywheel, the nonlinear fit on the neutral-rattle preset checked by an
independent order analysis of a fresh simulation, and the recovery of known torques from
a "measured" recording."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import scipy.fft

import gearcore as gc
from gearcore.excitation import (
    fit_speed_fluctuation,
    fit_speed_fluctuations,
    fit_speed_recording,
    linear_amplitudes,
)

RPM = gc.units.rpm
T_END, DT = 1.0, 1e-4
WINDOW = (0.5, 1.0)


def _rattle(**kwargs):
    return gc.presets.neutral_rattle(crank_angle=True, dominant_order=2, **kwargs)


def _pp_by_resampling(sol, dof, orders, window=WINDOW, per_cycle=512):
    """Independent Δn_pp: the speed resampled to a uniform crank-angle grid over whole
    720° cycles and an FFT (order q of n cycles falls on bin 2 q n exactly)."""
    s = sol.window(window)
    theta, v = sol.position(dof)[s], sol.velocity(dof)[s]
    cycles = int((theta[-1] - theta[0]) // (4 * math.pi))
    grid = theta[0] + 4 * math.pi * np.arange(cycles * per_cycle) / per_cycle
    c = scipy.fft.rfft(np.interp(grid, theta, v)) / grid.size
    return np.array([2 * 2 * abs(c[round(2 * q * cycles)]) for q in orders])


def test_the_linear_estimate_of_a_free_flywheel_is_the_closed_form():
    # H = 1 / (i omega J): A = J q Omega Δn_pp / 2, exactly (rounding only).
    m = gc.Model()
    m.add_inertia("flywheel", 0.3)
    m.set_speed("flywheel", 900 * RPM)
    m.add_angle_load("engine", "flywheel", orders=[(1.5, 1.0, 0.0)])
    amps = linear_amplitudes(m, {3.0: 10 * RPM, 1.5: 30 * RPM})
    expected = [0.3 * q * 900 * RPM * pp * RPM / 2 for q, pp in ((1.5, 30), (3.0, 10))]
    np.testing.assert_allclose(amps, expected, rtol=1e-12)


def test_the_linear_estimate_of_a_two_inertia_driveline_is_the_closed_form():
    # J1 -(k, c)- J2, torque on J1, s = i q Omega: v1 / T = (J2 s² + k + c s) /
    # (s (J1 J2 s² + (J1 + J2)(k + c s))) and v2 = v1 (k + c s) / (J2 s² + k + c s).
    # One order below and one above the resonance (31 Hz here); rounding only, 1e-10.
    j1, j2, k, c, omega = 0.1, 0.01, 300.0, 0.2, 800 * RPM
    m = gc.Model()
    m.add_inertia("flywheel", j1)
    m.add_inertia("input", j2)
    m.set_speed("flywheel", omega)
    m.set_speed("input", omega)
    m.add_spring("shaft", "flywheel", "input", stiffness=k, damping=c)
    m.add_angle_load("engine", "flywheel", orders=[(1.0, 5.0, 0.0)])
    target = {1: 10 * RPM, 4: 2 * RPM}
    for dof in ("flywheel", "input"):
        expected = []
        for q, pp in sorted(target.items()):
            s_ = 1j * q * omega
            h1 = (j2 * s_**2 + k + c * s_) / (s_ * (j1 * j2 * s_**2 + (j1 + j2) * (k + c * s_)))
            h = h1 if dof == "flywheel" else h1 * (k + c * s_) / (j2 * s_**2 + k + c * s_)
            expected.append(pp / (2 * abs(h)))
        np.testing.assert_allclose(linear_amplitudes(m, target, dof=dof), expected, rtol=1e-10)


def test_the_fit_reaches_its_target_on_the_neutral_rattle_preset():
    # The nonlinear driveline (slipping pre-damper, rattling loose gear): the fit's own
    # measurement is within its rtol (2e-3) of the target, and an independent order
    # analysis of a fresh simulation with the fitted load agrees within 1 % (the two
    # estimators differ by the non-periodic part of the window: what is left of the
    # start transient, a drift of the mean speed).
    model = _rattle()
    target = {1: 12 * RPM, 2: 25 * RPM}
    fit = fit_speed_fluctuation(model, target, t_end=T_END, dt=DT, window=WINDOW)
    assert fit.converged and fit.iterations <= 8
    np.testing.assert_allclose(fit.achieved, [12 * RPM, 25 * RPM], rtol=2e-3)
    assert np.abs(fit.residual).max() <= 2e-3
    np.testing.assert_allclose(fit.achieved_rpm, fit.achieved / RPM)
    assert fit.history.shape == (fit.iterations, 2, 2)
    sol = gc.simulate(fit.model, t_end=T_END, dt=DT)
    check = _pp_by_resampling(sol, "flywheel", [1, 2])
    np.testing.assert_allclose(check, [12 * RPM, 25 * RPM], rtol=1e-2)
    # The fitted amplitudes are the load's; the phases are the preset's (0).
    rows = fit.orders_rows()
    assert [r[0] for r in rows] == [1.0, 2.0]
    np.testing.assert_allclose([r[1] for r in rows], fit.amplitudes)
    assert fit.table().loc[2.0, "target_rpm"] == pytest.approx(25.0)
    # The linear estimate is a start, not the answer: the clutch is not linear.
    assert np.all(fit.linear_amplitudes > 0)
    # The input model is not changed.
    assert model.spec("engine").orders != fit.model.spec("engine").orders


def test_torques_are_recovered_from_a_measured_speed_trace():
    # "Measured": the preset at a known excitation, recorded as a flywheel speed channel
    # alone (no tacho: the speed is its own angle reference). Fitting a model started at
    # a third of that excitation recovers its torques within 1 % (the fit matches
    # Δn_pp to 2e-3; the recording's angle comes from the integrated speed, not the
    # solver's).
    truth = _rattle(acceleration=250.0)
    sol = gc.simulate(truth, t_end=T_END, dt=DT)
    rec = gc.Recording.from_solution(sol, ["flywheel"], "velocity", window=WINDOW)
    assert rec.tacho is None and rec.angle_channel is None
    fit = fit_speed_recording(
        _rattle(acceleration=80.0), rec, "flywheel", [1, 2], t_end=T_END, dt=DT
    )
    assert fit.converged and fit.measured is not None
    true_amps = [r[1] for r in truth.spec("engine").orders]
    np.testing.assert_allclose(fit.amplitudes, true_amps, rtol=1e-2)


def test_several_models_fit_in_one_sweep_per_iteration():
    models = [_rattle(clutch_stiffness=k) for k in (0.2, 2.0)]
    target = {1: 8 * RPM, 2: 20 * RPM}
    fits = fit_speed_fluctuations(models, [target, target], t_end=T_END, dt=DT, threads=2)
    assert [f.converged for f in fits] == [True, True]
    for f in fits:
        np.testing.assert_allclose(f.achieved, [8 * RPM, 20 * RPM], rtol=2e-3)
    # Same target, different drivelines: different torques.
    assert not np.allclose(fits[0].amplitudes, fits[1].amplitudes, rtol=1e-3)


def test_a_target_order_missing_from_the_load_is_added():
    m = gc.Model()
    m.add_inertia("flywheel", 0.1)
    m.add_inertia("input", 0.01)
    m.set_speed("flywheel", 800 * RPM)
    m.set_speed("input", 800 * RPM)
    m.add_spring("shaft", "flywheel", "input", stiffness=300.0, damping=0.2)
    m.add_angle_load("engine", "flywheel", orders=[(1.0, 5.0, 0.0)])
    fit = fit_speed_fluctuation(m, {2: 10 * RPM}, t_end=0.6, dt=2e-4, window=(0.3, 0.6))
    assert fit.converged
    assert [r[0] for r in fit.orders_rows()] == [1.0, 2.0]
    assert fit.orders_rows()[0][1] == 5.0  # an order without a target keeps its amplitude


def test_not_converging_warns_and_says_so():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = fit_speed_fluctuation(
            _rattle(), {2: 25 * RPM}, t_end=T_END, dt=DT, max_iterations=1, rtol=1e-9
        )
    assert not fit.converged and fit.iterations == 1
    assert any("not within rtol=1e-09 after 1 runs" in str(w.message) for w in caught)


def test_plot_convergence_returns_the_figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = gc.Model()
    m.add_inertia("flywheel", 0.2)
    m.set_speed("flywheel", 800 * RPM)
    m.add_angle_load("engine", "flywheel", orders=[(1.0, 5.0, 0.0)])
    fit = fit_speed_fluctuation(m, {1: 10 * RPM}, t_end=0.6, dt=2e-4, window=(0.1, 0.6))
    fig = fit.plot_convergence()
    assert fig.axes[0].get_ylabel().startswith("speed fluctuation")
    plt.close(fig)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"target": {}}, "target must be a non-empty mapping"),
        ({"target": {1: -1.0}}, r"target\[1\] must be a positive finite number, got -1.0"),
        ({"target": {0: 1.0}}, "target order must be a positive finite number, got 0"),
        ({"load": "motor"}, "load 'motor' is not a load of the model"),
        ({"dof": "loose2"}, "dof 'loose2' must be a free DOF"),
        ({"rtol": 0.0}, "rtol must be a positive finite number, got 0.0"),
        ({"max_iterations": 0}, "max_iterations must be an integer >= 1, got 0"),
        ({"window": (0.5, 2.0)}, r"window \(0.5, 2\) s must be increasing and inside the run"),
        ({"clearances": "shut"}, "clearances must be 'contact' or 'open', got 'shut'"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    args = {"target": {2: 10 * RPM}, **kwargs}
    target = args.pop("target")
    with pytest.raises(ValueError, match=message):
        fit_speed_fluctuation(_rattle(), target, **args)


def test_a_time_based_load_is_refused():
    with pytest.raises(ValueError, match="load 'engine' must be a crank-angle load"):
        fit_speed_fluctuation(gc.presets.neutral_rattle(), {1: 10 * RPM})
    with pytest.raises(ValueError, match="recording must be a gearcore.Recording"):
        fit_speed_recording(_rattle(), None, "flywheel", [1])
    with pytest.raises(ValueError, match="models and targets must be non-empty and of equal"):
        fit_speed_fluctuations([_rattle()], [])
    with pytest.raises(ValueError, match="models and targets must be sequences"):
        fit_speed_fluctuations(5, [{1: 1.0}])
