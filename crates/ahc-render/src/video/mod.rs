//! Video sinks for rendered [`Frame`]s: MP4 (H.264 through an `ffmpeg` child process) and
//! animated GIF (the `gif` crate), both written atomically (temporary file, renamed on
//! `finish`; dropping an unfinished writer leaves nothing behind). Every frame of a video must
//! have the size of its first frame. [`VideoWriter::create`] picks the sink by extension.

mod gif_writer;
mod mp4;

use std::path::{Path, PathBuf};

pub use gif_writer::GifWriter;
pub use mp4::Mp4Writer;

use crate::error::{RenderError, Result};
use crate::frame::Frame;

/// Highest frame rate accepted \[frames/s\].
pub const MAX_FPS: f64 = 1000.0;

/// An MP4 or GIF writer, chosen by the path's extension.
pub enum VideoWriter {
    Mp4(Mp4Writer),
    Gif(GifWriter),
}

impl VideoWriter {
    /// A writer for `path` at `fps` frames/s: `.mp4` (ffmpeg) or `.gif` (case-insensitive);
    /// any other extension is an error naming the path.
    pub fn create(path: impl AsRef<Path>, fps: f64) -> Result<Self> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("mp4") => Ok(Self::Mp4(Mp4Writer::create(path, fps)?)),
            Some("gif") => Ok(Self::Gif(GifWriter::create(path, fps)?)),
            _ => Err(RenderError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    /// Appends one frame.
    pub fn push(&mut self, frame: &Frame) -> Result<()> {
        match self {
            Self::Mp4(w) => w.push(frame),
            Self::Gif(w) => w.push(frame),
        }
    }

    /// Completes the file and moves it into place; returns its path.
    pub fn finish(self) -> Result<PathBuf> {
        match self {
            Self::Mp4(w) => w.finish(),
            Self::Gif(w) => w.finish(),
        }
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> usize {
        match self {
            Self::Mp4(w) => w.frames(),
            Self::Gif(w) => w.frames(),
        }
    }
}

/// Checks a frame rate \[frames/s\].
pub(crate) fn check_fps(path: &Path, fps: f64) -> Result<()> {
    if fps.is_finite() && fps > 0.0 && fps <= MAX_FPS {
        Ok(())
    } else {
        Err(RenderError::BadFps {
            path: path.to_path_buf(),
            fps,
        })
    }
}

/// The size every frame of a video must have: that of its first frame.
#[derive(Debug, Default)]
pub(crate) struct FrameSize(Option<(u32, u32)>);

impl FrameSize {
    /// Records the first frame's size; errors on a later frame of another size.
    pub(crate) fn check(&mut self, path: &Path, index: usize, frame: &Frame) -> Result<()> {
        let got = (frame.width, frame.height);
        match self.0 {
            None => {
                self.0 = Some(got);
                Ok(())
            }
            Some(want) if want == got => Ok(()),
            Some((want_w, want_h)) => Err(RenderError::FrameSize {
                path: path.to_path_buf(),
                index,
                got_w: got.0,
                got_h: got.1,
                want_w,
                want_h,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_extension_names_the_path() {
        let err = VideoWriter::create("/tmp/out.avi", 30.0)
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("/tmp/out.avi") && err.contains(".mp4 or .gif"),
            "{err}"
        );
        assert!(VideoWriter::create("/tmp/no-extension", 30.0).is_err());
    }

    #[test]
    fn frame_rate_and_frame_size_are_checked() {
        let p = Path::new("v.gif");
        assert!(check_fps(p, 30.0).is_ok());
        for bad in [0.0, -1.0, f64::NAN, 1e6] {
            let err = check_fps(p, bad).unwrap_err().to_string();
            assert!(err.starts_with("v.gif: frame rate"), "{err}");
        }
        let mut size = FrameSize::default();
        size.check(p, 0, &Frame::filled(4, 2, [0; 3])).unwrap();
        size.check(p, 1, &Frame::filled(4, 2, [1; 3])).unwrap();
        let err = size
            .check(p, 2, &Frame::filled(2, 4, [0; 3]))
            .unwrap_err()
            .to_string();
        assert!(err.contains("frame 2 is 2x4, the video is 4x2"), "{err}");
    }
}
