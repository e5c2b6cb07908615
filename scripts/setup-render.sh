#!/usr/bin/env bash
# Set-up for ahc-render (headless videos of the simulated G1 and the interactive viewer):
# installs, through apt, what MuJoCo's offscreen rendering needs on EGL without a display
# (glvnd's libEGL, Mesa's EGL vendor and its GL drivers, with llvmpipe as the software fallback;
# GBM for the render-node devices), what the video sinks need (ffmpeg with libx264, ffprobe),
# and what `ahc play --view` loads at run time (X11's client libraries) with Xvfb and xdotool for
# its tests. Idempotent: when every package is
# installed it only checks (dpkg-query, well under a second) and exits.
#
#   scripts/setup-render.sh            install what is missing
#   scripts/setup-render.sh --check    only check; exit 1 naming what is missing
set -euo pipefail

# The interactive viewer (`ahc play --view`, winit + glutin) loads X11's client libraries at run
# time; Xvfb gives its tests (and a machine without a screen) a display, xdotool their keys and
# mouse.
PACKAGES=(libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libgbm1 ffmpeg
  libx11-6 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0 xvfb xdotool)

say() { printf 'setup-render: %s\n' "$*"; }
fail() { printf 'setup-render: error: %s\n' "$*" >&2; exit 1; }

check_only=0
case "${1:-}" in
  "") ;;
  --check) check_only=1 ;;
  *) fail "unknown argument '$1' (usage: scripts/setup-render.sh [--check])" ;;
esac

missing=()
if command -v dpkg-query >/dev/null; then
  for pkg in "${PACKAGES[@]}"; do
    status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
    [ "$status" = "install ok installed" ] || missing+=("$pkg")
  done
else
  # Not a Debian-like system: judge by the files and programs themselves.
  # Capture first, then match: `cmd | grep -q` under pipefail fails when grep's early exit kills
  # cmd with SIGPIPE.
  libs="$(ldconfig -p 2>/dev/null || true)"
  [[ "$libs" == *libEGL.so.1* ]] || missing+=(libegl1)
  [[ "$libs" == *libEGL_mesa.so.0* ]] || missing+=(libegl-mesa0)
  command -v ffmpeg >/dev/null || missing+=(ffmpeg)
fi
for tool in ffmpeg ffprobe; do
  if ! command -v "$tool" >/dev/null && [[ ! " ${missing[*]} " =~ " ffmpeg " ]]; then
    missing+=(ffmpeg)
  fi
done

# The final verification runs on every call, installed just now or long ago, so a fresh machine
# and one that has everything take the same path through it.
verify() {
  for tool in ffmpeg ffprobe; do
    command -v "$tool" >/dev/null || fail "$tool is not on PATH (Debian package ffmpeg)"
  done
  # Capture the list, then match: `ffmpeg ... | grep -q` under pipefail fails when grep's early
  # exit kills ffmpeg with SIGPIPE (issue 15).
  local encoders
  encoders="$(ffmpeg -hide_banner -encoders 2>/dev/null)" || fail "'ffmpeg -encoders' failed"
  [[ "$encoders" == *libx264* ]] || fail "this ffmpeg has no libx264 encoder (needed for MP4 videos)"
}

if [ ${#missing[@]} -eq 0 ]; then
  verify
  [ $check_only = 1 ] && say "ok (${PACKAGES[*]}, ffmpeg with libx264)"
  exit 0
fi
[ $check_only = 1 ] && fail "missing: ${missing[*]}: run scripts/setup-render.sh"

command -v apt-get >/dev/null \
  || fail "apt-get not found; install these (or your distribution's equivalents) by hand: ${missing[*]}"
SUDO=()
if [ "$(id -u)" != 0 ]; then
  command -v sudo >/dev/null || fail "installing ${missing[*]} needs root (no sudo found): run this script as root"
  SUDO=(sudo)
fi

say "installing ${missing[*]} with apt-get"
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq || fail "apt-get update failed (are the package mirrors reachable?)"
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null \
  || fail "apt-get install ${missing[*]} failed"
verify
say "done"
