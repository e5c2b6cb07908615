//! Atomic file writes: the bytes go to a temporary file beside the target, which is synced and
//! then renamed over it, so a reader sees the old file or the whole new one, never a part.

use std::path::Path;

use crate::error::{Error, Result};

/// Writes `bytes` to `path` atomically (`ahc_run::atomic::replace`: temporary file beside it,
/// synced, renamed; the folder must exist); errors name the file that failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    ahc_run::atomic::replace(path, bytes).map_err(|e| match e {
        ahc_run::RunError::Io { path, source } => Error::Io { path, source },
        ahc_run::RunError::Invalid { path, reason } => Error::Io {
            path,
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, reason),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;
    use std::path::PathBuf;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ahc-onnx-atomic-{tag}-{}", std::process::id()));
        fs::create_dir_all(&d).expect("temp dir");
        d
    }

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let d = temp_dir("replace");
        let p = d.join("a.bin");
        write_atomic(&p, b"old").expect("first write");
        write_atomic(&p, b"new contents").expect("second write");
        assert_eq!(fs::read(&p).expect("read"), b"new contents");
        let names: Vec<_> = fs::read_dir(&d)
            .expect("list")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(names, [std::ffi::OsString::from("a.bin")]);
        fs::remove_dir_all(&d).expect("clean up");
    }

    #[test]
    fn error_names_the_path() {
        let p = Path::new("/nonexistent-ahc-dir/sub/policy.onnx");
        let e = write_atomic(p, b"x").expect_err("the folder does not exist");
        let msg = e.to_string();
        assert!(msg.contains("/nonexistent-ahc-dir/sub/"), "{msg}");
    }
}
