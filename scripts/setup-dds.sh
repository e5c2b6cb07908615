#!/usr/bin/env bash
# Set-up for ahc-g1's interop tests: installs Eclipse Cyclone DDS's Python binding (the PyPI wheel
# `cyclonedds`, which bundles the Cyclone DDS C library that unitree_sdk2 is built on) into the
# project-local, git-ignored folder .deps/py-dds. The tests start a Python peer with
# PYTHONPATH=.deps/py-dds. Idempotent: a second run only checks a stamp and returns at once.
#
#   scripts/setup-dds.sh            install what is missing
#   scripts/setup-dds.sh --check    only check; exit 1 with what to run if something is missing
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEST="$ROOT/.deps/py-dds"
# 11.0.1 is the first release with a manylinux wheel for CPython 3.11 (0.10.x ships sources only).
CYCLONEDDS_VERSION="11.0.1"
WANT="cyclonedds==$CYCLONEDDS_VERSION"
STAMP="$DEST/setup-dds.stamp"

say() { printf 'setup-dds: %s\n' "$*"; }
fail() { printf 'setup-dds: error: %s\n' "$*" >&2; exit 1; }

check_only=0
[ "${1:-}" = "--check" ] && check_only=1

ok() {
  [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$WANT" ] && [ -d "$DEST/cyclonedds" ]
}

# The final verification runs on every call, installed just now or long ago, so a fresh machine
# and one that has everything take the same path through it.
verify() {
  PYTHONPATH="$DEST" python3 -S -c 'import cyclonedds.domain, cyclonedds.idl' \
    || fail "$WANT is in $DEST but 'import cyclonedds' fails there (remove $DEST and run scripts/setup-dds.sh)"
}

if ok; then
  verify
  [ $check_only = 1 ] && say "ok ($WANT in $DEST)"
  exit 0
fi
[ $check_only = 1 ] && fail "$WANT is missing in $DEST: run scripts/setup-dds.sh"

command -v python3 >/dev/null || fail "python3 not found (CPython 3.10 or newer is needed)"
python3 -m pip --version >/dev/null 2>&1 || fail "python3 has no pip: install Debian's python3-pip"

say "installing $WANT into $DEST (binary wheel only, no dependencies: rich-click serves only its CLI)"
rm -rf "$DEST"
mkdir -p "$DEST"
PIP_ROOT_USER_ACTION=ignore python3 -m pip install --quiet --disable-pip-version-check \
  --no-deps --only-binary=:all: --target "$DEST" "$WANT" \
  || fail "pip could not install $WANT (is PyPI reachable? is python3 a CPython 3.10+ on x86_64/aarch64?)"
verify
echo "$WANT" > "$STAMP"
say "done: $WANT in $DEST"
