//! MP4 sink: raw `rgb24` frames piped into an `ffmpeg` child that encodes H.264 (`libx264`,
//! `yuv420p`, CRF 20, `+faststart`) at the given frame rate. yuv420p needs even sides: an odd
//! width or height is padded by one pixel. ffmpeg is started at the first frame (it needs the
//! size) and writes a temporary file that `finish` renames into place.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use super::{FrameSize, check_fps};
use crate::error::{RenderError, Result};
use crate::frame::Frame;
use ahc_atomic::{TmpFile, ensure_parent};

const TOOL: &str = "ffmpeg";
/// Characters of ffmpeg's error output kept in an error message.
const STDERR_TAIL: usize = 1500;

/// Whether `name` is an executable file in one of the `PATH` folders.
pub(crate) fn on_path(name: &str) -> bool {
    use std::os::unix::fs::PermissionsExt;
    let executable = |p: &Path| {
        p.metadata()
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    };
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| executable(&dir.join(name))))
}

struct Encoder {
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Option<JoinHandle<String>>,
}

pub struct Mp4Writer {
    /// The encoder program (`ffmpeg`).
    tool: &'static str,
    /// The temporary output (None once committed).
    tmp: Option<TmpFile>,
    target: PathBuf,
    fps: f64,
    encoder: Option<Encoder>,
    size: FrameSize,
    frames: usize,
    /// Set when ffmpeg stopped on an error: the video cannot be completed.
    failed: bool,
}

impl Mp4Writer {
    /// A writer for `path` at `fps` frames/s; errors if ffmpeg is not on `PATH`.
    pub fn create(path: impl AsRef<Path>, fps: f64) -> Result<Self> {
        Self::with_tool(path.as_ref(), fps, TOOL)
    }

    /// As [`Mp4Writer::create`] with another ffmpeg-compatible program.
    pub(crate) fn with_tool(path: &Path, fps: f64, tool: &'static str) -> Result<Self> {
        check_fps(path, fps)?;
        if !on_path(tool) {
            return Err(RenderError::ToolMissing {
                tool,
                path: path.to_path_buf(),
            });
        }
        ensure_parent(path)?;
        Ok(Self {
            tool,
            tmp: Some(TmpFile::beside(path)?),
            target: path.to_path_buf(),
            fps,
            encoder: None,
            size: FrameSize::default(),
            frames: 0,
            failed: false,
        })
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    fn path(&self) -> &Path {
        &self.target
    }

    fn spawn(&self, width: u32, height: u32) -> Result<Encoder> {
        let tmp = self.tmp.as_ref().expect("the temporary lives until finish");
        let mut cmd = Command::new(self.tool);
        cmd.args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
            .args(["-s", &format!("{width}x{height}")])
            .args(["-framerate", &format!("{}", self.fps)])
            .args(["-i", "pipe:0"]);
        if width % 2 == 1 || height % 2 == 1 {
            cmd.args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]);
        }
        cmd.args(["-c:v", "libx264", "-preset", "veryfast", "-crf", "20"])
            .args([
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ])
            .arg(tmp.path())
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                RenderError::ToolMissing {
                    tool: self.tool,
                    path: self.path().to_path_buf(),
                }
            } else {
                RenderError::io(self.path(), "could not start ffmpeg")(e)
            }
        })?;
        let stdin = child.stdin.take();
        // Read ffmpeg's messages on a thread so a chatty encoder cannot block on a full pipe.
        let stderr = child.stderr.take().map(|mut err| {
            std::thread::spawn(move || {
                let mut s = String::new();
                let _ = err.read_to_string(&mut s);
                s
            })
        });
        Ok(Encoder {
            child,
            stdin,
            stderr,
        })
    }

    /// Appends one frame (the first one fixes the video's size).
    pub fn push(&mut self, frame: &Frame) -> Result<()> {
        let path = self.path().to_path_buf();
        if self.failed {
            return Err(self.failed_err());
        }
        self.size.check(&path, self.frames, frame)?;
        if self.encoder.is_none() {
            self.encoder = Some(self.spawn(frame.width, frame.height)?);
        }
        let enc = self.encoder.as_mut().expect("spawned above");
        let stdin = enc.stdin.as_mut().expect("stdin is open until finish");
        if let Err(e) = stdin.write_all(&frame.rgb) {
            // ffmpeg exited early: its own message says why.
            self.failed = true;
            let reason = self.stop_with_messages();
            return Err(RenderError::Encoder {
                tool: self.tool,
                path,
                reason: format!(
                    "writing frame {}: {e}; {} said: {reason}",
                    self.frames, self.tool
                ),
            });
        }
        self.frames += 1;
        Ok(())
    }

    fn failed_err(&self) -> RenderError {
        RenderError::Encoder {
            tool: self.tool,
            path: self.target.clone(),
            reason: "it stopped on an earlier error; the video is incomplete".to_string(),
        }
    }

    /// Closes ffmpeg's input, waits for it, and returns its status line and message tail.
    fn stop_with_messages(&mut self) -> String {
        let Some(mut enc) = self.encoder.take() else {
            return "not started".to_string();
        };
        drop(enc.stdin.take());
        let status = enc.child.wait();
        let messages = enc
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        let tail: String = {
            let t = messages.trim();
            let skip = t.chars().count().saturating_sub(STDERR_TAIL);
            t.chars().skip(skip).collect()
        };
        match status {
            Ok(s) if s.success() => String::new(),
            Ok(s) => format!("{s}: {tail}"),
            Err(e) => format!("could not wait for ffmpeg: {e}: {tail}"),
        }
    }

    /// Ends the stream, waits for ffmpeg and moves the MP4 into place.
    pub fn finish(mut self) -> Result<PathBuf> {
        let path = self.path().to_path_buf();
        if self.failed {
            return Err(self.failed_err());
        }
        if self.frames == 0 {
            return Err(RenderError::NoFrames { path });
        }
        let failure = self.stop_with_messages();
        if !failure.is_empty() {
            return Err(RenderError::Encoder {
                tool: self.tool,
                path,
                reason: failure,
            });
        }
        let tmp = self.tmp.take().expect("the temporary lives until finish");
        Ok(tmp.commit()?)
    }
}

impl Drop for Mp4Writer {
    fn drop(&mut self) {
        // An unfinished video: stop ffmpeg; the temporary file is removed by `TmpFile`.
        if let Some(mut enc) = self.encoder.take() {
            drop(enc.stdin.take());
            let _ = enc.child.kill();
            let _ = enc.child.wait();
            if let Some(h) = enc.stderr.take() {
                let _ = h.join();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_path_finds_sh_and_not_a_made_up_name() {
        assert!(on_path("sh"));
        assert!(!on_path("ahc-no-such-program-4711"));
    }

    #[test]
    fn a_missing_encoder_is_named_with_the_setup_script() {
        let err = Mp4Writer::with_tool(Path::new("out/v.mp4"), 30.0, "ahc-no-such-ffmpeg")
            .err()
            .expect("no such program")
            .to_string();
        assert!(
            err.contains("ahc-no-such-ffmpeg was not found on PATH"),
            "{err}"
        );
        assert!(
            err.contains("out/v.mp4") && err.contains("scripts/setup-render.sh"),
            "{err}"
        );
    }

    #[test]
    fn an_encoder_that_fails_is_reported_with_its_status() {
        // `false` accepts no input and exits 1: the write or the wait reports it.
        let dir = std::env::temp_dir().join(format!("ahc-render-false-{}", std::process::id()));
        let path = dir.join("v.mp4");
        let mut w = Mp4Writer::with_tool(&path, 30.0, "false").unwrap();
        let frame = Frame::filled(64, 64, [1, 2, 3]);
        let pushed = (0..50).try_for_each(|_| w.push(&frame));
        let err = match pushed {
            Err(e) => {
                let again = w.push(&frame).unwrap_err().to_string();
                assert!(again.contains("stopped on an earlier error"), "{again}");
                e
            }
            Ok(()) => w.finish().unwrap_err(),
        }
        .to_string();
        assert!(err.starts_with("false failed writing"), "{err}");
        assert!(err.contains("exit status: 1"), "{err}");
        assert!(!path.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
