//! Where the viewer draws the human hand of a retargeted run: the 21 keypoints (human wrist
//! frame: origin at the wrist, `x` the palm normal, `y` from the little finger to the thumb,
//! `z` from the wrist to the fingers) mapped into the robot's base frame by one similarity
//! fixed for the run, `p = origin + scale R k` (docs/DESIGN.md, "Seeing a retargeted run"):
//!
//! - `R` turns the human axes onto the robot hand's own, read from the model at its open
//!   pose (`q = 0` clamped into the limits): `z` onto `u`, the direction from the robot's
//!   wrist (the deepest joint every fingertip depends on, else the base) to the mean of
//!   its fingertips; `y` onto `v`, the direction (normal to `u`) from the other fingertips'
//!   mean to the thumb's (the tip whose name starts with `th`, else the one farthest from
//!   the others across `u`); `x` onto `v x u`.
//! - `scale` is the robot's hand length (wrist to farthest fingertip, open) over the human's
//!   (the median over frames of the middle finger's chain length, wrist-MCP-PIP-DIP-tip,
//!   which does not change as the finger bends).
//! - `origin` puts the human wrist level with the robot's, beside the robot hand on its
//!   little-finger side: [`SIDE_GAP`] robot hand lengths beyond the outermost fingertip
//!   along `-v`.
//!
//! The human hand is thus drawn at the robot's size, with its fingers pointing the way the
//! robot's do and its thumb towards the robot.

use crate::retarget_file::KeypointLine;
use dexhand::kinematics::{clamp_to_limits, forward_kinematics};
use dexhand::{HandData, HandModel};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// The MediaPipe hand's bones (keypoint pairs): thumb, index, middle, ring, little, palm.
pub const BONES: [[usize; 2]; 21] = [
    [0, 1],
    [1, 2],
    [2, 3],
    [3, 4],
    [0, 5],
    [5, 6],
    [6, 7],
    [7, 8],
    [9, 10],
    [10, 11],
    [11, 12],
    [13, 14],
    [14, 15],
    [15, 16],
    [0, 17],
    [17, 18],
    [18, 19],
    [19, 20],
    [5, 9],
    [9, 13],
    [13, 17],
];

/// Gap between the robot's outermost little-side fingertip and the human wrist, in robot
/// hand lengths.
pub const SIDE_GAP: f64 = 0.7;

/// Decimals of a metre the page's keypoint coordinates are rounded to (5: 10 um; keeps the
/// page small).
pub const DECIMALS: i32 = 5;

/// The similarity `p = origin + scale R k` from the human wrist frame to the robot's base
/// frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HumanPlacement {
    /// Robot hand length over human hand length.
    pub scale: f64,
    /// `R`, row-major.
    pub rotation: [[f64; 3]; 3],
    /// Where the human wrist is drawn, m, robot base frame.
    pub origin: [f64; 3],
}

/// The human hand as the page draws it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HumanHand {
    /// `(frames x 21)` keypoints, m, robot base frame (placed, rounded to [`DECIMALS`]);
    /// `None` for a frame whose input line was bad (and skipped by the retargeter).
    pub frames: Vec<Option<Vec<[f64; 3]>>>,
    /// The bones, keypoint index pairs.
    pub bones: Vec<[usize; 2]>,
    /// How they were placed.
    pub placement: HumanPlacement,
}

/// Unit `a`, or `fallback` when `a` is (nearly) zero.
fn unit_or(a: Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    if a.norm() > 1e-9 {
        a.normalize()
    } else {
        fallback
    }
}

/// The median of the middle finger's chain length over `frames`, m.
fn human_length(frames: &[KeypointLine]) -> f64 {
    let mut lengths: Vec<f64> = frames
        .iter()
        .map(|f| {
            let p = |i: usize| Vector3::from(f.points[i]);
            [0, 9, 10, 11, 12]
                .windows(2)
                .map(|w| (p(w[1]) - p(w[0])).norm())
                .sum()
        })
        .collect();
    lengths.sort_by(f64::total_cmp);
    lengths.get(lengths.len() / 2).copied().unwrap_or(0.0)
}

impl HumanPlacement {
    /// The placement for `model` and the human `frames` (module docs).
    pub fn beside(model: &HandModel, frames: &[KeypointLine]) -> Self {
        let mut q = vec![0.0; model.dof()];
        clamp_to_limits(model, &mut q);
        let mut data = HandData::new(model);
        let base = model.base().translation.vector;
        let tips: Vec<Vector3<f64>> = match forward_kinematics(model, &mut data, &q) {
            Ok(()) => (0..model.n_tips()).map(|t| data.tip_position(t)).collect(),
            Err(_) => Vec::new(),
        };
        // the wrist: the deepest joint on every tip's path (supports are ascending)
        let wrist = (0..model.dof())
            .rev()
            .find(|&j| (0..model.n_tips()).all(|t| model.support(t).contains(&j)))
            .filter(|_| model.n_tips() > 0)
            .map_or(base, |j| data.joint_origins[j]);
        let mean = |ps: &[&Vector3<f64>]| {
            ps.iter().fold(Vector3::zeros(), |s, p| s + *p) / (ps.len().max(1) as f64)
        };
        let all: Vec<&Vector3<f64>> = tips.iter().collect();
        let u = unit_or(mean(&all) - wrist, Vector3::z());
        let across = |p: &Vector3<f64>| {
            let d = p - mean(&all);
            d - u * u.dot(&d)
        };
        let thumb = model
            .tip_names()
            .iter()
            .position(|n| {
                let short = n.rsplit('_').next().unwrap_or(n);
                short.to_ascii_lowercase().starts_with("th")
            })
            .filter(|&t| t < tips.len())
            .or_else(|| {
                (0..tips.len())
                    .max_by(|&a, &b| across(&tips[a]).norm().total_cmp(&across(&tips[b]).norm()))
            });
        let side = thumb.map_or(Vector3::zeros(), |t| {
            let others: Vec<&Vector3<f64>> = (0..tips.len())
                .filter(|&k| k != t)
                .map(|k| &tips[k])
                .collect();
            let d = tips[t]
                - if others.is_empty() {
                    wrist
                } else {
                    mean(&others)
                };
            d - u * u.dot(&d)
        });
        let helper = if u.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let v = unit_or(side, u.cross(&helper).normalize());
        let x = v.cross(&u);
        let r = Matrix3::from_columns(&[x, v, u]);
        let robot_length = tips.iter().map(|p| (p - wrist).norm()).fold(0.0, f64::max);
        let human = human_length(frames);
        let scale = if human > 1e-6 && robot_length > 1e-6 {
            robot_length / human
        } else {
            1.0
        };
        let little_side = tips.iter().map(|p| (p - wrist).dot(&v)).fold(0.0, f64::min);
        let origin = wrist + v * (little_side - SIDE_GAP * robot_length.max(1e-3));
        Self {
            scale,
            rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
            origin: [origin.x, origin.y, origin.z],
        }
    }

    /// Keypoint `k` (human wrist frame) in the robot's base frame.
    pub fn apply(&self, k: &[f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [0, 1, 2].map(|i| {
            self.origin[i] + self.scale * (r[i][0] * k[0] + r[i][1] * k[1] + r[i][2] * k[2])
        })
    }
}

impl HumanHand {
    /// The keypoints of `frames` placed by `placement`.
    pub fn new(frames: &[Option<KeypointLine>], placement: HumanPlacement) -> Self {
        // dividing by an exact power of ten gives the double nearest the decimal (short JSON)
        let grid = 10f64.powi(DECIMALS);
        let round = |x: f64| (x * grid).round() / grid;
        Self {
            frames: frames
                .iter()
                .map(|f| {
                    f.as_ref().map(|f| {
                        f.points
                            .iter()
                            .map(|k| placement.apply(k).map(round))
                            .collect()
                    })
                })
                .collect(),
            bones: BONES.to_vec(),
            placement,
        }
    }

    /// Keeps the frames at `keep` (the run's decimation).
    pub fn keep(&mut self, keep: &[usize]) {
        if keep.len() != self.frames.len() {
            self.frames = keep.iter().map(|&i| self.frames[i].clone()).collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retarget_file::KEYPOINTS;
    use dexhand::model::builtin::shadow_hand;

    /// A flat open right hand in the human wrist frame: fingers along z, thumb towards +y.
    fn open_hand() -> KeypointLine {
        let mut points = [[0.0; 3]; KEYPOINTS];
        let finger =
            |k: usize, y: f64| (0..4).map(move |j| (k + j, [0.0, y, 0.09 + 0.025 * j as f64]));
        for (k, p) in finger(5, 0.03)
            .chain(finger(9, 0.01))
            .chain(finger(13, -0.01))
            .chain(finger(17, -0.03))
        {
            points[k] = p;
        }
        for j in 0..4 {
            points[1 + j] = [0.0, 0.03 + 0.02 * j as f64, 0.02 + 0.015 * j as f64];
        }
        KeypointLine {
            line: 1,
            t: 0.0,
            points,
        }
    }

    #[test]
    fn the_human_hand_lies_beside_the_shadow_hand_at_its_size_and_orientation() {
        let model = shadow_hand();
        let hand = open_hand();
        let p = HumanPlacement::beside(&model, std::slice::from_ref(&hand));
        // scale: the Shadow Hand's length over this hand's 0.165 m middle finger chain
        assert!(p.scale > 0.5 && p.scale < 5.0, "{}", p.scale);
        // the Shadow Hand's fingers point along +z, its thumb towards +x, its palm to -y
        let r = p.rotation;
        assert!(r[2][2] > 0.95, "human z onto robot z: {r:?}");
        assert!(
            r[0][1] > 0.95,
            "human y (towards the thumb) onto robot x: {r:?}"
        );
        assert!(
            r[1][0] < -0.95,
            "human x (palm normal) onto robot -y: {r:?}"
        );
        // beside, on the little-finger side (-x), not overlapping the robot's fingertips
        let mut data = HandData::new(&model);
        let mut q = vec![0.0; model.dof()];
        clamp_to_limits(&model, &mut q);
        forward_kinematics(&model, &mut data, &q).unwrap();
        let robot_min_x = (0..5).map(|t| data.tip_position(t).x).fold(0.0, f64::min);
        let placed = HumanHand::new(&[Some(hand)], p);
        let frame = placed.frames[0].as_ref().unwrap();
        let human_max_x = frame.iter().map(|k| k[0]).fold(f64::MIN, f64::max);
        assert!(human_max_x < robot_min_x, "{human_max_x} < {robot_min_x}");
        // the human middle fingertip is as far from its wrist as the robot's longest finger
        let w = Vector3::from(frame[0]);
        let tip = Vector3::from(frame[12]);
        assert!((tip - w).norm() > 0.1);
        assert_eq!(placed.bones.len(), 21);
    }
}
