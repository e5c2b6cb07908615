//! Text burnt into a [`Frame`]: a 5 x 7 pixel font (digits, capitals, a little punctuation;
//! lower case is drawn as capitals, anything else as a blank), scaled by whole pixels, on a
//! darkened box so it reads on sky and floor alike. For the overlays of `ahc play` (time,
//! commanded and actual speed, the trial's outcome).

use crate::frame::Frame;

/// Glyph rows, top first; bit 4 is the leftmost of the 5 columns.
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        'A' => [0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        '.' => [0, 0, 0, 0, 0, 0x0C, 0x0C],
        ',' => [0, 0, 0, 0, 0x0C, 0x04, 0x08],
        '/' => [0, 0x01, 0x02, 0x04, 0x08, 0x10, 0],
        ':' => [0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0],
        '-' => [0, 0, 0, 0x1F, 0, 0, 0],
        '+' => [0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0],
        '=' => [0, 0, 0x1F, 0, 0x1F, 0, 0],
        '%' => [0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        _ => [0; 7],
    }
}

/// Width of one character cell at scale 1 \[px\] (5 columns and a gap).
pub const CELL_WIDTH: u32 = 6;
/// Height of one line at scale 1 \[px\] (7 rows and a gap).
pub const LINE_HEIGHT: u32 = 9;

impl Frame {
    /// Writes `lines` from the top-left corner (`x`, `y`) \[px\] in `colour`, each font pixel
    /// `scale` x `scale` image pixels, over a box that halves the brightness beneath; what
    /// falls outside the frame is cut off.
    pub fn draw_text(&mut self, x: u32, y: u32, lines: &[&str], scale: u32, colour: [u8; 3]) {
        let s = scale.max(1);
        let cols = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u32;
        let (w, h) = (
            (cols * CELL_WIDTH + 2) * s,
            (lines.len() as u32 * LINE_HEIGHT + 1) * s,
        );
        for py in y..(y + h).min(self.height) {
            for px in x..(x + w).min(self.width) {
                let i = 3 * (py * self.width + px) as usize;
                for c in &mut self.rgb[i..i + 3] {
                    *c /= 2;
                }
            }
        }
        for (row, line) in lines.iter().enumerate() {
            let top = y + (row as u32 * LINE_HEIGHT + 1) * s;
            for (k, ch) in line.chars().enumerate() {
                let left = x + (k as u32 * CELL_WIDTH + 1) * s;
                for (gy, bits) in glyph(ch).iter().enumerate() {
                    for gx in 0..5u32 {
                        if bits & (0x10 >> gx) != 0 {
                            self.fill_rect(left + gx * s, top + gy as u32 * s, s, colour);
                        }
                    }
                }
            }
        }
    }

    /// A `side` x `side` square at (`x`, `y`), clipped to the frame.
    fn fill_rect(&mut self, x: u32, y: u32, side: u32, colour: [u8; 3]) {
        for py in y..(y + side).min(self.height) {
            for px in x..(x + side).min(self.width) {
                let i = 3 * (py * self.width + px) as usize;
                self.rgb[i..i + 3].copy_from_slice(&colour);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_lights_pixels_inside_its_box_and_leaves_the_rest() {
        let mut f = Frame::filled(100, 40, [100, 100, 100]);
        f.draw_text(2, 3, &["T 1.5 S", "OK"], 2, [255, 255, 255]);
        let lit = f.rgb.chunks_exact(3).filter(|p| p[0] == 255).count();
        // "T 1.5 S" and "OK": 5 glyphs + 2, about 12-20 lit font pixels each, 4 image pixels
        // per font pixel.
        assert!(lit > 200 && lit < 1200, "{lit} lit pixels");
        assert_eq!(f.pixel(0, 0), Some([100, 100, 100]), "outside the box");
        assert_eq!(
            f.pixel(3, 4),
            Some([50, 50, 50]),
            "the box halves what is beneath"
        );
        // Text past the right edge is cut off, not a panic.
        f.draw_text(95, 35, &["WIDE TEXT"], 3, [255, 0, 0]);
        // Different characters draw differently; unknown ones are blank.
        assert_ne!(glyph('1'), glyph('7'));
        assert_eq!(glyph('a'), glyph('A'));
        assert_eq!(glyph('~'), [0; 7]);
    }
}
