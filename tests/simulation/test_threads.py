"""Concurrency: simulations and signal kernels in more threads than cores equal serial."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import gearcore as gc


def _run(k_t):
    sol = gc.simulate(gc.presets.neutral_rattle(clutch_stiffness=k_t), t_end=0.1, dt=1e-4)
    return sol.velocity("loose").copy(), sol.rms("input"), sol.stats["steps"]


def test_parallel_simulations_are_bit_identical_to_serial():
    stiffnesses = [15.44, 3.0, 0.75, 0.5, 0.4, 0.3, 0.2, 0.1]
    serial = [_run(k) for k in stiffnesses]
    with ThreadPoolExecutor(max_workers=8) as pool:  # 8 threads on a 2-core machine
        parallel = list(pool.map(_run, stiffnesses * 2))
    for i, (v, rms, steps) in enumerate(parallel):
        v0, rms0, steps0 = serial[i % len(stiffnesses)]
        assert np.array_equal(v, v0) and rms == rms0 and steps == steps0


def test_signal_kernels_from_many_threads_with_many_inner_threads():
    x = np.random.default_rng(0).standard_normal((16, 70_000)) + 3.0
    want = gc.signal.moments(x, threads=1)

    def job(_):
        return gc.signal.moments(x, threads=4)

    with ThreadPoolExecutor(max_workers=6) as pool:
        for got in pool.map(job, range(12)):
            for name in ("mean", "std", "kurtosis", "peak"):
                assert np.array_equal(getattr(got, name), getattr(want, name))


def test_a_reused_solver_equals_a_fresh_one():
    # Each thread keeps its CVODE instance and re-initializes it for the next run of the
    # same size and method. Runs after runs of the same size with other options (roots,
    # step caps, tolerances, Adams) give the same solution, bit for bit, as the first
    # run of a new thread.
    import threading

    r2 = gc.presets.rattle_benchmark("R2")  # 4 states, contact roots
    smooth = gc.Model()  # 4 states, no roots
    smooth.add_mass("a", 1.0)
    smooth.add_mass("b", 2.0)
    smooth.add_spring("s1", "a", stiffness=1e4, damping=1.0)
    smooth.add_spring("s2", "a", "b", stiffness=3e4)
    smooth.set_initial("a", position=1e-3)

    def run():
        return gc.simulate(r2, t_end=0.05, dt=1e-4)

    # The last warm-up run has events (its restarts set CVODE's initial step) and a
    # looser tolerance.
    for model, kw in (
        (smooth, {"max_step": 1e-5}),
        (smooth, {"method": "adams"}),
        (smooth, {"rtol": 1e-10}),
        (r2, {"rtol": 1e-6, "max_step": 2e-6}),
    ):
        gc.simulate(model, t_end=0.02, dt=1e-3, **kw)
    reused = run()
    fresh = {}
    thread = threading.Thread(target=lambda: fresh.setdefault("sol", run()))
    thread.start()
    thread.join()
    new = fresh["sol"]
    assert reused.stats == new.stats
    for dof in r2.dofs:
        np.testing.assert_array_equal(reused.acceleration(dof), new.acceleration(dof))
    np.testing.assert_array_equal(reused.force("mesh"), new.force("mesh"))
    assert reused.rms("loose") == new.rms("loose")
    assert reused.events.equals(new.events)
