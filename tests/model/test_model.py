"""Model construction: the API contract, validation messages, repr, copies."""

import math

import pytest

import gearcore as gc


def contract_model():
    m = gc.Model()
    m.add_inertia("flywheel", 0.0707)
    m.add_inertia("input", 0.0047)
    m.add_inertia("loose", 5e-4)
    m.add_mass("slider", 2.0)
    m.prescribe("flywheel", speed=83.7758, harmonics=[(167.5516, 300 / 167.5516**2, 1.5707963)])
    m.set_speed("input", 83.7758)
    m.set_speed("loose", 83.7758 * 0.030 / 0.045)
    m.set_initial("input", position=0.0, velocity=83.7758)
    m.add_spring("clutch", "flywheel", "input", stiffness=11.459, damping=0.05)
    m.add_drag("drag", "loose", viscous=1e-4, coulomb=0.05, coulomb_speed=0.5)
    m.add_spring("lateral", "slider", None, stiffness=1e5, damping=10.0)
    m.add_load("push", "slider", mean=1.0, harmonics=[(50.0, 0.5, 0.0)])
    return m


def test_contract_model_builds_and_introspects():
    m = contract_model()
    assert m.dofs == ["flywheel", "input", "loose", "slider"]
    assert m.free_dofs == ["input", "loose", "slider"]
    assert m.elements == ["clutch", "drag", "lateral"]
    assert m.loads == ["push"]
    assert m.dof_kind("slider") == "translational"
    assert m.element_kind("drag") == "drag"


def test_repr_reads_like_the_constructor_and_rebuilds_the_model():
    m = contract_model()
    text = repr(m)
    assert "m.add_inertia('flywheel', 0.0707)" in text
    assert "m.add_spring('clutch', 'flywheel', 'input', stiffness=11.459" in text
    scope = {"gearcore": gc}
    exec(text, scope)  # the repr is code that rebuilds an equal model
    assert repr(scope["m"]) == text


def test_copy_is_independent():
    m = contract_model()
    c = m.copy()
    c.add_inertia("extra", 1.0)
    assert "extra" in c.dofs and "extra" not in m.dofs


@pytest.mark.parametrize("value", [-1.0, 0.0, math.nan, math.inf, -math.inf])
def test_bad_inertia_and_mass(value):
    m = gc.Model()
    with pytest.raises(ValueError, match="inertia must be a positive finite number"):
        m.add_inertia("a", value)
    with pytest.raises(ValueError, match="mass must be a positive finite number"):
        m.add_mass("b", value)


@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_bad_stiffness_and_damping(value):
    m = gc.Model()
    m.add_inertia("a", 1.0)
    with pytest.raises(ValueError, match=r"spring 's': stiffness must be"):
        m.add_spring("s", "a", stiffness=value)
    with pytest.raises(ValueError, match=r"spring 's': damping must be"):
        m.add_spring("s", "a", stiffness=1.0, damping=value)
    assert m.elements == []  # a rejected element leaves no trace


def test_non_numeric_values_name_the_argument():
    m = gc.Model()
    with pytest.raises(ValueError, match="inertia must be a real number, got 'heavy'"):
        m.add_inertia("a", "heavy")
    m.add_inertia("a", 1.0)
    with pytest.raises(ValueError, match=r"harmonics\[0\] must be a triple"):
        m.add_load("l", "a", harmonics=[(1.0, 2.0)])
    with pytest.raises(ValueError, match=r"arms must be a pair"):
        m.add_spring("s", "a", stiffness=1.0, arms=(1.0,))


def test_names_unknown_duplicate_empty():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    with pytest.raises(ValueError, match="name 'a' is already used by a DOF"):
        m.add_inertia("a", 2.0)
    with pytest.raises(ValueError, match="unknown DOF 'b'"):
        m.add_spring("s", "a", "b", stiffness=1.0)
    m.add_spring("s", "a", stiffness=1.0)
    with pytest.raises(ValueError, match="already used by element"):
        m.add_drag("s", "a", viscous=1.0)
    with pytest.raises(ValueError, match="name must be a non-empty string"):
        m.add_mass("", 1.0)
    with pytest.raises(ValueError, match="same DOF"):
        m.add_spring("self", "a", "a", stiffness=1.0)
    with pytest.raises(ValueError, match="unknown DOF 'zz'"):
        m.set_speed("zz", 1.0)


def test_prescribing_rules():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_inertia("b", 1.0)
    m.prescribe("a", speed=10.0)
    with pytest.raises(ValueError, match="already prescribed"):
        m.prescribe("a", speed=5.0)
    with pytest.raises(ValueError, match="prescribed; a load on it"):
        m.add_load("l", "a", mean=1.0)
    with pytest.raises(ValueError, match="prescribed"):
        m.set_speed("a", 3.0)
    with pytest.raises(ValueError, match="prescribed"):
        m.set_initial("a", velocity=3.0)
    m.add_load("l", "b", mean=1.0)
    with pytest.raises(ValueError, match="carries load 'l'"):
        m.prescribe("b", speed=1.0)
    with pytest.raises(ValueError, match=r"harmonics\[0\].*omega must be finite"):
        m2 = gc.Model()
        m2.add_inertia("x", 1.0)
        m2.prescribe("x", harmonics=[(math.nan, 1.0, 0.0)])


def test_empty_and_fully_prescribed_models_cannot_be_simulated():
    with pytest.raises(ValueError, match="model has no DOFs"):
        gc.simulate(gc.Model(), t_end=1.0, dt=0.1)
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.prescribe("a", speed=1.0)
    with pytest.raises(ValueError, match="no free DOF"):
        gc.simulate(m, t_end=1.0, dt=0.1)


def test_units_helpers():
    assert gc.units.deg == pytest.approx(math.pi / 180)
    assert 800 * gc.units.rpm == pytest.approx(83.7758041)
    assert 0.2 * gc.units.nm_per_deg == pytest.approx(11.459156)
    assert gc.units.to_deg(math.pi) == pytest.approx(180.0)
    assert gc.units.to_rpm(gc.units.rpm) == pytest.approx(1.0)
    assert gc.units.to_nm_per_deg(gc.units.nm_per_deg) == pytest.approx(1.0)
