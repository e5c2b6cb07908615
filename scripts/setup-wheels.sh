#!/usr/bin/env bash
# One mechanism for the project-local Python peers of the tests: installs pinned PyPI binary
# wheels (no dependency resolution: the caller lists every wheel) into the git-ignored folder
# .deps/DIR and checks that they import. Idempotent: a second run only checks a stamp and the
# import, and returns at once. Called by the thin scripts setup-dds.sh, setup-onnx.sh and
# setup-tb.sh, which name what they install; the tests only ever run them with --check.
#
#   scripts/setup-wheels.sh NAME DIR "REQUIREMENTS" "PYTHON IMPORT CHECK" [--check]
set -euo pipefail

[ $# -ge 4 ] || { echo "usage: scripts/setup-wheels.sh NAME DIR REQUIREMENTS IMPORT_CHECK [--check]" >&2; exit 2; }
NAME="$1"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEST="$ROOT/.deps/$2"
WANT="$3"
CHECK="$4"
STAMP="$DEST/$NAME.stamp"

say() { printf '%s: %s\n' "$NAME" "$*"; }
fail() { printf '%s: error: %s\n' "$NAME" "$*" >&2; exit 1; }

check_only=0
case "${5:-}" in
  "") ;;
  --check) check_only=1 ;;
  *) fail "unknown argument '$5' (usage: scripts/$NAME.sh [--check])" ;;
esac

ok() { [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$WANT" ]; }

# The final verification runs on every call, installed just now or long ago, so a fresh machine
# and one that has everything take the same path through it.
verify() {
  PYTHONPATH="$DEST" python3 -S -c "$CHECK" \
    || fail "$WANT is in $DEST but '$CHECK' fails there (remove $DEST and run scripts/$NAME.sh)"
}

if ok; then
  verify
  [ $check_only = 1 ] && say "ok ($WANT in $DEST)"
  exit 0
fi
[ $check_only = 1 ] && fail "$WANT is missing in $DEST: run scripts/$NAME.sh (make test does)"

command -v python3 >/dev/null || fail "python3 not found (CPython 3.11 or newer is needed)"
python3 -m pip --version >/dev/null 2>&1 || fail "python3 has no pip: install Debian's python3-pip"
python3 -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
  || fail "python3 is $(python3 -V 2>&1); the pinned wheels need CPython 3.11+"

# Two processes may start the install at once: one at a time.
mkdir -p "$ROOT/.deps"
if command -v flock >/dev/null; then
  exec 9>"$ROOT/.deps/$NAME.lock"
  flock 9
  if ok; then
    verify
    say "ok ($WANT in $DEST, installed meanwhile)"
    exit 0
  fi
fi

say "installing $WANT into $DEST (binary wheels only, no other dependencies)"
rm -rf "$DEST"
mkdir -p "$DEST"
start=$(date +%s)
# shellcheck disable=SC2086 # $WANT is several requirement words on purpose.
PIP_ROOT_USER_ACTION=ignore python3 -m pip install --quiet --disable-pip-version-check \
  --no-deps --only-binary=:all: --target "$DEST" $WANT \
  || fail "pip could not install $WANT (is PyPI reachable? is python3 a CPython 3.11+ on x86_64/aarch64 Linux?)"
verify
echo "$WANT" > "$STAMP"
say "done in $(($(date +%s) - start)) s: $WANT in $DEST"
