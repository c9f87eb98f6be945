//! The glitch gate: a keypoint that moves faster than a human hand does is held for one
//! frame (docs/DESIGN.md section 13).
//!
//! A detector glitch is a keypoint that jumps away for a frame and back. The gate compares
//! each keypoint with its last accepted position: a move of at most `speed * dt` is accepted
//! at once (normal motion passes unchanged: no filter, no lag); a longer one is held (the
//! keypoint keeps its accepted position) for one frame, and accepted on the next whatever it
//! is. A one-frame glitch thus never reaches the robot, a genuine fast move reaches it one
//! frame late, and no keypoint is ever held for two frames in a row, so the gate cannot
//! freeze a hand that keeps moving fast.

use super::map::KEYPOINTS;
use nalgebra::Vector3;

/// The glitch gate's state: the accepted keypoints and which were held last frame.
#[derive(Debug, Clone, PartialEq)]
pub struct KeypointGate {
    /// m/s: the fastest plausible keypoint speed.
    speed: f64,
    /// m, the data's wrist frame: the keypoints as accepted (the retargeter's input).
    accepted: [Vector3<f64>; KEYPOINTS],
    /// Which keypoints were held on the last frame.
    held: [bool; KEYPOINTS],
    started: bool,
}

impl KeypointGate {
    /// A gate accepting keypoint speeds up to `speed` (m/s, > 0; `f64::INFINITY` accepts
    /// everything).
    pub fn new(speed: f64) -> Self {
        Self {
            speed,
            accepted: [Vector3::zeros(); KEYPOINTS],
            held: [false; KEYPOINTS],
            started: false,
        }
    }

    /// The accepted keypoints of the last frame.
    pub fn accepted(&self) -> &[Vector3<f64>; KEYPOINTS] {
        &self.accepted
    }

    /// Gates one frame `dt` seconds after the previous one (`None` for the first frame,
    /// which is accepted whole) and returns the accepted keypoints and how many were held.
    /// Allocation-free.
    pub fn admit(
        &mut self,
        dt: Option<f64>,
        raw: &[Vector3<f64>; KEYPOINTS],
    ) -> (&[Vector3<f64>; KEYPOINTS], usize) {
        let mut held = 0;
        match dt.filter(|_| self.started) {
            None => {
                self.accepted = *raw;
                self.held = [false; KEYPOINTS];
                self.started = true;
            }
            Some(dt) => {
                let reach = self.speed * dt;
                for k in 0..KEYPOINTS {
                    let plausible = (raw[k] - self.accepted[k]).norm() <= reach;
                    if plausible || self.held[k] {
                        self.accepted[k] = raw[k];
                        self.held[k] = false;
                    } else {
                        self.held[k] = true;
                        held += 1;
                    }
                }
            }
        }
        (&self.accepted, held)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_frame_glitch_is_held_and_a_lasting_move_lands_one_frame_late() {
        let mut gate = KeypointGate::new(1.0);
        let dt = Some(1.0 / 30.0);
        let mut frame = [Vector3::new(0.0, 0.0, 0.1); KEYPOINTS];
        gate.admit(None, &frame);
        // normal motion (0.6 m/s) passes unchanged
        frame[8].x += 0.02;
        let (kp, held) = gate.admit(dt, &frame);
        assert_eq!((kp[8], held), (frame[8], 0));
        // a glitch of 2.5 m/s for one frame is held, and the return is accepted
        let before = frame[8];
        frame[8].x += 0.083;
        let (kp, held) = gate.admit(dt, &frame);
        assert_eq!((kp[8], held), (before, 1));
        frame[8] = before;
        let (kp, held) = gate.admit(dt, &frame);
        assert_eq!((kp[8], held), (before, 0));
        // a jump that stays is accepted on the next frame
        frame[8].x += 0.1;
        assert_eq!(gate.admit(dt, &frame).1, 1);
        let (kp, held) = gate.admit(dt, &frame);
        assert_eq!((kp[8], held), (frame[8], 0));
    }
}
