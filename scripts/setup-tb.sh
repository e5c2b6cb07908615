#!/usr/bin/env bash
# Set-up for ahc-run's TensorBoard test: TensorBoard's own event reader (the PyPI wheel
# `tensorboard`) in .deps/py-tb, with the five wheels its event loader imports (protobuf,
# numpy, six, absl-py, packaging; not its server's grpcio, werkzeug or markdown). The test reads
# the event files ahc writes with tensorboard's EventFileLoader, PYTHONPATH=.deps/py-tb.
#
#   scripts/setup-tb.sh            install what is missing
#   scripts/setup-tb.sh --check    only check; exit 1 with what to run if something is missing
exec "$(dirname "${BASH_SOURCE[0]}")/setup-wheels.sh" setup-tb py-tb \
  "tensorboard==2.22.0 protobuf==7.37.1 numpy==2.4.6 six==1.17.0 absl-py==2.5.1 packaging==26.4" \
  'from tensorboard.backend.event_processing import event_file_loader' "$@"
