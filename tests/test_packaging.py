"""What pyproject.toml and CMakeLists.txt declare is what the package is (issue #27).

One version source (``python/gearcore/_version.py``) seen identically by the installed
metadata, the C library and the citation file; the C library's soname is its C API
version; ``requires-python`` admits the running interpreter and every third-party import
of the package is a declared dependency; CMake names the package to install when a
dependency is missing; the sdist holds the sources and nothing built; a wheel in
``dist/`` (``bash tools/dev.sh wheel``) is self-contained.
"""

from __future__ import annotations

import ast
import ctypes
import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest
import tomllib

import gearcore

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
PACKAGE = ROOT / "python" / "gearcore"
VENV_BIN = Path(sys.executable).parent


def _c_api_version() -> int:
    header = (ROOT / "cpp" / "include" / "gearcore" / "gearcore_c.h").read_text()
    m = re.search(r"^#define GEARCORE_C_API_VERSION (\d+)", header, re.MULTILINE)
    assert m, "gearcore_c.h defines no GEARCORE_C_API_VERSION"
    return int(m.group(1))


def _tool(name: str) -> str | None:
    return shutil.which(name, path=f"{VENV_BIN}{os.pathsep}{os.environ.get('PATH', '')}")


# -- one version ---------------------------------------------------------------------


def test_installed_metadata_has_the_package_version():
    assert gearcore.__version__ == importlib.metadata.version("gearcore-nvh")


def test_the_version_is_written_once():
    project = PYPROJECT["project"]
    assert "version" not in project and "version" in project["dynamic"]
    provider = PYPROJECT["tool"]["scikit-build"]["metadata"]["version"]
    assert provider["input"] == "python/gearcore/_version.py"
    # CMake reads the same file: no literal version in project().
    cmake = (ROOT / "CMakeLists.txt").read_text()
    assert re.search(r"project\(gearcore VERSION \$\{GEARCORE_VERSION\}", cmake)
    assert gearcore.__version__ not in cmake
    # The citation file cannot read it, so it is compared.
    cff = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    m = re.search(r"^version: (\S+)$", cff, re.MULTILINE)
    assert m and m.group(1) == gearcore.__version__, "CITATION.cff: update its version"


def _c_library() -> Path:
    build = Path(os.environ.get("GEARCORE_BUILD_DIR", ROOT / "build" / "dev"))
    link = build / "libgearcore_c.so"
    if link.is_symlink():  # the linker name points at the current soname (a reused
        return link.resolve()  # build folder may hold older ones)
    found = sorted(build.glob("libgearcore_c.so.*")) or sorted(build.glob("libgearcore_c.*.dylib"))
    assert found, f"no libgearcore_c in {build} (bash tools/dev.sh test builds it)"
    return found[0]


def test_c_library_soname_and_versions_agree():
    lib = _c_library()
    api = _c_api_version()
    # libgearcore_c.so.N: N is the C API version (the rule is in CMakeLists.txt).
    assert lib.name == f"libgearcore_c.so.{api}", lib.name
    c = ctypes.CDLL(str(lib))
    c.gearcore_version.restype = ctypes.c_char_p
    assert c.gearcore_version().decode() == gearcore.__version__
    assert c.gearcore_api_version() == api


# -- declared Python support and dependencies ----------------------------------------


def _minimum_python() -> tuple[int, int]:
    spec = PYPROJECT["project"]["requires-python"]
    m = re.fullmatch(r">=\s*(\d+)\.(\d+)", spec)
    assert m, f"requires-python {spec!r}: expected the form '>=X.Y'"
    return int(m.group(1)), int(m.group(2))


def test_requires_python_admits_this_interpreter_and_agrees_with_the_tools():
    minimum = _minimum_python()
    assert sys.version_info[:2] >= minimum
    # Nothing may need more than the declared minimum: tomllib came with 3.11.
    assert minimum >= (3, 11), "modelfile.py imports tomllib (3.11)"
    assert PYPROJECT["tool"]["mypy"]["python_version"] == "{}.{}".format(*minimum)
    listed = {
        tuple(int(x) for x in c.rsplit(":: ", 1)[1].split("."))
        for c in PYPROJECT["project"]["classifiers"]
        if re.fullmatch(r"Programming Language :: Python :: 3\.\d+", c)
    }
    assert listed and min(listed) == minimum
    cmake = (ROOT / "CMakeLists.txt").read_text()
    assert "find_package(Python {}.{} ".format(*minimum) in cmake


def _third_party_imports() -> dict[str, set[str]]:
    """{top-level module: {'required' or 'optional'}} over every module of the package.

    An import at module level is required; one inside a function or a ``try`` is optional
    (the code runs without it, or only a feature needs it).
    """
    found: dict[str, set[str]] = {}

    def visit(node: ast.AST, optional: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = optional or isinstance(
                child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Try, ast.If)
            )
            names: list[str] = []
            if isinstance(child, ast.Import):
                names = [a.name for a in child.names]
            elif isinstance(child, ast.ImportFrom) and child.level == 0 and child.module:
                names = [child.module]
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top != "gearcore":
                    found.setdefault(top, set()).add("optional" if optional else "required")
            visit(child, inner)

    for path in PACKAGE.rglob("*.py"):
        visit(ast.parse(path.read_text(encoding="utf-8")), False)
    return found


def _requirement_name(req: str) -> str:
    return re.split(r"[\s<>=!~\[;]", req, maxsplit=1)[0].lower().replace("_", "-")


def test_every_import_is_a_declared_dependency():
    project = PYPROJECT["project"]
    required = {_requirement_name(r) for r in project["dependencies"]}
    extras = {_requirement_name(r) for rs in project["optional-dependencies"].values() for r in rs}
    # Optional modules the code probes for and falls back without (cli._has_tabulate).
    probed = {"tabulate"}
    imports = _third_party_imports()
    assert {"numpy", "scipy", "pandas", "matplotlib", "tqdm"} <= imports.keys()
    dists = importlib.metadata.packages_distributions()
    for module, kinds in sorted(imports.items()):
        names = {d.lower().replace("_", "-") for d in dists.get(module, [module])}
        if "required" in kinds:
            assert names & required, f"{module} is imported at module level but not in dependencies"
        else:
            assert names & (required | extras) or module in probed, (
                f"{module} is imported but declared nowhere (dependencies or an extra)"
            )


# -- CMake: a missing dependency names its package -----------------------------------


@pytest.mark.parametrize("package", ["Eigen3", "SUNDIALS"])
def test_cmake_names_the_package_to_install(tmp_path, package):
    cmake = _tool("cmake")
    assert cmake, "cmake not found (tools/dev.sh installs it into .venv)"
    run = subprocess.run(
        [
            cmake,
            "-S",
            str(ROOT),
            "-B",
            str(tmp_path / "build"),
            "-DGEARCORE_PYTHON=OFF",
            f"-DCMAKE_DISABLE_FIND_PACKAGE_{package}=ON",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode != 0
    text = " ".join(run.stderr.split())  # CMake wraps long messages
    wanted = "Eigen >= 3.3" if package == "Eigen3" else "SUNDIALS >= 6"
    assert f"gearcore needs {wanted}" in text, run.stderr
    for hint in (
        "apt-get install libeigen3-dev libsundials-dev",
        "dnf install eigen3-devel sundials-devel",
        "brew install eigen sundials",
        "conda install -c conda-forge eigen sundials",
        "CMAKE_PREFIX_PATH",
    ):
        assert hint in text, f"{hint!r} missing from:\n{run.stderr}"


# -- the sdist -----------------------------------------------------------------------


def test_sdist_holds_the_sources_and_nothing_built(tmp_path, monkeypatch):
    build_sdist = pytest.importorskip("scikit_build_core.build").build_sdist
    monkeypatch.chdir(ROOT)
    # Things a developer's tree may hold that must never ship.
    strays = [
        ROOT / d / f"stray{ext}" for d, ext in (("build", ".o"), ("out", ".png"), ("dist", ".whl"))
    ]
    made = [p for p in strays if not p.exists()]
    new_dirs = [p.parent for p in made if not p.parent.exists()]
    for p in made:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b"x")
    try:
        name = build_sdist(str(tmp_path))
    finally:
        for p in made:
            p.unlink()
        for d in new_dirs:
            d.rmdir()
    with tarfile.open(tmp_path / name) as tar:
        top = f"gearcore_nvh-{gearcore.__version__}/"
        files = {m.name.removeprefix(top) for m in tar.getmembers() if m.isfile()}
    for needed in (
        "pyproject.toml",
        "CMakeLists.txt",
        "README.md",
        "LICENSE",
        "CHANGELOG.md",
        "CITATION.cff",
        "PKG-INFO",
        "cmake/gearcoreVersion.cmake",
        "cmake/gearcoreDependencies.cmake",
        "cmake/gearcoreConfig.cmake.in",
        "cpp/include/gearcore/gearcore_c.h",
        "cpp/src/cvode_solver.cpp",
        "cpp/bindings/module.cpp",
        "python/gearcore/__init__.py",
        "python/gearcore/_version.py",
        "python/gearcore/_core.pyi",
        "python/gearcore/py.typed",
        "bench/floor/rattle_floor.cpp",  # CMakeLists.txt names it (GEARCORE_TESTS)
    ):
        assert needed in files, f"sdist lacks {needed}"
    # Every C++ source CMakeLists.txt names is there, or the sdist cannot build.
    cmake = (ROOT / "CMakeLists.txt").read_text()
    for src in re.findall(r"\b((?:cpp|bench)/[\w/]+\.cpp)\b", cmake):
        assert src in files, f"sdist lacks {src} (named in CMakeLists.txt)"
    for path in files:
        first = path.split("/")[0]
        assert first not in {"build", ".venv", "out", "dist", ".git"}, path
        assert not path.endswith((".so", ".o", ".pyc", ".whl")), path
        assert "__pycache__" not in path, path


# -- a built wheel (bash tools/dev.sh wheel) -----------------------------------------


def _wheel() -> Path:
    wheels = sorted((ROOT / "dist").glob(f"gearcore_nvh-{gearcore.__version__}-*.whl"))
    assert wheels, "no wheel in dist/ (bash tools/dev.sh test and tools/dev.sh wheel build it)"
    return wheels[-1]


def test_wheel_is_self_contained(tmp_path):
    wheel = _wheel()
    # A manylinux tag, set from what auditwheel found (tools/dev.sh wheel).
    assert re.search(r"-cp3\d+-cp3\d+-manylinux_2_\d+_(x86_64|aarch64)\.whl$", wheel.name)
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        metadata = z.read(f"gearcore_nvh-{gearcore.__version__}.dist-info/METADATA").decode()
        modules = [n for n in names if re.fullmatch(r"gearcore/_core\..*\.so", n)]
        assert len(modules) == 1, names
        z.extract(modules[0], tmp_path)
    assert f"Requires-Python: >={'.'.join(map(str, _minimum_python()))}" in metadata
    # gearcore's MIT and the licenses of what is compiled in (licenses/README.md).
    assert "License-Expression: MIT AND BSD-3-Clause AND MPL-2.0" in metadata
    for lic in (
        "LICENSE",
        "licenses/SUNDIALS-LICENSE.txt",
        "licenses/Eigen-MPL-2.0.txt",
        "licenses/pybind11-LICENSE.txt",
    ):
        assert any(n.endswith(f".dist-info/licenses/{lic}") for n in names), lic
    assert not [n for n in names if "libsundials" in n], "SUNDIALS should be linked in, not bundled"
    readelf = shutil.which("readelf")
    if readelf:
        dynamic = subprocess.run(
            [readelf, "-d", str(tmp_path / modules[0])], capture_output=True, text=True
        ).stdout
        needed = re.findall(r"\(NEEDED\).*\[(.+?)\]", dynamic)
        assert needed and not [n for n in needed if "sundials" in n], needed


# -- the files that repeat what pyproject.toml declares ------------------------------


def _dev_sh_array(name: str) -> list[str]:
    text = (ROOT / "tools" / "dev.sh").read_text()
    m = re.search(rf"^{name}=\((.*?)\)", text, re.MULTILINE | re.DOTALL)
    assert m, f"tools/dev.sh defines no {name}"
    return re.findall(r'"([^"]+)"', m.group(1))


def test_dev_environment_and_conda_file_declare_the_same_minimums():
    declared = PYPROJECT["project"]["dependencies"]
    assert _dev_sh_array("PY_RUNTIME") == declared
    assert _dev_sh_array("PY_BUILD")[:2] == PYPROJECT["build-system"]["requires"]
    conda = (ROOT / "environment.yml").read_text()
    # matplotlib-base: conda-forge's matplotlib without a GUI toolkit.
    for req in declared:
        m = re.fullmatch(r"([\w-]+)>=([\d.]+)", req)
        assert m, f"{req}: expected the form 'name>=X.Y'"
        name, low = m.groups()
        name = {"matplotlib": "matplotlib-base"}.get(name, name)
        assert f"  - {name}>={low}\n" in conda, f"environment.yml: {name}>={low}"
    assert "  - python>={}.{}\n".format(*_minimum_python()) in conda


def test_cibuildwheel_configuration_names_files_that_exist():
    cibw = PYPROJECT["tool"]["cibuildwheel"]
    commands = [cibw["test-command"]] + [
        cibw[p]["before-all"] for p in ("linux", "macos", "windows") if "before-all" in cibw[p]
    ]
    for command in commands:
        for path in re.findall(r"\{project\}/(\S+)", command):
            assert (ROOT / path).is_file(), f"[tool.cibuildwheel]: {path} does not exist"
    # Every platform cibuildwheel builds for, and only the Pythons requires-python admits.
    assert {"linux", "macos", "windows"} <= cibw.keys()
    minimum = "cp{}{}".format(*_minimum_python())
    assert cibw["build"][0] == f"{minimum}-*"


def test_before_all_checks_accept_this_machines_packages():
    # tools/cibw_before_all.sh's checks (SUNDIALS >= 6 with its CMake package, Eigen's
    # CMake package), run against the Debian packages the dev environment installs.
    assert Path("/usr/include/sundials/sundials_config.h").exists(), (
        "SUNDIALS' headers are not under /usr (tools/dev.sh installs libsundials-dev)"
    )
    env = {**os.environ, "GEARCORE_DEPS_FROM": "check", "GEARCORE_DEPS": "/usr"}
    run = subprocess.run(
        ["bash", str(ROOT / "tools" / "cibw_before_all.sh")],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    assert "SUNDIALS 6" in run.stdout or "SUNDIALS 7" in run.stdout, run.stdout
    env["GEARCORE_DEPS"] = str(ROOT / "no-such-prefix")
    run = subprocess.run(
        ["bash", str(ROOT / "tools" / "cibw_before_all.sh")],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode != 0 and "Eigen is not installed" in run.stderr, run.stderr


def test_readme_install_section_keeps_the_quick_start():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    install = readme.split("## Install\n", 1)[1].split("\n## ", 1)[0]
    for needed in ("environment.yml", "GEARCORE_STATIC_SUNDIALS", "libsundials-dev"):
        assert needed in install, needed
    assert "bash tools/dev.sh demo out/demo" in readme and "bash tools/dev.sh test " in readme


def test_cmake_presets_configure_the_documented_builds():
    # CMakePresets.json: dev, asan (what `tools/dev.sh sanitize` runs) and tidy; none of
    # them may share build/dev, the Python build's directory (its cache would lose
    # GEARCORE_PYTHON).
    import json

    presets = json.loads((ROOT / "CMakePresets.json").read_text(encoding="utf-8"))
    configure = {p["name"]: p for p in presets["configurePresets"]}
    assert {"dev", "asan", "tidy"} <= set(configure)
    base = configure["base"]
    for name in ("dev", "asan", "tidy"):
        directory = configure[name].get("binaryDir", base["binaryDir"])
        assert directory.replace("${presetName}", name) != "${sourceDir}/build/dev", name
    assert "-fsanitize=address,undefined" in configure["asan"]["cacheVariables"]["CMAKE_CXX_FLAGS"]
    assert "--preset asan" in (ROOT / "tools" / "dev.sh").read_text(encoding="utf-8")
    # Debian's cmake (tools/dev.sh installs it) or the venv's.
    cmake = shutil.which("cmake") or str(Path(sys.executable).with_name("cmake"))
    listed = subprocess.run(
        [cmake, "--list-presets"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout
    for name in ("dev", "asan", "tidy"):
        assert f'"{name}"' in listed
