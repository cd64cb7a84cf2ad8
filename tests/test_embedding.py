"""Embedding the core: the installed CMake package, the C++ and C examples, the C API.

The core is installed (``cmake --install --component development``) into a temporary
prefix from the build directory the Python module was built in, so it has the same
flags: ``$GEARCORE_BUILD_DIR`` (set by ``tools/dev.sh test``), else the repository's
``build/dev`` (the README's build line), else a core-only build configured here
(``-DGEARCORE_PYTHON=OFF``; several minutes). ``examples/cpp`` and ``examples/c`` are
configured and built against that prefix with ``find_package(gearcore CONFIG REQUIRED)``
alone, run, and their printed rattle index compared with the Python API's.
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import gearcore as gc

ROOT = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.executable).parent
# R1 is not chaotic: after its start-up impacts (about 0.2 s) the mesh stays in contact,
# so its rattle index over a fixed window is a reproducible number.
CASE, T_END, WINDOW = "R1", 1.0, (0.5, 1.0)


def _tool(name: str) -> str | None:
    """A build tool from the virtual environment (pip's cmake/ninja), else from PATH."""
    return shutil.which(name, path=f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}")


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    run = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=900, **kw)
    assert run.returncode == 0, f"{' '.join(map(str, cmd))}\n{run.stdout}\n{run.stderr}"
    return run


def _generator() -> list[str]:
    ninja = _tool("ninja")
    return ["-G", "Ninja", f"-DCMAKE_MAKE_PROGRAM={ninja}"] if ninja else []


def _build_dir(tmp: Path, cmake: str) -> Path:
    """The build directory to install from (see the module docstring)."""
    given = os.environ.get("GEARCORE_BUILD_DIR")
    if given:
        return Path(given)
    dev = ROOT / "build" / "dev"
    if (dev / "CMakeCache.txt").is_file():
        return dev
    core = tmp / "core-build"
    _run(
        [
            cmake,
            "-S",
            ROOT,
            "-B",
            core,
            *_generator(),
            "-DCMAKE_BUILD_TYPE=Release",
            "-DGEARCORE_PYTHON=OFF",
        ]
    )
    return core


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(prefix, {example: executable}) with the core installed and both examples built."""
    cmake = _tool("cmake")
    assert cmake, "cmake not found (tools/dev.sh installs it into .venv)"
    tmp = tmp_path_factory.mktemp("embedding")
    build = _build_dir(tmp, cmake)
    # Up to date after the pip build (a no-op then); rebuilds what changed otherwise.
    _run([cmake, "--build", build, "--target", "gearcore_core", "gearcore_c"])
    prefix = tmp / "prefix"
    _run([cmake, "--install", build, "--component", "development", "--prefix", prefix])
    exes = {}
    for example, exe in (("cpp", "rattle_index"), ("c", "rattle_index_c")):
        out = tmp / f"example-{example}"
        flags = "-Wall -Wextra -pedantic -Werror"  # the public headers compile cleanly
        _run(
            [
                cmake,
                "-S",
                ROOT / "examples" / example,
                "-B",
                out,
                *_generator(),
                "-DCMAKE_BUILD_TYPE=Release",
                f"-DCMAKE_PREFIX_PATH={prefix}",
                f"-DCMAKE_{'CXX' if example == 'cpp' else 'C'}_FLAGS={flags}",
            ]
        )
        _run([cmake, "--build", out])
        exes[example] = out / exe
    return prefix, exes


def _printed_index(exe: Path, *args) -> float:
    out = _run([exe, *args]).stdout
    m = re.search(r"^rattle_index (\S+)$", out, re.MULTILINE)
    assert m, out
    return float(m.group(1))


def test_examples_match_the_python_api(installed):
    _, exes = installed
    sol = gc.simulate(gc.presets.rattle_benchmark(CASE), t_end=T_END, dt=1e-4)
    expected = gc.metrics.rattle(
        sol,
        driving_gear="input",
        loose_gear="loose",
        reference="flywheel",
        mesh="mesh",
        window=WINDOW,
    ).rattle_index
    assert 0.01 < expected < 1.0  # in contact: the loose gear follows the input, no rattle
    for example, exe in exes.items():
        got = _printed_index(exe, CASE, T_END, *WINDOW)
        # 1e-9 relative: the same model, options and compiled core; %.10g rounds to
        # 5e-10 relative at most, so only a different model or solver setup fails it.
        assert got == pytest.approx(expected, rel=1e-9, abs=0.0), example


def test_examples_default_to_r2(installed):
    """Without arguments both examples run R2 (rattling, chaotic) over (0.5, 1) s; the
    same compiled core behind both, so the C API must reproduce the C++ number."""
    _, exes = installed
    cpp = _printed_index(exes["cpp"])
    c = _printed_index(exes["c"])
    assert cpp > 1.0  # a rattling loose gear accelerates more than the flywheel
    assert c == pytest.approx(cpp, rel=1e-9, abs=0.0)
    # The C example runs through gearcore_simulate_polled: its callback's progress lines.
    # (a poll about every 200 steps: a tenth may be skipped, the last one may not come)
    shown = [
        int(p) for p in re.findall(r"^progress +(\d+) %", _run([exes["c"]]).stderr, re.MULTILINE)
    ]
    assert len(shown) >= 5 and shown == sorted(set(shown)) and shown[-1] >= 80
    assert all(p % 10 == 0 and 10 <= p <= 100 for p in shown)


def test_installed_package_layout(installed):
    prefix, _ = installed
    assert (prefix / "include" / "gearcore" / "gearcore_c.h").is_file()
    assert (prefix / "include" / "gearcore" / "model.hpp").is_file()
    assert not list((prefix / "include").rglob("moments_kernel.hpp"))  # private to cpp/src
    cmake_dir = prefix / "lib" / "cmake" / "gearcore"
    for f in ("gearcoreConfig.cmake", "gearcoreConfigVersion.cmake", "gearcoreTargets.cmake"):
        assert (cmake_dir / f).is_file(), f
    config = (cmake_dir / "gearcoreConfig.cmake").read_text()
    assert "find_dependency(Eigen3" in config and "find_dependency(SUNDIALS" in config
    assert (prefix / "lib" / "libgearcore.a").is_file()
    # Nothing of Python in the C++ package.
    assert not [p for p in prefix.rglob("*") if p.suffix in (".py", ".so") and "_core" in p.name]


def test_wheel_holds_no_cpp_development_files():
    files = importlib.metadata.files("gearcore-nvh") or []
    dev = [
        str(f)
        for f in files
        if f.suffix in (".h", ".hpp", ".a", ".cmake") or "libgearcore" in f.name
    ]
    assert dev == []
    assert any(f.name.startswith("_core") for f in files)


def test_c_header_is_c89_clean(installed, tmp_path):
    prefix, _ = installed
    cc = _tool("cc") or _tool("gcc")
    assert cc, "no C compiler"
    src = tmp_path / "c89.c"
    src.write_text(
        '#include "gearcore/gearcore_c.h"\n'
        "int main(void) { gearcore_options o; (void)o;\n"
        "  return gearcore_api_version() == GEARCORE_C_API_VERSION ? 0 : 1; }\n"
    )
    _run(
        [
            cc,
            "-std=c89",
            "-pedantic-errors",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-fsyntax-only",
            f"-I{prefix / 'include'}",
            src,
        ]
    )


def _c_api(prefix: Path) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(prefix / "lib" / "libgearcore_c.so"))
    lib.gearcore_last_error.restype = ctypes.c_char_p
    lib.gearcore_model_create.argtypes = [ctypes.POINTER(ctypes.c_void_p)]
    lib.gearcore_model_free.argtypes = [ctypes.c_void_p]
    lib.gearcore_model_add_inertia.argtypes = [
        ctypes.c_void_p,
        ctypes.c_char_p,
        ctypes.c_double,
        ctypes.POINTER(ctypes.c_int),
    ]
    return lib


def test_c_api_error_paths_through_ctypes(installed):
    """Another language's FFI: codes and messages, never a crash (the full error-path
    matrix is in cpp/tests/test_c_api.cpp)."""
    prefix, _ = installed
    lib = _c_api(prefix)
    assert lib.gearcore_api_version() == 2
    assert lib.gearcore_model_create(None) == 1  # GEARCORE_ERROR_NULL_POINTER
    assert b"out is NULL" in lib.gearcore_last_error()
    model = ctypes.c_void_p()
    assert lib.gearcore_model_create(ctypes.byref(model)) == 0
    index = ctypes.c_int(-1)
    assert lib.gearcore_model_add_inertia(model, b"flywheel", -0.07, ctypes.byref(index)) == 3
    message = lib.gearcore_last_error().decode()
    assert "inertia" in message and "-0.07" in message
    assert index.value == -1
    assert lib.gearcore_model_add_inertia(model, b"flywheel", 0.07, ctypes.byref(index)) == 0
    assert index.value == 0
    fake = ctypes.c_void_p(ctypes.addressof(index))
    assert lib.gearcore_model_add_inertia(fake, b"x", 1.0, None) == 2  # BAD_HANDLE
    assert lib.gearcore_model_free(model) == 0
    assert lib.gearcore_model_free(model) == 2  # freed twice
    assert b"not a live gearcore_model" in lib.gearcore_last_error()
