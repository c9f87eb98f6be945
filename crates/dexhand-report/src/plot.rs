//! Line plots rendered with plotters to PNG (bitmap) and SVG, text drawn with an embedded
//! DejaVu Sans font through plotters' `ab_glyph` backend.

use crate::{commit, temp_sibling, write_text, ReportError};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::Once;

const FONT: &str = "sans-serif";
const MAX_POINTS: usize = 4000;

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // the embedded font is valid TTF; a failure would only lose text, never panic
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// One line of a plot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (same length as `x`; non-finite points are skipped).
    pub y: Vec<f64>,
    /// Draw dashed (e.g. for references).
    pub dashed: bool,
}

impl Series {
    /// A solid series.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            dashed: false,
        }
    }

    /// The same series, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// One panel: several series against a common x, with title, axis labels (with units) and
/// a legend.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinePlot {
    /// Panel title (may be empty).
    pub title: String,
    /// X-axis label with unit, e.g. `t (s)`.
    pub x_label: String,
    /// Y-axis label with unit, e.g. `theta (rad)`.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

impl LinePlot {
    /// Writes `stem.png` and `stem.svg` (800 x 500). Returns both paths.
    pub fn write_png_svg(&self, stem: &Path) -> Result<(PathBuf, PathBuf), ReportError> {
        Figure {
            title: String::new(),
            panels: vec![self.clone()],
            width: 800,
            panel_height: 500,
        }
        .write_png_svg(stem)
    }
}

/// Stacked panels sharing the x range, like the thesis's position/speed/current figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title (drawn on top; may be empty).
    pub title: String,
    /// Panels from top to bottom.
    pub panels: Vec<LinePlot>,
    /// Width in pixels.
    pub width: u32,
    /// Height of each panel in pixels.
    pub panel_height: u32,
}

impl Figure {
    /// A figure of the given panels, 900 px wide, 260 px per panel.
    pub fn new(title: impl Into<String>, panels: Vec<LinePlot>) -> Self {
        Self {
            title: title.into(),
            panels,
            width: 900,
            panel_height: 260,
        }
    }

    fn size(&self) -> (u32, u32) {
        let title = if self.title.is_empty() { 0 } else { 40 };
        (
            self.width,
            title + self.panel_height * self.panels.len().max(1) as u32,
        )
    }

    /// Writes `stem.png` and `stem.svg` atomically. Returns both paths.
    pub fn write_png_svg(&self, stem: &Path) -> Result<(PathBuf, PathBuf), ReportError> {
        register_fonts();
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| ReportError::Io {
                path: dir.to_path_buf(),
                source: e,
            })?;
        }
        let err = |path: &Path| {
            let path = path.to_path_buf();
            move |e: Box<dyn std::error::Error>| ReportError::Plot {
                path,
                message: e.to_string(),
            }
        };
        // png: render to a temporary sibling (the encoder picks the format by extension)
        let tmp = temp_sibling(&png);
        {
            let root = BitMapBackend::new(&tmp, self.size()).into_drawing_area();
            let r = self
                .draw(&root)
                .and_then(|_| root.present().map_err(|e| e.to_string().into()));
            if let Err(e) = r {
                let _ = std::fs::remove_file(&tmp);
                return Err(err(&png)(e));
            }
        }
        commit(&tmp, &png)?;
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, self.size()).into_drawing_area();
            self.draw(&root)
                .and_then(|_| root.present().map_err(|e| e.to_string().into()))
                .map_err(err(&svg))?;
        }
        write_text(&svg, &text)?;
        Ok((png, svg))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Box<dyn std::error::Error>>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let area = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(&self.title, (FONT, 18).into_font().style(FontStyle::Bold))?
        };
        let n = self.panels.len().max(1);
        let areas = area.split_evenly((n, 1));
        // shared x range
        let xs = self
            .panels
            .iter()
            .flat_map(|p| p.series.iter())
            .flat_map(|s| s.x.iter().copied());
        let (x0, x1) = range(xs);
        for (panel, a) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, a, (x0, x1))?;
        }
        Ok(())
    }
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        let pad = if lo.abs() > 1e-12 {
            0.05 * lo.abs()
        } else {
            1.0
        };
        return (lo - pad, hi + pad);
    }
    (lo, hi)
}

/// Min/max decimation to at most about `MAX_POINTS` points, keeping the envelope.
fn decimate(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let bucket = pts.len().div_ceil(MAX_POINTS / 2);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for chunk in pts.chunks(bucket) {
        let (mut imin, mut imax) = (0, 0);
        for (k, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = k;
            }
            if p.1 > chunk[imax].1 {
                imax = k;
            }
        }
        let (a, b) = if imin < imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

fn draw_panel<DB: DrawingBackend>(
    p: &LinePlot,
    area: &DrawingArea<DB, plotters::coord::Shift>,
    (x0, x1): (f64, f64),
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (mut y0, mut y1) = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
    let pad = 0.05 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 18))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (k, s) in p.series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let pts = decimate(&s.x, &s.y);
        let style = ShapeStyle::from(&color).stroke_width(if s.dashed { 2 } else { 1 });
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, style))?
                .label(&s.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        } else {
            chart
                .draw_series(LineSeries::new(pts, style))?
                .label(&s.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
    }
    if p.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font((FONT, 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_png_and_svg_without_system_fonts() {
        let dir = tempfile::tempdir().unwrap();
        let x: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = x.iter().map(|t| (10.0 * t).sin()).collect();
        let fig = Figure::new(
            "test figure",
            vec![
                LinePlot {
                    title: "sine".into(),
                    x_label: "t (s)".into(),
                    y_label: "y (1)".into(),
                    series: vec![
                        Series::new("y", x.clone(), y.clone()),
                        Series::new("ref", x.clone(), vec![0.5; x.len()]).dashed(),
                    ],
                },
                LinePlot {
                    title: String::new(),
                    x_label: "t (s)".into(),
                    y_label: "z (1)".into(),
                    series: vec![Series::new("z", x, y)],
                },
            ],
        );
        let (png, svg) = fig.write_png_svg(&dir.path().join("fig")).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg") && text.contains("sine"));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
