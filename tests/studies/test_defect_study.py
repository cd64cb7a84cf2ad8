"""The tooth defect study (seeds/000): its files, its physics, its verdicts, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import gearcore as gc
from gearcore.presets.gear_pair import GEAR_PAIR_6DOF, defect, gear_pair_6dof
from gearcore.studies import tooth_defect_severity
from gearcore.studies.tooth_defect_severity import INDICATORS, verdicts

FACE = GEAR_PAIR_6DOF["face_width"]
WIDTHS = [0.0, 0.1 * FACE, 0.2 * FACE, 0.4 * FACE]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("defect")
    df = tooth_defect_severity.run(out, widths=WIDTHS, quick=True, progress=False)
    return out, df


def test_the_study_writes_its_files(study):
    out, df = study
    for name in (
        "defect_severity.csv",
        "defect_severity.md",
        "defect_time.png",
        "defect_spectra.png",
        "defect_indicators.png",
        "defect_severity_smooth.csv",
        "defect_ensemble.csv",
        "defect_headline.md",
    ):
        assert (out / name).stat().st_size > 0, name
    assert list(df["width_m"]) == WIDTHS
    assert df.attrs["settings"]["revolutions"] == 3  # quick
    for key in INDICATORS:
        assert df[f"{key}_ratio"].iloc[0] == 1.0
        assert np.all(np.isfinite(df[key]))


def test_indicators_rise_with_the_defect_width(study):
    # Why they must rise: the damaged pair's stiffness falls by width/face while that
    # tooth is in contact, so the mesh deflection steps by F/k·width/(face − width) at
    # its entry and back at its exit — a once-per-revolution impulse whose size grows
    # with the width. Its peak (and so the crest factor, the RMS being dominated by the
    # unchanged mesh-frequency response) and the signal's fourth moment grow with it,
    # and the extra energy raises the RMS. Strictly at every step, as the seed reports.
    _, df = study
    for key in ("rms", "peak", "crest_factor", "kurtosis", "residual_rms"):
        assert np.all(np.diff(df[key]) > 0), (key, df[key].tolist())
    # The TSA's difference signal: only noise (2 % of the healthy RMS) and solver error
    # when healthy; the damaged tooth's impulse makes it peaky at every width. (FM4 need
    # not rise monotonically: it falls back once the response spreads over several mesh
    # periods, so only the rise over healthy is asserted.)
    assert np.all(df["fm4"].iloc[1:] > 2 * df["fm4"].iloc[0])


def test_with_a_smooth_mesh_stiffness_the_healthy_signal_is_a_tone(study):
    # A ±10 % cosine mesh stiffness (no jumps in the sum) excites the bearing at the
    # mesh frequency only, to first order: the healthy acceleration is nearly a pure
    # tone, whose kurtosis is 3/2 (closed form). 0.05: the mesh harmonics from the
    # parametric excitation and the 2 % ripple of the mesh deflection.
    _, df = study
    smooth = df.attrs["smooth"]
    assert smooth["kurtosis"].iloc[0] == pytest.approx(1.5, abs=0.05)
    assert smooth["crest_factor"].iloc[0] == pytest.approx(np.sqrt(2), abs=0.05)
    # The rectangular wave's jumps make the healthy signal impulsive (kurtosis > 3).
    assert df["kurtosis"].iloc[0] > 3.0
    # The defect's impulse now stands alone: peak, RMS and kurtosis rise at every step,
    # kurtosis far more than with the rectangular wave.
    for key in ("rms", "peak", "kurtosis"):
        assert np.all(np.diff(smooth[key]) > 0), (key, smooth[key].tolist())
    assert smooth["kurtosis_ratio"].iloc[-1] > 3 * df["kurtosis_ratio"].iloc[-1]
    # Same widths, same mean mesh stiffness.
    assert list(smooth["width_m"]) == WIDTHS


def test_the_defect_response_sits_at_the_damaged_tooth(study):
    # Mesh phase 0 is the start of contact of pinion tooth 0 (the damaged one), and the
    # TSA starts at a whole revolution of the pinion angle: the difference signal's
    # largest excursion must lie where tooth 0 is in contact or just after (its ringing
    # decays within about one mesh period) — once per revolution, at that angle.
    _, df = study
    z = df.attrs["settings"]["teeth"]
    eps = gear_pair_6dof().gear_mesh_info("mesh")["contact_length"] / (2 * np.pi / z)
    for avg in df.attrs["tsa"][1:]:
        d = gc.tsa.difference(avg, z)
        angle = avg.angle[int(np.argmax(np.abs(d)))]
        assert 0.0 <= angle < (eps + 1) * 2 * np.pi / z, angle


def test_the_indicators_match_an_independent_reduction(study):
    # The study's numbers against numpy/scipy on a separate simulate() of the 20 % case
    # (same model, grid and anti-aliasing): each run is deterministic, so the samples
    # are the same and only the reductions differ.
    from scipy.stats import kurtosis

    from gearcore.studies.tooth_defect_severity import OVERSAMPLE

    _, df = study
    s = df.attrs["settings"]
    m = gear_pair_6dof(defects=defect(WIDTHS[2]))
    sol = gc.simulate(m, t_end=s["t_end"], dt=s["dt"], oversample=OVERSAMPLE)
    x = sol.acceleration("pinion_y")[sol.window(s["window"])]
    row = df.iloc[2]
    assert row["peak"] == np.max(np.abs(x))  # the same samples, bit for bit
    # Moments: numpy/scipy two-pass against the C++ blocked kernel: rounding only.
    assert row["rms"] == pytest.approx(np.sqrt(np.mean(x**2)), rel=1e-12)
    assert row["crest_factor"] == pytest.approx(
        np.max(np.abs(x)) / np.sqrt(np.mean(x**2)), rel=1e-12
    )
    assert row["kurtosis"] == pytest.approx(kurtosis(x, fisher=False), rel=1e-10)
    # The anti-aliased samples keep the content below the Nyquist frequency: their RMS
    # is below the exact one (the solver's quadrature of a², all frequencies) but within
    # 10 % of it (the ringing above 10 kHz carries little energy).
    exact = sol.rms("pinion_y", window=s["window"])
    assert 0.9 * exact < row["rms"] < exact


def test_the_noise_ensemble_matches_an_independent_estimate(study):
    # FM4, NA4 and the residual RMS are the mean and 95 % interval of the replicates in
    # defect_ensemble.csv (gc.uncertainty.estimate, recomputed here from the file), their
    # ratios to healthy Fieller's unpaired interval (independent noise streams).
    import pandas as pd

    out, df = study
    ens = pd.read_csv(out / "defect_ensemble.csv")
    n_rep = df.attrs["settings"]["replicates"]
    assert n_rep >= 2 and set(ens["replicate"]) == set(range(n_rep))
    for name, table in (("rectangular", df), ("smooth", df.attrs["smooth"])):
        sub = ens[ens["stiffness"] == name]
        assert len(sub) == len(WIDTHS) * n_rep  # one row per width x replicate
        healthy = {k: sub[sub["width_m"] == 0.0][k].to_numpy() for k in ("fm4", "na4")}
        for i, w in enumerate(WIDTHS):
            rows = sub[np.isclose(sub["width_m"], w, rtol=1e-12, atol=0)]
            for key in ("fm4", "na4", "residual_rms"):
                e = gc.uncertainty.estimate(rows[key].to_numpy())
                for col, value in (
                    (key, e.mean),
                    (f"{key}_ci_low", e.ci_low),
                    (f"{key}_ci_high", e.ci_high),
                ):
                    assert table[col].iloc[i] == pytest.approx(value, rel=1e-12), (name, w, col)
                assert table[f"{key}_ci_low"].iloc[i] < table[key].iloc[i]
            # The noise-free indicators: one number per design, the same in every row.
            for key in ("rms", "peak", "crest_factor", "kurtosis"):
                assert np.allclose(rows[key], table[key].iloc[i], rtol=1e-12, atol=0), key
            for key in ("fm4", "na4"):
                if i == 0:  # the reference
                    assert table[f"{key}_ratio_ci_low"].iloc[0] == 1.0
                    continue
                r = gc.uncertainty.ratio(rows[key].to_numpy(), healthy[key])
                assert table[f"{key}_ratio"].iloc[i] == pytest.approx(r.mean, rel=1e-12)
                assert table[f"{key}_ratio_ci_low"].iloc[i] == pytest.approx(r.ci_low, rel=1e-12)
                assert table[f"{key}_ratio_ci_high"].iloc[i] == pytest.approx(r.ci_high, rel=1e-12)


def test_the_response_is_periodic_so_its_indicators_are_one_number(study):
    # The pair is forced at the mesh frequency with one damaged tooth: its steady
    # response repeats every pinion revolution, so each revolution's RMS, peak, crest
    # factor and kurtosis are the same up to the solver's tolerance and the output grid.
    # 0.02: the quick run settles for one revolution only, and the lightly damped smooth
    # healthy pair keeps ~1 % of its start-up transient (the default run: below 2e-4).
    _, df = study
    for table in (df, df.attrs["smooth"]):
        assert np.all(table["revolution_spread"] < 0.02), table["revolution_spread"].tolist()


def test_the_noise_is_reproducible_from_the_seed(study):
    # Replicate r of width k draws from SeedSequence(seed, spawn_key=(k, r)): a run with
    # fewer replicates repeats the first ones exactly, another seed changes them.
    import pandas as pd

    _, df = study
    ens = df.attrs["ensemble"]
    few = tooth_defect_severity.run(
        None, widths=WIDTHS, quick=True, progress=False, smooth=False, replicates=3
    ).attrs["ensemble"]
    cols = ["width_m", "replicate", "fm4", "na4", "residual_rms"]
    pd.testing.assert_frame_equal(
        few[cols].reset_index(drop=True),
        ens[ens["replicate"] < 3][cols].reset_index(drop=True),
    )
    other = tooth_defect_severity.run(
        None, widths=WIDTHS, quick=True, progress=False, smooth=False, replicates=3, seed=1
    ).attrs["ensemble"]
    assert not np.allclose(other["fm4"], few["fm4"])
    assert np.allclose(other["kurtosis"], few["kurtosis"], rtol=1e-12, atol=0)


def test_the_headline_is_generated_from_the_table(study):
    from gearcore.studies.tooth_defect_severity import headline

    out, df = study
    text = (out / "defect_headline.md").read_text(encoding="utf-8")
    assert text == headline(df) and text.endswith("\n") and text.count("\n") == 1
    # The opening the README passage starts with (tests/test_quoted.py).
    assert text.startswith("Tooth defect study, mean [95 % CI]")
    s = df.attrs["settings"]
    assert f"over {s['replicates']} realizations" in text
    for table in (df, df.attrs["smooth"]):
        for i in (1, len(WIDTHS) - 1):
            lo, hi = table["fm4_ratio_ci_low"].iloc[i], table["fm4_ratio_ci_high"].iloc[i]
            word = "significant" if lo > 1.1 else "not significant"
            r = table["fm4_ratio"].iloc[i]
            h = 0.5 * (hi - lo)
            d = max(0, min(4, 1 - int(np.floor(np.log10(h)))))
            assert f"FM4 ×{r:.{d}f} [{lo:.{d}f}, {hi:.{d}f}] ({word})" in text
            assert f"kurtosis ×{table['kurtosis_ratio'].iloc[i]:.3g}" in text


def test_the_markdown_verdicts_match_the_numbers(study):
    out, df = study
    text = (out / "defect_severity.md").read_text()
    v = df.attrs["verdicts"]
    assert [x["claim"] for x in v[:4]] == [
        "The amplitude of the acceleration rises with the defect size",
        "The crest factor rises with the defect size",
        "The kurtosis rises with the defect size",
        "Kurtosis is a better indicator than the crest factor (a larger relative rise at "
        "every defect size)",
    ]
    expected = [bool(np.all(np.diff(df[k]) > 0)) for k in ("peak", "crest_factor", "kurtosis")]
    k_rise = df["kurtosis_ratio"].iloc[1:] - 1
    c_rise = df["crest_factor_ratio"].iloc[1:] - 1
    expected.append(bool(np.all(k_rise.to_numpy() > c_rise.to_numpy())))
    assert [x["holds"] for x in v[:4]] == expected
    smooth = df.attrs["smooth"]
    for table in (df, smooth):
        for x in table.attrs["verdicts"]:
            word = (
                ("Rises" if x["holds"] else "Does not rise monotonically")
                if x["claim"].startswith("(not")
                else ("Holds" if x["holds"] else "Does not hold")
            )
            assert f"* **{word}** — {x['claim']}: {x['evidence']}." in text
    assert smooth.attrs["verdicts"][2]["holds"] == bool(np.all(np.diff(smooth["kurtosis"]) > 0))
    assert "## The same with a smooth mesh stiffness" in text
    # The evidence quotes the table's numbers.
    assert f"{df['kurtosis'].iloc[-1]:.4g}" in text and f"{df['peak'].iloc[0]:.4g}" in text


def test_verdicts_follow_a_changed_table(study):
    # The verdicts are computed, not written: reverse the crest factor's trend and make
    # kurtosis the most sensitive indicator, and they change with it.
    _, df = study
    other = df.copy()
    other.attrs = dict(df.attrs)
    other["crest_factor"] = other["crest_factor"].to_numpy()[::-1]
    other["crest_factor_ratio"] = other["crest_factor"] / other["crest_factor"].iloc[0]
    other["kurtosis_ratio"] = 1.0 + 10 * np.arange(len(other))
    v = verdicts(other)
    assert v[1]["holds"] is False and "does not rise" in v[1]["evidence"]
    assert v[3]["holds"] is True


@pytest.mark.parametrize(
    "widths, match",
    [
        ([], "empty"),
        ([0.0], "at least one defect width > 0"),
        ([-0.001], r"widths\[0\]"),
        ([0.0, FACE], r"widths\[1\].*face width"),
        ([0.0, 2 * FACE], r"widths\[1\]"),
        ([0.001, 0.001], "repeated"),
        (["wide"], r"widths\[0\] must be a number"),
        ([float("nan")], r"widths\[0\]"),
        (0.002, "list of defect widths"),
    ],
)
def test_bad_widths_are_value_errors(widths, match, tmp_path):
    with pytest.raises(ValueError, match=match):
        tooth_defect_severity.run(tmp_path, widths=widths, quick=True, progress=False)
    assert not any(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"revolutions": 0}, "revolutions"),
        ({"settle": 0}, "settle"),
        ({"dt": -1.0}, "dt"),
        ({"noise": -0.1}, "noise"),
        ({"replicates": 0}, "replicates"),
        ({"revolutions": 2.5}, "revolutions"),
        ({"model": {"colour": 1}}, "unknown parameter"),
        ({"model": {"defects": []}}, "defects"),
    ],
)
def test_bad_settings_are_value_errors(kw, match):
    with pytest.raises(ValueError, match=match):
        tooth_defect_severity.run(None, **kw, progress=False)


def test_cli_study_defect(tmp_path, capsys, monkeypatch):
    import gearcore.studies
    from gearcore.cli import main

    # The command runs the study; a quick run of two widths keeps the test short.
    full = gearcore.studies.tooth_defect_severity.run
    monkeypatch.setattr(
        gearcore.studies.tooth_defect_severity,
        "run",
        lambda out: full(out, widths=[0.0, 0.2 * FACE], quick=True, progress=False),
    )
    assert main(["study", "defect", "--out", str(tmp_path / "d")]) == 0
    assert (tmp_path / "d" / "defect_severity.md").stat().st_size > 0
    assert "conclusions hold" in capsys.readouterr().out
