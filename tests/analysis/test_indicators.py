"""gearcore.analysis.indicators: closed forms, the definitions' normalizations, and a synthetic gear
whose tooth fault grows over a run."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest

from gearcore.analysis import indicators as ind
from gearcore.analysis import signal as gs
from gearcore.analysis import tsa

Z = 23
N = 1024
THETA = 2 * np.pi * np.arange(N) / N  # one revolution, as a TSA grid
FS = 40960.0
F_SHAFT = 10.0  # 4096 samples per revolution


def gear(theta: np.ndarray, fault: float = 0.0) -> np.ndarray:
    """The synthetic gear of tests/analysis/test_tsa.py: mesh harmonics 1 and 2 of a 23-tooth gear,
    5 % amplitude modulation at the shaft order, shaft orders 1 and 2, and a local rise of
    the mesh amplitude over about one tooth at 1 rad (Gaussian, sigma 0.05 rad, height
    ``fault``: a pitted or cracked tooth changes the mesh stiffness while in contact)."""
    mesh = np.cos(Z * theta) + 0.5 * np.cos(2 * Z * theta + 0.3)
    x = (1.0 + 0.05 * np.cos(theta)) * mesh + 0.4 * np.sin(theta) + 0.2 * np.sin(2 * theta + 1.0)
    d = np.angle(np.exp(1j * (theta - 1.0)))
    return x + fault * np.exp(-0.5 * (d / 0.05) ** 2) * np.cos(Z * theta)


# -- closed forms -------------------------------------------------------------------------
# Every TSA grid below holds whole periods of its tones, so sums over the grid are exact
# and the closed forms hold to rounding (1e-12). The grid of 1024 points visits every
# phase 2 pi k / 1024 of a tone of odd order, so its extremes are sampled exactly too.


def test_fm0_of_mesh_tones():
    # A pure mesh tone: peak-to-peak 2A over amplitude A.
    assert ind.fm0(3.0 * np.sin(Z * THETA), Z) == pytest.approx(2.0, rel=1e-12)
    # cos u + cos(2u)/4 has its maximum 1.25 at u = 0 and its minimum -0.75 at u = pi:
    # FM0 = 2 / (1 + 1/4).
    x = np.cos(Z * THETA) + 0.25 * np.cos(2 * Z * THETA)
    assert ind.fm0(x, Z) == pytest.approx(1.6, rel=1e-12)
    # Only the first harmonic counted: 2 / 1.
    assert ind.fm0(x, Z, mesh_harmonics=1) == pytest.approx(2.0, rel=1e-12)
    # Batches along the last axis.
    np.testing.assert_allclose(ind.fm0(np.stack([x, 2 * x]), Z), [1.6, 1.6], rtol=1e-12)


def test_moments_of_a_sine_difference_signal():
    # A sine's standardized moments: 3/2, 5/2 and 35/8 (E sin^2k = C(2k,k) / 4^k).
    d = 0.3 * np.sin(5 * THETA + 0.2)
    assert ind.fm4(d) == pytest.approx(1.5, rel=1e-12)
    assert ind.m6a(d) == pytest.approx(2.5, rel=1e-12)
    assert ind.m8a(d) == pytest.approx(35 / 8, rel=1e-12)
    np.testing.assert_allclose(ind.fm4(np.stack([d, d + 1.0])), [1.5, 1.5], rtol=1e-12)


def test_energy_ratio_sideband_level_factor_and_index():
    a, b, m = 2.0, 0.3, 0.4
    x = a * np.cos(Z * THETA) * (1.0 + m * np.cos(THETA)) + b * np.cos(5 * THETA) + 0.7
    parts = tsa.decompose(x, Z)
    # regular = the mesh tone + mean, difference = the order-5 tone: ER = (b/sqrt2)/(a/sqrt2).
    assert ind.energy_ratio(parts.difference, parts.regular) == pytest.approx(b / a, rel=1e-12)
    # First-order sidebands a m / 2 each (Lebold et al. 2000).
    assert ind.sideband_index(x, Z) == pytest.approx(a * m / 2, rel=1e-12)
    std = math.sqrt(a * a / 2 + 2 * (a * m / 2) ** 2 / 2 + b * b / 2)
    assert ind.sideband_level_factor(x, Z) == pytest.approx(a * m / std, rel=1e-12)
    y = a * np.cos(Z * THETA) * (1.0 + m * np.cos(THETA))
    assert ind.sideband_level_factor(y, Z) == pytest.approx(
        m / math.sqrt(0.5 + m * m / 4), rel=1e-12
    )


def test_na4_is_the_fourth_moment_over_the_run_mean_variance():
    rng = np.random.default_rng(3)
    r = rng.normal(0.0, 2.0, N)
    m4 = np.mean((r - r.mean()) ** 4)
    # A single record: the kurtosis.
    assert ind.na4(r) == pytest.approx(gs.kurtosis(r), rel=1e-12)
    # Zakrajsek (1993): the mean over records 1..M of the variances, the current included.
    earlier = [rng.normal(0.0, s, N) for s in (1.0, 1.5)]
    mean_var = (np.var(earlier[0]) + np.var(earlier[1]) + np.var(r)) / 3
    expected = m4 / mean_var**2
    assert ind.na4(r, [np.var(e) for e in earlier]) == pytest.approx(expected, rel=1e-12)
    assert ind.na4(r, np.stack(earlier)) == pytest.approx(expected, rel=1e-12)
    assert ind.na4(r, earlier) == pytest.approx(expected, rel=1e-12)
    assert ind.na4(r, []) == pytest.approx(gs.kurtosis(r), rel=1e-12)
    # NA4*: over a healthy baseline's mean variance only (Decker et al. 1994).
    assert ind.na4_star(r, [1.0, 3.0]) == pytest.approx(m4 / 4.0, rel=1e-12)
    assert ind.na4_star(r, earlier) == pytest.approx(
        m4 / ((np.var(earlier[0]) + np.var(earlier[1])) / 2) ** 2, rel=1e-12
    )


def test_nb4_of_an_amplitude_modulated_mesh_tone():
    # In-band modulation at order 4: the envelope is a (1 + m cos 4 theta) exactly (the
    # TSA is periodic, so the FFT band-pass and the Hilbert transform are exact), and
    # its kurtosis is a cosine's, 1.5.
    a, m = 1.5, 0.3
    x = a * (1.0 + m * np.cos(4 * THETA)) * np.cos(Z * THETA) + 0.5 * np.cos(2 * Z * THETA)
    env = ind.mesh_envelope(x, Z)
    np.testing.assert_allclose(env, a * (1.0 + m * np.cos(4 * THETA)), rtol=0, atol=1e-12)
    assert ind.nb4(x, Z) == pytest.approx(1.5, rel=1e-10)
    # With earlier records (envelope variances), NA4's normalization.
    m4 = np.mean((env - env.mean()) ** 4)
    assert ind.nb4(x, Z, history=[0.01, 0.03]) == pytest.approx(
        m4 / ((0.04 + np.var(env)) / 3) ** 2, rel=1e-10
    )
    # A band narrower than the modulation order leaves a constant envelope: the kurtosis
    # is undefined and gearcore.analysis.signal says so.
    np.testing.assert_allclose(ind.mesh_envelope(x, Z, half_width=3), a, rtol=0, atol=1e-12)
    with pytest.warns(gs.DegenerateSignalWarning):
        assert math.isnan(ind.nb4(x, Z, half_width=3))


# -- a fault that grows over a run ---------------------------------------------------------


def _run(sizes, seed0):
    """Each record: 20 revolutions of the gear with its own Gaussian noise (sigma 0.5,
    0 dB against the mesh tone), averaged; indicators with the run's history so far and
    the first three (healthy) records as the NA4* baseline."""
    t = np.arange(int(20.5 * FS / F_SHAFT)) / FS
    theta = 2 * np.pi * F_SHAFT * t
    rows, history, envelopes = [], [], []
    for j, size in enumerate(sizes):
        x = gear(theta, size) + np.random.default_rng(seed0 + j).normal(0.0, 0.5, t.size)
        avg = tsa.synchronous_average(x, angle=theta)
        row = ind.condition_indicators(
            avg,
            Z,
            raw=x,
            history=history,
            envelope_history=envelopes,
            baseline=history[:3] if j >= 3 else None,
        )
        history.append(row["residual_variance"])
        envelopes.append(row["envelope_variance"])
        rows.append(row)
    return pd.DataFrame(rows)


def test_indicators_rise_with_the_fault_and_read_gaussian_when_healthy():
    sizes = [0.0, 0.0, 0.0, 0.6, 1.0, 1.5, 2.5]
    run = _run(sizes, seed0=1000)
    assert (run["revolutions"] == 20).all()
    healthy, faulty = run.iloc[:3], run.iloc[2:]
    # Healthy: the difference signal is the averaged noise alone and the residual nearly
    # so (the 5 % modulation's sidebands hold ~1/8 of its variance, which lowers the
    # kurtosis by ~0.01): both ~3. Sampling spread of a Gaussian kurtosis over N = 4096
    # samples: sqrt(24 / N) = 0.077 (measured over 25 seeds: FM4 0.079, NA4 0.11, the
    # latter with the run's variance fluctuating in the denominator). Tolerance 4 sigma.
    np.testing.assert_allclose(healthy["fm4"], 3.0, atol=4 * 0.079)
    np.testing.assert_allclose(healthy["na4"], 3.0, atol=4 * 0.11)
    # Faulty: strictly increasing, every step above 4 sigma of the healthy spread (the
    # smallest step over 25 seeds: FM4 0.49, NA4 1.6).
    assert np.all(np.diff(faulty["fm4"]) > 4 * 0.079)
    assert np.all(np.diff(faulty["na4"]) > 4 * 0.11)
    for key in ("m6a", "m8a", "nb4", "energy_ratio"):
        assert np.all(np.diff(faulty[key]) > 0), key
    assert faulty["fm4"].iloc[-1] > 20 and faulty["na4"].iloc[-1] > 100
    # NA4* divides by the healthy variance, NA4 by the run's, which the fault inflates.
    assert np.all(run["na4_star"].iloc[3:] > run["na4"].iloc[3:])
    assert run["na4_star"].iloc[:3].isna().all()
    # The raw signal's kurtosis hardly sees this fault at 0 dB noise (2.58 -> 2.70 here),
    # while FM4 grows tenfold: what the TSA is for.
    assert run["kurtosis"].iloc[-1] < 1.1 * run["kurtosis"].iloc[0]


def test_condition_indicators_match_the_functions():
    t = np.arange(int(8.5 * FS / F_SHAFT)) / FS
    theta = 2 * np.pi * F_SHAFT * t
    x = gear(theta, 1.0) + np.random.default_rng(5).normal(0.0, 0.3, t.size)
    avg = tsa.synchronous_average(x, angle=theta)
    parts = tsa.decompose(avg, Z)
    got = ind.condition_indicators(
        avg, Z, raw=x, history=[0.01], baseline=[0.02], envelope_history=[0.001]
    )
    moments = gs.moments(x)
    expected = {
        "rms": moments.rms,
        "crest_factor": moments.crest_factor,
        "kurtosis": moments.kurtosis,
        "fm0": ind.fm0(avg, Z),
        "fm4": ind.fm4(parts.difference),
        "m6a": ind.m6a(parts.difference),
        "m8a": ind.m8a(parts.difference),
        "na4": ind.na4(parts.residual, [0.01]),
        "na4_star": ind.na4_star(parts.residual, [0.02]),
        "nb4": ind.nb4(avg, Z, history=[0.001]),
        "energy_ratio": ind.energy_ratio(parts.difference, parts.regular),
        "sideband_level_factor": ind.sideband_level_factor(avg, Z),
        "sideband_index": ind.sideband_index(avg, Z),
        "residual_variance": gs.var(parts.residual),
        "envelope_variance": gs.var(ind.mesh_envelope(avg, Z)),
        "revolutions": 8,
    }
    assert list(got) == list(expected)
    for key, value in expected.items():
        assert got[key] == pytest.approx(value, rel=1e-12), key
    frame = ind.condition_indicators(avg.signal, Z, as_frame=True)
    assert isinstance(frame, pd.DataFrame) and frame.shape == (1, len(expected))
    assert frame[["rms", "crest_factor", "kurtosis", "na4_star"]].isna().all(axis=None)
    assert frame["revolutions"].iloc[0] == 0
    assert frame["fm4"].iloc[0] == pytest.approx(expected["fm4"], rel=1e-12)


# -- bad input ------------------------------------------------------------------------------


def test_bad_input_names_the_argument():
    x = np.cos(Z * THETA)
    with pytest.raises(ValueError, match="teeth must be an integer >= 1, got 0"):
        ind.fm0(x, 0)
    with pytest.raises(ValueError, match="teeth=512: the mesh order and its upper sideband"):
        ind.sideband_index(x, 512)
    with pytest.raises(ValueError, match="residual must be one signal"):
        ind.na4(np.stack([x, x]))
    with pytest.raises(ValueError, match="history as variances must be non-negative"):
        ind.na4(x, [-1.0])
    with pytest.raises(ValueError, match=r"history\[1\] must be a one-dimensional signal"):
        ind.na4(x, [x, np.stack([x, x])])
    with pytest.raises(ValueError, match="history must be variances"):
        ind.na4(x, np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="baseline must hold at least one healthy record"):
        ind.na4_star(x, [])
    with pytest.raises(ValueError, match="half_width=23 must be below teeth=23"):
        ind.mesh_envelope(x, Z, half_width=23)
    with pytest.raises(ValueError, match="difference and regular must have the same shape"):
        ind.energy_ratio(x, x[:512])
    with pytest.raises(ValueError, match="difference must be finite"):
        ind.fm4(np.full(8, np.nan))
    with pytest.raises(ValueError, match="average must be one signal"):
        ind.condition_indicators(np.stack([x, x]), Z)
    with pytest.raises(ValueError, match="raw must be finite"):
        ind.condition_indicators(x, Z, raw=[1.0, np.inf])
    noisy = x + np.random.default_rng(1).normal(0.0, 0.1, N)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ind.condition_indicators(noisy, Z)  # no stray warnings
    # A pure mesh tone (a noise-free healthy gear): the difference and residual signals
    # are FFT rounding and the mesh envelope is constant; those indicators are NaN, each
    # with a warning, instead of moments of rounding noise.
    with pytest.warns(gs.DegenerateSignalWarning) as record:
        got = ind.condition_indicators(x, Z)
    assert all(math.isnan(got[k]) for k in ("fm4", "m6a", "m8a", "na4", "nb4"))
    assert got["fm0"] == pytest.approx(2.0, rel=1e-12)
    messages = " ".join(str(w.message) for w in record)
    assert "difference signal is at rounding level" in messages
    assert "residual signal is at rounding level" in messages
