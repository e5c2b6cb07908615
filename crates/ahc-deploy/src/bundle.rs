//! A deployable bundle: one folder with three files.
//!
//! ```text
//! DIR/policy.json   the PolicySpec (ahc_onnx's serde form): normalizer + MoE or MLP body
//! DIR/policy.onnx   the same network as ONNX (obs [N, 759] -> action [N, 20], gate [N, K])
//! DIR/deploy.json   the Sidecar: joints, default pose, action scale, gains, observation
//!                   scales, history length, policy rate, training SimConfig, held joints
//! ```
//!
//! Each file is written atomically (temporary file, then rename). Loading checks every file,
//! that the network's widths are the sidecar's, and that `policy.onnx` is the export of
//! `policy.json`; errors name the file and the field.

use std::path::{Path, PathBuf};

use ahc_onnx::{PolicySpec, to_onnx_bytes, write_onnx};

use crate::error::{DeployError, Result};
use crate::sidecar::Sidecar;

/// The network file.
pub const POLICY_JSON: &str = "policy.json";
/// The ONNX export of the network.
pub const POLICY_ONNX: &str = "policy.onnx";
/// The sidecar.
pub const DEPLOY_JSON: &str = "deploy.json";
/// `producer_name` of the ONNX file (what `ahc_onnx::write_onnx` writes).
const ONNX_PRODUCER: &str = "ahc-onnx";

/// A loaded, checked bundle.
#[derive(Clone, Debug, PartialEq)]
pub struct Bundle {
    /// The folder it was loaded from.
    pub dir: PathBuf,
    /// The network.
    pub spec: PolicySpec,
    /// Everything else the runtime needs.
    pub sidecar: Sidecar,
}

/// Writes the bundle into `dir` (created if missing). Nothing is written unless the spec and
/// the sidecar are valid and fit each other.
pub fn write_bundle(dir: &Path, spec: &PolicySpec, sidecar: &Sidecar) -> Result<()> {
    let json = dir.join(POLICY_JSON);
    sidecar.validate(&dir.join(DEPLOY_JSON))?;
    spec.validate()
        .map_err(|source| ahc_onnx::Error::InvalidFile {
            path: json.clone(),
            source,
        })?;
    check_fit(spec, sidecar, &json)?;
    std::fs::create_dir_all(dir).map_err(|source| DeployError::Io {
        path: dir.into(),
        source,
    })?;
    spec.write_json(&json)?;
    write_onnx(spec, dir.join(POLICY_ONNX))?;
    sidecar.write(&dir.join(DEPLOY_JSON))
}

impl Bundle {
    /// Reads and checks the bundle in `dir`.
    pub fn load(dir: impl AsRef<Path>) -> Result<Self> {
        let dir = dir.as_ref();
        if !dir.is_dir() {
            return Err(DeployError::Io {
                path: dir.into(),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "not a bundle folder (export one with `ahc export`)",
                ),
            });
        }
        let sidecar = Sidecar::read(&dir.join(DEPLOY_JSON))?;
        let json = dir.join(POLICY_JSON);
        let spec = PolicySpec::read_json(&json)?;
        check_fit(&spec, &sidecar, &json)?;
        let onnx = dir.join(POLICY_ONNX);
        let bytes = std::fs::read(&onnx).map_err(|source| DeployError::Io {
            path: onnx.clone(),
            source,
        })?;
        let want = to_onnx_bytes(&spec, ONNX_PRODUCER).map_err(ahc_onnx::Error::from)?;
        if bytes != want {
            return Err(DeployError::field(
                onnx,
                "(contents)",
                format!("{} bytes", bytes.len()),
                format!(
                    "is not the ONNX export of {POLICY_JSON} ({} bytes): export the bundle again",
                    want.len()
                ),
            ));
        }
        Ok(Self {
            dir: dir.into(),
            spec,
            sidecar,
        })
    }
}

/// The network's input and action widths must be the sidecar's.
fn check_fit(spec: &PolicySpec, sidecar: &Sidecar, json: &Path) -> Result<()> {
    if spec.input_dim() != sidecar.input_dim {
        return Err(DeployError::field(
            json,
            "normalizer.mean (input width)",
            spec.input_dim(),
            format!(
                "must be deploy.json's input_dim = {} ((history_len {} + 1) x {})",
                sidecar.input_dim, sidecar.history_len, sidecar.proprio_dim
            ),
        ));
    }
    if spec.action_dim() != sidecar.action_dim {
        return Err(DeployError::field(
            json,
            "action width (last layer's out_dim)",
            spec.action_dim(),
            format!("must be deploy.json's action_dim = {}", sidecar.action_dim),
        ));
    }
    Ok(())
}
