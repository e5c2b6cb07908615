//! Line charts as PNG: a title, labelled axes, one line per series and a legend. Rendered into
//! memory with plotters' bitmap backend and written atomically as 8-bit RGB PNG.

use std::path::Path;

use plotters::prelude::*;

use crate::{ReportError, font};

/// One line: `(x, y)` points in x order.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
        }
    }

    /// The trailing mean over the last `window` points (fewer at the start), named
    /// `NAME (mean of WINDOW)`; `window` 0 or 1 returns the series unchanged.
    pub fn trailing_mean(self, window: usize) -> Self {
        if window <= 1 {
            return self;
        }
        let mut sum = 0.0;
        let points = (0..self.points.len())
            .map(|i| {
                sum += self.points[i].1;
                if i >= window {
                    sum -= self.points[i - window].1;
                }
                (self.points[i].0, sum / (i + 1).min(window) as f64)
            })
            .collect();
        Self {
            name: format!("{} (mean of {window})", self.name),
            points,
        }
    }
}

/// A chart to draw.
#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Image size [px].
    pub size: (u32, u32),
}

impl Chart {
    pub fn new(title: impl Into<String>, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            size: (800, 450),
        }
    }

    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// The x and y ranges covering every finite point (a unit range around a constant).
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts.filter(|(x, y)| x.is_finite() && y.is_finite()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        let pad = |a: f64, b: f64| {
            if b - a < 1e-12 {
                (a - 0.5 * a.abs().max(1.0), b + 0.5 * b.abs().max(1.0))
            } else {
                (a - 0.05 * (b - a), b + 0.05 * (b - a))
            }
        };
        let x = if x1 - x0 < 1e-12 {
            (x0 - 1.0, x1 + 1.0)
        } else {
            (x0, x1)
        };
        (x, pad(y0, y1))
    }

    /// RGB pixels, `size.0 * size.1 * 3` bytes, top row first.
    pub fn render(&self) -> Result<Vec<u8>, String> {
        font::ensure().map_err(|e| e.to_string())?;
        let (w, h) = self.size;
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let ((x0, x1), (y0, y1)) = self.ranges();
            let empty = self.series.iter().all(|s| s.points.is_empty());
            let title = if empty {
                format!("{} (no data)", self.title)
            } else {
                self.title.clone()
            };
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 22))
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(self.x_label.as_str())
                .y_desc(self.y_label.as_str())
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| e.to_string())?;
            for (i, s) in self.series.iter().enumerate() {
                let color = Palette99::pick(i).to_rgba();
                let pts = s
                    .points
                    .iter()
                    .copied()
                    .filter(|(x, y)| x.is_finite() && y.is_finite());
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            if self.series.len() > 1 || self.series.iter().any(|s| !s.name.is_empty()) {
                chart
                    .configure_series_labels()
                    .label_font(("sans-serif", 14))
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(buf)
    }

    /// Renders and writes `path` atomically (a temporary file beside it, then a rename).
    pub fn write_png(&self, path: &Path) -> Result<(), ReportError> {
        let draw = |message: String| ReportError::Draw {
            path: path.to_path_buf(),
            message,
        };
        let rgb = self.render().map_err(draw)?;
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.size.0, self.size.1);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().map_err(|e| draw(e.to_string()))?;
            w.write_image_data(&rgb).map_err(|e| draw(e.to_string()))?;
        }
        Ok(ahc_atomic::write(path, &bytes)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_mean_by_hand() {
        let s = Series::new("a", vec![(0.0, 1.0), (1.0, 3.0), (2.0, 5.0), (3.0, 9.0)]);
        let m = s.clone().trailing_mean(2);
        assert_eq!(m.name, "a (mean of 2)");
        assert_eq!(
            m.points,
            vec![(0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (3.0, 7.0)]
        );
        assert_eq!(s.clone().trailing_mean(1).points, s.points);
    }
}
