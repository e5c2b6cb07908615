//! A picture of a clip: one panel per joint, 5 columns x 4 rows in paper order (row-major),
//! time [s] on x over the whole clip, angle [rad] on y bounded by the joint's URDF range (upper
//! limit at the top). Left joints are drawn in blue, right joints in red; a light grey line
//! marks 0 rad and an orange dotted line the standing pose. No text: the panel order is the
//! legend (row 1: left hip pitch .. left ankle pitch; see `ahc_sim::robot::JOINTS`).
//! 8-bit RGB PNG, written atomically.

use std::path::Path;

use ahc_sim::robot::{JOINTS, NUM_JOINTS, Side};

use crate::clip::MotionClip;
use crate::error::MotionError;
use crate::limits::{default_pose, range};

/// Panel size [px].
pub const PANEL_W: usize = 220;
pub const PANEL_H: usize = 130;
/// Space between panels and around the grid [px].
const GAP: usize = 10;
const COLS: usize = 5;
const ROWS: usize = 4;

const WHITE: [u8; 3] = [255, 255, 255];
const FRAME: [u8; 3] = [110, 110, 110];
const ZERO: [u8; 3] = [215, 215, 215];
const POSE: [u8; 3] = [240, 160, 60];
const LEFT: [u8; 3] = [30, 80, 200];
const RIGHT: [u8; 3] = [200, 50, 40];

/// An RGB raster.
struct Canvas {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    fn new(w: usize, h: usize) -> Self {
        Self {
            w,
            h,
            rgb: WHITE.repeat(w * h),
        }
    }

    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Bresenham line from `(x0, y0)` to `(x1, y1)`, both ends included.
    fn line(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: [u8; 3]) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = ((x1 - x0).signum(), (y1 - y0).signum());
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        loop {
            self.set(x, y, c);
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    fn frame(&mut self, x0: i64, y0: i64, w: i64, h: i64, c: [u8; 3]) {
        let (x1, y1) = (x0 + w - 1, y0 + h - 1);
        self.line((x0, y0), (x1, y0), c);
        self.line((x0, y1), (x1, y1), c);
        self.line((x0, y0), (x0, y1), c);
        self.line((x1, y0), (x1, y1), c);
    }
}

/// Draws joint `j` of `clip` into the panel whose top-left pixel is `(px, py)`.
fn draw_panel(canvas: &mut Canvas, clip: &MotionClip, j: usize, px: i64, py: i64) {
    let (lo, hi) = range(j);
    let (w, h) = (PANEL_W as i64, PANEL_H as i64);
    // Inside the frame: one pixel of padding.
    let (ix, iy, iw, ih) = (px + 1, py + 1, w - 2, h - 2);
    let to_y = |v: f64| {
        let u = ((hi - v.clamp(lo, hi)) / (hi - lo)).clamp(0.0, 1.0);
        iy + (u * (ih - 1) as f64).round() as i64
    };
    if lo < 0.0 && hi > 0.0 {
        let y = to_y(0.0);
        canvas.line((ix, y), (ix + iw - 1, y), ZERO);
    }
    let y_pose = to_y(default_pose()[j]);
    for x in (ix..ix + iw).step_by(4) {
        canvas.set(x, y_pose, POSE);
        canvas.set(x + 1, y_pose, POSE);
    }
    let colour = match JOINTS[j].side {
        Side::Left => LEFT,
        Side::Right => RIGHT,
    };
    let n = clip.len();
    let span = (n.max(2) - 1) as f64;
    let point = |f: usize| {
        let x = ix + ((f as f64 / span) * (iw - 1) as f64).round() as i64;
        (x, to_y(clip.joints[f][j]))
    };
    if n == 1 {
        canvas.set(point(0).0, point(0).1, colour);
    }
    for f in 1..n {
        canvas.line(point(f - 1), point(f), colour);
    }
    canvas.frame(px, py, w, h, FRAME);
}

/// The RGB raster of `clip`: `(width, height, bytes)`.
fn render(clip: &MotionClip) -> (usize, usize, Vec<u8>) {
    let w = GAP + COLS * (PANEL_W + GAP);
    let h = GAP + ROWS * (PANEL_H + GAP);
    let mut canvas = Canvas::new(w, h);
    for j in 0..NUM_JOINTS {
        let (row, col) = (j / COLS, j % COLS);
        let px = (GAP + col * (PANEL_W + GAP)) as i64;
        let py = (GAP + row * (PANEL_H + GAP)) as i64;
        draw_panel(&mut canvas, clip, j, px, py);
    }
    (w, h, canvas.rgb)
}

/// Draws the 20 joint curves of `clip` into the PNG `path` (see the module doc).
pub fn plot_clip(clip: &MotionClip, path: impl AsRef<Path>) -> Result<(), MotionError> {
    let path = path.as_ref();
    let png_error = |e: png::EncodingError| MotionError::Png {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let (w, h, rgb) = render(clip);
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w as u32, h as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(png_error)?;
        writer.write_image_data(&rgb).map_err(png_error)?;
        writer.finish().map_err(png_error)?;
    }
    Ok(ahc_atomic::replace(path, &bytes)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_cover_both_ends_and_frames_are_closed() {
        let mut c = Canvas::new(10, 8);
        c.line((1, 1), (8, 5), LEFT);
        assert_eq!(&c.rgb[3 * (10 + 1)..3 * (10 + 1) + 3], &LEFT);
        assert_eq!(&c.rgb[3 * (5 * 10 + 8)..3 * (5 * 10 + 8) + 3], &LEFT);
        c.frame(0, 0, 10, 8, FRAME);
        assert_eq!(&c.rgb[3 * (7 * 10 + 9)..], &FRAME);
        c.set(-1, 3, RIGHT); // clipped, no panic
        c.set(10, 3, RIGHT);
    }
}
