"""Modes, damping, Campbell diagrams and the state-space export against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import gearcore as gc
from gearcore import presets, units
from gearcore.dynamics import driveline
from gearcore.dynamics.modal import campbell, modal, state_space


def two_inertias(k=100.0, c=0.0, j1=2.0, j2=0.5):
    m = gc.Model()
    m.add_inertia("a", j1)
    m.add_inertia("b", j2)
    m.add_spring("s", "a", "b", stiffness=k, damping=c)
    return m


def test_free_free_pair_has_one_rigid_and_the_closed_form_mode():
    modes = modal(two_inertias())
    assert modes.rigid_body_modes == 1
    assert modes.omega.shape == (1,)
    assert modes.omega[0] == pytest.approx(math.sqrt(100 * 2.5 / 1.0), rel=1e-12)
    phi = modes.shapes[:, 0]
    assert phi @ np.diag(modes.mass) @ phi == pytest.approx(1.0, rel=1e-12)
    assert phi[0] * phi[1] < 0  # the two ends swing against each other
    assert modes.participation[:, 0].sum() == pytest.approx(1.0)
    # Momentum conservation: J1 φ1 = -J2 φ2, so the light end moves 4x more.
    assert modes.participation[1, 0] == pytest.approx(0.8, rel=1e-12)
    assert modes.strain_energy[0, 0] == pytest.approx(1.0)


def test_damping_ratio_and_damped_frequency_of_a_grounded_oscillator():
    m = gc.Model()
    m.add_inertia("x", 3.0)
    m.add_spring("s", "x", stiffness=300.0, damping=6.0)
    modes = modal(m)
    zeta = 6.0 / (2 * math.sqrt(300 * 3))
    assert modes.rigid_body_modes == 0
    assert modes.damping_ratio[0] == pytest.approx(zeta, rel=1e-10)
    assert modes.damped_omega[0] == pytest.approx(10 * math.sqrt(1 - zeta**2), rel=1e-10)


def test_chain_matches_eigh_of_hand_assembled_matrices():
    j = [0.3, 0.1, 0.2, 0.05]
    k = [50.0, 80.0, 30.0]
    m = gc.Model()
    for i, ji in enumerate(j):
        m.add_inertia(f"d{i}", ji)
    for i, ki in enumerate(k):
        m.add_spring(f"k{i}", f"d{i}", f"d{i + 1}", stiffness=ki)
    m.add_spring("ground", "d0", stiffness=20.0)
    kk = np.zeros((4, 4))
    for i, ki in enumerate(k):
        kk[i : i + 2, i : i + 2] += ki * np.array([[1, -1], [-1, 1]])
    kk[0, 0] += 20.0
    want = np.sqrt(scipy.linalg.eigh(kk, np.diag(j), eigvals_only=True))
    np.testing.assert_allclose(modal(m).omega, want, rtol=1e-10)
    np.testing.assert_allclose(modal(m).strain_energy.sum(axis=0), 1.0, rtol=1e-12)


def test_open_clearances_free_the_loose_gear_and_operating_points_pick_the_stage():
    model = presets.neutral_rattle(clutch_stiffness=0.2)
    closed, opened = modal(model), modal(model, clearances="open")
    assert opened.rigid_body_modes == closed.rigid_body_modes + 1
    assert opened.omega.size == closed.omega.size - 1
    # Open mesh: the flywheel-input pair alone, free-free on the idle-stage spring.
    k_idle = 0.2 * units.nm_per_deg
    assert opened.omega[0] == pytest.approx(
        driveline.free_free_frequency(k_idle, presets.PAPER_J1, presets.PAPER_J2), rel=1e-10
    )
    # Twisted past the 9° idle stage: the main spring's 15.44 N m/deg.
    main = modal(model, clearances="open", deflections={"clutch": 12 * units.deg})
    assert main.omega[0] == pytest.approx(
        driveline.free_free_frequency(15.44 * units.nm_per_deg, presets.PAPER_J1, presets.PAPER_J2),
        rel=1e-10,
    )
    assert set(closed.table().columns) >= {"frequency_hz", "damping_ratio", "dominant_dof"}


def test_campbell_crossing_at_the_papers_resonance():
    k = driveline.resonance_stiffness(presets.PAPER_IDLE_SPEED, presets.PAPER_J1, presets.PAPER_J2)
    model = two_inertias(k=k, j1=presets.PAPER_J1, j2=presets.PAPER_J2)
    speeds = np.linspace(300, 3000, 50) * units.rpm
    diagram = campbell(model, speeds, orders=(1, 2), mesh_orders={"mesh": 23})
    table = diagram.table()
    order1 = table[table.excitation == "order 1"]
    assert order1.speed_rpm.iloc[0] == pytest.approx(800.0, rel=1e-10)
    order2 = table[table.excitation == "order 2"]
    assert order2.speed_rpm.iloc[0] == pytest.approx(400.0, rel=1e-10)
    assert (table.excitation == "mesh").sum() == 0  # 23x crosses below 300 rpm


def test_state_space_poles_and_static_gain():
    m = gc.Model()
    m.add_inertia("a", 2.0)
    m.add_inertia("b", 1.0)
    m.add_spring("s", "a", "b", stiffness=100.0, damping=1.0)
    m.add_spring("g", "a", stiffness=50.0, damping=0.5)
    a, b, c, d, names = state_space(
        m, inputs=["b"], outputs=[("a", "position"), ("b", "position"), ("b", "acceleration")]
    )
    modes = modal(m)
    poles = np.linalg.eigvals(a)
    upper = np.sort(np.abs(poles[poles.imag > 0].imag))
    np.testing.assert_allclose(upper, np.sort(modes.damped_omega), rtol=1e-10)
    static = c[:2] @ np.linalg.solve(-a, b) + d[:2]
    k = np.array([[150.0, -100.0], [-100.0, 100.0]])
    np.testing.assert_allclose(static[:, 0], np.linalg.solve(k, [0.0, 1.0]), rtol=1e-10)
    assert names["outputs"] == ["a.position", "b.position", "b.acceleration"]
    assert d[2, 0] == pytest.approx(1.0)  # a torque accelerates its inertia at once


def test_plots_and_bad_input(tmp_path):
    model = presets.neutral_rattle()
    modal(model).plot_shapes().savefig(tmp_path / "shapes.png", dpi=60)
    campbell(model, np.linspace(500, 3000, 20) * units.rpm).plot().savefig(
        tmp_path / "c.png", dpi=60
    )
    assert (tmp_path / "shapes.png").stat().st_size > 0
    with pytest.raises(ValueError, match="clearances"):
        modal(model, clearances="half")
    with pytest.raises(ValueError, match="unknown element"):
        modal(model, deflections={"nope": 0.1})
    with pytest.raises(ValueError, match="speeds"):
        campbell(model, [3.0, 1.0])
    with pytest.raises(ValueError, match="input"):
        state_space(model, inputs=["nope"])


def test_geared_shaft_line_against_hand_assembled_matrices():
    # Motor -shaft- pinion (r1) =mesh= gear (r2) -shaft- load; the mesh stiffness acts on
    # the line of action r1*q_p - r2*q_g: K gets k_m [r1^2, -r1 r2; -r1 r2, r2^2].
    j = dict(motor=0.02, pinion=0.004, gear=0.01, load=0.05)
    r1, r2, km, k1, k2 = 0.03, 0.06, 2e8, 5e4, 8e4
    m = gc.Model()
    for name, ji in j.items():
        m.add_inertia(name, ji)
    m.add_spring("shaft1", "motor", "pinion", stiffness=k1)
    m.add_clearance("mesh", "pinion", "gear", stiffness=km, backlash=1e-5, arms=(r1, r2))
    m.add_spring("shaft2", "gear", "load", stiffness=k2)
    kk = np.zeros((4, 4))
    kk[0:2, 0:2] += k1 * np.array([[1, -1], [-1, 1]])
    kk[1:3, 1:3] += km * np.array([[r1 * r1, -r1 * r2], [-r1 * r2, r2 * r2]])
    kk[2:4, 2:4] += k2 * np.array([[1, -1], [-1, 1]])
    w2 = scipy.linalg.eigh(kk, np.diag(list(j.values())), eigvals_only=True)
    modes = modal(m)
    assert modes.rigid_body_modes == 1  # the whole line turns, gear ratio r1/r2 included
    np.testing.assert_allclose(modes.omega, np.sqrt(w2[1:]), rtol=1e-9)


def test_rigid_body_detection_with_a_free_sub_chain():
    m = gc.Model()
    for name in ("a", "b", "c", "d"):
        m.add_inertia(name, 1.0)
    m.add_spring("ground", "a", stiffness=10.0)  # a-b is held by ground
    m.add_spring("ab", "a", "b", stiffness=10.0)
    m.add_spring("cd", "c", "d", stiffness=10.0)  # c-d floats: one rigid-body mode
    modes = modal(m)
    assert modes.rigid_body_modes == 1
    assert modes.omega.size == 3
    assert np.min(np.abs(modes.omega - math.sqrt(20.0))) < 1e-12  # c-d: sqrt(2k/J)
    want = np.sqrt(np.linalg.eigvalsh(np.array([[20.0, -10.0], [-10.0, 10.0]])))
    np.testing.assert_allclose(
        sorted(set(np.round(modes.omega, 12)) - {round(math.sqrt(20), 12)}), want, rtol=1e-10
    )  # a-b against ground
