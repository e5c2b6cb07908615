//! One rendered image: `width x height` pixels, 8-bit RGB, rows top first, `rgb.len() = 3 w h`.

use crate::error::{RenderError, Result};

#[derive(Clone, PartialEq, Eq)]
pub struct Frame {
    /// Image width \[pixels\].
    pub width: u32,
    /// Image height \[pixels\].
    pub height: u32,
    /// Row-major RGB bytes, top row first: pixel (x, y) starts at `3 (y w + x)`.
    pub rgb: Vec<u8>,
}

/// Size and a checksum only: the bytes would flood assertion messages.
impl std::fmt::Debug for Frame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sum: u64 = self.rgb.iter().map(|&b| u64::from(b)).sum();
        write!(f, "Frame({}x{}, byte sum {sum})", self.width, self.height)
    }
}

impl Frame {
    /// A frame over `rgb`, checked to hold exactly `3 width height` bytes.
    pub fn new(width: u32, height: u32, rgb: Vec<u8>) -> Result<Self> {
        let expected = 3 * width as usize * height as usize;
        if rgb.len() != expected || width == 0 || height == 0 {
            return Err(RenderError::FrameBuffer {
                width,
                height,
                expected,
                got: rgb.len(),
            });
        }
        Ok(Self { width, height, rgb })
    }

    /// A frame of one colour.
    pub fn filled(width: u32, height: u32, colour: [u8; 3]) -> Self {
        let n = width as usize * height as usize;
        let rgb = colour.iter().copied().cycle().take(3 * n).collect();
        Self { width, height, rgb }
    }

    /// The colour at column `x`, row `y` (row 0 at the top); `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }

    /// Number of distinct colours (a measure of how much the image shows).
    pub fn distinct_colours(&self) -> usize {
        let mut seen: Vec<u32> = self
            .rgb
            .chunks_exact(3)
            .map(|p| (u32::from(p[0]) << 16) | (u32::from(p[1]) << 8) | u32::from(p[2]))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        seen.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_checks_the_buffer_length() {
        assert!(Frame::new(2, 2, vec![0; 12]).is_ok());
        let err = Frame::new(2, 2, vec![0; 11]).unwrap_err().to_string();
        assert!(err.contains("needs 12 rgb bytes, got 11"), "{err}");
        assert!(Frame::new(0, 2, vec![]).is_err());
    }

    #[test]
    fn pixel_indexes_rows_from_the_top() {
        let mut f = Frame::filled(3, 2, [1, 2, 3]);
        // Pixel (2, 1): the last one.
        f.rgb[15..18].copy_from_slice(&[9, 8, 7]);
        assert_eq!(f.pixel(2, 1), Some([9, 8, 7]));
        assert_eq!(f.pixel(0, 0), Some([1, 2, 3]));
        assert_eq!(f.pixel(3, 0), None);
        assert_eq!(f.distinct_colours(), 2);
    }
}
