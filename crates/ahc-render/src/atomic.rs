//! Files written atomically: the content goes to a temporary file beside the target
//! (`.NAME.PID-N.tmp`, same folder so the rename stays on one file system) and is renamed over
//! the target when complete. A [`TmpFile`] dropped before [`TmpFile::commit`] removes itself, so
//! a failed or abandoned write leaves neither a partial target nor a stray temporary.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{RenderError, Result};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary path for `target`, removed on drop unless committed.
#[derive(Debug)]
pub(crate) struct TmpFile {
    tmp: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl TmpFile {
    /// Reserves a temporary name beside `target` (nothing is created yet).
    pub(crate) fn beside(target: &Path) -> Self {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".to_string());
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = target.with_file_name(format!(".{name}.{}-{n}.tmp", std::process::id()));
        Self {
            tmp,
            target: target.to_path_buf(),
            committed: false,
        }
    }

    pub(crate) fn path(&self) -> &Path {
        &self.tmp
    }

    /// Renames the temporary file over the target.
    pub(crate) fn commit(mut self) -> Result<PathBuf> {
        std::fs::rename(&self.tmp, &self.target).map_err(RenderError::io(
            self.target.clone(),
            "could not move the finished file into place",
        ))?;
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for TmpFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Creates the target's folder when it has one that does not exist yet.
pub(crate) fn ensure_parent(target: &Path) -> Result<()> {
    match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && !dir.is_dir() => std::fs::create_dir_all(dir)
            .map_err(RenderError::io(dir, "could not create the output folder")),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncommitted_temporaries_are_removed_and_committed_ones_renamed() {
        let dir = std::env::temp_dir().join(format!("ahc-render-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("a.bin");
        {
            let t = TmpFile::beside(&target);
            std::fs::write(t.path(), b"partial").unwrap();
            assert!(t.path().exists());
        }
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "temporary left behind"
        );
        let t = TmpFile::beside(&target);
        std::fs::write(t.path(), b"done").unwrap();
        let tmp = t.path().to_path_buf();
        assert_eq!(t.commit().unwrap(), target);
        assert_eq!(std::fs::read(&target).unwrap(), b"done");
        assert!(!tmp.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
