//! The figures a run accumulates tick by tick: fingertip tracking (free motion and whole
//! run), force tracking and contact losses over the hold window, the fastest joint reference,
//! the peak contact force, the coupling and the object's displacement. Which tips and windows count is the planner's [`Evaluation`].

use super::planner::Evaluation;
use dexhand::model::HandModel;
use dexhand::sim::LoopState;
use nalgebra::Vector3;
use serde::Serialize;

/// Force tracking of one fingertip over the hold window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceStats {
    /// Fingertip name.
    pub tip: String,
    /// Mean normal force, N.
    pub mean_n: f64,
    /// Mean `|F - F*|`, N.
    pub mean_abs_error_n: f64,
    /// Largest `|F - F*|`, N.
    pub max_abs_error_n: f64,
    /// Contact losses: ticks at which the normal force dropped to 0 while `F* > 0`.
    pub contact_losses: usize,
}

/// The fastest joint reference of a run: the largest `|q_ref(k) - q_ref(k-1)| / T` over the
/// ticks and joints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FastestReference {
    /// Joint name.
    pub joint: String,
    /// Its speed, rad/s.
    pub speed_rad_s: f64,
    /// Its velocity limit (the model's), rad/s.
    pub limit_rad_s: f64,
}

/// Running sums and extremes over the ticks of a run.
#[derive(Debug, Clone)]
pub struct LoopMetrics {
    eval: Evaluation,
    /// Object centre at the start, m.
    rest: Vector3<f64>,
    free_sq: f64,
    free_n: usize,
    free_max: f64,
    all_sq: f64,
    all_n: usize,
    /// `(n_tips)` per-tip sums over the force window: force, `|F - F*|`, and the largest
    /// `|F - F*|`.
    force_sum: Vec<f64>,
    force_abs_error: Vec<f64>,
    force_max_error: Vec<f64>,
    /// `(n_tips)`: contact losses in the window (the normal force drops to 0 while `F* > 0`),
    /// and whether the tip pressed at the previous tick.
    contact_losses: Vec<usize>,
    pressing: Vec<bool>,
    force_n: usize,
    /// IK period, s, and the joint references of the previous tick, rad.
    period: f64,
    last_q_ref: Vec<f64>,
    /// The fastest joint reference: speed (rad/s) and joint.
    fastest: (f64, usize),
    peak_force: f64,
    max_violation: f64,
    max_displacement: f64,
}

/// The figures of a run (summary fields).
#[derive(Debug, Clone, PartialEq)]
pub struct Tracking {
    /// RMS tip error over the free motion, m.
    pub free_rms: f64,
    /// Largest tip error over the free motion, m.
    pub free_max: f64,
    /// RMS tip error over the run, m.
    pub rms: f64,
    /// Force tracking per used tip over the window (empty without a force window).
    pub force: Vec<ForceStats>,
    /// Largest `|F - F*|` over the tips and the window, N.
    pub force_max_abs_error: Option<f64>,
    /// Mean `|F - F*|` over the tips and the window, N.
    pub force_mean_abs_error: Option<f64>,
    /// Largest fingertip normal force, N.
    pub peak_force: f64,
    /// The fastest joint reference of the run.
    pub fastest_reference: FastestReference,
    /// Largest `J1 - J2`, rad.
    pub max_coupling_violation: f64,
    /// Largest object displacement from rest, m.
    pub object_max_displacement: f64,
}

impl LoopMetrics {
    /// Empty sums for a run evaluated by `eval`, starting from `state`, with IK ticks of
    /// `period` s.
    pub fn new(eval: Evaluation, state: &LoopState, period: f64) -> Self {
        let nt = state.tip_targets.len();
        Self {
            eval,
            rest: state.object.position,
            free_sq: 0.0,
            free_n: 0,
            free_max: 0.0,
            all_sq: 0.0,
            all_n: 0,
            force_sum: vec![0.0; nt],
            force_abs_error: vec![0.0; nt],
            force_max_error: vec![0.0; nt],
            contact_losses: vec![0; nt],
            pressing: vec![false; nt],
            force_n: 0,
            period,
            last_q_ref: state.q_ref.clone(),
            fastest: (0.0, 0),
            peak_force: 0.0,
            max_violation: f64::NEG_INFINITY,
            max_displacement: 0.0,
        }
    }

    /// Adds the state at the end of a tick.
    pub fn observe(&mut self, state: &LoopState) {
        let t_end = state.time;
        for &tip in &self.eval.tips {
            let e = (state.tip_position(tip) - state.tip_targets[tip]).norm();
            self.all_sq += e * e;
            self.all_n += 1;
            if t_end <= self.eval.free_motion_end {
                self.free_sq += e * e;
                self.free_n += 1;
                self.free_max = self.free_max.max(e);
            }
        }
        for c in &state.contacts {
            self.peak_force = self.peak_force.max(c.normal_force);
        }
        if let Some(w) = self.eval.force_window_start {
            if t_end >= w {
                for &tip in &self.eval.tips {
                    let f = state.contacts[tip].normal_force;
                    let e = (f - state.force_ref[tip]).abs();
                    self.force_sum[tip] += f;
                    self.force_abs_error[tip] += e;
                    self.force_max_error[tip] = self.force_max_error[tip].max(e);
                    let pressing = f > 0.0;
                    if self.pressing[tip] && !pressing && state.force_ref[tip] > 0.0 {
                        self.contact_losses[tip] += 1;
                    }
                }
                self.force_n += 1;
            }
        }
        for &tip in &self.eval.tips {
            self.pressing[tip] = state.contacts[tip].normal_force > 0.0;
        }
        for (j, (q, last)) in state.q_ref.iter().zip(&mut self.last_q_ref).enumerate() {
            let speed = (q - *last).abs() / self.period;
            if speed > self.fastest.0 {
                self.fastest = (speed, j);
            }
            *last = *q;
        }
        self.max_violation = self.max_violation.max(state.max_coupling_violation());
        self.max_displacement = self
            .max_displacement
            .max((state.object.position - self.rest).norm());
    }

    /// The figures of a run on `model`.
    pub fn finish(&self, model: &HandModel) -> Tracking {
        let tip_names = model.tip_names();
        let rms = |sq: f64, n: usize| if n > 0 { (sq / n as f64).sqrt() } else { 0.0 };
        let force: Vec<ForceStats> = if self.force_n > 0 {
            let n = self.force_n as f64;
            self.eval
                .tips
                .iter()
                .map(|&tip| ForceStats {
                    tip: tip_names[tip].clone(),
                    mean_n: self.force_sum[tip] / n,
                    mean_abs_error_n: self.force_abs_error[tip] / n,
                    max_abs_error_n: self.force_max_error[tip],
                    contact_losses: self.contact_losses[tip],
                })
                .collect()
        } else {
            Vec::new()
        };
        let (force_max_abs_error, force_mean_abs_error) = if force.is_empty() {
            (None, None)
        } else {
            (
                Some(force.iter().map(|f| f.max_abs_error_n).fold(0.0, f64::max)),
                Some(force.iter().map(|f| f.mean_abs_error_n).sum::<f64>() / force.len() as f64),
            )
        };
        Tracking {
            free_rms: rms(self.free_sq, self.free_n),
            free_max: self.free_max,
            rms: rms(self.all_sq, self.all_n),
            force,
            force_max_abs_error,
            force_mean_abs_error,
            peak_force: self.peak_force,
            fastest_reference: FastestReference {
                joint: model.joint_names()[self.fastest.1].clone(),
                speed_rad_s: self.fastest.0,
                limit_rad_s: model.velocity_limits()[self.fastest.1],
            },
            max_coupling_violation: self.max_violation,
            object_max_displacement: self.max_displacement,
        }
    }

    /// Start of the force window, s (`None`: no force task).
    pub fn force_window_start(&self) -> Option<f64> {
        self.eval.force_window_start
    }
}
