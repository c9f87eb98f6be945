//! The figures a run accumulates tick by tick: fingertip tracking (free motion and whole
//! run), force tracking over the hold window, the peak contact force, the coupling and the
//! object's displacement. Which tips and windows count is the planner's [`Evaluation`].

use super::planner::Evaluation;
use super::summary::ForceStats;
use dexhand::sim::LoopState;
use nalgebra::Vector3;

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
    force_n: usize,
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
    /// Largest `J1 - J2`, rad.
    pub max_coupling_violation: f64,
    /// Largest object displacement from rest, m.
    pub object_max_displacement: f64,
}

impl LoopMetrics {
    /// Empty sums for a run evaluated by `eval`, starting from `state`.
    pub fn new(eval: Evaluation, state: &LoopState) -> Self {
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
            force_n: 0,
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
                }
                self.force_n += 1;
            }
        }
        self.max_violation = self.max_violation.max(state.max_coupling_violation());
        self.max_displacement = self
            .max_displacement
            .max((state.object.position - self.rest).norm());
    }

    /// The figures; `tip_names` in model order.
    pub fn finish(&self, tip_names: &[String]) -> Tracking {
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
            max_coupling_violation: self.max_violation,
            object_max_displacement: self.max_displacement,
        }
    }

    /// Start of the force window, s (`None`: no force task).
    pub fn force_window_start(&self) -> Option<f64> {
        self.eval.force_window_start
    }
}
