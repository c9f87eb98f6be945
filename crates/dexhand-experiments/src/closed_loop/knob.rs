//! `knob-turn-closed`: FF and MF stroke the rim of a knob on a fixed axle (a wheel whose axis
//! is parallel to the flexion axes) to turn it by `knob_angle`: touch, press, stroke while
//! pressing, release, return (with a run-up), re-grasp, until the knob's measured angle, once
//! released, is at the goal (a short one gets a correction stroke). Each stroke slows down
//! near its aim and ends short of the goal by the largest knob carry after a stroke's end
//! measured so far; the first, with none measured, ends half the slow zone short
//! (docs/DESIGN.md section 12).
//!
//! The knob is placed under the fingertip pads of a flexed posture of the model (FK), so the
//! contact points are reachable by construction.

use super::planner::{Evaluation, KnobOutcome, Plan, Planner};
use super::posture::{
    joint_config, smooth, tip_indices, tip_positions, APPROACH, CLEARANCE, TOUCH,
};
use super::LoopScenarioSettings;
use dexhand::kinematics::forward_kinematics;
use dexhand::model::HandModel;
use dexhand::sim::fingertip_contact::ContactParams;
use dexhand::sim::object::{Knob, ObjectSpec};
use dexhand::sim::{LoopState, SimError};
use dexhand::HandData;
use nalgebra::Vector3;

/// The knob, the task and its stroke state machine.
#[derive(Debug, Clone)]
pub struct KnobTurn {
    knob: Knob,
    /// Fingertip-centre distance from the axis in contact, `R + tip_radius`, m.
    rho: f64,
    /// The used tips (FF, MF).
    tips: Vec<usize>,
    /// Axial offset of each used tip along the axis, m.
    axial: Vec<f64>,
    /// Unit vectors spanning the plane normal to the axis: `e1` = middle contact normal,
    /// `e2 = axis x e1` (the direction a positive knob turn moves the rim).
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    /// `(n_tips)` m: fingertip centres of the open posture.
    start: Vec<Vector3<f64>>,
    /// Knob angle to reach, rad.
    goal: f64,
    /// Knob turn per stroke, rad: a stroke ends when the knob has turned by this much since
    /// it began (the fingertips roll on the knob, so the knob turns by more than their
    /// sweep: the stroke is measured on the knob).
    stroke: f64,
    /// Largest fingertip sweep of a stroke, rad (the fingers' reach around the knob).
    sweep: f64,
    /// Knob angle when the current stroke began, rad.
    knob_at_stroke: f64,
    /// Knob angle when the current stroke ended, rad.
    knob_at_stroke_end: f64,
    /// Largest knob turn between a stroke's end and the fingers' lift-off measured so far,
    /// rad, with its sign (`None` before the first stroke's): the tips carry the knob on
    /// (positive) or relax back and drag it with them (negative). A stroke aims at
    /// `goal - carry` (docs/DESIGN.md section 12).
    carry: Option<f64>,
    /// Sweep rate of a stroke, rad/s.
    rate: f64,
    /// Time of the stroke's last tick, s (the sweep is integrated: it slows near the aim).
    last_t: f64,
    /// Normal force per tip while pressing and stroking, N.
    force: f64,
    /// The current phase, entered at `phase_t0` (s).
    phase: KnobPhase,
    phase_t0: f64,
    /// Fingertip sweep angle (in the knob plane, from `e1`) at the phase start, rad.
    phi0: f64,
    /// Commanded sweep angle, rad.
    phi: f64,
    /// Commanded fingertip-centre distance from the axis, m.
    radius_now: f64,
    /// Strokes begun.
    strokes: usize,
    /// Time the released knob was found at the goal, s.
    done_at: Option<f64>,
}

/// The phases of the knob task, in order; `Return` leads back to `Touch` (a re-grasp).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum KnobPhase {
    Approach,
    Touch,
    Press,
    Stroke,
    Unload,
    Lift,
    Return,
    Done,
}

/// Force ramp before a stroke, s.
const PRESS: f64 = 0.15;
/// Fingertip sweep of a full stroke around the knob, rad (centred on the grasp posture; the
/// range measured to let the fingertips re-touch after a stroke).
const KNOB_SWEEP: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// Force ramp down after a stroke, s.
const UNLOAD: f64 = 0.12;
/// Lift off the rim to the clearance, s.
const LIFT: f64 = 0.12;
/// Remaining knob turn to the aim over which a stroke's sweep rate falls in proportion, rad;
/// the first stroke, with no carry measured, aims half of it short of the goal.
const SLOW_ZONE: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Sweep by which a return goes past the stroke's start, rad; the touch then sweeps the tips
/// forward onto it while they land, so they meet the knob moving the stroke's way (touching
/// at the return's end dragged the knob back by 1-15 deg; docs/DESIGN.md section 12).
const RUN_UP: f64 = 8.0 * std::f64::consts::PI / 180.0;
/// Least fraction of the sweep rate in the slow zone.
const SLOW_RATE: f64 = 0.15;
/// The knob's released angle counts as the goal within this, rad; short of it a correction
/// stroke follows (the strokes only turn the knob forward, so an overshoot ends the task).
const GOAL_TOLERANCE: f64 = 0.25 * std::f64::consts::PI / 180.0;

impl KnobTurn {
    /// The knob under the FF and MF pads of a flexed posture of `model`, the task of
    /// `s` (goal, stroke, rate, force), starting from the open posture `q_open`.
    pub fn new(
        model: &HandModel,
        contact: &ContactParams,
        q_open: &[f64],
        s: &LoopScenarioSettings,
    ) -> Result<Self, SimError> {
        let (j3, j2) = (0.55, 0.42);
        let q_k = joint_config(
            model,
            &[
                ("FFJ3", j3),
                ("FFJ2", j2),
                ("FFJ1", j2),
                ("MFJ3", j3),
                ("MFJ2", j2),
                ("MFJ1", j2),
            ],
        )?;
        let tips_k = tip_positions(model, &q_k)?;
        let start = tip_positions(model, q_open)?;
        let tips = tip_indices(model, &["fftip", "mftip"])?;
        // the flexion axis of the first finger (FFJ3) at q = 0
        let mut data = HandData::new(model);
        forward_kinematics(model, &mut data, &vec![0.0; model.dof()])?;
        let j = model
            .joint_index("FFJ3")
            .ok_or_else(|| SimError::MissingJoint("FFJ3".into()))?;
        let flex_axis = data.joint_axes[j];
        // pad normal of the flexed distal phalanx: the straight finger's palm side rotated
        // by the total flexion; the contact normal points from the knob to the pad
        let theta = j3 + 2.0 * j2;
        let palm_side = {
            let straight = (start[tips[0]] - data.joint_origins[j]).normalize();
            // palm side of the straight finger: the direction flexion moves the tip
            flex_axis.cross(&straight).normalize()
        };
        let rot =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(flex_axis), theta);
        let e1 = -(rot * palm_side);
        // the knob axis is the flexion axis; positive sweeps (about it) are the stroke
        // direction that is reachable from the open hand (the other one was measured to
        // leave the fingertips unable to re-touch after the first stroke)
        let axis = flex_axis;
        let e2 = axis.cross(&e1);
        let radius = 0.02;
        let rho = radius + contact.tip_radius;
        let mid = tips
            .iter()
            .map(|&t| tips_k[t])
            .fold(Vector3::zeros(), |a, b| a + b)
            / tips.len() as f64;
        let center = mid - rho * e1;
        let axial = tips
            .iter()
            .map(|&t| (tips_k[t] - center).dot(&axis))
            .collect();
        Ok(Self {
            knob: Knob {
                center: center.into(),
                axis: axis.into(),
                radius,
                half_length: 0.04,
                inertia: 2e-5,
                damping: 2e-3,
            },
            rho,
            tips,
            axial,
            e1,
            e2,
            start,
            goal: s.knob_angle,
            stroke: s.stroke_angle,
            sweep: KNOB_SWEEP,
            knob_at_stroke: 0.0,
            knob_at_stroke_end: 0.0,
            carry: None,
            rate: s.stroke_rate,
            last_t: 0.0,
            force: s.grasp_force,
            phase: KnobPhase::Approach,
            phase_t0: 0.0,
            phi0: -0.5 * KNOB_SWEEP,
            phi: -0.5 * KNOB_SWEEP,
            radius_now: rho + CLEARANCE,
            strokes: 0,
            done_at: None,
        })
    }

    fn point(&self, k: usize, phi: f64, r: f64) -> Vector3<f64> {
        Vector3::from(self.knob.center)
            + self.axial[k] * Vector3::from(self.knob.axis)
            + r * (phi.cos() * self.e1 + phi.sin() * self.e2)
    }

    fn enter(&mut self, phase: KnobPhase, t: f64) {
        self.phase = phase;
        self.phase_t0 = t;
        self.phi0 = self.phi;
    }

    /// Mean sweep angle of the measured fingertip centres in the knob plane, rad (from `e1`
    /// towards `e2`).
    fn measured_sweep(&self, state: &LoopState) -> f64 {
        let c = Vector3::from(self.knob.center);
        let mut s = 0.0;
        for &tip in &self.tips {
            let d = state.tip_position(tip) - c;
            s += d.dot(&self.e2).atan2(d.dot(&self.e1));
        }
        s / self.tips.len() as f64
    }

    /// Advances the state machine with the measured knob angle and fingertip centres and
    /// writes the targets.
    fn advance(&mut self, state: &LoopState, targets: &mut [Vector3<f64>], forces: &mut [f64]) {
        let t = state.time;
        let knob_angle = state.object.angle;
        let tau = t - self.phase_t0;
        let pre = self.rho + CLEARANCE;
        let phi_start = -0.5 * self.sweep;
        let mut f = 0.0;
        match self.phase {
            KnobPhase::Approach => {
                let s = smooth(tau / APPROACH);
                for (k, &tip) in self.tips.iter().enumerate() {
                    let goal = self.point(k, phi_start, pre);
                    targets[tip] = self.start[tip] + (goal - self.start[tip]) * s;
                }
                if tau >= APPROACH {
                    self.phi = phi_start;
                    self.radius_now = pre;
                    self.enter(KnobPhase::Touch, t);
                }
                return self.write_forces(forces, 0.0);
            }
            KnobPhase::Touch => {
                self.radius_now = pre + (self.rho - pre) * smooth(tau / TOUCH);
                // after a return, the run-up: the tips land moving in the stroke's direction
                self.phi = self.phi0 + (phi_start - self.phi0) * smooth(tau / TOUCH);
                if tau >= TOUCH {
                    self.enter(KnobPhase::Press, t);
                }
            }
            KnobPhase::Press => {
                f = self.force * smooth(tau / PRESS);
                if knob_angle >= self.aim() {
                    // pressing alone (fingers landing with a tangential speed) finished it
                    self.end_stroke(state);
                    self.enter(KnobPhase::Unload, t);
                } else if tau >= PRESS {
                    self.enter(KnobPhase::Stroke, t);
                    self.last_t = t;
                    self.knob_at_stroke = knob_angle;
                    self.strokes += 1;
                }
            }
            KnobPhase::Stroke => {
                f = self.force;
                let remaining = self.aim() - knob_angle;
                let rate = self.rate * (remaining / SLOW_ZONE).clamp(SLOW_RATE, 1.0);
                self.phi = (self.phi + rate * (t - self.last_t)).min(phi_start + self.sweep);
                self.last_t = t;
                if remaining <= 0.0
                    || knob_angle >= self.knob_at_stroke + self.stroke
                    || self.phi >= phi_start + self.sweep
                {
                    self.end_stroke(state);
                    self.enter(KnobPhase::Unload, t);
                }
            }
            KnobPhase::Unload => {
                f = (self.force * (1.0 - smooth(tau / UNLOAD))).max(0.0);
                if tau >= UNLOAD {
                    self.enter(KnobPhase::Lift, t);
                }
            }
            KnobPhase::Lift => {
                self.radius_now = self.rho + (pre - self.rho) * smooth(tau / LIFT);
                if tau >= LIFT {
                    // closed on the released angle: the fingers are off, the knob at rest
                    // the largest carry: the last stroke's was measured to underestimate the
                    // next (docs/BENCHMARKS.md section 11)
                    let carry = knob_angle - self.knob_at_stroke_end;
                    self.carry = Some(self.carry.map_or(carry, |c| c.max(carry)));
                    let next = if knob_angle >= self.goal - GOAL_TOLERANCE {
                        self.done_at = Some(t);
                        KnobPhase::Done
                    } else {
                        KnobPhase::Return
                    };
                    self.enter(next, t);
                }
            }
            KnobPhase::Return => {
                let to = phi_start - RUN_UP;
                let dur = ((self.phi0 - to).abs() / (2.0 * self.rate)).max(0.1);
                self.phi = self.phi0 + (to - self.phi0) * smooth(tau / dur);
                if tau >= dur {
                    self.enter(KnobPhase::Touch, t);
                }
            }
            KnobPhase::Done => {}
        }
        for (k, &tip) in self.tips.iter().enumerate() {
            targets[tip] = self.point(k, self.phi, self.radius_now);
        }
        self.write_forces(forces, f);
    }

    /// The knob angle a stroke ends at: the goal less the largest carry measured, or half
    /// the slow zone before any.
    fn aim(&self) -> f64 {
        self.goal - self.carry.unwrap_or(0.5 * SLOW_ZONE)
    }

    /// Ends a stroke where the fingers are: the tips lag their targets under the contact
    /// friction, and holding the commanded sweep would let them catch up and keep turning
    /// the knob while unloading.
    fn end_stroke(&mut self, state: &LoopState) {
        self.knob_at_stroke_end = state.object.angle;
        self.phi = self.measured_sweep(state).min(self.phi);
    }

    fn write_forces(&self, forces: &mut [f64], f: f64) {
        for &tip in &self.tips {
            forces[tip] = f;
        }
    }
}

impl Planner for KnobTurn {
    fn object(&self) -> ObjectSpec {
        ObjectSpec::Knob(self.knob)
    }

    fn evaluation(&self) -> Evaluation {
        Evaluation {
            tips: self.tips.clone(),
            free_motion_end: APPROACH,
            force_window_start: None,
        }
    }

    fn plan(&mut self, state: &LoopState, plan: &mut Plan) {
        self.advance(state, &mut plan.targets, &mut plan.forces);
    }

    fn knob_outcome(&self) -> Option<KnobOutcome> {
        Some(KnobOutcome {
            asked: self.goal,
            strokes: self.strokes,
            goal_time: self.done_at,
        })
    }
}
