"""Property-based fuzzing of the public API: random models and signals give a result or
a documented exception (ValueError, IntegrationError, DegenerateSignalWarning), never a
crash, a hang or a silent NaN. A bounded budget here (hypothesis profile: 40 examples,
derandomized in CI); `GEARCORE_FUZZ_SCALE=10 HYPOTHESIS_PROFILE=default pytest
--hypothesis-seed=... tests/test_fuzz.py` for a longer, fresh draw (RELIABILITY.md)."""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as hs
from hypothesis.extra import numpy as hnp

import gearcore as gc

# Examples per test = base budget x GEARCORE_FUZZ_SCALE (1 in the default test run).
SCALE = max(1, int(os.environ.get("GEARCORE_FUZZ_SCALE", "1")))

decades = hs.floats(-6, 6).map(lambda e: 10.0**e)
element_kinds = hs.sampled_from(["spring", "drag", "clearance", "clutch"])


@hs.composite
def models(draw):
    n = draw(hs.integers(1, 4))
    m = gc.Model()
    for i in range(n):
        m.add_inertia(f"j{i}", draw(decades))
    if draw(hs.booleans()):
        m.set_speed("j0", draw(hs.floats(-100, 100)))
    for i in range(n):
        b = f"j{i + 1}" if i + 1 < n else None  # a chain, the last one to ground
        kind = draw(element_kinds)
        name = f"e{i}"
        if kind == "spring":
            m.add_spring(name, f"j{i}", b, stiffness=draw(decades), damping=draw(decades) * 1e-3)
        elif kind == "drag":
            m.add_drag(
                name,
                f"j{i}",
                b,
                viscous=draw(decades) * 1e-3,
                coulomb=draw(decades) * 1e-3,
                coulomb_speed=draw(decades) * 1e-3,
            )
        elif kind == "clearance":
            m.add_clearance(
                name,
                f"j{i}",
                b,
                stiffness=draw(decades),
                backlash=draw(decades) * 1e-6,
                damping=draw(decades) * 1e-3,
                law=draw(hs.sampled_from(["elastobacklash", "kelvin_voigt"])),
            )
        else:
            first = draw(hs.floats(0.01, 0.5))
            m.add_clutch_damper(
                name,
                f"j{i}",
                b,
                drive_stages=[(first, draw(decades)), (2 * first, draw(decades))],
                hysteresis=draw(decades) * 1e-3,
            )
    omega = draw(hs.floats(0.1, 1e3))
    m.add_load(
        "drive",
        "j0",
        mean=draw(hs.floats(-10, 10)),
        harmonics=[(omega, draw(hs.floats(0, 10)), 0.0)],
    )
    return m


@settings(max_examples=40 * SCALE)
@given(model=models(), t_end=hs.sampled_from([0.01, 0.05]))
def test_random_models_give_a_result_or_a_documented_error(model, t_end):
    try:
        sol = gc.simulate(model, t_end=t_end, dt=t_end / 10, max_steps=20_000)
    except gc.IntegrationError as err:
        assert err.flag and math.isfinite(err.t) and err.solution is not None
        assert err.t <= t_end + 1e-12
        return
    assert sol.success
    for dof in model.dofs:
        for q in (sol.position(dof), sol.velocity(dof), sol.acceleration(dof)):
            assert np.all(np.isfinite(q)), dof
        assert math.isfinite(sol.rms(dof))
    for e in model.elements:
        assert np.all(np.isfinite(sol.force(e)))
    repr(sol)
    assert gc.Model.from_specs(model.specs).dofs == model.dofs  # the records rebuild it


@settings(max_examples=40 * SCALE)
@given(
    x=hnp.arrays(
        hs.sampled_from([np.float32, np.float64]),
        hnp.array_shapes(min_dims=1, max_dims=3, min_side=1, max_side=30),
        elements=hs.floats(allow_nan=True, allow_infinity=True, width=32),
    ),
    policy=hs.sampled_from(["propagate", "omit", "raise"]),
)
def test_random_signals_give_a_result_or_a_documented_error(x, policy):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gc.signal.DegenerateSignalWarning)
        try:
            m = gc.signal.moments(x, nan_policy=policy)
        except ValueError as err:
            assert policy == "raise" and "NaN" in str(err)
            return
    count = np.asarray(m.count)
    assert np.all((count >= 0) & (count <= x.shape[-1]))
    finite_rows = np.all(np.isfinite(x), axis=-1)
    # Rows without NaN/inf have finite mean, std, rms, peak whatever the policy.
    for name in ("mean", "std", "rms", "peak", "peak_to_peak"):
        v = np.asarray(getattr(m, name))
        assert np.all(np.isfinite(v[finite_rows])), name


def test_invalid_models_and_options_raise_value_error():
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_spring("s", "a", stiffness=1.0)
    for kwargs in (
        {"t_end": -1.0, "dt": 0.1},
        {"t_end": 1.0, "dt": 0.0},
        {"t_end": 1.0, "dt": 0.3},
        {"t_end": 1.0, "dt": 0.1, "rtol": 2.0},
        {"t_end": 1.0, "dt": 0.1, "max_steps": 0},
        {"t_end": 1.0, "dt": 0.1, "atol": -1.0},
        {"t_end": math.inf, "dt": 0.1},
        {"t_end": 1.0, "dt": math.nan},
    ):
        try:
            gc.simulate(m, **kwargs)
        except ValueError:
            continue
        raise AssertionError(f"no ValueError for {kwargs}")


@hs.composite
def gear_models(draw):
    """A pinion and a gear on one mesh with random geometry, backlash, errors, defects
    and load; the geometry itself may be invalid (too few teeth, contact ratio < 1)."""
    deg = gc.units.deg
    module = draw(hs.floats(0.5e-3, 10e-3))
    face = draw(hs.floats(1e-3, 0.1))
    alpha = draw(hs.floats(14.0, 30.0)) * deg
    # Mostly valid geometry (z >= 17 at x >= 0 has no interference); 1 in 8 anything.
    wild = draw(hs.integers(0, 7)) == 0
    z1 = draw(hs.integers(3, 60) if wild else hs.integers(17, 60))
    z2 = draw(hs.integers(3, 150) if wild else hs.integers(17, 150))
    shift = draw(hs.floats(-0.5, 0.8) if wild else hs.floats(0.0, 0.5))
    pair = gc.gears.GearPair(
        gc.gears.Gear(z1, module, alpha, face, profile_shift=shift),
        gc.gears.Gear(z2, module, alpha, face),
    )
    defects = []
    for _ in range(draw(hs.sampled_from([0, 0, 1, 2]))):
        defects.append(
            gc.gears.ToothDefect(
                draw(hs.sampled_from(["pinion", "gear"])),
                draw(hs.integers(0, z2 + 2) if wild else hs.integers(0, 10)),
                draw(hs.floats(0.01, 1.2) if wild else hs.floats(0.01, 0.3)) * face,
                depth=draw(hs.sampled_from([None, 1e-6, -1e-6])),
            )
        )
    m = gc.Model()
    r1, r2 = pair.base_radii
    inertias = hs.floats(-2, 2).map(lambda e: 1e-3 * 10.0**e)
    m.add_inertia("pinion", draw(inertias))
    m.add_inertia("gear", draw(inertias))
    w = draw(hs.floats(1.0, 500.0))
    m.set_speed("pinion", w)
    m.set_speed("gear", w * r1 / r2)
    errors = draw(hs.sampled_from([None, "pinion", "gear"]))
    m.add_gear_mesh(
        "mesh",
        "pinion",
        "gear",
        pair=pair,
        backlash=draw(hs.sampled_from([0.0, 1e-6, 1e-4, 1e-3])),
        damping=draw(decades) * 1e-2,
        law=draw(hs.sampled_from(["elastobacklash", "kelvin_voigt"])),
        phase_offset=draw(hs.floats(-10.0, 10.0)),
        pinion_errors=[1e-6 * (i % 3) for i in range(z1)] if errors == "pinion" else None,
        gear_errors=[-1e-6 * (i % 2) for i in range(z2)] if errors == "gear" else None,
        defects=defects,
        jump_threshold=draw(hs.sampled_from([0.05, 0.5, 1e-6])),
    )
    m.add_load("drive", "pinion", mean=draw(hs.floats(-100.0, 100.0)))
    m.add_load("brake", "gear", mean=draw(hs.floats(-100.0, 100.0)))
    return m, 2 * math.pi / (z1 * w)


@settings(max_examples=25 * SCALE)
@given(data=hs.data())
def test_random_gear_meshes_give_a_result_or_a_documented_error(data):
    try:
        model, mesh_period = data.draw(gear_models())
    except ValueError as err:  # invalid geometry, defect tooth or width: named in the message
        assert str(err)
        return
    t_end = 8 * mesh_period
    try:
        sol = gc.simulate(model, t_end=t_end, dt=t_end / 40, max_steps=20_000)
    except gc.IntegrationError as err:
        assert err.flag and math.isfinite(err.t) and err.t <= t_end * (1 + 1e-12)
        assert err.solution is not None
        return
    for dof in model.dofs:
        assert np.all(np.isfinite(sol.acceleration(dof))), dof
    assert np.all(np.isfinite(sol.force("mesh")))
    assert set(np.unique(sol.contact("mesh"))) <= {-1, 0, 1}


@settings(max_examples=15 * SCALE)
@given(
    stiffness=hs.lists(
        hs.one_of(decades, hs.sampled_from([0.0, -1.0, math.nan, math.inf])), min_size=1, max_size=6
    ),
    damping=hs.lists(hs.one_of(decades, hs.sampled_from([-1.0, math.nan])), min_size=1, max_size=3),
    threads=hs.integers(1, 5),
)
def test_random_sweeps_give_one_row_per_variant_never_a_crash(stiffness, damping, threads):
    # Values the model rejects (negative, NaN, inf) become "invalid" rows; stiff ones may
    # fail ("failed" rows, max_steps): every variant has a row and the sweep goes on.
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_spring("s", "x", stiffness=1e3, damping=0.5)
    m.add_clearance("gap", "x", stiffness=1e6, backlash=1e-4, damping=1.0)
    m.add_load("f", "x", harmonics=[(50.0, 1.0, 0.0)])
    df = gc.sweep(
        m,
        {"s.stiffness": stiffness, "gap.damping": damping},
        t_end=0.02,
        dt=1e-3,
        metrics=[gc.sweep.rms("x"), gc.sweep.impacts("gap")],
        threads=threads,
        progress=False,
        max_steps=5_000,
    )
    assert len(df) == len(stiffness) * len(damping)
    assert set(df.status) <= {"ok", "failed", "invalid"}
    ok = df.status == "ok"
    assert np.all(np.isfinite(df.loc[ok, "x.rms"]))
    for k, d, status, message in zip(df["s.stiffness"], df["gap.damping"], df.status, df.message):
        bad = not (math.isfinite(k) and k >= 0 and math.isfinite(d) and d >= 0)
        assert (status == "invalid") == bad, (k, d, status, message)
        if status != "ok":
            assert message


@settings(max_examples=30 * SCALE)
@given(
    text=hs.text(
        alphabet=hs.sampled_from(list("0123456789.,-+e;\t\n abxyzNaninf\"'#")), max_size=300
    ),
    suffix=hs.sampled_from([".csv", ".wav", ".npz"]),
    fs=hs.sampled_from([None, 0.0, -1.0, 1.0, 1e4, math.nan]),
)
def test_random_recording_files_give_a_recording_or_a_value_error(
    tmp_path_factory, text, suffix, fs
):
    # Hand-edited or truncated files: a Recording with finite sampling rate and equal
    # channel lengths, or one ValueError naming the problem; never another exception.
    path = tmp_path_factory.mktemp("rec") / f"file{suffix}"
    if suffix == ".csv":
        path.write_text(text)
    else:
        path.write_bytes(text.encode("utf-8", "replace"))
    try:
        rec = gc.read_recording(path, fs=fs) if fs is not None else gc.read_recording(path)
    except ValueError as err:
        assert str(err)
        return
    assert math.isfinite(rec.fs) and rec.fs > 0
    lengths = {len(rec[c]) for c in rec.channels}
    assert len(lengths) == 1
