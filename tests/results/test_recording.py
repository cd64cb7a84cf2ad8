"""gearcore.Recording: readers (CSV, WAV, NPZ) round-trip, unit scaling, shaft reference
from a tacho or an encoder, TSA, order spectra, harmonic amplitudes, isolation, rattle
criteria, the Solution -> Recording path and the comparison helpers; malformed input."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

import gearcore as gc
from gearcore.analysis import signal as gs
from gearcore.plotting.comparison import plot_comparison, plot_spectra
from gearcore.results.recording import G, comparison_table, to_markdown

FS = 20480.0
Z = 23  # teeth of the gear on the reference shaft


def gear(theta: np.ndarray) -> np.ndarray:
    """A gear signal as a function of shaft angle: mesh harmonics, a shaft order, a
    sideband and a local tooth fault at 1 rad."""
    mesh = np.cos(Z * theta) + 0.4 * np.cos(2 * Z * theta + 0.3)
    d = np.angle(np.exp(1j * (theta - 1.0)))
    return (
        mesh
        + 0.3 * np.sin(theta)
        + 0.1 * np.cos((Z + 1) * theta)
        + 0.5 * np.exp(-0.5 * (d / 0.05) ** 2) * np.cos(Z * theta)
    )


def ramp(duration: float, f0: float, f1: float, theta0: float = -1.0):
    """Sample times and the exact shaft angle of a linear speed ramp f0 -> f1 Hz, from
    theta0 (a sine tacho starts below its quarter level, so its first pulse counts)."""
    t = np.arange(int(round(duration * FS))) / FS
    beta = (f1 - f0) / duration
    return t, theta0 + 2 * np.pi * (f0 * t + 0.5 * beta * t * t)


def synthetic(seed: int = 0, duration: float = 1.0) -> gc.Recording:
    rng = np.random.default_rng(seed)
    t, theta = ramp(duration, 9.0, 12.0)
    return gc.Recording(
        {
            "acc": gear(theta) + 0.05 * rng.standard_normal(t.size),
            "mic": 0.2 * np.sin(2 * np.pi * 440 * t) + 0.01 * rng.standard_normal(t.size),
            "tacho": np.sin(theta),
        },
        FS,
        units={"acc": "m/s²", "mic": "Pa", "tacho": "V"},
        tacho="tacho",
        metadata={"bench": "A"},
    )


# -- readers: round trips -----------------------------------------------------------------


def test_csv_round_trip_is_exact(tmp_path):
    rec = synthetic()
    path = rec.to_csv(tmp_path / "rec.csv")
    back = gc.Recording.from_csv(path, time="t", tacho="tacho", units=rec.units)
    # 17 significant digits: float64 round-trips bit for bit.
    assert back.channels == rec.channels
    for c in rec.channels:
        np.testing.assert_array_equal(back[c], rec[c])
    # fs from the written time column: the mean step of 17-digit times, 1e-12 relative.
    assert back.fs == pytest.approx(FS, rel=1e-12)
    assert back.t0 == 0.0
    np.testing.assert_array_equal(back.statistics().to_numpy(), rec.statistics().to_numpy())
    ind, ind_back = (r.condition_indicators("acc", Z) for r in (rec, back))
    assert ind_back == pytest.approx(ind, rel=1e-9, nan_ok=True)  # fs differs ~1e-15


def test_csv_by_index_with_fs_and_without_header(tmp_path):
    x = np.arange(10.0)
    path = tmp_path / "plain.csv"
    np.savetxt(path, np.column_stack([x, 2 * x, 3 * x]), delimiter=",")
    rec = gc.read_recording(path, channels=[2, 0], fs=100.0, header=False)
    assert rec.channels == ["2", "0"]
    np.testing.assert_array_equal(rec["2"], 3 * x)
    np.testing.assert_array_equal(rec.t, x / 100.0)


def test_wav_float32_and_int16_round_trip(tmp_path):
    rec = synthetic(duration=0.5)
    rec.to_wav(tmp_path / "f.wav")
    back = gc.Recording.from_wav(tmp_path / "f.wav", names=["acc", "mic", "tacho"], tacho="tacho")
    assert back.fs == FS
    for c in rec.channels:  # IEEE float32: the samples rounded to float32, exactly
        np.testing.assert_array_equal(back[c], rec[c].astype(np.float32).astype(np.float64))
    # Statistics of float32-rounded samples: 2^-24 relative per sample.
    np.testing.assert_allclose(
        back.statistics(["acc", "mic"]).drop(columns="unit").to_numpy(float),
        rec.statistics(["acc", "mic"]).drop(columns="unit").to_numpy(float),
        rtol=1e-6,
    )

    full = {"acc": 4.0, "mic": 0.5, "tacho": 1.0}
    rec.to_wav(tmp_path / "i.wav", dtype="int16", full_scale=full)
    back = gc.read_recording(
        tmp_path / "i.wav",
        names=["acc", "mic", "tacho"],
        full_scale=full,
        tacho="tacho",
        channels=["acc"],
    )
    assert back.channels == ["acc", "tacho"]
    # 16-bit PCM: within half a step (2^-15 of full scale) of the value.
    step = full["acc"] / 32768
    np.testing.assert_allclose(back["acc"], rec["acc"], rtol=0, atol=0.5 * step * (1 + 1e-12))
    assert back.rms("acc") == pytest.approx(rec.rms("acc"), rel=2e-4)
    a, b = (r.condition_indicators("acc", Z) for r in (rec, back))
    assert b["fm4"] == pytest.approx(a["fm4"], rel=1e-3)  # quantization noise 1e-4 of the rms


def test_npz_round_trip_keeps_units_tacho_and_metadata(tmp_path):
    rec = synthetic(duration=0.3)
    back = gc.Recording.from_npz(rec.to_npz(tmp_path / "r"))
    assert back.tacho == "tacho" and back.units == rec.units and back.metadata["bench"] == "A"
    assert back.fs == FS
    for c in rec.channels:
        np.testing.assert_array_equal(back[c], rec[c])
    np.testing.assert_array_equal(back.pulse_times(), rec.pulse_times())


def test_foreign_npz_with_a_time_array(tmp_path):
    t = np.arange(100) / 1000.0
    np.savez(tmp_path / "x.npz", t=t, a=np.sin(t))
    rec = gc.read_recording(tmp_path / "x.npz")
    assert rec.channels == ["a"] and rec.fs == pytest.approx(1000.0, rel=1e-12)


def test_sensitivity_and_units_to_si(tmp_path):
    mv = np.array([0.0, 50.0, -100.0, 200.0])  # mV at 100 mV/g
    deg = np.array([0.0, 90.0, 180.0, 270.0])
    path = tmp_path / "s.csv"
    path.write_text(
        "acc,enc,rpm\n"
        + "\n".join(f"{a},{d},{r}" for a, d, r in zip(mv, deg, [600, 600, 600, 600]))
        + "\n"
    )
    rec = gc.read_recording(
        path,
        fs=10.0,
        sensitivity={"acc": "100 mV/g"},
        units={"enc": "deg", "rpm": "rpm"},
        angle="enc",
    )
    np.testing.assert_allclose(rec["acc"], mv / 100.0 * G, rtol=1e-15)
    np.testing.assert_allclose(rec["enc"], np.radians(deg), rtol=1e-15)
    np.testing.assert_allclose(rec["rpm"], 20 * np.pi, rtol=1e-15)
    assert rec.units == {"acc": "m/s²", "enc": "rad", "rpm": "rad/s"}
    rec = gc.read_recording(path, fs=10.0, channels=["acc"], sensitivity=0.5)  # V/unit, no unit
    np.testing.assert_array_equal(rec["acc"], mv / 0.5)
    # A recorder's units row under the header; an explicit unit overrides it.
    path.write_text("time,acc,speed\ns,g,rpm\n0,1,600\n0.5,2,600\n0.75,x,600\n")
    with pytest.raises(ValueError, match="line 5, column 'acc'"):
        gc.read_recording(path, time="time", units_row=True)
    path.write_text("time,acc,speed\ns,g,rpm\n0,1,600\n0.5,2,600\n")
    rec = gc.read_recording(path, time="time", units_row=True, units={"speed": "rad/s"})
    assert rec.units == {"acc": "m/s²", "speed": "rad/s"} and rec.fs == 2.0
    np.testing.assert_allclose(rec["acc"], [G, 2 * G], rtol=1e-15)
    np.testing.assert_array_equal(rec["speed"], [600.0, 600.0])


# -- shaft reference, TSA, order spectrum -------------------------------------------------


def test_tsa_from_a_tacho_at_varying_speed_matches_the_angle_domain_truth():
    # A 9 -> 12 Hz ramp; the tacho is a sine of the shaft angle (rising zero crossing at
    # angle 0 each revolution). Constant angular acceleration: the cubic spline through
    # the pulses is the exact angle, so the TSA is the waveform gear(angle) itself.
    t, theta = ramp(2.0, 9.0, 12.0)
    rec = gc.Recording({"acc": gear(theta), "tacho": np.sin(theta)}, FS, tacho="tacho")
    avg = rec.synchronous_average("acc")
    assert avg.revolutions == 20  # 21 pulses: 2*pi*(9*2 + 3) - 1 rad
    np.testing.assert_allclose(
        rec.pulse_times(), np.interp(2 * np.pi * np.arange(21), theta, t), rtol=0, atol=2e-8
    )  # linear interpolation of the zero crossing
    peak = np.max(np.abs(gear(avg.angle)))
    # 1e-6 of the peak: the pulse-time error (~1e-8 s) times the mesh slope, and the
    # angle resampling (cubic spline, ~90 samples per mesh period).
    np.testing.assert_allclose(avg.signal, gear(avg.angle), rtol=0, atol=1e-6 * peak)
    # The encoder path gives the same average.
    enc = gc.Recording({"acc": gear(theta), "enc": np.mod(theta, 2 * np.pi)}, FS, angle="enc")
    # Unwrapped, the wrapped encoder angle is the true angle up to whole turns.
    np.testing.assert_allclose(enc.shaft_angle(), theta + 2 * np.pi, rtol=0, atol=1e-9)
    avg_enc = enc.synchronous_average("acc", samples_per_rev=avg.samples_per_rev)
    np.testing.assert_allclose(avg_enc.signal, gear(avg_enc.angle), rtol=0, atol=1e-6 * peak)


def test_square_tacho_with_several_pulses_per_rev():
    t, theta = ramp(2.0, 9.0, 12.0)
    train = (np.mod(4 * theta, 2 * np.pi) < np.pi).astype(float) * 5.0  # 4 pulses/rev, 5 V
    rec = gc.Recording({"acc": gear(theta), "tacho": train}, FS, tacho="tacho", pulses_per_rev=4)
    avg = rec.synchronous_average("acc")
    # A square edge is placed half-way between two samples: up to 1/(2 fs) off, i.e.
    # 2 pi * 12 Hz / (2 fs) = 1.8e-3 rad; the mesh tone (slope 23 per rad) moves by
    # up to ~0.05 of its amplitude.
    np.testing.assert_allclose(avg.signal, gear(avg.angle), rtol=0, atol=0.06)
    # A window that starts mid-revolution: the average still starts at a once-per-rev
    # pulse (index a multiple of 4), so it stays aligned to the shaft's angle 0.
    t5 = float(np.interp(5 * np.pi / 2, theta, t))  # pulse 5 is the window's first
    late = rec.synchronous_average("acc", window=(t5 - 1e-3, 1.99))
    assert late.revolutions < avg.revolutions
    np.testing.assert_allclose(late.signal, gear(late.angle), rtol=0, atol=0.06)
    speed = rec.shaft_speed()
    ok = np.isfinite(speed)
    exact = np.gradient(theta, t)
    np.testing.assert_allclose(speed[ok], exact[ok], rtol=5e-3)


def test_order_spectrum_reads_order_amplitudes_at_varying_speed():
    t, theta = ramp(2.0, 9.0, 12.0)
    x = 2.0 * np.cos(3 * theta + 0.4) + 0.5 * np.sin(7.5 * theta)
    rec = gc.Recording({"x": x, "enc": theta}, FS, angle="enc")
    orders, amp = rec.order_spectrum("x")
    # 20 whole revolutions: order k at bin 20 k; a Hann window reads a bin-centred order's
    # amplitude exactly; the cubic resampling of ~1700 samples per revolution adds < 1e-6.
    assert orders[1] == pytest.approx(1 / 20)
    assert amp[np.argmin(abs(orders - 3))] == pytest.approx(2.0, rel=1e-6)
    assert amp[np.argmin(abs(orders - 7.5))] == pytest.approx(0.5, rel=1e-6)
    assert amp[np.argmin(abs(orders - 5))] < 1e-6


# -- harmonics and isolation -------------------------------------------------------------


def test_isolation_is_exact_for_known_harmonic_amplitudes():
    # Flywheel and gearbox input, engine orders 1 and 2 (cf. the clutch paper's Table III):
    # a joint least-squares fit of the orders reads each amplitude exactly, at any speed.
    t, theta = ramp(1.5, 12.0, 20.0)
    a = {1: 300.0, 2: 120.0}
    b = {1: 60.0, 2: 6.0}
    src = a[1] * np.cos(theta + 0.2) + a[2] * np.sin(2 * theta) + 5.0
    tgt = b[1] * np.cos(theta - 1.0) + b[2] * np.cos(2 * theta + 2.0) - 3.0
    rec = gc.Recording({"flywheel": src, "input": tgt, "crank": theta}, FS, angle="crank")
    iso = rec.isolation("flywheel", "input", orders=[1, 2])
    np.testing.assert_allclose(iso, [100 * (1 - 60 / 300), 100 * (1 - 6 / 120)], rtol=1e-10)
    # One order alone is a float; fitted without order 1 it picks up its leakage (the
    # orders are not orthogonal over a ramp), which is why orders are fitted jointly.
    alone = rec.isolation("flywheel", "input", orders=2)
    assert isinstance(alone, float) and abs(alone - 95.0) > 1e-3
    assert rec.harmonic_amplitude("input", order=1) == pytest.approx(60.0, rel=2e-2)  # alone
    only = rec.select(["input"])
    assert only.channels == ["input", "crank"] and only.angle_channel == "crank"
    np.testing.assert_array_equal(
        only.harmonic_amplitudes("input", orders=[1, 2]),
        rec.harmonic_amplitudes("input", orders=[1, 2]),
    )
    table = rec.harmonics(["flywheel", "input"], orders=[1, 2])
    np.testing.assert_allclose(
        table.loc["input", ["order 1", "order 2"]].to_numpy(float), [60.0, 6.0], rtol=1e-10
    )
    # At constant speed the frequency path (gearcore.results.metrics.harmonic_amplitude) agrees:
    # over a whole number of periods the two tones are orthogonal on the samples.
    t = np.arange(int(FS)) / FS  # 1 s: 25 and 50 periods
    src = 300 * np.cos(2 * np.pi * 25 * t) + 120 * np.cos(2 * np.pi * 50 * t + 1)
    tgt = 60 * np.sin(2 * np.pi * 25 * t) + 6 * np.cos(2 * np.pi * 50 * t)
    rec = gc.Recording({"s": src, "t": tgt}, FS)
    np.testing.assert_allclose(
        rec.isolation("s", "t", frequencies=[25, 50]), [80.0, 95.0], rtol=1e-10
    )
    assert rec.harmonic_amplitude("t", frequency=25) == pytest.approx(60.0, rel=1e-12)
    with pytest.raises(ValueError, match="give orders .* or frequencies"):
        rec.harmonic_amplitudes("t")


def test_isolation_without_the_harmonic_is_nan_with_a_warning():
    t, theta = ramp(0.5, 10.0, 10.0)
    rec = gc.Recording({"s": np.cos(theta), "t": np.cos(theta), "enc": theta}, FS, angle="enc")
    with pytest.warns(RuntimeWarning, match="no component"):
        iso = rec.isolation("s", "t", orders=[1, 3])
    assert iso[0] == pytest.approx(0.0, abs=1e-9) and math.isnan(iso[1])


# -- rattle, statistics ------------------------------------------------------------------


def test_rattle_threshold_of_a_sinusoidal_driving_gear():
    # DESIGN §1A: driving-gear acceleration amplitude T_d R4 / (I4 R3) is beta = 1 in
    # amplitude: beta_rms = 1/sqrt 2, L_beta = 0 dB (whole periods: exact to rounding).
    i4, td, r3, r4 = 5e-4, 0.05, 0.030, 0.045
    amp = td * r4 / (i4 * r3)
    t = np.arange(int(FS)) / FS
    acc3 = amp * np.sin(2 * np.pi * 40 * t)
    rec = gc.Recording({"in": acc3, "loose": 3 * acc3, "fly": 0.5 * acc3}, FS)
    r = rec.rattle(
        "in", inertia=i4, drag_torque=td, radii=(r3, r4), loose_gear="loose", reference="fly"
    )
    assert r.beta_rms == pytest.approx(1 / math.sqrt(2), rel=1e-12)
    assert r.l_beta == pytest.approx(0.0, abs=1e-10)
    assert r.rattle_index == pytest.approx(6.0, rel=1e-12)
    assert r.threshold_acceleration == pytest.approx(amp, rel=1e-15)
    assert math.isnan(rec.rattle("in", inertia=i4, drag_torque=td).rattle_index)
    linear = gc.Recording({"in": acc3}, FS, units={"in": "m/s²"})
    with pytest.raises(ValueError, match="'in' is in 'm/s²', not an angular acceleration"):
        linear.rattle("in", inertia=i4, drag_torque=td)


def test_statistics_are_the_signal_kernels():
    rec = synthetic(duration=0.2)
    table = rec.statistics(window=(0.05, 0.15))
    s = rec.window((0.05, 0.15))
    m = gs.moments(rec["acc"][s])
    assert table.loc["acc", "kurtosis"] == m.kurtosis and table.loc["acc", "rms"] == m.rms
    assert table.loc["acc", "count"] == s.stop - s.start == 2049
    assert list(table.index) == ["acc", "mic"]  # the tacho is not a signal
    assert rec.rms("mic") == gs.rms(rec["mic"])
    frame = rec.to_pandas()
    assert list(frame.columns) == rec.channels and frame.index[1] == 1 / FS
    np.testing.assert_array_equal(frame["acc"].to_numpy(), rec["acc"])


# -- from a simulation; comparison ---------------------------------------------------------


def _two_inertias():
    m = gc.Model()
    omega = 80.0  # rad/s
    m.add_inertia("flywheel", 0.07)
    m.add_inertia("input", 0.005)
    m.prescribe("flywheel", speed=omega, harmonics=[(2 * omega, 1e-3, 0.0)])
    m.set_speed("input", omega)
    m.add_spring("clutch", "flywheel", "input", stiffness=50.0, damping=0.05)
    return gc.simulate(m, t_end=1.0, dt=1e-4), omega


def test_from_solution_matches_the_solution_analyses():
    sol, omega = _two_inertias()
    rec = gc.Recording.from_solution(sol, angle="flywheel", window=(0.2, 1.0))
    assert rec.channels == ["flywheel", "input", "flywheel.angle"]
    assert rec.units["input"] == "rad/s²" and rec.units["flywheel.angle"] == "rad"
    assert rec.fs == pytest.approx(1e4, rel=1e-9) and rec.t0 == pytest.approx(0.2)
    s = sol.window((0.2, 1.0))
    np.testing.assert_array_equal(rec["input"], sol.acceleration("input")[s])
    f2 = 2 * omega / (2 * np.pi)
    # The same least-squares function on the same samples: equal to rounding.
    expected = gc.metrics.isolation(sol, "flywheel", "input", f2, window=(0.2, 1.0))
    assert rec.isolation("flywheel", "input", frequencies=f2) == pytest.approx(expected, rel=1e-12)
    # Order 2 of the exact flywheel angle is the same component (constant mean speed):
    # over the same whole revolutions it agrees with the time fit up to the angle's 1e-3
    # rad wobble at 2 omega (phase modulation of order 2 by 2e-3 rad: 1e-3 relative of
    # the amplitudes, a few 1e-3 % of isolation) and the one-sample edge of the span.
    theta = rec.shaft_angle()
    start = 2 * np.pi * math.ceil(theta[0] / (2 * np.pi))
    revs = math.floor((theta[-1] - start) / (2 * np.pi))
    span = tuple(np.interp([start, start + 2 * np.pi * revs], theta, rec.t))
    expected = gc.metrics.isolation(sol, "flywheel", "input", f2, window=span)
    assert rec.isolation("flywheel", "input", orders=2) == pytest.approx(expected, abs=0.01)
    # The angle's 1e-3 rad harmonic at 2 omega moves the mean over 0.8 s by <= 2e-3/0.8.
    assert rec.mean_speed() == pytest.approx(omega, abs=2.6e-3)
    # A synthetic tacho (2 pulses/rev) rises where the simulated angle crosses k pi: its
    # pulses within half a sample (the square edge's placement) of the exact crossings.
    tach = gc.Recording.from_solution(
        sol, "input", tacho="flywheel", pulses_per_rev=2, window=(0.2, 1.0)
    )
    assert tach.channels == ["input", "flywheel.tacho"] and tach.signals == ["input"]
    theta, t = sol.position("flywheel")[s], sol.t[s]
    k = np.arange(math.ceil(theta[0] / np.pi), math.floor(theta[-1] / np.pi) + 1)
    pulses = tach.pulse_times()
    assert pulses.size in (k.size, k.size - 1)  # the first needs a low sample before it
    np.testing.assert_allclose(
        pulses, np.interp(k[-pulses.size :] * np.pi, theta, t), rtol=0, atol=0.5e-4 + 1e-12
    )


def test_comparison_table_and_figures():
    sim = {"rms": 2.0, "kurtosis": 3.0, "fm4": 3.5, "only_sim": 1.0}
    meas = {"rms": 2.5, "kurtosis": 3.3, "fm4": 0.0, "only_meas": 1.0}
    table = comparison_table(sim, meas)
    assert list(table.index) == ["rms", "kurtosis", "fm4"]
    np.testing.assert_allclose(table["difference"], [0.5, 0.3, -3.5], rtol=1e-14)
    np.testing.assert_allclose(table["ratio"], [1.25, 1.1, 0.0], rtol=1e-14)
    assert "| rms | 2 | 2.5 | 0.5 | 1.25 |" in to_markdown(table)
    with pytest.raises(ValueError, match="no quantity in common"):
        comparison_table({"a": 1.0}, {"b": 2.0})

    fig = plot_comparison(table)  # relative to the simulation
    heights = [p.get_height() for p in fig.axes[0].patches]
    np.testing.assert_allclose(heights, [1, 1, 1, 1.25, 1.1, 0.0], rtol=1e-14)
    assert fig.axes[0].get_ylabel() == "value / |simulated| [-]"
    raw = plot_comparison(table, relative=False)
    np.testing.assert_allclose(
        [p.get_height() for p in raw.axes[0].patches], [2.0, 3.0, 3.5, 2.5, 3.3, 0.0], rtol=1e-14
    )
    rec = synthetic(duration=0.5)
    other = synthetic(seed=1, duration=0.5)
    fig = plot_spectra([(rec, "acc", "simulated"), (other, "acc", "measured")], orders=True)
    ax = fig.axes[0]
    assert [line.get_label() for line in ax.get_lines()] == ["simulated", "measured"]
    assert "order" in ax.get_xlabel() and "m/s²" in ax.get_ylabel()
    for fig in (
        rec.plot_time(),
        rec.plot_spectrum(orders=[23]),
        rec.plot_order_spectrum(),
        rec.plot_tsa("acc"),
        rec.plot_spectrogram("acc", fmax=1000),
    ):
        assert fig.axes[0].get_xlabel() and "[" in fig.axes[0].get_ylabel()
    _, ax = plt.subplots()
    assert rec.plot_time("mic", ax=ax) is ax.figure
    plt.close("all")


def test_indicator_table_per_channel():
    rec = synthetic(duration=1.0)
    table = rec.indicator_table("acc", teeth=Z)
    assert table.loc["acc", "revolutions"] == 10
    assert table.loc["acc", "fm4"] > 3.5  # the tooth fault
    assert table.loc["acc", "kurtosis"] == gs.kurtosis(rec["acc"])
    pd.testing.assert_frame_equal(rec.indicator_table("acc", teeth=Z, as_frame=True), table)
    assert rec.select("acc").channels == rec.select(["acc"]).channels


# -- malformed input: one clear error each --------------------------------------------------


def _csv(tmp_path, text: str):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    return path


def test_wrong_columns(tmp_path):
    path = _csv(tmp_path, "t,a,b\n0,1,2\n0.1,1,2\n")
    with pytest.raises(ValueError, match=r"channels: no column 'c' \(columns: \['t', 'a', 'b'\]\)"):
        gc.read_recording(path, channels=["a", "c"], time="t")
    with pytest.raises(ValueError, match="tacho: column index 7 is out of range"):
        gc.read_recording(path, time="t", tacho=7)


def test_non_numeric_cell(tmp_path):
    path = _csv(tmp_path, "t,a\n0,1\n0.1,oops\n0.2,3\n")
    with pytest.raises(ValueError, match=r"line 3, column 'a': 'oops' is not a finite number"):
        gc.read_recording(path, time="t")


def test_zero_sampling_rate(tmp_path):
    path = _csv(tmp_path, "a\n1\n2\n")
    with pytest.raises(ValueError, match=r"fs must be a positive sampling rate in Hz, got 0"):
        gc.read_recording(path, fs=0)
    with pytest.raises(ValueError, match="give the sampling rate fs"):
        gc.read_recording(path)
    with pytest.raises(ValueError, match="fs must be a positive finite number"):
        gc.Recording({"a": [1.0, 2.0]}, 0.0)


def test_tacho_without_pulses(tmp_path):
    path = _csv(tmp_path, "a,tacho\n" + "1,5\n" * 20)
    with pytest.raises(ValueError, match="tacho channel 'tacho' is constant .*: no pulses"):
        gc.read_recording(path, fs=100, tacho="tacho")
    one = np.zeros(50)
    one[20:30] = 1.0
    with pytest.raises(ValueError, match="has 1 pulse"):
        gc.Recording({"a": np.ones(50), "tacho": one}, 100.0, tacho="tacho")


def test_other_malformed_input(tmp_path):
    with pytest.raises(ValueError, match="not uniform"):
        gc.read_recording(_csv(tmp_path, "t,a\n0,1\n0.1,1\n0.3,1\n"), time="t")
    with pytest.raises(ValueError, match="no such file"):
        gc.read_recording(tmp_path / "missing.csv", fs=1.0)
    with pytest.raises(ValueError, match="unknown recording format"):
        gc.read_recording(tmp_path / "x.mat")
    rec = gc.Recording({"a": np.arange(4.0), "b": np.ones(4)}, 10.0)
    rec.to_wav(tmp_path / "two.wav")
    with pytest.raises(ValueError, match=r"option\(s\) \['fs'\] do not apply to .wav files"):
        gc.read_recording(tmp_path / "two.wav", fs=10.0)
    with pytest.raises(ValueError, match="names must give 2 distinct names"):
        gc.read_recording(tmp_path / "two.wav", names=["x"])
    with pytest.raises(ValueError, match="sensitivity of 'a' must be a number or like"):
        gc.read_recording(_csv(tmp_path, "a\n1\n2\n"), fs=1.0, sensitivity={"a": "fast"})
    with pytest.raises(ValueError, match="no shaft reference"):
        rec.order_spectrum("a")
    with pytest.raises(ValueError, match="unknown channel 'z'"):
        rec.rms("z")
    with pytest.raises(ValueError, match="channel 'b' has 3 samples, the others 4"):
        gc.Recording({"a": np.ones(4), "b": np.ones(3)}, 10.0)
    np.savez(tmp_path / "uneven.npz", fs=10.0, a=np.ones(4), b=np.ones(5))
    with pytest.raises(ValueError, match="channels differ in length: a 4, b 5"):
        gc.read_recording(tmp_path / "uneven.npz")
    np.savez(tmp_path / "nofs.npz", a=np.ones(4))
    with pytest.raises(ValueError, match="give the sampling rate fs"):
        gc.read_recording(tmp_path / "nofs.npz")
    with pytest.raises(ValueError, match="pulses_per_rev must be an integer >= 1, got 0"):
        gc.Recording(
            {"a": np.ones(4), "b": [0.0, 1.0, 0.0, 1.0]}, 10.0, tacho="b", pulses_per_rev=0
        )
    with pytest.raises(ValueError, match="WAV needs an integer sampling rate"):
        gc.Recording({"a": np.ones(4)}, 10.5).to_wav(tmp_path / "r.wav")
    with pytest.raises(ValueError, match="angle channel 'a' must increase"):
        gc.Recording({"a": [0.0, 1.0, 0.5]}, 10.0, angle="a")
    with pytest.raises(ValueError, match=r"radii must be a pair \(R3, R4\) in m, got \(1.0,\)"):
        rec.rattle("a", inertia=1.0, drag_torque=1.0, radii=(1.0,))
    with pytest.raises(ValueError, match="t_range must have t_from < t_to"):
        rec.plot_time(t_range=(1.0, 0.0))
    with pytest.raises(ValueError, match="digits must be an integer in 1..17, got 0"):
        gc.results.recording.to_markdown(pd.DataFrame({"x": [1.0]}), digits=0)


def test_readme_measured_signals_block_runs(tmp_path, monkeypatch):
    # The README's tour of this module, on a bench file of its shape (mV at 10 mV/(rad/s²),
    # a tacho) and the tour's simulation (DOFs flywheel and input).
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    block = next(b for b in blocks if "read_recording" in b)
    sol, _ = _two_inertias()
    s = sol.window(None)
    theta = sol.position("flywheel")
    columns = {
        "t": sol.t,
        "tacho": 5.0 * (np.mod(theta, 2 * np.pi) < 0.3),
        "flywheel": 10 * sol.acceleration("flywheel")[s],
        "input": 10 * sol.acceleration("input")[s] + np.cos(23 * theta),
    }
    monkeypatch.chdir(tmp_path)
    gc.Recording({k: v for k, v in columns.items() if k != "t"}, 1e4).to_csv("bench.csv")
    scope = {"gc": gc, "sol": sol}
    exec(compile(block, "README.md", "exec"), scope)
    rec = scope["rec"]
    assert rec.units["input"] == "rad/s²"
    np.testing.assert_allclose(rec["flywheel"], sol.acceleration("flywheel"), rtol=1e-15)
    plt.close("all")
