//! The deployable actor as plain data: reference forward pass and ONNX export.
