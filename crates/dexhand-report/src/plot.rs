//! Line plots rendered with plotters to PNG (bitmap) and SVG, text drawn with an embedded
//! DejaVu Sans font through plotters' `ab_glyph` backend.
//!
//! What a reader gets without asking:
//! * integer ticks on an axis whose values are all integers spanning at least 2 (iterations,
//!   counts), see [`Ticks`];
//! * tick labels with the fewest decimals that tell neighbours apart, the same on the whole
//!   axis, never `-0`, with a shared engineering exponent (`0.2e-6`, `10e6`) for tiny or huge
//!   values;
//! * label areas sized to the measured tick labels, so no tick label is clipped;
//! * the legend in a corner of the plot that covers no line, or right of the plot;
//! * NaN, inf (and |v| > 1e300) points are not drawn: the line has a gap there and the
//!   series' legend entry says how many points were left out (`(no data)` when none is
//!   left); a panel without any drawable point says `no data`;
//! * a constant series gets a non-zero range around its value.
//!
//! Durations in seconds (latencies) are shown in s, ms, us or ns through
//! [`LinePlot::y_unit_seconds`], [`LinePlot::x_unit_seconds`], [`Figure::x_unit_seconds`] or,
//! by hand, [`TimeUnit`].

mod draw;
mod layout;
mod legend;
mod metrics;
mod ticks;
mod units;

pub use units::TimeUnit;

use crate::{commit, temp_sibling, write_text, ReportError};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::Once;

const FONT: &str = "sans-serif";

/// Largest figure width (px); wider requests are narrowed.
const MAX_WIDTH: u32 = 4000;
/// Largest figure height (px); taller figures get shorter panels.
const MAX_HEIGHT: u32 = 8000;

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
    /// Ordinates (same length as `x`; non-finite points are left out, leaving a gap).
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
        Figure::from(self.clone()).write_png_svg(stem)
    }

    /// Reads every y value as a duration in seconds and shows it in the [`TimeUnit`] its
    /// largest magnitude calls for: the values are scaled and the label's unit is replaced
    /// (`latency (s)` with values near 2e-5 becomes `latency (us)` with values near 20).
    #[must_use]
    pub fn y_unit_seconds(mut self) -> Self {
        let unit = TimeUnit::for_seconds(self.series.iter().flat_map(|s| s.y.iter().copied()));
        for s in &mut self.series {
            unit.scale_all(&mut s.y);
        }
        self.y_label = unit.label(&self.y_label);
        self
    }

    /// As [`LinePlot::y_unit_seconds`], for x (for one plot; in a [`Figure`] use
    /// [`Figure::x_unit_seconds`], which keeps the shared x axis in one unit).
    #[must_use]
    pub fn x_unit_seconds(self) -> Self {
        let unit = TimeUnit::for_seconds(self.series.iter().flat_map(|s| s.x.iter().copied()));
        scale_x(self, unit)
    }
}

fn scale_x(mut p: LinePlot, unit: TimeUnit) -> LinePlot {
    for s in &mut p.series {
        unit.scale_all(&mut s.x);
    }
    p.x_label = unit.label(&p.x_label);
    p
}

/// How an axis chooses its tick step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ticks {
    /// Integer steps when every drawn value on the axis is an integer and they span at least
    /// 2 (so 0/1-valued data such as a step reference still gets 0.2 steps), else any nice
    /// step.
    #[default]
    Auto,
    /// Integer steps (1, 2, 5, 10, ...) only: no `2.5` tick.
    Integer,
    /// Any nice step m * 10^e, m in {1, 2, 5}.
    Real,
}

impl Ticks {
    fn integer(self, values: impl Iterator<Item = f64>) -> bool {
        match self {
            Self::Integer => true,
            Self::Real => false,
            Self::Auto => {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for v in values {
                    if !ticks::is_integer(v) {
                        return false;
                    }
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
                hi - lo >= 2.0 || lo == hi
            }
        }
    }
}

/// Stacked panels sharing the x range, like the thesis's position/speed/current figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title (drawn on top; may be empty).
    pub title: String,
    /// Panels from top to bottom.
    pub panels: Vec<LinePlot>,
    /// Width in pixels (clamped to 240..=4000).
    pub width: u32,
    /// Height of each panel in pixels (clamped to 120..=4000; panels shrink so that the
    /// figure is at most 8000 px high).
    pub panel_height: u32,
    /// Tick step of the shared x axis.
    pub x_ticks: Ticks,
    /// Tick step of each panel's y axis, by panel index (missing entries: [`Ticks::Auto`]).
    pub y_ticks: Vec<Ticks>,
    /// Per panel, per series, the colour index (cycled through the palette; missing entries:
    /// the series' index), so that related series (a signal and its limits) share a colour.
    pub series_colors: Vec<Vec<usize>>,
}

impl From<LinePlot> for Figure {
    /// A figure of one panel, 800 x 500, no figure title.
    fn from(plot: LinePlot) -> Self {
        Self {
            width: 800,
            panel_height: 500,
            ..Self::new("", vec![plot])
        }
    }
}

impl Figure {
    /// A figure of the given panels, 900 px wide, 260 px per panel.
    pub fn new(title: impl Into<String>, panels: Vec<LinePlot>) -> Self {
        Self {
            title: title.into(),
            panels,
            width: 900,
            panel_height: 260,
            x_ticks: Ticks::Auto,
            y_ticks: Vec::new(),
            series_colors: Vec::new(),
        }
    }

    /// The same figure with the x-axis tick rule `ticks`.
    #[must_use]
    pub fn with_x_ticks(mut self, ticks: Ticks) -> Self {
        self.x_ticks = ticks;
        self
    }

    /// The same figure with the y-axis tick rule `ticks` on panel `panel`.
    #[must_use]
    pub fn with_y_ticks(mut self, panel: usize, ticks: Ticks) -> Self {
        if self.y_ticks.len() <= panel {
            self.y_ticks.resize(panel + 1, Ticks::Auto);
        }
        self.y_ticks[panel] = ticks;
        self
    }

    /// The same figure with the series of panel `panel` drawn in the colours `colors`
    /// (colour indices by series; see [`Figure::series_colors`]).
    #[must_use]
    pub fn with_series_colors(mut self, panel: usize, colors: Vec<usize>) -> Self {
        if self.series_colors.len() <= panel {
            self.series_colors.resize(panel + 1, Vec::new());
        }
        self.series_colors[panel] = colors;
        self
    }

    /// Reads every x value of every panel as seconds and shows the shared x axis in the one
    /// [`TimeUnit`] the largest magnitude calls for (see [`LinePlot::y_unit_seconds`]).
    #[must_use]
    pub fn x_unit_seconds(mut self) -> Self {
        let all = self.panels.iter().flat_map(|p| p.series.iter());
        let unit = TimeUnit::for_seconds(all.flat_map(|s| s.x.iter().copied()));
        self.panels = self.panels.into_iter().map(|p| scale_x(p, unit)).collect();
        self
    }

    /// Pixel size of the figure and of each panel, within the size limits.
    fn size(&self) -> (u32, u32, u32) {
        let width = self.width.clamp(240, MAX_WIDTH);
        let title = if self.title.is_empty() { 0 } else { 40 };
        let n = self.panels.len().max(1) as u32;
        let panel = self
            .panel_height
            .clamp(120, 4000)
            .min((MAX_HEIGHT - title) / n)
            .max(1);
        (width, title + panel * n, panel)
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
        let (w, h, _) = self.size();
        // png: render to a temporary sibling (the encoder picks the format by extension)
        let tmp = temp_sibling(&png);
        {
            let root = BitMapBackend::new(&tmp, (w, h)).into_drawing_area();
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
            let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
            self.draw(&root)
                .and_then(|_| root.present().map_err(|e| e.to_string().into()))
                .map_err(err(&svg))?;
        }
        write_text(&svg, &text)?;
        Ok((png, svg))
    }

    fn colors(&self, panel: usize) -> &[usize] {
        self.series_colors.get(panel).map_or(&[], Vec::as_slice)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Box<dyn std::error::Error>>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (width, _, panel_height) = self.size();
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            let (top, body) = root.split_vertically(40);
            draw::title(&top, &self.title, width as i32)?;
            body
        };
        if self.panels.is_empty() {
            return Ok(());
        }
        let prepared: Vec<draw::Prepared> = self
            .panels
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let ticks = self.y_ticks.get(k).copied().unwrap_or_default();
                draw::Prepared::new(p, ticks, self.colors(k))
            })
            .collect();
        let xs = || prepared.iter().flat_map(|p| p.points()).map(|(x, _)| x);
        let x_integer = self.x_ticks.integer(xs());
        let x_range = ticks::data_range(xs(), x_integer, 0.0);
        let inputs: Vec<layout::PanelInput> = self
            .panels
            .iter()
            .zip(&prepared)
            .map(|(p, d)| d.input(p))
            .collect();
        let layouts = layout::layout(
            width as i32,
            panel_height as i32,
            (x_range, x_integer),
            &inputs,
        );
        let areas = body.split_evenly((self.panels.len(), 1));
        for (k, (((p, d), l), a)) in self
            .panels
            .iter()
            .zip(&prepared)
            .zip(&layouts)
            .zip(&areas)
            .enumerate()
        {
            draw::panel(a, p, d, l, self.colors(k))?;
        }
        Ok(())
    }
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

    #[test]
    fn seconds_are_rescaled_with_their_label() {
        let p = LinePlot {
            y_label: "latency (s)".into(),
            x_label: "t (s)".into(),
            series: vec![Series::new("l", vec![0.0, 0.002], vec![1e-5, 2.5e-5])],
            ..Default::default()
        };
        let p = p.y_unit_seconds().x_unit_seconds();
        assert_eq!(p.y_label, "latency (us)");
        assert_eq!(p.x_label, "t (ms)");
        assert!((p.series[0].y[1] - 25.0).abs() < 1e-9);
        assert!((p.series[0].x[1] - 2.0).abs() < 1e-12);
        // one unit for the shared x axis: the largest panel decides
        let panel = |t: f64| LinePlot {
            x_label: "t (s)".into(),
            series: vec![Series::new("a", vec![0.0, t], vec![0.0, 1.0])],
            ..Default::default()
        };
        let fig = Figure::new("", vec![panel(0.5), panel(2e-5)]).x_unit_seconds();
        assert!(fig.panels.iter().all(|p| p.x_label == "t (ms)"));
        assert_eq!(fig.panels[1].series[0].x[1], 2e-5 * 1e3);
    }

    #[test]
    fn tick_rules_resolve() {
        assert!(Ticks::Auto.integer([0.0, 3.0].into_iter()));
        assert!(Ticks::Auto.integer([4.0, 4.0].into_iter()));
        assert!(!Ticks::Auto.integer([0.0, 2.5].into_iter()));
        assert!(!Ticks::Auto.integer([0.0, 1.0, 0.0].into_iter()));
        assert!(!Ticks::Auto.integer(std::iter::empty()));
        assert!(Ticks::Integer.integer([0.5].into_iter()));
        assert!(!Ticks::Real.integer([1.0].into_iter()));
        let f = Figure::new("", vec![]).with_y_ticks(2, Ticks::Real);
        assert_eq!(f.y_ticks, [Ticks::Auto, Ticks::Auto, Ticks::Real]);
    }
}
