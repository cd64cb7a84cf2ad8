"""The calibration of the pre-damper paper's unknowns: its closed forms, its pattern
search and a small end-to-end run (the main job runs the full budget)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from gearcore import presets, units
from gearcore.studies import clutch_calibration as cc

# Four of Table I's stiffnesses (one more than the unknowns), 0.2 s runs: the pipeline,
# not the physics.
QUICK_KS = (0.1, 0.4, 0.5, 15.44)
QUICK = {
    "orders": (1,),
    "stiffnesses": QUICK_KS,
    "grid": 2,
    "max_evaluations": 1,
    "t_end": 0.2,
    "check_rtols": (1e-6,),
    "check_replicates": 3,
    "progress": False,
}


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("calibration")
    return out, cc.run(out, **QUICK)


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("k", [0.1, 0.4, 0.5, 3.0, 15.44])
def test_linear_transmissibility_is_the_two_inertia_response(order, k):
    """Independent: solve (K - ω² M) x = T e1 for the torque-driven flywheel and the input;
    the input's acceleration over the rigid one's, T / (J1 + J2)."""
    j1, j2 = presets.PAPER_J1, presets.PAPER_J2
    kk = k * units.nm_per_deg
    w = order * presets.PAPER_IDLE_SPEED
    stiffness = np.array([[kk, -kk], [-kk, kk]])
    x = np.linalg.solve(stiffness - w**2 * np.diag([j1, j2]), [1.0, 0.0])
    expected = abs(w**2 * x[1]) / (1.0 / (j1 + j2))
    assert cc.linear_transmissibility(k, order) == pytest.approx(expected, rel=1e-10)


def test_a_rigid_clutch_transmits_everything():
    assert cc.linear_transmissibility(1e9, 1) == pytest.approx(1.0, rel=1e-6)


def test_the_model_takes_the_unknowns():
    m = cc._model(1, 0.2, 0.1, 200.0, 0.6)
    assert m.parameters("drag")["coulomb"] == 0.1
    assert m.parameters("clutch")["hysteresis"] == 0.6
    assert m.parameters("clutch")["hysteresis_reading"] == "loop_height"
    amp = m.spec("engine").harmonics[0][1]
    assert amp == pytest.approx((presets.PAPER_J1 + presets.PAPER_J2) * 200.0, rel=1e-12)


def _predictions(means):
    ks = list(cc.STIFFNESSES)
    return pd.DataFrame(
        {
            "point": 0,
            "drag_coulomb": 0.1,
            "acceleration": 300.0,
            "hysteresis": 1.2,
            "clutch_stiffness": ks,
            "target": list(cc.TARGETS),
            "mean": means,
        }
    )


def test_the_pattern_of_table_i_itself_holds():
    p = cc.pattern(_predictions(list(cc.TARGETS)))
    assert p["holds"].all() and (p["violations"] == 0).all()


def test_the_pattern_counts_each_broken_stiffness():
    means = list(cc.TARGETS)
    means[cc.STIFFNESSES.index(0.4)] = 1.0  # the quiet side broken once
    means[cc.STIFFNESSES.index(15.44)] = -1.0  # the loud side broken once
    means[cc.STIFFNESSES.index(0.1)] += 2 * cc.PLATEAU_DB  # the plateau missed
    row = cc.pattern(_predictions(means)).iloc[0]
    assert row["violations"] == 2
    assert not row["loud_ok"] and not row["quiet_ok"] and not row["plateau_ok"]
    assert not row["holds"]


def test_the_verdict_is_computed_from_the_differences():
    t = {o: {k: cc.linear_transmissibility(k, o) for k in (0.4, 0.5, 15.44)} for o in (1, 2)}
    text = cc._verdict(t)
    drop1 = 20 * math.log10(t[1][0.4] / t[1][0.5])
    assert f"order 1 gives {drop1:+.1f} dB" in text
    assert "Neither order has both" in text
    # A driveline with Table I's differences at order 1 would be reported as having them.
    paper = {0.4: 10 ** (-14.9 / 20), 0.5: 1.0, 15.44: 10 ** (-0.4 / 20)}
    assert "can have both" in cc._verdict({1: paper, 2: t[2]})


def test_the_study_writes_its_fit_and_report(quick):
    out, fits = quick
    assert set(fits) == {1}
    cal = fits[1].calibration
    assert len(cal.evaluations) >= 8  # the 2 x 2 x 2 grid at least
    assert list(cal.fit["clutch_stiffness"]) == list(QUICK_KS)
    assert (cal.fit["n"] == cc.REPLICATES).all()
    for name in (
        "clutch_calibration.csv",
        "clutch_calibration_unknowns.csv",
        "clutch_calibration_headline.md",
        "clutch_calibration_check.csv",
    ):
        assert (out / name).stat().st_size > 0
    table = pd.read_csv(out / "clutch_calibration.csv")
    assert set(table["point"]) == set(cal.evaluations["point"])
    assert (out / "clutch_calibration.png").read_bytes()[:4] == b"\x89PNG"
    md = (out / "clutch_calibration.md").read_text(encoding="utf-8")
    assert "**calibrated**" in md and "## Engine order 1 dominant" in md
    assert f"{cal.rms_residual:.2f} dB" in md
    for u in cc.BOUNDS:
        assert f"| {u} | {cal.values[u]:.4g} |" in md
    head = (out / "clutch_calibration_headline.md").read_text(encoding="utf-8")
    assert head == cc.headline(fits)
    holds = int(cc.pattern(cal.predictions)["holds"].sum())
    assert f"holds at {holds} of {len(cal.evaluations)} evaluated points" in head


def test_bad_orders_and_stiffnesses_are_refused():
    with pytest.raises(ValueError, match="orders must be 1 or 2"):
        cc.run(None, orders=(3,), progress=False)
    with pytest.raises(ValueError, match="distinct values of Table I"):
        cc.run(None, stiffnesses=(0.1, 0.25, 0.5, 1.5), progress=False)


def test_the_check_reruns_the_estimate_with_the_fits_replicates_among_more(quick):
    out, fits = quick
    fit = fits[1]
    table = fit.check
    roles = cc.checked_points(fit.calibration)
    estimate = next(r for r in roles if r.startswith("estimate"))
    assert set(table["role"]) == set(roles) and roles[estimate] == fit.calibration.best_point
    assert set(table["rtol"]) == {1e-6}
    assert (table["n"] == 3).all()
    assert list(table[table["role"] == estimate]["clutch_stiffness"]) == list(QUICK_KS)
    # Replicates 0 and 1 are the fit's (same seed): at another tolerance their mean moves,
    # but the estimate's row carries the fit's unknowns exactly.
    est = table[table["role"] == estimate].iloc[0]
    for u in cc.BOUNDS:
        assert est[u] == fit.calibration.values[u]
    assert "Checked with 3 replicates" in (out / "clutch_calibration.md").read_text("utf-8")


def test_the_check_at_the_fits_tolerance_reproduces_its_replicates():
    """With the fit's tolerance and replicates, the check is the fit's own runs."""
    fits = cc.run(
        None,
        **{**QUICK, "grid": 2, "check_rtols": (cc.RTOL,), "check_replicates": cc.REPLICATES},
    )
    fit = fits[1]
    rows = fit.check[fit.check["role"].str.startswith("estimate")]
    est = rows.set_index("clutch_stiffness")["mean"]
    mine = fit.calibration.fit.set_index("clutch_stiffness")["mean"]
    np.testing.assert_array_equal(est.loc[list(QUICK_KS)], mine.loc[list(QUICK_KS)])


def test_pattern_by_intervals_needs_the_whole_interval_on_its_side():
    p = _predictions(list(cc.TARGETS))
    p["ci_low"], p["ci_high"] = p["mean"] - 1.0, p["mean"] + 1.0
    assert cc.pattern(p, intervals=True)["holds"].all()
    p.loc[p["clutch_stiffness"] == 0.4, "ci_high"] = 0.5  # the quiet side's interval crosses 0
    row = cc.pattern(p, intervals=True).iloc[0]
    assert not row["quiet_ok"] and row["violations"] == 1
    assert cc.pattern(p)["holds"].all()  # the means still hold


def _fit_with(order, hysteresis, means=None):
    import types

    p = _predictions(list(cc.TARGETS) if means is None else means)
    p["hysteresis"], p["acceleration"] = hysteresis, 326.0
    return cc.OrderFit(order, types.SimpleNamespace(predictions=p), pd.DataFrame())


def test_plausibility_holds_the_pattern_against_the_papers_values():
    text = cc.plausibility(_fit_with(2, 0.665))
    # 326 rad/s² at order 2 and 800 rpm: 2 * 326 / (2 * 83.776 rad/s) = 3.891 rad/s pp.
    assert f"{2 * 326.0 / (2 * presets.PAPER_IDLE_SPEED) / units.rpm:.3g} rpm" in text
    assert "37.2 rpm peak-to-peak at order 2" in text
    assert "matching neither reading" in text and "fires at order 1" in text
    assert "not the paper's stated engine and hysteresis" in text
    text = cc.plausibility(_fit_with(1, 1.2))
    assert "read as loop height" in text and "consistent with what the paper states" in text
    assert "read as friction torque" in cc.plausibility(_fit_with(1, 2.2))
    loud_quiet = list(cc.TARGETS)
    loud_quiet[cc.STIFFNESSES.index(15.44)] = -3.0
    assert "no such region exists" in cc.plausibility(_fit_with(1, 1.2, loud_quiet))


def test_an_estimate_that_is_the_patterns_best_point_runs_once():
    import types

    p = _predictions(list(cc.TARGETS))
    cal = types.SimpleNamespace(
        predictions=p,
        best_point=0,
        evaluations=pd.DataFrame({"point": [0], "objective": [1.0]}),
    )
    assert cc.checked_points(cal) == {"estimate and pattern": 0}


def test_table_i_arithmetic():
    t = cc.table_i_arithmetic().set_index("k_t_nm_per_deg")
    assert list(t.index) == sorted(cc.PAPER_TABLE_I_RESULTS)
    assert t.loc[15.44, "beta_over_ri"] == pytest.approx(2.16 / 18.22, rel=1e-15)
    assert t.loc[0.2, "l_beta_from_beta_db"] == pytest.approx(
        20 * math.log10(math.sqrt(2) * 0.34), rel=1e-15
    )
    # The L_beta printed at 0.3 N m/deg implies beta_rms 0.370, not the 0.36 printed.
    assert t.loc[0.3, "beta_from_l_beta"] == pytest.approx(
        10 ** (-5.63 / 20) / math.sqrt(2), rel=1e-15
    )
    assert round(t.loc[0.3, "beta_from_l_beta"], 3) == 0.370
    text = "\n".join(cc._arithmetic_lines())
    assert "0.105–0.122" in text and "5.6×" in text
    assert "largest at 0.3 N m/deg" in text
