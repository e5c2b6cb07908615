//! Atomic file writes for the bundle's own files: the bytes go to a hidden temporary file in
//! the same folder, which is synced and renamed over the target, so a reader sees the old file
//! or the whole new one, never a part.

use std::path::Path;

use crate::error::{DeployError, Result};

/// Writes `bytes` to `path` atomically (`ahc_run::atomic::replace`: temporary file beside it,
/// synced, renamed; the folder must exist); errors name the file that failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    ahc_run::atomic::replace(path, bytes).map_err(|e| match e {
        ahc_run::RunError::Io { path, source } => DeployError::Io { path, source },
        ahc_run::RunError::Invalid { path, reason } => DeployError::Io {
            path,
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, reason),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("ahc-deploy-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).expect("temp dir");
        let p = dir.join("deploy.json");
        write_atomic(&p, b"old").expect("first write");
        write_atomic(&p, b"new").expect("second write");
        assert_eq!(fs::read(&p).expect("read"), b"new");
        let names: Vec<_> = fs::read_dir(&dir)
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names, [std::ffi::OsString::from("deploy.json")]);
        fs::remove_dir_all(&dir).expect("clean up");
    }

    #[test]
    fn error_names_the_missing_folder() {
        let e = write_atomic(Path::new("/nonexistent-ahc-deploy/x/deploy.json"), b"x")
            .expect_err("no such folder");
        assert!(e.to_string().contains("/nonexistent-ahc-deploy/x/"), "{e}");
    }
}
