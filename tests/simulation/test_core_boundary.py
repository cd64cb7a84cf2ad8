"""The typed boundary to the core: the simulation options as one bound struct, the solver
statistics' field list once, the output's size from the core."""

import pickle

import numpy as np
import pytest

import gearcore as gc
from gearcore import _core
from gearcore.simulation import run


def sdof():
    m = gc.Model()
    m.add_mass("x", 2.0)
    m.add_spring("s", "x", stiffness=8e4, damping=40.0)
    m.set_initial("x", position=1e-3)
    return m


def options(**kw):
    args = dict(
        t0=0.0,
        t_end=0.1,
        dt=1e-3,
        rtol=1e-8,
        method="bdf",
        max_step=None,
        max_steps=None,
        max_window_events=200,
        event_window=1e-5,
        exact_rms=True,
    )
    args.update(kw)
    return run.checked_options(**args)


def test_options_are_a_keyword_only_struct_with_the_core_defaults():
    o = _core.SimulationOptions()
    assert (o.t0, o.t_end, o.dt, o.rtol) == (0.0, 1.0, 1e-4, 1e-8)
    assert o.atol == [] and o.initial_state == [] and o.method == _core.Method.bdf
    assert (o.max_step, o.max_steps, o.max_window_events, o.event_window, o.exact_rms) == (
        0.0,
        0,
        200,
        1e-5,
        True,
    )
    with pytest.raises(TypeError):
        _core.SimulationOptions(0.0, 1.0)  # type: ignore[misc]
    o.atol = [1e-9, 1e-6]
    o.method = _core.Method.adams
    assert o.atol == [1e-9, 1e-6] and o.method == _core.Method.adams


def test_checked_options_build_the_struct_once_and_it_pickles():
    o = options(method="adams", max_step=1e-4, max_steps=1000, exact_rms=False)
    assert isinstance(o, _core.SimulationOptions)
    assert o.method == _core.Method.adams and o.max_step == 1e-4 and o.max_steps == 1000
    assert o.exact_rms is False and o.atol == [] and o.initial_state == []
    o.initial_state = [1e-3, 0.0]
    back = pickle.loads(pickle.dumps(o))
    fields = [
        "t0",
        "t_end",
        "dt",
        "rtol",
        "atol",
        "method",
        "max_step",
        "max_steps",
        "initial_state",
        "max_window_events",
        "event_window",
        "exact_rms",
    ]
    assert [getattr(back, f) for f in fields] == [getattr(o, f) for f in fields]
    # Defaults: max_step and max_steps 0 (the core's).
    d = options()
    assert d.max_step == 0.0 and d.max_steps == 0 and d.method == _core.Method.bdf


def test_core_simulate_takes_the_struct_and_equals_gc_simulate():
    m = sdof()
    o = options()
    raw = _core.simulate(m._core, o)
    sol = gc.simulate(m, 0.1, 1e-3)
    np.testing.assert_array_equal(raw.position, sol._raw.position)
    assert raw.stats.as_dict() == sol.stats


def test_run_batch_takes_the_struct_and_keyword_arguments():
    m = sdof()
    o = options()
    out = _core.run_batch([m._core, m._core], o, [_core.Reducer("rms", "x")], threads=1)
    assert out["done"].all() and out["stats"].shape == (2, len(_core.STATS_FIELDS))
    alone = _core.simulate(m._core, o)
    assert out["stats"][0].tolist() == list(alone.stats.as_dict().values())
    with pytest.raises(ValueError, match="atol needs 0, 1 or n lists"):
        _core.run_batch([m._core] * 3, o, [], atol=[[1e-9, 1e-6]] * 2)


def test_the_stats_field_list_is_the_dict_and_the_table_columns():
    m = sdof()
    assert tuple(gc.simulate(m, 0.1, 1e-3).stats) == _core.STATS_FIELDS
    table = gc.sweep(m, {"x.mass": [2.0]}, t_end=0.1, dt=1e-3, progress=False)
    assert set(_core.STATS_FIELDS) <= set(table.columns)


def test_output_bytes_per_sample_comes_from_the_core():
    m = sdof()
    m.add_mass("y", 1.0)
    m.add_drag("d", "y", viscous=1.0, coulomb=0.0, coulomb_speed=1.0)
    # t; five float64 channels per DOF; force (float64) and mode (1 byte) per element.
    assert run.output_bytes_per_sample(m) == 8 * (1 + 5 * 2 + 2) + 2
