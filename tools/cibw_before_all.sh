#!/usr/bin/env bash
# cibuildwheel's before-all on Linux and macOS (pyproject.toml [tool.cibuildwheel]; Windows
# runs its vcpkg command there directly, since its before-all is run by cmd.exe): Eigen and
# SUNDIALS >= 6 from the platform's package manager, then a check that CMake will find
# what cmake/gearcoreDependencies.cmake looks for. Stops with a message saying what to do
# when the package manager's SUNDIALS is missing or too old.
#
#   manylinux_2_28 (AlmaLinux 8)  dnf, from EPEL: eigen3-devel sundials-devel
#                                 (shared libraries: auditwheel repair grafts them in)
#   macOS                         Homebrew: eigen sundials (shared: delocate bundles them)
#
# GEARCORE_DEPS_FROM=source instead builds Eigen and a static SUNDIALS from their release
# tarballs into $GEARCORE_DEPS (then set GEARCORE_STATIC_SUNDIALS=ON and CMAKE_PREFIX_PATH
# to it). It refuses to build unless GEARCORE_SUNDIALS_SHA256 and GEARCORE_EIGEN_SHA256
# are set to hashes checked against the projects' release pages (none could be recorded
# from the machine this was written on, which reaches only PyPI and Debian).
#
# Not run on that machine either (no manylinux container, macOS or Windows there): the
# first CI run of cibuildwheel is its test. README "Install" says what was tested where.
set -euo pipefail

fail() {
  printf 'cibw_before_all: %s\n' "$*" >&2
  exit 1
}

# The major version of the SUNDIALS whose sundials_config.h is under $1/include.
sundials_major() {
  local header="$1/include/sundials/sundials_config.h"
  [ -f "$header" ] || fail "no $header: SUNDIALS' headers were not installed"
  sed -n 's/^#define SUNDIALS_VERSION_MAJOR \([0-9]*\).*/\1/p' "$header"
}

check_sundials() {
  local prefix=$1 major
  major=$(sundials_major "$prefix")
  [ -n "$major" ] || fail "cannot read SUNDIALS_VERSION_MAJOR from $prefix/include/sundials/sundials_config.h"
  if [ "$major" -lt 6 ]; then
    fail "the package manager's SUNDIALS is version $major; gearcore needs >= 6 (SUNContext).
Build it from source instead: set GEARCORE_DEPS_FROM=source, GEARCORE_DEPS=<prefix>,
GEARCORE_SUNDIALS_SHA256 and GEARCORE_EIGEN_SHA256 (see the head of $0), and in
[tool.cibuildwheel.linux] environment CMAKE_PREFIX_PATH=<prefix> and
SKBUILD_CMAKE_DEFINE=GEARCORE_STATIC_SUNDIALS=ON."
  fi
  local config
  config=$(find "$prefix"/lib*/cmake "$prefix"/lib/*/cmake -name SUNDIALSConfig.cmake 2>/dev/null | head -1 || true)
  [ -n "$config" ] || fail "SUNDIALS $major is installed under $prefix, but without its CMake package (SUNDIALSConfig.cmake)"
  echo "cibw_before_all: SUNDIALS $major ($config)"
}

check_eigen() {
  local prefix=$1 config
  config=$(find "$prefix"/share "$prefix"/lib*/cmake -name Eigen3Config.cmake 2>/dev/null | head -1 || true)
  [ -n "$config" ] || fail "Eigen is not installed under $prefix with its CMake package (Eigen3Config.cmake)"
  echo "cibw_before_all: Eigen ($config)"
}

from_packages() {
  case "$(uname -s)" in
    Linux)
      command -v dnf >/dev/null || fail "no dnf: expected a manylinux_2_28 (AlmaLinux 8) image"
      # EPEL holds SUNDIALS; some of its dependencies (SuiteSparse) are in PowerTools.
      dnf install -y epel-release dnf-plugins-core
      dnf config-manager --set-enabled powertools || dnf config-manager --set-enabled crb || true
      dnf install -y eigen3-devel sundials-devel
      check_eigen /usr
      check_sundials /usr
      ;;
    Darwin)
      command -v brew >/dev/null || fail "no Homebrew"
      brew install eigen sundials
      local prefix
      prefix=$(brew --prefix)
      check_eigen "$prefix"
      check_sundials "$prefix"
      ;;
    *)
      fail "$(uname -s): Windows runs vcpkg from pyproject.toml [tool.cibuildwheel.windows]"
      ;;
  esac
}

sha256_of() {
  if command -v sha256sum >/dev/null; then sha256sum "$1" | cut -d' ' -f1; else shasum -a 256 "$1" | cut -d' ' -f1; fi
}

# fetch NAME URL LOCAL_OVERRIDE EXPECTED_SHA256 -> path of the verified tarball
fetch() {
  local name=$1 url=$2 local_file=$3 want=$4 file
  [ -n "$want" ] || fail "no SHA-256 for ${name}: set GEARCORE_$(echo "$name" | tr a-z A-Z)_SHA256 to the hash of $(basename "$url") from its release page (see the head of this script)"
  if [ -n "$local_file" ]; then
    file=$local_file
  else
    file="$work/$(basename "$url")"
    curl -fsSL --retry 3 -o "$file" "$url" || fail "download of $url failed"
  fi
  local got
  got=$(sha256_of "$file")
  [ "$got" = "$want" ] || fail "$file: SHA-256 $got, expected $want"
  printf '%s\n' "$file"
}

# Eigen and a static, position-independent SUNDIALS (CVODE and what it needs only) from
# their release tarballs into $GEARCORE_DEPS.
from_source() {
  local sundials_version="${GEARCORE_SUNDIALS_VERSION:-6.7.0}"
  local eigen_version="${GEARCORE_EIGEN_VERSION:-3.4.0}"
  local sundials_url="https://github.com/LLNL/sundials/releases/download/v${sundials_version}/sundials-${sundials_version}.tar.gz"
  local eigen_url="https://gitlab.com/libeigen/eigen/-/archive/${eigen_version}/eigen-${eigen_version}.tar.gz"
  local prefix="${GEARCORE_DEPS:?GEARCORE_DEPS (the install prefix) must be set with GEARCORE_DEPS_FROM=source}"
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  local generator=() osx=()
  command -v ninja >/dev/null && generator=(-G Ninja)
  # One before-all for both macOS architectures: universal static libraries.
  [ "$(uname -s)" = "Darwin" ] && osx=(-DCMAKE_OSX_ARCHITECTURES="x86_64;arm64"
    -DCMAKE_OSX_DEPLOYMENT_TARGET="${MACOSX_DEPLOYMENT_TARGET:-11.0}")

  local eigen sundials
  eigen=$(fetch eigen "$eigen_url" "${GEARCORE_EIGEN_TARBALL:-}" "${GEARCORE_EIGEN_SHA256:-}")
  mkdir -p "$work/eigen" && tar -xf "$eigen" -C "$work/eigen" --strip-components=1
  # Header-only: configure and install the headers and Eigen3Config.cmake, nothing built.
  cmake -S "$work/eigen" -B "$work/eigen-build" "${generator[@]}" -DCMAKE_INSTALL_PREFIX="$prefix" \
    -DBUILD_TESTING=OFF -DEIGEN_BUILD_DOC=OFF -DEIGEN_BUILD_PKGCONFIG=OFF >/dev/null
  cmake --install "$work/eigen-build" >/dev/null

  sundials=$(fetch sundials "$sundials_url" "${GEARCORE_SUNDIALS_TARBALL:-}" "${GEARCORE_SUNDIALS_SHA256:-}")
  mkdir -p "$work/sundials" && tar -xf "$sundials" -C "$work/sundials" --strip-components=1
  cmake -S "$work/sundials" -B "$work/sundials-build" "${generator[@]}" "${osx[@]}" \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib \
    -DBUILD_SHARED_LIBS=OFF -DBUILD_STATIC_LIBS=ON -DCMAKE_POSITION_INDEPENDENT_CODE=ON \
    -DBUILD_ARKODE=OFF -DBUILD_CVODES=OFF -DBUILD_IDA=OFF -DBUILD_IDAS=OFF -DBUILD_KINSOL=OFF \
    -DBUILD_CVODE=ON -DEXAMPLES_ENABLE_C=OFF -DEXAMPLES_INSTALL=OFF -DBUILD_FORTRAN_MODULE_INTERFACE=OFF
  cmake --build "$work/sundials-build" --parallel
  cmake --install "$work/sundials-build"
  check_eigen "$prefix"
  check_sundials "$prefix"
}

case "${GEARCORE_DEPS_FROM:-packages}" in
  packages) from_packages ;;
  source) from_source ;;
  # Only the checks, of what is installed under GEARCORE_DEPS (default /usr): what
  # tests/test_packaging.py runs on Debian, where this script cannot install anything.
  check)
    check_eigen "${GEARCORE_DEPS:-/usr}"
    check_sundials "${GEARCORE_DEPS:-/usr}"
    ;;
  *) fail "GEARCORE_DEPS_FROM=${GEARCORE_DEPS_FROM}: expected packages, source or check" ;;
esac
