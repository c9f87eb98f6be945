//! Panel geometry: label areas sized to the measured tick labels (embedded font), the pixel
//! mapping of the data, tick steps that leave room between labels, and the legend's place.

use super::legend::{self, LegendBox};
use super::metrics::{
    text_height, text_width, Rect, DESC_FONT, GAP, PAD, TICK, TICK_FONT, TITLE_FONT,
};
use super::ticks::{first_step, AxisTicks};

/// Linear map from data coordinates to the pixels of a plot rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mapping {
    /// The plot rectangle.
    pub plot: Rect,
    /// Data x at the left and right edges.
    pub x: (f64, f64),
    /// Data y at the bottom and top edges.
    pub y: (f64, f64),
}

impl Mapping {
    /// Pixel column of data `x`.
    pub fn px(&self, x: f64) -> i32 {
        let f = (x - self.x.0) / (self.x.1 - self.x.0);
        (self.plot.x0 as f64 + f * self.plot.width() as f64).round() as i32
    }

    /// Pixel row of data `y`.
    pub fn py(&self, y: f64) -> i32 {
        let f = (y - self.y.0) / (self.y.1 - self.y.0);
        (self.plot.y1 as f64 - f * self.plot.height() as f64).round() as i32
    }

    /// A run of data points as a pixel polyline, keeping for each pixel column its first,
    /// lowest, highest and last point (the drawn envelope is unchanged).
    pub fn polyline(&self, run: &[(f64, f64)]) -> Vec<(i32, i32)> {
        let mut out: Vec<(i32, i32)> = Vec::new();
        let mut k = 0;
        while k < run.len() {
            let col = self.px(run[k].0);
            let first = (col, self.py(run[k].1));
            let (mut lo, mut hi, mut last) = (first, first, first);
            let mut j = k + 1;
            while j < run.len() && self.px(run[j].0) == col {
                let p = (col, self.py(run[j].1));
                if p.1 > lo.1 {
                    lo = p;
                }
                if p.1 < hi.1 {
                    hi = p;
                }
                last = p;
                j += 1;
            }
            for p in [first, lo, hi, last] {
                if out.last() != Some(&p) {
                    out.push(p);
                }
            }
            k = j;
        }
        out
    }
}

/// What layout needs of one panel.
pub(crate) struct PanelInput<'a> {
    /// Has a title line.
    pub title: bool,
    /// Has an x-axis description.
    pub x_label: bool,
    /// Has a y-axis description.
    pub y_label: bool,
    /// The y range.
    pub y_range: (f64, f64),
    /// Integer y ticks.
    pub y_integer: bool,
    /// Legend texts (empty: no legend).
    pub legend: &'a [String],
    /// Drawable runs of each series, data coordinates.
    pub runs: &'a [Vec<Vec<(f64, f64)>>],
}

/// Where everything of one panel goes, in the panel's own pixel coordinates.
#[derive(Debug, Clone)]
pub(crate) struct PanelLayout {
    /// Data to pixels (its `plot` is the plot rectangle).
    pub mapping: Mapping,
    /// X ticks.
    pub x: AxisTicks,
    /// Y ticks.
    pub y: AxisTicks,
    /// Legend box, if the panel has a legend.
    pub legend: Option<LegendBox>,
    /// Each series' runs as pixel polylines.
    pub lines: Vec<Vec<Vec<(i32, i32)>>>,
}

/// Ticks on an axis `length` px long: the smallest nice step whose labels keep at least
/// `room(widest label)` px apart.
fn fit_ticks((lo, hi): (f64, f64), length: i32, integer: bool, horizontal: bool) -> AxisTicks {
    let length = length.max(1) as f64;
    let most = if horizontal {
        (length / 70.0).clamp(2.0, 12.0)
    } else {
        (length / 25.0).clamp(2.0, 10.0)
    };
    let mut step = first_step(lo, hi, most as usize, integer);
    let mut ticks = AxisTicks::new(lo, hi, step);
    for _ in 0..12 {
        let need = if horizontal {
            widest(&ticks.labels) + 3 * GAP
        } else {
            text_height(TICK_FONT) + 2 * GAP
        };
        let spacing = step.value() / (hi - lo) * length;
        if spacing >= need as f64 || ticks.values.len() <= 2 {
            break;
        }
        step = step.next();
        ticks = AxisTicks::new(lo, hi, step);
    }
    ticks
}

fn widest(labels: &[String]) -> i32 {
    labels
        .iter()
        .map(|l| text_width(l, TICK_FONT))
        .max()
        .unwrap_or(0)
}

/// Top and bottom margins of a panel.
fn vertical_margins(p: &PanelInput) -> (i32, i32) {
    let tick_h = text_height(TICK_FONT);
    let top = if p.title {
        PAD + text_height(TITLE_FONT) + PAD
    } else {
        PAD + tick_h / 2 + GAP
    };
    let mut bottom = TICK + GAP + tick_h + PAD;
    if p.x_label {
        bottom += 2 * GAP + text_height(DESC_FONT);
    }
    (top, bottom)
}

/// Lays out stacked panels of `width` x `panel_height` px sharing the x range: a common left
/// edge (the widest y labels), a common right edge (room for the last x label and for
/// legends that no corner of their plot can hold), and per-panel y ticks and legends.
pub(crate) fn layout(
    width: i32,
    panel_height: i32,
    (x_range, x_integer): ((f64, f64), bool),
    panels: &[PanelInput],
) -> Vec<PanelLayout> {
    let desc_h = text_height(DESC_FONT);
    // y ticks and left label areas, per panel
    let vertical: Vec<(i32, i32, AxisTicks)> = panels
        .iter()
        .map(|p| {
            let (top, bottom) = vertical_margins(p);
            let h = (panel_height - top - bottom).max(10);
            (top, h, fit_ticks(p.y_range, h, p.y_integer, false))
        })
        .collect();
    let mut left = panels
        .iter()
        .zip(&vertical)
        .map(|(p, (_, _, y))| {
            let desc = if p.y_label { desc_h + 2 * GAP } else { 0 };
            PAD + desc + widest(&y.labels) + GAP + TICK
        })
        .max()
        .unwrap_or(PAD);
    let mut reserve = 0;
    let mut out = Vec::new();
    for _ in 0..4 {
        // x ticks for the plot width, and room right of the plot for the last x label
        let mut right = 2 * PAD;
        let mut x = AxisTicks::default();
        for _ in 0..3 {
            x = fit_ticks(x_range, width - left - right - reserve, x_integer, true);
            let half = x.labels.last().map_or(0, |l| text_width(l, TICK_FONT) / 2);
            let first = x.labels.first().map_or(0, |l| text_width(l, TICK_FONT) / 2);
            left = left.max(first + PAD);
            let need = (half + PAD).max(2 * PAD);
            if need <= right {
                break;
            }
            right = need;
        }
        let plot_x1 = (width - right - reserve).max(left + 10);
        let mut needed = 0;
        out = panels
            .iter()
            .zip(&vertical)
            .map(|(p, (top, h, y))| {
                let mapping = Mapping {
                    plot: Rect {
                        x0: left,
                        y0: *top,
                        x1: plot_x1,
                        y1: top + h,
                    },
                    x: x_range,
                    y: p.y_range,
                };
                let lines: Vec<Vec<Vec<(i32, i32)>>> = p
                    .runs
                    .iter()
                    .map(|s| s.iter().map(|r| mapping.polyline(r)).collect())
                    .collect();
                let legend = if p.legend.iter().all(|t| t.is_empty()) {
                    None
                } else {
                    let flat: Vec<&[(i32, i32)]> =
                        lines.iter().flatten().map(|l| l.as_slice()).collect();
                    let b = legend::place(mapping.plot, p.legend, &flat);
                    if b.outside {
                        needed = needed.max(b.rect.width() + 2 * PAD);
                    }
                    Some(b)
                };
                PanelLayout {
                    mapping,
                    x: x.clone(),
                    y: y.clone(),
                    legend,
                    lines,
                }
            })
            .collect();
        if needed <= reserve {
            break;
        }
        reserve = needed;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_areas_fit_the_widest_tick_label() {
        let runs = vec![vec![vec![(0.0, 0.0), (100.0, 123456.0)]]];
        let p = PanelInput {
            title: true,
            x_label: true,
            y_label: true,
            y_range: (0.0, 123456.0),
            y_integer: false,
            legend: &[],
            runs: &runs,
        };
        let l = &layout(800, 400, ((0.0, 100.0), true), &[p])[0];
        let plot = l.mapping.plot;
        let widest_y =
            l.y.labels
                .iter()
                .map(|s| text_width(s, TICK_FONT))
                .max()
                .unwrap();
        assert!(widest_y > 30);
        // the y labels (right-aligned at the tick) start right of the y description
        assert!(plot.x0 - TICK - GAP - widest_y >= PAD + text_height(DESC_FONT));
        // the last x label (centred on the right edge) ends inside the panel
        let last = l.x.labels.last().unwrap();
        assert_eq!(last, "100");
        assert!(plot.x1 + text_width(last, TICK_FONT) / 2 < 800);
        assert!(l.x.labels.iter().all(|s| !s.contains('.')));
    }

    #[test]
    fn polyline_keeps_the_envelope_of_each_column() {
        let m = Mapping {
            plot: Rect {
                x0: 0,
                y0: 0,
                x1: 10,
                y1: 100,
            },
            x: (0.0, 1.0),
            y: (0.0, 1.0),
        };
        let run: Vec<(f64, f64)> = (0..1000)
            .map(|k| (k as f64 / 999.0, if k % 2 == 0 { 0.2 } else { 0.8 }))
            .collect();
        let line = m.polyline(&run);
        assert!(line.len() <= 4 * 11);
        assert!(line.iter().any(|p| p.1 == 80) && line.iter().any(|p| p.1 == 20));
    }
}
