#!/usr/bin/env bash
# Set-up for ahc-g1's interop tests: Eclipse Cyclone DDS's Python binding (the PyPI wheel
# `cyclonedds`, which bundles the Cyclone DDS C library that unitree_sdk2 is built on) in
# .deps/py-dds. The tests start a Python peer with PYTHONPATH=.deps/py-dds. 11.0.1 is the first
# release with a manylinux wheel for CPython 3.11; rich-click, its one dependency, serves only
# its CLI.
#
#   scripts/setup-dds.sh            install what is missing
#   scripts/setup-dds.sh --check    only check; exit 1 with what to run if something is missing
exec "$(dirname "${BASH_SOURCE[0]}")/setup-wheels.sh" setup-dds py-dds \
  "cyclonedds==11.0.1" \
  'import cyclonedds.domain, cyclonedds.idl' "$@"
