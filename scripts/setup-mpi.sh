#!/usr/bin/env bash
# Set-up for ahc-exchange's `mpi` feature (on by default): the `mpi` crate (rsmpi) builds
# against the system MPI through bindgen, so it needs OpenMPI's headers and compiler wrapper
# (libopenmpi-dev: mpicc), its launcher (openmpi-bin: mpirun) and libclang (libclang-dev).
# Installs whatever of these Debian packages is missing with apt-get; idempotent: when all are
# present it only checks and returns at once.
#
#   scripts/setup-mpi.sh            install what is missing
#   scripts/setup-mpi.sh --check    only check; exit 1 with what to run if something is missing
set -euo pipefail

PACKAGES="libopenmpi-dev openmpi-bin libclang-dev"

say() { printf 'setup-mpi: %s\n' "$*"; }
fail() { printf 'setup-mpi: error: %s\n' "$*" >&2; exit 1; }

check_only=0
case "${1:-}" in
  "") ;;
  --check) check_only=1 ;;
  *) fail "unknown argument '$1' (expected nothing or --check)" ;;
esac

have_libclang() {
  # bindgen loads libclang.so (unversioned or versioned) from LIBCLANG_PATH or the llvm dirs.
  if [ -n "${LIBCLANG_PATH:-}" ] && compgen -G "$LIBCLANG_PATH/libclang*.so*" >/dev/null; then
    return 0
  fi
  compgen -G "/usr/lib/llvm-*/lib/libclang.so*" >/dev/null \
    || compgen -G "/usr/lib/llvm-*/lib/libclang-[0-9]*.so*" >/dev/null \
    || compgen -G "/usr/lib/x86_64-linux-gnu/libclang-[0-9]*.so*" >/dev/null \
    || compgen -G "/usr/lib/aarch64-linux-gnu/libclang-[0-9]*.so*" >/dev/null
}

missing=""
command -v mpicc >/dev/null || missing="$missing mpicc"
command -v mpirun >/dev/null || missing="$missing mpirun"
have_libclang || missing="$missing libclang"

if [ -z "$missing" ]; then
  [ $check_only = 1 ] && say "ok (mpicc, mpirun and libclang present)"
  exit 0
fi
[ $check_only = 1 ] && fail "missing:$missing: run scripts/setup-mpi.sh (installs $PACKAGES)"

command -v apt-get >/dev/null \
  || fail "missing:$missing and apt-get is not available: install OpenMPI (mpicc, mpirun) and libclang with your system's package manager, or build ahc-exchange with --no-default-features (threads only)"
if [ "$(id -u)" != 0 ]; then
  command -v sudo >/dev/null || fail "missing:$missing: apt-get needs root and sudo is not available"
  SUDO=sudo
else
  SUDO=""
fi

say "missing:$missing: installing $PACKAGES with apt-get"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq || fail "apt-get update failed"
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $PACKAGES >/dev/null \
  || fail "apt-get install $PACKAGES failed"

command -v mpicc >/dev/null || fail "mpicc still missing after installing libopenmpi-dev"
command -v mpirun >/dev/null || fail "mpirun still missing after installing openmpi-bin"
have_libclang || fail "libclang still missing after installing libclang-dev"
say "ok (installed $PACKAGES)"
