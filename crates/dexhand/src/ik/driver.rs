//! The IK driver: one loop shared by every method.

use super::pose_error::{direction_error, rotation_error};
use super::step_control::{huber_merit, linear_model, TrustState};
use super::{
    AnySolver, IkError, IkMethod, IkSettings, IkSolver, LimitHandling, OrientationTarget,
    StepControl, StepInfo, StepOutcome, Targets, Task,
};
use crate::data::HandData;
use crate::error::InputError;
use crate::kinematics::jacobian::compute_jacobians_on_supports;
use crate::kinematics::{
    check_configuration, check_mimics, compute_jacobians, derive_followers, forward_kinematics,
    wrap_continuous, MIMIC_TOLERANCE,
};
use crate::model::{Coupling, HandModel};
use nalgebra::Unit;

/// Perturbation of restart `k` (fraction of each joint's range): small first, then wider;
/// 1.0 draws the joint afresh over its range.
const RESTART_AMPLITUDE: [f64; 4] = [0.15, 0.3, 0.5, 1.0];

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkStatus {
    /// Every targeted tip is within the tolerance (and every orientation target within the
    /// orientation tolerance).
    Converged,
    /// The error stopped improving (an unreachable target, or joints blocked at limits).
    Stalled,
    /// The iteration cap was reached while still improving.
    MaxIterations,
}

impl IkStatus {
    /// `converged`, `stalled` or `max_iterations`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::Stalled => "stalled",
            Self::MaxIterations => "max_iterations",
        }
    }
}

/// One iterate, recorded when [`IkSettings::record_trace`] is on.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationRecord {
    /// `(n)` rad: the configuration at the start of the iteration.
    pub q: Vec<f64>,
    /// `(n_tips)` m: distance of each targeted tip to its target (`NaN`-free: 0 for free tips).
    pub tip_errors: Vec<f64>,
    /// m: the largest of `tip_errors`.
    pub max_error: f64,
    /// m: the per-tip error clamp of the step: `dx_max` with the thesis's clamps, the trust
    /// region's radius with the adaptive control. A record whose `q` equals the previous
    /// record's follows a rejected trial step.
    pub clamp: f64,
    /// What the step reported.
    pub step: StepInfo,
}

/// The result of [`IkSolve::solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkReport {
    /// How the solve ended.
    pub status: IkStatus,
    /// Steps taken.
    pub iterations: usize,
    /// m: the best iterate's largest tip error (over targeted tips). The best iterate is the
    /// one with the smallest merit `max_t max(position error, orientation error x tolerance
    /// / orientation_tolerance)`, which is the largest position error when no tip has an
    /// orientation target.
    pub max_error: f64,
    /// `(n_tips)`: the best iterate's error per tip (`None` for free tips).
    pub tip_errors: Vec<Option<f64>>,
    /// rad: the best iterate's largest orientation error (0 without orientation targets).
    pub max_orientation_error: f64,
    /// `(n_tips)` rad: the best iterate's orientation error per tip (`None` for tips without
    /// an orientation target): the log-map angle of `R_target R^T`, or the angle between the
    /// tip's direction axis and its target direction.
    pub tip_orientation_errors: Vec<Option<f64>>,
    /// `(n)` rad: the best iterate.
    pub q: Vec<f64>,
    /// The best iterate is inside the joint limits (and `J1 <= J2` if asked).
    pub limits_ok: bool,
    /// Mean flops of the method's solve per step.
    pub mean_step_flops: f64,
    /// Every iterate, if recorded.
    pub trace: Vec<IterationRecord>,
}

impl IkReport {
    /// An empty report (no solve yet), to be filled by [`IkSolve::solve_into`].
    pub fn empty() -> Self {
        Self {
            status: IkStatus::MaxIterations,
            iterations: 0,
            max_error: f64::INFINITY,
            tip_errors: Vec::new(),
            max_orientation_error: 0.0,
            tip_orientation_errors: Vec::new(),
            q: Vec::new(),
            limits_ok: false,
            mean_step_flops: 0.0,
            trace: Vec::new(),
        }
    }
}

/// The IK driver and its workspace; re-solving reuses every buffer (and the solver's warm
/// starts) as long as the same tips are targeted with the same kinds of target.
#[derive(Debug, Clone)]
pub struct IkSolve {
    /// Driver settings.
    pub settings: IkSettings,
    method: IkMethod,
    solver: AnySolver,
    data: HandData,
    /// The adaptive control's saved iterate: the FK and Jacobians of `prev_q`, the iterate a
    /// trial step left (swapped back into `data` when the trial is rejected).
    saved: HandData,
    prev_q: Vec<f64>,
    q_start: Vec<f64>,
    q: Vec<f64>,
    dq: Vec<f64>,
    best_q: Vec<f64>,
    tip_err: Vec<f64>,
    tip_orientation_err: Vec<f64>,
    task: Task,
    active: Vec<bool>,
    /// `(n)`: the joints a restart moves (those of the tips not yet within tolerance).
    restart_joints: Vec<bool>,
    /// The tips' supports of the model this driver was made for, concatenated: while every
    /// call has had these, the Jacobians' entries off them in `data` and `saved` are the zeros
    /// of [`HandData::new`] and are not filled again.
    supports: Vec<usize>,
    /// Whether `data` and `saved` have only seen models with `supports`.
    zeros_kept: bool,
}

impl IkSolve {
    /// A driver for `model` with a method and settings.
    ///
    /// # Errors
    /// [`InputError::OutOfRange`] for invalid settings or method parameters.
    pub fn new(
        model: &HandModel,
        method: IkMethod,
        settings: IkSettings,
    ) -> Result<Self, InputError> {
        settings.validate()?;
        let n = model.dof();
        Ok(Self {
            settings,
            method,
            solver: method.build()?,
            data: HandData::new(model),
            saved: HandData::new(model),
            prev_q: vec![0.0; n],
            q_start: vec![0.0; n],
            q: vec![0.0; n],
            dq: vec![0.0; n],
            best_q: vec![0.0; n],
            tip_err: vec![0.0; model.n_tips()],
            tip_orientation_err: vec![0.0; model.n_tips()],
            task: Task::new(n),
            active: vec![true; n],
            restart_joints: vec![true; n],
            supports: (0..model.n_tips())
                .flat_map(|t| model.support(t).iter().copied())
                .collect(),
            zeros_kept: true,
        })
    }

    /// [`compute_jacobians`] into `data`, without filling the entries off the supports while
    /// they are known to be zero (docs/DESIGN.md section 2).
    fn jacobians(&mut self, model: &HandModel) {
        if self.zeros_kept {
            let mut at = 0;
            self.zeros_kept = (0..model.n_tips()).all(|t| {
                let s = model.support(t);
                let same = self.supports.get(at..at + s.len()) == Some(s);
                at += s.len();
                same
            }) && at == self.supports.len();
        }
        if self.zeros_kept {
            compute_jacobians_on_supports(model, &mut self.data);
        } else {
            compute_jacobians(model, &mut self.data);
        }
    }

    /// The method.
    pub fn method(&self) -> &IkMethod {
        &self.method
    }

    /// The kinematic data of the last iterate.
    pub fn data(&self) -> &HandData {
        &self.data
    }

    /// Solves for `targets` from `q0` (`None`: the middle of the joint ranges). A `q0` outside
    /// the limits is clamped into them first when limits are enforced.
    ///
    /// # Errors
    /// [`IkError::Input`] for targets made for another model, no targeted tip, or an invalid
    /// `q0`; [`IkError::Numerical`] only for non-finite data.
    pub fn solve(
        &mut self,
        model: &HandModel,
        targets: &Targets,
        q0: Option<&[f64]>,
    ) -> Result<IkReport, IkError> {
        let mut report = IkReport::empty();
        self.solve_into(model, targets, q0, &mut report)?;
        Ok(report)
    }

    /// As [`IkSolve::solve`], writing into `report` and reusing its buffers: allocation-free
    /// once `report` has been filled for this model before (and no trace is recorded). For
    /// callers that solve every control tick. On error `report` holds no result (its
    /// trace may have been cleared; the other fields are those of the previous solve).
    ///
    /// # Errors
    /// As [`IkSolve::solve`].
    pub fn solve_into(
        &mut self,
        model: &HandModel,
        targets: &Targets,
        q0: Option<&[f64]>,
        report: &mut IkReport,
    ) -> Result<(), IkError> {
        let n = model.dof();
        if targets.n_tips() != model.n_tips() || self.q.len() != n {
            return Err(InputError::WrongLength {
                what: "targets (made for another model)",
                expected: model.n_tips(),
                got: targets.n_tips(),
            }
            .into());
        }
        if targets.count() == 0 {
            return Err(InputError::Parse {
                what: "targets",
                text: String::new(),
                reason: "no tip is targeted".into(),
            }
            .into());
        }
        match q0 {
            Some(q0) => {
                check_configuration(model, q0)?;
                self.q.copy_from_slice(q0);
            }
            None => {
                for j in 0..n {
                    self.q[j] = 0.5 * (model.lower()[j] + model.upper()[j]);
                }
            }
        }
        let enforce = self.settings.limits == LimitHandling::Enforce;
        settle(model, &mut self.q, enforce);
        if self.settings.honour_couplings {
            project_couplings(model, &mut self.q);
        }
        self.task.prepare(model, targets);
        self.q_start.copy_from_slice(&self.q);

        let s = self.settings;
        let mut best = f64::INFINITY;
        let mut best_since = 0usize;
        let mut stall_reference = f64::INFINITY;
        let status;
        let mut iterations = 0usize;
        let mut flops_total = 0u64;
        let mut steps = 0u64;
        let mut trace = std::mem::take(&mut report.trace);
        trace.clear();
        let mut restarts_left = s.restarts;
        let mut blocked = false;
        // the best error of the current run (since the start or the last restart)
        let mut run_best = f64::INFINITY;
        let mut kicker = crate::random::SplitMix64::new(0x5EED);
        // the adaptive control's trust region (none with the thesis's clamps, and after the
        // fallback restart)
        let mut region = match s.step_control {
            StepControl::Adaptive(region) => Some(TrustState::new(region)),
            StepControl::Thesis => None,
        };
        loop {
            forward_kinematics(model, &mut self.data, &self.q)?;
            let (mut max_error, mut merit) = self.tip_errors(targets);
            // a trial step whose Huber merit rose is undone (back to the iterate it left),
            // unless it was the last step allowed: it is then the solve's last iterate
            let mut restored = false;
            if let Some(region) = region.as_mut().filter(|_| iterations < s.max_iterations) {
                let after = self.huber(targets, region.radius);
                if region.judge(after) == Some(false) {
                    std::mem::swap(&mut self.data, &mut self.saved);
                    self.q.copy_from_slice(&self.prev_q);
                    (max_error, merit) = self.tip_errors(targets);
                    restored = true;
                }
            }
            if merit < best {
                best = merit;
                self.best_q.copy_from_slice(&self.q);
            }
            run_best = run_best.min(merit);
            if merit <= s.tolerance {
                status = IkStatus::Converged;
                break;
            }
            if run_best < stall_reference * (1.0 - s.stall_ratio) {
                stall_reference = run_best;
                best_since = iterations;
            } else if blocked || iterations - best_since >= s.stall_window {
                if restarts_left == 0 || best > s.restart_below || iterations >= s.max_iterations {
                    status = IkStatus::Stalled;
                    break;
                }
                restarts_left -= 1;
                if region.take().is_some() {
                    // the adaptive control's long steps can end in a local minimum that the
                    // thesis's short ones avoid: the first restart runs the thesis's clamps
                    // from the start
                    self.q.copy_from_slice(&self.q_start);
                } else {
                    // a local minimum near the target: restart from the best iterate, the
                    // joints of the tips still off target moved
                    let amplitude = RESTART_AMPLITUDE
                        [(s.restarts - restarts_left - 1).min(RESTART_AMPLITUDE.len() - 1)];
                    self.mark_restart_joints(model, targets);
                    for j in 0..n {
                        let (lower, range) =
                            (model.lower()[j], model.upper()[j] - model.lower()[j]);
                        let u = kicker.uniform();
                        if self.restart_joints[j] {
                            // the widest restarts draw afresh: a whole-range kick, clamped,
                            // would leave most joints on a limit
                            self.q[j] = if amplitude >= 1.0 {
                                lower + range * u
                            } else {
                                self.best_q[j] + amplitude * range * (2.0 * u - 1.0)
                            };
                        } else {
                            self.q[j] = self.best_q[j];
                        }
                    }
                }
                settle(model, &mut self.q, enforce);
                if s.honour_couplings {
                    project_couplings(model, &mut self.q);
                }
                stall_reference = f64::INFINITY;
                run_best = f64::INFINITY;
                best_since = iterations;
                blocked = false;
                continue;
            }
            if iterations >= s.max_iterations {
                status = IkStatus::MaxIterations;
                break;
            }
            if !restored {
                self.jacobians(model);
            }
            let clamps = match &region {
                Some(region) => IkSettings {
                    dx_max: region.radius,
                    orientation_clamp: region.radius / s.orientation_scale,
                    ..s
                },
                None => s,
            };
            let info = self.step(model, targets, &clamps)?;
            if s.record_trace {
                trace.push(IterationRecord {
                    q: self.q.clone(),
                    tip_errors: self.tip_err.clone(),
                    max_error,
                    clamp: clamps.dx_max,
                    step: info,
                });
            }
            flops_total += info.flops;
            steps += 1;
            if let Some(region) = &mut region {
                self.start_trial(model, targets, region, &clamps);
            }
            let moved = self.dq.iter().any(|v| v.abs() > 1e-15);
            for j in 0..n {
                self.q[j] += self.dq[j];
            }
            settle(model, &mut self.q, false);
            if s.honour_couplings {
                project_couplings(model, &mut self.q);
            }
            iterations += 1;
            if !moved {
                // every joint is blocked: only a restart can help
                blocked = true;
            }
        }
        // report the best iterate (or the last one, if asked, for a solve cut at the cap)
        if s.report_last_iterate && status == IkStatus::MaxIterations {
            self.best_q.copy_from_slice(&self.q);
        }
        // the frames at the best iterate: those of the last evaluation when it was that iterate
        // (bit for bit the same `q`, so the same frames), else a fresh FK
        let evaluated = self.data.q.len() == self.best_q.len()
            && self
                .data
                .q
                .iter()
                .zip(&self.best_q)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if !evaluated {
            forward_kinematics(model, &mut self.data, &self.best_q)?;
        }
        let (max_error, _) = self.tip_errors(targets);
        report.tip_errors.clear();
        report
            .tip_errors
            .extend((0..model.n_tips()).map(|t| targets.position(t).map(|_| self.tip_err[t])));
        report.tip_orientation_errors.clear();
        report
            .tip_orientation_errors
            .extend((0..model.n_tips()).map(|t| {
                match (targets.position(t), targets.orientation(t)) {
                    (Some(_), OrientationTarget::Full(_) | OrientationTarget::Direction { .. }) => {
                        Some(self.tip_orientation_err[t])
                    }
                    _ => None,
                }
            }));
        let max_orientation_error = report
            .tip_orientation_errors
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(*b));
        let mut limits_ok = crate::kinematics::within_limits(model, &self.best_q, 1e-12)
            && check_mimics(model, &self.best_q, MIMIC_TOLERANCE).is_ok();
        if s.honour_couplings {
            limits_ok &= couplings_ok(model, &self.best_q);
        }
        report.q.clear();
        report.q.extend_from_slice(&self.best_q);
        report.status = status;
        report.iterations = iterations;
        report.max_error = max_error;
        report.max_orientation_error = max_orientation_error;
        report.limits_ok = limits_ok;
        report.mean_step_flops = if steps > 0 {
            flops_total as f64 / steps as f64
        } else {
            0.0
        };
        report.trace = trace;
        Ok(())
    }

    /// One driver iteration at `q`: FK, Jacobian, task, the method's step with the limit
    /// handling, then `q += dq` (and the coupling projection if asked). Allocation-free once
    /// the same tips, with the same kinds of target (3, 6 or 5 rows), have been targeted
    /// before. For benchmarks, and for callers that run
    /// their own loop (a control tick).
    ///
    /// # Errors
    /// As [`IkSolve::solve`].
    pub fn iterate(
        &mut self,
        model: &HandModel,
        targets: &Targets,
        q: &mut [f64],
    ) -> Result<StepInfo, IkError> {
        check_configuration(model, q)?;
        if targets.n_tips() != model.n_tips() || targets.count() == 0 {
            return Err(InputError::WrongLength {
                what: "targeted tips",
                expected: model.n_tips(),
                got: targets.count(),
            }
            .into());
        }
        self.task.prepare(model, targets);
        self.q.copy_from_slice(q);
        forward_kinematics(model, &mut self.data, &self.q)?;
        self.jacobians(model);
        let settings = self.settings;
        let info = self.step(model, targets, &settings)?;
        for j in 0..q.len() {
            q[j] += self.dq[j];
        }
        settle(model, q, false);
        if self.settings.honour_couplings {
            project_couplings(model, q);
        }
        Ok(info)
    }

    /// Per-tip distances into `tip_err` and orientation errors into `tip_orientation_err` (0
    /// for free tips); returns the largest distance (m) and the merit
    /// `max_t max(|p_t - p*_t|, theta_t tolerance / orientation_tolerance)` (m), which is at
    /// most `tolerance` exactly when every position and orientation is within its tolerance.
    fn tip_errors(&mut self, targets: &Targets) -> (f64, f64) {
        let mut worst: f64 = 0.0;
        let mut merit: f64 = 0.0;
        let ratio = self.settings.tolerance / self.settings.orientation_tolerance;
        for t in 0..self.tip_err.len() {
            self.tip_err[t] = match targets.position(t) {
                Some(p) => (p - self.data.tip_position(t)).norm(),
                None => 0.0,
            };
            worst = worst.max(self.tip_err[t]);
            let rotation = &self.data.tip_poses[t].rotation;
            self.tip_orientation_err[t] = match targets.orientation(t) {
                _ if targets.position(t).is_none() => 0.0,
                OrientationTarget::Free => 0.0,
                OrientationTarget::Full(q) => rotation_error(q, rotation).norm(),
                OrientationTarget::Direction { direction, axis } => {
                    let d = Unit::new_normalize(rotation * axis.into_inner());
                    direction_error(direction, &d).norm()
                }
            };
            merit = merit
                .max(self.tip_err[t])
                .max(self.tip_orientation_err[t] * ratio);
        }
        (worst, merit)
    }

    /// Marks in `restart_joints` the joints that move a targeted tip outside its tolerance at
    /// the current iterate (`tip_err`, `tip_orientation_err`): a restart moves only those, so
    /// the fingers already on their targets stay there (every joint if no tip is marked).
    fn mark_restart_joints(&mut self, model: &HandModel, targets: &Targets) {
        let ratio = self.settings.tolerance / self.settings.orientation_tolerance;
        self.restart_joints.fill(false);
        let mut any = false;
        for t in 0..model.n_tips() {
            let off = targets.position(t).is_some()
                && (self.tip_err[t] > self.settings.tolerance
                    || self.tip_orientation_err[t] * ratio > self.settings.tolerance);
            if off {
                any = true;
                for &j in model.support(t) {
                    self.restart_joints[j] = true;
                }
            }
        }
        if !any {
            self.restart_joints.fill(true);
        }
    }

    /// Starts the step's active set: every joint on a limit whose component of the
    /// steepest-descent direction `(J^T e)_j` (weighted task rows, clamped errors) points
    /// outward starts the step out of the solve, every other joint in. This is the binding
    /// set of projected-gradient and projected-Newton methods for bounds (Bertsekas 1982,
    /// "Projected Newton methods for optimization problems with simple constraints"): it
    /// predicts which joints the active-set loop of [`IkSolve::step`] would take out after a
    /// first solve, and so saves that solve (SDLS solves about 1.1 times per iteration with
    /// it, 1.4 without: docs/BENCHMARKS.md section 6). A joint so predicted stays out even
    /// where the solve would have moved it inward (the gradient and a damped step can
    /// disagree): it waits one iteration. Not used for the extended methods (ESDLS), whose
    /// joint-limit rows pull joints inward where `J^T e` does not see it: with it, the closed
    /// loop (one reduced-ESDLS iteration per tick) held its grasp with larger force errors
    /// (docs/BENCHMARKS.md section 15).
    fn exclude_binding_joints(&mut self, lower: &[f64], upper: &[f64]) {
        for j in 0..self.q.len() {
            let at_lower = self.q[j] <= lower[j] + 1e-12;
            let at_upper = self.q[j] >= upper[j] - 1e-12;
            if !(at_lower || at_upper) {
                continue;
            }
            let g = self.task.gradient(j);
            if (at_lower && g < 0.0) || (at_upper && g > 0.0) {
                self.active[j] = false;
                self.task.zero_column(j);
            }
        }
    }

    /// The Huber merit ([`huber_merit`]) at the iterate of `data` for the radius `r`. Call
    /// after [`IkSolve::tip_errors`] at the same iterate.
    fn huber(&self, targets: &Targets, r: f64) -> f64 {
        huber_merit(
            targets,
            &self.tip_err,
            &self.tip_orientation_err,
            self.settings.orientation_scale,
            r,
        )
    }

    /// The adaptive control's part of a step just solved from the iterate in `data`
    /// (`clamps` are the trust region's): extends an unclamped step along `dq` to the
    /// minimum of its linear model ([`crate::ik::TrustRegion::max_extension`]; joint limits and
    /// `gamma_max` kept), records what the model predicts for the trial, and saves the
    /// iterate (`q`, and its FK and Jacobians in `saved`) for the trial's judgement.
    fn start_trial(
        &mut self,
        model: &HandModel,
        targets: &Targets,
        region: &mut TrustState,
        clamps: &IkSettings,
    ) {
        let l = self.settings.orientation_scale;
        let r = region.radius;
        let before = self.huber(targets, r);
        // the followers move with their leaders: the linear model reads the whole-tree
        // Jacobian, so it needs their steps too
        derive_follower_steps(model, &mut self.dq);
        let clamped = targets.targeted().any(|t| {
            self.tip_err[t] > clamps.dx_max
                || self.tip_orientation_err[t] > clamps.orientation_clamp
        });
        let mut lin = linear_model(&self.data, targets, &self.dq, l, r);
        if !clamped {
            let largest = self.dq.iter().fold(0.0f64, |a, d| a.max(d.abs()));
            let a = region.extension(&lin, largest, clamps.gamma_max);
            if a > 1.0 {
                let enforce = self.settings.limits == LimitHandling::Enforce;
                let (lower, upper) = (model.coupled_lower(), model.coupled_upper());
                for j in 0..self.dq.len() {
                    let next = self.q[j] + a * self.dq[j];
                    self.dq[j] = if enforce {
                        next.clamp(lower[j], upper[j]) - self.q[j]
                    } else {
                        a * self.dq[j]
                    };
                }
                derive_follower_steps(model, &mut self.dq);
                lin = linear_model(&self.data, targets, &self.dq, l, r);
            }
        }
        region.trial = Some(StepOutcome {
            before,
            predicted: lin.huber,
            after: f64::NAN,
            motion: lin.motion,
            clamped,
        });
        self.prev_q.copy_from_slice(&self.q);
        std::mem::swap(&mut self.data, &mut self.saved);
    }

    /// Builds the task with the clamps of `s` (the settings, or the adaptive control's
    /// radius) and computes `dq`, keeping every iterate inside the limits.
    fn step(
        &mut self,
        model: &HandModel,
        targets: &Targets,
        s: &IkSettings,
    ) -> Result<StepInfo, IkError> {
        let n = model.dof();
        let s = *s;
        // task rows: weighted (and scaled) Jacobian rows and clamped, weighted errors
        self.task.fill(&self.data, targets, &s);
        // the independent coordinates: leaders carry their followers' columns
        self.task.fold_followers(model);
        let enforce = s.limits == LimitHandling::Enforce;
        // coupled ranges: a leader stops where a follower would leave its range; an
        // unbounded continuous joint never stops
        let (lower, upper) = (model.coupled_lower(), model.coupled_upper());
        // the extended methods solve with joint-limit rows that pull joints inward, which the
        // task's gradient leaves out: they start every step with every joint in
        let extended = matches!(self.method, IkMethod::ExtendedSdls { .. });
        self.active.fill(true);
        for j in 0..n {
            if model.follow(j).is_some() {
                self.active[j] = false;
            }
        }
        if enforce && !extended {
            self.exclude_binding_joints(lower, upper);
        }
        let mut total = StepInfo::default();
        // active set: a joint at a limit whose step points outward leaves this step's solve
        for _ in 0..=n {
            let ctx = self.task.context(
                model,
                &self.data,
                &self.q,
                &self.active,
                s.gamma_max,
                s.orientation_scale,
            );
            let info = self.solver.step(&ctx, &mut self.dq)?;
            total = StepInfo {
                flops: total.flops + info.flops,
                ..info
            };
            if !enforce {
                break;
            }
            let mut changed = false;
            for j in 0..n {
                if !self.active[j] {
                    self.dq[j] = 0.0;
                    continue;
                }
                let at_lower = self.q[j] <= lower[j] + 1e-12 && self.dq[j] < 0.0;
                let at_upper = self.q[j] >= upper[j] - 1e-12 && self.dq[j] > 0.0;
                if at_lower || at_upper {
                    self.active[j] = false;
                    changed = true;
                    self.task.zero_column(j);
                }
            }
            if !changed {
                break;
            }
            if !self.active.iter().any(|a| *a) {
                self.dq.fill(0.0);
                break;
            }
        }
        if enforce {
            // a joint that would cross its limit during the step stops on it
            for j in 0..n {
                let next = self.q[j] + self.dq[j];
                self.dq[j] = next.clamp(lower[j], upper[j]) - self.q[j];
            }
        }
        Ok(total)
    }
}

/// Sets each follower's step to its leader's times the composed multiplier, `dq_f = m_f dq_l`
/// (the change `q_f = m_f q_l + c_f` makes). Allocation-free.
fn derive_follower_steps(model: &HandModel, dq: &mut [f64]) {
    if !model.has_followers() {
        return;
    }
    for j in 0..dq.len() {
        if let Some(f) = model.follow(j) {
            dq[j] = f.multiplier * dq[f.leader];
        }
    }
}

/// Makes `q` a configuration of the model's coordinates: clamped into the coupled ranges if
/// `enforce` ([`crate::kinematics::clamp_to_limits`]), unbounded continuous joints wrapped,
/// every follower derived from its leader, so each iterate keeps every mimic relation.
fn settle(model: &HandModel, q: &mut [f64], enforce: bool) {
    if enforce {
        crate::kinematics::clamp_to_limits(model, q);
    } else {
        wrap_continuous(model, q);
        derive_followers(model, q);
    }
}

/// Projects every violated `J1 <= J2` pair onto `J1 = J2` (both to their mean).
fn project_couplings(model: &HandModel, q: &mut [f64]) {
    for c in model.couplings() {
        if let Coupling::Underactuated { distal, middle } = *c {
            if q[distal] > q[middle] {
                let mean = 0.5 * (q[distal] + q[middle]);
                q[distal] = mean;
                q[middle] = mean;
            }
        }
    }
}

fn couplings_ok(model: &HandModel, q: &[f64]) -> bool {
    model.couplings().iter().all(|c| match *c {
        Coupling::Underactuated { distal, middle } => q[distal] <= q[middle] + 1e-12,
        Coupling::Mimic { .. } => true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::builtin::shadow_hand;

    /// The binding set: a joint starts a step out of the solve exactly when it sits on a limit
    /// and `(J^T e)_j` points outward. `J^T e` is computed here from the
    /// position Jacobian and an unclamped error (a target 2 mm away), independently of the
    /// task's rows.
    #[test]
    fn binding_joints_sit_on_a_limit_and_are_pushed_out() {
        let model = shadow_hand();
        let n = model.dof();
        let (lower, upper) = (model.lower().to_vec(), model.upper().to_vec());
        let tip = model.tip_index("fftip").unwrap();
        let mut q: Vec<f64> = (0..n).map(|j| 0.5 * (lower[j] + upper[j])).collect();
        for (name, at_upper) in [
            ("WRJ1", false),
            ("FFJ4", true),
            ("FFJ3", false),
            ("FFJ2", true),
        ] {
            let j = model.joint_index(name).unwrap();
            q[j] = if at_upper { upper[j] } else { lower[j] };
        }
        let mut ik = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
        let (mut kept_out, mut let_in) = (0, 0);
        for k in 0..12 {
            let angle = k as f64 * std::f64::consts::TAU / 12.0;
            let offset = 0.002 * nalgebra::Vector3::new(angle.cos(), angle.sin(), 0.5).normalize();
            ik.q.copy_from_slice(&q);
            forward_kinematics(&model, &mut ik.data, &ik.q).unwrap();
            compute_jacobians(&model, &mut ik.data);
            let target = ik.data.tip_position(tip) + offset;
            let mut targets = Targets::new(&model);
            targets
                .set(&model, "fftip", [target.x, target.y, target.z])
                .unwrap();
            ik.task.prepare(&model, &targets);
            ik.task.fill(&ik.data, &targets, &ik.settings);
            ik.active.fill(true);
            ik.exclude_binding_joints(&lower, &upper);
            for j in 0..n {
                let column = ik.data.jacobian_position.fixed_view::<3, 1>(3 * tip, j);
                let g = column.dot(&offset);
                let on_limit = q[j] <= lower[j] || q[j] >= upper[j];
                let outward = (q[j] <= lower[j] && g < 0.0) || (q[j] >= upper[j] && g > 0.0);
                assert_eq!(!ik.active[j], outward, "joint {j}, g = {g}");
                if outward {
                    kept_out += 1;
                    // and its column is out of the task
                    assert!(ik.task.jacobian().column(j).iter().all(|v| *v == 0.0));
                } else if on_limit {
                    let_in += 1;
                }
            }
        }
        // both outcomes occur for joints on a limit over the directions
        assert!(kept_out > 0 && let_in > 0, "{kept_out} {let_in}");
    }
}
