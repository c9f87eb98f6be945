//! Text metrics of the embedded font and pixel rectangles: what the panel layout and the legend
//! both measure with.

use super::{register_fonts, FONT};
use plotters::prelude::IntoFont;

/// Tick label font size (px).
pub(crate) const TICK_FONT: f64 = 14.0;
/// Axis description font size (px).
pub(crate) const DESC_FONT: f64 = 15.0;
/// Panel title font size (px).
pub(crate) const TITLE_FONT: f64 = 16.0;
/// Length of a tick mark (px).
pub(crate) const TICK: i32 = 5;
/// Gap between a tick mark and its label, and between stacked texts (px).
pub(crate) const GAP: i32 = 4;
/// Outer margin of a panel (px).
pub(crate) const PAD: i32 = 8;

/// Width of `text` in the embedded font at `size` px.
pub(crate) fn text_width(text: &str, size: f64) -> i32 {
    register_fonts();
    match (FONT, size).into_font().box_size(text) {
        Ok((w, _)) => w as i32,
        Err(_) => (0.6 * size * text.chars().count() as f64).ceil() as i32,
    }
}

/// Height of a line of text at `size` px (what plotters lays out for the embedded font).
pub(crate) fn text_height(size: f64) -> i32 {
    (size / 1.24).ceil() as i32
}

/// A pixel rectangle, corners inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Rect {
    /// Left.
    pub x0: i32,
    /// Top.
    pub y0: i32,
    /// Right.
    pub x1: i32,
    /// Bottom.
    pub y1: i32,
}

impl Rect {
    /// Width in pixels.
    pub fn width(&self) -> i32 {
        self.x1 - self.x0
    }
    /// Height in pixels.
    pub fn height(&self) -> i32 {
        self.y1 - self.y0
    }
}
