"""Every plot function renders to PNG under Agg on a small solution."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
import pytest

import gearcore as gc
from gearcore import plotting


@pytest.fixture(scope="module")
def sol():
    return gc.simulate(
        gc.presets.neutral_rattle(clutch_stiffness=0.2, idle_angle=0.5), t_end=0.2, dt=1e-4
    )


def _png(fig, tmp_path, name):
    path = tmp_path / f"{name}.png"
    fig.savefig(path, dpi=60)
    plt.close(fig)
    assert path.stat().st_size > 1000


def test_solution_plots_render(sol, tmp_path):
    _png(sol.plot_time(["flywheel", "input"], "acceleration"), tmp_path, "time")
    _png(sol.plot_force("mesh"), tmp_path, "force")
    _png(sol.plot_phase("loose"), tmp_path, "phase")
    _png(sol.plot_phase("loose", deviation=False), tmp_path, "phase_abs")
    fig = sol.plot_spectrum(
        ["flywheel", "input"], orders=[1, 2], speed=gc.presets.PAPER_IDLE_SPEED, fmax=200
    )
    assert "2×" in [t.get_text() for t in fig.axes[0].texts]
    _png(fig, tmp_path, "spectrum")
    _png(sol.plot_spectrogram("input", fmax=500), tmp_path, "spectrogram")
    _png(sol.plot_contact("mesh"), tmp_path, "contact")
    _png(sol.plot_contact("clutch"), tmp_path, "stage")


def test_plots_take_an_axes_and_reject_bad_input(sol):
    fig, axes = plt.subplots(1, 2)
    assert sol.plot_time("loose", ax=axes[0]) is fig
    assert sol.plot_spectrum("loose", ax=axes[1]) is fig
    plt.close(fig)
    with pytest.raises(ValueError, match="unknown name 'nope'"):
        sol.plot_contact("nope")
    with pytest.raises(ValueError, match="orders need"):
        sol.plot_spectrum("loose", orders=[1])
    with pytest.raises(ValueError, match="quantity"):
        sol.plot_spectrogram("loose", "jerk")


def test_sweep_plots_render(tmp_path):
    table = pd.DataFrame(
        [
            {"k": k, "friction": f, "l_beta": k - 2 * f}
            for k in (0.1, 0.3, 1.0, 3.0)
            for f in (0.2, 0.6, 1.2)
        ]
    )
    _png(
        plotting.plot_sweep(
            table,
            "k",
            "l_beta",
            by="friction",
            logx=True,
            threshold=0.0,
            xlabel="k_t [N m/deg]",
            ylabel="L_beta [dB]",
        ),
        tmp_path,
        "sweep",
    )
    _png(
        plotting.plot_map(
            table, "k", "friction", "l_beta", logx=True, contour=0.0, label="L_beta [dB]"
        ),
        tmp_path,
        "map",
    )
    with pytest.raises(ValueError, match="no column"):
        plotting.plot_map(table, "k", "nope", "l_beta")
