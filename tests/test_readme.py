"""The README's tour runs as written (it is the front door)."""

import re
from pathlib import Path

import matplotlib.pyplot as plt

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
