#!/usr/bin/env bash
# Regression test for the set-up scripts' two paths (issue 15): a fresh machine, where the script
# installs and then verifies, and a machine that has everything, where it only verifies. Runs
# scripts/setup-render.sh against stub programs on PATH (dpkg-query, apt-get, ffmpeg, ffprobe),
# so it installs nothing and needs no network. The stub ffmpeg prints a long encoder list with
# libx264 near the top: a `ffmpeg | grep -q` check under pipefail fails on it (grep's early exit
# kills ffmpeg with SIGPIPE), which is what broke every newcomer's first `make test`.
#
#   scripts/tests/setup-paths.sh     exit 0 when every case passes
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
passed=0
failed=0

# make_stubs DIR X264 INSTALLED: stub programs in DIR. X264=1 lists libx264 among the encoders;
# INSTALLED=1 makes dpkg-query report every package installed (else none until apt-get ran).
make_stubs() {
  local dir="$1" x264="$2" installed="$3"
  mkdir -p "$dir"
  cat >"$dir/dpkg-query" <<STUB
#!/usr/bin/env bash
if [ "$installed" = 1 ] || [ -f "$dir/.installed" ]; then printf 'install ok installed'; fi
STUB
  cat >"$dir/apt-get" <<STUB
#!/usr/bin/env bash
[ "\$1" = update ] && exit 0
touch "$dir/.installed"
cp "$dir/ffmpeg.real" "$dir/ffmpeg"; cp "$dir/ffprobe.real" "$dir/ffprobe"
STUB
  # 50,000 encoder lines after the one the check looks for: far more than a pipe buffer.
  cat >"$dir/ffmpeg.real" <<STUB
#!/usr/bin/env bash
echo 'Encoders:'
[ "$x264" = 1 ] && echo ' V....D libx264              libx264 H.264 / AVC / MPEG-4 AVC'
for ((i = 0; i < 50000; i++)); do echo " A....D stub\$i            stub encoder \$i"; done
STUB
  printf '#!/usr/bin/env bash\nexit 0\n' >"$dir/ffprobe.real"
  chmod +x "$dir"/dpkg-query "$dir"/apt-get "$dir"/ffmpeg.real "$dir"/ffprobe.real
  if [ "$installed" = 1 ]; then
    cp "$dir/ffmpeg.real" "$dir/ffmpeg"
    cp "$dir/ffprobe.real" "$dir/ffprobe"
  fi
}

# check NAME EXPECT_RC EXPECT_TEXT X264 INSTALLED [ARGS...]
check() {
  local name="$1" want_rc="$2" want_text="$3" x264="$4" installed="$5"
  shift 5
  local dir="$WORK/$name" out rc=0
  make_stubs "$dir" "$x264" "$installed"
  # Only the stubs and the basic tools: no real ffmpeg, dpkg-query or apt-get can be found.
  mkdir -p "$dir/bin"
  for tool in bash cat cp touch mkdir rm id env sleep; do
    ln -sf "$(command -v "$tool")" "$dir/bin/$tool"
  done
  out="$(PATH="$dir:$dir/bin" bash "$ROOT/scripts/setup-render.sh" "$@" 2>&1)" || rc=$?
  if [ "$rc" = "$want_rc" ] && [[ "$out" == *"$want_text"* ]]; then
    passed=$((passed + 1))
    printf 'ok      %s\n' "$name"
  else
    failed=$((failed + 1))
    printf 'FAILED  %s: rc %s (want %s), output:\n%s\n' "$name" "$rc" "$want_rc" "$out"
  fi
}

check fresh-machine-installs-then-verifies 0 "setup-render: done" 1 0
check installed-machine-verifies 0 "" 1 1
check installed-check-only-verifies 0 "ffmpeg with libx264" 1 1 --check
check fresh-machine-without-x264-fails 1 "no libx264 encoder" 0 0
check installed-machine-without-x264-fails 1 "no libx264 encoder" 0 1
check fresh-machine-check-only-names-missing 1 "missing: libegl1" 1 0 --check

echo "setup scripts: $passed passed, $failed failed"
[ "$failed" = 0 ]
