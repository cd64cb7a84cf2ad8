"""Instructions per run, counted by callgrind: the engine against the bare CVODE floor
without the shared machine's noise (wall-clock ratios here swing by +-20 % between runs).

R1 and R2, 1 s simulated at rtol 1e-8, output every 1e-4 s:
* like for like: exact_rms=False and the floor's fixed step cap; target <= 1.2x the
  floor (DESIGN.md §5);
* the defaults (exact RMS quadrature, adaptive step cap).
The engine's count covers gearcore::simulate only (callgrind's toggle), the floor's its
whole program (its setup is a few thousand instructions). Needs valgrind
(``apt-get install valgrind``) and gearcore::simulate's symbol in the installed _core
module (not stripped: the test fails when callgrind counts nothing); ~2 minutes.

    .venv/bin/python -m pytest bench/bench_instructions.py -s
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import gearcore as gc

ROOT = Path(__file__).resolve().parent.parent
FLOOR = ROOT / "build" / "dev" / "gearcore_rattle_floor"
RUN = """
import sys, gearcore as gc
m = gc.presets.rattle_benchmark(sys.argv[1])
cap = gc._core.default_max_step(m._core)
kw = dict(exact_rms=False, max_step=cap) if sys.argv[2] == "like" else {}
s = gc.simulate(m, 1.0, 1e-4, rtol=1e-8, **kw)
print(s.stats["steps"])
"""


def callgrind(args: list[str], toggle: str | None, out: Path) -> tuple[int, list[str]]:
    """Instructions counted and the program's output words."""
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"]
    if toggle:
        cmd.append(f"--toggle-collect={toggle}")
    run = subprocess.run(cmd + args, capture_output=True, text=True, check=True)
    refs = re.search(r"I\s+refs:\s+([\d,]+)", run.stderr)
    assert refs, run.stderr[-2000:]
    return int(refs.group(1).replace(",", "")), run.stdout.split()


def test_instructions_engine_against_the_floor(tmp_path, record):
    assert shutil.which("valgrind"), "valgrind missing: apt-get install valgrind"
    assert FLOOR.exists(), f"{FLOOR} missing: run 'bash tools/dev.sh test' first"
    script = tmp_path / "run.py"
    script.write_text(RUN)
    print("\ninstructions per 1 s run at rtol 1e-8 (callgrind), steps in brackets:")
    for case in ("R1", "R2"):
        cap = gc._core.default_max_step(gc.presets.rattle_benchmark(case)._core)
        floor, words = callgrind(
            [str(FLOOR), case, "1e-8", "1.0", "1e-4", repr(cap), "1"], None, tmp_path / "floor.out"
        )
        floor_steps = words[1]  # seconds, steps, events, speed
        counts = {}
        for mode in ("like", "defaults"):
            counts[mode] = callgrind(
                [sys.executable, str(script), case, mode],
                "gearcore::simulate*",
                tmp_path / f"{mode}.out",
            )
        (like, (like_steps,)), (default, (default_steps,)) = counts["like"], counts["defaults"]
        print(
            f"  {case}: floor {floor / 1e6:.0f} M ({floor_steps}); like for like "
            f"{like / 1e6:.0f} M ({like_steps}) = {like / floor:.2f}x; defaults "
            f"{default / 1e6:.0f} M ({default_steps}) = {default / floor:.2f}x"
        )
        # callgrind's toggle needs gearcore::simulate's symbol: in a stripped _core module
        # (scikit-build-core strips on install by default) it counts nothing at all.
        assert like > 0 and default > 0, (
            "callgrind counted no instruction in gearcore::simulate*: is the installed "
            "gearcore/_core*.so stripped? (build with -C install.strip=false)"
        )
        assert like < 1.3 * floor  # a regression guard with room; the target is 1.2x
        for mode, count, steps in (
            ("like for like", like, like_steps),
            ("defaults", default, default_steps),
        ):
            record(
                f"instructions: {case} {mode}",
                "gearcore simulate",
                count,
                "instructions",
                baseline="bare CVODE floor",
                baseline_value=floor,
                steps=int(steps),
                floor_steps=int(floor_steps),
                rtol=1e-8,
                t_end=1.0,
                dt=1e-4,
                options="exact_rms=False, max_step=default_max_step (the floor's fixed cap)"
                if mode == "like for like"
                else "defaults (exact RMS, adaptive cap)",
            )
