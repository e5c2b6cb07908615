//! Regular vertex grid of terrain heights.
//!
//! Units: positions and heights in metres \[m\]. Layout: row-major with x
//! fastest, `heights[iy * nx + ix]` is the height of vertex `(ix, iy)`, which
//! sits at world position `(origin[0] + ix * cell, origin[1] + iy * cell)`.
//! Between vertices the surface is bilinear ([`HeightField::height_at`]); this
//! is also how MuJoCo and Isaac Gym triangulate a height field closely enough
//! for reward terms (a cell's two triangles and the bilinear patch agree on
//! the cell's edges and vertices).

use std::ops::Range;

/// Slack, in cells, when deciding whether a vertex lies inside a rectangle,
/// so that `k * cell` computed in `f32` still counts as "on the boundary".
const SPAN_EPS: f32 = 1e-3;

/// Heights on a regular grid of `nx * ny` vertices spaced `cell` metres apart.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightField {
    /// Number of vertices along x.
    pub nx: usize,
    /// Number of vertices along y.
    pub ny: usize,
    /// Vertex spacing \[m\], the same along x and y.
    pub cell: f32,
    /// World position \[m\] of vertex (0, 0).
    pub origin: [f32; 2],
    /// Vertex heights \[m\], row-major: `heights[iy * nx + ix]`.
    pub heights: Vec<f32>,
}

impl HeightField {
    /// A flat field (all heights 0).
    ///
    /// # Panics
    /// If `nx` or `ny` is zero or `cell` is not finite and positive.
    pub fn new(nx: usize, ny: usize, cell: f32, origin: [f32; 2]) -> Self {
        assert!(nx >= 1 && ny >= 1, "height field needs at least one vertex");
        assert!(
            cell.is_finite() && cell > 0.0,
            "cell must be finite and > 0, got {cell}"
        );
        Self {
            nx,
            ny,
            cell,
            origin,
            heights: vec![0.0; nx * ny],
        }
    }

    /// Flat index of vertex `(ix, iy)`.
    #[inline]
    pub fn index(&self, ix: usize, iy: usize) -> usize {
        debug_assert!(
            ix < self.nx && iy < self.ny,
            "vertex ({ix}, {iy}) out of range"
        );
        iy * self.nx + ix
    }

    /// Height \[m\] of vertex `(ix, iy)`. Panics when out of range.
    #[inline]
    pub fn vertex(&self, ix: usize, iy: usize) -> f32 {
        self.heights[self.index(ix, iy)]
    }

    /// Sets the height \[m\] of vertex `(ix, iy)`. Panics when out of range.
    #[inline]
    pub fn set(&mut self, ix: usize, iy: usize, h: f32) {
        let i = self.index(ix, iy);
        self.heights[i] = h;
    }

    /// World position \[m\] of vertex `(ix, iy)`.
    #[inline]
    pub fn vertex_pos(&self, ix: usize, iy: usize) -> [f32; 2] {
        [
            self.origin[0] + ix as f32 * self.cell,
            self.origin[1] + iy as f32 * self.cell,
        ]
    }

    /// Bilinear height \[m\] at world `(x, y)`; outside the field the position is
    /// clamped to the nearest edge. Allocation-free, O(1).
    #[inline]
    pub fn height_at(&self, x: f32, y: f32) -> f32 {
        let inv = 1.0 / self.cell;
        let fx = ((x - self.origin[0]) * inv).clamp(0.0, (self.nx - 1) as f32);
        let fy = ((y - self.origin[1]) * inv).clamp(0.0, (self.ny - 1) as f32);
        // `as usize` truncates (fx >= 0); the last cell is reused at the far edge.
        let ix = (fx as usize).min(self.nx.saturating_sub(2));
        let iy = (fy as usize).min(self.ny.saturating_sub(2));
        let tx = fx - ix as f32;
        let ty = fy - iy as f32;
        let ix1 = (ix + 1).min(self.nx - 1);
        let iy1 = (iy + 1).min(self.ny - 1);
        let r0 = iy * self.nx;
        let r1 = iy1 * self.nx;
        let h00 = self.heights[r0 + ix];
        let h10 = self.heights[r0 + ix1];
        let h01 = self.heights[r1 + ix];
        let h11 = self.heights[r1 + ix1];
        let a = h00 + (h10 - h00) * tx;
        let b = h01 + (h11 - h01) * tx;
        a + (b - a) * ty
    }

    /// Lowest and highest vertex height \[m\].
    pub fn min_max(&self) -> (f32, f32) {
        self.heights
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &h| {
                (lo.min(h), hi.max(h))
            })
    }

    /// `[x0, y0, x1, y1]` \[m\]: world positions of the first and last vertex.
    pub fn extent(&self) -> [f32; 4] {
        let [x1, y1] = self.vertex_pos(self.nx - 1, self.ny - 1);
        [self.origin[0], self.origin[1], x1, y1]
    }

    /// Indices of the vertices whose x lies in `[x0, x1]` (empty if none).
    pub fn x_span(&self, x0: f32, x1: f32) -> Range<usize> {
        span(x0, x1, self.origin[0], self.cell, self.nx)
    }

    /// Indices of the vertices whose y lies in `[y0, y1]` (empty if none).
    pub fn y_span(&self, y0: f32, y1: f32) -> Range<usize> {
        span(y0, y1, self.origin[1], self.cell, self.ny)
    }

    /// Highest vertex \[m\] inside the rectangle `[x0, y0, x1, y1]`, `None` if
    /// the rectangle holds no vertex.
    pub fn max_in(&self, rect: [f32; 4]) -> Option<f32> {
        let xs = self.x_span(rect[0], rect[2]);
        let ys = self.y_span(rect[1], rect[3]);
        let mut best: Option<f32> = None;
        for iy in ys {
            for ix in xs.clone() {
                let h = self.vertex(ix, iy);
                best = Some(best.map_or(h, |b| b.max(h)));
            }
        }
        best
    }

    /// Largest `|dh| / cell` between axis-adjacent vertices that both lie in
    /// `[x0, x1] x [y0, y1]` (0 when fewer than two vertices are inside).
    pub fn max_slope_in(&self, x0: f32, y0: f32, x1: f32, y1: f32) -> f32 {
        let xs = self.x_span(x0, x1);
        let ys = self.y_span(y0, y1);
        let mut best = 0.0f32;
        for iy in ys.clone() {
            for ix in xs.clone() {
                let h = self.vertex(ix, iy);
                if ix + 1 < xs.end {
                    best = best.max((self.vertex(ix + 1, iy) - h).abs());
                }
                if iy + 1 < ys.end {
                    best = best.max((self.vertex(ix, iy + 1) - h).abs());
                }
            }
        }
        best / self.cell
    }

    /// Raises every vertex inside `[x0, y0, x1, y1]` to at least `h` \[m\].
    pub fn raise_rect(&mut self, rect: [f32; 4], h: f32) {
        let xs = self.x_span(rect[0], rect[2]);
        for iy in self.y_span(rect[1], rect[3]) {
            for ix in xs.clone() {
                let i = self.index(ix, iy);
                self.heights[i] = self.heights[i].max(h);
            }
        }
    }

    /// Copies all of `src` into this field with `src` vertex (0, 0) landing on
    /// vertex `(ix0, iy0)`. Panics if `src` does not fit.
    pub fn blit(&mut self, src: &HeightField, ix0: usize, iy0: usize) {
        assert!(
            ix0 + src.nx <= self.nx && iy0 + src.ny <= self.ny,
            "blit of {}x{} at ({ix0}, {iy0}) exceeds {}x{}",
            src.nx,
            src.ny,
            self.nx,
            self.ny
        );
        for iy in 0..src.ny {
            let d = self.index(ix0, iy0 + iy);
            let s = iy * src.nx;
            self.heights[d..d + src.nx].copy_from_slice(&src.heights[s..s + src.nx]);
        }
    }
}

/// Vertex indices `i` in `0..n` with `origin + i * cell` in `[lo, hi]`.
fn span(lo: f32, hi: f32, origin: f32, cell: f32, n: usize) -> Range<usize> {
    let a = ((lo - origin) / cell - SPAN_EPS).ceil().max(0.0);
    let b = ((hi - origin) / cell + SPAN_EPS).floor();
    // `a` is never NaN (`max` drops NaN); a NaN `b` means an empty span.
    if b.is_nan() || b < a || a >= n as f32 {
        return 0..0;
    }
    let a = a as usize;
    let b = (b as usize).min(n - 1);
    a..b + 1
}
