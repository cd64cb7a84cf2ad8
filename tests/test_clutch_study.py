"""The neutral-rattle preset, the driveline closed forms and the clutch study."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore import driveline, metrics, presets, units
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


def test_study_writes_its_files_and_a_generated_report(tmp_path):
    variants = clutch_stiffness.VARIANTS[:2]
    df = clutch_stiffness_sweep(
        tmp_path, stiffnesses=(15.44, 0.2), variants=variants, t_end=0.6, progress=False
    )
    assert len(df) == 4
    assert set(df["variant"]) == {v[0] for v in variants}
    for name in (
        "clutch_sweep.csv",
        "clutch_sweep.md",
        "clutch_table3.csv",
        "clutch_first_principles.csv",
        "clutch_lbeta.png",
        "clutch_time.png",
        "clutch_spectra.png",
        "clutch_contact.png",
        "clutch_conventional.wav",
        "clutch_predamper.wav",
    ):
        assert (tmp_path / name).stat().st_size > 0, name
    text = (tmp_path / "clutch_sweep.md").read_text(encoding="utf-8")
    window = (0.3, 0.6)
    assert text == clutch_stiffness.report(df, window)
    # The report follows the numbers: change one and the text changes.
    other = df.copy()
    other.attrs = df.attrs
    other.loc[0, "l_beta_db"] = -99.0
    assert clutch_stiffness.report(other, window) != text
    assert f"{df.loc[0, 'rattle_index']:.3g}" in text
    fp = df.attrs["first_principles"]
    assert fp.loc[1, "gearcore"] == pytest.approx(0.54, abs=0.005)
    t3 = df.attrs["table3"]
    assert list(t3["clutch"]) == ["conventional", "pre-damper"]
    assert np.isfinite(t3["isolation_order1_pct"]).all()


def test_preset_agrees_with_an_independent_solve_ivp_model():
    """presets.neutral_rattle against tests/rattle_reference.neutral_rattle_rhs (the same
    driveline written out by hand) over 80 ms with clutch-stage changes and impacts.
    Both at rtol 1e-10; impacts amplify differences in the impact times, so the loose
    gear is compared at 2e-3 of its speed range (seen: 4e-4 over 150 ms), the input at
    1e-4 (seen 2.5e-5) and the flywheel, behind the clutch, at 1e-6 (seen 4e-7)."""
    import sys
    from pathlib import Path

    from scipy.integrate import solve_ivp

    sys.path.insert(0, str(Path(__file__).parent))
    from rattle_reference import neutral_rattle_rhs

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
