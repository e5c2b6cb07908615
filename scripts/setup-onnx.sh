#!/usr/bin/env bash
# Set-up for ahc-onnx's equivalence tests: Microsoft's ONNX Runtime (the PyPI wheel
# `onnxruntime`) and numpy in .deps/py-onnx. The tests run crates/ahc-onnx/tests/ort_run.py with
# PYTHONPATH=.deps/py-onnx as an ONNX runtime independent of the writer. An InferenceSession
# needs only numpy; flatbuffers, packaging and protobuf serve onnxruntime's tools and the ORT
# model format, which the tests do not use. Both ship manylinux wheels for CPython 3.11.
#
#   scripts/setup-onnx.sh            install what is missing
#   scripts/setup-onnx.sh --check    only check; exit 1 with what to run if something is missing
exec "$(dirname "${BASH_SOURCE[0]}")/setup-wheels.sh" setup-onnx py-onnx \
  "onnxruntime==1.32.0 numpy==2.4.6" \
  'import numpy, onnxruntime; onnxruntime.InferenceSession' "$@"
