"""The idle-rattle map (gearcore.studies.rattle_map): its closed-form lines, its criteria
against a direct simulation, its answer and its files."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore.studies import rattle_map

QUICK = dict(
    stiffnesses=(0.1, 3.0),
    accelerations=(100.0, 300.0),
    replicates=2,
    t_end=0.6,
    progress=False,
)


@pytest.fixture(scope="module")
def quick_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("map")
    return out, rattle_map.run(out, **QUICK)


def test_friction_floor_is_the_square_wave_of_the_friction_torque():
    # Hand-worked from the preset's data: J2e = J2 + I4 (R3/R4)^2, a_th = T_d R4/(I4 R3),
    # T_d the drag at the loose gear's nominal speed (viscous + tanh Coulomb).
    j2, i4, r3, r4 = gc.presets.PAPER_J2, 5e-4, gc.presets.R_INPUT, gc.presets.R_LOOSE
    w4 = gc.presets.PAPER_IDLE_SPEED * r3 / r4
    p = gc.presets.neutral_rattle().parameters("drag")
    drag = p["viscous"] * w4 + p["coulomb"] * math.tanh(w4 / p["coulomb_speed"])
    a_th = drag * r4 / (i4 * r3)
    for reading, friction in (("loop_height", 0.6), ("friction", 1.2)):
        floor = rattle_map.friction_floor(reading)
        assert floor["friction_torque"] == pytest.approx(friction, rel=1e-15)
        assert floor["gearbox_inertia"] == pytest.approx(j2 + i4 * (r3 / r4) ** 2, rel=1e-14)
        assert floor["threshold_acceleration"] == pytest.approx(a_th, rel=1e-9)
        beta = friction / (floor["gearbox_inertia"] * a_th)
        assert floor["beta"] == pytest.approx(beta, rel=1e-9)
        assert floor["l_beta_db"] == pytest.approx(20 * math.log10(beta * math.sqrt(2)), abs=1e-9)
    # The arithmetic: 0.73 and 1.46, +0.3 and +6.3 dB.
    assert rattle_map.friction_floor()["beta"] == pytest.approx(0.731, abs=1e-3)
    assert rattle_map.friction_floor("friction")["l_beta_db"] == pytest.approx(6.31, abs=0.01)


def test_threshold_matches_the_rattle_metric():
    m = gc.presets.neutral_rattle()
    sol = gc.simulate(m, t_end=0.2, dt=1e-4)
    r = gc.metrics.rattle(
        sol, driving_gear="input", loose_gear="loose", reference="flywheel", mesh="mesh"
    )
    assert rattle_map.friction_floor()["threshold_acceleration"] == pytest.approx(
        r.threshold_acceleration, rel=1e-12
    )


def test_resonant_stiffness_is_closed_form():
    j1, j2, w = gc.presets.PAPER_J1, gc.presets.PAPER_J2, gc.presets.PAPER_IDLE_SPEED
    for n, k in rattle_map.resonant_stiffnesses().items():
        expected = (n * w) ** 2 * j1 * j2 / (j1 + j2) / gc.units.nm_per_deg
        assert k == pytest.approx(expected, rel=1e-12)
    assert rattle_map.resonant_stiffnesses()[1] == pytest.approx(0.54, abs=0.005)  # the paper's


def test_cells_equal_a_direct_simulation(quick_map):
    # The map's cell is an ensemble of the preset; replicate 0's perturbation is a draw, so
    # compare the mean to direct runs within the replicates' spread: L_beta and beta_peak of
    # an unperturbed run of a quiet (periodic) cell agree to 1e-6 (measured ~1e-9).
    _, df = quick_map
    cell = df[(df.k_t_nm_per_deg == 0.1) & (df.acceleration_rad_s2 == 100.0)].iloc[0]
    m = gc.presets.neutral_rattle(
        clutch_stiffness=0.1, dominant_order=2, acceleration=100.0, hysteresis_reading="loop_height"
    )
    sol = gc.simulate(m, t_end=QUICK["t_end"], dt=rattle_map.DT)
    window = (0.5 * QUICK["t_end"], QUICK["t_end"])
    r = gc.metrics.rattle(
        sol,
        window=window,
        driving_gear="input",
        loose_gear="loose",
        reference="flywheel",
        mesh="mesh",
    )
    assert cell.l_beta_db == pytest.approx(r.l_beta, abs=1e-6)
    s = sol.window(window)
    peak = np.max(np.abs(sol.acceleration("input")[s])) / r.threshold_acceleration
    assert cell.beta_peak == pytest.approx(peak, rel=1e-6)
    assert cell.impact_energy_per_s == pytest.approx(r.impact_energy_per_s, abs=1e-9)
    noise = gc.metrics.band_level(
        sol, "loose", band=rattle_map.NOISE_BAND, window=window, radius=gc.presets.R_LOOSE
    )
    # The replicates' 1e-6 rad/s perturbation moves the loose gear's band level by ~2e-4 dB
    # (measured), more than it moves the input's L_beta.
    assert cell.noise_db == pytest.approx(noise, abs=2e-3)


def test_quiet_limits_read_the_softest_run_of_quiet_cells():
    import pandas as pd

    df = pd.DataFrame(
        {
            "reading": ["a"] * 4,
            "acceleration_rad_s2": [1.0] * 4,
            "k_t_nm_per_deg": [0.1, 0.3, 1.0, 3.0],
            "quiet_by_l_beta": [True, True, False, True],  # quiet again above: not counted
            "quiet_by_beta_peak": [False, True, True, True],
            "quiet_by_impacts": [True, True, True, True],
        }
    )
    limits = rattle_map.quiet_limits(df).iloc[0]
    assert limits.quiet_up_to_l_beta == 0.3
    assert math.isnan(limits.quiet_up_to_beta_peak)
    assert limits.quiet_up_to_impacts == 3.0


def test_the_map_writes_its_answer(quick_map):
    out, df = quick_map
    assert len(df) == 2 * 2 * 2 and (df.replicates == 2).all()
    for name in (
        "clutch_map.csv",
        "clutch_map_limits.csv",
        "clutch_map_tolerance.csv",
        "clutch_map.md",
        "clutch_map.png",
    ):
        assert (out / name).stat().st_size > 0
    headline = (out / "clutch_map_headline.md").read_text(encoding="utf-8")
    assert "| hysteresis as |" in headline and "friction floor" in headline
    assert "Tolerance check" in headline
    # The gentle excitation is quiet by every criterion at both stiffnesses.
    gentle = df[df.acceleration_rad_s2 == 100.0]
    assert gentle.quiet_by_l_beta.all() and gentle.quiet_by_beta_peak.all()
    assert (gentle.impacts_per_s == 0).all()
    # beta_peak is never below beta_rms (a peak bounds the RMS).
    assert (df.beta_peak >= df.beta_rms - 1e-12).all()


def test_bad_grids_are_refused():
    with pytest.raises(ValueError, match="stiffnesses must be distinct"):
        rattle_map.run(None, stiffnesses=(0.1, 0.1), progress=False)
    with pytest.raises(ValueError, match="accelerations must be distinct"):
        rattle_map.run(None, accelerations=(), progress=False)
    with pytest.raises(ValueError, match="readings must have distinct labels"):
        rattle_map.run(None, readings=(("a", "friction"), ("a", "loop_height")), progress=False)
    with pytest.raises(ValueError, match="hysteresis_reading"):
        rattle_map.friction_floor("neither")


def test_the_tolerance_check_reruns_the_limit_cells_with_the_same_replicates(quick_map):
    _, df = quick_map
    tol = df.attrs["tolerance"]
    checked = rattle_map.boundary_cells(df)
    assert sorted(set(tol.rtol)) == sorted(rattle_map.CHECK_RTOLS)
    for rtol in rattle_map.CHECK_RTOLS:
        assert list(tol[tol.rtol == rtol].index) == checked
    # A periodic quiet cell is the same orbit at every tolerance: L_beta within 1e-4 dB.
    quiet = [c for c in checked if df.loc[c, "impacts_per_s"] == 0 and df.loc[c, "quiet_by_l_beta"]]
    assert quiet
    for c in quiet:
        again = tol.loc[[c], "l_beta_db"].to_numpy()
        assert np.allclose(again, df.loc[c, "l_beta_db"], atol=1e-4)
    # Each cell's verdict kept flag compares with the map's own verdict.
    for verdict in rattle_map.VERDICTS:
        expect = tol[verdict].to_numpy(bool) == df.loc[tol.index, verdict].to_numpy(bool)
        assert (tol[f"{verdict}_kept"].to_numpy() == expect).all()
    assert set(df.attrs["limits_changed"]) == set(rattle_map.CHECK_RTOLS)


def test_boundary_cells_are_the_last_quiet_and_first_loud():
    import pandas as pd

    df = pd.DataFrame(
        {
            "reading": ["a"] * 4 + ["b"] * 2,
            "acceleration_rad_s2": [1.0] * 4 + [2.0] * 2,
            "k_t_nm_per_deg": [0.1, 0.3, 1.0, 3.0, 0.1, 0.3],
            "quiet_by_l_beta": [True, True, False, False, True, True],
            "quiet_by_beta_peak": [True, False, False, False, False, False],
            "quiet_by_impacts": [True, True, True, True, True, True],
        }
    )
    # row a: l_beta 1|2, beta_peak 0|1, impacts all quiet -> 3; row b: 5 (all quiet), 4.
    assert rattle_map.boundary_cells(df) == [0, 1, 2, 3, 4, 5]
    assert rattle_map.boundary_cells(df.iloc[4:]) == [4, 5]


def test_beta_traces_are_the_rattle_metric_of_single_runs(quick_map):
    out, _ = quick_map
    assert (out / "clutch_beta.png").stat().st_size > 0
    fig = rattle_map.beta_traces(cases=((15.44, "stiff"),), t_end=0.4)
    (ax,) = fig.axes
    t, beta = ax.lines[0].get_data()
    m = gc.presets.neutral_rattle(
        clutch_stiffness=15.44, dominant_order=1, acceleration=rattle_map.TRACE_ACCELERATION
    )
    sol = gc.simulate(m, t_end=0.4, dt=rattle_map.DT)
    r = gc.metrics.rattle(
        sol,
        window=(0.2, 0.4),
        driving_gear="input",
        loose_gear="loose",
        reference="flywheel",
        mesh="mesh",
    )
    assert np.array_equal(t, r.t) and np.array_equal(beta, r.beta)
    assert sorted(line.get_ydata()[0] for line in ax.lines[1:]) == [-1.0, 1.0]
