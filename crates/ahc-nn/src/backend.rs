//! Devices.
//!
//! burn 0.22 has no backend type parameter: a model is one type (`Tensor<D>`,
//! `Param<Tensor<D>>`), and the backend is carried by the [`Device`] its tensors live on. So
//! instead of `B` / `Autodiff<B>` type aliases this crate gives two devices:
//!
//! - [`device`]: the `flex` CPU backend (pure Rust), for inference and rollouts;
//! - [`autodiff_device`]: the same with autodiff on, for training. A module built on it has
//!   trainable parameters; `module.valid()` gives a copy without autodiff for rollouts.
//!
//! A CUDA device is chosen at run time by name with [`device_named`] (`"cuda"` or `"cuda:N"`),
//! which needs the crate's `cuda` feature (forwarding to burn's `cuda`); the model code is the
//! same for every device.

use burn::prelude::Device;

use crate::error::{NnError, Result};

/// The default inference device: burn's `flex` CPU backend.
pub fn device() -> Device {
    Device::flex()
}

/// The default training device: `flex` with autodiff enabled.
pub fn autodiff_device() -> Device {
    device().autodiff()
}

/// Opens a device by name: `"cpu"` / `"flex"`, or `"cuda"` / `"cuda:N"` (only with the `cuda`
/// feature). The returned device has no autodiff; call `.autodiff()` for training.
pub fn device_named(name: &str) -> Result<Device> {
    let lower = name.trim().to_ascii_lowercase();
    if lower == "cpu" || lower == "flex" {
        return Ok(device());
    }
    if let Some(rest) = lower.strip_prefix("cuda") {
        let index = match rest.strip_prefix(':') {
            None if rest.is_empty() => 0,
            Some(n) => n.parse::<usize>().map_err(|_| NnError::UnknownDevice {
                name: name.to_string(),
                reason: format!("`{n}` is not a device index"),
            })?,
            None => {
                return Err(NnError::UnknownDevice {
                    name: name.to_string(),
                    reason: "expected `cuda` or `cuda:N`".into(),
                });
            }
        };
        return cuda(name, index);
    }
    Err(NnError::UnknownDevice {
        name: name.to_string(),
        reason: "known names: cpu, flex, cuda, cuda:N".into(),
    })
}

#[cfg(feature = "cuda")]
fn cuda(_name: &str, index: usize) -> Result<Device> {
    Ok(Device::cuda(index))
}

#[cfg(not(feature = "cuda"))]
fn cuda(name: &str, _index: usize) -> Result<Device> {
    Err(NnError::UnknownDevice {
        name: name.to_string(),
        reason: "ahc-nn was built without its `cuda` feature".into(),
    })
}
