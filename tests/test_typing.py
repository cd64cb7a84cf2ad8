"""The typed Python-C++ boundary: ``python/gearcore/_core.pyi`` matches the built module.

mypy's stubtest imports ``gearcore._core`` (the installed build) and compares every name,
class, method and property the module has with the stub: a binding added, removed or
turned from a method into a property in cpp/bindings/ without the stub fails here.
pybind11 functions carry no inspectable signature, so argument types are the stub's word
(curated from pybind11-stubgen's output, see the stub's docstring).
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ALLOWLIST = Path(__file__).with_name("stubtest_allowlist.txt")


def _installed_package() -> Path:
    spec = importlib.util.find_spec("gearcore._core")
    assert spec is not None and spec.origin is not None
    return Path(spec.origin).parent


def test_stub_and_marker_are_installed():
    # Without py.typed mypy skips the installed package, and stubtest then reports
    # success without having checked anything: this test keeps the next one honest.
    package = _installed_package()
    assert (package / "_core.pyi").is_file(), f"_core.pyi not installed in {package}"
    assert (package / "py.typed").is_file(), f"py.typed not installed in {package}"


def test_stubtest(tmp_path):
    pytest.importorskip(
        "mypy.stubtest", reason="mypy is not installed (bash tools/dev.sh test installs it)"
    )
    # Run away from the source tree: the installed package is the one checked.
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy.stubtest",
            "gearcore._core",
            "--concise",
            "--strict-type-check-only",
            "--allowlist",
            str(ALLOWLIST),
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, f"stubtest found differences:\n{proc.stdout}{proc.stderr}"
