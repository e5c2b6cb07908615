//! GIF sink (the `gif` crate): each frame quantized to its own 256-colour palette (NeuQuant at
//! speed [`QUANT_SPEED`]), looping forever, frame delay `round(100 / fps)` centiseconds (GIF's
//! unit; at least 2, since viewers slow shorter delays down to 10). Sides up to 65535 pixels.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::{FrameSize, check_fps};
use crate::error::{RenderError, Result};
use crate::frame::Frame;
use ahc_atomic::{TmpFile, ensure_parent};

/// NeuQuant speed, 1 (best) to 30 (fastest).
pub const QUANT_SPEED: i32 = 10;

pub struct GifWriter {
    tmp: Option<TmpFile>,
    target: PathBuf,
    /// Frame delay \[1/100 s\].
    delay: u16,
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    size: FrameSize,
    frames: usize,
}

impl GifWriter {
    /// A writer for `path` at `fps` frames/s (the delay is rounded to 1/100 s).
    pub fn create(path: impl AsRef<Path>, fps: f64) -> Result<Self> {
        let path = path.as_ref();
        check_fps(path, fps)?;
        ensure_parent(path)?;
        let delay = (100.0 / fps).round().clamp(2.0, f64::from(u16::MAX)) as u16;
        Ok(Self {
            tmp: Some(TmpFile::beside(path)?),
            target: path.to_path_buf(),
            delay,
            encoder: None,
            size: FrameSize::default(),
            frames: 0,
        })
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The frame delay \[1/100 s\].
    pub fn delay_centis(&self) -> u16 {
        self.delay
    }

    fn encode_err(&self, e: impl std::fmt::Display) -> RenderError {
        RenderError::Encoder {
            tool: "gif",
            path: self.target.clone(),
            reason: e.to_string(),
        }
    }

    fn open(&self, width: u16, height: u16) -> Result<gif::Encoder<BufWriter<File>>> {
        let tmp = self.tmp.as_ref().expect("the temporary lives until finish");
        let file = File::create(tmp.path())
            .map_err(RenderError::io(&self.target, "could not create the GIF"))?;
        let mut enc = gif::Encoder::new(BufWriter::new(file), width, height, &[])
            .map_err(|e| self.encode_err(e))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| self.encode_err(e))?;
        Ok(enc)
    }

    /// Appends one frame (the first one fixes the animation's size).
    pub fn push(&mut self, frame: &Frame) -> Result<()> {
        self.size.check(&self.target, self.frames, frame)?;
        let (Ok(w), Ok(h)) = (u16::try_from(frame.width), u16::try_from(frame.height)) else {
            return Err(self.encode_err(format!(
                "a {}x{} frame is larger than GIF's 65535 pixels a side",
                frame.width, frame.height
            )));
        };
        if self.encoder.is_none() {
            self.encoder = Some(self.open(w, h)?);
        }
        let mut gif_frame = gif::Frame::from_rgb_speed(w, h, &frame.rgb, QUANT_SPEED);
        gif_frame.delay = self.delay;
        let result = self
            .encoder
            .as_mut()
            .expect("opened above")
            .write_frame(&gif_frame);
        result.map_err(|e| self.encode_err(e))?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the trailer and moves the GIF into place.
    pub fn finish(mut self) -> Result<PathBuf> {
        let Some(enc) = self.encoder.take() else {
            return Err(RenderError::NoFrames {
                path: self.target.clone(),
            });
        };
        let mut out = enc.into_inner().map_err(|e| self.encode_err(e))?;
        out.flush()
            .map_err(RenderError::io(&self.target, "could not write the GIF"))?;
        drop(out);
        let tmp = self.tmp.take().expect("the temporary lives until finish");
        Ok(tmp.commit()?)
    }
}
