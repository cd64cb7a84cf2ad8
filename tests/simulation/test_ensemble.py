"""Ensembles (gearcore.ensemble, gearcore.simulation.perturb): replicates, statistics, comparisons,
regimes, reproducibility across threads and executors (issue 23)."""

from __future__ import annotations

import concurrent.futures as cf
import math
import multiprocessing
import pickle

import numpy as np
import pandas as pd
import pytest

import gearcore as gc
from gearcore.analysis import uncertainty
from gearcore.model import specs

# The order-2 forcing period of the rattle benchmarks (flywheel at 800 rpm).
ORDER2_PERIOD = 2 * math.pi / (2 * 800 * math.pi / 30)


# -- a process with a known answer --------------------------------------------------------
WN, ZETA = 2 * math.pi * 10.0, 0.3
FREQS = np.array([4.3, 7.9, 11.2, 16.7])  # Hz: incommensurate, none a multiple of 1/window
AMPS = np.array([1.0, 0.8, 0.6, 0.4])  # N


def oscillator() -> gc.Model:
    m = gc.Model()
    m.add_mass("x", 1.0)
    m.add_spring("k", "x", stiffness=WN**2, damping=2 * ZETA * WN)
    m.add_load("f", "x", harmonics=[(2 * math.pi * f, a, 0.0) for f, a in zip(FREQS, AMPS)])
    return m


def exact_mean_square_acceleration() -> float:
    """E over independent uniform phases of the mean square of x'' over any window, in
    steady state: sum of w^4 |H(w)|^2 A^2 / 2 (the cross terms have zero expectation and
    E[cos^2(wt + phi)] = 1/2 at every t)."""
    w = 2 * math.pi * FREQS
    h2 = 1.0 / ((WN**2 - w**2) ** 2 + (2 * ZETA * WN * w) ** 2)
    return float(np.sum(w**4 * h2 * AMPS**2 / 2))


def test_the_interval_covers_a_closed_form_mean_square_in_95_percent_of_ensembles():
    # 2000 replicates of a linear oscillator under a random-phase multisine, cut into 200
    # independent ensembles of 10: each one's 95 % t interval of the mean square must
    # cover the closed form in about 95 % of them. Binomial sd at 200: 1.5 %; the band
    # 0.90..0.99 is > 3 sd below and > 2.6 sd above (t intervals of a skewed quantity
    # cover slightly less than nominal). The transient (decay rate zeta*wn = 18.8 /s) is
    # 1e-8 of the amplitude at the window's start: far below the 2 % interval width.
    e = gc.ensemble(
        oscillator(),
        2000,
        perturb=gc.perturb.excitation_phase(independent=True),
        t_end=1.3,
        dt=1e-3,
        metrics=[gc.sweep.rms("x", window=(1.0, 1.3))],
        seed=7,
        progress=False,
    )
    ms = e.samples("x.rms") ** 2
    assert len(ms) == 2000
    exact = exact_mean_square_acceleration()
    groups = ms.reshape(200, 10)
    covered = np.mean([uncertainty.estimate(g).contains(exact) for g in groups])
    assert 0.90 <= covered <= 0.99
    # The whole ensemble's mean agrees within its own interval too.
    assert uncertainty.estimate(ms).contains(exact)


# -- replicates, reproducibility -----------------------------------------------------------
def r2_ensemble(**kw):
    args = dict(
        perturb=gc.perturb.initial(velocity=1e-3),
        t_end=0.15,
        dt=1e-4,
        metrics=[gc.sweep.rms("loose", window=(0.05, 0.15)), gc.sweep.impacts("mesh")],
        seed=11,
        progress=False,
    )
    args.update(kw)
    return gc.ensemble(gc.presets.rattle_benchmark("R2"), 4, **args)


def test_replicates_are_bit_identical_across_thread_counts_and_executors():
    params = {"clutch.stiffness": [500.0, 884.6]}
    one = r2_ensemble(parameters=params, threads=1).table
    two = r2_ensemble(parameters=params, threads=2).table
    pd.testing.assert_frame_equal(one, two, check_exact=True)
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = r2_ensemble(parameters=params, executor=pool, chunk_size=3).table
    pd.testing.assert_frame_equal(one, remote, check_exact=True)


def test_a_dask_cluster_runs_the_same_replicates():
    import distributed

    local = r2_ensemble().table
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = r2_ensemble(executor=client.get_executor()).table
    pd.testing.assert_frame_equal(local, remote, check_exact=True)


def test_the_seed_decides_the_draws_and_designs_share_them():
    a, b = r2_ensemble(), r2_ensemble()
    pd.testing.assert_frame_equal(a.table, b.table, check_exact=True)
    other = r2_ensemble(seed=12)
    assert not np.array_equal(a.samples("loose.rms"), other.samples("loose.rms"))
    assert a.seed == 11
    # Replicate r of a design does not depend on the other designs (common random
    # numbers): the base design alone equals design 1 of a two-design ensemble.
    k = gc.presets.rattle_benchmark("R2").spec("clutch").stiffness
    two = r2_ensemble(parameters={"clutch.stiffness": [500.0, k]})
    np.testing.assert_array_equal(a.samples("loose.rms"), two.samples("loose.rms", 1))
    # The replicates differ (chaos amplifies the 1e-3 rad/s deviation).
    assert np.unique(a.samples("loose.rms")).size == 4
    # No seed: fresh entropy, kept so the ensemble can be rerun.
    fresh = r2_ensemble(seed=None)
    again = r2_ensemble(seed=fresh.seed)
    pd.testing.assert_frame_equal(fresh.table, again.table, check_exact=True)


def test_a_replicate_is_the_perturbed_model_simulated():
    e = r2_ensemble()
    base = gc.presets.rattle_benchmark("R2")
    rng = np.random.default_rng(np.random.SeedSequence(11, spawn_key=(2, 0)))
    records = gc.perturb.initial(velocity=1e-3).apply(base.specs, rng)
    sol = gc.simulate(gc.Model.from_specs(records), t_end=0.15, dt=1e-4)
    assert e.samples("loose.rms")[2] == sol.rms("loose", window=(0.05, 0.15))


# -- statistics -----------------------------------------------------------------------------
def test_summary_compare_and_convergence_are_the_uncertainty_functions_on_the_replicates():
    e = r2_ensemble(parameters={"clutch.stiffness": [500.0, 884.6]})
    s = e.summary()
    assert list(s.columns[:3]) == ["design", "clutch.stiffness", "metric"]
    row = s[(s.design == 1) & (s.metric == "loose.rms")].iloc[0]
    ref = uncertainty.estimate(e.samples("loose.rms", 1))
    assert row["mean"] == ref.mean and row["ci_low"] == ref.ci_low and row["n"] == 4
    a, b = e.samples("loose.rms", 0), e.samples("loose.rms", 1)
    got = e.compare("loose.rms", {"clutch.stiffness": 500.0}, 1, kind="reduction")
    want = uncertainty.reduction(a, b, paired=True)
    assert (got.mean, got.ci_low, got.ci_high) == (want.mean, want.ci_low, want.ci_high)
    diff = e.compare("loose.rms", 0, 1, kind="difference", paired=False)
    assert diff.mean == pytest.approx(b.mean() - a.mean(), rel=1e-12)
    conv = e.convergence("loose.rms", 0)
    assert list(conv["n"]) == [2, 3, 4]
    assert conv["mean"].iloc[-1] == pytest.approx(a.mean(), rel=1e-12)
    assert e.replicates_for("loose.rms", relative=0.01) >= 4


def test_failed_runs_are_rows_not_exceptions_and_drop_out_of_the_statistics():
    # A negative stiffness is refused by the model: those rows are "invalid".
    e = r2_ensemble(parameters={"clutch.stiffness": [884.6, -1.0]})
    assert set(e.table[e.table.design == 1].status) == {"invalid"}
    assert len(e.samples("loose.rms", 1)) == 0
    assert e.designs().loc[1, "runs_failed"] == 4
    s = e.summary()
    assert s[(s.design == 1)].failed.tolist() == [4, 4, 4]
    with pytest.raises(ValueError):
        e.estimate("loose.rms", 1)


# -- regimes --------------------------------------------------------------------------------
def test_a_periodic_design_reads_as_one_orbit_and_a_rattling_one_as_chaotic():
    # R1: start-up impacts, then steady contact (the clutch mode decays at 4.9 /s, so the
    # section waits 2.4 s); its replicates meet on one orbit, their spread at solver-error
    # level. R2 rattles: its replicates scatter by percent.
    section = gc.simulation.ensembles.Section(("input", "loose"), ORDER2_PERIOD, 16)
    kw = dict(
        perturb=gc.perturb.initial(velocity=1e-3),
        t_end=3.0,
        dt=1e-4,
        metrics=[gc.sweep.rms("loose", window=(2.5, 3.0))],
        seed=3,
        progress=False,
        section=section,
    )
    quiet = gc.ensemble(gc.presets.rattle_benchmark("R1"), 4, **kw)
    loud = gc.ensemble(gc.presets.rattle_benchmark("R2"), 4, **kw)
    q, r = quiet.regime(), loud.regime()
    assert q.verdict == "periodic" and q.period == 1
    assert r.verdict == "chaotic"
    spread = quiet.samples("loose.rms")
    assert np.std(spread) / np.mean(spread) < 1e-8  # rtol 1e-8
    chaotic = loud.samples("loose.rms")
    assert np.std(chaotic) / np.mean(chaotic) > 1e-2
    assert set(quiet.summary().regime) == {"periodic"}
    assert "_section.0.0" not in quiet.table.columns
    # Metrics of several columns keep their names beside a section, in a list or a dict.
    rattle = gc.sweep.rattle(
        driving_gear="input", loose_gear="loose", reference="flywheel", mesh="mesh"
    )
    short = dict(kw, t_end=0.5, metrics=[rattle, gc.sweep.rms("loose")])
    short["section"] = gc.simulation.ensembles.Section(("loose",), ORDER2_PERIOD, 4)
    listed = gc.ensemble(gc.presets.rattle_benchmark("R2"), 2, **short)
    plain = gc.ensemble(gc.presets.rattle_benchmark("R2"), 2, **dict(short, section=None))
    assert listed.metrics == plain.metrics and "l_beta" in plain.metrics
    named = gc.ensemble(gc.presets.rattle_benchmark("R2"), 2, **dict(short, metrics={"r": rattle}))
    assert "r.l_beta" in named.metrics and named.regime().verdict in ("chaotic", "periodic")


# -- the solver tolerance -------------------------------------------------------------------
def test_tolerance_check_tabulates_each_rtol_against_the_reference_interval():
    out = gc.tolerance_check(
        gc.presets.rattle_benchmark("R2"),
        "loose.rms",
        rtols=(1e-6, 1e-8),
        replicates=4,
        perturb=gc.perturb.initial(velocity=1e-3),
        t_end=0.15,
        dt=1e-4,
        metrics=[gc.sweep.rms("loose", window=(0.05, 0.15))],
        progress=False,
    )
    assert list(out.rtol) == [1e-6, 1e-8]
    assert out.reference.tolist() == [False, True]
    assert out["within"].dtype == bool
    with pytest.raises(ValueError, match="rtols"):
        gc.tolerance_check(
            gc.presets.rattle_benchmark("R2"),
            "loose.rms",
            rtols=(1e-8,),
            replicates=2,
            perturb=gc.perturb.initial(),
            t_end=0.01,
            dt=1e-4,
            metrics=[gc.sweep.rms("loose")],
        )


# -- perturbations --------------------------------------------------------------------------
def test_initial_deviations_have_the_stated_size_and_leave_prescribed_dofs_alone():
    base = gc.presets.rattle_benchmark("R2").specs
    p = gc.perturb.initial(position={"loose": 1e-4}, velocity=2e-3)
    dv, dq = [], []
    for r in range(2000):
        out = {s.name: s for s in p.apply(base, np.random.default_rng(r))}
        loose = out["loose"]
        dv.append(loose.initial_velocity - loose.speed)
        dq.append(loose.initial_position - loose.position)
        assert out["input"].initial_position == out["input"].position  # no size for input
        assert out["flywheel"].initial_velocity is None  # prescribed
    # Sample sd of 2000 normal draws: within 5 % (about 3 standard errors, 1.6 % each).
    assert np.std(dv) == pytest.approx(2e-3, rel=0.05)
    assert np.std(dq) == pytest.approx(1e-4, rel=0.05)
    assert abs(np.mean(dv)) < 3 * 2e-3 / math.sqrt(2000)
    with pytest.raises(ValueError, match="not free DOFs"):
        gc.perturb.initial(dofs=["flywheel"]).apply(base, np.random.default_rng(0))
    with pytest.raises(ValueError, match="non-negative"):
        gc.perturb.initial(velocity=-1.0)


def test_an_excitation_shift_moves_the_waveform_in_time():
    m = oscillator()
    p = gc.perturb.excitation_phase()
    out = [s for s in p.apply(m.specs, np.random.default_rng(5)) if isinstance(s, specs.Load)]
    (load,) = out

    def force(rows, t):
        return sum(a * math.cos(w * t + ph) for w, a, ph in rows)

    # The same waveform, shifted by one tau (the perturbation's first draw, uniform over
    # the slowest harmonic's period): f_new(t) = f_old(t + tau) for every t.
    (base_load,) = [s for s in m.specs if isinstance(s, specs.Load)]
    tau = np.random.default_rng(5).uniform(0.0, 1.0 / FREQS.min())
    assert 0 < tau < 1.0 / FREQS.min()
    for t in (0.0, 0.013, 0.41):
        want = force(base_load.harmonics, t + tau)
        assert force(load.harmonics, t) == pytest.approx(want, abs=1e-12)
    indep = gc.perturb.excitation_phase(independent=True)
    phases = np.array(
        [
            [h[2] for h in s.harmonics]
            for r in range(500)
            for s in indep.apply(m.specs, np.random.default_rng(r))
            if isinstance(s, specs.Load)
        ]
    )
    # Uniform on [0, 2 pi): mean pi (sd of the mean 0.081 at 500 draws; 4 sd band).
    assert np.all((phases >= 0) & (phases < 2 * math.pi))
    assert np.abs(phases.mean(axis=0) - math.pi).max() < 0.33
    with pytest.raises(ValueError, match="not loads"):
        gc.perturb.excitation_phase(loads=["k"]).apply(m.specs, np.random.default_rng(0))


def test_a_rack_random_pitch_draws_a_new_rack_per_replicate():
    from gearcore.studies import rack_defects

    m = gc.presets.dual_idler_rack(errors=rack_defects.conditions()["pitch_gap"])
    meshes = [s.name for s in m.specs if isinstance(s, specs.RackMesh)]
    assert len(meshes) >= 2
    p = gc.perturb.rack_random_pitch(first_tooth=8, count=11, amplitude=20e-6)
    one = {s.name: s for s in p.apply(m.specs, np.random.default_rng(1))}
    a, b = (
        one[meshes[0]],
        {s.name: s for s in p.apply(m.specs, np.random.default_rng(2))}[meshes[0]],
    )
    assert one[meshes[1]].errors == a.errors  # one rack under every mesh
    pa = [a.errors.tooth_position(j) for j in range(6, 22)]
    pb = [b.errors.tooth_position(j) for j in range(6, 22)]
    assert pa != pb
    assert pa[:2] == pb[:2]  # teeth before the varied ones keep the design's errors
    with pytest.raises(ValueError, match="not rack meshes"):
        gc.perturb.rack_random_pitch("nope", first_tooth=8, count=2, amplitude=1e-6).apply(
            m.specs, np.random.default_rng(0)
        )


def test_perturbations_pickle():
    for p in (
        gc.perturb.initial(velocity={"loose": 1e-3}),
        gc.perturb.excitation_phase(loads=["f"]),
        gc.perturb.rack_random_pitch("m", first_tooth=1, count=2, amplitude=1e-6),
    ):
        assert pickle.loads(pickle.dumps(p)) == p


# -- errors ---------------------------------------------------------------------------------
def test_bad_arguments_name_themselves():
    m = gc.presets.rattle_benchmark("R2")
    kw = dict(t_end=0.01, dt=1e-4, metrics=[gc.sweep.rms("loose")], progress=False)
    init = gc.perturb.initial()
    with pytest.raises(ValueError, match="replicates must be an integer >= 2"):
        gc.ensemble(m, 1, perturb=init, **kw)
    with pytest.raises(ValueError, match="perturb must be"):
        gc.ensemble(m, 2, perturb="initial", **kw)
    with pytest.raises(ValueError, match="at least one perturbation"):
        gc.ensemble(m, 2, perturb=[], **kw)
    with pytest.raises(ValueError, match="perturb.custom"):
        gc.ensemble(m, 2, perturb=[lambda r, g: r], **kw)
    with pytest.raises(ValueError, match="'replicate' is a column"):
        gc.ensemble(m, 2, perturb=init, parameters={"replicate": [1]}, **kw)
    with pytest.raises(ValueError, match="unknown parameter"):
        gc.ensemble(m, 2, perturb=init, parameters={"clutch.stifness": [1.0]}, **kw)
    with pytest.raises(ValueError, match="randomness comes from perturb"):
        gc.ensemble(m, 2, perturb=init, parameters={"clutch.stiffness": lambda g: 1.0}, **kw)
    with pytest.raises(ValueError, match="do not fit in the run"):
        gc.ensemble(
            m, 2, perturb=init, section=gc.simulation.ensembles.Section(("loose",), 0.01, 8), **kw
        )
    with pytest.raises(ValueError, match="initial_state"):
        gc.ensemble(m, 2, perturb=init, initial_state=np.zeros(4), **kw)
    with pytest.raises(ValueError, match="seed must be"):
        gc.ensemble(m, 2, perturb=init, seed=-1, **kw)
    e = gc.ensemble(m, 2, perturb=init, **kw)
    with pytest.raises(ValueError, match="metric 'nope'"):
        e.samples("nope")
    with pytest.raises(ValueError, match="design 3"):
        e.samples("loose.rms", 3)
    with pytest.raises(ValueError, match="kind must be"):
        e.compare("loose.rms", 0, 0, kind="percent")
    with pytest.raises(ValueError, match="section="):
        e.regime()


def test_custom_perturbations_and_factories_with_rng():
    def heavier(records, rng):
        import dataclasses

        return [
            dataclasses.replace(r, inertia=r.inertia * (1 + 0.01 * rng.standard_normal()))
            if isinstance(r, specs.Inertia) and r.name == "loose"
            else r
            for r in records
        ]

    def factory(stiffness, rng):
        import dataclasses

        records = gc.presets.rattle_benchmark("R2").specs
        records = [
            dataclasses.replace(r, stiffness=stiffness) if r.name == "clutch" else r
            for r in records
        ]
        return gc.Model.from_specs(records)

    e = gc.ensemble(
        factory,
        3,
        perturb=gc.perturb.custom(heavier),
        parameters={"stiffness": [884.6]},
        t_end=0.02,
        dt=1e-4,
        metrics=[gc.sweep.rms("loose")],
        seed=1,
        progress=False,
    )
    assert e.table.status.tolist() == ["ok"] * 3
    assert np.unique(e.samples("loose.rms")).size == 3


def test_plots_return_figures(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    e = r2_ensemble(parameters={"clutch.stiffness": [500.0, 884.6]})
    fig = e.plot_metric("loose.rms")
    assert fig.axes[0].get_xlabel() == "clutch.stiffness"
    fig.savefig(tmp_path / "m.png")
    fig = e.plot_convergence("loose.rms", 1)
    assert fig.axes[0].get_xlabel() == "replicates"
    assert "4 replicates" in repr(e) or "x 4 replicates" in repr(e)
