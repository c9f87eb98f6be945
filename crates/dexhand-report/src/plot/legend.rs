//! The legend: a box of line samples and names, put in the corner of the plot that covers no
//! drawn line, or right of the plot (in columns if it is tall) when every corner would.

use super::metrics::{text_width, Rect, GAP, PAD};
use super::FONT;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Legend font size (px).
pub(crate) const LEGEND_FONT: f64 = 13.0;
/// Length of the line sample (px).
const SAMPLE: i32 = 22;
/// Height of one entry (px).
const ROW: i32 = 18;
/// Inner margin of the box, and its distance from the plot frame (px).
const INSET: i32 = 6;

/// A placed legend.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct LegendBox {
    /// The box, panel pixels.
    pub rect: Rect,
    /// Entries per column.
    pub rows: usize,
    /// Width of one column (px).
    pub column_width: i32,
    /// Right of the plot rather than in one of its corners.
    pub outside: bool,
}

fn column_width(texts: &[String]) -> i32 {
    let widest = texts
        .iter()
        .map(|t| text_width(t, LEGEND_FONT))
        .max()
        .unwrap_or(0);
    SAMPLE + GAP + widest + INSET
}

fn size(texts: &[String], rows: usize) -> (i32, i32) {
    let rows = rows.max(1);
    let columns = texts.len().div_ceil(rows).max(1) as i32;
    (
        INSET + columns * column_width(texts),
        rows as i32 * ROW + INSET,
    )
}

/// Places a legend of `texts` for a plot whose drawn lines (pixel polylines) are `lines`:
/// the emptiest corner if it covers no line, else right of the plot.
pub(crate) fn place(plot: Rect, texts: &[String], lines: &[&[(i32, i32)]]) -> LegendBox {
    let n = texts.len();
    if let Some(rect) = free_corner(plot, size(texts, n), lines) {
        return LegendBox {
            rect,
            rows: n,
            column_width: column_width(texts),
            outside: false,
        };
    }
    let fit = ((plot.height() - INSET) / ROW).max(1) as usize;
    let columns = n.div_ceil(fit).max(1);
    let rows = n.div_ceil(columns).max(1);
    let (w, h) = size(texts, rows);
    let x0 = plot.x1 + PAD;
    LegendBox {
        rect: Rect {
            x0,
            y0: plot.y0,
            x1: x0 + w,
            y1: plot.y0 + h,
        },
        rows,
        column_width: column_width(texts),
        outside: true,
    }
}

/// The corner of `plot` (upper right, upper left, lower right, lower left, in that order of
/// preference) where a box of `(w, h)` crosses the fewest line segments, if that is none.
pub(crate) fn free_corner(plot: Rect, (w, h): (i32, i32), lines: &[&[(i32, i32)]]) -> Option<Rect> {
    if w + 2 * INSET > plot.width() || h + 2 * INSET > plot.height() {
        return None;
    }
    let (left, right) = (plot.x0 + INSET, plot.x1 - INSET - w);
    let (top, bottom) = (plot.y0 + INSET, plot.y1 - INSET - h);
    let corners = [(right, top), (left, top), (right, bottom), (left, bottom)];
    let (count, rect) = corners
        .iter()
        .map(|&(x0, y0)| {
            let r = Rect {
                x0,
                y0,
                x1: x0 + w,
                y1: y0 + h,
            };
            (covered(r, lines), r)
        })
        .min_by_key(|(c, _)| *c)?;
    (count == 0).then_some(rect)
}

/// How many segments (and lone points) of `lines` come within 3 px of `r`.
pub(crate) fn covered(r: Rect, lines: &[&[(i32, i32)]]) -> usize {
    let r = Rect {
        x0: r.x0 - 3,
        y0: r.y0 - 3,
        x1: r.x1 + 3,
        y1: r.y1 + 3,
    };
    lines
        .iter()
        .map(|l| match l {
            [] => 0,
            [p] => usize::from(segment_hits(r, *p, *p)),
            _ => l.windows(2).filter(|s| segment_hits(r, s[0], s[1])).count(),
        })
        .sum()
}

/// Whether segment `a`-`b` meets rectangle `r` (Liang-Barsky clipping).
fn segment_hits(r: Rect, a: (i32, i32), b: (i32, i32)) -> bool {
    let (ax, ay) = (a.0 as f64, a.1 as f64);
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, ax - r.x0 as f64),
        (dx, r.x1 as f64 - ax),
        (-dy, ay - r.y0 as f64),
        (dy, r.y1 as f64 - ay),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// One legend entry: text, colour, dashed.
pub(crate) type Entry = (String, RGBColor, bool);

/// Draws the legend box and its entries (column by column).
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    b: &LegendBox,
    entries: &[Entry],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let r = b.rect;
    area.draw(&Rectangle::new(
        [(r.x0, r.y0), (r.x1, r.y1)],
        WHITE.mix(0.85).filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(r.x0, r.y0), (r.x1, r.y1)],
        RGBColor(180, 180, 180).stroke_width(1),
    ))?;
    let font = (FONT, LEGEND_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let rows = b.rows.max(1);
    for (k, (text, color, dashed)) in entries.iter().enumerate() {
        let x = r.x0 + INSET + (k / rows) as i32 * b.column_width;
        let y = r.y0 + INSET / 2 + (k % rows) as i32 * ROW + ROW / 2;
        let style = color.stroke_width(2);
        if *dashed {
            area.draw(&DashedPathElement::new(
                vec![(x, y), (x + SAMPLE, y)],
                5,
                3,
                style,
            ))?;
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + SAMPLE, y)], style))?;
        }
        area.draw_text(text, &font, (x + SAMPLE + GAP, y))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLOT: Rect = Rect {
        x0: 100,
        y0: 20,
        x1: 700,
        y1: 420,
    };

    /// A curve rising from the lower left to the upper right along the bottom and right
    /// edges (like y = x^8): the upper left is the only empty corner.
    fn rising() -> Vec<(i32, i32)> {
        (0..=600)
            .map(|k| {
                let f = k as f64 / 600.0;
                (100 + k, 420 - (400.0 * f.powi(8)).round() as i32)
            })
            .collect()
    }

    #[test]
    fn legend_goes_to_the_empty_corner() {
        let line = rising();
        let lines = [line.as_slice()];
        let r = free_corner(PLOT, (120, 50), &lines).unwrap();
        assert_eq!((r.x0, r.y0), (PLOT.x0 + INSET, PLOT.y0 + INSET));
        assert_eq!(covered(r, &lines), 0);
        // a curve falling from the upper left: the upper right is empty and preferred
        let falling: Vec<(i32, i32)> = line.iter().map(|&(x, y)| (800 - x, y)).collect();
        let r = free_corner(PLOT, (120, 50), &[falling.as_slice()]).unwrap();
        assert_eq!(r.x1, PLOT.x1 - INSET);
        assert_eq!(r.y0, PLOT.y0 + INSET);
    }

    #[test]
    fn legend_leaves_the_plot_when_no_corner_is_free() {
        // a zig-zag over the whole plot
        let zig: Vec<(i32, i32)> = (0..=60)
            .map(|k| (100 + 10 * k, if k % 2 == 0 { 20 } else { 420 }))
            .collect();
        let lines = [zig.as_slice()];
        assert!(free_corner(PLOT, (120, 50), &lines).is_none());
        let texts = vec!["one".to_string(), "two".to_string()];
        let b = place(PLOT, &texts, &lines);
        assert!(b.outside && b.rect.x0 > PLOT.x1);
        // a lone point counts too
        let dot = [(PLOT.x0 + 10, PLOT.y0 + 10)];
        assert_eq!(
            covered(
                Rect {
                    x0: 105,
                    y0: 25,
                    x1: 200,
                    y1: 60
                },
                &[&dot]
            ),
            1
        );
    }

    #[test]
    fn tall_legends_outside_use_columns() {
        let texts: Vec<String> = (0..40).map(|k| format!("joint {k}")).collect();
        let short = Rect {
            x0: 100,
            y0: 20,
            x1: 700,
            y1: 220,
        };
        let b = place(short, &texts, &[]);
        assert!(b.outside);
        assert!(b.rect.height() <= short.height());
        assert!(b.rows * texts.len().div_ceil(b.rows) >= texts.len());
    }

    #[test]
    fn segments_crossing_a_box_without_a_vertex_inside_count() {
        let r = Rect {
            x0: 10,
            y0: 10,
            x1: 20,
            y1: 20,
        };
        assert!(segment_hits(r, (0, 15), (30, 15)));
        assert!(segment_hits(r, (0, 0), (30, 30)));
        assert!(!segment_hits(r, (0, 0), (30, 0)));
        assert!(!segment_hits(r, (0, 30), (8, 22)));
    }
}
