//! A panel's drawable data (runs between NaN/inf gaps, legend notes) and the drawing of a
//! laid-out panel: grid, lines, frame, ticks, labels, title and legend.

use super::layout::{PanelInput, PanelLayout};
use super::legend::{self, Entry};
use super::metrics::{text_height, text_width, DESC_FONT, GAP, PAD, TICK, TICK_FONT, TITLE_FONT};
use super::ticks::{data_range, drawable};
use super::{LinePlot, Ticks, FONT};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

type Area<DB> = DrawingArea<DB, plotters::coord::Shift>;
type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Line colours, cycled by series index.
const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// Series `k`'s colour: `colors[k]` (or `k`) cycled through [`COLORS`].
pub(crate) fn color(colors: &[usize], k: usize) -> RGBColor {
    COLORS[colors.get(k).copied().unwrap_or(k) % COLORS.len()]
}

/// The part of a panel's data that can be drawn.
pub(crate) struct Prepared {
    /// Per series, the runs of consecutive drawable points (a non-drawable point ends a run).
    pub runs: Vec<Vec<Vec<(f64, f64)>>>,
    /// Legend texts: named series, and series with a note on left-out points.
    pub texts: Vec<String>,
    /// The same entries with colour and dash.
    pub entries: Vec<Entry>,
    /// Y range (padded 5 %).
    pub y_range: (f64, f64),
    /// Integer y ticks.
    pub y_integer: bool,
}

impl Prepared {
    /// Splits each series at its non-drawable points and notes how many were left out;
    /// `colors[k]` is series `k`'s colour index (missing: `k`).
    pub fn new(p: &LinePlot, y_ticks: Ticks, colors: &[usize]) -> Self {
        let mut runs = Vec::with_capacity(p.series.len());
        let mut entries = Vec::new();
        for (k, s) in p.series.iter().enumerate() {
            let n = s.x.len().min(s.y.len());
            let unpaired = s.x.len().max(s.y.len()) - n;
            let (mut series_runs, mut current, mut bad) = (Vec::new(), Vec::new(), 0);
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if drawable(x) && drawable(y) {
                    current.push((x, y));
                } else {
                    bad += 1;
                    if !current.is_empty() {
                        series_runs.push(std::mem::take(&mut current));
                    }
                }
            }
            if !current.is_empty() {
                series_runs.push(current);
            }
            let mut notes = Vec::new();
            if series_runs.is_empty() {
                notes.push("no data".to_string());
            } else {
                let points = |n: usize| if n == 1 { "point" } else { "points" };
                if bad > 0 {
                    notes.push(format!("{bad} NaN/inf {} not drawn", points(bad)));
                }
                if unpaired > 0 {
                    let p = points(unpaired);
                    notes.push(format!("{unpaired} {p} without x or y not drawn"));
                }
            }
            let text = match (s.name.is_empty(), notes.is_empty()) {
                (_, true) => s.name.clone(),
                (true, false) => format!("({})", notes.join(", ")),
                (false, false) => format!("{} ({})", s.name, notes.join(", ")),
            };
            if !text.is_empty() {
                entries.push((text, color(colors, k), s.dashed));
            }
            runs.push(series_runs);
        }
        let ys = || runs.iter().flatten().flatten().map(|p: &(f64, f64)| p.1);
        let y_integer = y_ticks.integer(ys());
        let y_range = data_range(ys(), y_integer, 0.05);
        Self {
            texts: entries.iter().map(|e| e.0.clone()).collect(),
            runs,
            entries,
            y_range,
            y_integer,
        }
    }

    /// Every drawable point.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.runs.iter().flatten().flatten().copied()
    }

    /// What layout needs of this panel.
    pub fn input<'a>(&'a self, p: &LinePlot) -> PanelInput<'a> {
        PanelInput {
            title: !p.title.is_empty(),
            x_label: !p.x_label.is_empty(),
            y_label: !p.y_label.is_empty(),
            y_range: self.y_range,
            y_integer: self.y_integer,
            legend: &self.texts,
            runs: &self.runs,
        }
    }
}

/// The font size at which `text` fits in `room` px (down to 8 px).
fn fitted(text: &str, size: f64, room: i32) -> f64 {
    let w = text_width(text, size);
    if w <= room || w == 0 {
        size
    } else {
        (size * room.max(1) as f64 / w as f64).max(8.0)
    }
}

fn style(size: f64, h: HPos, v: VPos) -> TextStyle<'static> {
    (FONT, size).into_font().color(&BLACK).pos(Pos::new(h, v))
}

/// Draws the figure title centred in `area` (`width` px wide).
pub(crate) fn title<DB: DrawingBackend>(area: &Area<DB>, text: &str, width: i32) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let size = fitted(text, 18.0, width - 2 * PAD);
    let font = (FONT, size)
        .into_font()
        .style(FontStyle::Bold)
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw_text(text, &font, (width / 2, 20))?;
    Ok(())
}

/// Draws one laid-out panel.
pub(crate) fn panel<DB: DrawingBackend>(
    area: &Area<DB>,
    p: &LinePlot,
    d: &Prepared,
    l: &PanelLayout,
    colors: &[usize],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let m = &l.mapping;
    let r = m.plot;
    let grid = RGBColor(230, 230, 230);
    for &x in &l.x.values {
        let px = m.px(x);
        area.draw(&PathElement::new(vec![(px, r.y0), (px, r.y1)], grid))?;
    }
    for &y in &l.y.values {
        let py = m.py(y);
        area.draw(&PathElement::new(vec![(r.x0, py), (r.x1, py)], grid))?;
    }
    for (k, (lines, s)) in l.lines.iter().zip(&p.series).enumerate() {
        let color = color(colors, k);
        let line_style = color.stroke_width(if s.dashed { 2 } else { 1 });
        for line in lines {
            match line.len() {
                0 => {}
                1 => area.draw(&Circle::new(line[0], 2, color.filled()))?,
                _ if s.dashed => {
                    area.draw(&DashedPathElement::new(line.clone(), 8, 5, line_style))?
                }
                _ => area.draw(&PathElement::new(line.clone(), line_style))?,
            }
        }
    }
    let frame = RGBColor(90, 90, 90);
    area.draw(&Rectangle::new([(r.x0, r.y0), (r.x1, r.y1)], frame))?;
    let below = style(TICK_FONT, HPos::Center, VPos::Top);
    for (&x, label) in l.x.values.iter().zip(&l.x.labels) {
        let px = m.px(x);
        area.draw(&PathElement::new(
            vec![(px, r.y1), (px, r.y1 + TICK)],
            frame,
        ))?;
        area.draw_text(label, &below, (px, r.y1 + TICK + GAP))?;
    }
    let left = style(TICK_FONT, HPos::Right, VPos::Center);
    for (&y, label) in l.y.values.iter().zip(&l.y.labels) {
        let py = m.py(y);
        area.draw(&PathElement::new(
            vec![(r.x0 - TICK, py), (r.x0, py)],
            frame,
        ))?;
        area.draw_text(label, &left, (r.x0 - TICK - GAP, py))?;
    }
    let cx = (r.x0 + r.x1) / 2;
    let cy = (r.y0 + r.y1) / 2;
    if !p.x_label.is_empty() {
        let size = fitted(&p.x_label, DESC_FONT, r.width());
        let y = r.y1 + TICK + GAP + text_height(TICK_FONT) + 2 * GAP;
        area.draw_text(&p.x_label, &style(size, HPos::Center, VPos::Top), (cx, y))?;
    }
    if !p.y_label.is_empty() {
        let size = fitted(&p.y_label, DESC_FONT, r.height());
        let font = style(size, HPos::Center, VPos::Center).transform(FontTransform::Rotate270);
        let x = PAD + text_height(DESC_FONT) / 2;
        area.draw_text(&p.y_label, &font, (x, cy))?;
    }
    if !p.title.is_empty() {
        let size = fitted(&p.title, TITLE_FONT, area.dim_in_pixel().0 as i32 - 2 * PAD);
        area.draw_text(&p.title, &style(size, HPos::Center, VPos::Top), (cx, PAD))?;
    }
    if d.runs.iter().all(|s| s.is_empty()) {
        let font = style(DESC_FONT, HPos::Center, VPos::Center).color(&RGBColor(120, 120, 120));
        area.draw_text("no data", &font, (cx, cy))?;
    }
    if let Some(b) = &l.legend {
        legend::draw(area, b, &d.entries)?;
    }
    Ok(())
}
