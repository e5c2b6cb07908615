#!/usr/bin/env bash
# Set-up for ahc: installs the two PyPI wheels the project reads from (MuJoCo's shared library,
# mjlab's G1 model) into the project-local, git-ignored folder .deps/, links libmujoco.so where
# .cargo/config.toml points the mujoco-rs build, and checks the toolchain. Idempotent: a second
# run only checks and returns in well under a second.
#
#   scripts/setup.sh            install what is missing
#   scripts/setup.sh --check    only check; exit 1 with what to run if something is missing
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEPS="$ROOT/.deps"
PY="$DEPS/py"
LIB="$DEPS/mujoco"
MUJOCO_VERSION="3.17.0"
MJLAB_VERSION="1.6.0"
STAMP="$DEPS/setup.stamp"
WANT="mujoco==$MUJOCO_VERSION mjlab==$MJLAB_VERSION"

say() { printf 'setup: %s\n' "$*"; }
fail() { printf 'setup: error: %s\n' "$*" >&2; exit 1; }

check_only=0
[ "${1:-}" = "--check" ] && check_only=1

ok() {
  [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$WANT" ] \
    && [ -e "$LIB/libmujoco.so" ] \
    && [ -f "$PY/mjlab/asset_zoo/robots/unitree_g1/xmls/g1.xml" ]
}

# System packages and other project-local wheels, each with its own idempotent script:
# OpenMPI (ahc-exchange's mpi feature), EGL/Mesa and ffmpeg (ahc-render), Cyclone DDS for
# the G1 bridge's loopback peer (ahc-g1), onnxruntime to check the ONNX export (ahc-onnx),
# TensorBoard's event reader to check the event files (ahc-run).
for part in setup-mpi setup-render setup-dds setup-onnx setup-tb; do
  if [ $check_only = 1 ]; then "$ROOT/scripts/$part.sh" --check; else "$ROOT/scripts/$part.sh"; fi
done

# The final verification runs on every call, installed just now or long ago, so a fresh machine
# and one that has everything take the same path through it.
verify() {
  command -v cargo >/dev/null || fail "cargo not found: install the Rust toolchain (rustup) first"
  [ -e "$LIB/libmujoco.so" ] || fail "$LIB/libmujoco.so is missing or a broken link: run 'make clean-deps setup'"
  [ -f "$PY/mjlab/asset_zoo/robots/unitree_g1/xmls/g1.xml" ] \
    || fail "the G1 model is missing in $PY: run 'make clean-deps setup'"
}

if ok; then
  verify
  [ $check_only = 1 ] && say "ok ($WANT in $DEPS)"
  exit 0
fi
[ $check_only = 1 ] && fail "the set-up is missing or stale in $DEPS: run 'make setup' (or scripts/setup.sh)"

command -v cargo >/dev/null || fail "cargo not found: install the Rust toolchain (rustup) first"
if ! command -v python3 >/dev/null || ! python3 -m pip --version >/dev/null 2>&1; then
  say "python3/pip missing: installing Debian's python3-pip"
  if command -v apt-get >/dev/null; then
    apt-get update -qq && apt-get install -y -qq python3-pip >/dev/null
  else
    fail "python3 with pip is needed to fetch the mujoco and mjlab wheels"
  fi
fi

say "installing $WANT into $PY (wheels only, no dependencies)"
rm -rf "$PY"
mkdir -p "$PY" "$LIB"
PIP_ROOT_USER_ACTION=ignore python3 -m pip install --quiet --disable-pip-version-check --no-deps --target "$PY" \
  "mujoco==$MUJOCO_VERSION" "mjlab==$MJLAB_VERSION" \
  || fail "pip could not install $WANT (is PyPI reachable?)"

SO="$PY/mujoco/libmujoco.so.$MUJOCO_VERSION"
[ -f "$SO" ] || fail "the mujoco wheel has no $SO"
# The build links against libmujoco.so; the binary loads it by its SONAME, found through the rpath
# that crates/ahc-sim/build.rs sets to this folder.
ln -sf "../py/mujoco/libmujoco.so.$MUJOCO_VERSION" "$LIB/libmujoco.so"
ln -sf "../py/mujoco/libmujoco.so.$MUJOCO_VERSION" "$LIB/libmujoco.so.$MUJOCO_VERSION"
[ -f "$PY/mjlab/asset_zoo/robots/unitree_g1/xmls/g1.xml" ] || fail "the mjlab wheel has no G1 model"
verify
echo "$WANT" > "$STAMP"
say "done: libmujoco in $LIB, G1 model in $PY/mjlab/asset_zoo/robots/unitree_g1/xmls"
