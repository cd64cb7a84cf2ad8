"""gearcore.analysis.chaos: the verdict on known periodic, coexisting and chaotic systems (the
logistic map, a cubic map with two attractors, Ueda's driven Duffing oscillator through
scipy's solve_ivp), and bad input (issue #23).

Tolerances: the default tol 1e-3 of the scale. The periodic cases return to about 1e-8
of the scale or better (the map's rounding, solve_ivp's rtol 1e-9), the chaotic ones
stay at 0.1 or more; each test asserts both margins, not only the verdict."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gearcore.analysis import chaos


def iterate(f, x0, skip, keep):
    """Orbits of the map ``f`` from each start in ``x0``: ``keep`` points after ``skip``,
    shape (len(x0), keep)."""
    x = np.array(x0, dtype=float)
    for _ in range(skip):
        x = f(x)
    out = np.empty((x.size, keep))
    for j in range(keep):
        out[:, j] = x
        x = f(x)
    return out


def logistic(r):
    return lambda x: r * x * (1.0 - x)


STARTS = [0.1, 0.2, 0.3, 0.45, 0.7]


@pytest.mark.parametrize("r, period", [(2.8, 1), (3.2, 2), (3.5, 4), (3.83, 3)])
def test_logistic_map_periodic_windows(r, period):
    # Period doubling 1 -> 2 -> 4 (r = 2.8, 3.2, 3.5) and the period-3 window at 3.83
    # (May 1976, Nature 261:459). The replicates end at different phases of the cycle:
    # the phase alignment puts them on one orbit.
    pts = iterate(logistic(r), STARTS, 2000, 40)
    c = chaos.classify(pts, scale=1.0)
    assert c.verdict == "periodic" and c.periodic and c.period == period
    assert list(c.periods) == [period] * len(STARTS)
    assert c.recurrence < 1e-8 and c.spread < 1e-8
    assert c.to_dict() == {
        "verdict": "periodic",
        "period": period,
        "recurrence": c.recurrence,
        "spread": c.spread,
    }


@pytest.mark.parametrize("r", [3.7, 3.9, 4.0])
def test_logistic_map_chaos(r):
    pts = iterate(logistic(r), STARTS, 1000, 64)
    c = chaos.classify(pts, scale=1.0)
    assert c.verdict == "chaotic" and not c.periodic and c.period is None
    assert (c.periods == 0).all()
    assert c.recurrence > 0.1


def test_two_attractors_coexist():
    # x -> 1.5 x - x³ has the stable fixed points ±sqrt(0.5) (derivative 1.5 - 3x² = 0
    # there); a replicate goes to the one on its side of 0.
    pts = iterate(lambda x: 1.5 * x - x**3, [-0.4, -0.1, 0.2, 0.6], 200, 20)
    c = chaos.classify(pts, scale=2 * math.sqrt(0.5))
    assert c.verdict == "coexisting" and c.period is None
    assert list(c.periods) == [1, 1, 1, 1]
    assert c.recurrence < 1e-12 and c.spread == pytest.approx(1.0)


def test_different_periods_coexist_and_one_chaotic_replicate_decides():
    p1 = iterate(logistic(2.8), [0.3], 2000, 40)
    p2 = iterate(logistic(3.2), [0.3], 2000, 40)
    both = np.vstack([p1, p2])
    assert chaos.classify(both, scale=1.0).verdict == "coexisting"
    wild = iterate(logistic(4.0), [0.3], 1000, 40)
    c = chaos.classify(np.vstack([p2, p2, wild]), scale=1.0)
    assert c.verdict == "chaotic" and list(c.periods) == [2, 2, 0]


def test_a_period_beyond_max_period_is_not_recognized():
    pts = iterate(logistic(3.5), STARTS, 2000, 40)  # period 4
    assert chaos.classify(pts, scale=1.0, max_period=3).verdict == "chaotic"
    assert chaos.classify(pts, scale=1.0, max_period=4).period == 4


def test_quasi_periodic_reads_as_chaotic():
    # An irrational rotation never repeats: the documented limitation, told apart from
    # chaos by a Lyapunov exponent, not by classify.
    k = np.arange(64)
    pts = np.stack([np.cos(2 * np.pi * (k * (math.sqrt(5) - 1) / 2 + s)) for s in (0, 0.3)])
    assert chaos.classify(pts, scale=2.0).verdict == "chaotic"


SPP = 8  # samples per forcing period


def ueda(k, B, x0, skip, keep):
    """x'' + k x' + x³ = B cos t from (x0, 0): (x, x') at SPP samples per period 2π for
    ``keep`` periods after ``skip``, shape (keep SPP, 2)."""
    t = 2 * np.pi * (skip + np.arange(keep * SPP) / SPP)
    sol = solve_ivp(
        lambda _, y: [y[1], -k * y[1] - y[0] ** 3 + B * np.cos(_)],
        (0.0, t[-1]),
        [x0, 0.0],
        method="DOP853",
        rtol=1e-9,
        atol=1e-9,
        t_eval=t,
    )
    assert sol.success
    return sol.y.T


def test_driven_duffing_periodic_and_chaotic():
    # Ueda's oscillator (Ueda 1980, "Steady motions exhibited by Duffing's equation: a
    # picture book of regular and chaotic motions", in New Approaches to Nonlinear
    # Problems in Dynamics, SIAM, pp. 311-322): chaotic at k = 0.05, B = 7.5; with
    # k = 0.2, B = 0.5 a small period-1 orbit (the transient, exp(-k t / 2), is below
    # 1e-8 after 30 periods).
    quiet = np.array([ueda(0.2, 0.5, x0, 30, 20) for x0 in (0.5, 1.0, 1.5)])
    c = chaos.classify_signal(quiet, samples_per_period=SPP)
    assert c.verdict == "periodic" and c.period == 1
    assert c.recurrence < 1e-6 and c.spread < 1e-6
    np.testing.assert_allclose(c.scale, np.ptp(quiet, axis=(0, 1)))
    for offset in (1, 5):  # any phase of the section
        assert chaos.classify_signal(quiet, samples_per_period=SPP, offset=offset).periodic
    wild = np.array([ueda(0.05, 7.5, x0, 10, 20) for x0 in (0.5, 1.0, 1.5)])
    c = chaos.classify_signal(wild, samples_per_period=SPP)
    assert c.verdict == "chaotic" and (c.periods == 0).all()
    assert c.recurrence > 0.1 and c.spread > 0.05


def test_classify_signal_takes_the_section_and_the_range():
    # A subharmonic sampled 16 times per forcing period: period 2; a constant component
    # gets scale 1 (it coincides whatever the scale).
    t = np.arange(16 * 20) / 16
    x = np.stack([np.sin(np.pi * t), np.full_like(t, 3.0)], axis=-1)[None]
    c = chaos.classify_signal(x, samples_per_period=16, offset=3)
    assert c.period == 2 and list(c.scale) == pytest.approx([2.0, 1.0], rel=1e-3)
    assert chaos.classify_signal(np.sin(2 * np.pi * t)[None], samples_per_period=16).period == 1


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"points": np.zeros(20)}, r"shape \(replicates, cycles\).*got shape \(20,\)"),
        ({"points": np.zeros((1, 20, 1, 1))}, "got shape"),
        ({"points": [["a"] * 20]}, "points must be an array of real numbers"),
        (
            {"points": np.zeros((0, 20))},
            r"at least one replicate, cycle and component, got shape \(0, 20\)",
        ),
        ({"points": np.r_[np.zeros(19), np.nan][None]}, r"finite, got nan at \(0, 19\)$"),
        ({"points": np.zeros((2, 15))}, "at least 2 max_period = 16 cycles, got 15"),
        ({"scale": 0.0}, r"scale must be positive and finite, got \[0.0\]"),
        ({"scale": [1.0, 2.0]}, r"scale must be one number or 1 \(one per component\)"),
        ({"scale": "x"}, "scale must be a positive number or one per component"),
        ({"tol": 0.0}, "tol must be a positive finite number, got 0.0"),
        ({"tol": 1.0}, "tol must be below 1"),
        ({"max_period": 0}, "max_period must be at least 1, got 0"),
        ({"max_period": 2.0}, "max_period must be an integer, got 2.0"),
    ],
)
def test_classify_bad_input(kwargs, message):
    args = {"points": np.zeros((2, 20)), "scale": 1.0, **kwargs}
    with pytest.raises(ValueError, match=message):
        chaos.classify(**args)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"samples_per_period": 0}, "samples_per_period must be an integer ≥ 1, got 0"),
        ({"samples_per_period": 4.0}, "samples_per_period must be an integer"),
        ({"offset": 4}, "offset must be an integer from 0 to samples_per_period - 1 = 3"),
        ({"offset": -1}, "offset must be an integer"),
        ({"signal": np.zeros((2, 40))}, "at least 2 max_period = 16 cycles, got 10"),
    ],
)
def test_classify_signal_bad_input(kwargs, message):
    args = {"signal": np.zeros((2, 80)), "samples_per_period": 4, **kwargs}
    with pytest.raises(ValueError, match=message):
        chaos.classify_signal(**args)


def test_exported_from_the_package():
    import gearcore as gc

    assert gc.chaos is chaos and "chaos" in gc.__all__
