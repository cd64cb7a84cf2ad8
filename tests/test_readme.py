"""The README's tour runs as written (it is the front door)."""

import re
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_tour_runs():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks, "README has no python block"
    scope: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), scope)
    sol = scope["sol"]
    assert sol.success and len(sol.t) == 10001
    assert (sol.events.kind == "impact").sum() > 0
    plt.close("all")


def _block(marker: str) -> str:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    found = [b for b in blocks if marker in b]
    assert len(found) == 1, f"README: one python block with {marker!r} expected"
    return found[0]


def test_readme_rack_drive_block_runs():
    import gearcore as gc

    scope: dict = {"gc": gc}
    exec(compile(_block("dual_idler_rack("), "README.md", "exec"), scope)
    v_s = gc.severity.vibration_severity(scope["sol"], ("housing_x", "housing_y"))["V_s"]
    assert 0 < v_s < 100  # mm/s: the housing vibrates, at a plausible level


def test_readme_frequency_response_block_runs(tmp_path, monkeypatch):
    import numpy as np

    import gearcore as gc

    monkeypatch.chdir(tmp_path)  # the block saves frequency_response.png
    scope: dict = {"gc": gc, "np": np}
    exec(compile(_block("gc.frequency_response("), "README.md", "exec"), scope)
    jumps = scope["resp"].jumps
    # The block's comment: up 0.9075 -> 0.9100, down 0.8000 -> 0.7975.
    assert set(jumps.direction) == {"up", "down"}
    up = jumps[jumps.direction == "up"].iloc[0]
    down = jumps[jumps.direction == "down"].iloc[0]
    assert (up.from_value, up.to_value) == (0.9075, 0.91)
    assert (down.from_value, down.to_value) == (0.8, 0.7975)
    assert (tmp_path / "frequency_response.png").stat().st_size > 1000
    plt.close("all")


def test_readme_ensemble_block_runs():
    import numpy as np

    import gearcore as gc
    from gearcore.units import rpm

    scope: dict = {"gc": gc, "np": np, "omega": 800 * rpm}
    exec(compile(_block("gc.ensemble("), "README.md", "exec"), scope)
    ens = scope["ens"]
    assert ens.replicates == 20 and len(ens.table) == 40
    assert set(ens.summary().regime) == {"chaotic"}  # R2 rattles at both stiffnesses
    plt.close("all")


def test_readme_calibrate_block_runs():
    import numpy as np

    import gearcore as gc

    scope: dict = {"gc": gc, "np": np}
    exec(compile(_block("gc.calibrate("), "README.md", "exec"), scope)
    cal = scope["cal"]
    # The targets are the closed-form two-inertia response at k = 28.6 N m/rad,
    # c = 0.05 N m s/rad rounded to 0.1 rad/s²; the block's comment quotes the estimate.
    assert cal.values["clutch.stiffness"] == pytest.approx(28.6, rel=5e-3)
    assert cal.values["clutch.damping"] == pytest.approx(0.05, rel=2e-2)
    table = cal.unknowns.set_index("unknown")
    assert table.loc["clutch.stiffness", "ci_low"] < 28.6 < table.loc["clutch.stiffness", "ci_high"]
    plt.close("all")
