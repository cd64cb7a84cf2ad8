"""Smoke test of an installed gearcore wheel, away from the source tree.

    python tools/wheel_smoke.py README.md OUT_DIR

Runs the README's tour (its first python block) exactly as written, prints its rattle
numbers, checks that the extension module needs no library from outside the wheel and
the system (Linux: ldd; macOS: otool), and runs `gearcore study clutch --out OUT_DIR`.
Used by `tools/dev.sh wheel-check` in a bare Debian 12 chroot and by cibuildwheel's
test-command on every platform it builds.
Exits non-zero on the first failure.
"""

import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path


def main() -> int:
    readme, out = Path(sys.argv[1]), Path(sys.argv[2])
    import matplotlib

    matplotlib.use("Agg")
    import gearcore

    here = Path(gearcore.__file__).resolve().parent
    print(f"gearcore {gearcore.__version__} from {here} on Python {sys.version.split()[0]}")
    # An installed wheel, not the source tree's python/ folder.
    assert "site-packages" in here.parts or "dist-packages" in here.parts, here

    blocks = re.findall(r"```python\n(.*?)```", readme.read_text(encoding="utf-8"), re.S)
    scope: dict = {}
    exec(compile(blocks[0], str(readme), "exec"), scope)
    sol, r = scope["sol"], scope["r"]
    assert sol.success and (sol.events.kind == "impact").sum() > 0
    print(
        f"tour: {len(sol.t)} samples, {sol.stats['steps']} steps, L_beta {r.l_beta:.3f} dB, "
        f"rattle index {r.rattle_index:.4g}, {r.impacts_per_s:.1f} impacts/s"
    )

    # The module needs nothing outside the wheel and the system: SUNDIALS is linked in,
    # or (a wheel repaired by auditwheel or delocate) bundled beside the package.
    core = next(here.glob("_core.*"))
    site = here.parent
    if sys.platform.startswith("linux") and shutil.which("ldd"):
        needed = subprocess.run(["ldd", str(core)], capture_output=True, text=True).stdout
        print(needed.strip())
        assert "not found" not in needed, needed
        for line in needed.splitlines():
            if "sundials" in line:
                path = Path(line.split("=>")[1].split("(")[0].strip())
                assert site in path.resolve().parents, f"SUNDIALS from outside the wheel: {line}"
    elif sys.platform == "darwin" and shutil.which("otool"):
        deps = subprocess.run(["otool", "-L", str(core)], capture_output=True, text=True).stdout
        print(deps.strip())
        for dep in deps.splitlines()[1:]:
            name = dep.strip().split(" (")[0]
            system = name.startswith(("/usr/lib/", "/System/"))
            bundled = name.startswith(("@loader_path/", "@rpath/"))
            assert system or bundled, f"a library outside the wheel and the system: {name}"

    # The console script of this environment (bin/ or Scripts\\), not one on PATH.
    cli = shutil.which("gearcore", path=sysconfig.get_path("scripts"))
    assert cli, f"no gearcore command in {sysconfig.get_path('scripts')}"
    run = subprocess.run(
        [cli, "study", "clutch", "--out", str(out)], capture_output=True, text=True
    )
    print(run.stdout[-2000:], run.stderr[-2000:], sep="\n")
    assert run.returncode == 0, f"gearcore study clutch: exit {run.returncode}"
    written = sorted(p.name for p in out.iterdir())
    print("study clutch wrote:", ", ".join(written))
    assert "clutch_sweep.md" in written and "clutch_lbeta.png" in written, written
    print("wheel smoke test passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
