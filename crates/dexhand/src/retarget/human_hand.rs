//! A kinematic human hand: finger joint angles to the 21 MediaPipe keypoints in the data's
//! wrist frame (`x` the palm normal, `y` from the little finger towards the thumb, `z` from
//! the wrist towards the fingers), for generated test trajectories.
//!
//! Each finger is a chain from its knuckle (MCP) of three bones that flex towards `+x`
//! (the palm side) in the plane of the finger's direction and `x`; the thumb's three bones
//! start at its CMC keypoint and flex towards the palm's middle. Lengths are those of an
//! adult hand (the shipped recording's first frame).

use super::frame_input::HandFrame;
use super::map::KEYPOINTS;
use nalgebra::Vector3;

/// Joint angles of the human hand (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandPose {
    /// `[finger][joint]`: thumb (CMC, MCP, IP), index, middle, ring, little (MCP, PIP, DIP);
    /// flexion, 0 straight.
    pub flexion: [[f64; 3]; 5],
}

impl HandPose {
    /// The open hand.
    pub fn open() -> Self {
        Self::default()
    }

    /// A fist: every finger joint flexed, the thumb folded over.
    pub fn fist() -> Self {
        let finger = [1.4, 1.5, 0.9];
        Self {
            flexion: [[0.5, 0.6, 0.6], finger, finger, finger, finger],
        }
    }

    /// The pose `s` of the way from `self` to `other` (joint by joint).
    pub fn lerp(&self, other: &Self, s: f64) -> Self {
        let mut out = *self;
        for f in 0..5 {
            for j in 0..3 {
                out.flexion[f][j] += s * (other.flexion[f][j] - self.flexion[f][j]);
            }
        }
        out
    }
}

/// The hand's geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanHand {
    /// m: the thumb's CMC and each finger's MCP keypoint.
    bases: [Vector3<f64>; 5],
    /// Unit: each chain's direction when straight.
    directions: [Vector3<f64>; 5],
    /// Unit, orthogonal to `directions`: the direction each chain flexes towards.
    flex_towards: [Vector3<f64>; 5],
    /// m: the three bone lengths of each chain.
    lengths: [[f64; 3]; 5],
}

impl Default for HumanHand {
    fn default() -> Self {
        Self::new()
    }
}

impl HumanHand {
    /// An adult right hand.
    pub fn new() -> Self {
        let x = Vector3::x();
        let bases = [
            Vector3::new(0.010, 0.031, 0.020),
            Vector3::new(0.0, 0.025, 0.088),
            Vector3::new(0.0, 0.0, 0.092),
            Vector3::new(0.0, -0.022, 0.086),
            Vector3::new(0.0, -0.039, 0.070),
        ];
        // fingers fan out a little; the thumb points out and up
        let directions = [
            Vector3::new(-0.1, 0.7, 0.7).normalize(),
            Vector3::new(0.0, 0.12, 1.0).normalize(),
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, -0.12, 1.0).normalize(),
            Vector3::new(0.0, -0.25, 1.0).normalize(),
        ];
        let mut flex_towards = [x; 5];
        // the thumb folds towards the palm's middle, across to the fingers
        let across = Vector3::new(1.0, -0.8, 0.2);
        flex_towards[0] = (across - directions[0] * across.dot(&directions[0])).normalize();
        let lengths = [
            [0.034, 0.032, 0.027],
            [0.040, 0.024, 0.022],
            [0.043, 0.027, 0.024],
            [0.040, 0.025, 0.023],
            [0.032, 0.019, 0.020],
        ];
        Self {
            bases,
            directions,
            flex_towards,
            lengths,
        }
    }

    /// The 21 keypoints of `pose` (m, the wrist frame).
    pub fn keypoints(&self, pose: &HandPose) -> [Vector3<f64>; KEYPOINTS] {
        let mut k = [Vector3::zeros(); KEYPOINTS];
        for f in 0..5 {
            let mut p = self.bases[f];
            k[4 * f + 1] = p;
            let mut angle = 0.0;
            for j in 0..3 {
                angle += pose.flexion[f][j];
                let d = angle.cos() * self.directions[f] + angle.sin() * self.flex_towards[f];
                p += self.lengths[f][j] * d;
                k[4 * f + 2 + j] = p;
            }
        }
        k
    }

    /// A pinch of the thumb and the index finger: the index half flexed, its knuckle and the
    /// thumb's joints searched (a grid) to bring the two tips closest.
    pub fn pinch(&self) -> HandPose {
        let mut pose = HandPose::open();
        pose.flexion[1] = [0.7, 0.7, 0.35];
        let mut best = (f64::INFINITY, pose);
        for index in 0..=6 {
            for a in 0..=20 {
                for b in 0..=20 {
                    for c in 0..=10 {
                        let mut trial = pose;
                        trial.flexion[1][0] = 0.4 + 0.1 * index as f64;
                        trial.flexion[0] = [a as f64 * 0.06, b as f64 * 0.06, c as f64 * 0.08];
                        let k = self.keypoints(&trial);
                        let d = (k[4] - k[8]).norm();
                        if d < best.0 {
                            best = (d, trial);
                        }
                    }
                }
            }
        }
        best.1
    }

    /// A trajectory at `fps` frames per second: open -> fist -> open -> pinch -> open, each
    /// move `seconds` long with a smooth (cosine) time profile.
    pub fn open_fist_pinch(&self, fps: f64, seconds: f64) -> Vec<HandFrame> {
        let (open, fist, pinch) = (HandPose::open(), HandPose::fist(), self.pinch());
        let moves = [(open, fist), (fist, open), (open, pinch), (pinch, open)];
        let per_move = (fps * seconds).round().max(1.0) as usize;
        let mut frames = Vec::with_capacity(moves.len() * per_move + 1);
        for (m, (from, to)) in moves.iter().enumerate() {
            for i in 0..per_move {
                let s = 0.5 - 0.5 * (std::f64::consts::PI * i as f64 / per_move as f64).cos();
                let n = m * per_move + i;
                frames.push(HandFrame {
                    t: n as f64 / fps,
                    keypoints: self.keypoints(&from.lerp(to, s)),
                });
            }
        }
        frames.push(HandFrame {
            t: (moves.len() * per_move) as f64 / fps,
            keypoints: self.keypoints(&open),
        });
        frames
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_open_hand_points_along_z_and_the_pinch_closes() {
        let hand = HumanHand::new();
        let k = hand.keypoints(&HandPose::open());
        // fingers along +z, the index on the thumb's side (+y) of the little finger
        for tip in [8, 12, 16, 20] {
            assert!(k[tip].z > 0.13, "{tip}: {}", k[tip]);
        }
        assert!(k[8].y > k[20].y);
        // a fist brings the tips to the palm side (+x), towards the wrist
        let f = hand.keypoints(&HandPose::fist());
        assert!(f[12].x > 0.03 && f[12].z < k[12].z - 0.05, "{}", f[12]);
        let p = hand.keypoints(&hand.pinch());
        assert!((p[4] - p[8]).norm() < 0.015, "{}", (p[4] - p[8]).norm());
    }
}
