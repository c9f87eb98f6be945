//! Offline retargeting of a whole recording, with look-ahead inside the velocity limits
//! (docs/DESIGN.md section 13).
//!
//! A causal tracker lags wherever the human moves a joint faster than the robot's velocity
//! limit. With the whole input known, three passes remove most of that lag:
//! 1. every frame is solved without the velocity bound (joint limits and the jump bound
//!    kept): the trajectory the robot would follow if it were fast enough;
//! 2. per independent joint, that trajectory is projected (L2, exactly, by dynamic
//!    programming) onto the velocity-feasible set `|q_t - q_{t-1}| <= v dt_t`, so a fast
//!    move starts early and ends late instead of lagging;
//!    then a few projected gradient steps on the whole trajectory's tip error move it
//!    towards the best velocity-feasible trajectory for the tips, not only the nearest in
//!    joint space;
//! 3. each frame is refined by the IK inside the causal box (joint limits, previous output
//!    `+- v dt`) narrowed to the projected trajectory `+- slack v dt`, so the limits and the
//!    velocity bounds hold exactly and the tips are FK of `q`.
//!
//! Position mode first fits its similarity transform (scale, rotation, translation) on a
//! sample of the run, alternating the IK on the sample and an over-relaxed, safeguarded
//! Procrustes fit of the reached tips to the keypoints, instead of the first frame alone;
//! the sample's solutions under the kept fit then anchor pass 1 at their frames.

use super::frame_input::{check_finite, check_keypoints, BadFrame, FrameError, HandFrame};
use super::map::{ResolvedMap, RetargetMap, KEYPOINTS};
use super::mode::RetargetMode;
use super::retargeter::{calibrated_scale, RetargetSettings, RetargetStep, Retargeter};
use super::RetargetError;
use crate::kinematics::forward_kinematics;
use crate::model::HandModel;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Settings of the offline passes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OfflineSettings {
    /// Pass 3's box half width around the projected trajectory, as a fraction of the
    /// velocity bound per frame. Default 0: the projected trajectory itself (clamped into
    /// the causal box); a wider box lets the per-frame IK pull each frame back towards its
    /// own targets, which undoes part of the look-ahead (docs/BENCHMARKS.md section 17).
    pub slack: f64,
    /// Rounds of position mode's whole-run calibration (0: the first-frame one). Default 10.
    pub calibration_rounds: usize,
    /// IK iterations per sample frame and round (from its last solution). Default 2: more
    /// rounds of fewer iterations converge further for less (10 x 2 against the earlier 6
    /// x 4; docs/DESIGN.md section 13).
    pub calibration_iterations: usize,
    /// The calibration samples every `calibration_stride`-th frame (tracked once with twice
    /// the iterations, then re-solved from its last solution each round), which keeps the
    /// fit's cost under half a pass over all frames. Default 16.
    pub calibration_stride: usize,
    /// Projected gradient steps tried on the whole trajectory's tip error after pass 2 (0:
    /// pass 2's projection itself), vector and pinch modes. Default 2.
    pub refine_iterations: usize,
    /// The same in position mode. Default 4: its anchored pass 1 runs fewer IK iterations,
    /// and a step costs less than an IK iteration (docs/DESIGN.md section 13).
    pub position_refine_iterations: usize,
    /// How many fewer IK iterations per frame than the retargeter's `iterations` (at least
    /// 1 is kept) position mode's pass 1 runs, its tracking re-seated every
    /// `calibration_stride` frames by the calibration's sample solutions. Default 1.
    pub anchored_iteration_saving: usize,
    /// Their step, as a fraction of each joint's Gauss-Newton step (halved after a step
    /// that raised the error). Default 0.5.
    pub refine_step: f64,
    /// How far each calibration round moves the transform, as a multiple of the Procrustes
    /// fit's step (over-relaxation). A round that raises the sample's error is undone and
    /// the relaxation halved (not below 1). Default 1.5.
    pub relaxation: f64,
}

impl Default for OfflineSettings {
    fn default() -> Self {
        Self {
            slack: 0.0,
            calibration_rounds: 10,
            calibration_iterations: 2,
            calibration_stride: 16,
            relaxation: 1.5,
            refine_iterations: 2,
            position_refine_iterations: 4,
            anchored_iteration_saving: 1,
            refine_step: 0.5,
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
    let (accepted, rejected) = accept(frames);
    let mut calibration = None;
    if mode == RetargetMode::Position {
        calibration = calibrate(model, map, free, &offline, frames, &accepted)?;
    }
    let transform = calibration.as_ref().map(|c| c.transform);
    let pass1 = match &calibration {
        Some(_) => RetargetSettings {
            iterations: free
                .iterations
                .saturating_sub(offline.anchored_iteration_saving)
                .max(1),
            ..free
        },
        None => free,
    };
    let refine_iterations = match mode {
        RetargetMode::Position => offline.position_refine_iterations,
        _ => offline.refine_iterations,
    };
    let mut first = Retargeter::new(model, map, mode, pass1)?;
    if let Some((s, r, c)) = transform {
        first.set_transform(s, &r, &c);
    }
    let (mut anchors, mut anchor_tips) = calibration
        .map(|c| (c.anchors, c.anchor_tips))
        .unwrap_or_default();
    anchors.reverse();
    anchor_tips.reverse();
    let dof = model.dof();
    let mut free = Trajectory::with_capacity(accepted.len(), dof, first.map().len());
    for (k, &i) in accepted.iter().enumerate() {
        let f = &frames[i];
        // a sample frame takes the calibration's solution (clamped into pass 1's box: the
        // limits and the jump bound) instead of an IK solve
        let step = match anchors.last() {
            Some((at, q)) if *at == k => {
                let tips = anchor_tips.last().map(|p| p.as_slice());
                let step = first.step_guided(f.t, &f.keypoints, q, 0.0, tips);
                anchors.pop();
                anchor_tips.pop();
                step
            }
            _ => first.step(f.t, &f.keypoints),
        };
        // `accept` checks what `step` checks
        if let Ok(step) = step {
            free.push(step);
        }
    }
    let mut last = Retargeter::new(model, map, mode, settings)?;
    if let Some((s, r, c)) = transform {
        last.set_transform(s, &r, &c);
    }
    let mut projector = Projector::new(&free.times);
    let mut guide = vec![0.0; free.q.len()];
    projector.project_into(&last, model, &free.q, &mut guide);
    let guide_tips = refine(
        &last,
        model,
        &free,
        &mut projector,
        &mut guide,
        refine_iterations,
        offline.refine_step,
    );
    let n_map = last.map().len();
    let mut steps = Vec::with_capacity(accepted.len());
    for (k, &i) in accepted.iter().enumerate() {
        let f = &frames[i];
        let tips = guide_tips.as_ref().map(|p| &p[k * n_map..(k + 1) * n_map]);
        let q = &guide[k * dof..(k + 1) * dof];
        let step = last.step_guided(f.t, &f.keypoints, q, offline.slack, tips);
        if let Ok(step) = step {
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

/// The frames [`Retargeter::step`] accepts (finite, in bounds, `t` after the last accepted
/// frame's) and the others with their errors.
fn accept(frames: &[HandFrame]) -> (Vec<usize>, Vec<BadFrame>) {
    let (mut accepted, mut rejected) = (Vec::with_capacity(frames.len()), Vec::new());
    let mut previous: Option<f64> = None;
    for (i, f) in frames.iter().enumerate() {
        let checked = check_finite("t", f.t, f64::MAX)
            .and_then(|()| check_keypoints(&f.keypoints))
            .and_then(|()| match previous.filter(|p| !(f.t > *p)) {
                Some(previous) => Err(FrameError::NotIncreasing { t: f.t, previous }),
                None => Ok(()),
            });
        match checked {
            Ok(()) => {
                accepted.push(i);
                previous = Some(f.t);
            }
            Err(error) => rejected.push(BadFrame { frame: i, error }),
        }
    }
    (accepted, rejected)
}

/// The whole-run scale's lower bound: the lower of these fractions of the bone-length
/// scale (the robot's open finger lengths over the human's, averaged over the sample: it
/// does not depend on the pose, so not on which frame comes first) and of the first-frame
/// fit (which adapts to a hand whose open tips sit unlike a human's); docs/DESIGN.md
/// section 13.
const MIN_SCALE: (f64, f64) = (0.76, 0.9);

/// A similarity transform: scale, rotation data -> base, translation.
type Similarity = (f64, Matrix3<f64>, Vector3<f64>);

/// Position mode's whole-run calibration: the transform kept, and the sample's solutions
/// under it, each with its frame's index into the accepted frames, in order.
struct Calibration {
    transform: Similarity,
    anchors: Vec<(usize, Vec<f64>)>,
    /// Per anchor, its mapped tips' FK.
    anchor_tips: Vec<Vec<Vector3<f64>>>,
    /// m: the sample's mean tip distance to its targets under the kept transform (the tests
    /// check the anchors against it).
    #[cfg_attr(not(test), allow(dead_code))]
    error: f64,
}

/// Position mode's whole-run transform (docs/DESIGN.md section 13): every
/// `calibration_stride`-th accepted frame is tracked once (the first-frame fit, then twice
/// the iterations, no velocity bound), then each round refits the transform to the sample
/// (a Procrustes fit, over-relaxed; the scale at least [`MIN_SCALE`]'s bound and at most twice
/// the first-frame fit) and re-solves every sample frame from its last solution with
/// `calibration_iterations` steps. A round that raises the sample's error is undone (the
/// best round's transform and solutions restored) and the relaxation halved, so the rounds
/// descend instead of oscillating. `None` when the map fixes the scale. The sample's
/// solutions of the round kept are returned with it: they had many more iterations (and a
/// continuation over the rounds' transforms) than pass 1's warm-started tracking gives a
/// frame.
fn calibrate(
    model: &HandModel,
    map: &RetargetMap,
    free: RetargetSettings,
    offline: &OfflineSettings,
    frames: &[HandFrame],
    accepted: &[usize],
) -> Result<Option<Calibration>, RetargetError> {
    let sparse = RetargetSettings {
        iterations: 2 * free.iterations,
        ..free
    };
    let mut round = Retargeter::new(model, map, RetargetMode::Position, sparse)?;
    // (index into `accepted`, index into `frames`)
    let sample: Vec<(usize, usize)> = accepted
        .iter()
        .copied()
        .enumerate()
        .step_by(offline.calibration_stride.max(1))
        .collect();
    let mut q = Vec::with_capacity(sample.len());
    let mut tips = Vec::with_capacity(sample.len());
    for &(_, i) in &sample {
        let f = &frames[i];
        // `accept` checks what `step` checks: every sample frame has its solution
        if let Ok(step) = round.step(f.t, &f.keypoints) {
            q.push(step.q.clone());
            tips.push(step.tips.clone());
        }
    }
    let Some(start) = round.scale() else {
        return Ok(None);
    };
    if round.map().position_scale.is_some() {
        return Ok(None);
    }
    let mut fit = (start, round.map().rotation, *round.translation());
    let keypoints = |k: usize| &frames[sample[k].1].keypoints;
    let bone = (0..tips.len())
        .map(|k| calibrated_scale(round.map(), keypoints(k)))
        .sum::<f64>()
        / tips.len().max(1) as f64;
    let bounds = ((MIN_SCALE.0 * bone).min(MIN_SCALE.1 * start), 2.0 * start);
    let (mut best, mut best_error) = (fit, sample_error(round.map(), &tips, keypoints, fit));
    let (mut best_q, mut best_tips) = (q.clone(), tips.clone());
    let mut relaxation = offline.relaxation;
    for _ in 0..offline.calibration_rounds {
        let Some(next) = procrustes(round.map(), &tips, keypoints, fit, bounds, relaxation) else {
            break;
        };
        fit = next;
        round.set_transform(fit.0, &fit.1, &fit.2);
        for (k, (q, tips)) in q.iter_mut().zip(&mut tips).enumerate() {
            round.solve_at(keypoints(k), q, offline.calibration_iterations, tips);
        }
        let error = sample_error(round.map(), &tips, keypoints, fit);
        if error < best_error {
            (best, best_error) = (fit, error);
            best_q.clone_from(&q);
            best_tips.clone_from(&tips);
        } else if relaxation <= 1.0 {
            // a plain step from the best fit again would repeat this round exactly
            break;
        } else {
            // an over-relaxed step overshot: back to the best fit, with a shorter step
            fit = best;
            q.clone_from(&best_q);
            tips.clone_from(&best_tips);
            relaxation = (0.5 * relaxation).max(1.0);
        }
    }
    let anchors = sample.iter().map(|s| s.0).zip(best_q).collect();
    Ok(Some(Calibration {
        transform: best,
        anchors,
        anchor_tips: best_tips,
        error: best_error,
    }))
}

/// The sample's mean tip distance to its targets under `fit`.
fn sample_error<'a>(
    map: &ResolvedMap,
    tips: &[Vec<Vector3<f64>>],
    keypoints: impl Fn(usize) -> &'a [Vector3<f64>; KEYPOINTS],
    (s, r, c): Similarity,
) -> f64 {
    let (mut sum, mut count) = (0.0, 0.0);
    for (t, reached) in tips.iter().enumerate() {
        for (p, &i) in reached.iter().zip(&map.keypoint) {
            sum += (p - c - s * (r * keypoints(t)[i])).norm();
            count += 1.0;
        }
    }
    if count > 0.0 {
        sum / count
    } else {
        f64::INFINITY
    }
}

/// Pass 1's trajectory: per frame its time, `q` and targets, in flat buffers (frame-major).
struct Trajectory {
    times: Vec<f64>,
    /// `(n x dof)`.
    q: Vec<f64>,
    /// `(n x n_map)`.
    targets: Vec<Vector3<f64>>,
}

impl Trajectory {
    fn with_capacity(n: usize, dof: usize, n_map: usize) -> Self {
        Self {
            times: Vec::with_capacity(n),
            q: Vec::with_capacity(n * dof),
            targets: Vec::with_capacity(n * n_map),
        }
    }

    fn push(&mut self, step: &RetargetStep) {
        self.times.push(step.t);
        self.q.extend_from_slice(&step.q);
        self.targets.extend_from_slice(&step.targets);
    }
}

/// Pass 2's projection (see [`Projector::project_into`]) with its buffers, for one
/// trajectory length, reused over the gradient steps' rounds.
struct Projector {
    /// `(n - 1)` s: the frames' time steps.
    width: Vec<f64>,
    /// `(n - 1)`: one joint's bound per time step.
    bound: Vec<f64>,
    /// `(n)`: one joint's trajectory, and its projection.
    y: Vec<f64>,
    x: Vec<f64>,
    work: Projection,
}

impl Projector {
    fn new(times: &[f64]) -> Self {
        let n = times.len();
        Self {
            width: times.windows(2).map(|w| w[1] - w[0]).collect(),
            bound: vec![0.0; n.saturating_sub(1)],
            y: vec![0.0; n],
            x: vec![0.0; n],
            work: Projection::with_capacity(n),
        }
    }

    /// Writes into `out` the trajectory `q` (`(n x dof)`, frame-major) with each independent
    /// joint's trajectory projected (L2, exactly) onto `|q_t - q_{t-1}| <= bound_t` by
    /// [`Projection::project`] (the other coordinates copied).
    fn project_into(
        &mut self,
        bounded: &Retargeter,
        model: &HandModel,
        q: &[f64],
        out: &mut [f64],
    ) {
        let n = self.y.len();
        out.copy_from_slice(q);
        if n < 2 {
            return;
        }
        let dof = model.dof();
        for &j in model.independent_joints() {
            for (b, &dt) in self.bound.iter_mut().zip(&self.width) {
                *b = bounded.step_bound(j, dt);
            }
            for (y, q) in self.y.iter_mut().zip(q.chunks_exact(dof)) {
                *y = q[j];
            }
            self.work.project(&self.y, &self.bound, &mut self.x);
            for (o, &x) in out.chunks_exact_mut(dof).zip(&self.x) {
                o[j] = x;
            }
        }
    }
}

/// Pass 2b: `iterations` projected gradient steps on the whole trajectory's tip error
/// `sum_t sum_i |p*_ti - p_i(q_t)|^2` inside the velocity-feasible set, from pass 2's
/// projection `guide` (docs/DESIGN.md section 13). Each step moves every joint of every frame along
/// its gradient `sum_i J_tij . e_ti`, scaled by `step` over that frame's squared Jacobian
/// column (a diagonal Gauss-Newton step, the column floored at a tenth of its mean over the
/// frames), clamps into the joint limits and projects; a step that would raise the error is
/// not taken and `step` is halved. The Jacobian columns are those of the joints on each
/// tip's path only, from the FK's joint axes and origins. Returns the mapped tips' FK of
/// the final `guide`, `(n_map)` per frame, when it evaluated them.
#[allow(clippy::too_many_arguments)]
fn refine(
    bounded: &Retargeter,
    model: &HandModel,
    steps: &Trajectory,
    projector: &mut Projector,
    guide: &mut Vec<f64>,
    iterations: usize,
    mut step: f64,
) -> Option<Vec<Vector3<f64>>> {
    let n = steps.times.len();
    let dof = model.dof();
    if n < 2 || iterations == 0 {
        return None;
    }
    let mut data = crate::data::HandData::new(model);
    let map = bounded.map();
    let (lower, upper) = (model.coupled_lower(), model.coupled_upper());
    let paths = TipPaths::new(model, map);
    let mut gradient = Gradient::new(n, model.dof(), map.len());
    let mut trial_gradient = Gradient::new(n, model.dof(), map.len());
    let mut error = gradient.evaluate(model, &paths, steps, guide, &mut data, true);
    let mut y = guide.clone();
    let mut trial = guide.clone();
    for it in 0..iterations {
        y.copy_from_slice(guide);
        for (q, row) in y.chunks_exact_mut(dof).zip(gradient.rows.chunks_exact(dof)) {
            for &j in &paths.free {
                if gradient.diag[j] > 1e-12 {
                    let moved = q[j] + step * row[j] / gradient.diag[j];
                    q[j] = moved.clamp(lower[j], upper[j]);
                }
            }
        }
        projector.project_into(bounded, model, &y, &mut trial);
        for q in trial.chunks_exact_mut(dof) {
            crate::kinematics::derive_followers(model, q);
        }
        // the last trial needs only its error
        let last = it + 1 == iterations;
        let trial_error = trial_gradient.evaluate(model, &paths, steps, &trial, &mut data, !last);
        if trial_error > error {
            step *= 0.5;
            continue;
        }
        std::mem::swap(guide, &mut trial);
        error = trial_error;

        std::mem::swap(&mut gradient, &mut trial_gradient);
    }
    gradient.complete.then_some(gradient.tips)
}

/// Per mapped tip, the free independent joints that move it, each with the joints on the
/// tip's path whose columns make its column (itself, its followers with their multipliers).
struct TipPaths {
    /// The independent joints not locked by the map.
    free: Vec<usize>,
    /// Per map entry: its tip and its range in `joints`.
    tips: Vec<(usize, std::ops::Range<usize>)>,
    /// `(free joint, its range in `parts`)`.
    joints: Vec<(usize, std::ops::Range<usize>)>,
    /// `(joint on the path, multiplier)`.
    parts: Vec<(usize, f64)>,
}

impl TipPaths {
    fn new(model: &HandModel, map: &ResolvedMap) -> Self {
        let free: Vec<usize> = model
            .independent_joints()
            .iter()
            .copied()
            .filter(|j| !map.locked.iter().any(|(l, _)| l == j))
            .collect();
        let (mut tips, mut joints, mut parts) = (Vec::new(), Vec::new(), Vec::new());
        for &tip in &map.tip {
            let support = model.support(tip);
            let first = joints.len();
            for &j in &free {
                let begin = parts.len();
                let own = std::iter::once((j, 1.0)).chain(model.followers(j).iter().copied());
                parts.extend(own.filter(|(k, _)| support.contains(k)));
                if parts.len() > begin {
                    joints.push((j, begin..parts.len()));
                }
            }
            tips.push((tip, first..joints.len()));
        }
        Self {
            free,
            tips,
            joints,
            parts,
        }
    }
}

impl TipPaths {
    /// The Jacobian column (joint's followers folded in) at tip position `p` of the joint
    /// whose parts are `parts`, from the last FK's joint axes and origins.
    fn column(
        &self,
        model: &HandModel,
        data: &crate::data::HandData,
        p: Vector3<f64>,
        parts: std::ops::Range<usize>,
    ) -> Vector3<f64> {
        let mut c = Vector3::zeros();
        for &(f, m) in &self.parts[parts] {
            let z = data.joint_axes[f];
            c += m * if model.kinds[f].is_revolute() {
                z.cross(&(p - data.joint_origins[f]))
            } else {
                z
            };
        }
        c
    }
}

/// The trajectory's tip error gradient per frame and joint, and each joint's mean squared
/// Jacobian column over the frames.
struct Gradient {
    /// `(n x dof)`, frame-major.
    rows: Vec<f64>,
    diag: Vec<f64>,
    /// `(n x n_map)`: the mapped tips' FK per frame, frame-major.
    tips: Vec<Vector3<f64>>,
    /// Whether the last evaluation reached every frame (else `tips` is partly stale).
    complete: bool,
}

impl Gradient {
    fn new(n: usize, dof: usize, n_map: usize) -> Self {
        Self {
            rows: vec![0.0; n * dof],
            diag: vec![0.0; dof],
            tips: vec![Vector3::zeros(); n * n_map],
            complete: false,
        }
    }

    /// Returns `sum |p* - p(q)|^2` over the trajectory `qs`, and with `with_gradient`
    /// writes the gradient rows and the diagonal.
    fn evaluate(
        &mut self,
        model: &HandModel,
        paths: &TipPaths,
        steps: &Trajectory,
        qs: &[f64],
        data: &mut crate::data::HandData,
        with_gradient: bool,
    ) -> f64 {
        let dof = model.dof();
        let n = steps.times.len() as f64;
        let n_map = paths.tips.len();
        self.diag.fill(0.0);
        self.complete = false;
        let mut error = 0.0;
        for (k, (q, row)) in qs
            .chunks_exact(dof)
            .zip(self.rows.chunks_exact_mut(dof))
            .enumerate()
        {
            if forward_kinematics(model, data, q).is_err() {
                return f64::INFINITY;
            }
            if with_gradient {
                row.fill(0.0);
            }
            for (i, (tip, range)) in paths.tips.iter().enumerate() {
                let p = data.tip_position(*tip);
                self.tips[k * n_map + i] = p;
                let e = steps.targets[k * n_map + i] - p;
                error += e.norm_squared();
                if !with_gradient {
                    continue;
                }
                for (j, parts) in &paths.joints[range.clone()] {
                    let c = paths.column(model, data, p, parts.clone());
                    row[*j] += c.dot(&e);
                    self.diag[*j] += c.norm_squared() / n;
                }
            }
        }
        self.complete = true;
        error
    }
}

/// The buffers of [`Projection::project`].
struct Projection {
    /// Knots left of the current piece, `(position - left_shift, slope jump)`, the nearest
    /// last.
    left: Vec<(f64, f64)>,
    /// Knots right of the current piece, `(position - right_shift, slope jump)`, the nearest
    /// last.
    right: Vec<(f64, f64)>,
    /// Each frame's minimiser of its cost-to-come.
    minimiser: Vec<f64>,
}

impl Projection {
    fn with_capacity(n: usize) -> Self {
        Self {
            left: Vec::with_capacity(2 * n),
            right: Vec::with_capacity(2 * n),
            minimiser: Vec::with_capacity(n),
        }
    }

    /// Writes into `x` the L2 projection of `y` onto `|x_{t+1} - x_t| <= bound_t`, exactly,
    /// by dynamic programming: the cost-to-come `F_t(x) = (x - y_t)^2 + min_{|x - x'| <=
    /// b_{t-1}} F_{t-1}(x')` is convex and piecewise quadratic, so its derivative is kept as
    /// knots (slope jumps) on two stacks around its zero `m_t`; the window minimum shifts the
    /// knots left of `m_t` by `-b` and those right of it by `+b` (a shift per stack) and
    /// inserts a flat piece, and the new zero is found by walking knots across from the old
    /// one. Then `x_last = m_last`, `x_t = clamp(m_t, x_{t+1} -+ b_t)`. O(frames) for
    /// trajectories whose zero moves across few knots per frame.
    fn project(&mut self, y: &[f64], bound: &[f64], x: &mut [f64]) {
        let n = y.len();
        self.left.clear();
        self.right.clear();
        self.minimiser.clear();
        let (mut left_shift, mut right_shift) = (0.0, 0.0);
        let (mut m, mut slope) = (y[0], 2.0);
        self.minimiser.push(m);
        for t in 1..n {
            let b = bound[t - 1];
            left_shift -= b;
            right_shift += b;
            self.left.push((m - b - left_shift, -slope));
            self.right.push((m + b - right_shift, slope));
            // the derivative on the current piece: `v` at `a`, slope `slope` (flat between
            // the two new knots, plus 2 (x - y_t))
            let (mut a, mut v) = (m, 2.0 * (m - y[t]));
            slope = 2.0;
            loop {
                if let Some(&(p, jump)) = self.left.last() {
                    let p = p + left_shift;
                    let at = v + slope * (p - a);
                    if at > 0.0 {
                        self.left.pop();
                        self.right.push((p - right_shift, jump));
                        (a, v, slope) = (p, at, slope - jump);
                        continue;
                    }
                }
                if let Some(&(p, jump)) = self.right.last() {
                    let p = p + right_shift;
                    let at = v + slope * (p - a);
                    if at < 0.0 {
                        self.right.pop();
                        self.left.push((p - left_shift, jump));
                        (a, v, slope) = (p, at, slope + jump);
                        continue;
                    }
                }
                break;
            }
            m = a - v / slope;
            self.minimiser.push(m);
        }
        x[n - 1] = self.minimiser[n - 1];
        for t in (0..n - 1).rev() {
            x[t] = self.minimiser[t].clamp(x[t + 1] - bound[t], x[t + 1] + bound[t]);
        }
    }
}

/// One Procrustes fit (Umeyama's similarity) of the reached tips `tips` to the keypoints of
/// their sample frames, `min_{s,R,c} sum |p - c - s R k|^2`, then moved `relaxation` times
/// the step from `current` (over-relaxed: the reached tips follow the targets only in part,
/// so plain alternation creeps). The scale stays in `bounds`: the fit's slope of reached on
/// targeted tips is below 1 where targets are out of reach, so repeated fits would shrink
/// the hand's motion without bound.
fn procrustes<'a>(
    map: &ResolvedMap,
    tips: &[Vec<Vector3<f64>>],
    keypoints: impl Fn(usize) -> &'a [Vector3<f64>; KEYPOINTS],
    (scale, rotation, translation): Similarity,
    bounds: (f64, f64),
    relaxation: f64,
) -> Option<Similarity> {
    if map.is_empty() || tips.is_empty() {
        return None;
    }
    let keypoints = &keypoints;
    let pairs = || {
        tips.iter().enumerate().flat_map(move |(t, reached)| {
            let kp = keypoints(t);
            reached
                .iter()
                .zip(&map.keypoint)
                .map(move |(p, &i)| (*p, kp[i]))
        })
    };
    let count = pairs().count() as f64;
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
    if count < 3.0 || var <= 1e-12 {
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
    let s = trace / var;
    let c = p_mean - s * r * k_mean;
    // the rotation moves by a power of the step's rotation
    let step = Rotation3::from_matrix_unchecked(r * rotation.transpose());
    let r = (step.powf(relaxation) * Rotation3::from_matrix_unchecked(rotation)).into_inner();
    let s = (scale + relaxation * (s - scale)).clamp(bounds.0, bounds.1);
    let c = translation + relaxation * (c - translation);
    (s.is_finite() && c.iter().all(|x| x.is_finite()) && r.iter().all(|x| x.is_finite()))
        .then_some((s, r, c))
}

#[cfg(test)]
#[path = "offline_tests.rs"]
mod tests;
