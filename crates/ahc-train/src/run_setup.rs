//! What every training stage does before its first step: create the run directory (resolved
//! config, seed, git commit and dirty flag, versions) or, on resume, open it, check that the
//! config is the run's own and find the newest complete checkpoint.

use crate::error::{Result, TrainError};
use std::path::Path;

use ahc_run::checkpoints::Checkpoints;
use ahc_run::run_dir::{RunDir, RunMeta, git_state};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Provenance of a new run started now.
pub fn run_meta(seed: u64, command: Vec<String>) -> RunMeta {
    let (git_commit, git_dirty) = git_state(&ahc_sim::paths::repo_root());
    RunMeta {
        seed,
        command,
        git_commit,
        git_dirty,
        ahc_version: env!("CARGO_PKG_VERSION").into(),
        mujoco_version: "3.17.0".into(),
        started_unix: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs()),
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

/// Creates `out` for `cfg` (new run: iteration 0) or reopens it (`resume`: the iteration of the
/// newest complete checkpoint, 0 if none). A resumed run must be given its own config.
pub fn open_run<C>(
    cfg: &C,
    seed: u64,
    out: &Path,
    resume: bool,
    command: Vec<String>,
) -> Result<(RunDir, u64)>
where
    C: Serialize + DeserializeOwned + PartialEq,
{
    if resume {
        let (run, text, _) = RunDir::open(out)?;
        let saved: C =
            toml::from_str(&text).map_err(|e| format!("{}/config.toml: {e}", out.display()))?;
        if &saved != cfg {
            return Err(TrainError::run(
                out,
                "resume uses the run's own config.toml; drop --config/--set when resuming",
            ));
        }
        let start = Checkpoints::new(out, 0).latest().map_or(0, |(it, _)| it);
        Ok((run, start))
    } else {
        let text = toml::to_string(cfg)
            .map_err(|e| TrainError::Shape(format!("the config as TOML: {e}")))?;
        let run = RunDir::create(out, &text, &run_meta(seed, command))?;
        Ok((run, 0))
    }
}

/// Reads a run's `config.toml` as `C`; errors name the file.
pub fn read_config<C: DeserializeOwned>(run: &Path) -> Result<C> {
    let p = run.join("config.toml");
    let text = std::fs::read_to_string(&p).map_err(TrainError::at(&p))?;
    toml::from_str(&text).map_err(TrainError::at(&p))
}

/// Reads a JSON running-normalizer state of width `dim` from `dir/name`.
pub fn read_norm(dir: &Path, name: &str, dim: usize) -> Result<ahc_nn::RunningNorm> {
    let p = dir.join(name);
    let text = std::fs::read(&p).map_err(TrainError::at(&p))?;
    let state: Vec<f64> = serde_json::from_slice(&text).map_err(TrainError::at(&p))?;
    ahc_nn::RunningNorm::from_vec(dim, &state).map_err(TrainError::at(&p))
}

/// A checkpoint's file with what a resumed run needs to continue bit for bit besides weights,
/// optimizers and normalizers (env states, RNG-carrying episodes, adapted rates), as CBOR.
/// Shipped policies leave it out: a resume then starts new episodes.
pub const RUN_STATE_FILE: &str = "run_state.cbor";

/// `state` as the bytes of [`RUN_STATE_FILE`].
pub fn run_state_bytes<T: Serialize>(state: &T) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    ciborium::into_writer(state, &mut bytes)
        .map_err(|e| TrainError::Shape(format!("run state as CBOR: {e}")))?;
    Ok(bytes)
}

/// The [`RUN_STATE_FILE`] of checkpoint `dir`, or `None` (with a line on stderr saying what
/// that means) when the checkpoint has none.
pub fn read_run_state<T: DeserializeOwned>(dir: &Path) -> Result<Option<T>> {
    let path = dir.join(RUN_STATE_FILE);
    match std::fs::read(&path) {
        Ok(bytes) => ciborium::from_reader(bytes.as_slice())
            .map(Some)
            .map_err(TrainError::at(&path)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!(
                "{}: absent (a shipped or older checkpoint): the envs start new episodes, so \
                 the run goes on like, not exactly as, an uninterrupted one",
                path.display()
            );
            Ok(None)
        }
        Err(e) => Err(TrainError::file(&path, e)),
    }
}

/// A running normalizer's state as JSON bytes.
pub fn norm_bytes(n: &ahc_nn::RunningNorm) -> Vec<u8> {
    serde_json::to_vec(&n.to_vec()).expect("f64 vector serializes")
}

/// Restores an optimizer state saved in a checkpoint (`dir/file`, `optim_state` bytes). One
/// rule for every stage: a resume goes on with the Adam moments it saved, and a checkpoint
/// without them is refused with an error naming the file (a fresh Adam would not continue
/// the run as if it had never stopped).
pub fn restore_optimizer(
    optim: &mut burn::optim::ModuleOptimizer,
    dir: &Path,
    file: &str,
) -> Result<()> {
    Ok(ahc_nn::optim_state::load(optim, &dir.join(file))?)
}
