//! The one atomic writer of ahc. Every file or folder the project writes for someone to read
//! later (checkpoints, configs, metrics summaries, charts, videos, ONNX models, motion clips)
//! goes through here: the content is written under a temporary name beside the target (same
//! folder, so the rename stays on one file system), synced to disk, and renamed over the target
//! when complete. A reader, or a run resumed after SIGKILL, sees the old target or the whole new
//! one, never a part.
//!
//! Temporary names are `.NAME.PID-N.tmp`: the process id and a per-process counter, so two
//! threads (or two processes) writing the same target never share a temporary. A [`TmpFile`] or
//! [`TmpDir`] dropped before its `commit` removes what it wrote, so a failed or abandoned write
//! leaves neither a partial target nor a stray temporary.
//!
//! Errors are [`WriteError`]: the path that failed, what was being done, and the OS error. Each
//! crate turns it into its own error type with a `From` impl.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A failed atomic write: the path, the step that failed, the OS error.
#[derive(Debug)]
pub struct WriteError {
    pub path: PathBuf,
    /// The step, e.g. "could not create the folder".
    pub action: &'static str,
    pub source: std::io::Error,
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {}: {}",
            self.action,
            self.path.display(),
            self.source
        )
    }
}

impl std::error::Error for WriteError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

fn err(path: &Path, action: &'static str) -> impl FnOnce(std::io::Error) -> WriteError {
    let path = path.to_path_buf();
    move |source| WriteError {
        path,
        action,
        source,
    }
}

/// The unique temporary name beside `target`: `.NAME.PID-N.tmp` in the same folder. Errors when
/// `target` names no file (e.g. `/` or `..`).
fn temporary_beside(target: &Path) -> Result<PathBuf, WriteError> {
    let name = target.file_name().ok_or_else(|| WriteError {
        path: target.to_path_buf(),
        action: "not a file path:",
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "it has no file name"),
    })?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    Ok(target.with_file_name(format!(
        ".{}.{}-{n}.tmp",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Creates the folder `path` will be written in when it has one that does not exist yet.
pub fn ensure_parent(path: &Path) -> Result<(), WriteError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && !dir.is_dir() => {
            std::fs::create_dir_all(dir).map_err(err(dir, "could not create the folder"))
        }
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically, creating its folder first.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    ensure_parent(path)?;
    replace(path, bytes)
}

/// Replaces `path` atomically with `bytes`; its folder must exist. On failure the target is
/// untouched and no temporary is left.
pub fn replace(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let tmp = TmpFile::beside(path)?;
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp.path())
        .map_err(err(path, "could not create a temporary file for"))?;
    // Synced through the handle that wrote it (`TmpFile::commit` reopens, for streams
    // written by others).
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(err(path, "could not write"))?;
    drop(file);
    tmp.0.rename_into_place().map(|_| ())
}

/// A reserved temporary path beside `target`, a file or a folder, removed on drop unless
/// renamed into place: the one mechanism under [`TmpFile`] and [`TmpDir`].
#[derive(Debug)]
struct Temporary {
    tmp: PathBuf,
    target: PathBuf,
    is_dir: bool,
    committed: bool,
}

impl Temporary {
    fn beside(target: &Path, is_dir: bool) -> Result<Self, WriteError> {
        Ok(Self {
            tmp: temporary_beside(target)?,
            target: target.to_path_buf(),
            is_dir,
            committed: false,
        })
    }

    fn rename_into_place(mut self) -> Result<PathBuf, WriteError> {
        std::fs::rename(&self.tmp, &self.target).map_err(err(
            &self.target,
            "could not move the finished result into place at",
        ))?;
        self.committed = true;
        Ok(std::mem::take(&mut self.target))
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.committed {
            let _ = if self.is_dir {
                std::fs::remove_dir_all(&self.tmp)
            } else {
                std::fs::remove_file(&self.tmp)
            };
        }
    }
}

/// A temporary file beside its target, for writers that stream (PNG encoders, video encoders,
/// an external `ffmpeg`): write to [`TmpFile::path`], then [`TmpFile::commit`]. Removed on drop
/// unless committed.
#[derive(Debug)]
pub struct TmpFile(Temporary);

impl TmpFile {
    /// Reserves a unique temporary name beside `target` (nothing is created yet).
    pub fn beside(target: &Path) -> Result<Self, WriteError> {
        Temporary::beside(target, false).map(Self)
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.0.tmp
    }

    /// Syncs the finished temporary file to disk and renames it over the target.
    pub fn commit(self) -> Result<PathBuf, WriteError> {
        std::fs::File::open(self.path())
            .and_then(|f| f.sync_all())
            .map_err(err(
                &self.0.target,
                "could not sync the finished temporary of",
            ))?;
        self.0.rename_into_place()
    }
}

/// A temporary folder beside its target (a checkpoint written file by file): created at once,
/// filled with [`replace`] under [`TmpDir::path`], then [`TmpDir::commit`] replaces the target
/// folder. Removed with its contents on drop unless committed.
#[derive(Debug)]
pub struct TmpDir(Temporary);

impl TmpDir {
    /// Creates a unique empty temporary folder beside `target` (and `target`'s parent).
    pub fn beside(target: &Path) -> Result<Self, WriteError> {
        ensure_parent(target)?;
        let t = Temporary::beside(target, true)?;
        std::fs::create_dir(&t.tmp).map_err(err(&t.tmp, "could not create the folder"))?;
        Ok(Self(t))
    }

    /// Where to write the folder's files.
    pub fn path(&self) -> &Path {
        &self.0.tmp
    }

    /// Replaces the target folder (removing an old one of the same name) with this one. The
    /// files inside were synced as they were written through [`replace`].
    pub fn commit(self) -> Result<PathBuf, WriteError> {
        let target = &self.0.target;
        if target.exists() {
            std::fs::remove_dir_all(target)
                .map_err(err(target, "could not remove the old folder"))?;
        }
        self.0.rename_into_place()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ahc-atomic-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn write_creates_the_folder_replaces_and_leaves_no_temporary() {
        let d = scratch("write");
        let p = d.join("a/b.json");
        write(&p, b"one").unwrap();
        write(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(names(&d.join("a")), ["b.json"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn replace_needs_the_folder_and_the_error_names_the_file() {
        let p = Path::new("/nonexistent-ahc-atomic/sub/policy.onnx");
        let e = replace(p, b"x").unwrap_err();
        assert!(
            e.to_string()
                .contains("/nonexistent-ahc-atomic/sub/policy.onnx"),
            "{e}"
        );
        let e = replace(Path::new("/"), b"x").unwrap_err();
        assert!(e.to_string().contains("not a file path"), "{e}");
    }

    #[test]
    fn temporaries_are_unique_within_a_process() {
        let target = Path::new("/tmp/x.bin");
        let a = TmpFile::beside(target).unwrap();
        let b = TmpFile::beside(target).unwrap();
        assert_ne!(a.path(), b.path());
        assert_eq!(a.path().parent(), target.parent());
    }

    #[test]
    fn uncommitted_files_and_folders_are_removed_committed_ones_renamed() {
        let d = scratch("drop");
        std::fs::create_dir_all(&d).unwrap();
        let target = d.join("a.bin");
        {
            let t = TmpFile::beside(&target).unwrap();
            std::fs::write(t.path(), b"partial").unwrap();
        }
        assert!(names(&d).is_empty(), "temporary left behind");
        let t = TmpFile::beside(&target).unwrap();
        std::fs::write(t.path(), b"done").unwrap();
        assert_eq!(t.commit().unwrap(), target);
        assert_eq!(std::fs::read(&target).unwrap(), b"done");

        let folder = d.join("ckpt");
        {
            let t = TmpDir::beside(&folder).unwrap();
            replace(&t.path().join("w"), b"partial").unwrap();
        }
        assert_eq!(names(&d), ["a.bin"], "temporary folder left behind");
        for content in [b"old", b"new"] {
            let t = TmpDir::beside(&folder).unwrap();
            replace(&t.path().join("w"), content).unwrap();
            t.commit().unwrap();
        }
        assert_eq!(std::fs::read(folder.join("w")).unwrap(), b"new");
        assert_eq!(names(&d), ["a.bin", "ckpt"]);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
