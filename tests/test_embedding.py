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
import math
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
    assert lib.gearcore_api_version() == 4  # 4: geometric rack meshes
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


# A rack mesh through the installed C API (version 4), lumped and geometric, from a C89
# program: the gear
# rolling along a fixed rack with pitch deviations, a centre-distance step and a drift,
# its carrier pushed after it. Its numbers are written from Python's (repr round-trips a
# double exactly through a C literal), so the run must equal the Python binding's
# (gearcore._core.RackMeshSpec) bit for bit: one core behind both.
_RACK_C = """#include <stdio.h>
#include "gearcore/gearcore_c.h"

static int check(int status, const char* what) {
    if (status != GEARCORE_OK)
        fprintf(stderr, "%s: %s: %s\\n", what, gearcore_status_name(status), gearcore_last_error());
    return status;
}

int main(void) {
    const double knots[] = {KNOTS};
    const double stiffness[] = {STIFFNESS};
    gearcore_rack_pitch_deviation deviations[] = {DEVIATIONS};
    const double steps[] = {STEPS};
    const double drifts[] = {DRIFTS};
    gearcore_model* m = NULL;
    gearcore_rack_mesh g;
    gearcore_options o;
    gearcore_solution* sol = NULL;
    const double* force = NULL;
    const double* carrier = NULL;
    long n = 0, events = 0;
    if (check(gearcore_model_create(&m), "create") ||
        check(gearcore_model_add_inertia(m, "gear", 0.01, NULL), "inertia") ||
        check(gearcore_model_add_mass(m, "carrier", 20.0, NULL), "mass") ||
        check(gearcore_model_add_mass(m, "normal", 5.0, NULL), "mass") ||
        check(gearcore_model_prescribe(m, "gear", 0.0, GEAR_SPEED, 0, NULL), "prescribe") ||
        check(gearcore_model_set_speed(m, "carrier", CARRIER_SPEED, 0.0, 0.0), "set_speed") ||
        check(gearcore_model_set_initial(m, "carrier", 1, CARRIER_X0, 0, 0.0), "set_initial") ||
        check(gearcore_model_add_spring(m, "guide", "normal", NULL, 5e8, 2e3, 1.0, 1.0), "spring") ||
        check(gearcore_model_add_load(m, "push", "carrier", 2000.0, 0, NULL), "load") ||
        check(gearcore_rack_mesh_init(&g), "rack_mesh_init"))
        return 1;
    g.base_radius = BASE_RADIUS;
    g.pitch_radius = PITCH_RADIUS;
    g.teeth = TEETH;
    g.pressure_angle = PRESSURE_ANGLE;
    g.rack_pitch = RACK_PITCH;
    g.pitch_point_phase = PITCH_POINT_PHASE;
    g.face_width = FACE_WIDTH;
    g.n_segments = (int)(sizeof stiffness / sizeof stiffness[0] / 4);
    g.knots = knots;
    g.stiffness = stiffness;
    g.backlash = 1e-4;
    g.damping = 2e3;
    g.phase_offset = PHASE_OFFSET;
    g.rack_tooth = 2;
    g.n_pitch_deviations = (int)(sizeof deviations / sizeof deviations[0]);
    g.pitch_deviations = deviations;
    g.n_centre_steps = (int)(sizeof steps / sizeof steps[0] / 2);
    g.centre_steps = steps;
    g.n_centre_drifts = (int)(sizeof drifts / sizeof drifts[0] / 3);
    g.centre_drifts = drifts;
    g.carrier = "carrier";
    g.normal = "normal";
    g.geometric = GEOMETRIC;
    if (check(gearcore_model_add_rack_mesh(m, "mesh", "gear", &g), "add_rack_mesh") ||
        check(gearcore_options_init(&o), "options_init"))
        return 1;
    o.t_end = 0.2;
    o.dt = 1e-4;
    if (check(gearcore_simulate(m, &o, &sol), "simulate") ||
        check(gearcore_solution_num_samples(sol, &n), "num_samples") ||
        check(gearcore_solution_num_events(sol, &events), "num_events") ||
        check(gearcore_solution_force(sol, "mesh", &force), "force") ||
        check(gearcore_solution_signal(sol, "carrier", GEARCORE_POSITION, &carrier), "signal"))
        return 1;
    printf("samples %ld\\nevents %ld\\nforce %.17g\\ncarrier %.17g\\n", n, events, force[n - 1],
           carrier[n - 1]);
    gearcore_solution_free(sol);
    gearcore_model_free(m);
    return 0;
}
"""


@pytest.mark.parametrize("geometric", [False, True])
def test_c_program_builds_a_rack_mesh_as_the_python_binding(installed, tmp_path, geometric):
    from gearcore import gears

    prefix, _ = installed
    cc = _tool("cc") or _tool("gcc")
    assert cc, "no C compiler"
    deg = math.pi / 180
    gear = gears.Gear(19, 8e-3, 20 * deg, 0.03)
    rack = gears.Rack(8e-3, 20 * deg, 0.03)
    pair = gears.GearPair(gear, rack)
    prof = pair.rectangular_wave()
    r, alpha = gear.pitch_radius, pair.working_pressure_angle
    v, pitch = 0.5, rack.pitch
    offset = gears.rack_mesh_phase_offset(pair, 0.0, -1.5 * pitch, rack_tooth=2)
    x0 = (0.5e-4 + 2000.0 / (math.cos(alpha) * pair.mean_mesh_stiffness())) / math.cos(alpha)
    deviations = [(3, 2e-5), (2, 1e-5), (5, -6e-6)]
    steps = [(0.5 * pitch, 4e-6)]
    drifts = [(-pitch, 1.5 * pitch, -6e-6)]

    def c_list(values) -> str:
        return ", ".join(repr(float(x)) for x in values)

    numbers = {
        "KNOTS": c_list(prof.knots),
        "STIFFNESS": c_list(prof.stiffness.ravel()),
        "DEVIATIONS": ", ".join(f"{{{j}, {f!r}}}" for j, f in deviations),
        "STEPS": c_list(x for row in steps for x in row),
        "DRIFTS": c_list(x for row in drifts for x in row),
        "GEAR_SPEED": repr(-v / r),
        "CARRIER_SPEED": repr(v),
        "CARRIER_X0": repr(x0),
        "BASE_RADIUS": repr(gear.base_radius),
        "PITCH_RADIUS": repr(r),
        "TEETH": str(gear.teeth),
        "PRESSURE_ANGLE": repr(alpha),
        "RACK_PITCH": repr(pitch),
        "PITCH_POINT_PHASE": repr(pair.pitch_point_phase),
        "FACE_WIDTH": repr(pair.face_width),
        "PHASE_OFFSET": repr(offset),
        "GEOMETRIC": str(int(geometric)),
    }
    source = _RACK_C
    for key, value in numbers.items():
        source = source.replace(key, value)
    src, exe = tmp_path / "rack.c", tmp_path / "rack"
    src.write_text(source)
    lib = prefix / "lib"
    _run(
        [
            cc,
            "-std=c89",
            "-pedantic-errors",
            "-Wall",
            "-Wextra",
            "-Werror",
            f"-I{prefix / 'include'}",
            src,
            "-o",
            exe,
            f"-L{lib}",
            "-lgearcore_c",
            f"-Wl,-rpath,{lib}",
        ]
    )
    printed = dict(line.split() for line in _run([exe]).stdout.splitlines())

    m = gc.Model()
    m.add_inertia("gear", 0.01)
    m.add_mass("carrier", 20.0)
    m.add_mass("normal", 5.0)
    m.prescribe("gear", speed=-v / r)
    m.set_speed("carrier", v)
    m.set_initial("carrier", position=x0)
    m.add_spring("guide", "normal", stiffness=5e8, damping=2e3)
    m.add_load("push", "carrier", mean=2000.0)
    errors = gears.RackErrors(
        pitch, pitch_deviations=dict(deviations), centre_steps=steps, centre_drifts=drifts
    )
    m.add_rack_mesh(
        "mesh",
        "gear",
        pair=pair,
        carrier="carrier",
        normal="normal",
        backlash=1e-4,
        damping=2e3,
        phase_offset=offset,
        rack_tooth=2,
        errors=errors,
        geometric=geometric,
    )
    sol = gc.simulate(m, 0.2, 1e-4)
    assert int(printed["samples"]) == len(sol.t)
    # Lumped: the step and the pair entries are events. Geometric: a pair's start of
    # contact is its own surface, and the mesh stays in contact (no event listed).
    assert int(printed["events"]) == len(sol.events)
    assert (len(sol.events) > 0) != geometric
    assert float(printed["force"]) == sol.force("mesh")[-1]
    assert float(printed["carrier"]) == sol.position("carrier")[-1]
