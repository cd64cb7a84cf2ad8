"""gearcore.analysis.tsa: the time-synchronous average (constant and varying speed, angle and tacho
input, noise reduction) and the regular / residual / difference signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore as gc
from gearcore.analysis import signal as gs
from gearcore.analysis import tsa

Z = 23  # teeth of the gear on the synchronized shaft
FS = 40960.0  # Hz
F_SHAFT = 10.0  # Hz: exactly 4096 samples per revolution
N_REV = 4096


def gear(theta: np.ndarray, fault: float = 0.0) -> np.ndarray:
    """A z-tooth gear as a function of shaft angle: two mesh harmonics amplitude-modulated
    at the shaft order, shaft orders 1 and 2, and a local bump of the mesh amplitude over
    about one tooth at 1 rad (a tooth fault of size ``fault``)."""
    mesh = np.cos(Z * theta) + 0.5 * np.cos(2 * Z * theta + 0.3)
    x = (1.0 + 0.05 * np.cos(theta)) * mesh + 0.4 * np.sin(theta) + 0.2 * np.sin(2 * theta + 1.0)
    d = np.angle(np.exp(1j * (theta - 1.0)))  # angle from the fault, -pi..pi
    return x + fault * np.exp(-0.5 * (d / 0.05) ** 2) * np.cos(Z * theta)


def ramp(duration: float, f0: float, f1: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample times and the exact shaft angle of a linear speed ramp f0 -> f1 Hz."""
    t = np.arange(int(round(duration * FS))) / FS
    beta = (f1 - f0) / duration
    return t, 2 * np.pi * (f0 * t + 0.5 * beta * t * t)


# -- the average ------------------------------------------------------------------------


def test_constant_speed_average_is_the_synchronous_waveform():
    t = np.arange(int(5.5 * FS)) / FS
    theta = 2 * np.pi * F_SHAFT * t
    avg = tsa.synchronous_average(gear(theta, 1.0), angle=theta, fs=FS)
    assert avg.revolutions == 54  # 5.5 s at 10 Hz: 54 whole revolutions
    assert avg.samples_per_rev == N_REV  # 4096 intervals per rev: not doubled
    assert avg.start_angle == 0.0
    assert avg.shaft_frequency == pytest.approx(F_SHAFT, rel=1e-12)
    np.testing.assert_allclose(avg.angle, 2 * np.pi * np.arange(N_REV) / N_REV, rtol=0, atol=1e-15)
    # The grid falls on the samples: the spline returns them, to rounding.
    np.testing.assert_allclose(avg.signal, gear(avg.angle, 1.0), rtol=0, atol=1e-12)
    assert np.asarray(avg) is avg.signal
    assert "revolutions=54" in repr(avg)


def test_average_starts_at_a_whole_turn_of_the_absolute_angle():
    # A simulated shaft starts at an arbitrary angle; the average is aligned to angle 0.
    t = np.arange(int(3.3 * FS)) / FS
    theta = 2 * np.pi * F_SHAFT * t + 7.0
    avg = tsa.synchronous_average(gear(theta), angle=theta, samples_per_rev=1000)
    assert avg.start_angle == pytest.approx(4 * np.pi)
    assert math.isnan(avg.shaft_frequency)  # no times given
    # Off-grid samples: the cubic spline's error for these waveforms (>= 89 samples per
    # period of the highest order 46) is ~ (2 pi / 89)^4 / 384 ~ 6e-8 of the amplitude.
    np.testing.assert_allclose(avg.signal, gear(avg.angle), rtol=0, atol=1e-6)


def test_varying_speed_gives_the_constant_speed_average():
    # A speed ramp 8 -> 16 Hz with the angle known exactly (as Solution.position gives it),
    # against the constant-speed average of the same angle-domain waveform. At 16 Hz one
    # revolution has 2560 samples (h = 2.5e-3 rad); the cubic spline's error bound
    # (5/384) h^4 |x''''| with |x''''| ~ 0.5 * 46^4 (the second mesh harmonic) is 1e-6,
    # 5e-7 of the peak (measured: 3e-8). Linear interpolation's h^2/8 |x''| is ~1e-3.
    t_ramp, theta_ramp = ramp(4.0, 8.0, 16.0)
    x = gear(theta_ramp, 1.0)
    varying = tsa.synchronous_average(x, angle=theta_ramp, t=t_ramp, samples_per_rev=N_REV)
    t = np.arange(int(4.0 * FS)) / FS
    theta = 2 * np.pi * F_SHAFT * t
    steady = tsa.synchronous_average(gear(theta, 1.0), angle=theta, samples_per_rev=N_REV)
    # 8 * 4 + 0.5 * 2 * 16 = 48 revolutions, the last one a sample short of whole.
    assert varying.revolutions == 47
    t_end = (-8.0 + math.sqrt(64.0 + 2 * 2.0 * 47)) / 2.0
    assert varying.shaft_frequency == pytest.approx(47 / t_end, rel=1e-9)
    peak = gs.peak(steady.signal)
    assert np.max(np.abs(varying.signal - steady.signal)) < 1e-6 * peak
    linear = tsa.synchronous_average(x, angle=theta_ramp, samples_per_rev=N_REV, method="linear")
    assert 1e-4 * peak < np.max(np.abs(linear.signal - steady.signal)) < 2e-3 * peak


def test_tacho_pulse_times_give_the_angle_average():
    # Exact pulse times of the ramp: a not-a-knot cubic through them reproduces the
    # quadratic angle, so the average equals the one from the angle to ~1e-9 (rounding
    # of the spline solve, amplified by the slope of x).
    t, theta = ramp(3.0, 10.0, 14.0)
    x = gear(theta, 0.5)
    beta = 4.0 / 3.0
    k = np.arange(0, 37)
    pulses = (-10.0 + np.sqrt(100.0 + 2 * beta * k)) / beta
    from_tacho = tsa.synchronous_average(x, fs=FS, tacho=pulses, samples_per_rev=2048)
    from_angle = tsa.synchronous_average(x, angle=theta, samples_per_rev=2048)
    # 36 revolutions in 3 s, the last pulse (t = 3 s) just after the last sample.
    assert from_tacho.revolutions == from_angle.revolutions == 35
    np.testing.assert_allclose(from_tacho.signal, from_angle.signal, rtol=0, atol=1e-8)
    assert from_tacho.shaft_frequency == pytest.approx(35 / pulses[35], rel=1e-9)


def test_tacho_pulse_train_with_several_pulses_per_rev():
    # An analog keyphasor sin(4 theta): four rising mid-level crossings per revolution, at
    # theta = 0 mod pi/2. Linear interpolation of a crossing of a sine sampled ~800 times
    # per period is exact to O(h^3) ~ 1e-8 rad. The shaft starts at 0.3 rad: the tacho's
    # angle 0 is its first pulse (pi/2), the angle's is 2 pi, a quarter turn apart.
    t, theta = ramp(2.0, 10.0, 12.0)
    theta = theta + 0.3
    x = gear(theta, 0.5)
    train = tsa.synchronous_average(
        x, t=t, tacho=np.sin(4 * theta), pulses_per_rev=4, samples_per_rev=2048
    )
    direct = tsa.synchronous_average(x, angle=theta, samples_per_rev=2048)
    assert train.revolutions == direct.revolutions == 21
    np.testing.assert_allclose(train.signal, np.roll(direct.signal, -512), rtol=0, atol=1e-6)


def test_noisy_pulse_train_triggers_once_per_pulse():
    # A keyphasor with slow edges (tanh of sin(theta) / 0.05: ~0.017 a sample across the
    # mid level) and noise 0.02: samples on an edge dither around the mid level and
    # would trigger ~30 times instead of 22 without the hysteresis. The first crossing
    # after the low level is off by up to ~noise / slope = 0.02 / 10 = 2e-3 rad; with
    # |x'| <= ~50 that is ~0.1 per revolution, ~0.02 averaged over 21 (measured over 5
    # seeds: max 0.02-0.04): allow 0.1.
    t, theta = ramp(2.0, 10.0, 12.0)
    theta = theta + 0.3
    x = gear(theta, 0.5)
    rng = np.random.default_rng(7)
    train = 0.5 + 0.5 * np.tanh(np.sin(theta) / 0.05) + rng.normal(0.0, 0.02, t.size)
    assert np.sum(np.diff((train > 0.5).astype(int)) == 1) >= 28  # not 22: the noise
    from_train = tsa.synchronous_average(x, fs=FS, tacho=train, samples_per_rev=2048)
    direct = tsa.synchronous_average(x, angle=theta, samples_per_rev=2048)
    assert from_train.revolutions == direct.revolutions == 21
    assert np.max(np.abs(from_train.signal - direct.signal)) < 0.1


def test_a_record_starting_on_a_rising_edge_keeps_its_first_pulse():
    # A 0/1 pulse train whose record starts at 0.4 (between the quarter and the mid
    # level, rising): its first mid-level crossing is a real pulse (sample 2 -> 3), the
    # later ones follow lows as usual. Crossings interpolated linearly between samples.
    t = np.arange(12) * 1e-3
    train = np.array([0.4, 0.45, 0.48, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0])
    pulses = tsa._pulse_times(train, t)
    expected = [2e-3 + (0.5 - 0.48) / (1.0 - 0.48) * 1e-3, 6.5e-3, 10.5e-3]
    np.testing.assert_allclose(pulses, expected, rtol=0, atol=1e-15)


def test_long_records_are_resampled_in_blocks(monkeypatch):
    # One revolution per block must give what one global spline gives.
    t, theta = ramp(2.0, 10.0, 12.0)
    x = gear(theta, 1.0)
    whole = tsa.synchronous_average(x, angle=theta)
    monkeypatch.setattr(tsa, "_BLOCK_POINTS", 1)
    blocks = tsa.synchronous_average(x, angle=theta)
    np.testing.assert_allclose(blocks.signal, whole.signal, rtol=0, atol=1e-13)


def test_noise_falls_as_one_over_sqrt_m():
    # The average is linear in x, so the average of (gear + noise) minus the average of
    # the gear is the average of the noise. On this grid (4096 samples/rev, grid on the
    # samples) it is the mean of M independent N(0, s^2) samples: variance s^2 / M. Its
    # rms over N = 4096 samples has relative standard deviation 1/sqrt(2N) = 1.1 %; the
    # ratio of two independent ones sqrt(2) * 1.1 % = 1.6 %. Tolerances: 4 sigma.
    sigma = 0.5
    rms = {}
    for m, seed in ((8, 11), (32, 12)):
        t = np.arange(int((m + 0.5) * FS / F_SHAFT)) / FS
        theta = 2 * np.pi * F_SHAFT * t
        clean = gear(theta, 1.0)
        noise = np.random.default_rng(seed).normal(0.0, sigma, t.size)
        noisy = tsa.synchronous_average(clean + noise, angle=theta, revolutions=m)
        exact = tsa.synchronous_average(clean, angle=theta, revolutions=m)
        assert noisy.revolutions == m
        rms[m] = gs.rms(noisy.signal - exact.signal)
        assert rms[m] * math.sqrt(m) / sigma == pytest.approx(1.0, abs=4 * 0.011)
    assert rms[8] / rms[32] == pytest.approx(2.0, rel=4 * 0.0156)


def test_channels_share_the_timing():
    t = np.arange(int(2.2 * FS)) / FS
    theta = 2 * np.pi * F_SHAFT * t
    both = np.stack([gear(theta), gear(theta, 2.0)])
    avg = tsa.synchronous_average(both, angle=theta)
    assert avg.signal.shape == (2, N_REV)
    one = tsa.synchronous_average(both[1], angle=theta)
    np.testing.assert_allclose(avg.signal[1], one.signal, rtol=0, atol=1e-13)


# -- regular / residual / difference ------------------------------------------------------


def test_decomposition_keeps_exactly_the_defined_orders():
    n = 1024
    theta = 2 * np.pi * np.arange(n) / n
    parts = {  # order -> amplitude
        0: 0.7,
        1: 0.4,
        2: 0.3,
        3: 0.25,
        5: 0.2,  # mean, shaft orders, other
        Z - 1: 0.11,
        Z: 1.0,
        Z + 1: 0.12,
        Z + 2: 0.05,  # mesh, its sidebands
        2 * Z - 1: 0.06,
        2 * Z: 0.5,
        2 * Z + 1: 0.07,
        10 * Z: 0.1,
        10 * Z + 1: 0.03,  # a high mesh harmonic
    }
    comp = {o: a * np.cos(o * theta + 0.1 * o) for o, a in parts.items()}
    x = sum(comp.values())
    d = tsa.decompose(x, Z)
    regular = sum(comp[o] for o in (0, 1, 2, Z, 2 * Z, 10 * Z))
    sidebands = sum(comp[o] for o in (Z - 1, Z + 1, 2 * Z - 1, 2 * Z + 1, 10 * Z + 1))
    other = comp[3] + comp[5] + comp[Z + 2]
    atol = 1e-13
    np.testing.assert_allclose(d.regular, regular, rtol=0, atol=atol)
    np.testing.assert_allclose(d.residual, x - regular, rtol=0, atol=atol)
    np.testing.assert_allclose(d.difference, other, rtol=0, atol=atol)
    np.testing.assert_allclose(d.residual - d.difference, sidebands, rtol=0, atol=atol)
    np.testing.assert_allclose(tsa.regular(x, Z), d.regular, rtol=0, atol=atol)
    np.testing.assert_allclose(tsa.residual(x, Z), d.residual, rtol=0, atol=atol)
    np.testing.assert_allclose(tsa.difference(x, Z), d.difference, rtol=0, atol=atol)
    assert abs(gs.mean(d.residual)) < 1e-15 and abs(gs.mean(d.difference)) < 1e-15

    # Options: fewer harmonics, more shaft orders, second-order sidebands.
    d2 = tsa.decompose(x, Z, shaft_harmonics=3, mesh_harmonics=1, sidebands=2)
    np.testing.assert_allclose(
        d2.regular, comp[0] + comp[1] + comp[2] + comp[3] + comp[Z], rtol=0, atol=atol
    )
    kept = [o for o in parts if o not in (0, 1, 2, 3, Z, Z - 1, Z + 1, Z + 2)]
    np.testing.assert_allclose(d2.difference, sum(comp[o] for o in kept), rtol=0, atol=atol)


def test_decomposition_of_a_batch_and_of_an_average():
    t = np.arange(int(2.2 * FS)) / FS
    theta = 2 * np.pi * F_SHAFT * t
    avg = tsa.synchronous_average(gear(theta, 1.0), angle=theta)
    batch = np.stack([avg.signal, 2 * avg.signal])
    d = tsa.decompose(batch, Z)
    np.testing.assert_allclose(d.difference[0], tsa.difference(avg, Z), rtol=0, atol=1e-14)
    np.testing.assert_allclose(d.difference[1], 2 * d.difference[0], rtol=0, atol=1e-14)
    # The healthy part of this gear is all regular or first-order sideband: what the
    # difference signal holds is the fault (to the spline's ~1e-12 here).
    healthy = tsa.synchronous_average(gear(theta), angle=theta)
    assert gs.rms(tsa.difference(healthy, Z)) < 1e-10
    assert gs.rms(tsa.difference(avg, Z)) > 0.01


# -- bad input ------------------------------------------------------------------------------

_T = np.arange(int(1.5 * FS)) / FS
_THETA = 2 * np.pi * F_SHAFT * _T
_X = np.sin(_THETA)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(), "exactly one of angle"),
        (dict(angle=_THETA, tacho=[0.0, 0.1]), "exactly one of angle"),
        (dict(angle=_THETA[:-1]), "angle must have one value per sample of x"),
        (dict(angle=_THETA[::-1]), r"angle must be strictly increasing, got angle\[0\]"),
        (dict(angle=np.where(_T > 0.5, 0.0, _THETA)), "angle must be strictly increasing"),
        (dict(angle=_THETA * 0.05), "at least one whole revolution"),
        (dict(angle=_THETA, revolutions=50), "revolutions=50 but only 14 whole revolution"),
        (dict(angle=_THETA, revolutions=0), "revolutions must be an integer >= 1, got 0"),
        (dict(angle=_THETA, samples_per_rev=2), "samples_per_rev must be an integer >= 4"),
        (dict(angle=_THETA, samples_per_rev=100.5), "samples_per_rev must be an integer"),
        (dict(angle=_THETA, method="spline"), "method must be one of"),
        (dict(angle=_THETA, fs=FS, t=_T), "fs or the sample times t, not both"),
        (dict(angle=_THETA, fs=-1.0), "fs must be a positive sample rate in Hz, got -1.0"),
        (dict(angle=_THETA, t=_T[::-1]), "t must be strictly increasing"),
        (dict(tacho=[0.0, 0.1, 0.2]), "tacho needs the sample rate fs or the sample times t"),
        (dict(fs=FS, tacho=[0.0, 0.2, 0.1]), "tacho must be strictly increasing"),
        (
            dict(fs=FS, tacho=[0.0, 0.1], pulses_per_rev=2),
            "at least one whole revolution, "
            r"got none \(tacho has 2 pulse",
        ),
        (dict(fs=FS, tacho=[0.0, 5.0]), "tacho has 1 pulse"),  # 5 s: after the record
        (dict(fs=FS, tacho=[0.0, 0.1], pulses_per_rev=0), "pulses_per_rev must be an integer"),
        (dict(fs=FS, tacho=np.ones_like(_T)), "tacho is a constant pulse train"),
        (dict(fs=FS, tacho=[0.0, np.nan, 0.2]), "tacho must be finite, got nan at flat index 1"),
    ],
)
def test_synchronous_average_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        tsa.synchronous_average(_X, **kwargs)


def test_synchronous_average_rejects_bad_signal():
    with pytest.raises(ValueError, match="x must be finite, got nan"):
        tsa.synchronous_average(np.where(_T > 0.3, np.nan, _X), angle=_THETA)
    with pytest.raises(ValueError, match="x must have at least one dimension"):
        tsa.synchronous_average(1.0, angle=[0.0])
    with pytest.raises(ValueError, match="x must be an array of real numbers"):
        tsa.synchronous_average(["a", "b"], angle=[0.0, 1.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(teeth=0), "teeth must be an integer >= 1, got 0"),
        (dict(teeth=2.5), "teeth must be an integer >= 1, got 2.5"),
        (dict(teeth=True), "teeth must be an integer >= 1, got True"),
        (dict(teeth=513), "teeth=513: the mesh order is above the Nyquist order 512"),
        (dict(teeth=Z, mesh_harmonics=30), "mesh_harmonics=30: harmonic 30 of the mesh"),
        (dict(teeth=Z, shaft_harmonics=-1), "shaft_harmonics must be an integer >= 0"),
        (dict(teeth=Z, sidebands=Z), "sidebands=23 must be below teeth=23"),
    ],
)
def test_decompose_rejects_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        tsa.decompose(np.zeros(1024), **kwargs)


def test_decompose_rejects_a_short_or_odd_tsa():
    with pytest.raises(ValueError, match="at least 4 samples"):
        tsa.regular(np.zeros(3), 1)
    with pytest.raises(ValueError, match="x must be finite"):
        tsa.residual(np.full(64, np.inf), 3)


def test_exported_from_the_package():
    assert gc.tsa is tsa and "tsa" in gc.__all__
    assert {"indicators", "spectrum"} <= set(gc.__all__)


def test_tsa_of_a_simulation_with_its_exact_shaft_angle():
    """The simulated flywheel angle drives the TSA of the flywheel acceleration; the
    average keeps the engine orders (1 dominant, 2 at 0.3 of its torque) that excite it."""
    import gearcore as gc

    model = gc.presets.neutral_rattle(clutch_stiffness=15.44, dominant_order=1, acceleration=150)
    sol = gc.simulate(model, t_end=1.2, dt=1e-4)
    late = sol.t >= 0.2
    avg = gc.tsa.synchronous_average(
        sol.acceleration("flywheel")[late], t=sol.t[late], angle=sol.position("flywheel")[late]
    )
    assert avg.revolutions >= 12
    assert avg.shaft_frequency == pytest.approx(800 / 60, rel=0.02)
    orders, amp = gc.spectrum.order_spectrum(avg)
    top = np.argsort(amp[1:])[::-1][:2] + 1  # the two strongest orders, DC excluded
    assert set(np.round(orders[top]).astype(int)) == {1, 2}
    assert amp[1] > amp[2]
