# Packaging sessions of tools/dev.sh (sourced by it; uses its VENV, BUILD_DIR, build,
# ensure_apt, ensure_venv, log):
#   wheel        the self-contained Linux wheel into dist/ (SUNDIALS linked statically,
#                tagged with the manylinux policy auditwheel finds)
#   wheel-check  that wheel installed and run in a bare Debian 12 chroot (debootstrap):
#                no compiler, Eigen or SUNDIALS; the README tour and `gearcore study clutch`
#   sdist        the sdist into dist/, its file list checked, a wheel built from it
#   mindeps      the test suite against the declared minimum versions of the dependencies
# .ci/run runs mindeps (about 3 min after `test`: the build is reused). wheel and sdist
# are not in it (sdist rebuilds everything from scratch), nor wheel-check (a debootstrap
# of a few minutes, root and the Debian mirror; run it before a release).

PY_PACKAGING=("auditwheel>=6" "patchelf>=0.17" "build>=1")
DIST=dist
CHROOT="${GEARCORE_CHROOT:-/var/tmp/gearcore-bookworm}"
DEBIAN_MIRROR="${GEARCORE_DEBIAN_MIRROR:-http://deb.debian.org/debian}"

ensure_packaging_tools() {
  if [ ! -x "$VENV/bin/auditwheel" ] || [ ! -x "$VENV/bin/pyproject-build" ]; then
    log "installing ${PY_PACKAGING[*]} into $VENV"
    "$VENV/bin/python" -m pip install -q "${PY_PACKAGING[@]}"
  fi
}

# The raw wheel is built from the developer build directory with the same settings as
# `build`, so after `tools/dev.sh test` nothing is recompiled: the extension module in
# the wheel is the one the tests ran against.
wheel() {
  build
  ensure_packaging_tools
  local raw=build/wheel-raw
  rm -rf "$raw"
  mkdir -p "$DIST"
  log "building the wheel (build dir $BUILD_DIR)"
  "$VENV/bin/python" -m pip wheel -q --no-build-isolation --no-deps -w "$raw" \
    "${BUILD_ARGS[@]}" .
  local whl
  whl=$(ls "$raw"/gearcore_nvh-*.whl)
  # auditwheel show names the most compatible policy the wheel's symbol versions and
  # libraries allow; the wheel is retagged with exactly that (repair would also graft
  # any non-system library in, but with SUNDIALS static there is none to graft: checked
  # by tests/test_packaging.py::test_wheel_is_self_contained).
  local show policy
  show=$("$VENV/bin/auditwheel" show "$whl")
  printf '%s\n' "$show" >&2
  policy=$(printf '%s\n' "$show" | grep -o -m1 '"manylinux_[0-9]*_[0-9]*_[a-z0-9_]*"' | tr -d '"')
  if [ -z "$policy" ]; then
    log "auditwheel found no manylinux policy the wheel meets (output above)"
    return 1
  fi
  rm -f "$DIST"/gearcore_nvh-*.whl
  # patchelf (from PyPI, in the venv) must be on PATH for auditwheel.
  PATH="$PWD/$VENV/bin:$PATH" "$VENV/bin/auditwheel" repair --plat "$policy" --only-plat -w "$DIST" "$whl"
  ls -l "$DIST"/gearcore_nvh-*.whl >&2
  log "wheel: $(ls "$DIST"/gearcore_nvh-*.whl) (policy $policy)"
}

# A minimal Debian 12 (debootstrap --variant=minbase: no compiler, no Eigen, no
# SUNDIALS), kept in $CHROOT between runs; python3 and python3-venv are all it gets.
ensure_chroot() {
  if [ ! -x "$CHROOT/usr/bin/python3" ]; then
    if ! command -v debootstrap >/dev/null; then
      apt-get update -q
      DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends debootstrap
    fi
    log "debootstrap bookworm into $CHROOT (from $DEBIAN_MIRROR)"
    # A run stopped half-way may have left the host's /dev and /proc mounted in there:
    # never delete through them.
    unmount_chroot
    rm -rf --one-file-system "$CHROOT"
    debootstrap --variant=minbase bookworm "$CHROOT" "$DEBIAN_MIRROR" >&2
    cp /etc/resolv.conf "$CHROOT/etc/resolv.conf"
    chroot "$CHROOT" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
      --no-install-recommends python3 python3-venv ca-certificates >&2
  fi
  cp /etc/resolv.conf "$CHROOT/etc/resolv.conf"
}

unmount_chroot() {
  local m
  for m in dev proc; do
    if mountpoint -q "$CHROOT/$m"; then umount "$CHROOT/$m"; fi
  done
}

# Runs a command in the chroot with /proc and /dev mounted, unmounting them afterwards
# (also when it fails or is interrupted). Its environment is empty but for the basics
# and PIP_CERT: pip there trusts the CA bundle the host's pip trusts (copied in).
in_chroot() {
  mountpoint -q "$CHROOT/proc" || mount -t proc proc "$CHROOT/proc"
  mountpoint -q "$CHROOT/dev" || mount --bind /dev "$CHROOT/dev"
  trap unmount_chroot EXIT INT TERM
  local rc=0
  chroot "$CHROOT" env -i HOME=/root PATH=/usr/local/bin:/usr/bin:/bin LANG=C.UTF-8 \
    MPLBACKEND=Agg PIP_CERT=/opt/check/ca-certificates.crt "$@" || rc=$?
  unmount_chroot
  trap - EXIT INT TERM
  return $rc
}

wheel_check() {
  local whl
  whl=$(ls "$DIST"/gearcore_nvh-*manylinux*.whl 2>/dev/null | tail -1 || true)
  if [ -z "$whl" ]; then
    log "no wheel in $DIST: run bash tools/dev.sh wheel first"
    return 1
  fi
  ensure_chroot
  # The point of the exercise: nothing to build with and nothing to link against.
  local leftover
  leftover=$(chroot "$CHROOT" sh -c \
    'for t in cc gcc g++ c++ cmake; do command -v $t; done; ls /usr/lib/*/libsundials* /usr/include/eigen3 2>/dev/null' || true)
  if [ -n "$leftover" ]; then
    log "the chroot is not bare: $leftover"
    return 1
  fi
  log "the chroot is bare: no cc, gcc, g++, c++, cmake, libsundials or Eigen headers"
  rm -rf "$CHROOT/opt/check"
  mkdir -p "$CHROOT/opt/check"
  cp "$whl" "$CHROOT/opt/check/"
  cp README.md tools/wheel_smoke.py "$CHROOT/opt/check/"
  cp "${PIP_CERT:-/etc/ssl/certs/ca-certificates.crt}" "$CHROOT/opt/check/ca-certificates.crt"
  cat >"$CHROOT/opt/check/run.sh" <<EOF
set -eux
cd /opt/check
python3 -m venv venv
# numpy, scipy, pandas, matplotlib, tqdm from PyPI as binary wheels; the wheel from this
# folder. --only-binary: a source build cannot work here, so never try one.
venv/bin/pip install --only-binary=:all: --disable-pip-version-check -q ./$(basename "$whl")
venv/bin/pip list --format=freeze
du -sh venv/lib/python3*/site-packages/gearcore
cd /tmp
time /opt/check/venv/bin/python /opt/check/wheel_smoke.py /opt/check/README.md /opt/check/clutch
EOF
  log "installing and running $(basename "$whl") in $CHROOT"
  in_chroot bash /opt/check/run.sh
  log "wheel-check passed: $(basename "$whl") in a bare Debian 12"
}

sdist() {
  ensure_venv
  ensure_packaging_tools
  rm -f "$DIST"/gearcore_nvh-*.tar.gz
  log "building the sdist (isolated: the build requirements of pyproject.toml from PyPI)"
  "$VENV/bin/pyproject-build" --sdist --outdir "$DIST" . >&2
  local sd tmp
  sd=$(ls "$DIST"/gearcore_nvh-*.tar.gz)
  ls -l "$sd" >&2
  # The same file-list rules as tests/test_packaging.py, on the artefact itself.
  "$VENV/bin/python" - "$sd" <<'EOF'
import sys, tarfile
with tarfile.open(sys.argv[1]) as t:
    names = [m.name.split("/", 1)[1] for m in t.getmembers() if m.isfile()]
need = ["pyproject.toml", "CMakeLists.txt", "README.md", "LICENSE", "cpp/src/model.cpp",
        "cpp/include/gearcore/gearcore_c.h", "python/gearcore/_version.py"]
missing = [n for n in need if n not in names]
built = [n for n in names if n.split("/")[0] in {"build", ".venv", "out", "dist", ".git"}]
print(f"{len(names)} files; missing {missing}; build products {built}")
sys.exit(1 if missing or built else 0)
EOF
  # A wheel from the sdist alone, unpacked in a temporary folder away from the
  # repository, with build isolation (what pip does for a user): everything the build
  # needs must be in the sdist.
  tmp=$(mktemp -d)
  tar -xzf "$sd" -C "$tmp"
  log "building a wheel from the sdist in $tmp"
  "$VENV/bin/python" -m pip wheel -q --no-deps -w "$tmp/wheel" "$tmp"/gearcore_nvh-*/ >&2
  ls -l "$tmp"/wheel >&2
  # pyproject.toml sets no build-dir: the build happened in pip's temporary folder.
  if [ -e "$(echo "$tmp"/gearcore_nvh-*/)build" ]; then
    log "the build wrote a build/ folder into the unpacked sdist"
    return 1
  fi
  rm -rf "$tmp"
  log "sdist ok: $sd"
}

# The declared minimum versions (the >= bounds of [project].dependencies), installed into
# a fresh venv as binary wheels, with the package's wheel; then the test suite.
mindeps() {
  wheel
  local venv=.venv-mindeps reqs
  reqs=$("$VENV/bin/python" - <<'EOF'
import re, tomllib
deps = tomllib.load(open("pyproject.toml", "rb"))["project"]["dependencies"]
print(" ".join(re.sub(r">=", "==", d) for d in deps))
EOF
)
  log "minimum versions: $reqs"
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --upgrade pip
  # shellcheck disable=SC2086 # one word per requirement
  "$venv/bin/python" -m pip install -q --only-binary=:all: $reqs
  "$venv/bin/python" -m pip install -q --no-deps "$(ls "$DIST"/gearcore_nvh-*manylinux*.whl)"
  # mypy: tests/test_typing.py's stubtest (the pin of PY_LINT).
  local mypy_pin
  mypy_pin=$(printf '%s\n' "${PY_LINT[@]}" | grep '^mypy==')
  "$venv/bin/python" -m pip install -q "${PY_TEST[@]}" "${PY_BUILD[@]}" "$mypy_pin" $reqs
  "$venv/bin/python" -m pip list --format=freeze | grep -iE '^(numpy|scipy|pandas|matplotlib|tqdm)=' >&2
  log "tests against the minimum versions"
  GEARCORE_BUILD_DIR="$PWD/$BUILD_DIR" MPLBACKEND=Agg "$venv/bin/python" -m pytest -q "$@"
}
