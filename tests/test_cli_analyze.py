"""``gearcore analyze``: a measured recording end to end in a temporary folder; bad input
exits 2 with one line and no traceback; outputs only under --out."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from gearcore.cli import main

FS = 10240.0
Z = 17


def _recording(path, fmt: str = "csv"):
    """Flywheel and gearbox input accelerations at engine orders 1 and 2 on a 10 -> 14 Hz
    ramp, with a sine tacho (one pulse per revolution at angle 0)."""
    import gearcore as gc

    t = np.arange(int(2 * FS)) / FS
    theta = -1.0 + 2 * np.pi * (10 * t + t * t)  # sin(-1) < -1/2: pulse 0 counts
    rng = np.random.default_rng(3)
    fly = 10 * np.cos(theta) + 4 * np.cos(2 * theta) + 0.1 * rng.standard_normal(t.size)
    gear = np.cos(Z * theta) + 0.2 * np.sin(theta) + 0.05 * rng.standard_normal(t.size)
    data = {
        "flywheel": fly,
        "input": 0.5 * np.cos(theta + 1) + 0.2 * np.cos(2 * theta) + gear,
        "tacho": np.sin(theta),
    }
    rec = gc.Recording(data, FS, tacho="tacho")
    return rec.to_csv(path) if fmt == "csv" else rec.to_wav(path)


def test_analyze_end_to_end(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    src = _recording(tmp_path / "bench.csv")
    rc = main(
        [
            "analyze",
            str(src),
            "--time",
            "t",
            "--tacho",
            "tacho",
            "--orders",
            "1,2",
            "--isolation",
            "flywheel,input",
            "--teeth",
            str(Z),
            "--out",
            "out",
        ]
    )
    assert rc == 0, capsys.readouterr().err
    out = tmp_path / "out"
    expected = {
        "statistics.csv",
        "statistics.md",
        "time.png",
        "spectrum.png",
        "order_spectrum.png",
        "harmonics.csv",
        "harmonics.md",
        "isolation.csv",
        "isolation.md",
        "indicators.csv",
        "indicators.md",
        "tsa_flywheel.png",
        "tsa_input.png",
        "summary.md",
    }
    assert {p.name for p in out.iterdir()} == expected
    assert {p.name for p in tmp_path.iterdir()} == {"bench.csv", "out"}  # nothing elsewhere
    assert all((out / name).stat().st_size > 0 for name in expected)
    # The numbers: least-squares orders, off by the noise and the leakage of the unfitted order 17
    # (noise 0.1 over 40k samples: amplitude error ~ 0.1 * sqrt(2 / 40960) = 7e-4).
    iso = pd.read_csv(out / "isolation.csv", index_col="order")["isolation_percent"]
    order1 = abs(0.5 * np.exp(1j) + 0.2 * np.exp(-0.5j * np.pi))  # 0.5 cos(θ+1) + 0.2 sin θ
    assert iso.loc[1.0] == pytest.approx(100 * (1 - order1 / 10), abs=0.05)
    assert iso.loc[2.0] == pytest.approx(100 * (1 - 0.2 / 4), abs=0.05)
    harm = pd.read_csv(out / "harmonics.csv", index_col="channel")
    assert harm.loc["flywheel", "order 1"] == pytest.approx(10.0, abs=2e-3)
    ind = pd.read_csv(out / "indicators.csv", index_col="channel")
    assert ind.loc["input", "revolutions"] == 23  # 2*pi*(20 + 4) - 1 rad: 24 pulses
    stats = pd.read_csv(out / "statistics.csv", index_col="channel")
    assert list(stats.index) == ["flywheel", "input"]
    assert "| flywheel |" in (out / "summary.md").read_text()
    assert "wrote" in capsys.readouterr().out


def test_analyze_wav_with_names_and_fs_in_the_file(tmp_path, capsys):
    src = _recording(tmp_path / "bench.wav", fmt="wav")
    rc = main(
        [
            "analyze",
            str(src),
            "--names",
            "flywheel,input,tacho",
            "--tacho",
            "tacho",
            "--channels",
            "flywheel",
            "--window",
            "0.5,1.5",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    assert rc == 0, capsys.readouterr().err
    stats = pd.read_csv(tmp_path / "o" / "statistics.csv", index_col="channel")
    assert list(stats.index) == ["flywheel"] and stats.loc["flywheel", "count"] == 10241


def test_analyze_csv_with_a_units_row(tmp_path, capsys):
    t = np.arange(2048) / 1024.0
    rows = "\n".join(f"{a:.6f},{b:.9g}" for a, b in zip(t, 0.5 * np.sin(2 * np.pi * 50 * t)))
    (tmp_path / "r.csv").write_text("time,acc\ns,g\n" + rows + "\n")
    rc = main(
        [
            "analyze",
            str(tmp_path / "r.csv"),
            "--time",
            "time",
            "--units-row",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    assert rc == 0, capsys.readouterr().err
    stats = pd.read_csv(tmp_path / "o" / "statistics.csv", index_col="channel")
    assert stats.loc["acc", "unit"] == "m/s²"
    # 0.5 g sine over whole periods: rms 0.5 g / sqrt 2 (9 digits in the file).
    assert stats.loc["acc", "rms"] == pytest.approx(0.5 * 9.80665 / np.sqrt(2), rel=1e-8)


@pytest.mark.parametrize(
    "args, message",
    [
        (["missing.csv", "--fs", "100"], "missing.csv: no such file"),
        (["{csv}", "--fs", "0"], "fs must be a positive sampling rate in Hz, got 0.0"),
        (["{csv}", "--time", "t", "--channels", "nope"], "channels: no column 'nope'"),
        (["{csv}", "--time", "t", "--orders", "1"], "--orders and --teeth need a shaft reference"),
        (["{csv}", "--time", "t", "--unit", "flywheel"], "--unit expects CHANNEL=VALUE"),
        (["{bad}", "--fs", "100"], "line 3, column 'a': 'x' is not a finite number"),
        (["{flat}", "--fs", "100", "--tacho", "tacho"], "tacho channel 'tacho' is constant"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    csv = _recording(tmp_path / "rec.csv")
    (tmp_path / "bad.csv").write_text("a\n1\nx\n")
    (tmp_path / "flat.csv").write_text("a,tacho\n" + "1,0\n" * 10)
    paths = {"csv": str(csv), "bad": "bad.csv", "flat": "flat.csv"}
    rc = main(["analyze"] + [a.format(**paths) for a in args] + ["--out", "out"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("gearcore: error: ") and message in err
    assert not (tmp_path / "out").exists()  # nothing written for bad input


def test_analyze_subprocess_prints_no_traceback(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "gearcore", "analyze", "nope.wav", "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert run.returncode == 2
    assert run.stderr.strip() == "gearcore: error: nope.wav: no such file"
