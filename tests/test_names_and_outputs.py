"""Names with control characters are refused at the model (a saved Solution with them
could never be loaded, a model file would not round-trip); the CLI's output files stay
in --out whatever the names in the model, it says what it overwrote, and a --set given
twice is an error (issue #21)."""

from __future__ import annotations

import numpy as np
import pytest
import tomllib

import gearcore as gc
from gearcore import gears
from gearcore.cli import main
from gearcore.io import model_file as mf
from gearcore.io import model_writer

BAD = [
    "a\x00b",
    "line\nbreak",
    "tab\there",
    "esc\x1b[31m",
    "del\x7f",
    "c1\x85",
    "sep\u2028x",
    "surrogate\ud800",
]


def _two():
    m = gc.Model()
    m.add_inertia("p", 2e-4)
    m.add_inertia("g", 7e-4)
    m.add_mass("x", 1.0)
    return m


PAIR = gears.GearPair(gears.Gear(20, 3e-3, 0.349, 0.02), gears.Gear(31, 3e-3, 0.349, 0.02))
RACK = gears.GearPair(gears.Gear(20, 3e-3, 0.349, 0.02), gears.Rack(3e-3, 0.349, 0.02))
CALLS = {
    # method -> (argument named in the message, a call with ``bad`` in that argument)
    "add_inertia": ("name", lambda m, bad: m.add_inertia(bad, 1.0)),
    "add_mass": ("name", lambda m, bad: m.add_mass(bad, 1.0)),
    "add_spring": ("name", lambda m, bad: m.add_spring(bad, "p", "g", stiffness=1.0)),
    "add_spring a": ("a", lambda m, bad: m.add_spring("s", bad, "g", stiffness=1.0)),
    "add_spring b": ("b", lambda m, bad: m.add_spring("s", "p", bad, stiffness=1.0)),
    "add_drag": ("name", lambda m, bad: m.add_drag(bad, "p", viscous=1.0)),
    "add_clearance": (
        "name",
        lambda m, bad: m.add_clearance(bad, "p", "g", stiffness=1.0, backlash=0.1),
    ),
    "add_clutch_damper": (
        "name",
        lambda m, bad: m.add_clutch_damper(bad, "p", "g", drive_stages=[(0.1, 50.0)]),
    ),
    "add_gear_mesh": ("name", lambda m, bad: m.add_gear_mesh(bad, "p", "g", pair=PAIR)),
    "add_gear_mesh lateral": (
        "lateral[0]",
        lambda m, bad: m.add_gear_mesh("mesh", "p", "g", pair=PAIR, lateral=(bad, None)),
    ),
    "add_rack_mesh": ("name", lambda m, bad: m.add_rack_mesh(bad, "p", pair=RACK)),
    "add_rack_mesh rack": ("rack", lambda m, bad: m.add_rack_mesh("r", "p", pair=RACK, rack=bad)),
    "add_load": ("name", lambda m, bad: m.add_load(bad, "p", mean=1.0)),
    "add_load dof": ("dof", lambda m, bad: m.add_load("l", bad, mean=1.0)),
    "add_angle_load": ("name", lambda m, bad: m.add_angle_load(bad, "p", mean=1.0)),
    "add_angle_load reference": (
        "reference",
        lambda m, bad: m.add_angle_load("l", "p", reference=bad, mean=1.0),
    ),
    "prescribe": ("dof", lambda m, bad: m.prescribe(bad, speed=1.0)),
}


@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize("method", list(CALLS))
def test_names_with_control_characters_are_refused(method, bad):
    what, call = CALLS[method]
    m = _two()
    with pytest.raises(ValueError) as info:
        call(m, bad)
    msg = str(info.value)
    assert msg.startswith(f"{what} must not contain control characters (U+") and repr(bad) in msg
    assert m.dofs == ["p", "g", "x"] and m.elements == [] and m.loads == []


def test_names_beyond_ascii_still_work_and_round_trip(tmp_path):
    name = 'Zahnrad ü → 歯車 (5 %) "q" \\ .'
    m = gc.Model()
    m.add_inertia(name, 1.0)
    m.add_inertia("b", 1.0)
    m.add_spring("s/../x", name, "b", stiffness=10.0)
    m.set_initial(name, velocity=1.0)
    sol = gc.simulate(m, t_end=0.01, dt=1e-3)
    back = gc.load_solution(sol.save(tmp_path / "sol"))
    np.testing.assert_array_equal(back.velocity(name), sol.velocity(name))
    assert mf.to_toml(mf.read_model(mf.to_toml(m))[0]) == mf.to_toml(m)


def test_toml_strings_escape_control_characters():
    # Names cannot hold them any more, but the writer stays valid for any string.
    text = 'a\x00b\n\t\x1b\x7f"\\'
    assert tomllib.loads(f"x = {model_writer._toml_value(text)}")["x"] == text


# -- the CLI's outputs ------------------------------------------------------------------
def _escaping_model(tmp_path):
    """A DOF named with ../ and one with an absolute path: each sweep metric's figure was
    written to that path."""
    outside = tmp_path / "outside"
    outside.mkdir()
    m = gc.Model()
    m.add_inertia("drive", 1.0)
    m.prescribe("drive", speed=10.0, harmonics=[(30.0, 1e-3, 0.0)])
    for name in ("../escape", str(outside / "abs"), "../escape."):
        m.add_inertia(name, 0.1)
        m.add_spring(f"k{len(m.elements)}", "drive", name, stiffness=100.0, damping=0.5)
    path = tmp_path / "model.toml"
    path.write_text(mf.to_toml(m, {"t_end": 0.05, "dt": 1e-3}))
    return path, outside


def _files(folder):
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


def test_sweep_figures_stay_in_out_whatever_the_dof_names(tmp_path, capsys):
    path, outside = _escaping_model(tmp_path)
    out = tmp_path / "work" / "out"
    args = [
        "sweep",
        str(path),
        "--set",
        "k0.stiffness=50,100",
        "--rms",
        "../escape",
        "--rms",
        str(outside / "abs"),
        "--rms",
        "../escape.",
        "--out",
        str(out),
    ]
    assert main(args) == 0, capsys.readouterr().err
    stdout = capsys.readouterr().out
    abs_stem = str(outside / "abs").replace("/", "_")
    assert _files(out) == sorted(
        ["sweep.csv", "sweep.md", "___escape.rms.png", f"{abs_stem}.rms.png", "___escape..rms.png"]
    )
    assert _files(outside) == [] and _files(tmp_path / "work") == [
        f"out/{f}" for f in _files(out)
    ]  # nothing beside or above out
    assert not (tmp_path / "escape.rms.png").exists()
    assert "figure names made safe: '../escape.rms' -> ___escape.rms.png" in stdout
    # A second run into the same folder says what it overwrote.
    assert main(args) == 0
    err = capsys.readouterr().err
    assert f"gearcore: note: overwrote 5 earlier output(s) in {out}: " in err
    assert "sweep.csv" in err


def test_sweep_file_names_are_unique_and_refuse_symlinks_out(tmp_path):
    from pathlib import Path

    from gearcore.cli import _file_name, _InputError

    used: set[str] = set()
    names = [_file_name(tmp_path, s, ".png", used).name for s in ("a/b", "a_b", "A_B", "..", "")]
    assert names == ["a_b.png", "a_b-2.png", "A_B-3.png", "__.png", "_.png"]
    target = tmp_path / "elsewhere.png"
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "x.png").symlink_to(target)
    with pytest.raises(_InputError, match="resolves outside the output folder"):
        _file_name(Path(tmp_path / "out"), "x", ".png", set())


def test_a_second_set_of_the_same_name_is_an_error(tmp_path, capsys):
    path = tmp_path / "r2.toml"
    path.write_text(mf.to_toml(gc.presets.rattle_benchmark("R2"), {"t_end": 0.02, "dt": 1e-4}))
    rc = main(
        [
            "sweep",
            str(path),
            "--set",
            "clutch.stiffness=100,200",
            "--set",
            "clutch.stiffness=300",
            "--rms",
            "loose",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    assert rc == 2
    err = capsys.readouterr().err
    assert "--set clutch.stiffness is given twice (the second: 'clutch.stiffness=300')" in err
    assert not (tmp_path / "o").exists()


def test_run_says_what_it_overwrote_and_leaves_other_files(tmp_path, capsys):
    path = tmp_path / "r2.toml"
    path.write_text(mf.to_toml(gc.presets.rattle_benchmark("R2"), {"t_end": 0.02, "dt": 1e-4}))
    out = tmp_path / "o"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    assert main(["run", str(path), "--out", str(out)]) == 0
    assert "overwrote" not in capsys.readouterr().err
    assert main(["run", str(path), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert (
        "overwrote 4 earlier output(s) in " + str(out) + ": force.png, signals.csv, "
        "summary.md, velocity.png"
    ) in err
    assert (out / "mine.txt").read_text() == "keep"


def test_analyze_tsa_figures_stay_in_out_whatever_the_channel_names(tmp_path, capsys):
    # CSV headers name the channels, and each gets a tsa_<channel>.png.
    fs, teeth = 2048.0, 7
    t = np.arange(int(2 * fs)) / fs
    theta = -1.0 + 2 * np.pi * 10 * t
    rec = gc.Recording(
        {"../../evil": np.cos(teeth * theta), "/abs/x": np.sin(theta), "tacho": np.sin(theta)},
        fs,
        tacho="tacho",
    )
    src = rec.to_csv(tmp_path / "rec.csv")
    out = tmp_path / "deep" / "out"
    rc = main(
        [
            "analyze",
            str(src),
            "--time",
            "t",
            "--tacho",
            "tacho",
            "--teeth",
            str(teeth),
            "--out",
            str(out),
        ]
    )
    assert rc == 0, capsys.readouterr().err
    names = _files(out)
    assert "tsa_.._.._evil.png" in names and "tsa__abs_x.png" in names  # no "/" left
    assert _files(tmp_path / "deep") == [f"out/{n}" for n in names]
