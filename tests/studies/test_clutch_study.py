"""The neutral-rattle preset, the driveline closed forms and the clutch study."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore import presets, units
from gearcore.dynamics import driveline
from gearcore.results import metrics
from gearcore.studies import clutch_stiffness
from gearcore.studies.clutch_stiffness import clutch_stiffness_sweep


def test_resonance_stiffness_is_the_papers_054():
    k = driveline.resonance_stiffness(presets.PAPER_IDLE_SPEED, presets.PAPER_J1, presets.PAPER_J2)
    assert units.to_nm_per_deg(k) == pytest.approx(0.54, abs=0.005)  # the paper rounds to 2 digits
    w = driveline.free_free_frequency(k, presets.PAPER_J1, presets.PAPER_J2)
    assert w == pytest.approx(presets.PAPER_IDLE_SPEED, rel=1e-14)


def test_transmissibility_closed_forms():
    for zeta in (0.0, 0.05, 0.5):
        assert driveline.transmissibility(math.sqrt(2), zeta) == pytest.approx(1.0, rel=1e-14)
        assert driveline.transmissibility(0.0, zeta) == 1.0
    assert driveline.transmissibility(3.0) == pytest.approx(1 / 8, rel=1e-14)
    assert driveline.transmissibility(1.0) == math.inf
    with pytest.raises(ValueError, match="zeta"):
        driveline.transmissibility(1.0, -0.1)


def test_rattle_index_of_a_linear_driveline_is_its_transmissibility():
    # Gearbox input J2 on the clutch spring over the flywheel's imposed sinusoidal motion:
    # RI = rms(input acc) / rms(flywheel acc) = T(r, zeta) in steady state.
    j2, k = presets.PAPER_J2, 0.2 * units.nm_per_deg
    zeta = 0.1
    c = 2 * zeta * math.sqrt(k * j2)
    w = 2 * presets.PAPER_IDLE_SPEED  # order 2
    m = gc.Model()
    m.add_inertia("flywheel", presets.PAPER_J1)
    m.add_inertia("input", j2)
    m.prescribe("flywheel", harmonics=[(w, 300 / w**2, 0.0)])
    m.add_spring("clutch", "flywheel", "input", stiffness=k, damping=c)
    sol = gc.simulate(m, t_end=3.0, dt=1e-3)
    r = w / driveline.base_frequency(k, j2)
    window = (2.0, 2.0 + 20 * 2 * math.pi / w)  # whole periods; transient e^-10 gone
    ri = sol.rms("input", window=window) / sol.rms("flywheel", window=window)
    assert ri == pytest.approx(driveline.transmissibility(r, zeta), rel=1e-3)
    iso = metrics.isolation(sol, "flywheel", "input", w / (2 * math.pi), window=window)
    assert iso == pytest.approx(100 * (1 - driveline.transmissibility(r, zeta)), abs=0.1)


def _l_beta(**kw):
    m = presets.neutral_rattle(**kw)
    sol = gc.simulate(m, t_end=1.0, dt=1e-4)
    return metrics.rattle(
        sol,
        driving_gear="input",
        loose_gear="loose",
        reference="flywheel",
        mesh="mesh",
        window=(0.5, 1.0),
    )


def test_preset_named_behaviours():
    # At a moderate excitation (150 rad/s², order 2): the conventional-stiffness clutch
    # rattles, a soft pre-damper (r = 3.4 > sqrt 2) does not; more excitation, more rattle.
    stiff = _l_beta(clutch_stiffness=15.44, dominant_order=2, acceleration=150)
    soft = _l_beta(clutch_stiffness=0.1, dominant_order=2, acceleration=150)
    louder = _l_beta(clutch_stiffness=15.44, dominant_order=2, acceleration=300)
    assert stiff.l_beta > 0 and stiff.impacts > 0
    assert soft.l_beta < 0 and soft.impacts == 0
    assert louder.l_beta > stiff.l_beta + 3
    # The mean torque balances the drag at the nominal speed.
    m = presets.neutral_rattle()
    p = m.parameters("drag")
    w4 = presets.PAPER_IDLE_SPEED * presets.R_INPUT / presets.R_LOOSE
    losses = p["viscous"] * w4**2 + p["coulomb"] * math.tanh(w4 / p["coulomb_speed"]) * w4
    assert driveline.nominal_losses(m) == pytest.approx(losses, rel=1e-12)
    assert driveline.mean_torque_for_balance(m, "flywheel") == pytest.approx(
        losses / presets.PAPER_IDLE_SPEED, rel=1e-12
    )


def test_preset_bad_input():
    with pytest.raises(ValueError, match="dominant_order"):
        presets.neutral_rattle(dominant_order=3)
    with pytest.raises(ValueError, match="clutch_stiffness"):
        presets.neutral_rattle(clutch_stiffness=-1.0)
    with pytest.raises(ValueError, match="hysteresis_reading"):
        presets.neutral_rattle(hysteresis_reading="height")


# The study's quick mode: two readings, two stiffnesses, short runs, 3 replicates, the
# tolerance check at two tolerances (the conventional clutch and the 0.2 N m/deg
# pre-damper; 0.2 is the softest k_t here).
QUICK = dict(
    stiffnesses=(15.44, 0.2),
    variants=clutch_stiffness.VARIANTS[:2],
    t_end=0.6,
    replicates=3,
    rtols=(1e-6, 1e-8),
    progress=False,
)
QUICK_WINDOW = (0.3, 0.6)
FILES = (
    "clutch_sweep.csv",
    "clutch_sweep.md",
    "clutch_headline.md",
    "clutch_ensemble.csv",
    "clutch_summary.csv",
    "clutch_table3.csv",
    "clutch_tolerance.csv",
    "clutch_first_principles.csv",
    "clutch_lbeta.png",
    "clutch_time.png",
    "clutch_spectra.png",
    "clutch_contact.png",
    "clutch_conventional.wav",
    "clutch_predamper.wav",
)


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("clutch")
    df = clutch_stiffness_sweep(out, **QUICK)
    return out, df


def _runs(out):
    import pandas as pd

    runs = pd.read_csv(out / "clutch_ensemble.csv")
    return runs[runs["rtol"] == clutch_stiffness.RTOL]


def test_study_writes_its_files_and_a_generated_report(quick_study):
    out, df = quick_study
    variants = QUICK["variants"]
    assert len(df) == 4
    assert set(df["variant"]) == {v[0] for v in variants}
    for name in FILES:
        assert (out / name).stat().st_size > 0, name
    text = (out / "clutch_sweep.md").read_text(encoding="utf-8")
    assert text == clutch_stiffness.report(df, QUICK_WINDOW)
    assert (out / "clutch_headline.md").read_text(encoding="utf-8") == clutch_stiffness.headline(df)
    # The README quotes this paragraph (tests/test_quoted.py looks for its opening).
    assert clutch_stiffness.headline(df).startswith("Clutch study, mean [95 % CI]")
    # The report and the headline follow the numbers: change one and the text changes.
    other = df.copy()
    other.attrs = df.attrs
    other.loc[0, "l_beta_db"] = -99.0
    assert clutch_stiffness.report(other, QUICK_WINDOW) != text
    t3 = df.attrs["table3"].copy()
    t3.loc[t3.metric == "l_beta_db", "difference"] = 4242.0
    other.attrs = {**df.attrs, "table3": t3}
    assert "4242" in clutch_stiffness.headline(other)
    assert "4242" not in clutch_stiffness.headline(df)
    fp = df.attrs["first_principles"]
    assert fp.loc[1, "gearcore"] == pytest.approx(0.54, abs=0.005)
    slip = fp[fp.quantity.str.contains("J2 = 0.047")].iloc[0]  # the paper's decimal slip
    assert slip.gearcore == pytest.approx(20.15, abs=0.005)
    assert list(df.attrs["table3"]["metric"]) == list(clutch_stiffness.TABLE_III_METRICS)
    assert df.attrs["ensemble"]["replicates"] == QUICK["replicates"]


def test_the_tidy_runs_are_one_row_per_design_and_replicate(quick_study):
    out, df = quick_study
    runs = _runs(out)
    n = QUICK["replicates"]
    designs = len(df) + 1  # Table I and the conventional clutch (0.2 is in Table I)
    assert len(runs) == designs * n
    assert (runs["status"] == "ok").all()
    assert (
        sorted(runs.groupby("design")["replicate"].apply(list).tolist())
        == [list(range(n))] * designs
    )
    # The perturbation makes the replicates differ: a rattling run is chaotic.
    for d in df["design"]:
        assert runs[runs["design"] == d]["rattle.l_beta"].nunique() == n


def test_the_table_is_the_statistics_of_the_replicates(quick_study):
    """Every mean and interval of the returned table and of clutch_summary.csv is
    gc.uncertainty.estimate of the replicates in clutch_ensemble.csv."""
    import pandas as pd

    out, df = quick_study
    runs = _runs(out)
    summary = pd.read_csv(out / "clutch_summary.csv")
    for _, row in df.iterrows():
        mine = runs[runs["design"] == row["design"]].sort_values("replicate")
        for name, column in clutch_stiffness.METRICS.items():
            e = gc.uncertainty.estimate(mine[column].to_numpy())
            got = (row[name], row[f"{name}_ci_low"], row[f"{name}_ci_high"])
            assert got == pytest.approx((e.mean, e.ci_low, e.ci_high), rel=1e-12, abs=1e-12)
            s = summary[(summary["design"] == row["design"]) & (summary["metric"] == column)]
            assert len(s) == 1
            assert (s["mean"].item(), s["ci_low"].item(), s["ci_high"].item()) == pytest.approx(
                (e.mean, e.ci_low, e.ci_high), rel=1e-12, abs=1e-12
            )
        assert row["rattling_replicates"] == int((mine["rattle.impacts"] > 0).sum())
        lo, hi = row["l_beta_db_ci_low"], row["l_beta_db_ci_high"]
        want = "rattles" if lo > 0 else "quiet" if hi < 0 else "within the noise"
        assert row["l_beta_verdict"].startswith(want)


def test_table_iii_is_the_paired_difference_of_the_replicates(quick_study):
    out, df = quick_study
    runs = _runs(out)
    base = QUICK["variants"][0][0]
    mine = runs[runs["variant"] == base]
    conv = mine[mine["clutch"] == "conventional"].set_index("replicate").sort_index()
    pre = mine[(mine["clutch"] == "pre-damper") & (mine["k_t_nm_per_deg"] == 0.2)]
    pre = pre.set_index("replicate").sort_index()
    assert list(conv.index) == list(pre.index) == list(range(QUICK["replicates"]))
    t3 = df.attrs["table3"].set_index("metric")
    for name in clutch_stiffness.TABLE_III_METRICS:
        column = clutch_stiffness.METRICS[name]
        d = gc.uncertainty.difference(pre[column], conv[column], paired=True)
        r = t3.loc[name]
        assert (r["difference"], r["difference_ci_low"], r["difference_ci_high"]) == (
            pytest.approx((d.mean, d.ci_low, d.ci_high), rel=1e-12)
        )
        assert r["conventional"] == pytest.approx(conv[column].mean(), rel=1e-12)
        assert r["verdict"] == ("within the noise" if d.contains(0.0) else "significant")
        assert r["paper_difference"] == pytest.approx(
            r["paper_pre_damper"] - r["paper_conventional"]
        )
    # The paper's Table III: isolation 56.44 % (order 1) with the pre-damper.
    assert t3.loc["isolation_order1_pct", "paper_pre_damper"] == 56.44


def test_the_tolerance_check_recomputes_from_the_runs(quick_study):
    import pandas as pd

    out, df = quick_study
    runs = pd.read_csv(out / "clutch_ensemble.csv")
    tol = pd.read_csv(out / "clutch_tolerance.csv")
    assert set(tol["rtol"]) == set(QUICK["rtols"])
    base = QUICK["variants"][0][0]
    conv = runs[(runs["variant"] == base) & (runs["clutch"] == "conventional")]
    # The checked design carries its main-ensemble index at every tolerance.
    assert conv["design"].nunique() == 1
    samples = {
        r: g.sort_values("replicate")["rattle.l_beta"].to_numpy() for r, g in conv.groupby("rtol")
    }
    want = gc.uncertainty.tolerance_consistency(samples)
    got = tol[(tol["design"] == "conventional") & (tol["metric"] == "l_beta_db")]
    np.testing.assert_allclose(got["mean"], want["mean"], rtol=1e-12)
    np.testing.assert_allclose(got["ci_low"], want["ci_low"], rtol=1e-12)
    assert list(got["within"]) == list(want["within"])
    rattling = conv.groupby("rtol")["rattle.impacts"].agg(lambda x: int((x > 0).sum()))
    assert list(got["rattling_replicates"]) == [rattling[r] for r in got["rtol"]]
    # A looser tolerance integrates the same perturbed replicate differently.
    assert not np.array_equal(samples[1e-6], samples[1e-8])


def test_a_replicate_is_the_perturbed_model_simulated_alone(quick_study):
    """Row (conventional clutch, replicate 1) against the model built by hand: the
    preset, the initial velocities moved by the documented draw of replicate 1
    (SeedSequence(seed, spawn_key=(1, 0))), simulate and gearcore.results.metrics."""
    out, df = quick_study
    runs = _runs(out)
    base_label, order, reading = QUICK["variants"][0]
    row = runs[
        (runs["variant"] == base_label)
        & (runs["clutch"] == "conventional")
        & (runs["replicate"] == 1)
    ].iloc[0]
    model = presets.neutral_rattle(
        clutch_stiffness=0.2, dominant_order=order, hysteresis_reading=reading, conventional=True
    )
    rng = np.random.default_rng(np.random.SeedSequence(clutch_stiffness.SEED, spawn_key=(1, 0)))
    specs = gc.perturb.initial(velocity=clutch_stiffness.INITIAL_VELOCITY).apply(model.specs, rng)
    sol = gc.simulate(gc.Model.from_specs(specs), t_end=0.6, dt=1e-4, rtol=clutch_stiffness.RTOL)
    r = metrics.rattle(sol, **clutch_stiffness.MESH, window=QUICK_WINDOW)
    assert row["rattle.l_beta"] == pytest.approx(r.l_beta, rel=1e-9)
    assert row["rattle.rattle_index"] == pytest.approx(r.rattle_index, rel=1e-9)
    f1 = presets.PAPER_IDLE_SPEED / (2 * math.pi)
    iso = metrics.isolation(sol, "flywheel", "input", 2 * f1, window=QUICK_WINDOW)
    assert row["isolation.order2_pct"] == pytest.approx(iso, rel=1e-9)


def test_a_quiet_design_is_periodic_and_one_number():
    # Order 2, loop height, 0.1 N m/deg settles on one orbit without impacts (r = 4.8):
    # its replicates agree to the solver's error (seen: 1.6e-5 of L_beta for the interval
    # of two replicates at rtol 1e-8; a rattling design's is 1e-2), and the regime says so.
    df = clutch_stiffness_sweep(
        None,
        stiffnesses=(0.1,),
        variants=[clutch_stiffness.VARIANTS[2]],
        replicates=2,
        rtols=(clutch_stiffness.RTOL,),
        progress=False,
    )
    row = df.iloc[0]
    assert row["regime"] == "periodic"
    assert row["rattling_replicates"] == 0
    assert row["l_beta_db_ci_high"] - row["l_beta_db_ci_low"] < 1e-4 * abs(row["l_beta_db"])
    assert df.attrs["tolerance"] is None


def test_a_design_without_successful_replicates_is_refused(monkeypatch):
    real = clutch_stiffness._model

    def conventional_fails(**kw):
        if kw["clutch"] == "conventional":
            raise ValueError("no conventional clutch today")
        return real(**kw)

    monkeypatch.setattr(clutch_stiffness, "_model", conventional_fails)
    with pytest.raises(ValueError, match="'clutch': 'conventional'.*no conventional clutch"):
        clutch_stiffness_sweep(
            None,
            stiffnesses=(0.2,),
            variants=clutch_stiffness.VARIANTS[:1],
            t_end=0.2,
            replicates=2,
            rtols=(clutch_stiffness.RTOL,),
            progress=False,
        )


def test_study_bad_input():
    with pytest.raises(ValueError, match="rtols"):
        clutch_stiffness_sweep(None, stiffnesses=(0.2,), rtols=(1e-6,), progress=False)
    with pytest.raises(ValueError, match="stiffnesses"):
        clutch_stiffness_sweep(None, stiffnesses=(0.2, 0.2), progress=False)
    with pytest.raises(ValueError, match="variants"):
        clutch_stiffness_sweep(None, variants=clutch_stiffness.VARIANTS[:1] * 2, progress=False)
    with pytest.raises(ValueError, match="replicates"):
        clutch_stiffness_sweep(
            None, stiffnesses=(0.2,), replicates=1, t_end=0.2, rtols=(1e-8,), progress=False
        )


def test_preset_agrees_with_an_independent_solve_ivp_model():
    """presets.neutral_rattle against gearcore.testing.neutral_rattle_rhs (the same
    driveline written out by hand) over 80 ms with clutch-stage changes and impacts.
    Both at rtol 1e-10; impacts amplify differences in the impact times, so the loose
    gear is compared at 2e-3 of its speed range (seen: 4e-4 over 150 ms), the input at
    1e-4 (seen 2.5e-5) and the flywheel, behind the clutch, at 1e-6 (seen 4e-7)."""
    from scipy.integrate import solve_ivp

    from gearcore.testing import neutral_rattle_rhs

    # A 0.5° idle stage so that the clutch changes stage within the short window.
    m = presets.neutral_rattle(
        clutch_stiffness=0.2, dominant_order=1, acceleration=150, idle_angle=0.5
    )
    sol = gc.simulate(m, t_end=0.08, dt=1e-4, rtol=1e-10)
    events = sol.events
    assert set(events.element) == {"clutch", "mesh"}  # both kinds happen in the window
    assert set(events[events.element == "clutch"].kind) == {"stage"}
    assert set(events[events.element == "mesh"].kind) == {"impact", "separation"}
    stage = sol.mode("clutch")
    assert stage.min() >= -1 and stage.max() <= 1 and (stage != 0).any()
    rhs, nominal = neutral_rattle_rhs(0.2, 1, 150, idle_angle=0.5)
    ref = solve_ivp(
        rhs,
        (0, 0.08),
        [0.0] * 6,
        method="Radau",
        t_eval=sol.t,
        rtol=1e-10,
        atol=1e-13,
        max_step=2e-5,
    )
    assert ref.success
    for i, (dof, tol) in enumerate([("flywheel", 1e-6), ("input", 1e-4), ("loose", 2e-3)]):
        want = ref.y[3 + i]
        got = sol.velocity(dof) - nominal[i]
        np.testing.assert_allclose(got, want, rtol=0, atol=tol * np.abs(want).max())


def test_crank_angle_excitation_matches_time_based_at_steady_idle():
    # The flywheel's speed fluctuates by ~1 % at idle, so harmonics of its simulated angle
    # and of Omega*t excite nearly the same flywheel acceleration (seen: 4e-5 apart).
    kw = dict(clutch_stiffness=15.44, dominant_order=2, acceleration=150)
    timed = gc.simulate(presets.neutral_rattle(**kw), t_end=0.5, dt=1e-4)
    crank = gc.simulate(presets.neutral_rattle(**kw, crank_angle=True), t_end=0.5, dt=1e-4)
    assert crank.model.loads == ["engine"]
    assert "add_angle_load" in repr(crank.model)
    w = (0.25, 0.5)
    assert crank.rms("flywheel", window=w) == pytest.approx(
        timed.rms("flywheel", window=w), rel=1e-2
    )
