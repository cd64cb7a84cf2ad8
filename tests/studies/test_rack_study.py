"""The dual-idler rack device (presets.dual_idler_rack) and the rack-defect study:
static load, phase offsets, the floating idler's limits against hand calculations, the
study's outputs, bad input."""

import math

import numpy as np
import pandas as pd
import pytest

import gearcore as gc
from gearcore import gears, presets
from gearcore.analysis.severity import vibration_severity
from gearcore.presets.rack import GRAVITY, STEEL_DENSITY, dual_idler_geometry
from gearcore.studies import rack_defects

GEO = dual_idler_geometry()
PITCH = GEO["rack"].pitch
ALPHA = GEO["rack_pair"].working_pressure_angle


def total_mass():
    b = 0.03
    disc = lambda z, r: STEEL_DENSITY * math.pi * r * r * b  # noqa: E731
    return 40.0 + disc(15, GEO["safety"].pitch_radius) + 2 * disc(19, GEO["idler"].pitch_radius)


def test_geometry_by_hand():
    # Seed Tables 1–2; the centre distance of the shifted pair (ISO 21771 Eq. 61) and the
    # safety gear's height above the idlers from Pythagoras.
    assert PITCH == pytest.approx(25.1327e-3, abs=1e-7)
    s = 8 * PITCH
    assert GEO["spacing"] == pytest.approx(s, rel=1e-15)
    assert GEO["h"] == pytest.approx(math.sqrt(GEO["a_w"] ** 2 - (s / 2) ** 2), rel=1e-15)
    assert 0.5 * 8e-3 * (15 + 19) < GEO["a_w"] < 0.5 * 8e-3 * (15 + 19) + 0.2951 * 8e-3
    # Rack offsets: ξ = −r (φ − s_P) at each idler's centre (θ = 0).
    r = GEO["idler"].pitch_radius
    s_p = GEO["rack_pair"].pitch_point_phase
    for k, x in (("1", -s / 2), ("2", s / 2)):
        assert -r * (GEO["phase_offsets"][f"rack_mesh_{k}"] - s_p) == pytest.approx(x, rel=1e-12)


def test_gear_mesh_phase_offset_by_hand():
    # Pair 0 passes the pitch point when tooth 0's leading flank (τ ahead of its
    # centreline) lies on the line of centres: θ* = sense (λ − ψ0) − τ, φ(θ*) = s_P.
    gp = GEO["gear_pair"]
    lam, psi0, sense = -0.7, -math.pi / 2, -1
    off = gears.gear_mesh_phase_offset(gp, lam, psi0, sense)
    tau = gp.working_tooth_half_angle(0)
    theta = sense * (lam - psi0) - tau
    assert math.fmod(theta + off - gp.pitch_point_phase, 2 * math.pi) == pytest.approx(
        0.0, abs=1e-12
    )
    # τ by hand: s_t/(2r) + inv α_t − inv α_wt.
    g = GEO["safety"]
    inv = lambda a: math.tan(a) - a  # noqa: E731
    expected = (
        (math.pi / 2 + 2 * 0.2951 * math.tan(20 * gc.units.deg)) / g.teeth
        + inv(20 * gc.units.deg)
        - inv(gp.working_pressure_angle)
    )
    assert tau == pytest.approx(expected, rel=1e-12)


def test_static_start_carries_the_weight_equally():
    # Rigid: W = m g through two rack meshes at cos α each, half each; each idler's
    # torque balance gives its gear mesh the same force.
    m = presets.dual_idler_rack(mesh_model="constant")
    sol = gc.simulate(m, t_end=0.02, dt=1e-4)
    f_each = total_mass() * GRAVITY / (2 * math.cos(ALPHA))
    for e in ("rack_mesh_1", "rack_mesh_2", "gear_mesh_1", "gear_mesh_2"):
        # The static start is exact for the constant mesh: 1e-6 of the solver tolerance.
        np.testing.assert_allclose(sol.force(e), f_each, rtol=1e-6)


def test_free_fall_follows_its_nominal_acceleration():
    m = presets.dual_idler_rack(drive="free_fall", mesh_model="constant")
    sol = gc.simulate(m, t_end=0.05, dt=1e-4)
    gp = GEO["gear_pair"]
    r = GEO["idler"].pitch_radius
    j = lambda g: 0.5 * STEEL_DENSITY * math.pi * g.pitch_radius**4 * 0.03  # noqa: E731
    rb_ratio = GEO["idler"].base_radius / GEO["safety"].base_radius
    m_eq = total_mass() + (2 * j(GEO["idler"]) + j(GEO["safety"]) * rb_ratio**2) / r**2
    a = total_mass() * GRAVITY / m_eq
    np.testing.assert_allclose(sol.acceleration("housing_x"), a, rtol=1e-6)
    # The idlers' inertia torque J α / r_b preloads their rack meshes (plus the safety
    # gear's share through its mesh).
    f_gear = j(GEO["safety"]) * (a / r * rb_ratio) / GEO["safety"].base_radius / 2
    np.testing.assert_allclose(sol.force("gear_mesh_1"), f_gear, rtol=1e-4)
    assert gp.working_pressure_angle > 0


def test_stiff_floating_idler_matches_rigid_severity():
    # Springs 10³ × the rack mesh stiffness: the slider is effectively rigid, V_s within 2 %.
    # A small pitch gap (1 µm, half of it on the neighbours) on the constant mesh: the
    # idlers pass it with a few separations but no rattle. (Under the defaults' rattle,
    # V_s is no smooth function of the parameters: rtol 1e-8 vs 1e-10 moves it 10 %.)
    errs = gears.RackErrors(PITCH).with_pitch_gap(8, 1e-6, spread=(0.5,))
    k_mesh = GEO["rack_pair"].mean_mesh_stiffness()
    t_end = 0.3  # idler 2 crosses the gap at 0.18 s
    out = {}
    for floating in (False, True):
        kw = dict(float_stiffness=1e3 * k_mesh) if floating else {}
        m = presets.dual_idler_rack(floating=floating, errors=errs, mesh_model="constant", **kw)
        sol = gc.simulate(m, t_end=t_end, dt=2e-5)
        out[floating] = vibration_severity(sol, ("housing_x", "housing_y"))["V_s"]
    assert out[False] > 0.05  # the gap does excite the housing (mm/s)
    assert out[True] == pytest.approx(out[False], rel=0.02)


def test_soft_floating_idler_load_split_is_the_compliance_split():
    # A pitch gap g between the idlers (joint before tooth 0: idler 2, 4 pitches ahead,
    # on teeth moved by g; idler 1 behind). Loop k (housing → idler k → safety gear,
    # held): f_k C_k = D − e_k (+ the slider's own weight term for k = 2), with
    # C_1 = 1/k_R + 1/k_G and C_2 = C_1 + (cos α − n_x)²/k_x + (sin α + n_y)²/k_y (the
    # slider springs seen through the rack mesh's and the gear mesh's lines of action n),
    # e_2 − e_1 = g cos α, and cos α (f_1 + f_2) = W.
    g, k_f = 1e-6, 1e8  # both idlers stay loaded (f_2 > 0 needs g cos α < C_1 F ≈ 1.7 µm)
    errs = gears.RackErrors(PITCH).with_pitch_gap(0, g)
    m = presets.dual_idler_rack(
        floating=True, errors=errs, mesh_model="constant", float_stiffness=k_f
    )
    sol = gc.simulate(m, t_end=0.08, dt=1e-4)  # the housing moves 1.6 pitches: idler 1 stays behind
    f1, f2 = sol.force("rack_mesh_1")[-1], sol.force("rack_mesh_2")[-1]
    ca, sa = math.cos(ALPHA), math.sin(ALPHA)
    k_r = GEO["rack_pair"].mean_mesh_stiffness()
    k_g = GEO["gear_pair"].mean_mesh_stiffness()
    xs, ys = GEO["centres"]["safety"]
    x2, y2 = GEO["centres"]["idler_2"]
    d = np.array([xs - x2, ys - y2]) / math.hypot(xs - x2, ys - y2)
    t = np.array([-d[1], d[0]])
    aw = GEO["gear_pair"].working_pressure_angle
    n = math.cos(aw) * t - math.sin(aw) * d
    m_i = STEEL_DENSITY * math.pi * GEO["idler"].pitch_radius ** 2 * 0.03
    c1 = 1 / k_r + 1 / k_g
    c2 = c1 + (ca - n[0]) ** 2 / k_f + (sa + n[1]) ** 2 / k_f
    F = total_mass() * GRAVITY / ca
    rhs = g * ca - (ca - n[0]) * m_i * GRAVITY / k_f
    f1_hand = (rhs + c2 * F) / (c1 + c2)
    assert f1 == pytest.approx(f1_hand, rel=1e-2)
    assert f1 + f2 == pytest.approx(F, rel=1e-4)  # the start transient decays as e^-ζωt
    assert 0.1 * F < f2 < 0.5 * F  # both carry; the floating idler less


def test_study_quick_run_writes_its_outputs(tmp_path):
    df = rack_defects.run(tmp_path, quick=True, replicates=2, rtols=(1e-7, 1e-8))
    assert sorted(df.condition.unique()) == sorted(rack_defects.CONDITIONS)
    assert len(df) == 8
    for name in (
        "rack_defects.csv",
        "rack_defects.md",
        "rack_ensemble.csv",
        "rack_reductions.csv",
        "rack_headline.md",
        "rack_acceleration.png",
        "rack_errors.png",
        "rack_severity.png",
        "rack_reductions.png",
    ):
        assert (tmp_path / name).stat().st_size > 0
    rigid = df[df.variant == "rigid"].set_index("condition")
    flo = df[df.variant == "floating"].set_index("condition")
    for c in rack_defects.CONDITIONS:
        assert flo.loc[c].reduction_pct == pytest.approx(
            100 * (1 - flo.loc[c].V_s_mm_s / rigid.loc[c].V_s_mm_s), rel=1e-12
        )
        assert flo.loc[c].paper_reduction_pct == rack_defects.PAPER_REDUCTION_PCT[c]
    # The off-line Δv is that of the largest tooth-to-tooth step (the gap itself here).
    pair = dual_idler_geometry()["rack_pair"]
    assert rigid.loc["pitch_gap"].offline_delta_v_m_s == pytest.approx(
        gears.offline_contact(pair, 0.1e-3, speed=0.5)["delta_v"], rel=1e-12
    )
    assert rigid.loc["random_pitch"].approach_speed_max_m_s > 0
    md = (tmp_path / "rack_defects.md").read_text()
    assert f"{flo.loc['pitch_gap'].reduction_pct:.1f}" in md
    assert "57.01" in md and "60.50" in md
    # The ensemble: 10 designs x 2 replicates x 2 tolerances, reductions paired by
    # replicate, each tolerance's mean checked against the tightest one's interval.
    ens = pd.read_csv(tmp_path / "rack_ensemble.csv")
    assert len(ens) == 10 * 2 * 2 and set(ens.status) == {"ok"}
    red = pd.read_csv(tmp_path / "rack_reductions.csv")
    assert len(red) == 8 and sorted(red.rtol.unique()) == [1e-8, 1e-7]
    main = ens[ens.rtol == 1e-8]
    for c in rack_defects.CONDITIONS:
        r = main[(main.condition == c) & (main.variant == "rigid")].sort_values("replicate")
        f = main[(main.condition == c) & (main.variant == "floating")].sort_values("replicate")
        want = gc.uncertainty.reduction(r.V_s_mm_s.to_numpy(), f.V_s_mm_s.to_numpy(), paired=True)
        row = red[(red.condition == c) & (red.rtol == 1e-8)].iloc[0]
        assert row.reduction_pct == pytest.approx(want.mean, rel=1e-12)
        assert bool(row.significant) == (not want.ci_low <= 0 <= want.ci_high)
        assert bool(red[(red.condition == c) & (red.rtol == 1e-8)].within_reference_ci.iloc[0])
    headline = (tmp_path / "rack_headline.md").read_text()
    assert headline.startswith("Floating idler's reduction of V_s") and "2 paired" in headline
    # The design space (quick: the preset's 2e6 N/m and 6e6): its 2e6 rows are the main
    # ensemble's reductions, the same paired runs; the lumped §5.2 comparison is reported.
    space = pd.read_csv(tmp_path / "rack_design_space.csv")
    assert len(space) == 4 * 2 and (tmp_path / "rack_design_space.png").stat().st_size > 0
    for c in rack_defects.CONDITIONS:
        row = space[(space.condition == c) & (space.float_stiffness == 2e6)].iloc[0]
        ref = red[(red.condition == c) & (red.rtol == 1e-8)].iloc[0]
        assert row.reduction_pct == ref.reduction_pct
        assert space[space.condition == c].best.sum() == 1
    assert "## Design space: the floating idler's springs" in md
    assert "one nominal run each there" in md


def test_bad_input():
    with pytest.raises(ValueError, match="integer number of rack pitches"):
        presets.dual_idler_rack(spacing=8.5)
    presets.dual_idler_rack(spacing=8.5, exact_spacing=False)  # allowed when not declared exact
    with pytest.raises(ValueError, match="unknown parameter"):
        presets.dual_idler_rack(gravity=3)
    with pytest.raises(ValueError, match="drive"):
        presets.dual_idler_rack(drive="motor")
    with pytest.raises(ValueError, match="speed"):
        presets.dual_idler_rack(speed=-1.0)
    with pytest.raises(ValueError, match="speed must be a finite number, got 'x'"):
        presets.dual_idler_rack(speed="x")
    with pytest.raises(ValueError, match="float_stiffness must be a finite number, got nan"):
        presets.dual_idler_rack(floating=True, float_stiffness=float("nan"))
    with pytest.raises(ValueError, match="overlap"):
        presets.dual_idler_rack(spacing=6)
    with pytest.raises(ValueError, match="cannot reach"):
        presets.dual_idler_rack(spacing=11)


def test_pickled_model_replays_exactly():
    # The model pickles as its builder calls (RackErrors included) and rebuilds the same.
    import pickle

    m = presets.dual_idler_rack(floating=True, errors=rack_defects.conditions()["random_pitch"])
    m2 = pickle.loads(pickle.dumps(m))
    a = gc.simulate(m, t_end=0.01, dt=1e-4)
    b = gc.simulate(m2, t_end=0.01, dt=1e-4)
    np.testing.assert_array_equal(a.position("housing_x"), b.position("housing_x"))
    np.testing.assert_array_equal(a.force("rack_mesh_2"), b.force("rack_mesh_2"))


def test_idler_passages_over_the_defect():
    # Idler 2 (ahead) passes the joint first, both within the full run; the quick run
    # ends three pitches after idler 2's passage. A +0.1 mm step on the rigid device
    # first shakes the housing when idler 2 reaches it.
    t = rack_defects.idler_passages()
    geo = dual_idler_geometry()
    pitch, v = geo["rack"].pitch, rack_defects.SPEED
    assert 0 < t["idler_2"] < t["idler_1"] < rack_defects._run_time(False)
    assert t["idler_1"] - t["idler_2"] == pytest.approx(geo["spacing"] / v, rel=1e-12)
    assert rack_defects._run_time(True) == pytest.approx(t["idler_2"] + 3.5 * pitch / v, abs=0.01)
    errors = gears.RackErrors(pitch).with_centre_distance_step(rack_defects.DEFECT_TOOTH, 0.1e-3)
    perfect = gc.presets.dual_idler_rack(speed=v, tooth_contact="geometric")
    stepped = gc.presets.dual_idler_rack(errors=errors, speed=v, tooth_contact="geometric")
    t_end = round((t["idler_2"] + 0.05) / rack_defects.DT) * rack_defects.DT
    a0 = gc.simulate(perfect, t_end=t_end, dt=rack_defects.DT).acceleration("housing_x")
    sol = gc.simulate(stepped, t_end=t_end, dt=rack_defects.DT)
    a = sol.acceleration("housing_x")
    first = sol.t[np.argmax(np.abs(a - a0) > 1.0)]  # m/s², against peaks of tens
    assert t["idler_2"] - 0.01 < first < t["idler_2"] + 0.01
