"""Runs an ONNX model through onnxruntime for ahc-onnx's tests; a report as JSON on stdout.

    python3 ort_run.py MODEL.onnx COLS INPUT.f32 [INPUT.f32 ...]

Each INPUT is raw little-endian float32, row-major [rows, COLS]; all of them go through one
InferenceSession, so a symbolic batch dimension is exercised by inputs of different row counts.
The report:

    {"onnxruntime": "1.32.0",
     "inputs":  [{"name": "obs", "shape": ["batch", 759], "type": "tensor(float)"}],
     "outputs": ["action", "gate"],
     "runs":    [[{"name": "action", "shape": [rows, A], "values": [...]}, ...], ...]}

Values are the float32 results widened to float64, so the decimal text parses back exactly;
NaN and infinities are written as null.
Errors go to stderr with exit status 2 (usage) or 1 (anything else).
"""

import json
import sys


def fail(msg, code=1):
    print(f"ort_run.py: {msg}", file=sys.stderr)
    sys.exit(code)


def json_values(r):
    """The values flat and row-major as float64; NaN and infinities (not JSON) become null."""
    import math

    import numpy as np

    flat = np.asarray(r, dtype=np.float32).astype(np.float64).ravel().tolist()
    return [v if math.isfinite(v) else None for v in flat]


def main(argv):
    if len(argv) < 4:
        fail("usage: ort_run.py MODEL.onnx COLS INPUT.f32 [INPUT.f32 ...]", 2)
    model, cols, inputs = argv[1], argv[2], argv[3:]
    try:
        cols = int(cols)
    except ValueError:
        fail(f"COLS must be an integer, not {cols!r}", 2)
    if cols <= 0:
        fail(f"COLS must be positive, not {cols}", 2)

    import numpy as np
    import onnxruntime as ort

    options = ort.SessionOptions()
    # The tests run in parallel threads: one ORT thread each keeps the machine from thrashing.
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    options.log_severity_level = 3
    session = ort.InferenceSession(model, options, providers=["CPUExecutionProvider"])
    declared = session.get_inputs()
    if len(declared) != 1:
        fail(f"{model}: expected one graph input, found {len(declared)}")
    input_name = declared[0].name
    output_names = [o.name for o in session.get_outputs()]

    runs = []
    for path in inputs:
        flat = np.fromfile(path, dtype="<f4")
        if flat.size % cols != 0:
            fail(f"{path}: {flat.size} floats is not a whole number of rows of {cols}")
        x = flat.reshape(flat.size // cols, cols).astype(np.float32)
        results = session.run(output_names, {input_name: x})
        runs.append(
            [
                {
                    "name": name,
                    "shape": list(r.shape),
                    "values": json_values(r),
                }
                for name, r in zip(output_names, results)
            ]
        )

    report = {
        "onnxruntime": ort.__version__,
        "inputs": [
            {"name": i.name, "shape": list(i.shape), "type": i.type} for i in declared
        ],
        "outputs": output_names,
        "runs": runs,
    }
    json.dump(report, sys.stdout, allow_nan=False)
    sys.stdout.write("\n")


if __name__ == "__main__":
    try:
        main(sys.argv)
    except SystemExit:
        raise
    except Exception as e:  # the test prints stderr: the type and message say what broke
        fail(f"{type(e).__name__}: {e}")
