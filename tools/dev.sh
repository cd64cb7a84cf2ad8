#!/usr/bin/env bash
# gearcore developer entry point. Works as root on a fresh Debian 12 machine:
#   bash tools/dev.sh demo [OUT]   simulate the demo driveline, write PNG + CSV into OUT
#   bash tools/dev.sh test         build, run the C++ tests (ctest) and the Python tests
#   bash tools/dev.sh bench        run the benchmarks in bench/ (JSON into bench/results/)
#   bash tools/dev.sh sanitize     the C++ tests under AddressSanitizer (with leak
#                                  checks) + UndefinedBehaviorSanitizer, in build/asan
#   bash tools/dev.sh lint         ruff (lint + format), clang-format, codespell, mypy:
#                                  the hooks of .pre-commit-config.yaml, run over the tree
#   bash tools/dev.sh typecheck    mypy alone (pyproject.toml [tool.mypy]; no build)
#   bash tools/dev.sh wheel        the self-contained manylinux wheel into dist/
#   bash tools/dev.sh wheel-check  that wheel in a bare Debian 12 chroot (debootstrap):
#                                  the README tour and `gearcore study clutch`
#   bash tools/dev.sh sdist        the sdist into dist/, checked, and a wheel built from it
#   bash tools/dev.sh mindeps      the tests against the declared minimum dependency versions
# Each command installs what it needs (Debian packages, a virtual environment in .venv,
# the build in build/dev, reused by pip, ctest, the wheel and later runs).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

APT_PACKAGES=(g++ make cmake ninja-build python3-dev python3-venv libeigen3-dev
              libsundials-dev doctest-dev)
PY_BUILD=("scikit-build-core>=0.11" "pybind11>=2.11,<4" "cmake>=3.21" "ninja")
PY_RUNTIME=("numpy>=1.23.2" "scipy>=1.9.2" "pandas>=1.5" "matplotlib>=3.6" "tqdm>=4.60")
PY_TEST=("pytest>=7" "hypothesis>=6.80" "pytest-benchmark>=4" "dask[distributed]")
# The benchmarks' performance anchor (bench/peer_numba.py), for `bench` only: not a runtime
# or test dependency. numbalsoda ships an sdist only (built here with the g++ above).
PY_BENCH=("numba>=0.59" "numbalsoda>=0.3.4")
# Pinned exactly: another formatter version formats differently and CI would flip; mypy
# also serves tests/test_typing.py (stubtest).
PY_LINT=("ruff==0.17.8" "clang-format==23.1.5" "codespell==2.4.3" "mypy==2.5.0" "pre-commit>=3")
VENV=.venv
BUILD_DIR=build/dev

log() { printf '[dev] %s\n' "$*" >&2; }
# wheel, wheel-check, sdist, mindeps (tools/packaging.sh).
source tools/packaging.sh

ensure_apt() {
  local missing=()
  for p in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    log "installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
}

ensure_venv() {
  if [ ! -x "$VENV/bin/python" ]; then
    log "creating $VENV"
    python3 -m venv "$VENV"
  fi
  if [ ! -f "$VENV/.deps-ok" ] || [ pyproject.toml -nt "$VENV/.deps-ok" ] || [ tools/dev.sh -nt "$VENV/.deps-ok" ]; then
    log "installing Python packages into $VENV"
    "$VENV/bin/python" -m pip install -q --upgrade pip
    "$VENV/bin/python" -m pip install -q "${PY_BUILD[@]}" "${PY_RUNTIME[@]}" "${PY_TEST[@]}" \
      "${PY_LINT[@]}"
    touch "$VENV/.deps-ok"
  fi
}

build() {
  ensure_apt
  ensure_venv
  local werror=OFF
  [ "${CI:-}" = "true" ] && werror=ON
  log "building gearcore (build dir $BUILD_DIR, -Werror $werror)"
  # No build isolation: the same compilers, pybind11 and cmake every time, so the build
  # directory is reused incrementally by pip, ctest, the wheel and the next run. Its own
  # build-dir: pyproject.toml sets none (a user's `pip install .` builds in a temporary
  # folder).
  BUILD_ARGS=(-C build-dir="$BUILD_DIR" -C cmake.define.GEARCORE_TESTS=ON
              -C cmake.define.GEARCORE_WERROR="$werror")
  "$VENV/bin/python" -m pip install -q --no-build-isolation --no-deps "${BUILD_ARGS[@]}" .
}

cmd="${1:-}"
shift || true
case "$cmd" in
  demo)
    build
    out="${1:-out/demo}"
    "$VENV/bin/python" -m gearcore demo --out "$out"
    ;;
  test)
    # The wheel too, from the same build (seconds: nothing recompiles): the packaging
    # tests check the artefact users install.
    wheel
    log "C++ tests"
    "$VENV/bin/ctest" --test-dir "$BUILD_DIR" --output-on-failure 2>/dev/null \
      || ctest --test-dir "$BUILD_DIR" --output-on-failure
    log "Python tests"
    # tests/test_embedding.py installs the C++ core from this build directory.
    GEARCORE_BUILD_DIR="$PWD/$BUILD_DIR" MPLBACKEND=Agg "$VENV/bin/python" -m pytest -q "$@"
    ;;
  bench)
    build
    "$VENV/bin/python" -c "import numba, numbalsoda" 2>/dev/null \
      || { log "installing the bench dependencies: ${PY_BENCH[*]}"
           "$VENV/bin/python" -m pip install -q "${PY_BENCH[@]}"; }
    # bench/conftest.py writes bench/results/measurements.json (every figure with its
    # baseline); pytest-benchmark its own tables (bench_overhead).
    MPLBACKEND=Agg "$VENV/bin/python" -m pytest bench -q \
      --benchmark-json=bench/results/pytest-benchmark.json "$@"
    ;;
  lint)
    ensure_venv
    export PATH="$PWD/$VENV/bin:$PATH"
    log "ruff check, ruff format --check, clang-format, codespell, mypy"
    ruff check python tests bench examples tools
    ruff format --check python tests bench examples tools
    # Every C and C++ file git tracks, as the pre-commit hook sees them.
    git ls-files -z '*.cpp' '*.hpp' '*.h' '*.c' | xargs -0 clang-format --dry-run -Werror
    codespell --toml pyproject.toml python tests bench examples cpp docs tools .ci README.md \
      RELIABILITY.md CHANGELOG.md CITATION.cff environment.yml licenses
    mypy
    ;;
  sanitize)
    ensure_apt
    ensure_venv  # for its cmake and ninja
    log "C++ tests under ASan + UBSan (CMakePresets.json: asan, build dir build/asan)"
    # The preset holds the flags; the venv's cmake and ninja (PATH) run it.
    PATH="$PWD/$VENV/bin:$PATH" cmake --preset asan >/dev/null
    PATH="$PWD/$VENV/bin:$PATH" cmake --build --preset asan
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      build/asan/gearcore_cpp_tests
    ;;
  typecheck)
    # No build: the compiled module's types come from python/gearcore/_core.pyi.
    ensure_apt
    ensure_venv
    log "mypy (configuration: pyproject.toml [tool.mypy])"
    "$VENV/bin/python" -m mypy "$@"
    ;;
  wheel)
    wheel
    ;;
  wheel-check)
    wheel_check
    ;;
  sdist)
    sdist
    ;;
  mindeps)
    mindeps "$@"
    ;;
  *)
    sed -n '2,17p' "$0"
    exit 2
    ;;
esac
