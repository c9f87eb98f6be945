//! The retargeter: per frame, gate the keypoints, place the targets, and solve the whole-hand
//! IK from the previous frame's `q` inside the frame's reachable box (docs/DESIGN.md section
//! 12).
//!
//! The box of joint `j` is its range intersected with `q_prev[j] +- min(v_j dt, MAX_JUMP)`
//! (`v_j` the model's velocity limit, `dt` the frame's time step; a leader's bound is also
//! narrowed so that no mimic follower moves faster than its own limit); held joints have the
//! box `[value, value]`. The IK enforces the box on every iterate, so the output keeps the
//! joint limits exactly and the velocity and jump bounds by construction, and the solve uses
//! the other joints to make up for a bounded one (clamping afterwards would not).

use super::frame_input::{check_finite, check_keypoints, FrameError};
use super::keypoint_gate::KeypointGate;
use super::map::{chain_length, ResolvedMap, RetargetMap, KEYPOINTS};
use super::mode::RetargetMode;
use super::RetargetError;
use crate::data::HandData;
use crate::error::{check_range, Range};
use crate::ik::{IkMethod, IkReport, IkSettings, IkSolve, IkStatus, Targets};
use crate::kinematics::{clamp_to_limits, forward_kinematics};
use crate::model::HandModel;
use nalgebra::Vector3;

/// rad (or m): the largest joint change between two frames, whatever the velocity limits
/// and the frame rate.
pub const MAX_JUMP: f64 = 0.3;

/// Settings of a [`Retargeter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetargetSettings {
    /// The IK method. Default `sdls`.
    pub method: IkMethod,
    /// IK iterations per frame (warm-started from the previous frame). Default 4: frames
    /// 33 ms apart move the targets a few millimetres, and more iterations change the mean
    /// errors on the shipped recording by under 0.1 mm (docs/BENCHMARKS.md).
    pub iterations: usize,
    /// IK iterations of the first frame (from the open hand). Default 200.
    pub first_iterations: usize,
    /// m/s: the glitch gate's fastest plausible keypoint speed ([`KeypointGate`]). Default
    /// 1.2, above the fastest tip motions of real hand tracking at 30 fps and below its
    /// glitches (up to 2.5 m/s).
    pub glitch_speed: f64,
    /// rad (or m): the largest joint change per frame, at most [`MAX_JUMP`]. Default
    /// [`MAX_JUMP`].
    pub max_jump: f64,
    /// m: the IK's tip tolerance. Default 1e-4.
    pub tolerance: f64,
    /// Bound each joint's change per frame by its velocity limit times `dt` (the model's
    /// [`HandModel::velocity_limits`]). Default `true`; `false` leaves only `max_jump`
    /// (to compare with retargeters that ignore the limits).
    pub velocity_limits: bool,
    /// Rounds of position mode's calibration fit on the first frame (0: the scale from the
    /// hand sizes and the map's origin, unfitted). Default 6.
    pub calibration_rounds: usize,
}

impl Default for RetargetSettings {
    fn default() -> Self {
        Self {
            method: IkMethod::Sdls,
            iterations: 4,
            first_iterations: 200,
            glitch_speed: 1.2,
            max_jump: MAX_JUMP,
            tolerance: 1e-4,
            velocity_limits: true,
            calibration_rounds: 6,
        }
    }
}

impl RetargetSettings {
    /// Checks every field's range.
    ///
    /// # Errors
    /// [`RetargetError::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), RetargetError> {
        check_range(
            "iterations",
            self.iterations as f64,
            Range::closed(1.0, 10_000.0),
        )?;
        check_range(
            "first_iterations",
            self.first_iterations as f64,
            Range::closed(1.0, 100_000.0),
        )?;
        if self.glitch_speed != f64::INFINITY {
            check_range(
                "glitch_speed",
                self.glitch_speed,
                Range::above(0.0).unit("m/s"),
            )?;
        }
        check_range(
            "max_jump",
            self.max_jump,
            Range::open_low(0.0, MAX_JUMP).unit("rad"),
        )?;
        check_range(
            "tolerance",
            self.tolerance,
            Range::open_low(0.0, 0.1).unit("m"),
        )?;
        check_range(
            "calibration_rounds",
            self.calibration_rounds as f64,
            Range::closed(0.0, 100.0),
        )?;
        self.method.validate()?;
        Ok(())
    }
}

/// The result of one frame (the retargeter's buffers, overwritten by the next frame).
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetStep {
    /// s: the frame's time.
    pub t: f64,
    /// `(n)` rad or m: the joint configuration.
    pub q: Vec<f64>,
    /// `(n_map)` m, base frame: each mapped tip's position, FK of `q`.
    pub tips: Vec<Vector3<f64>>,
    /// `(n_map)` m, base frame: each mapped tip's target.
    pub targets: Vec<Vector3<f64>>,
    /// How the frame's IK ended.
    pub status: IkStatus,
    /// IK iterations taken.
    pub iterations: usize,
    /// Keypoints the glitch gate held this frame.
    pub held: usize,
}

/// Human keypoints to robot joint motion, frame by frame; owns every buffer it needs.
#[derive(Debug, Clone)]
pub struct Retargeter {
    model: HandModel,
    /// The model with every independent joint's range narrowed to the frame's box (and the
    /// followers' mapped from it), rewritten each frame.
    boxed: HandModel,
    map: ResolvedMap,
    mode: RetargetMode,
    settings: RetargetSettings,
    ik: IkSolve,
    report: IkReport,
    targets: Targets,
    data: HandData,
    gate: KeypointGate,
    /// `(n)`: each joint's bound on its change per second (rad/s or m/s), followers' limits
    /// folded into their leaders.
    speed_bound: Vec<f64>,
    /// The scale of the run, once known (given, or calibrated on the first frame).
    scale: Option<f64>,
    /// m, base frame: where the data frame's origin lands (the map's origin, or position
    /// mode's fitted translation).
    translation: nalgebra::Vector3<f64>,
    /// Position mode fits its transform on the first frame.
    fit_pending: bool,
    t_prev: Option<f64>,
    frames: usize,
    step: RetargetStep,
    /// `(n)`: the offline pass's guide trajectory at this frame (see [`Self::step_guided`]).
    guide: Vec<f64>,
    /// The guided box's half width as a fraction of the velocity bound; `None` for the
    /// causal [`Self::step`].
    guide_slack: Option<f64>,
    /// `(n_map)`: the mapped tips' FK of `guide`, when `guide_tips_known`.
    guide_tips: Vec<Vector3<f64>>,
    guide_tips_known: bool,
}

impl Retargeter {
    /// A retargeter for `model` with `map` (see [`super::builtin_map`]) in `mode`.
    ///
    /// # Errors
    /// The errors of [`ResolvedMap::resolve`] and [`RetargetSettings::validate`].
    pub fn new(
        model: &HandModel,
        map: &RetargetMap,
        mode: RetargetMode,
        settings: RetargetSettings,
    ) -> Result<Self, RetargetError> {
        settings.validate()?;
        let map = ResolvedMap::resolve(map, model)?;
        let ik_settings = IkSettings {
            tolerance: settings.tolerance,
            max_iterations: settings.first_iterations,
            restarts: 0,
            ..IkSettings::default()
        };
        let ik = IkSolve::new(model, settings.method, ik_settings)?;
        let mut speed_bound = model.velocity_limits().to_vec();
        if !settings.velocity_limits {
            speed_bound.fill(f64::INFINITY);
        }
        for &j in model.independent_joints() {
            for &(f, m) in model.followers(j) {
                if m != 0.0 {
                    speed_bound[j] = speed_bound[j].min(model.velocity_limits()[f] / m.abs());
                }
            }
        }
        let scale = match mode {
            RetargetMode::Position => map.position_scale,
            RetargetMode::Vector | RetargetMode::Pinch => map.vector_scale,
        };
        let n_map = map.len();
        let q = map.open.clone();
        let fit_pending = mode == RetargetMode::Position
            && map.position_scale.is_none()
            && settings.calibration_rounds > 0;
        Ok(Self {
            boxed: model.clone(),
            model: model.clone(),
            mode,
            settings,
            ik,
            report: IkReport::empty(),
            targets: Targets::new(model),
            data: HandData::new(model),
            gate: KeypointGate::new(settings.glitch_speed),
            speed_bound,
            scale,
            translation: map.origin,
            fit_pending,
            t_prev: None,
            frames: 0,
            guide: vec![0.0; model.dof()],
            guide_slack: None,
            guide_tips: vec![Vector3::zeros(); n_map],
            guide_tips_known: false,
            step: RetargetStep {
                t: 0.0,
                q,
                tips: vec![Vector3::zeros(); n_map],
                targets: vec![Vector3::zeros(); n_map],
                status: IkStatus::MaxIterations,
                iterations: 0,
                held: 0,
            },
            map,
        })
    }

    /// The model.
    pub fn model(&self) -> &HandModel {
        &self.model
    }

    /// The resolved map.
    pub fn map(&self) -> &ResolvedMap {
        &self.map
    }

    /// The mode.
    pub fn mode(&self) -> RetargetMode {
        self.mode
    }

    /// The settings.
    pub fn settings(&self) -> &RetargetSettings {
        &self.settings
    }

    /// The scale of the run (robot length per human length), once known: given by the map,
    /// or calibrated on the first frame.
    pub fn scale(&self) -> Option<f64> {
        self.scale
    }

    /// m, base frame: where the data frame's origin (the wrist) lands: the map's origin, or
    /// position mode's fitted translation once calibrated.
    pub fn translation(&self) -> &nalgebra::Vector3<f64> {
        &self.translation
    }

    /// Frames retargeted so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The last frame's result.
    pub fn last(&self) -> &RetargetStep {
        &self.step
    }

    /// Retargets one frame at time `t` (s, after the previous frame's) with `keypoints` (m,
    /// the data's wrist frame, MediaPipe order). Allocation-free after the first frame.
    ///
    /// The first frame is solved from the open hand with `first_iterations`; each later one
    /// from the previous `q` with `iterations`, inside the frame's box.
    ///
    /// # Errors
    /// [`FrameError`] for a non-finite or out-of-bounds value or a `t` not after the previous
    /// frame's (the retargeter's state is then unchanged).
    pub fn step(
        &mut self,
        t: f64,
        keypoints: &[Vector3<f64>; KEYPOINTS],
    ) -> Result<&RetargetStep, FrameError> {
        check_finite("t", t, f64::MAX)?;
        check_keypoints(keypoints)?;
        if let Some(previous) = self.t_prev.filter(|p| !(t > *p)) {
            return Err(FrameError::NotIncreasing { t, previous });
        }
        let dt = self.t_prev.map(|p| t - p);
        let held = self.gate.admit(dt, keypoints).1;
        let scale = match self.scale {
            Some(s) => s,
            None => *self
                .scale
                .insert(calibrated_scale(&self.map, self.gate.accepted())),
        };
        self.narrow_box(dt);
        if std::mem::take(&mut self.fit_pending) {
            let k = *self.gate.accepted();
            self.fit_transform(&k);
        }
        let scale = self.scale.unwrap_or(scale);
        let k = *self.gate.accepted();
        self.set_targets(scale, &k);
        // the guide's tips (FK of the guide) serve when the clamp kept the guide
        let mut tips_known = false;
        if self.guide_slack.is_some() {
            self.step.q.copy_from_slice(&self.guide);
            clamp_to_limits(&self.boxed, &mut self.step.q);
            if self.guide_slack == Some(0.0) && self.guide_tips_known {
                tips_known = same_bits(&self.step.q, &self.guide);
                if tips_known {
                    self.step.tips.copy_from_slice(&self.guide_tips);
                }
            }
        }
        self.ik.settings.max_iterations = match dt {
            None => self.settings.first_iterations,
            Some(_) => self.settings.iterations,
        };
        if self.guide_slack == Some(0.0) {
            // a zero-width box (the first frame's too): the guide clamped into the causal box
            // is the frame's q
            self.step.status = IkStatus::MaxIterations;
            self.step.iterations = 0;
        } else {
            let solved = self.ik.solve_into(
                &self.boxed,
                &self.targets,
                Some(&self.step.q),
                &mut self.report,
            );
            // the IK rejects only non-finite data, which the checks above exclude: keep the
            // previous q if it ever does
            if solved.is_ok() {
                self.step.q.copy_from_slice(&self.report.q);
                clamp_to_limits(&self.boxed, &mut self.step.q);
                self.step.status = self.report.status;
                self.step.iterations = self.report.iterations;
                // the IK's last FK is usually of its reported q: reuse it when it is of this q
                tips_known = same_bits(&self.step.q, &self.ik.data().q);
                if tips_known {
                    copy_tips(&self.map, self.ik.data(), &mut self.step.tips);
                }
            } else {
                self.step.status = IkStatus::Stalled;
                self.step.iterations = 0;
            }
        }
        if !tips_known && forward_kinematics(&self.model, &mut self.data, &self.step.q).is_ok() {
            copy_tips(&self.map, &self.data, &mut self.step.tips);
        }
        self.step.t = t;
        self.step.held = held;
        self.t_prev = Some(t);
        self.frames += 1;
        Ok(&self.step)
    }

    /// Retargets one frame like [`Self::step`], with the box further narrowed to
    /// `guide +- slack` times each joint's velocity bound (the point of the causal box nearest
    /// `guide` when the two do not meet) and the IK started from `guide` clamped into it: the
    /// offline pass's refinement of a look-ahead trajectory (docs/DESIGN.md section 13).
    /// `tips`, if given, are the mapped tips' FK of `guide` (map order): with `slack` 0, a
    /// frame whose guide the causal box keeps takes them instead of an FK.
    pub(super) fn step_guided(
        &mut self,
        t: f64,
        keypoints: &[Vector3<f64>; KEYPOINTS],
        guide: &[f64],
        slack: f64,
        tips: Option<&[Vector3<f64>]>,
    ) -> Result<&RetargetStep, FrameError> {
        self.guide.copy_from_slice(guide);
        self.guide_slack = Some(slack);
        self.guide_tips_known = false;
        if let Some(tips) = tips.filter(|tips| tips.len() == self.guide_tips.len()) {
            self.guide_tips.copy_from_slice(tips);
            self.guide_tips_known = true;
        }
        let result = self.step(t, keypoints).map(|_| ());
        self.guide_slack = None;
        self.guide_tips_known = false;
        result.map(|()| &self.step)
    }

    /// Sets position mode's transform (scale, rotation data -> base, translation) for the
    /// whole run, replacing the first-frame calibration.
    pub(super) fn set_transform(
        &mut self,
        scale: f64,
        rotation: &nalgebra::Matrix3<f64>,
        translation: &Vector3<f64>,
    ) {
        self.scale = Some(scale);
        self.map.rotation = *rotation;
        self.translation = *translation;
        self.fit_pending = false;
    }

    /// Solves the targets of keypoints `k` (no gate, no velocity bound: the joint ranges,
    /// held joints held) from `q` with at most `iterations` steps, overwriting `q` and writing
    /// the tips into `tips`: position mode's whole-run calibration re-solves its sample frames
    /// from their last solution this way (docs/DESIGN.md section 13). Needs the scale known.
    pub(super) fn solve_at(
        &mut self,
        k: &[Vector3<f64>; KEYPOINTS],
        q: &mut [f64],
        iterations: usize,
        tips: &mut [Vector3<f64>],
    ) {
        let Some(scale) = self.scale else { return };
        self.narrow_box(None);
        self.set_targets(scale, k);
        self.ik.settings.max_iterations = iterations;
        let mut tips_known = false;
        if self
            .ik
            .solve_into(&self.boxed, &self.targets, Some(q), &mut self.report)
            .is_ok()
        {
            q.copy_from_slice(&self.report.q);
            clamp_to_limits(&self.boxed, q);
            tips_known = same_bits(q, &self.ik.data().q);
            if tips_known {
                copy_tips(&self.map, self.ik.data(), tips);
            }
        }
        if !tips_known && forward_kinematics(&self.model, &mut self.data, q).is_ok() {
            copy_tips(&self.map, &self.data, tips);
        }
    }

    /// Joint `j`'s largest change over `dt` (its velocity bound times `dt`, at most
    /// `max_jump`).
    pub(super) fn step_bound(&self, j: usize, dt: f64) -> f64 {
        (self.speed_bound[j] * dt).min(self.settings.max_jump)
    }

    /// The mode's targets of keypoints `k` at `scale`, copied into the IK's targets.
    fn set_targets(&mut self, scale: f64, k: &[Vector3<f64>; KEYPOINTS]) {
        self.mode.targets(
            &self.map,
            scale,
            &self.translation,
            k,
            &mut self.step.targets,
        );
        for (i, &tip) in self.map.tip.iter().enumerate() {
            let p = self.step.targets[i];
            let name = &self.model.tip_names()[tip];
            // finite by the checks of `step`; a target beyond the targets' bound (only with
            // an extreme scale) keeps the previous frame's
            let _ = self.targets.set(&self.model, name, [p.x, p.y, p.z]);
        }
    }

    /// Position mode's calibration on the first frame `k`: alternately solves the IK for the
    /// transform's targets and refits the scale `s` and translation `c` (the rotation is
    /// the map's) to the tips reached, by least squares:
    /// `min_{s,c} sum_i |p_i - c - s R k_i|^2`, so
    /// `s = sum (p_i - p_mean).R(k_i - k_mean) / sum |k_i - k_mean|^2`, `c = p_mean - s R k_mean`.
    /// The robot's first pose then matches the human's up to one similarity, which holds
    /// for the whole run. Runs once; allocates nothing beyond the workspace.
    fn fit_transform(&mut self, k: &[Vector3<f64>; KEYPOINTS]) {
        let Some(start) = self.scale else { return };
        let n = self.map.len() as f64;
        for _ in 0..self.settings.calibration_rounds {
            let s = self.scale.unwrap_or(start);
            self.set_targets(s, k);
            let solved = self.ik.solve_into(
                &self.boxed,
                &self.targets,
                Some(&self.step.q),
                &mut self.report,
            );
            if solved.is_err()
                || forward_kinematics(&self.model, &mut self.data, &self.report.q).is_err()
            {
                return;
            }
            self.step.q.copy_from_slice(&self.report.q);
            let (mut p_mean, mut h_mean) = (Vector3::zeros(), Vector3::zeros());
            for (i, &tip) in self.map.tip.iter().enumerate() {
                p_mean += self.data.tip_position(tip) / n;
                h_mean += self.map.rotation * k[self.map.keypoint[i]] / n;
            }
            let (mut cross, mut norm) = (0.0, 0.0);
            for (i, &tip) in self.map.tip.iter().enumerate() {
                let h = self.map.rotation * k[self.map.keypoint[i]] - h_mean;
                cross += (self.data.tip_position(tip) - p_mean).dot(&h);
                norm += h.norm_squared();
            }
            if norm <= 1e-12 {
                return;
            }
            // a fit that would shrink or grow the hand past a factor 2 is a degenerate pose
            let s = (cross / norm).clamp(0.5 * start, 2.0 * start);
            self.scale = Some(s);
            self.translation = p_mean - s * h_mean;
        }
    }

    /// Writes the frame's box into `boxed` (the whole range on the first frame, `dt = None`).
    fn narrow_box(&mut self, dt: Option<f64>) {
        let (lower, upper) = (self.model.coupled_lower(), self.model.coupled_upper());
        let q = &self.step.q;
        for &j in self.model.independent_joints() {
            let (mut lo, mut hi) = (lower[j], upper[j]);
            if let Some(dt) = dt {
                let bound = (self.speed_bound[j] * dt).min(self.settings.max_jump);
                lo = lo.max(q[j] - bound);
                hi = hi.min(q[j] + bound);
                if let Some(slack) = self.guide_slack {
                    let g = self.guide[j].clamp(lo, hi);
                    let w = slack * bound;
                    (lo, hi) = (lo.max(g - w), hi.min(g + w));
                }
            }
            if let Some(&(_, v)) = self.map.locked.iter().find(|(l, _)| *l == j) {
                (lo, hi) = (v, v);
            }
            set_range(&mut self.boxed, j, lo, hi);
            for &(f, _) in self.model.followers(j) {
                if let Some(follow) = self.model.follow(f) {
                    let (a, b) = (follow.value(lo), follow.value(hi));
                    set_range(&mut self.boxed, f, a.min(b), a.max(b));
                }
            }
        }
    }
}

/// Whether `a` and `b` hold the same bits (so the same FK).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The mapped tips' positions in `data` (an FK's), in map order.
fn copy_tips(map: &ResolvedMap, data: &HandData, tips: &mut [Vector3<f64>]) {
    for (p, &tip) in tips.iter_mut().zip(&map.tip) {
        *p = data.tip_position(tip);
    }
}

/// Sets joint `j`'s range (its own and its coupled one) in the frame's box model.
fn set_range(boxed: &mut HandModel, j: usize, lo: f64, hi: f64) {
    boxed.lower[j] = lo;
    boxed.upper[j] = hi;
    boxed.mimic.lower[j] = lo;
    boxed.mimic.upper[j] = hi;
}

/// The position scale calibrated on one frame: the robot's open-hand origin-to-tip lengths
/// over the human's finger chain lengths (pose-invariant, so any first frame serves), summed
/// over the map's entries.
pub(super) fn calibrated_scale(map: &ResolvedMap, k: &[Vector3<f64>; KEYPOINTS]) -> f64 {
    let robot: f64 = map.open_lengths.iter().sum();
    let human: f64 = map.keypoint.iter().map(|&kp| chain_length(k, kp)).sum();
    if human > 1e-6 && robot > 0.0 {
        robot / human
    } else {
        1.0
    }
}
