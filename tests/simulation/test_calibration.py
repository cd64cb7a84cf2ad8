"""gearcore.calibrate against closed forms: a harmonically forced oscillator whose
steady acceleration RMS is known exactly, its stiffness and damping identified from the
RMS at five forcing frequencies."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore.simulation import perturb
from gearcore.simulation.calibration import DIFF_STEP, calibrate

J, K, C, F = 1.0, 1000.0, 6.0, 10.0  # kg m², N m/rad, N m s/rad, N m
FREQUENCIES = [3.0, 4.0, 5.0, 6.0, 8.0]  # Hz: whole periods in the 2 s window
WINDOW = (3.0, 5.0)  # s: the transient has decayed to e^(-C t / 2J) ~ 1e-4 at 3 s
BOUNDS = {"spring.stiffness": (500.0, 2000.0), "spring.damping": (2.0, 20.0)}


def oscillator() -> gc.Model:
    m = gc.Model()
    m.add_inertia("body", J)
    m.add_spring("spring", "body", stiffness=K, damping=C)
    m.add_load("force", "body", harmonics=[(2 * math.pi * 5.0, F, 0.0)])
    return m


def closed_form_rms(k: float, c: float, hz: float) -> float:
    """Steady acceleration RMS: omega² F / |k - J omega² + i c omega| / sqrt(2)."""
    w = 2 * math.pi * hz
    return w**2 * F / math.hypot(k - J * w**2, c * w) / math.sqrt(2)


def run(targets, **kw):
    kw.setdefault("log", list(BOUNDS))
    return calibrate(
        oscillator(),
        BOUNDS,
        {"force.harmonics[0][0]": [2 * math.pi * f for f in FREQUENCIES]},
        targets,
        metric="body.rms",
        metrics=[gc.sweep.rms("body", window=WINDOW)],
        t_end=WINDOW[1],
        dt=1e-3,
        replicates=kw.pop("replicates", 1),
        progress=False,
        rtol=1e-10,
        **kw,
    )


@pytest.fixture(scope="module")
def exact():
    return run([closed_form_rms(K, C, f) for f in FREQUENCIES])


def test_recovers_the_true_stiffness_and_damping_from_exact_targets(exact):
    # The targets are the closed form; the objective's only misfit is the transient left
    # at 3 s (~1e-4 relative) and the integration error: 0.5 % bounds what least squares
    # must reach from a grid of five points per unknown.
    assert exact.values["spring.stiffness"] == pytest.approx(K, rel=5e-3)
    assert exact.values["spring.damping"] == pytest.approx(C, rel=5e-3)
    assert exact.rms_residual < 1e-2
    assert set(exact.evaluations["source"]) == {"grid", "refine"}
    assert (exact.evaluations["source"] == "grid").sum() == 25
    assert exact.evaluations.loc[exact.evaluations["objective"].idxmin(), "in_region"]


def test_the_fit_predicts_the_closed_form_at_every_condition(exact):
    fit = exact.fit
    k, c = exact.values["spring.stiffness"], exact.values["spring.damping"]
    for _, row in fit.iterrows():
        hz = row["force.harmonics[0][0]"] / (2 * math.pi)
        assert row["mean"] == pytest.approx(closed_form_rms(k, c, hz), rel=1e-3)
        assert row["target"] == pytest.approx(closed_form_rms(K, C, hz), rel=1e-12)


def test_linearized_covariance_matches_the_closed_form_jacobian():
    """Known sigma: the covariance is (J^T J)^-1 with J the finite-difference Jacobian of
    the residuals in the unit-scaled unknowns; here J from the closed form, same steps."""
    sigma = 0.02 * np.array([closed_form_rms(K, C, f) for f in FREQUENCIES])
    cal = run([closed_form_rms(K, C, f) for f in FREQUENCIES], sigma=sigma)
    lo = {n: b[0] for n, b in BOUNDS.items()}
    span = {n: math.log(b[1] / b[0]) for n, b in BOUNDS.items()}
    u = {n: math.log(cal.values[n] / lo[n]) / span[n] for n in BOUNDS}

    def residuals(uu):
        k = lo["spring.stiffness"] * math.exp(uu["spring.stiffness"] * span["spring.stiffness"])
        c = lo["spring.damping"] * math.exp(uu["spring.damping"] * span["spring.damping"])
        y = np.array([closed_form_rms(k, c, f) for f in FREQUENCIES])
        return (y - [closed_form_rms(K, C, f) for f in FREQUENCIES]) / sigma

    r0 = residuals(u)
    cols = []
    for n in BOUNDS:
        step = DIFF_STEP if u[n] + DIFF_STEP <= 1 else -DIFF_STEP
        cols.append((residuals({**u, n: u[n] + step}) - r0) / step)
    jac = np.column_stack(cols)
    expected = np.linalg.inv(jac.T @ jac)
    # The simulated RMS differ from the closed form by ~1e-4 relative (transient) and the
    # FD differences are over 5 % steps: 2 % on the covariance entries.
    np.testing.assert_allclose(cal.covariance, expected, rtol=2e-2)
    se = cal.unknowns.set_index("unknown")["standard_error"]
    for j, n in enumerate(BOUNDS):
        assert se[n] == pytest.approx(cal.values[n] * span[n] * math.sqrt(expected[j, j]), rel=2e-2)
    assert cal.sigma_known and cal.threshold == pytest.approx(5.991464547, rel=1e-9)  # chi2_2(95 %)


def test_noisy_targets_the_truth_inside_the_interval():
    """Targets with 2 % known noise (fixed draw): the truth lies inside the linearized
    95 % intervals; the interval for a log-scaled unknown is multiplicative."""
    rng = np.random.default_rng(7)
    clean = np.array([closed_form_rms(K, C, f) for f in FREQUENCIES])
    sigma = 0.02 * clean
    cal = run(clean + sigma * rng.standard_normal(len(clean)), sigma=sigma)
    table = cal.unknowns.set_index("unknown")
    for name, truth in (("spring.stiffness", K), ("spring.damping", C)):
        row = table.loc[name]
        assert row["ci_low"] < truth < row["ci_high"]
        assert row["value"] ** 2 == pytest.approx(row["ci_low"] * row["ci_high"], rel=1e-9)
        assert row["region_low"] <= row["value"] <= row["region_high"]
    assert cal.degrees_of_freedom == 3


def test_unknown_sigma_uses_the_f_region(exact):
    from scipy import stats

    assert not exact.sigma_known
    p, dof = 2, len(FREQUENCIES) - 2
    assert exact.threshold == pytest.approx(
        exact.objective * p / dof * stats.f.ppf(0.95, p, dof), rel=1e-12
    )


def test_replicates_run_as_an_ensemble_with_common_perturbations():
    cal = run(
        [closed_form_rms(K, C, f) for f in FREQUENCIES],
        replicates=2,
        perturb=perturb.initial(velocity=1e-6),
        grid=2,
        refine=False,
    )
    assert len(cal.evaluations) == 4 + 2  # the grid, then the Jacobian's two points
    assert (cal.predictions["n"] == 2).all()
    assert cal.unknowns["region_open"].dtype == bool


def test_markdown_and_plots(exact):
    md = exact.to_markdown()
    assert md.count("\n") == 2 + len(BOUNDS)
    assert "spring.stiffness" in md and "(log)" in md
    fig = exact.plot_fit()
    assert fig.axes[0].get_ylabel() == "body.rms"
    fig = exact.plot_region()
    assert fig.axes[0].get_xlabel() == "spring.stiffness"
    with pytest.raises(ValueError, match="not one of the unknowns"):
        exact.plot_region("nope")
    with pytest.raises(ValueError, match="condition 'x'"):
        exact.plot_fit("x")


@pytest.mark.parametrize(
    "change, match",
    [
        ({"unknowns": {}}, "non-empty dict"),
        ({"unknowns": {"spring.stiffness": (2.0, 1.0)}}, "high must exceed low"),
        ({"unknowns": {"spring.stiffness": (0.0, 1.0)}, "log": ["spring.stiffness"]}, "low > 0"),
        ({"log": ["mass"]}, "not unknowns"),
        ({"targets": [1.0, 2.0]}, "5 finite numbers"),
        ({"sigma": [1.0, -1.0, 1.0, 1.0, 1.0]}, "sigma must be positive"),
        ({"grid": 1}, "grid must be an integer"),
        ({"replicates": 2}, "need perturb"),
        ({"metric": "body.peak"}, "metric 'body.peak'"),
        ({"conditions": {"spring.damping": [1.0] * 5}}, "share names"),
        ({"conditions": [1, 2]}, "conditions must be"),
    ],
)
def test_bad_input_names_the_argument(change, match):
    args = {
        "unknowns": BOUNDS,
        "conditions": {"force.harmonics[0][0]": [2 * math.pi * f for f in FREQUENCIES]},
        "targets": [1.0] * 5,
        "log": [],
        "grid": 2,
        "replicates": 1,
        "metric": "body.rms",
    }
    args.update(change)
    with pytest.raises(ValueError, match=match):
        calibrate(
            oscillator(),
            args["unknowns"],
            args["conditions"],
            args["targets"],
            metric=args["metric"],
            metrics=[gc.sweep.rms("body", window=WINDOW)],
            t_end=WINDOW[1],
            dt=1e-3,
            sigma=args.get("sigma"),
            log=args["log"],
            grid=args["grid"],
            replicates=args["replicates"],
            progress=False,
        )


def test_too_few_targets_for_an_unknown_sigma():
    with pytest.raises(ValueError, match="cannot determine 2 unknowns"):
        calibrate(
            oscillator(),
            BOUNDS,
            {"force.harmonics[0][0]": [20.0, 30.0]},
            [1.0, 2.0],
            metric="body.rms",
            metrics=[gc.sweep.rms("body", window=WINDOW)],
            t_end=WINDOW[1],
            dt=1e-3,
            progress=False,
        )


def test_the_estimate_is_its_evaluated_point(exact):
    row = exact.evaluations.set_index("point").loc[exact.best_point]
    for name, value in exact.values.items():
        assert row[name] == value
    assert row["objective"] == exact.objective
    assert exact.fit["point"].eq(exact.best_point).all()
