//! Height-map images for eyeballing terrain.
//!
//! One pixel per vertex, 8-bit RGB. Image column = `ix`, image row 0 = the
//! highest `iy`, so +x points right and +y points up as in a plan view. Heights
//! map linearly from the field's minimum (dark blue) to its maximum (yellow)
//! through blue and green; a flat field is drawn in the middle colour.
//! [`write_terrain_png`] also draws 1-pixel light lines on patch boundaries.

use std::path::Path;

use crate::error::TerrainError;
use crate::heightfield::HeightField;
use crate::terrain::Terrain;

/// Colour ramp stops, low to high: dark blue, blue, green, yellow.
const RAMP: [[f32; 3]; 4] = [
    [10.0, 20.0, 90.0],
    [30.0, 100.0, 200.0],
    [40.0, 180.0, 110.0],
    [250.0, 230.0, 40.0],
];

/// Colour of patch boundary lines.
const LINE: [u8; 3] = [235, 235, 235];

/// Ramp colour at `t` in [0, 1].
pub fn ramp(t: f32) -> [u8; 3] {
    let t = if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) };
    let x = t * (RAMP.len() - 1) as f32;
    let i = (x as usize).min(RAMP.len() - 2);
    let f = x - i as f32;
    let mut out = [0u8; 3];
    for c in 0..3 {
        let v = RAMP[i][c] + (RAMP[i + 1][c] - RAMP[i][c]) * f;
        out[c] = v.round().clamp(0.0, 255.0) as u8;
    }
    out
}

/// RGB bytes of `field`, row-major, top row = highest `iy`.
fn render(field: &HeightField) -> Vec<u8> {
    let (lo, hi) = field.min_max();
    let range = hi - lo;
    let mut data = Vec::with_capacity(field.nx * field.ny * 3);
    for row in 0..field.ny {
        let iy = field.ny - 1 - row;
        for ix in 0..field.nx {
            let t = if range > 0.0 {
                (field.vertex(ix, iy) - lo) / range
            } else {
                0.5
            };
            data.extend_from_slice(&ramp(t));
        }
    }
    data
}

/// Writes the height map of `field` to `path`.
pub fn write_png(field: &HeightField, path: &Path) -> Result<(), TerrainError> {
    encode(path, field.nx, field.ny, &render(field))
}

/// Writes the height map of `terrain` with patch boundaries to `path`.
pub fn write_terrain_png(terrain: &Terrain, path: &Path) -> Result<(), TerrainError> {
    let field = &terrain.field;
    let mut data = render(field);
    let (nx, ny) = (field.nx, field.ny);
    let mut paint = |ix: usize, iy: usize| {
        let p = ((ny - 1 - iy) * nx + ix) * 3;
        data[p..p + 3].copy_from_slice(&LINE);
    };
    for patch in &terrain.patches {
        let [x0, y0, x1, y1] = patch.bounds;
        let xs = field.x_span(x0, x1);
        let ys = field.y_span(y0, y1);
        if xs.is_empty() || ys.is_empty() {
            continue;
        }
        for ix in xs.clone() {
            paint(ix, ys.start);
            paint(ix, ys.end - 1);
        }
        for iy in ys {
            paint(xs.start, iy);
            paint(xs.end - 1, iy);
        }
    }
    encode(path, nx, ny, &data)
}

/// Encodes 8-bit RGB `data` of `w x h` pixels into a PNG file at `path`.
fn encode(path: &Path, w: usize, h: usize, data: &[u8]) -> Result<(), TerrainError> {
    let png_err = |source| TerrainError::Png {
        path: path.to_path_buf(),
        source,
    };
    let (w, h) = match (u32::try_from(w), u32::try_from(h)) {
        (Ok(w), Ok(h)) => (w, h),
        _ => {
            return Err(png_err(png::EncodingError::LimitsExceeded));
        }
    };
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(png_err)?;
        writer.write_image_data(data).map_err(png_err)?;
        writer.finish().map_err(png_err)?;
    }
    Ok(ahc_atomic::write(path, &bytes)?)
}
