//! Atomic file writes for the bundle's own files: the bytes go to a hidden temporary file in
//! the same folder, which is synced and renamed over the target, so a reader sees the old file
//! or the whole new one, never a part.

use std::fs;
use std::io::Write;
use std::path::Path;

use crate::error::{DeployError, Result};

/// Writes `bytes` to `path` atomically; errors name the file that failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| DeployError::Io { path: p, source }
    };
    let Some(name) = path.file_name() else {
        return Err(io(path)(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file path",
        )));
    };
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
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
