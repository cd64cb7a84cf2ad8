"""The runnable examples in examples/ run and print what they promise."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_example_runs(script, tmp_path):
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / script), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
        env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"},
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip()
    if script == "idle_rattle.py":
        assert (tmp_path / "idle_rattle.png").stat().st_size > 0
        assert "L_beta" in run.stdout
    if script == "engine_excitation.py":
        assert (tmp_path / "engine_torque.png").stat().st_size > 0
        assert "converged True" in run.stdout
    if script == "gear_condition.py":
        fm4 = [float(line.split("FM4")[1].split(",")[0]) for line in run.stdout.splitlines()]
        assert fm4 == sorted(fm4) and fm4[0] < 3.5 < fm4[-1]
