#!/usr/bin/env bash
# The robot runtime links neither MuJoCo, burn nor MPI (issue 14): ahc-deploy without its `sim`
# feature (the lean `ahc-deploy` binary for the robot's computer) must not depend on mujoco-rs,
# any burn crate or the mpi crate. Reads cargo's dependency graph; builds nothing.
#
#   scripts/tests/lean-runtime.sh     exit 0 when the graph is clean
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
CARGO="${CARGO:-cargo}"
if ! command -v "$CARGO" >/dev/null; then
  CARGO="$HOME/.cargo/bin/cargo"
fi

tree="$("$CARGO" tree -p ahc-deploy --no-default-features -e normal,build --prefix none)"
heavy="$(printf '%s\n' "$tree" | grep -E '^(mujoco-rs|burn[a-z_-]*|mpi|mpi-sys) ' | sort -u || true)"
if [ -n "$heavy" ]; then
  echo "lean-runtime: ahc-deploy --no-default-features depends on:" >&2
  printf '  %s\n' "$heavy" >&2
  exit 1
fi
# The check itself must see the full graph: with the feature, MuJoCo is there.
if ! "$CARGO" tree -p ahc-deploy -e normal --prefix none | grep -q '^mujoco-rs '; then
  echo "lean-runtime: the check is blind: ahc-deploy with its sim feature shows no mujoco-rs" >&2
  exit 1
fi
echo "lean-runtime: ahc-deploy without 'sim' links no MuJoCo, burn or MPI ($(printf '%s\n' "$tree" | sort -u | wc -l) crates)"
