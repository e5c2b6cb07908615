//! Atomic file writes: the bytes go to a temporary file beside the target, which is synced and
//! then renamed over it, so a reader sees the old file or the whole new one, never a part.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Writes `bytes` to `path` atomically; errors name the file that failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path.file_name().ok_or_else(|| Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"),
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp: PathBuf = path.with_file_name(tmp_name);
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| Error::Io { path: p, source }
    };
    let written = fs::File::create(&tmp)
        .and_then(|mut f| {
            f.write_all(bytes)?;
            f.sync_all()
        })
        .map_err(io(&tmp));
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    fs::rename(&tmp, path).map_err(|e| {
        let _ = fs::remove_file(&tmp);
        io(path)(e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
