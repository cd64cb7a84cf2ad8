"""The main job (README Quick start) end to end on a short run."""

import pytest

from gearcore.cli import main


def test_demo_writes_its_files(tmp_path, capsys):
    from gearcore.studies.demo import run_demo

    rows = run_demo(tmp_path, t_end=0.1, dt=1e-4)
    for name in ("rattle.png", "rattle.md", "rattle_R1.csv", "rattle_R2.csv"):
        assert (tmp_path / name).stat().st_size > 0
    assert rows["R2"]["impacts_per_s"] > 0
    assert "| R2 | 15.44 |" in (tmp_path / "rattle.md").read_text()


def test_cli_bad_output_folder_is_exit_2(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["demo", "--out", str(blocker / "sub")]) == 2
    assert "gearcore: error:" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["clutch", "defect", "rack", "all"])
def test_cli_study_bad_output_folder_is_exit_2(tmp_path, capsys, name):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["study", name, "--out", str(blocker / "sub")]) == 2
    assert "gearcore: error:" in capsys.readouterr().err


def _quick_studies(monkeypatch):
    """The studies shortened (the commands' wiring is under test, not the studies)."""
    import gearcore.studies
    from gearcore.presets.gear_pair import GEAR_PAIR_6DOF
    from gearcore.studies.clutch_stiffness import VARIANTS

    clutch, defect = (
        gearcore.studies.clutch_stiffness_sweep,
        gearcore.studies.tooth_defect_severity.run,
    )
    rack = gearcore.studies.rack_defects.run
    rattle_map = gearcore.studies.rattle_map.run
    calibration = gearcore.studies.clutch_calibration.run
    face = GEAR_PAIR_6DOF["face_width"]
    monkeypatch.setattr(
        gearcore.studies.clutch_stiffness,
        "clutch_stiffness_sweep",
        lambda out, **kw: clutch(
            out,
            stiffnesses=[0.2, 15.44],
            variants=VARIANTS[:1],
            t_end=0.2,
            replicates=2,
            rtols=(1e-8,),
            progress=False,
        ),
    )
    monkeypatch.setattr(
        gearcore.studies.tooth_defect_severity,
        "run",
        lambda out, **kw: defect(out, widths=[0.0, 0.2 * face], quick=True, progress=False),
    )
    monkeypatch.setattr(
        gearcore.studies.rack_defects, "run", lambda out, **kw: rack(out, quick=True)
    )
    monkeypatch.setattr(
        gearcore.studies.rattle_map,
        "run",
        lambda out, **kw: rattle_map(
            out,
            stiffnesses=(0.1, 3.0),
            accelerations=(100.0, 300.0),
            readings=gearcore.studies.rattle_map.READINGS[:1],
            replicates=2,
            t_end=0.4,
            progress=False,
        ),
    )
    monkeypatch.setattr(
        gearcore.studies.clutch_calibration,
        "run",
        lambda out, **kw: calibration(
            out,
            orders=(1,),
            stiffnesses=(0.1, 0.4, 0.5, 15.44),
            grid=2,
            max_evaluations=1,
            t_end=0.2,
            check_rtols=(),
            progress=False,
        ),
    )


MAP_FILES = (
    "clutch_map.md",
    "clutch_map.csv",
    "clutch_map_limits.csv",
    "clutch_map_headline.md",
    "clutch_map.png",
    "clutch_beta.png",
    "clutch_calibration.md",
    "clutch_calibration.csv",
    "clutch_calibration_unknowns.csv",
    "clutch_calibration.png",
)
RACK_FILES = (
    "rack_defects.md",
    "rack_defects.csv",
    "rack_acceleration.png",
    "rack_errors.png",
    "rack_severity.png",
)


def test_cli_study_all_writes_each_study_in_its_folder(tmp_path, capsys, monkeypatch):
    _quick_studies(monkeypatch)
    assert main(["study", "all", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "clutch" / "clutch_sweep.md").stat().st_size > 0
    for name in MAP_FILES:
        assert (tmp_path / "clutch" / name).stat().st_size > 0
    for name in (
        "defect_severity.md",
        "defect_severity.csv",
        "defect_time.png",
        "defect_spectra.png",
        "defect_indicators.png",
    ):
        assert (tmp_path / "defect" / name).stat().st_size > 0
    for name in RACK_FILES:
        assert (tmp_path / "rack" / name).stat().st_size > 0
    out = capsys.readouterr().out
    assert "clutch/clutch_sweep.md" in out and "defect/defect_severity.md" in out
    assert "clutch/clutch_map.md" in out and "clutch_calibration.md" in out
    assert "rack/rack_defects.md" in out


def test_main_job_includes_the_defect_and_rack_studies(tmp_path, monkeypatch):
    from gearcore.studies import demo

    _quick_studies(monkeypatch)
    monkeypatch.setattr(demo, "run_demo", lambda out: {})  # the benchmark cases: tested above
    result = demo.run_main_job(tmp_path, progress=False)
    assert (tmp_path / "defect" / "defect_severity.md").stat().st_size > 0
    assert len(result["defect"]) == 2 and "verdicts" in result["defect"].attrs
    assert (tmp_path / "rack" / "rack_defects.md").stat().st_size > 0
    assert set(result["rack"].variant) == {"rigid", "floating"}
    assert len(result["map"]) == 4 and (tmp_path / "clutch" / "clutch_map.png").stat().st_size > 0
    assert set(result["calibration"]) == {1}
    assert (tmp_path / "clutch" / "clutch_calibration.md").stat().st_size > 0


def test_cli_study_calibrate_runs_the_calibration_alone(tmp_path, capsys, monkeypatch):
    _quick_studies(monkeypatch)
    assert main(["study", "calibrate", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "clutch_calibration.md").stat().st_size > 0
    assert not (tmp_path / "clutch_sweep.md").exists()
    assert "order 1:" in capsys.readouterr().out
