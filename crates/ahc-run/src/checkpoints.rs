//! Numbered checkpoints in `<run>/checkpoints/`: `ckpt_<iteration>/` folders written under a
//! temporary name and renamed into place when complete, so a killed run leaves either a whole
//! checkpoint or none; `latest()` finds the newest complete one. The caller decides what goes in
//! (weights, optimizer, normalizers, RNG states, iteration) as named files.

use std::path::{Path, PathBuf};

use crate::RunError;

/// Marker file written last inside a checkpoint folder.
const COMPLETE: &str = "COMPLETE";

/// The checkpoints of one run.
pub struct Checkpoints {
    pub dir: PathBuf,
    /// Keep this many newest checkpoints (0 = all).
    pub keep: usize,
}

impl Checkpoints {
    pub fn new(run: &Path, keep: usize) -> Self {
        Self {
            dir: run.join("checkpoints"),
            keep,
        }
    }

    /// Writes a checkpoint for `iteration` from `(file name, bytes)` pairs.
    pub fn save(&self, iteration: u64, files: &[(&str, Vec<u8>)]) -> Result<PathBuf, RunError> {
        let tmp = ahc_atomic::TmpDir::beside(&self.dir.join(format!("ckpt_{iteration:08}")))?;
        for (name, bytes) in files {
            ahc_atomic::write(&tmp.path().join(name), bytes)?;
        }
        ahc_atomic::replace(&tmp.path().join(COMPLETE), iteration.to_string().as_bytes())?;
        let final_dir = tmp.commit()?;
        self.prune()?;
        Ok(final_dir)
    }

    /// Complete checkpoints, oldest first, with their iterations.
    pub fn list(&self) -> Vec<(u64, PathBuf)> {
        let Ok(entries) = std::fs::read_dir(&self.dir) else {
            return Vec::new();
        };
        let mut out: Vec<(u64, PathBuf)> = entries
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                let it = name.strip_prefix("ckpt_")?.parse().ok()?;
                e.path().join(COMPLETE).is_file().then(|| (it, e.path()))
            })
            .collect();
        out.sort();
        out
    }

    /// The newest complete checkpoint.
    pub fn latest(&self) -> Option<(u64, PathBuf)> {
        self.list().pop()
    }

    fn prune(&self) -> Result<(), RunError> {
        if self.keep == 0 {
            return Ok(());
        }
        let all = self.list();
        for (_, p) in all.iter().take(all.len().saturating_sub(self.keep)) {
            std::fs::remove_dir_all(p).map_err(|e| RunError::io(p, e))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latest_skips_incomplete_and_prunes_old() {
        let run = std::env::temp_dir().join(format!("ahc-ckpt-{}", std::process::id()));
        let c = Checkpoints::new(&run, 2);
        for it in [10, 20, 30] {
            c.save(it, &[("weights.bin", vec![it as u8; 4])]).unwrap();
        }
        assert_eq!(
            c.list().iter().map(|(i, _)| *i).collect::<Vec<_>>(),
            vec![20, 30]
        );
        // A checkpoint folder without its marker (a kill mid-write) is ignored.
        std::fs::create_dir_all(c.dir.join("ckpt_00000040")).unwrap();
        let (it, path) = c.latest().unwrap();
        assert_eq!(it, 30);
        assert_eq!(
            std::fs::read(path.join("weights.bin")).unwrap(),
            vec![30; 4]
        );
        std::fs::remove_dir_all(&run).ok();
    }
}
