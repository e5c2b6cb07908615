#!/usr/bin/env bash
# Set-up for ahc-onnx's equivalence tests: installs Microsoft's ONNX Runtime (the PyPI wheel
# `onnxruntime`) and numpy into the project-local, git-ignored folder .deps/py-onnx. The tests run
# crates/ahc-onnx/tests/ort_run.py with PYTHONPATH=.deps/py-onnx as an ONNX runtime independent of
# the writer. Idempotent: a second run only checks a stamp and returns at once.
#
#   scripts/setup-onnx.sh            install what is missing
#   scripts/setup-onnx.sh --check    only check; exit 1 with what to run if something is missing
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEST="$ROOT/.deps/py-onnx"
# Both ship manylinux wheels for CPython 3.11 (x86_64 and aarch64); onnxruntime 1.32 needs 3.11+.
ONNXRUNTIME_VERSION="1.32.0"
NUMPY_VERSION="2.4.6"
WANT="onnxruntime==$ONNXRUNTIME_VERSION numpy==$NUMPY_VERSION"
STAMP="$DEST/setup-onnx.stamp"

say() { printf 'setup-onnx: %s\n' "$*"; }
fail() { printf 'setup-onnx: error: %s\n' "$*" >&2; exit 1; }

check_only=0
case "${1:-}" in
  "") ;;
  --check) check_only=1 ;;
  *) fail "unknown argument '$1' (usage: scripts/setup-onnx.sh [--check])" ;;
esac

ok() {
  [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$WANT" ] \
    && [ -d "$DEST/onnxruntime" ] && [ -d "$DEST/numpy" ]
}

# The final verification runs on every call, installed just now or long ago, so a fresh machine
# and one that has everything take the same path through it.
verify() {
  PYTHONPATH="$DEST" python3 -S -c 'import numpy, onnxruntime; onnxruntime.InferenceSession' \
    || fail "$WANT is in $DEST but 'import onnxruntime' fails there (remove $DEST and run scripts/setup-onnx.sh)"
}

if ok; then
  verify
  [ $check_only = 1 ] && say "ok ($WANT in $DEST)"
  exit 0
fi
[ $check_only = 1 ] && fail "$WANT is missing in $DEST: run scripts/setup-onnx.sh"

command -v python3 >/dev/null || fail "python3 not found (CPython 3.11 or newer is needed)"
python3 -m pip --version >/dev/null 2>&1 || fail "python3 has no pip: install Debian's python3-pip"
python3 -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
  || fail "python3 is $(python3 -V 2>&1); onnxruntime $ONNXRUNTIME_VERSION needs CPython 3.11+"

# Two test binaries (or nextest's processes) may start the install at once: one at a time.
mkdir -p "$ROOT/.deps"
if command -v flock >/dev/null; then
  exec 9>"$ROOT/.deps/setup-onnx.lock"
  flock 9
  if ok; then
    verify
    say "ok ($WANT in $DEST, installed meanwhile)"
    exit 0
  fi
fi

# --no-deps: an InferenceSession needs only numpy; flatbuffers, packaging and protobuf serve
# onnxruntime's tools and the ORT model format, which the tests do not use.
say "installing $WANT into $DEST (binary wheels only, no other dependencies)"
rm -rf "$DEST"
mkdir -p "$DEST"
start=$(date +%s)
# shellcheck disable=SC2086 # $WANT is two requirement words on purpose.
PIP_ROOT_USER_ACTION=ignore python3 -m pip install --quiet --disable-pip-version-check \
  --no-deps --only-binary=:all: --target "$DEST" $WANT \
  || fail "pip could not install $WANT (is PyPI reachable? is python3 a CPython 3.11+ on x86_64/aarch64 Linux?)"
verify
echo "$WANT" > "$STAMP"
say "done in $(($(date +%s) - start)) s: $WANT in $DEST"
