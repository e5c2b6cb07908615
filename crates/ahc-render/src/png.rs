//! `write_png`: a [`Frame`] as an 8-bit RGB PNG, written atomically.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{RenderError, Result};
use crate::frame::Frame;
use ahc_atomic::{TmpFile, ensure_parent};

/// Writes `frame` to `path` as PNG (temporary file, then rename); returns the path.
pub fn write_png(frame: &Frame, path: impl AsRef<Path>) -> Result<PathBuf> {
    let path = path.as_ref();
    ensure_parent(path)?;
    let tmp = TmpFile::beside(path)?;
    let file =
        File::create(tmp.path()).map_err(RenderError::io(path, "could not create the PNG"))?;
    let encode_err = |e: png::EncodingError| RenderError::Encoder {
        tool: "png",
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let mut out = BufWriter::new(file);
    {
        let mut enc = png::Encoder::new(&mut out, frame.width, frame.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(encode_err)?;
        writer.write_image_data(&frame.rgb).map_err(encode_err)?;
        writer.finish().map_err(encode_err)?;
    }
    out.flush()
        .map_err(RenderError::io(path, "could not write the PNG"))?;
    drop(out);
    Ok(tmp.commit()?)
}
