//! Atomic replacement of a file: write a temporary file beside it, flush it to disk, rename it
//! over the target. A reader (or a resumed run after SIGKILL) sees the old file or the new one,
//! never a mixture.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::RunError;

/// The temporary name used while writing `path`.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp{}", std::process::id()))
}

/// Writes `bytes` to `path` atomically (creating parent folders).
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| RunError::io(dir, e))?;
    }
    replace(path, bytes)
}

/// Replaces `path` atomically; its folder must exist. On failure the temporary file is removed
/// and the target is untouched.
pub fn replace(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    if path.file_name().is_none() {
        return Err(RunError::Invalid {
            path: path.to_path_buf(),
            reason: "not a file path".into(),
        });
    }
    let tmp = temp_path(path);
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(RunError::io(&tmp, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        RunError::io(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("ahc-atomic-{}", std::process::id()));
        let p = dir.join("a/b.json");
        write(&p, b"one").unwrap();
        write(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(!temp_path(&p).exists());
        std::fs::remove_dir_all(&dir).ok();
    }
}
