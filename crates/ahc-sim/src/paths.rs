//! Where the files that `make setup` installs live.
//!
//! The repository root is baked in at build time (`AHC_ROOT`, set by `.cargo/config.toml`);
//! `$AHC_G1_XML` overrides the model path at run time.

use std::path::PathBuf;

/// The repository root this binary was built from.
pub fn repo_root() -> PathBuf {
    PathBuf::from(option_env!("AHC_ROOT").unwrap_or("."))
}

/// The project-local folder that `scripts/setup.sh` fills.
pub fn deps_dir() -> PathBuf {
    repo_root().join(".deps")
}

/// mjlab's `g1.xml`: `$AHC_G1_XML` if set, else the copy under `.deps/`.
pub fn default_g1_xml() -> PathBuf {
    if let Some(p) = std::env::var_os("AHC_G1_XML") {
        return PathBuf::from(p);
    }
    deps_dir().join("py/mjlab/asset_zoo/robots/unitree_g1/xmls/g1.xml")
}
