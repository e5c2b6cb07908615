//! A self-describing run directory, written before the first step:
//! `config.toml` (the resolved config, as given by the caller), `meta.json` (seed, command line,
//! git commit and dirty flag, crate version, start time, host threads), then `metrics.csv`,
//! `tb/` and `checkpoints/` as the run goes.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::RunError;

/// Provenance of a run.
#[derive(Clone, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct RunMeta {
    pub seed: u64,
    pub command: Vec<String>,
    pub git_commit: Option<String>,
    pub git_dirty: Option<bool>,
    pub ahc_version: String,
    pub mujoco_version: String,
    pub started_unix: u64,
    pub threads: usize,
}

/// A run's folder.
pub struct RunDir {
    pub path: PathBuf,
}

/// `git rev-parse HEAD` and whether the tree has uncommitted changes, if git is there.
pub fn git_state(repo: &Path) -> (Option<String>, Option<bool>) {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(repo)
            .output()
            .ok()
            .filter(|o| o.status.success())
    };
    let commit =
        run(&["rev-parse", "HEAD"]).map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let dirty =
        run(&["status", "--porcelain", "--untracked-files=no"]).map(|o| !o.stdout.is_empty());
    (commit, dirty)
}

impl RunDir {
    /// Creates `path` and writes `config.toml` and `meta.json`; refuses to reuse a folder that
    /// already holds a run (resume opens it with [`RunDir::open`]).
    pub fn create(path: &Path, config_toml: &str, meta: &RunMeta) -> Result<Self, RunError> {
        if path.join("meta.json").exists() {
            return Err(RunError::Invalid {
                path: path.into(),
                reason:
                    "already holds a run: pass --resume to continue it, or choose another --out"
                        .into(),
            });
        }
        std::fs::create_dir_all(path).map_err(|e| RunError::io(path, e))?;
        ahc_atomic::write(&path.join("config.toml"), config_toml.as_bytes())?;
        let json = serde_json::to_vec_pretty(meta).expect("meta serializes");
        ahc_atomic::write(&path.join("meta.json"), &json)?;
        Ok(Self { path: path.into() })
    }

    /// Opens an existing run for resuming; errors name what is missing.
    pub fn open(path: &Path) -> Result<(Self, String, RunMeta), RunError> {
        let cfg_path = path.join("config.toml");
        let config = std::fs::read_to_string(&cfg_path).map_err(|e| RunError::io(&cfg_path, e))?;
        let meta_path = path.join("meta.json");
        let text = std::fs::read(&meta_path).map_err(|e| RunError::io(&meta_path, e))?;
        let meta = serde_json::from_slice(&text).map_err(|e| RunError::Invalid {
            path: meta_path.clone(),
            reason: e.to_string(),
        })?;
        Ok((Self { path: path.into() }, config, meta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn create_then_open_and_refuse_overwrite() {
        let dir = std::env::temp_dir().join(format!("ahc-run-{}", std::process::id()));
        let meta = RunMeta {
            seed: 7,
            command: vec!["ahc".into(), "train".into()],
            git_commit: None,
            git_dirty: None,
            ahc_version: "0.1.0".into(),
            mujoco_version: "3.17.0".into(),
            started_unix: 0,
            threads: 2,
        };
        RunDir::create(&dir, "task = \"walk\"\n", &meta).unwrap();
        let err = RunDir::create(&dir, "", &meta).err().unwrap().to_string();
        assert!(err.contains("--resume"), "{err}");
        let (_, cfg, m) = RunDir::open(&dir).unwrap();
        assert_eq!((cfg.as_str(), m), ("task = \"walk\"\n", meta));
        std::fs::remove_dir_all(&dir).ok();
        let (commit, _) = git_state(Path::new(env!("CARGO_MANIFEST_DIR")));
        if let Some(c) = commit {
            assert_eq!(c.len(), 40, "a full commit hash");
        }
    }
}
