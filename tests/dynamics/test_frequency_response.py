"""gearcore.frequency_response: stepped sweeps against the analytic linear response, the
backlash oscillator's jumps and hysteresis (with an independent scipy sweep), period
detection, tolerance independence, per-step statuses and bad input."""

import math

import matplotlib
import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

import gearcore as gc

matplotlib.use("Agg")

OMEGA = "force.harmonics[0].omega"


def linear_sdof(omega=20.0, *, m=2.0, k=800.0, zeta=0.05, force=1.0, mean=0.0):
    """m x'' + c x' + k x = mean + force cos(omega t), c = 2 zeta sqrt(k m)."""
    model = gc.Model()
    model.add_mass("x", m)
    model.add_spring("spring", "x", stiffness=k, damping=2 * zeta * math.sqrt(k * m))
    model.add_load("force", "x", mean=mean, harmonics=[(omega, force, 0.0)])
    return model


def linear_amplitude(omega, *, m=2.0, k=800.0, zeta=0.05, force=1.0):
    c = 2 * zeta * math.sqrt(k * m)
    return force / abs(k - m * omega**2 + 1j * c * omega)


def backlash_oscillator(omega=0.9):
    """x'' + 2 zeta x' + f(x) = F_m + F_a cos(omega t): unit mass, unit half-backlash
    (backlash 2) with unit contact stiffness, zeta = 0.05 acting always (a spring of
    zero stiffness), F_m = 0.1, F_a = 0.02; starts at the static equilibrium x = 1.1."""
    model = gc.Model()
    model.add_mass("x", 1.0)
    model.add_clearance("gap", "x", stiffness=1.0, backlash=2.0)
    model.add_spring("damper", "x", stiffness=0.0, damping=0.1)
    model.add_load("force", "x", mean=0.1, harmonics=[(omega, 0.02, 0.0)])
    model.set_initial("x", position=1.1)
    return model


# -- linear SDOF: the analytic frequency response -----------------------------------------
def test_linear_stepped_response_equals_the_analytic_one():
    w = np.linspace(12.0, 28.0, 9)  # around the natural frequency 20 rad/s
    r = gc.frequency_response(
        linear_sdof(), parameter=OMEGA, values=w, direction="both", rtol=1e-10
    )
    t = r.table
    assert len(t) == 18 and (t["status"] == "settled").all()
    assert (t["period"] == 1).all() and (t["period_label"] == "1T").all()
    assert (t["regime"] == "no_impact").all() and (t["impacts"] == 0).all()
    exact = np.array([linear_amplitude(v) for v in t[OMEGA]])
    # Settled to 1e-6 of the range on the stroboscopic samples, with a transient that
    # decays by exp(-zeta omega_n T) per cycle: the residual transient is a few 1e-6.
    np.testing.assert_allclose(t["h1"], exact, rtol=1e-5)
    np.testing.assert_allclose(t["rms"], exact / math.sqrt(2), rtol=1e-5)
    # Half peak-to-peak from 64 samples a cycle: low by at most 1 - cos(pi/64) = 1.2e-3.
    assert np.all(t["half_pp"] <= exact * (1 + 1e-5))
    assert np.all(t["half_pp"] >= exact * (1 - 1.3e-3))
    np.testing.assert_allclose(t["mean"], 0.0, atol=1e-5 * exact.max())
    # A linear system has one response: up and down agree, no jumps, no hysteresis.
    assert len(r.jumps) == 0 and len(r.hysteresis()) == 0
    # The forcing period is 2 pi / omega.
    np.testing.assert_allclose(t["forcing_period"], 2 * np.pi / t[OMEGA], rtol=1e-15)
    assert t["steps"].gt(0).all()


def test_mean_load_gives_the_static_offset_and_bifurcation_points_collapse():
    r = gc.frequency_response(
        linear_sdof(mean=8.0), parameter=OMEGA, values=[15.0, 25.0], rtol=1e-10
    )
    np.testing.assert_allclose(r.table["mean"], 8.0 / 800.0, rtol=1e-6)
    # A 1T orbit: every stroboscopic sample is the same point.
    for s in r.strobes:
        assert np.ptp(s) <= 1e-6 * linear_amplitude(15.0)


def test_a_subharmonic_response_is_detected_as_2T():
    # Forcing at omega and omega/2 with the period declared 2 pi/omega: the response
    # repeats after two declared periods, not one.
    m2 = gc.Model()
    m2.add_mass("x", 2.0)
    m2.add_spring("spring", "x", stiffness=800.0, damping=2 * 0.05 * 40.0)
    m2.add_load("force", "x", harmonics=[(20.0, 1.0, 0.0), (10.0, 0.5, 0.0)])
    r = gc.frequency_response(
        m2, parameter=OMEGA, values=[20.0], period=2 * np.pi / 20.0, rtol=1e-10
    )
    row = r.table.iloc[0]
    assert row["status"] == "settled" and row["period"] == 2 and row["period_label"] == "2T"
    # Two distinct stroboscopic points, alternating.
    s = r.strobes[0]
    assert len(s) % 2 == 1 and abs(s[0] - s[1]) > 1e-3 * linear_amplitude(20.0)
    np.testing.assert_allclose(s[0::2], s[0], atol=1e-8)
    # h1 is still the component at the declared frequency, exact for the linear system.
    np.testing.assert_allclose(row["h1"], linear_amplitude(20.0), rtol=1e-5)


# -- the backlash oscillator: jumps and hysteresis ----------------------------------------
@pytest.fixture(scope="module")
def both_ways():
    values = np.round(np.arange(0.85, 0.9501, 0.01), 4)
    return gc.frequency_response(
        backlash_oscillator(), parameter=OMEGA, values=values, direction="both"
    )


def test_backlash_up_sweep_jumps_up_between_0p90_and_0p91(both_ways):
    r = both_ways
    up = r.table[r.table["direction"] == "up"]
    assert (r.table["status"] == "settled").all()
    # Below the jump the response never leaves the flank (x > 1 throughout): it is the
    # linear contact response exactly, amplitude F_a/|1 - W^2 + 2 i zeta W|.
    low = up[up[OMEGA] <= 0.90]
    assert (low["regime"] == "no_impact").all()
    exact = 0.02 / np.abs(1 - low[OMEGA] ** 2 + 0.1j * low[OMEGA])
    np.testing.assert_allclose(low["h1"], exact, rtol=1e-5)
    high = up[up[OMEGA] >= 0.91]
    assert (high["regime"] == "single_sided").all() and (high["impacts"] == 1).all()
    jumps = r.jumps
    j = jumps[jumps["direction"] == "up"]
    assert len(j) == 1
    assert j.iloc[0]["kind"] == "jump_up"
    assert (j.iloc[0]["from_value"], j.iloc[0]["to_value"]) == (0.90, 0.91)
    assert j.iloc[0]["to_h1"] > 1.8 * j.iloc[0]["from_h1"]
    # Coming down the response stays on the impacting branch: hysteresis over 0.85..0.90.
    h = r.hysteresis()
    np.testing.assert_allclose(h[OMEGA], [0.85, 0.86, 0.87, 0.88, 0.89, 0.90])
    assert (h["h1_down"] > 1.8 * h["h1_up"]).all()
    assert len(jumps[jumps["direction"] == "down"]) == 0


@pytest.fixture(scope="module")
def down_fine(both_ways):
    # Continue down from the down sweep's last state (0.85, impacting branch), finely.
    values = np.round(np.arange(0.7925, 0.84751, 0.0025), 4)
    last = both_ways.table.index[-1]
    return gc.frequency_response(
        backlash_oscillator(),
        parameter=OMEGA,
        values=values,
        direction="down",
        initial_state=both_ways.states[last],
    )


def test_backlash_down_sweep_jumps_down_between_0p80_and_0p7975(down_fine):
    t = down_fine.table
    assert (t["status"] == "settled").all()
    j = down_fine.jumps
    assert len(j) == 1 and j.iloc[0]["kind"] == "jump_down"
    assert (j.iloc[0]["from_value"], j.iloc[0]["to_value"]) == (0.80, 0.7975)
    assert (t[t[OMEGA] >= 0.80]["regime"] == "single_sided").all()
    below = t[t[OMEGA] <= 0.7975]
    assert (below["regime"] == "no_impact").all()
    np.testing.assert_allclose(
        below["h1"], 0.02 / np.abs(1 - below[OMEGA] ** 2 + 0.1j * below[OMEGA]), rtol=1e-5
    )


def test_double_sided_impacts_are_classified_from_the_located_events():
    # No mean load and a forcing whose free-flight amplitude (1.5/W^2) exceeds the
    # half-backlash: the mass hits both flanks every cycle (rattle).
    m2 = gc.Model()
    m2.add_mass("x", 1.0)
    m2.add_clearance("gap", "x", stiffness=1.0, backlash=2.0)
    m2.add_spring("damper", "x", stiffness=0.0, damping=0.1)
    m2.add_load("force", "x", harmonics=[(1.0, 1.5, 0.0)])
    r = gc.frequency_response(m2, parameter=OMEGA, values=[1.0, 1.1], keep=True)
    for i, row in r.table.iterrows():
        assert row["status"] == "settled" and row["regime"] == "double_sided"
        # Counted independently from the solution's event table: onsets per flank.
        ev = r.solutions[i].events
        onsets = ev[(ev["element"] == "gap") & (ev["kind"] == "impact")]
        cycles = round((r.solutions[i].t[-1] - r.solutions[i].t[0]) / row["forcing_period"])
        assert set(onsets["flank"]) == {-1, 1}
        assert row["impacts"] == len(onsets) / cycles and row["impacts"] >= 2
        # Both flanks touched: the swing reaches past the half-backlash on each side.
        assert row["half_pp"] > 1.0


# An independent sweep with scipy: the piecewise-linear force written out, solve_ivp
# with the contact switches x = 1 and x = -1 as terminal events (restarted at each), the
# first harmonic integrated exactly as two extra states.
ZETA, FM, FA = 0.05, 0.1, 0.02


def _f(x):
    return x - 1.0 if x > 1.0 else (x + 1.0 if x < -1.0 else 0.0)


def _scipy_cycle(state, W):
    T = 2 * np.pi / W
    side = 1 if state[0] > 1 else (-1 if state[0] < -1 else 0)

    def surface(level, direction):
        def g(t, y):
            return y[0] - level

        g.terminal, g.direction = True, direction
        return g

    # Per side, the crossings that leave it (directional, so a restart on the surface
    # does not find the event it starts on).
    watch = {1: [surface(1.0, -1)], -1: [surface(-1.0, 1)], 0: [surface(1.0, 1), surface(-1.0, -1)]}
    after = {(1, 0): 0, (-1, 0): 0, (0, 0): 1, (0, 1): -1}  # (side, which event) -> side

    def rhs(t, y):
        x, v = y[0], y[1]
        force = (x - side) if side else 0.0
        a = -2 * ZETA * v - force + FM + FA * np.cos(W * t)
        return [v, a, x * np.cos(W * t), x * np.sin(W * t)]

    t, y = 0.0, np.array([state[0], state[1], 0.0, 0.0])
    while t < T:
        sol = solve_ivp(rhs, (t, T), y, method="DOP853", rtol=1e-11, atol=1e-13, events=watch[side])
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:
            which = next(i for i, e in enumerate(sol.t_events) if len(e))
            t, y = sol.t_events[which][0], sol.y_events[which][0].copy()
            side = after[(side, which)]
    h1 = 2.0 / T * abs(y[2] - 1j * y[3])
    return y[:2], h1


def _scipy_step(state, W, tol=1e-6, max_cycles=400):
    """Cycles until the stroboscopic state repeats within tol of its size."""
    for _ in range(max_cycles):
        new, h1 = _scipy_cycle(state, W)
        if np.max(np.abs(new - state)) <= tol * 0.1:
            return new, h1
        state = new
    raise AssertionError(f"scipy sweep did not settle at {W}")


def test_an_independent_scipy_sweep_confirms_both_jumps(both_ways, down_fine):
    # Up: at 0.90 from the analytic no-impact orbit (contact throughout, so linear:
    # x = 1.1 + Re(X exp(i W t)), X = F_a/(1 - W^2 + 2 i zeta W)), then 0.91: the jump.
    X = FA / (1 - 0.90**2 + 2j * ZETA * 0.90)
    s, h_90 = _scipy_step(np.array([1.1 + X.real, (1j * 0.90 * X).real]), 0.90)
    s, h_91 = _scipy_step(s, 0.91)
    # Down: from the equilibrium at 0.92 (above the jump only the impacting orbit exists)
    # in steps to 0.80, then 0.7975: the jump down.
    s = np.array([1.1, 0.0])
    for W in (0.92, 0.90, 0.88, 0.86, 0.84, 0.82, 0.81):
        s, _ = _scipy_step(s, W)
    s, h_80 = _scipy_step(s, 0.80)
    s, h_7975 = _scipy_step(s, 0.7975)
    assert h_91 > 1.8 * h_90 and h_80 > 3 * h_7975
    up = both_ways.table.set_index([both_ways.table["direction"], OMEGA])["h1"]
    fine = down_fine.table.set_index(OMEGA)["h1"]
    # Both settle to 1e-6 of the range; gearcore integrates at rtol 1e-8: 1e-5 relative.
    np.testing.assert_allclose(
        [up[("up", 0.90)], up[("up", 0.91)], fine[0.80], fine[0.7975]],
        [h_90, h_91, h_80, h_7975],
        rtol=1e-5,
    )


def test_results_do_not_depend_on_the_tolerance_once_converged(both_ways):
    t = both_ways.table
    down = t[t["direction"] == "down"].set_index(OMEGA)
    row = t.index[(t["direction"] == "down") & (t[OMEGA] == 0.87)][0]
    values = [0.86, 0.87]  # run down: 0.87 first, from the loose run's state there
    tight = gc.frequency_response(
        backlash_oscillator(),
        parameter=OMEGA,
        values=values,
        direction="down",
        initial_state=both_ways.states[row],
        rtol=1e-11,
        settle={"tol": 1e-8},
    )
    tt = tight.table.set_index(OMEGA)
    assert (tt["status"] == "settled").all()
    # The loose run settled to 1e-6 of the range at rtol 1e-8, the tight one to 1e-8 at
    # rtol 1e-11: they agree to the loose run's settling, 1e-5 relative.
    for col in ("h1", "half_pp", "rms", "mean"):
        np.testing.assert_allclose(tt[col], down.loc[tt.index, col], rtol=1e-5)
    assert (tt["regime"] == down.loc[tt.index, "regime"]).all()
    assert (tt["steps"] > down.loc[tt.index, "steps"]).all()  # it did work harder


# -- statuses and bad input ---------------------------------------------------------------
def test_bad_steps_get_a_status_and_the_sweep_goes_on():
    r = gc.frequency_response(
        linear_sdof(), parameter=OMEGA, values=[15.0, -3.0, 0.0, 25.0], rtol=1e-9
    )
    t = r.table
    assert list(t["status"]) == ["settled", "invalid", "invalid", "settled"]
    assert "period" in t["message"].iloc[1] and np.isnan(t["h1"].iloc[1])
    np.testing.assert_allclose(t["h1"].iloc[3], linear_amplitude(25.0), rtol=1e-5)
    failed = gc.frequency_response(linear_sdof(), parameter=OMEGA, values=[15.0], max_steps=5)
    assert failed.table["status"].iloc[0] == "failed"
    assert "CV_TOO_MUCH_WORK" in failed.table["message"].iloc[0]
    unsettled = gc.frequency_response(
        linear_sdof(), parameter=OMEGA, values=[15.0], settle=gc.Settle(tol=1e-15, max_cycles=16)
    )
    row = unsettled.table.iloc[0]
    assert row["status"] == "not_settled" and row["period_label"] == "aperiodic"
    assert "16 cycles" in row["message"] and np.isfinite(row["h1"])
    assert unsettled.table["cycles"].iloc[0] == 16


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"parameter": "force.harmonics[3].omega"}, "unknown parameter"),
        ({"values": []}, "values"),
        ({"values": [1.0, np.nan]}, "finite"),
        ({"values": "abc"}, "values"),
        ({"values": [1.0, "fast"]}, "values"),
        ({"direction": "sideways"}, "direction"),
        ({"settle": {"tol": -1}}, "settle.tol"),
        ({"settle": {"speed": 3}}, "settle"),
        ({"settle": 5}, "settle"),
        ({"settle": {"max_cycles": 4, "min_cycles": 8}}, "max_cycles"),
        ({"measure": 0}, "measure"),
        ({"samples_per_cycle": 4}, "samples_per_cycle"),
        ({"output": "nothing"}, "output"),
        ({"contact": "spring"}, "contact"),
        ({"initial_state": [1.0]}, "initial_state"),
        ({"period": -1.0}, "period"),
        ({"jump_fraction": 0}, "jump_fraction"),
        ({"rtol": 0}, "rtol"),
        ({"t_end": 3}, "unknown arguments"),
        ({"parameter": "spring.stiffness"}, "period"),
    ],
)
def test_bad_input_raises_a_clear_error(kwargs, match):
    m = linear_sdof()
    m.add_load("other", "x", harmonics=[(7.0, 1.0, 0.0)])  # two frequencies: no inferred T
    args = {"parameter": OMEGA, "values": [15.0], **kwargs}
    with pytest.raises(ValueError, match=match):
        gc.frequency_response(m, **args)
    with pytest.raises(ValueError, match="model"):
        gc.frequency_response("model", parameter=OMEGA, values=[1.0])


# -- plots --------------------------------------------------------------------------------
def test_plots_render_take_an_axes_and_label_units(tmp_path):
    import matplotlib.pyplot as plt

    r = gc.frequency_response(
        backlash_oscillator(),
        parameter=OMEGA,
        values=[0.90, 0.92],
        direction="both",
        keep=True,
        measure=4,
    )
    fig, ax = plt.subplots()
    assert r.plot_response(ax=ax) is fig
    assert "[m]" in ax.get_ylabel() and "[rad/s]" in ax.get_xlabel()
    for f in (
        r.plot_response("rms"),
        r.plot_bifurcation(),
        r.plot_bifurcation(direction="up"),
        r.plot_phase(1, "x"),
        r.plot_poincare(1, "x"),
    ):
        f.savefig(tmp_path / "p.png")
        a = f.axes[0]
        assert "[" in a.get_xlabel() and "[" in a.get_ylabel()
        plt.close(f)
    with pytest.raises(ValueError, match="quantity"):
        r.plot_response("loudness")
    with pytest.raises(ValueError, match="row"):
        r.plot_phase(9, "x")
    with pytest.raises(ValueError, match="DOF"):
        r.plot_phase(0, "y")
    plain = gc.frequency_response(linear_sdof(), parameter=OMEGA, values=[20.0])
    with pytest.raises(ValueError, match="keep=True"):
        plain.plot_phase(0, "x")
    plt.close("all")


def test_independent_sweeps_run_in_threads_and_equal_one_by_one_calls():
    # A family of linear response curves over the forcing amplitude: each sweep equals
    # its own frequency_response call exactly (independent, deterministic runs), and a
    # linear system's amplitude scales with the force (to the settling tolerance).
    w = np.linspace(15.0, 25.0, 4)
    forces = [0.5, 1.0, 2.0]
    family = gc.frequency_responses(
        linear_sdof(),
        over={"force.harmonics[0].amplitude": forces},
        parameter=OMEGA,
        values=w,
        threads=3,
    )
    assert list(family) == forces
    for f, r in family.items():
        alone = gc.frequency_response(linear_sdof(force=f), parameter=OMEGA, values=w)
        pd.testing.assert_frame_equal(r.table, alone.table)
        np.testing.assert_allclose(
            r.table["h1"], [linear_amplitude(v, force=f) for v in w], rtol=1e-5
        )
    with pytest.raises(ValueError, match="over must be one"):
        gc.frequency_responses(linear_sdof(), over={}, parameter=OMEGA, values=w)
    with pytest.raises(ValueError, match="must hold finite numbers"):
        gc.frequency_responses(
            linear_sdof(),
            over={"force.harmonics[0].amplitude": [math.nan]},
            parameter=OMEGA,
            values=w,
        )
    with pytest.raises(ValueError, match="threads must be a positive integer"):
        gc.frequency_responses(
            linear_sdof(),
            over={"force.harmonics[0].amplitude": [1.0]},
            parameter=OMEGA,
            values=w,
            threads=0,
        )
    with pytest.raises(ValueError, match="direction"):
        gc.frequency_responses(
            linear_sdof(),
            over={"force.harmonics[0].amplitude": [1.0]},
            parameter=OMEGA,
            values=w,
            direction="sideways",
        )
