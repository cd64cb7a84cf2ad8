"""natural_frequencies against scipy.linalg.eigh(K, M) and closed forms."""

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st

import gearcore as gc


def test_two_inertias_free_free_and_driven():
    j1, j2, k = 0.0707, 0.0047, 0.54 * gc.units.nm_per_deg
    m = gc.Model()
    m.add_inertia("flywheel", j1)
    m.add_inertia("input", j2)
    m.add_spring("clutch", "flywheel", "input", stiffness=k)
    w = gc.natural_frequencies(m)
    assert w.shape == (1,)
    assert w[0] == pytest.approx(math.sqrt(k * (j1 + j2) / (j1 * j2)), rel=1e-12)
    m.prescribe("flywheel", speed=80.0)  # a moving base: the gearbox side alone
    assert gc.natural_frequencies(m)[0] == pytest.approx(math.sqrt(k / j2), rel=1e-12)


def chain(inertias, stiffnesses, grounded):
    m = gc.Model()
    for i, j in enumerate(inertias):
        m.add_inertia(f"j{i}", j)
    for i, k in enumerate(stiffnesses):
        m.add_spring(f"k{i}", f"j{i}", f"j{i + 1}", stiffness=k)
    if grounded:
        m.add_spring("ground", "j0", stiffness=stiffnesses[0])
    return m


@given(
    st.lists(st.floats(1e-4, 10.0), min_size=2, max_size=6),
    st.floats(1.0, 1e6),
    st.booleans(),
)
def test_chain_against_scipy_eigh(inertias, k0, grounded):
    stiff = [k0 * (1 + 0.3 * i) for i in range(len(inertias) - 1)]
    m = chain(inertias, stiff, grounded)
    lin = gc.linearize(m)
    assert lin.rigid_body_modes == (0 if grounded else 1)
    lam = scipy.linalg.eigh(lin.stiffness, np.diag(lin.mass), eigvals_only=True)
    ref = np.sqrt(np.clip(lam[lin.rigid_body_modes :], 0, None))
    # eigh and Eigen's generalized solver agree to rounding relative to the largest mode.
    np.testing.assert_allclose(gc.natural_frequencies(m), ref, rtol=1e-7, atol=1e-9 * ref.max())


def test_stiffness_matrix_by_hand():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_inertia("b", 2.0)
    m.add_inertia("c", 3.0)
    m.prescribe("a", speed=1.0)
    m.add_spring("ab", "a", "b", stiffness=10.0, damping=1.0)
    m.add_spring("bc", "b", "c", stiffness=20.0, arms=(0.5, 2.0))
    lin = gc.linearize(m)
    assert lin.dofs == ["b", "c"]
    np.testing.assert_allclose(lin.mass, [2.0, 3.0])
    # delta_bc = 0.5 qb - 2 qc: K = 20 [0.25, -1; -1, 4] plus 10 on b from the grounded ab.
    np.testing.assert_allclose(lin.stiffness, [[10 + 5.0, -20.0], [-20.0, 80.0]])
    np.testing.assert_allclose(lin.damping, [[1.0, 0.0], [0.0, 0.0]])
    assert lin.rigid_body_modes == 0


def test_isolated_dofs_are_rigid_body_modes():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_inertia("b", 1.0)
    m.add_drag("drag", "a", viscous=1.0)
    assert gc.linearize(m).rigid_body_modes == 2
    assert gc.natural_frequencies(m).size == 0
