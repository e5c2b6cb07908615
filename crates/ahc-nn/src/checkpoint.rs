//! Save and load any module of this crate as a safetensors file.
//!
//! Tensors are named by their path in the module (`encoder.layers.0.weight`, `log_std`, ...).
//! Saving serializes in memory with burn-store's `SafetensorsStore`, writes a temporary file
//! beside the target, syncs it and renames it over the target, so a crash never leaves a
//! half-written checkpoint. Loading reads the whole file (no memory map, so a file replaced
//! while loading cannot fault) and checks every tensor: a missing name, an extra name or a
//! shape mismatch is an error naming the tensor (and both shapes); a file that is not
//! safetensors is an error naming the path.

use std::fs;
use std::path::Path;

use burn::module::Module;
use burn::store::{ApplyError, ApplyResult, ModuleSnapshot, SafetensorsStore};

use crate::error::{NnError, Result};

/// Writes `module`'s parameters to `path` (atomically: temporary file, fsync, rename).
pub fn save<M: Module>(module: &M, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let bytes = to_bytes(module).map_err(|message| NnError::Corrupt {
        path: path.to_path_buf(),
        message: format!("could not serialize the module: {message}"),
    })?;
    Ok(ahc_atomic::replace(path, &bytes)?)
}

/// The safetensors bytes of `module`'s parameters, the same bytes for the same parameters (the
/// header's keys sorted: burn writes its metadata from a hash map, in a different order in
/// every process).
pub fn to_bytes<M: Module>(module: &M) -> std::result::Result<Vec<u8>, String> {
    let mut store = SafetensorsStore::from_bytes(None);
    module.save_into(&mut store).map_err(|e| e.to_string())?;
    canonical_header(store.get_bytes().map_err(|e| e.to_string())?)
}

/// Safetensors bytes with the JSON header rewritten with sorted keys (data untouched; the
/// header padded with spaces to a multiple of 8 bytes, as the format asks).
fn canonical_header(bytes: Vec<u8>) -> std::result::Result<Vec<u8>, String> {
    fn sorted(v: serde_json::Value) -> serde_json::Value {
        match v {
            serde_json::Value::Object(map) => {
                let entries: std::collections::BTreeMap<_, _> = map.into_iter().collect();
                serde_json::Value::Object(
                    entries.into_iter().map(|(k, v)| (k, sorted(v))).collect(),
                )
            }
            other => other,
        }
    }
    let bad = || "safetensors bytes without a valid header".to_string();
    let len = u64::from_le_bytes(
        bytes
            .get(..8)
            .ok_or_else(bad)?
            .try_into()
            .map_err(|_| bad())?,
    );
    let end = usize::try_from(len)
        .map_err(|_| bad())?
        .checked_add(8)
        .ok_or_else(bad)?;
    let header: serde_json::Value =
        serde_json::from_slice(bytes.get(8..end).ok_or_else(bad)?).map_err(|e| e.to_string())?;
    let mut text = serde_json::to_vec(&sorted(header)).map_err(|e| e.to_string())?;
    while !text.len().is_multiple_of(8) {
        text.push(b' ');
    }
    let mut out = Vec::with_capacity(8 + text.len() + bytes.len() - end);
    out.extend_from_slice(&(text.len() as u64).to_le_bytes());
    out.extend_from_slice(&text);
    out.extend_from_slice(&bytes[end..]);
    Ok(out)
}

/// Loads the parameters in `path` into `module` and returns it. Every parameter of the module
/// must be in the file with the same shape, and the file must have no other tensor.
pub fn load<M: Module>(module: M, path: impl AsRef<Path>) -> Result<M> {
    let path = path.as_ref();
    let bytes = fs::read(path).map_err(|source| NnError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    from_bytes(module, bytes, path)
}

/// Loads safetensors `bytes` into `module`; `path` only names the source in errors.
pub fn from_bytes<M: Module>(mut module: M, bytes: Vec<u8>, path: &Path) -> Result<M> {
    let mut store = SafetensorsStore::from_bytes(Some(bytes))
        .allow_partial(true)
        .validate(false);
    let result = module.load_from(&mut store).map_err(|e| NnError::Corrupt {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    check(&result, path)?;
    Ok(module)
}

/// Turns the first problem of an apply result into an error (shape mismatches first, then
/// missing, then unexpected tensors), counting the rest.
fn check(result: &ApplyResult, path: &Path) -> Result<()> {
    let total = result.errors.len() + result.missing.len() + result.unused.len();
    let others = total.saturating_sub(1);
    let path = path.to_path_buf();
    if let Some(e) = result.errors.first() {
        return Err(match e {
            ApplyError::ShapeMismatch {
                path: tensor,
                expected,
                found,
            } => NnError::ShapeMismatch {
                path,
                tensor: tensor.clone(),
                expected: expected.to_vec(),
                found: found.to_vec(),
                others,
            },
            ApplyError::DTypeMismatch {
                path: tensor,
                expected,
                found,
            } => NnError::TensorLoad {
                path,
                tensor: tensor.clone(),
                message: format!("dtype {found:?} in the file, the module expects {expected:?}"),
            },
            ApplyError::AdapterError {
                path: tensor,
                message,
            }
            | ApplyError::LoadError {
                path: tensor,
                message,
            } => NnError::TensorLoad {
                path,
                tensor: tensor.clone(),
                message: message.clone(),
            },
        });
    }
    if let Some((tensor, _)) = result.missing.first() {
        return Err(NnError::MissingTensor {
            path,
            tensor: tensor.clone(),
            others,
        });
    }
    if let Some(tensor) = result.unused.first() {
        return Err(NnError::UnexpectedTensor {
            path,
            tensor: tensor.clone(),
            others,
        });
    }
    Ok(())
}
