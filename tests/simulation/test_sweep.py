"""gearcore.sweep: rows equal one-by-one runs, independent of threads and executors;
failures reported; parameters by name; seeds by variant; Ctrl-C keeps the finished rows."""

import _thread
import concurrent.futures as cf
import math
import multiprocessing
import pickle
import time

import numpy as np
import pandas as pd
import pytest

import gearcore as gc
from gearcore import units

T_END, DT = 0.1, 1e-4
WINDOW = (0.05, 0.1)


def r2(clutch=15.44, backlash_deg=0.18, drag_coulomb=0.05):
    """The R2 rattle benchmark written out (presets.rattle_benchmark with overrides), so
    the reference runs do not go through the sweep's parameter machinery."""
    w = gc.presets.RATTLE_SPEED
    m = gc.Model()
    m.add_inertia("flywheel", 0.0707)
    m.add_inertia("input", 0.0047)
    m.add_inertia("loose", 5e-4)
    m.prescribe("flywheel", speed=w, harmonics=[(2 * w, 300.0 / (2 * w) ** 2, math.pi / 2)])
    m.set_speed("input", w)
    m.set_speed("loose", w * 0.030 / 0.045)
    m.add_spring("clutch", "flywheel", "input", stiffness=clutch * units.nm_per_deg, damping=0.05)
    m.add_clearance(
        "mesh",
        "input",
        "loose",
        stiffness=2e8,
        damping=200.0,
        backlash=0.045 * backlash_deg * units.deg,
        arms=(0.030, 0.045),
    )
    m.add_drag("drag", "loose", viscous=1e-4, coulomb=drag_coulomb, coulomb_speed=0.5)
    return m


RATTLE = dict(driving_gear="input", loose_gear="loose", reference="flywheel", mesh="mesh")


def metrics(window=WINDOW):
    return [
        gc.sweep.rms("loose", window=window),
        gc.sweep.rms("input"),
        gc.sweep.peak("loose", window=window),
        gc.sweep.crest_factor("loose"),
        gc.sweep.kurtosis("loose", window=window),
        gc.sweep.impacts("mesh"),
        gc.sweep.free_flight("mesh", window=window),
        gc.sweep.rattle(window=window, **RATTLE),
    ]


def speed_range(sol):
    v = sol.velocity("loose")
    return {"v_min": float(v.min()), "v_max": float(v.max())}


def tiny(k=1e4, mass=1.0):
    m = gc.Model()
    m.add_mass("x", mass)
    m.add_spring("s", "x", stiffness=k, damping=0.5)
    m.set_initial("x", position=1e-3)
    return m


def test_rows_equal_one_by_one_simulate_and_metrics_exactly():
    clutch = [15.44, 7.5]
    backlash = [0.18, 0.25]
    kt = [c * units.nm_per_deg for c in clutch]
    bl = [0.045 * b * units.deg for b in backlash]
    table = gc.sweep(
        r2(),
        {"clutch.stiffness": kt, "mesh.backlash": bl},
        t_end=T_END,
        dt=DT,
        metrics=metrics() + [speed_range],
        progress=False,
    )
    assert list(table.index) == [0, 1, 2, 3]
    assert (table.status == "ok").all() and (table.flag == "CV_SUCCESS").all()
    i = 0
    for c in clutch:  # the grid: first parameter slowest
        for b in backlash:
            row = table.loc[i]
            assert row["clutch.stiffness"] == c * units.nm_per_deg
            sol = gc.simulate(r2(c, b), T_END, DT)
            s = sol.window(WINDOW)
            acc = sol.acceleration("loose")[s]
            # Exactly: the same runs, the same arithmetic.
            assert row["loose.rms"] == sol.rms("loose", window=WINDOW)
            assert row["input.rms"] == sol.rms("input")
            assert row["loose.peak"] == gc.signal.peak(acc)
            assert row["loose.crest_factor"] == gc.signal.crest_factor(sol.acceleration("loose"))
            assert row["loose.kurtosis"] == gc.signal.kurtosis(acc)
            r = gc.metrics.rattle(sol, window=WINDOW, **RATTLE)
            for key, value in r.as_dict().items():
                assert row[key] == value, key
            everything = gc.metrics.rattle(sol, **RATTLE)
            assert row["mesh.impacts"] == everything.impacts
            assert row["mesh.impacts_per_s"] == everything.impacts_per_s
            assert row["mesh.free_flight_fraction"] == r.free_flight_fraction
            assert row["v_max"] == float(sol.velocity("loose").max())
            for key, value in sol.stats.items():
                assert row[key] == value, key
            assert row["t_reached"] == sol.t_reached
            i += 1
    assert table["impacts"].dtype.kind == "i"


def test_thread_count_and_a_process_pool_do_not_change_rows():
    params = {
        "clutch.stiffness": [150.0, 400.0, 900.0],
        "mesh.damping": lambda rng: rng.uniform(100.0, 300.0),
    }  # drawn per variant
    kw = dict(t_end=0.05, dt=1e-4, metrics=metrics((0.02, 0.05)), progress=False, seed=7)
    one = gc.sweep(r2(), params, threads=1, **kw)
    two = gc.sweep(r2(), params, threads=2, **kw)
    pd.testing.assert_frame_equal(one, two, check_exact=True)
    assert one["mesh.damping"].nunique() == 3
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = gc.sweep(r2(), params, executor=pool, chunk_size=1, **kw)
    pd.testing.assert_frame_equal(one, remote, check_exact=True)
    # The same seed draws the same values; another seed others.
    again = gc.sweep(r2(), params, threads=2, **kw)
    pd.testing.assert_frame_equal(one, again, check_exact=True)
    other = gc.sweep(r2(), params, **{**kw, "seed": 8})
    assert not np.array_equal(other["mesh.damping"], one["mesh.damping"])


def test_failures_are_rows_and_the_sweep_goes_on():
    def boom(sol):
        if sol.model.parameters("s")["stiffness"] > 1.5e4:
            raise RuntimeError("no")
        return 1.0

    table = gc.sweep(
        tiny(),
        {"s.stiffness": [1e4, -5.0, 1e12, 2e4]},
        t_end=0.1,
        dt=1e-3,
        max_steps=600,
        metrics={"rms": gc.sweep.rms("x"), "boom": boom},
        progress=False,
    )
    assert list(table.status) == ["ok", "invalid", "failed", "metric_error"]
    assert table.loc[0, "boom"] == 1.0 and math.isfinite(table.loc[0, "rms"])
    assert "stiffness" in table.loc[1, "message"]
    assert table.loc[1, "flag"] == "INVALID"
    assert table.loc[2, "flag"] == "CV_TOO_MUCH_WORK"
    assert 0 < table.loc[2, "t_reached"] < 0.1
    assert table.loc[2, "steps"] > 0
    assert np.isnan(table.loc[2, "rms"]) and np.isnan(table.loc[1, "rms"])
    assert "RuntimeError" in table.loc[3, "message"]
    assert math.isfinite(table.loc[3, "rms"])  # the built-in metrics are still there


def test_parameter_names_grid_zip_dataframe_and_aliases():
    m = gc.presets.neutral_rattle(clutch_stiffness=0.2)
    names = [
        "engine.harmonics[0].amplitude",
        "clutch.drive_stages[0].stiffness",
        "loose.inertia",
        "input.speed",
        "clutch.hysteresis",
    ]
    kw = dict(t_end=0.02, dt=1e-3, progress=False, metrics=[gc.sweep.rms("loose")])
    zipped = gc.sweep(
        m, {n: [v, v] for n, v in zip(names, [20.0, 3.0, 6e-4, 80.0, 1.0])}, grid=False, **kw
    )
    assert len(zipped) == 2 and (zipped.status == "ok").all()
    # The model the variant ran: rebuilt with the values in place.
    table = gc.sweep(m, {"engine.harmonics[0][1]": [20.0]}, keep=True, **kw)
    alias = gc.sweep(m, {"engine.harmonics[0].amplitude": [20.0]}, **kw)
    assert table.loc[0, "loose.rms"] == alias.loc[0, "loose.rms"]
    sol = table.loc[0, "solution"]
    assert sol.model.parameters("clutch") == m.parameters("clutch")
    harmonics = sol.model.spec("engine").harmonics
    assert harmonics[0][1] == 20.0
    assert table.loc[0, "loose.rms"] == sol.rms("loose")
    # A DataFrame of rows.
    rows = pd.DataFrame({"loose.inertia": [5e-4, 6e-4], "clutch.hysteresis": [1.2, 0.6]})
    framed = gc.sweep(m, rows, **kw)
    assert list(framed["clutch.hysteresis"]) == [1.2, 0.6]
    assert (
        len(gc.sweep(m, {"loose.inertia": [1e-4, 2e-4], "clutch.hysteresis": [1, 2, 3]}, **kw)) == 6
    )
    # No parameters: the model itself.
    assert len(gc.sweep(m, {}, **kw)) == 1


def test_bad_parameters_and_options_raise_one_clear_error():
    m = r2()
    kw = dict(t_end=0.01, dt=1e-3, progress=False)
    with pytest.raises(ValueError, match=r"unknown parameter 'clutch.stifness'.*clutch\.stiffness"):
        gc.sweep(m, {"clutch.stifness": [1.0]}, **kw)
    for bad in ("nope.stiffness", "mesh.arms[2]", "flywheel.harmonics[0].bogus", "mesh"):
        with pytest.raises(ValueError, match="unknown parameter"):
            gc.sweep(m, {bad: [1.0]}, **kw)
    with pytest.raises(ValueError, match="name the same value"):
        gc.sweep(
            m, {"flywheel.harmonics[0][1]": [1.0], "flywheel.harmonics[0].amplitude": [1.0]}, **kw
        )
    with pytest.raises(ValueError, match="sequence of values"):
        gc.sweep(m, {"clutch.stiffness": 3.0}, **kw)
    with pytest.raises(ValueError, match="same length"):
        gc.sweep(m, {"clutch.stiffness": [1.0, 2.0], "mesh.damping": [1.0]}, grid=False, **kw)
    with pytest.raises(TypeError, match="unexpected keyword"):
        gc.sweep(m, {}, rtoll=1e-6, **kw)
    with pytest.raises(ValueError, match="window"):
        gc.sweep(m, {}, metrics=[gc.sweep.rms("loose", window=(0.0, 1.0))], **kw)
    with pytest.raises(ValueError, match="unknown DOF"):
        gc.sweep(m, {}, metrics=[gc.sweep.rms("gear")], **kw)
    with pytest.raises(ValueError, match="no contact"):
        gc.sweep(m, {}, metrics=[gc.sweep.impacts("clutch")], **kw)
    with pytest.raises(ValueError, match="appears twice"):
        gc.sweep(
            m, {}, metrics=[gc.sweep.rms("loose"), gc.sweep.rms("loose", window=(0, 0.01))], **kw
        )
    with pytest.raises(ValueError, match="oversample"):
        gc.sweep(m, {}, oversample=4, **kw)


def test_model_factory_with_a_generator_per_variant():
    def build(k, rng):
        return tiny(k=k, mass=rng.uniform(0.5, 2.0))

    kw = dict(t_end=0.05, dt=1e-3, metrics=[gc.sweep.rms("x")], progress=False, seed=3)
    a = gc.sweep(build, {"k": [1e4, 2e4, 4e4]}, threads=2, **kw)
    b = gc.sweep(build, {"k": [1e4, 2e4, 4e4]}, threads=1, **kw)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    # Variant i draws from SeedSequence(seed).spawn(n)[i], whatever the split.
    child = np.random.SeedSequence(3).spawn(3)[2]
    mass = np.random.default_rng(child).uniform(0.5, 2.0)
    sol = gc.simulate(tiny(k=4e4, mass=mass), 0.05, 1e-3)
    assert a.loc[2, "x.rms"] == sol.rms("x")
    with pytest.raises(ValueError, match="do not fit the model factory"):
        gc.sweep(build, {"stiffness": [1.0]}, **kw)


def test_model_pickles_by_its_recorded_calls():
    m = gc.presets.neutral_rattle(clutch_stiffness=0.3, crank_angle=True)
    copy = pickle.loads(pickle.dumps(m))
    assert repr(copy) == repr(m)
    a = gc.simulate(m, 0.02, 1e-3)
    b = gc.simulate(copy, 0.02, 1e-3)
    np.testing.assert_array_equal(a.velocity("loose"), b.velocity("loose"))
    spec = gc.sweep.rattle(window=(0.0, 0.02), **RATTLE)
    assert pickle.loads(pickle.dumps(spec)) == spec


def test_ctrl_c_raises_sweep_interrupted_with_the_finished_rows(python_sigint):
    # Ctrl-C arrives once three variants are done (a timer would race a loaded machine).
    done = []

    def speed_range_then_ctrl_c(sol):
        done.append(1)
        if len(done) == 3:
            _thread.interrupt_main()
        return speed_range(sol)

    start = time.perf_counter()
    with pytest.raises(gc.SweepInterrupted) as info:
        gc.sweep(
            r2(),
            {"clutch.stiffness": np.linspace(100.0, 900.0, 200)},
            t_end=0.5,
            dt=1e-3,
            metrics=[gc.sweep.rms("loose"), speed_range_then_ctrl_c],
            threads=2,
            progress=False,
        )
    # Responsiveness, not speed: without the interrupt the sweep runs ~100 s.
    assert time.perf_counter() - start < 40.0
    assert isinstance(info.value, KeyboardInterrupt)
    partial = info.value.partial
    assert 0 < len(partial) < 200
    assert (partial.status == "ok").all()
    assert partial["v_max"].notna().all()
    first = partial.index[0]
    sol = gc.simulate(
        r2(clutch=partial.loc[first, "clutch.stiffness"] / units.nm_per_deg), 0.5, 1e-3
    )
    assert partial.loc[first, "loose.rms"] == pytest.approx(sol.rms("loose"), rel=1e-12)


def test_a_progress_bar_on_a_terminal_only(monkeypatch, capsys):
    kw = dict(t_end=0.01, dt=1e-3, metrics=[gc.sweep.rms("x")])
    gc.sweep(tiny(), {"s.stiffness": [1e4, 2e4]}, **kw)
    assert "sweep" not in capsys.readouterr().err
    import sys

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    gc.sweep(tiny(), {"s.stiffness": [1e4, 2e4]}, **kw)
    assert "2/2" in capsys.readouterr().err
    gc.sweep(tiny(), {"s.stiffness": [1e4, 2e4]}, progress=False, **kw)
    assert "2/2" not in capsys.readouterr().err


def test_a_dask_local_cluster_equals_the_local_run():
    # dask is a test dependency (tools/dev.sh installs it): a missing install fails here.
    import distributed

    params = {"clutch.stiffness": [150.0, 400.0, 900.0, 1200.0]}
    kw = dict(t_end=0.05, dt=1e-4, metrics=metrics((0.02, 0.05)), progress=False)
    local = gc.sweep(r2(), params, **kw)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = gc.sweep(r2(), params, executor=client.get_executor(), **kw)
    pd.testing.assert_frame_equal(local, remote, check_exact=True)


def test_huge_sweeps_are_refused_up_front_with_the_reason():
    # A 10^15-variant grid: refused from the value counts, before the table is built
    # (building it would take the machine's memory and hours).
    huge = {f"s.{name}": np.linspace(1.0, 2.0, 1000) for name in ("stiffness", "damping")}
    huge["x.mass"] = np.linspace(1.0, 2.0, 1000)
    huge["x.initial_position"] = np.linspace(1e-3, 2e-3, 1000)
    huge["x.initial_velocity"] = np.linspace(0.0, 1.0, 1000)
    with pytest.raises(ValueError, match=r"1,000,000,000,000,000 variants .*max_output_bytes"):
        gc.sweep(tiny(), huge, t_end=0.01, dt=1e-3, metrics=[gc.sweep.rms("x")])
    # Kept solutions: 3 x 1e7 samples x 57 bytes (1 DOF, 1 element) > 1 GB.
    with pytest.raises(ValueError, match=r"3 kept solutions .*max_output_bytes=1e\+09"):
        gc.sweep(
            tiny(),
            {"s.stiffness": [1e4, 2e4, 3e4]},
            t_end=10.0,
            dt=1e-6,
            keep=True,
            max_output_bytes=1e9,
            metrics=[gc.sweep.rms("x")],
            threads=1,
        )
    with pytest.raises(ValueError, match="max_output_bytes"):
        gc.sweep(tiny(), {"s.stiffness": [1e4]}, t_end=0.01, dt=1e-3, max_output_bytes=-1)
    # The same sweep within the budget runs.
    df = gc.sweep(
        tiny(),
        {"s.stiffness": [1e4, 2e4, 3e4]},
        t_end=0.01,
        dt=1e-3,
        keep=True,
        metrics=[gc.sweep.rms("x")],
        threads=1,
        progress=False,
    )
    assert (df.status == "ok").all() and df.solution.notna().all()


def test_local_blocks_do_not_change_rows(monkeypatch):
    # Local runs go to the threads in blocks (models built per block): the rows, kept
    # solutions and Python metrics equal a one-block run exactly.
    from gearcore.simulation import sweeps as sweep_module

    params = {"s.stiffness": np.linspace(1e4, 5e4, 11)}
    kw = dict(
        t_end=0.05,
        dt=1e-3,
        metrics=[gc.sweep.rms("x"), gc.sweep.peak("x"), lambda sol: float(sol.position("x")[-1])],
        threads=2,
        progress=False,
        keep=[0, 7],
    )
    whole = gc.sweep(tiny(), params, **kw)
    monkeypatch.setattr(sweep_module, "LOCAL_BLOCK", 3)
    blocks = gc.sweep(tiny(), params, **kw)
    pd.testing.assert_frame_equal(whole.drop(columns="solution"), blocks.drop(columns="solution"))
    assert blocks.solution.notna().sum() == 2
    np.testing.assert_array_equal(blocks.solution[7].position("x"), whole.solution[7].position("x"))


def test_fields_of_a_defect_are_parameters():
    # "mesh.defects[0].width" steps into the ToothDefect dataclass; the variant's defect is
    # rebuilt with dataclasses.replace, so its own validation runs (a negative width is an
    # invalid row, not an exception).
    from gearcore.presets.gear_pair import defect, gear_pair_6dof

    base = gear_pair_6dof(defects=defect(2e-3))
    kw = dict(t_end=2e-3, dt=1e-4)
    widths = [1e-3, 4e-3, -1e-3]
    table = gc.sweep(
        base,
        {"mesh.defects[0].width": widths},
        metrics=[gc.sweep.rms("gear")],
        progress=False,
        **kw,
    )
    assert list(table.status) == ["ok", "ok", "invalid"]
    assert "width" in table.loc[2, "message"]
    for i, w in enumerate(widths[:2]):
        # The preset with that width, started where the base model starts (the preset
        # puts its static equilibrium, which the defect shifts, into the initial state).
        ref_model = gear_pair_6dof(defects=defect(w))
        for dof in base.dofs:
            record = base.spec(dof)
            if record.initial_position is not None or record.initial_velocity is not None:
                ref_model.set_initial(
                    dof, position=record.initial_position, velocity=record.initial_velocity
                )
        ref = gc.simulate(ref_model, **kw)
        assert table.loc[i, "gear.rms"] == ref.rms("gear")
    assert table.loc[0, "gear.rms"] != table.loc[1, "gear.rms"]  # the width reached the core
    # An unknown field names the valid ones, the defect's among them.
    with pytest.raises(ValueError, match=r"unknown parameter.*mesh\.defects\[0\]\.width"):
        gc.sweep(base, {"mesh.defects[0].size": [1e-3]}, progress=False, **kw)
