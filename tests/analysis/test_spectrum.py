"""gearcore.analysis.spectrum: amplitude scaling at and between bin centres, order spectra of a TSA,
Hilbert envelopes and envelope spectra."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearcore.analysis import spectrum as sp
from gearcore.analysis import tsa

FS = 1000.0
N = 1000  # 1 Hz bins
T = np.arange(N) / FS


@pytest.mark.parametrize("window", ["hann", "boxcar", "hamming", "blackman", "flattop"])
def test_a_bin_centred_sine_reads_its_amplitude(window):
    # The cosine-sum windows in DFT-even form have a DFT on bins 0, +-1, ... only, so a
    # bin-centred sine leaks nothing into its bin from the negative-frequency image:
    # exact to rounding.
    f, amp = sp.amplitude_spectrum(2.5 * np.cos(2 * np.pi * 123 * T + 0.7), FS, window)
    assert f[123] == 123.0 and f.size == N // 2 + 1
    assert amp[123] == pytest.approx(2.5, rel=1e-12)
    assert np.argmax(amp) == 123


def test_dc_nyquist_rms_and_zero_padding():
    x = 0.4 + 1.5 * np.cos(np.pi * np.arange(N)) + 2.0 * np.sin(2 * np.pi * 50 * T)
    f, amp = sp.amplitude_spectrum(x, FS, "boxcar")
    assert amp[0] == pytest.approx(0.4, rel=1e-12)  # the mean, not twice it
    assert amp[-1] == pytest.approx(1.5, rel=1e-12)  # Nyquist, not twice it
    assert amp[50] == pytest.approx(2.0, rel=1e-12)
    _, rms = sp.amplitude_spectrum(x, FS, "boxcar", scaling="rms")
    assert rms[50] == pytest.approx(2.0 / math.sqrt(2.0), rel=1e-12)
    assert rms[0] == pytest.approx(0.4, rel=1e-12) and rms[-1] == pytest.approx(1.5, rel=1e-12)
    # Zero-padded 4x: the bin at 50 Hz is still read right, with 0.25 Hz spacing.
    f4, amp4 = sp.amplitude_spectrum(x, FS, "hann", nfft=4 * N)
    assert f4[200] == 50.0 and amp4[200] == pytest.approx(2.0, rel=1e-12)


@pytest.mark.parametrize("offset", [0.1, 0.25, 0.5])
def test_off_centre_reading_is_the_hann_scalloping(offset):
    # Between bins the Hann reading falls to |W(d)| / W(0) = sinc(d) / (1 - d^2), 8/(3 pi)
    # = 0.8488 (1.42 dB) half-way; the finite-N and image corrections are O(1/N^2) ~ 1e-6
    # and ~|W(2 f0)| ~ 1e-7 here: tolerance 1e-5.
    f0 = 123.0 + offset
    _, amp = sp.amplitude_spectrum(np.cos(2 * np.pi * f0 * T + 0.3), FS)
    expected = np.sinc(offset) / (1 - offset**2)
    assert amp.max() == pytest.approx(expected, rel=1e-5)
    assert 8 / (3 * np.pi) * (1 - 1e-5) <= amp.max() <= 1.0


def test_batches_along_any_axis():
    x = np.stack([np.cos(2 * np.pi * 100 * T), 3 * np.cos(2 * np.pi * 200 * T)], axis=1)
    f, amp = sp.amplitude_spectrum(x, FS, axis=0)
    assert amp.shape == (N // 2 + 1, 2)
    assert amp[100, 0] == pytest.approx(1.0, rel=1e-12)
    assert amp[200, 1] == pytest.approx(3.0, rel=1e-12)
    _, amp_custom = sp.amplitude_spectrum(x[:, 0], FS, np.hanning(N + 1)[:-1])
    assert amp_custom[100] == pytest.approx(1.0, rel=1e-12)


def test_order_spectrum_of_a_tsa_peaks_at_the_mesh_order():
    z, fs, f_shaft = 23, 40960.0, 10.0
    t = np.arange(int(6.5 * fs / f_shaft)) / fs
    theta = 2 * np.pi * f_shaft * t
    x = (
        (1 + 0.2 * np.cos(theta)) * np.cos(z * theta)
        + 0.5 * np.cos(2 * z * theta)
        + 0.3 * np.sin(theta)
    )
    avg = tsa.synchronous_average(x, angle=theta)
    orders, amp = sp.order_spectrum(avg)
    assert orders.size == avg.samples_per_rev // 2 + 1
    np.testing.assert_array_equal(orders[:50], np.arange(50))
    assert np.argmax(amp) == z
    # A periodic revolution needs no window: amplitudes to rounding.
    np.testing.assert_allclose(
        amp[[1, z - 1, z, z + 1, 2 * z]], [0.3, 0.1, 1.0, 0.1, 0.5], rtol=1e-10
    )
    # Several revolutions of an angle-resampled signal: orders in steps of 1/6, still z.
    resampled = np.cos(z * 2 * np.pi * np.arange(6 * 512) / 512)
    orders6, amp6 = sp.order_spectrum(resampled, 512)
    assert orders6[1] == pytest.approx(1 / 6) and orders6[np.argmax(amp6)] == z
    assert amp6.max() == pytest.approx(1.0, rel=1e-12)


def test_envelope_of_an_amplitude_modulated_carrier():
    # A periodic record (carrier 200 Hz, modulation 7 Hz, whole periods): the FFT-based
    # Hilbert transform is exact, the envelope is 1 + m cos.
    m = 0.4
    x = (1 + m * np.cos(2 * np.pi * 7 * T)) * np.cos(2 * np.pi * 200 * T)
    np.testing.assert_allclose(
        sp.envelope(x, FS), 1 + m * np.cos(2 * np.pi * 7 * T), rtol=0, atol=1e-12
    )
    f, amp = sp.envelope_spectrum(x, FS)
    assert f[np.argmax(amp)] == 7.0 and amp[7] == pytest.approx(m, rel=1e-10)
    assert amp[0] < 1e-12  # the mean is removed


def test_band_pass_envelope_rejects_an_interferer():
    # A strong 30 Hz interferer outside the 150-250 Hz band. Butterworth of order 4 run
    # forward and back: gain at 193/207 Hz within 2e-5 of 1, at 30 Hz 3e-9. The filter's
    # start/end transients (the interferer's, up to ~1 in the envelope over the first
    # and last ~20 ms) are weighted down by the spectrum's Hann window (measured reading
    # 6e-6 off m): tolerance 1e-3; the envelope away from the ends within 1e-3 (3e-4).
    fs, n = 2000.0, 8000
    t = np.arange(n) / fs
    m = 0.4
    x = (1 + m * np.cos(2 * np.pi * 7 * t)) * np.cos(2 * np.pi * 200 * t) + 5.0 * np.cos(
        2 * np.pi * 30 * t
    )
    f, amp = sp.envelope_spectrum(x, fs, band=(150.0, 250.0))
    k = int(round(7 * n / fs))
    assert f[k] == 7.0 and amp[k] == pytest.approx(m, rel=1e-3)
    assert np.argmax(amp) == k
    _, unfiltered = sp.envelope_spectrum(x, fs)
    assert abs(unfiltered[k] - m) > 0.05  # without the band: wrong
    env = sp.envelope(x, fs, band=(150.0, 250.0))
    middle = slice(n // 4, 3 * n // 4)
    np.testing.assert_allclose(
        env[middle], 1 + m * np.cos(2 * np.pi * 7 * t[middle]), rtol=0, atol=1e-3
    )


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (
            lambda: sp.amplitude_spectrum(np.ones(8), 0.0),
            "fs must be a positive sample rate, got 0.0",
        ),
        (lambda: sp.amplitude_spectrum(np.ones(8), "1k"), "fs must be a positive sample rate"),
        (
            lambda: sp.amplitude_spectrum(np.ones(8), 1.0, "nosuch"),
            "window='nosuch' is not a window",
        ),
        (
            lambda: sp.amplitude_spectrum(np.ones(8), 1.0, np.ones(7)),
            "window must be a name or an array of length 8",
        ),
        (
            lambda: sp.amplitude_spectrum(np.ones(8), 1.0, nfft=4),
            "nfft must be an integer >= the signal length 8",
        ),
        (lambda: sp.amplitude_spectrum(np.ones(8), 1.0, scaling="psd"), "scaling must be one of"),
        (lambda: sp.amplitude_spectrum(np.ones(8), 1.0, axis=2), "axis=2 is out of range"),
        (lambda: sp.amplitude_spectrum(np.ones(1), 1.0), "x must have at least 2 samples"),
        (lambda: sp.amplitude_spectrum([1.0, np.nan], 1.0), "x must be finite"),
        (lambda: sp.order_spectrum(np.ones(8)), "samples_per_rev is required"),
        (lambda: sp.order_spectrum(np.ones(8), 1.5), "samples_per_rev must be an integer >= 2"),
        (
            lambda: sp.envelope(np.ones(64), 100.0, band=(10.0, 60.0)),
            "band must satisfy 0 < f_low < f_high < fs/2",
        ),
        (lambda: sp.envelope(np.ones(64), 100.0, band=(10.0,)), "band must be a pair"),
        (
            lambda: sp.envelope(np.ones(64), 100.0, band=(5.0, 20.0), order=0),
            "order must be a positive integer",
        ),
        (lambda: sp.envelope(np.ones(10), 100.0, band=(5.0, 20.0)), "x is too short"),
    ],
)
def test_bad_input_names_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_band_rms_picks_the_tones_in_the_band_exactly():
    """Tones on bin centres (1 s at 1 kHz: 1 Hz bins): the band's RMS is the RMS of the
    tones inside it, A/sqrt(2) each; the whole axis gives the signal's RMS (Parseval)."""
    from gearcore.analysis.spectrum import band_rms

    fs, n = 1000.0, 1000
    t = np.arange(n) / fs
    x = 3.0 * np.cos(2 * np.pi * 50 * t) + 2.0 * np.sin(2 * np.pi * 120 * t + 0.3) + 0.5
    assert band_rms(x, fs, (100.0, 200.0)) == pytest.approx(2.0 / np.sqrt(2), rel=1e-12)
    assert band_rms(x, fs, (40.0, 130.0)) == pytest.approx(np.sqrt(4.5 + 2.0), rel=1e-12)
    assert band_rms(x, fs, (0.0, fs / 2)) == pytest.approx(np.sqrt(np.mean(x**2)), rel=1e-12)
    assert band_rms(x, fs, (200.0, 400.0)) == pytest.approx(0.0, abs=1e-12)
    # Nyquist bin of an even length: its own mirror, weight 1.
    alt = np.cos(np.pi * np.arange(n))
    assert band_rms(alt, fs, (499.0, 500.0)) == pytest.approx(1.0, rel=1e-12)
    two = band_rms(np.vstack([x, 2 * x]), fs, (100.0, 200.0))
    np.testing.assert_allclose(two, [np.sqrt(2.0), 2 * np.sqrt(2.0)], rtol=1e-12)


@pytest.mark.parametrize(
    "band, match", [((300.0, 600.0), "fs/2"), ((200.0, 100.0), "f_lo < f_hi"), (3.0, "pair")]
)
def test_band_rms_refuses_a_band_outside_the_axis(band, match):
    from gearcore.analysis.spectrum import band_rms

    with pytest.raises(ValueError, match=match):
        band_rms(np.ones(100), 1000.0, band)
