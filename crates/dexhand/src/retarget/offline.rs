//! Offline retargeting of a whole recording, with look-ahead inside the velocity limits
//! (docs/DESIGN.md section 13).
//!
//! A causal tracker lags wherever the human moves a joint faster than the robot's velocity
//! limit. With the whole input known, three passes remove most of that lag:
//! 1. every frame is solved without the velocity bound (joint limits and the jump bound
//!    kept): the trajectory the robot would follow if it were fast enough;
//! 2. per independent joint, that trajectory is projected (L2) onto the velocity-feasible
//!    set `|q_t - q_{t-1}| <= v dt_t` by Dykstra's alternating projections onto the even
//!    and the odd frame pairs (each an exact pairwise projection), so a fast move starts
//!    early and ends late instead of lagging;
//! 3. each frame is refined by the IK inside the causal box (joint limits, previous output
//!    `+- v dt`) narrowed to the projected trajectory `+- slack v dt`, so the limits and the
//!    velocity bounds hold exactly and the tips are FK of `q`.
//!
//! Position mode first fits its similarity transform (scale, rotation, translation) on the
//! whole run by alternating pass 1 and a Procrustes fit of the reached tips to the
//! keypoints, instead of the first frame alone.

use super::frame_input::{BadFrame, HandFrame};
use super::map::RetargetMap;
use super::mode::RetargetMode;
use super::retargeter::{RetargetSettings, RetargetStep, Retargeter};
use super::RetargetError;
use crate::model::HandModel;
use nalgebra::{Matrix3, Vector3};

/// Settings of the offline passes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OfflineSettings {
    /// Dykstra sweeps of pass 2. Default 400 (the projection's change per sweep is then far
    /// below the IK's tolerance on 30 fps recordings).
    pub projection_sweeps: usize,
    /// Pass 3's box half width around the projected trajectory, as a fraction of the
    /// velocity bound per frame. Default 0: the projected trajectory itself (clamped into
    /// the causal box); a wider box lets the per-frame IK pull each frame back towards its
    /// own targets, which undoes part of the look-ahead (docs/BENCHMARKS.md section 17).
    pub slack: f64,
    /// Rounds of position mode's whole-run calibration (0: the first-frame one). Default 3.
    pub calibration_rounds: usize,
    /// The calibration rounds solve every `calibration_stride`-th frame (with twice the
    /// iterations), which keeps the fit's cost under a pass over all frames. Default 4.
    pub calibration_stride: usize,
}

impl Default for OfflineSettings {
    fn default() -> Self {
        Self {
            projection_sweeps: 400,
            slack: 0.0,
            calibration_rounds: 3,
            calibration_stride: 4,
        }
    }
}

/// The result of an offline run.
#[derive(Debug, Clone)]
pub struct OfflineRun {
    /// The retargeter of the last pass (its model, map, scale and translation describe the
    /// run).
    pub retargeter: Retargeter,
    /// One step per accepted frame, in input order.
    pub steps: Vec<RetargetStep>,
    /// The index into the input of each step.
    pub frame_of_step: Vec<usize>,
    /// The frames rejected (their index into the input), in input order.
    pub rejected: Vec<BadFrame>,
}

/// Retargets `frames` offline (see the module docs). A frame the causal retargeter would
/// reject (non-increasing `t`) is listed in [`OfflineRun::rejected`] and left out.
///
/// # Errors
/// The errors of [`Retargeter::new`].
pub fn retarget_offline(
    model: &HandModel,
    map: &RetargetMap,
    mode: RetargetMode,
    settings: RetargetSettings,
    offline: OfflineSettings,
    frames: &[HandFrame],
) -> Result<OfflineRun, RetargetError> {
    let free = RetargetSettings {
        velocity_limits: false,
        ..settings
    };
    let sparse = RetargetSettings {
        iterations: 2 * settings.iterations,
        ..free
    };
    let mut first = Retargeter::new(model, map, mode, free)?;
    let mut rejected = Vec::new();
    let mut accepted = Vec::with_capacity(frames.len());
    let mut free_steps = Vec::with_capacity(frames.len());
    for (i, f) in frames.iter().enumerate() {
        match first.step(f.t, &f.keypoints) {
            Ok(step) => {
                free_steps.push(step.clone());
                accepted.push(i);
            }
            Err(error) => rejected.push(BadFrame { frame: i, error }),
        }
    }
    let mut transform = None;
    if mode == RetargetMode::Position {
        if let Some(start) = first.scale() {
            let mut fit = (start, first.map().rotation, *first.translation());
            for _ in 0..offline.calibration_rounds {
                let Some(next) = procrustes(&first, &free_steps, fit, start) else {
                    break;
                };
                fit = next;
                let mut round = Retargeter::new(model, map, mode, sparse)?;
                round.set_transform(fit.0, &fit.1, &fit.2);
                free_steps.clear();
                for &i in accepted.iter().step_by(offline.calibration_stride.max(1)) {
                    let f = &frames[i];
                    if let Ok(step) = round.step(f.t, &f.keypoints) {
                        free_steps.push(step.clone());
                    }
                }
            }
            transform = Some(fit);
            first = Retargeter::new(model, map, mode, free)?;
            first.set_transform(fit.0, &fit.1, &fit.2);
            free_steps.clear();
            for &i in &accepted {
                let f = &frames[i];
                if let Ok(step) = first.step(f.t, &f.keypoints) {
                    free_steps.push(step.clone());
                }
            }
        }
    }
    let mut last = Retargeter::new(model, map, mode, settings)?;
    if let Some((s, r, c)) = transform {
        last.set_transform(s, &r, &c);
    }
    let guide = project(&last, model, &free_steps, offline.projection_sweeps);
    let mut steps = Vec::with_capacity(accepted.len());
    for (k, &i) in accepted.iter().enumerate() {
        let f = &frames[i];
        // the frames were accepted by pass 1, which checks the same things
        if let Ok(step) = last.step_guided(f.t, &f.keypoints, &guide[k], offline.slack) {
            steps.push(step.clone());
        }
    }
    Ok(OfflineRun {
        retargeter: last,
        steps,
        frame_of_step: accepted,
        rejected,
    })
}

/// Pass 2: each independent joint's trajectory of `steps` projected onto
/// `|q_t - q_{t-1}| <= bound_t` by `sweeps` Dykstra sweeps over the even and the odd pairs.
fn project(
    bounded: &Retargeter,
    model: &HandModel,
    steps: &[RetargetStep],
    sweeps: usize,
) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = steps.iter().map(|s| s.q.clone()).collect();
    let n = steps.len();
    if n < 2 {
        return out;
    }
    let width: Vec<f64> = (1..n).map(|t| steps[t].t - steps[t - 1].t).collect();
    let (mut y, mut p, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut bound = vec![0.0; n - 1];
    for &j in model.independent_joints() {
        for (b, &dt) in bound.iter_mut().zip(&width) {
            *b = bounded.step_bound(j, dt);
        }
        for (t, s) in steps.iter().enumerate() {
            y[t] = s.q[j];
        }
        p.fill(0.0);
        r.fill(0.0);
        for _ in 0..sweeps {
            // y + p projected onto the even pairs, then the result + r onto the odd ones
            for t in 0..n {
                p[t] += y[t];
            }
            y.copy_from_slice(&p);
            project_pairs(&mut y, &bound, 0);
            for t in 0..n {
                p[t] -= y[t];
                r[t] += y[t];
            }
            y.copy_from_slice(&r);
            project_pairs(&mut y, &bound, 1);
            for t in 0..n {
                r[t] -= y[t];
            }
        }
        for (t, q) in out.iter_mut().enumerate() {
            q[j] = y[t];
        }
    }
    out
}

/// Projects `x` onto `|x_{t+1} - x_t| <= bound_t` for the pairs `(t, t + 1)`, `t = first,
/// first + 2, ...` (disjoint pairs, each moved symmetrically towards its mean).
fn project_pairs(x: &mut [f64], bound: &[f64], first: usize) {
    let mut t = first;
    while t + 1 < x.len() {
        let d = x[t + 1] - x[t];
        let excess = (d.abs() - bound[t]).max(0.0) * 0.5 * d.signum();
        x[t] += excess;
        x[t + 1] -= excess;
        t += 2;
    }
}

/// One Procrustes fit (Umeyama's similarity) of the reached tips to the keypoints over the
/// run: `min_{s,R,c} sum |p - c - s R k|^2`, with each keypoint `k` recovered from its
/// target under the current transform. The scale stays within a factor 2 of `start`.
fn procrustes(
    retargeter: &Retargeter,
    steps: &[RetargetStep],
    (scale, rotation, translation): (f64, Matrix3<f64>, Vector3<f64>),
    start: f64,
) -> Option<(f64, Matrix3<f64>, Vector3<f64>)> {
    let back = rotation.transpose() / scale;
    let pairs = || {
        steps.iter().flat_map(move |s| {
            s.tips
                .iter()
                .zip(&s.targets)
                .map(move |(p, target)| (*p, back * (target - translation)))
        })
    };
    let count = pairs().count() as f64;
    if count < 3.0 || retargeter.map().is_empty() {
        return None;
    }
    let (mut p_mean, mut k_mean) = (Vector3::zeros(), Vector3::zeros());
    for (p, k) in pairs() {
        p_mean += p / count;
        k_mean += k / count;
    }
    let (mut cov, mut var) = (Matrix3::zeros(), 0.0);
    for (p, k) in pairs() {
        cov += (p - p_mean) * (k - k_mean).transpose();
        var += (k - k_mean).norm_squared();
    }
    if var <= 1e-12 {
        return None;
    }
    let svd = cov.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let d = if (u * v_t).determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let sign = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d));
    let r = u * sign * v_t;
    let trace = svd.singular_values[0] + svd.singular_values[1] + d * svd.singular_values[2];
    let s = (trace / var).clamp(0.5 * start, 2.0 * start);
    let c = p_mean - s * r * k_mean;
    (s.is_finite() && c.iter().all(|x| x.is_finite())).then_some((s, r, c))
}
