"""The model as data: records (gearcore.model.specs) are the model's one source of truth.

A model rebuilt from its records (from_specs, pickle, copy, the repr, a solution's
snapshot, a sweep variant) must be the same network: same names, same parameters, and a
bit-identical simulation. Records are frozen, keyword-only, and check their own types.
"""

from __future__ import annotations

import dataclasses
import pathlib
import pickle
import re

import numpy as np
import pytest

import gearcore as gc
from gearcore import gears
from gearcore.model import Model, paths, specs

deg = gc.units.deg


def rich_model() -> Model:
    """Every record kind, motion and initial state in one model."""
    m = gc.Model()
    m.add_inertia("crank", 1.0)
    m.prescribe("crank", speed=80.0, harmonics=[(80.0, 1e-3, 0.2)])
    m.add_inertia("flywheel", 0.07)
    m.set_speed("flywheel", 80.0)
    m.add_inertia("input", 0.005)
    m.set_speed("input", 80.0)
    m.set_initial("input", velocity=80.5)
    m.add_inertia("loose", 2e-4)
    m.set_speed("loose", 80.0 * 31 / 20)
    m.add_mass("slider", 0.5)
    m.set_initial("slider", position=1e-6)
    m.add_spring("shaft", "crank", "flywheel", stiffness=500.0, damping=0.1)
    m.add_clutch_damper(
        "clutch",
        "flywheel",
        "input",
        drive_stages=[(9 * deg, 0.2 / deg), (20 * deg, 15.0 / deg)],
        hysteresis={"drive": [1.2, 2.0], "coast": 1.0},
        damping=[0.0, 0.1],
    )
    pair = gears.GearPair(
        gears.Gear(20, 3e-3, 20 * deg, 0.02), gears.Gear(31, 3e-3, 20 * deg, 0.02)
    )
    m.add_gear_mesh(
        "mesh",
        "input",
        "loose",
        pair=pair,
        backlash=1e-4,
        damping=300.0,
        defects=[gears.ToothDefect("pinion", 3, 0.004)],
    )
    m.add_clearance("stop", "slider", None, stiffness=1e6, backlash=1e-5, damping=5.0)
    m.add_drag("oil", "loose", None, viscous=1e-4, coulomb=0.01)
    m.add_load("push", "slider", mean=0.1, harmonics=[(300.0, 0.05, 0.0)])
    m.add_angle_load("engine", "flywheel", mean=0.5, orders=[(1, 5.0, 0.0), (2, 2.0, 0.3)])
    return m


def signals(m: Model) -> np.ndarray:
    sol = gc.simulate(m, t_end=0.02, dt=1e-4)
    return np.vstack([sol.position(d) for d in m.dofs] + [sol.force(e) for e in m.elements])


def test_records_rebuild_a_bit_identical_model():
    m = rich_model()
    again = Model.from_specs(m.specs)
    assert again.specs == m.specs
    assert repr(again) == repr(m)
    assert (again.dofs, again.elements, again.loads) == (m.dofs, m.elements, m.loads)
    assert np.array_equal(signals(again), signals(m))
    # Pickle and copy go through the records too.
    assert pickle.loads(pickle.dumps(m)).specs == m.specs
    assert m.copy().specs == m.specs


def test_records_say_what_the_calls_said():
    m = rich_model()
    crank, inp, slider = m.spec("crank"), m.spec("input"), m.spec("slider")
    assert isinstance(crank, specs.Inertia) and crank.prescribed and crank.speed == 80.0
    assert crank.harmonics == ((80.0, 1e-3, 0.2),)
    assert isinstance(inp, specs.Inertia) and inp.initial_velocity == 80.5
    assert inp.initial_position is None
    assert isinstance(slider, specs.Mass) and slider.mass == 0.5
    m.set_initial("slider", velocity=0.01)  # merges with the position set before
    slider = m.spec("slider")
    assert (slider.initial_position, slider.initial_velocity) == (1e-6, 0.01)
    engine = m.spec("engine")
    assert isinstance(engine, specs.AngleLoad) and engine.reference == "flywheel"
    assert m.element_dofs("mesh") == ("input", "loose")
    assert m.element_dofs("stop") == ("slider", None)
    assert m.parameters("shaft") == {"arms": (1.0, 1.0), "stiffness": 500.0, "damping": 0.1}
    with pytest.raises(ValueError, match="unknown name 'nothing'"):
        m.spec("nothing")


def test_records_are_frozen_keyword_only_and_check_their_types():
    spring = specs.Spring(name="k", a="x", stiffness=1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        spring.stiffness = 2.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        specs.Spring("k", "x", None, (1.0, 1.0), 1.0)  # type: ignore[misc]
    with pytest.raises(ValueError, match="stiffness must be a real number, got 'stiff'"):
        specs.Spring(name="k", a="x", stiffness="stiff")
    with pytest.raises(ValueError, match="arms must be a pair"):
        specs.Drag(name="d", a="x", arms=(1.0,))
    with pytest.raises(ValueError, match="law must be 'elastobacklash' or 'kelvin_voigt'"):
        specs.Clearance(name="c", a="x", stiffness=1.0, backlash=0.0, law="hertz")
    with pytest.raises(ValueError, match="harmonics need prescribed=True"):
        specs.Inertia(name="x", inertia=1.0, harmonics=[(1.0, 1.0, 0.0)])
    with pytest.raises(ValueError, match="name must be a non-empty string"):
        specs.Load(name="", dof="x")
    with pytest.raises(ValueError, match="give hysteresis or friction, not both"):
        specs.ClutchDamper(name="c", a="x", drive_stages=[(0.1, 1.0)], hysteresis=1.0, friction=1.0)
    with pytest.raises(ValueError, match="pair must be a gearcore.gears.GearPair"):
        specs.GearMesh(name="g", pinion="p", gear="w", pair="spur")
    # Values are normalized: rows as tuples of floats.
    load = specs.Load(name="l", dof="x", harmonics=[[1, 2, 3]])
    assert load.harmonics == ((1.0, 2.0, 3.0),)


def test_a_record_that_does_not_fit_the_model_is_refused_by_the_core():
    m = gc.Model()
    m.add_inertia("x", 1.0)
    with pytest.raises(ValueError, match="stiffness"):
        m.add(specs.Spring(name="k", a="x", stiffness=-1.0))
    with pytest.raises(ValueError, match="unknown DOF 'y'|'y'"):
        Model.from_specs(
            [specs.Inertia(name="x", inertia=1.0), specs.Spring(name="k", a="y", stiffness=1.0)]
        )
    with pytest.raises(ValueError, match="records"):
        m.add("spring")  # type: ignore[arg-type]
    assert m.elements == []  # nothing was half-added


def test_replacing_a_record_is_a_variant():
    m = rich_model()
    stiffer = [dataclasses.replace(r, stiffness=800.0) if r.name == "shaft" else r for r in m.specs]
    variant = Model.from_specs(stiffer)
    assert variant.parameters("shaft")["stiffness"] == 800.0
    assert m.parameters("shaft")["stiffness"] == 500.0
    params = paths.Parameters(m.specs)
    p = params.resolve("engine.orders[1].amplitude")
    assert p == paths.Path("engine", "orders", (1, 1))
    q = params.resolve("mesh.defects[0].width")
    out = Model.from_specs(params.apply([p, q], [3.0, 0.002]))
    assert out.spec("engine").orders[1] == (2.0, 3.0, 0.3)
    assert out.spec("mesh").defects[0].width == 0.002
    assert params.resolve("input.initial_velocity") == paths.Path("input", "initial_velocity", ())
    with pytest.raises(ValueError, match=r"unknown parameter 'shaft\.stifness'.*shaft\.stiffness"):
        params.resolve("shaft.stifness")
    with pytest.raises(ValueError, match="unknown parameter 'shaft.name'"):
        params.resolve("shaft.name")


def test_the_model_is_its_records_and_nothing_replays_calls():
    """#22's measure: no call log left anywhere in the package."""
    root = pathlib.Path(gc.__file__).parent
    hits = [
        f"{p.relative_to(root)}:{i + 1}"
        for p in root.rglob("*.py")
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines())
        if re.search(r"_calls\b|_replay\b", line)
    ]
    assert hits == []
