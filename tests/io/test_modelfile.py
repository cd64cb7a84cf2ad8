"""TOML model files: exact round trips and one clear message per problem."""

from __future__ import annotations

import numpy as np
import pytest

import gearcore as gc
from gearcore.io import model_file as mf


def every_kind():
    m = gc.Model()
    m.add_inertia("a", 0.1)
    m.add_inertia("b", 0.02)
    m.add_mass("x", 2.0)
    m.add_inertia("drive", 1.0)
    m.prescribe("drive", speed=50.0, harmonics=[(100.0, 1e-4, 0.5)])
    m.set_speed("a", 50.0)
    m.set_speed("b", 50.0)
    m.set_initial("x", position=1e-4, velocity=0.01)
    m.add_spring("shaft", "drive", "a", stiffness=500.0, damping=0.1)
    m.add_clutch_damper(
        "clutch",
        "a",
        "b",
        drive_stages=[(0.1, 50.0), (0.3, 800.0)],
        coast_stages=[(0.05, 40.0)],
        hysteresis={"drive": [0.5, 1.0], "coast": [0.4]},
    )
    m.add_clearance("gap", "x", stiffness=1e6, backlash=1e-3, damping=5.0, law="kelvin_voigt")
    m.add_drag("churn", "b", viscous=1e-4, coulomb=0.02, coulomb_speed=0.3)
    m.add_spring("mount", "x", stiffness=1e3)
    m.add_load("push", "x", mean=1.0, harmonics=[(30.0, 0.5, 0.0)])
    m.add_angle_load("engine", "a", reference="drive", mean=0.1, orders=[(2.0, 0.3, 0.1)])
    return m


def test_round_trip_of_every_kind_is_exact(tmp_path):
    m = every_kind()
    text = m.to_toml({"t_end": 0.05, "dt": 1e-4, "rtol": 1e-9})
    assert text == mf.to_toml(m, {"t_end": 0.05, "dt": 1e-4, "rtol": 1e-9})
    path = tmp_path / "model.toml"
    path.write_text(text, encoding="utf-8")
    m2, settings = gc.io.model_file.load_model(path, with_settings=True)
    assert mf.to_toml(m2, settings) == text
    assert settings == {"t_end": 0.05, "dt": 1e-4, "rtol": 1e-9}
    assert m2.elements == m.elements and m2.dofs == m.dofs and m2.loads == m.loads
    a = gc.simulate(m, **settings)
    b = gc.simulate(m2, **settings)
    for dof in m.dofs:
        assert np.array_equal(a.position(dof), b.position(dof))
    assert "# kg m²" in text and "# N m/rad" in text  # units stated per key


@pytest.mark.parametrize(
    "text, messages",
    [
        ("[[dof]]\nname = 'a'\ninertia = 'heavy'\n", ["dof[0]", "inertia"]),
        (
            "[[dof]]\nname = 'a'\ninertia = 1.0\ncolour = 'red'\n",
            [":4: dof[0].colour: unknown key"],
        ),
        ("[[dof]]\nname = 'a'\ninertia = -1.0\n", ["inertia", "-1"]),
        (
            "[[dof]]\nname = 'a'\ninertia = 1.0\n\n[[element]]\nname = 's'\nkind = 'spring'\n"
            "a = 'a'\nb = 'ghost'\nstiffness = 1.0\n",
            [":9: element[0].b: unknown DOF 'ghost'"],
        ),
        (
            "[[dof]]\nname = 'a'\ninertia = 1.0\n\n[[element]]\nname = 's'\nkind = 'rubber'\na = 'a'\n",
            [":7: element[0].kind: unknown kind 'rubber'"],
        ),
        (
            "[[dof]]\nname = 'a'\ninertia = 1.0\n\n[[element]]\nname = 's'\nkind = 'spring'\na = 'a'\n",
            ["element[0]: missing key 'stiffness'"],
        ),
        (
            "[[dof]]\nname = 'a'\ninertia = 1.0\n[simulation]\nt_end = 1.0\nspeedup = 3\n",
            ["simulation[0].speedup: unknown key"],
        ),
        (
            "[[dof]]\nname = 'a'\ninertia = 1.0\n[[load]]\nname = 'l'\nkind = 'load'\ndof = 'a'\n"
            "harmonics = [" + ", ".join(["[1.0, 1.0, 0.0]"] * 100_001) + "]\n",
            ["harmonics: array of 100001 entries"],
        ),
        ("[[dof]\nname = 'a'\n", ["not valid TOML", "line 1"]),
        ("[dof]\nname = 'a'\ninertia = 1.0\n", ["write [[dof]]"]),
        ("[[dof]]\nname = 'a'\ninertia = 1.0\nmass = 2.0\n", ["exactly one of inertia"]),
    ],
)
def test_malformed_files_give_one_clear_message_each(text, messages):
    with pytest.raises(ValueError) as info:
        mf.read_model(text, "bad.toml")
    msg = str(info.value)
    assert msg.startswith("bad.toml")
    for part in messages:
        assert part in msg, msg


def test_all_problems_reported_together():
    text = (
        "[[dof]]\nname = 'a'\ninertia = 1.0\nfoo = 1\n\n[[element]]\nname = 's'\n"
        "kind = 'spring'\na = 'a'\nstiffness = 1.0\nbar = 2\n"
    )
    with pytest.raises(ValueError) as info:
        mf.read_model(text, "m.toml")
    lines = str(info.value).splitlines()
    assert len(lines) == 2 and "m.toml:4" in lines[0] and "m.toml:11" in lines[1]


def test_no_code_runs_from_a_file():
    text = "[[dof]]\nname = \"__import__('os').system('touch /tmp/pwned')\"\ninertia = 1.0\n"
    m, _ = mf.read_model(text)
    assert m.dofs == ["__import__('os').system('touch /tmp/pwned')"]  # just a name


def test_cli_run_and_modal(tmp_path, capsys):
    from gearcore.cli import main

    path = tmp_path / "r2.toml"
    path.write_text(mf.to_toml(gc.presets.rattle_benchmark("R2"), {"t_end": 0.05, "dt": 1e-4}))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    for name in ("signals.csv", "summary.md", "velocity.png", "force.png"):
        assert (out / name).stat().st_size > 0
    assert "| mesh |" in (out / "summary.md").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "r2.toml"]  # only under --out
    assert main(["modal", str(path)]) == 0
    assert "frequency_hz" in capsys.readouterr().out


def test_cli_exit_codes(tmp_path, capsys):
    from gearcore.cli import main

    bad = tmp_path / "bad.toml"
    bad.write_text("[[dof]]\nname = 'a'\ninertia = -1.0\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gearcore: error: ") and "bad.toml:3" in err and "Traceback" not in err
    assert main(["modal", str(tmp_path / "missing.toml")]) == 2
    nodt = tmp_path / "nodt.toml"
    nodt.write_text(mf.to_toml(gc.presets.rattle_benchmark("R2")))
    assert main(["run", str(nodt), "--out", str(tmp_path / "o")]) == 2
    assert "--t-end" in capsys.readouterr().err
    # A solver failure: exit 1, the partial signals written.
    starved = tmp_path / "starved.toml"
    starved.write_text(
        mf.to_toml(gc.presets.rattle_benchmark("R2"), {"t_end": 0.5, "dt": 1e-4, "max_steps": 200})
    )
    assert main(["run", str(starved), "--out", str(tmp_path / "s")]) == 1
    assert (tmp_path / "s" / "signals.csv").stat().st_size > 0
    assert "solver failed" in capsys.readouterr().err


def test_cli_sweep(tmp_path, capsys):
    from gearcore.cli import main

    path = tmp_path / "r2.toml"
    path.write_text(mf.to_toml(gc.presets.rattle_benchmark("R2"), {"t_end": 0.1, "dt": 1e-4}))
    out = tmp_path / "sweep"
    code = main(
        [
            "sweep",
            str(path),
            "--set",
            "clutch.stiffness=100:900:3",
            "--rms",
            "loose",
            "--impacts",
            "mesh",
            "--window",
            "0.05,0.1",
            "--out",
            str(out),
        ]
    )
    assert code == 0, capsys.readouterr().err
    text = (out / "sweep.csv").read_text()
    assert "clutch.stiffness" in text and "loose.rms" in text
    assert (out / "loose.rms.png").stat().st_size > 0
    assert (
        main(
            [
                "sweep",
                str(path),
                "--set",
                "clutch.stiffness=1:x",
                "--rms",
                "loose",
                "--out",
                str(out),
            ]
        )
        == 2
    )
    assert (
        main(["sweep", str(path), "--set", "clutch.stiff=1,2", "--rms", "loose", "--out", str(out)])
        == 2
    )
    assert "clutch.stiff" in capsys.readouterr().err


# -- gear meshes ------------------------------------------------------------------------
def _round_trip(m, settings):
    text = mf.to_toml(m, settings)
    m2, s2 = mf.read_model(text, "gear.toml")
    assert s2 == settings
    assert mf.to_toml(m2, s2) == text  # the file reads back to the same file
    return text, m2


def test_gear_pair_6dof_with_defects_round_trips_and_simulates_identically():
    from gearcore import gears
    from gearcore.presets.gear_pair import gear_pair_6dof

    defects = [
        gears.ToothDefect("pinion", 0, 0.0046),
        gears.ToothDefect("gear", 7, 0.002, depth=2e-6, k_unit=5e9),
    ]
    m = gear_pair_6dof(defects=defects)
    settings = {"t_end": 0.02, "dt": 5e-5}
    text, m2 = _round_trip(m, settings)
    assert 'kind = "gear_mesh"' in text and 'pinion = "pinion"' in text
    p, p2 = m.parameters("mesh"), m2.parameters("mesh")
    assert p2.keys() == p.keys()
    assert p2["pair"] == p["pair"] and p2["stiffness"] == p["stiffness"]
    assert list(p2["defects"]) == defects and p2["lateral"] == ("pinion_y", "gear_y")
    a, b = gc.simulate(m, **settings), gc.simulate(m2, **settings)
    for dof in m.dofs:  # the same model: bit-identical runs
        assert np.array_equal(a.acceleration(dof), b.acceleration(dof)), dof
    assert np.array_equal(a.force("mesh"), b.force("mesh"))
    assert a.stats == b.stats


def test_every_gear_mesh_option_round_trips():
    from gearcore import gears

    deg = np.pi / 180
    pinion = gears.Gear(19, 2e-3, 20 * deg, 0.015, profile_shift=0.25)
    wheel = gears.Gear(47, 2e-3, 20 * deg, 0.018, profile_shift=-0.1, addendum=0.95)
    pair = gears.GearPair(pinion, wheel, centre_distance=0.0665)
    P = pair.mesh_period
    phases = np.arange(8) * P / 8
    table = gears.mesh_table(
        phases,
        3e8 * (1 + 0.1 * np.cos(2 * np.pi * phases / P)),
        P,
        contact_ratio=pair.contact_ratio,
    )
    table = table.with_error([0.0, table.contact_length], [1e-6, -1e-6])
    m = gc.Model()
    m.add_inertia("p", 1e-4)
    m.add_inertia("g", 9e-4)
    m.add_mass("gy", 1.5)
    m.set_speed("p", 100.0)
    m.set_speed("g", 100.0 * pair.base_radii[0] / pair.base_radii[1])
    m.add_spring("bearing", "gy", stiffness=1e8, damping=500.0)
    m.add_gear_mesh(
        "mesh",
        "p",
        "g",
        pair=pair,
        stiffness=table,
        backlash=5e-5,
        damping=400.0,
        law="kelvin_voigt",
        phase_offset=0.01,
        pinion_errors=[1e-6] + [0.0] * 18,
        gear_errors=[0.0] * 46 + [-2e-6],
        defects=[gears.ToothDefect("pinion", 3, 0.003, depth=1e-6)],
        error_in_damping=True,
        jump_threshold=0.1,
        jump_width=0.03,
        lateral=(None, "gy"),
        face_width=0.015,
    )
    # Without a pair: base radii, teeth and a rectangular wave of its own.
    m.add_inertia("q", 1e-4)
    m.add_gear_mesh(
        "bare",
        "g",
        "q",
        base_radii=(0.04, 0.02),
        teeth=(40, 20),
        stiffness=gears.rectangular_wave(1.6, 2 * np.pi / 40, mean=2e8),
        backlash=1e-4,
    )
    m.add_load("drive", "p", mean=5.0)
    settings = {"t_end": 0.01, "dt": 1e-4}
    text, m2 = _round_trip(m, settings)
    assert 'lateral = ["", "gy"]' in text and "centre_distance = 0.0665" in text
    assert "error = [[" in text  # the table's error profile is written
    for name in ("mesh", "bare"):
        p, p2 = m.parameters(name), m2.parameters(name)
        assert p2.keys() == p.keys()
        for key in p:
            assert p2[key] == p[key], key
    a, b = gc.simulate(m, **settings), gc.simulate(m2, **settings)
    assert np.array_equal(a.position("p"), b.position("p"))
    assert np.array_equal(a.force("mesh"), b.force("mesh"))


GEAR_HEAD = (
    "[[dof]]\nname = 'p'\ninertia = 1e-4\n\n[[dof]]\nname = 'g'\ninertia = 1e-3\n\n"
    "[[element]]\nname = 'mesh'\nkind = 'gear_mesh'\npinion = 'p'\ngear = 'g'\n"
)
GEAR = "{ teeth = 20, module = 0.003, pressure_angle = 0.349, face_width = 0.02 }"
WHEEL = "{ teeth = 31, module = 0.003, pressure_angle = 0.349, face_width = 0.02 }"


@pytest.mark.parametrize(
    "body, messages",
    [
        (
            f"pair = {{ pinion = {GEAR} }}\n",
            [
                ":14: element[0].pair: pair needs exactly one of gear = { ... } (a gear pair) or rack"
            ],
        ),
        (
            f"pair = {{ pinion = {GEAR}, gear = {WHEEL}, colour = 1 }}\n",
            [":14: element[0].pair: pair: unknown key(s) ['colour']"],
        ),
        (
            f"pair = {{ pinion = {GEAR.replace('20', '20.5')}, gear = {WHEEL} }}\n",
            [":14: element[0].pair: pair.pinion:", "teeth"],
        ),
        (
            f"pair = {{ pinion = {GEAR}, gear = {{ teeth = 31 }} }}\n",
            [
                ":14: element[0].pair: pair.gear: missing key(s) ['module', 'pressure_angle', 'face_width']"
            ],
        ),
        ("pair = 3\n", [":14: element[0].pair: pair must be a table"]),
        (
            "teeth = [20, 31]\nbase_radii = [0.03, 0.045]\nstiffness = { period = 0.314 }\n",
            [":16: element[0].stiffness: stiffness: missing key(s) ['knots', 'stiffness']"],
        ),
        (
            "teeth = [20, 31]\nbase_radii = [0.03, 0.045]\n"
            "stiffness = { period = 0.3141592653589793, knots = [0.0, 0.5], stiffness = [[1e8, 0.0]] }\n",
            [":16: element[0].stiffness: stiffness:", "shape"],
        ),
        (
            f"pair = {{ pinion = {GEAR}, gear = {WHEEL} }}\ndefects = [{{ gear = 'rack', tooth = 0, "
            "width = 0.001 }]\n",
            [":15: element[0].defects: defects[0]:", "'rack'"],
        ),
        (
            f"pair = {{ pinion = {GEAR}, gear = {WHEEL} }}\ndefects = [{{ gear = 'pinion', "
            "width = 0.001 }]\n",
            [":15: element[0].defects: defects[0]: missing key(s) ['tooth']"],
        ),
        (
            f"pair = {{ pinion = {GEAR}, gear = {WHEEL} }}\ndefects = [{{ gear = 'pinion', tooth = 99, "
            "width = 0.001 }]\n",
            ["element[0]:", "99"],
        ),
        (
            f"pair = {{ pinion = {GEAR}, gear = {WHEEL} }}\nlateral = ['ghost', '']\n",
            [":15: element[0].lateral: lateral: unknown DOF 'ghost'"],
        ),
        (
            f"pair = {{ pinion = {GEAR}, gear = {WHEEL} }}\nlateral = ['p']\n",
            [":15: element[0].lateral: lateral must be two DOF names"],
        ),
    ],
)
def test_malformed_gear_meshes_give_located_messages(body, messages):
    with pytest.raises(ValueError) as info:
        mf.read_model(GEAR_HEAD + body, "gear.toml")
    msg = str(info.value)
    assert msg.startswith("gear.toml")
    for part in messages:
        assert part in msg, msg


def test_a_gear_mesh_needs_its_gear_dof():
    text = GEAR_HEAD.replace("gear = 'g'\n", "") + f"pair = {{ pinion = {GEAR}, gear = {WHEEL} }}\n"
    with pytest.raises(ValueError, match=r"element\[0\]: missing key 'gear' for kind 'gear_mesh'"):
        mf.read_model(text, "gear.toml")


def test_the_dual_idler_rack_round_trips_and_simulates_identically():
    # Rack meshes (a GearPair with a Rack, RackErrors with every kind of error, carrier
    # DOF, extra terms) and a gear mesh with extra terms: the same file text, the same
    # objects, bit-identical runs.
    from gearcore import gears

    pitch = gc.presets.dual_idler_geometry()["rack"].pitch
    errors = (
        gears.RackErrors(pitch)
        .with_pitch_gap(8, 1e-4, spread=[0.5])
        .with_centre_distance_step(12, 2e-5)
    )
    errors = gears.RackErrors(
        pitch,
        pitch_deviations={**errors.pitch_deviations, 30: -2e-6},
        centre_steps=errors.centre_steps,
        centre_drifts=[(0.5, 0.9, 1e-5)],
    )
    m = gc.presets.dual_idler_rack(floating=True, errors=errors)
    text, m2 = _round_trip(m, {"t_end": 0.01, "dt": 5e-5})
    assert text.count('kind = "rack_mesh"') == 2 and "rack = {" in text
    assert "centre_drifts = [[0.5, 0.9, 1e-05]]" in text
    for e in ("rack_mesh_1", "rack_mesh_2", "gear_mesh_2"):
        p, p2 = m.parameters(e), m2.parameters(e)
        assert p2.keys() == p.keys(), e
        for key in p:
            assert p2[key] == p[key], (e, key)
    assert m2.parameters("rack_mesh_1")["errors"] == errors
    a, b = gc.simulate(m, 0.01, 5e-5), gc.simulate(m2, 0.01, 5e-5)
    for dof in m.dofs:
        assert np.array_equal(a.acceleration(dof), b.acceleration(dof)), dof
    assert a.stats == b.stats


RACK_HEAD = (
    "[[dof]]\nname = 'idler'\ninertia = 1e-2\n\n[[dof]]\nname = 'car'\nmass = 10.0\n\n"
    "[[element]]\nname = 'rm'\nkind = 'rack_mesh'\ngear = 'idler'\n"
)
RACK = "{ module = 0.008, pressure_angle = 0.349, face_width = 0.03 }"
IDLER = "{ teeth = 19, module = 0.008, pressure_angle = 0.349, face_width = 0.03 }"


@pytest.mark.parametrize(
    "body, messages",
    [
        (
            f"pair = {{ pinion = {IDLER}, gear = {IDLER}, rack = {RACK} }}\n",
            [":13: element[0].pair: pair needs exactly one of gear"],
        ),
        (
            f"pair = {{ pinion = {IDLER}, rack = {{ module = 0.008 }} }}\n",
            [":13: element[0].pair: pair.rack: missing key(s) ['pressure_angle', 'face_width']"],
        ),
        (
            f"pair = {{ pinion = {IDLER}, rack = {RACK} }}\nerrors = {{ pitch = 0.025, colour = 1 }}\n",
            [":14: element[0].errors: errors: unknown key(s) ['colour']"],
        ),
        (
            f"pair = {{ pinion = {IDLER}, rack = {RACK} }}\n"
            "errors = { pitch = 0.025, pitch_deviations = [[1.5, 1e-5]] }\n",
            [":14: element[0].errors: errors.pitch_deviations: tooth must be an integer, got 1.5"],
        ),
        (
            f"pair = {{ pinion = {IDLER}, rack = {RACK} }}\n"
            "errors = { pitch = 0.025, centre_steps = [[0.1]] }\n",
            [":14: element[0].errors: errors.centre_steps must be an array of 2-element arrays"],
        ),
        (
            f"pair = {{ pinion = {IDLER}, rack = {RACK} }}\ncarrier = 'ghost'\n",
            [":14: element[0].carrier: unknown DOF 'ghost'"],
        ),
        (
            f"pair = {{ pinion = {IDLER}, rack = {RACK} }}\nextra_terms = [['ghost', 1.0]]\n",
            [":14: element[0].extra_terms: extra_terms: unknown DOF 'ghost'"],
        ),
    ],
)
def test_malformed_rack_meshes_give_located_messages(body, messages):
    with pytest.raises(ValueError) as info:
        mf.read_model(RACK_HEAD + body, "rack.toml")
    msg = str(info.value)
    assert msg.startswith("rack.toml")
    for part in messages:
        assert part in msg, msg


def test_a_rack_mesh_file_simulates():
    text = RACK_HEAD + (
        f"pair = {{ pinion = {IDLER}, rack = {RACK} }}\ncarrier = 'car'\n"
        "backlash = 1e-4\ndamping = 500.0\n"
        "errors = { pitch = 0.025132741228718346, pitch_deviations = [[3, 1e-5]] }\n"
    )
    m = mf.read_model(text, "rack.toml")[0]
    assert m.element_kind("rm") == "gear_mesh"
    assert m.parameters("rm")["errors"].pitch_deviations == {3: 1e-5}
    assert mf.read_model(mf.to_toml(m))[0].parameters("rm") == m.parameters("rm")
