//! The figures of a retargeting run, accumulated frame by frame: time per frame, joint-limit
//! violations, the largest joint step and speed, and the errors of the mode (tip distance to
//! target; vector angle and length errors as dex-retargeting measures them).

use super::retargeter::{RetargetStep, Retargeter};
use crate::model::HandModel;
use serde::Serialize;

/// Statistics of a sample: mean, median, 95th percentile, max.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile (nearest rank).
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Spread {
    /// The spread of `values` (all zero when empty).
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let rank = |p: f64| v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        let median = if v.len() % 2 == 1 {
            v[v.len() / 2]
        } else {
            0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
        };
        Self {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            median,
            p95: rank(0.95),
            max: v[v.len() - 1],
        }
    }
}

/// The largest joint change between two frames.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct LargestStep {
    /// rad (or m).
    pub step: f64,
    /// The joint.
    pub joint: String,
    /// The frame (1-based) the step leads to.
    pub frame: usize,
}

/// The fastest joint relative to its velocity limit.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct LargestSpeed {
    /// rad/s (or m/s).
    pub speed: f64,
    /// The joint's velocity limit.
    pub limit: f64,
    /// The joint.
    pub joint: String,
    /// The frame (1-based).
    pub frame: usize,
}

/// The accumulated figures of a run ([`RunSummary::add`] per frame, [`RunSummary::finish`]).
#[derive(Debug, Clone, Default)]
pub struct RunSummary {
    times_us: Vec<f64>,
    tip_errors_mm: Vec<f64>,
    angle_errors_deg: Vec<f64>,
    length_errors_mm: Vec<f64>,
    limit_violations: usize,
    largest_step: LargestStep,
    largest_speed: LargestSpeed,
    /// The largest speed over limit so far (speed / limit).
    speed_ratio: f64,
    jumps: usize,
    held: usize,
    frames: usize,
    bad_frames: usize,
    prev: Option<(f64, Vec<f64>)>,
}

/// The figures of a finished run (the CLI's `--json` summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunFigures {
    /// Frames retargeted.
    pub frames: usize,
    /// Frames rejected as bad input.
    pub bad_frames: usize,
    /// us: time per frame.
    pub time_us: Spread,
    /// (frame, joint) entries outside the joint limits (0: the limits hold exactly).
    pub limit_violations: usize,
    /// Frame steps in which some joint moved more than 0.3 rad.
    pub jumps_over_0_3_rad: usize,
    /// The largest joint change between two frames.
    pub largest_step: LargestStep,
    /// The fastest joint, relative to its velocity limit.
    pub largest_speed: LargestSpeed,
    /// mm: each mapped tip's distance to its target.
    pub tip_error_mm: Spread,
    /// deg: the angle between the robot's origin-to-tip vector and its target's.
    pub vector_angle_error_deg: Spread,
    /// mm: the difference of their lengths.
    pub vector_length_error_mm: Spread,
    /// Keypoints the glitch gate held, over all frames.
    pub keypoints_held: usize,
}

impl RunSummary {
    /// An empty summary.
    pub fn new() -> Self {
        Self::default()
    }

    /// Counts a bad frame.
    pub fn add_bad_frame(&mut self) {
        self.bad_frames += 1;
    }

    /// Adds the frame `step` of `retargeter` that took `time_us`.
    pub fn add(&mut self, retargeter: &Retargeter, step: &RetargetStep, time_us: f64) {
        let model: &HandModel = retargeter.model();
        let origin = retargeter.map().origin;
        self.frames += 1;
        self.times_us.push(time_us);
        self.held += step.held;
        for (j, v) in step.q.iter().enumerate() {
            if *v < model.lower()[j] || *v > model.upper()[j] {
                self.limit_violations += 1;
            }
        }
        for (tip, target) in step.tips.iter().zip(&step.targets) {
            self.tip_errors_mm.push(1e3 * (tip - target).norm());
            let (r, h) = (tip - origin, target - origin);
            let cos = r.dot(&h) / (r.norm() * h.norm() + 1e-12);
            self.angle_errors_deg
                .push(cos.clamp(-1.0, 1.0).acos().to_degrees());
            self.length_errors_mm
                .push(1e3 * (r.norm() - h.norm()).abs());
        }
        if let Some((t_prev, q_prev)) = &self.prev {
            let dt = step.t - t_prev;
            let mut frame_max = 0.0f64;
            for j in 0..q_prev.len() {
                let d = (step.q[j] - q_prev[j]).abs();
                frame_max = frame_max.max(d);
                if d > self.largest_step.step {
                    self.largest_step = LargestStep {
                        step: d,
                        joint: model.joint_names()[j].clone(),
                        frame: self.frames,
                    };
                }
                let limit = model.velocity_limits()[j];
                if d / dt / limit > self.speed_ratio {
                    self.speed_ratio = d / dt / limit;
                    self.largest_speed = LargestSpeed {
                        speed: d / dt,
                        limit,
                        joint: model.joint_names()[j].clone(),
                        frame: self.frames,
                    };
                }
            }
            if frame_max > 0.3 {
                self.jumps += 1;
            }
        }
        match &mut self.prev {
            Some((t, q)) => {
                *t = step.t;
                q.copy_from_slice(&step.q);
            }
            None => self.prev = Some((step.t, step.q.clone())),
        }
    }

    /// The figures so far.
    pub fn finish(&self) -> RunFigures {
        RunFigures {
            frames: self.frames,
            bad_frames: self.bad_frames,
            time_us: Spread::of(&self.times_us),
            limit_violations: self.limit_violations,
            jumps_over_0_3_rad: self.jumps,
            largest_step: self.largest_step.clone(),
            largest_speed: self.largest_speed.clone(),
            tip_error_mm: Spread::of(&self.tip_errors_mm),
            vector_angle_error_deg: Spread::of(&self.angle_errors_deg),
            vector_length_error_mm: Spread::of(&self.length_errors_mm),
            keypoints_held: self.held,
        }
    }
}
