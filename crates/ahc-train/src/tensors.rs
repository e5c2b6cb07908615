//! Moving row-major `f32` slices in and out of burn tensors.

use burn::prelude::*;

/// `[rows, cols]` from row-major values.
pub fn t2(values: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    debug_assert_eq!(values.len(), rows * cols);
    Tensor::from_data(TensorData::new(values.to_vec(), [rows, cols]), device)
}

/// `[n]`.
pub fn t1(values: &[f32], device: &Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(values.to_vec(), [values.len()]), device)
}

/// Values of a tensor, row-major.
pub fn vals<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_into_vec::<f32>().expect("an f32 tensor")
}
