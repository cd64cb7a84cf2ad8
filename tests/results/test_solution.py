"""Solution exports and plots; simulations in parallel threads (the GIL is released)."""

from concurrent.futures import ThreadPoolExecutor

import matplotlib.figure
import numpy as np
import pytest

import gearcore as gc


def test_to_pandas_and_csv(tmp_path):
    sol = gc.simulate(gc.presets.rattle_benchmark("R1"), t_end=0.01, dt=1e-4)
    df = sol.to_pandas()
    assert len(df) == 101
    assert {"loose.velocity", "flywheel.reaction", "mesh.force"} <= set(df.columns)
    np.testing.assert_array_equal(df["loose.acceleration"].to_numpy(), sol.acceleration("loose"))
    sol.to_csv(tmp_path / "s.csv")
    assert (tmp_path / "s.csv").read_text().startswith("t,flywheel.position")


def test_plots_render_to_png(tmp_path):
    sol = gc.simulate(gc.presets.rattle_benchmark("R2"), t_end=0.05, dt=1e-4)
    for fig in (
        sol.plot_time(["input", "loose"], "velocity"),
        sol.plot_time("loose", "acceleration", t_range=(0.01, 0.04)),
        sol.plot_force("mesh"),
    ):
        assert isinstance(fig, matplotlib.figure.Figure)
        ax = fig.axes[0]
        assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()  # units on both axes
        fig.savefig(tmp_path / "p.png")
        assert (tmp_path / "p.png").stat().st_size > 1000


def test_parallel_threads_give_the_sequential_results():
    models = [gc.presets.rattle_benchmark(c) for c in ("R1", "R2", "R1", "R2")]
    run = lambda m: gc.simulate(m, t_end=0.2, dt=1e-4).velocity("loose").copy()
    sequential = [run(m) for m in models]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(run, models))
    for a, b in zip(sequential, parallel):
        np.testing.assert_array_equal(a, b)  # no shared state: bit-identical


def test_save_and_load_keep_the_whole_api(tmp_path):
    model = gc.presets.neutral_rattle(clutch_stiffness=0.2, idle_angle=0.5)
    sol = gc.simulate(model, t_end=0.1, dt=1e-4)
    path = sol.save(tmp_path / "run")
    assert path.name == "run.npz"
    back = gc.load_solution(path)
    for dof in model.dofs:
        np.testing.assert_array_equal(back.acceleration(dof), sol.acceleration(dof))
        assert back.rms(dof, window=(0.05, 0.1)) == sol.rms(dof, window=(0.05, 0.1))
    np.testing.assert_array_equal(back.mode("clutch"), sol.mode("clutch"))
    assert back.events.equals(sol.events)
    assert back.stats == sol.stats and back.success
    kw = dict(
        driving_gear="input",
        loose_gear="loose",
        reference="flywheel",
        mesh="mesh",
        window=(0.05, 0.1),
    )
    assert gc.metrics.rattle(back, **kw).l_beta == gc.metrics.rattle(sol, **kw).l_beta
    assert repr(back) == repr(sol)
    np.testing.assert_array_equal(back.final_state(), sol.final_state())
    with pytest.raises(ValueError, match="not a gearcore solution"):
        (tmp_path / "junk.npz").write_bytes(b"junk")
        gc.load_solution(tmp_path / "junk.npz")
