//! The retargeting modes: how a frame's keypoints become fingertip targets in the model's
//! base frame (docs/DESIGN.md section 13).
//!
//! With `R` the map's rotation (data -> base), `o` its origin, `k_i` keypoint `i`:
//! - `position`: `p_t = o + s R k_t`, one similarity transform for the whole run (the
//!   wrist keypoint is the data frame's origin, so the translation is `o`, or the one fitted
//!   with the scale on the first frame);
//! - `vector`: `p_t = o + s R (k_t - k_{o_t})`, with `o_t` the entry's origin keypoint (the
//!   wrist by default, when the two modes differ only in the scale);
//! - `pinch`: vector mode's targets, then each thumb-finger pair whose human tips are
//!   closer than `open_above` is pulled towards its midpoint: with `w` rising linearly from
//!   0 at `open_above` to 1 at `close_below`, each tip moves `w` of the way to the point
//!   `gap / 2` from the midpoint on its side (the thumb by the weighted mean of its pairs'
//!   moves), so a human pinch closes on the robot even where the robot's proportions would
//!   leave a gap (DexPilot's idea).

use super::map::{ResolvedMap, KEYPOINTS};
use nalgebra::Vector3;
use std::fmt;
use std::str::FromStr;

/// How keypoints become fingertip targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RetargetMode {
    /// Origin-to-tip vectors, scaled (the default, dex-retargeting's teleoperation mode).
    #[default]
    Vector,
    /// Each tip follows its keypoint through one similarity transform.
    Position,
    /// Vectors, with human pinches closed on the robot.
    Pinch,
}

impl RetargetMode {
    /// The CLI names.
    pub const NAMES: [&'static str; 3] = ["vector", "position", "pinch"];

    /// The CLI name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Vector => "vector",
            Self::Position => "position",
            Self::Pinch => "pinch",
        }
    }

    /// Writes each map entry's target (m, base frame) into `out` (`map.len()` long) for the
    /// keypoints `k` with scale `scale` and the data origin at `origin` (the map's origin;
    /// position mode's may be fitted). Allocation-free.
    pub fn targets(
        &self,
        map: &ResolvedMap,
        scale: f64,
        origin: &Vector3<f64>,
        k: &[Vector3<f64>; KEYPOINTS],
        out: &mut [Vector3<f64>],
    ) {
        for i in 0..map.len() {
            let v = match self {
                Self::Position => k[map.keypoint[i]],
                Self::Vector | Self::Pinch => k[map.keypoint[i]] - k[map.origin_keypoint[i]],
            };
            out[i] = origin + scale * (map.rotation * v);
        }
        if let (Self::Pinch, Some(thumb)) = (self, map.thumb) {
            close_pinches(map, thumb, k, out);
        }
    }
}

/// Pulls every thumb-finger pair together by its pinch weight (see the module docs).
fn close_pinches(
    map: &ResolvedMap,
    thumb: usize,
    k: &[Vector3<f64>; KEYPOINTS],
    out: &mut [Vector3<f64>],
) {
    let p = map.pinch;
    let thumb_target = out[thumb];
    let mut thumb_move = Vector3::zeros();
    let mut total = 0.0;
    for i in 0..map.len() {
        if i == thumb {
            continue;
        }
        let human = (k[map.keypoint[i]] - k[map.keypoint[thumb]]).norm();
        let w = ((p.open_above - human) / (p.open_above - p.close_below)).clamp(0.0, 1.0);
        if w == 0.0 {
            continue;
        }
        let mid = 0.5 * (thumb_target + out[i]);
        let across = out[i] - thumb_target;
        let u = across.try_normalize(1e-9).unwrap_or_else(Vector3::zeros);
        out[i] += w * (mid + 0.5 * p.gap * u - out[i]);
        thumb_move += w * (mid - 0.5 * p.gap * u - thumb_target);
        total += w;
    }
    if total > 0.0 {
        out[thumb] = thumb_target + thumb_move / total.max(1.0);
    }
}

impl fmt::Display for RetargetMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown mode name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown retargeting mode '{0}' (modes: vector, position, pinch)")]
pub struct UnknownMode(pub String);

impl FromStr for RetargetMode {
    type Err = UnknownMode;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "vector" => Ok(Self::Vector),
            "position" => Ok(Self::Position),
            "pinch" => Ok(Self::Pinch),
            _ => Err(UnknownMode(s.to_string())),
        }
    }
}
