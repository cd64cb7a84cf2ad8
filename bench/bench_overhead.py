"""Per-call overhead of a tiny simulation (one mass, 10 output intervals).

Target (DESIGN.md §5): <= 50 us per gearcore.simulate call. The same model through
scipy.integrate.solve_ivp is the reference in the same pytest-benchmark group (its
extra_info names the baseline); it runs first, so gearcore's test records its median with
the baseline's into bench/results/measurements.json (bench/conftest.py).

    bash tools/dev.sh bench -k overhead
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearcore as gc

K, MASS, X0 = 1e4, 1.0, 1e-3
W = math.sqrt(K / MASS)


def tiny_model():
    m = gc.Model()
    m.add_mass("x", MASS)
    m.add_spring("s", "x", stiffness=K)
    m.set_initial("x", position=X0)
    return m


GROUP = "overhead-tiny"
BASELINE = "scipy solve_ivp RK45"
MEDIANS: dict[str, float] = {}  # the baseline's median, for gearcore's record


def _median(benchmark):
    """The run's median, or None with --benchmark-disable (one unmeasured call)."""
    stats = getattr(benchmark, "stats", None)
    return None if stats is None else stats.stats.median


@pytest.mark.benchmark(group=GROUP)
def test_scipy_tiny_solve_ivp(benchmark):
    t = np.linspace(0, 1e-3, 11)

    def rhs(_t, y):
        return [y[1], -K / MASS * y[0]]

    benchmark.extra_info["role"] = "baseline"
    sol = benchmark(solve_ivp, rhs, (0, 1e-3), [X0, 0.0], t_eval=t, rtol=1e-6, atol=1e-12)
    assert np.max(np.abs(sol.y[0] - X0 * np.cos(W * t))) < 1e-4 * X0 * 10
    median = _median(benchmark)
    if median is not None:
        MEDIANS[BASELINE] = median


@pytest.mark.benchmark(group=GROUP)
def test_gearcore_tiny_simulate(benchmark, record):
    m = tiny_model()
    benchmark.extra_info["baseline"] = BASELINE
    sol = benchmark(gc.simulate, m, 1e-3, 1e-4, rtol=1e-6)
    assert len(sol.t) == 11
    assert np.max(np.abs(sol.position("x") - X0 * np.cos(W * sol.t))) < 1e-5 * X0 * 10
    median = _median(benchmark)
    if median is not None:
        baseline = {"baseline": BASELINE, "baseline_value": MEDIANS[BASELINE]} if MEDIANS else {}
        record(GROUP, "gearcore simulate", median, rtol=1e-6, samples=11, **baseline)
