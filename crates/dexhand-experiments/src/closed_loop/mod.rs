//! Closed-loop scenarios of the whole hand: planners that feed the targets stage, the run
//! loop (as fast as possible, or paced against the wall clock), traces and the summary.
//!
//! - `grasp-sphere-closed`: FF, MF, RF and TH approach a fixed sphere, touch it and hold
//!   `grasp_force` (1 N) each; LF holds its place.
//! - `knob-turn-closed`: FF and MF stroke the rim of a knob on a fixed axle (a wheel whose
//!   axis is parallel to the flexion axes) to turn it by `knob_angle`: touch, press, stroke
//!   while pressing, release, return, re-grasp, until the knob's measured angle reaches the
//!   goal.
//! - `sphere-push-closed`: the grasp of `grasp-sphere-closed` on a sphere mounted on a
//!   spring-damper; at `push_start` the sphere is pushed by `push_force` for
//!   `push_duration`. The planner tracks the sphere's measured centre (as a tracked object).
//!
//! **Geometry (decision).** Each object is placed from a grasp posture of the model: the
//! fingertip centres of that posture (computed by FK) define the sphere's centre and radius,
//! or the knob's centre under the fingertip pads, so the targets are reachable by
//! construction on any model with the Shadow Hand's joints.
//!
//! **Timing.** Per IK tick the runner measures, with `Instant`, the release time (the tick's
//! slot on the wall clock in real-time mode; its start otherwise) and the completion time;
//! latency = completion - release; a deadline miss is a latency above the IK period.

use dexhand::control::Trace;
use dexhand::kinematics::forward_kinematics;
use dexhand::model::HandModel;
use dexhand::record::{ContactForce, ObjectShape, RecordedRun, Recording};
use dexhand::sim::fingertip_contact::ContactParams;
use dexhand::sim::object::{Knob, Mount, ObjectSpec, Sphere};
use dexhand::sim::stages::{ClosedLoop, LoopSettings, Stage};
use dexhand::sim::{check, SimError};
use dexhand::HandData;
use nalgebra::Vector3;
use serde::Serialize;
use std::time::{Duration, Instant};

/// The closed-loop scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LoopScenario {
    /// Approach, touch and hold a sphere with 1 N per fingertip.
    GraspSphere,
    /// Turn a knob by a given angle with re-grasps.
    KnobTurn,
    /// Hold a spring-mounted sphere while it is pushed.
    SpherePush,
}

impl LoopScenario {
    /// Every scenario.
    pub const ALL: [LoopScenario; 3] = [
        LoopScenario::GraspSphere,
        LoopScenario::KnobTurn,
        LoopScenario::SpherePush,
    ];

    /// CLI name.
    pub fn name(&self) -> &'static str {
        match self {
            LoopScenario::GraspSphere => "grasp-sphere-closed",
            LoopScenario::KnobTurn => "knob-turn-closed",
            LoopScenario::SpherePush => "sphere-push-closed",
        }
    }

    /// One-line description.
    pub fn description(&self) -> &'static str {
        match self {
            LoopScenario::GraspSphere => {
                "FF, MF, RF, TH approach a fixed sphere, touch it and hold 1 N each (IK + 20 motors + contacts)"
            }
            LoopScenario::KnobTurn => {
                "FF, MF turn a knob on an axle by the asked angle with strokes and re-grasps"
            }
            LoopScenario::SpherePush => {
                "grasp of a spring-mounted sphere, pushed sideways mid-hold (disturbance)"
            }
        }
    }

    /// The scenario of a CLI name.
    pub fn from_name(name: &str) -> Result<Self, SimError> {
        Self::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| SimError::UnknownName {
                what: "scenario",
                name: name.to_string(),
                known: Self::ALL.map(|s| s.name()).join(", "),
            })
    }

    /// Default simulated time, s.
    pub fn default_duration(&self) -> f64 {
        match self {
            LoopScenario::GraspSphere => 2.5,
            LoopScenario::KnobTurn => 6.0,
            LoopScenario::SpherePush => 3.5,
        }
    }
}

/// Settings of a scenario run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopScenarioSettings {
    /// The loop.
    pub loop_settings: LoopSettings,
    /// Simulated time, s (`None`: the scenario's default). Range (0, 1e4].
    pub duration: Option<f64>,
    /// Pace the IK ticks against the wall clock.
    pub realtime: bool,
    /// Record one trace row every this many IK ticks. Default 2. Range [1, 1e6].
    pub record_every: usize,
    /// Normal force per grasping fingertip, N. Default 1. Range [0, 20].
    pub grasp_force: f64,
    /// Knob angle to reach, rad. Default 40 deg. Range (0, 2 pi].
    pub knob_angle: f64,
    /// Knob turn per stroke, rad: a stroke ends when the knob has turned by this much (or the
    /// fingertips have swept their 30 deg, or the goal is reached), then the fingers re-grasp.
    /// Default 25 deg. Range (0, 1.2].
    pub stroke_angle: f64,
    /// Sweep rate of a stroke, rad/s. Default 1.2. Range (0, 20].
    pub stroke_rate: f64,
    /// Push on the sphere, N (along world x). Default 1.5. Range [-50, 50].
    pub push_force: f64,
    /// Push start, s. Default 2.0.
    pub push_start: f64,
    /// Push duration, s. Default 0.4.
    pub push_duration: f64,
}

impl Default for LoopScenarioSettings {
    fn default() -> Self {
        Self {
            loop_settings: LoopSettings::default(),
            duration: None,
            realtime: false,
            record_every: 2,
            grasp_force: 1.0,
            knob_angle: 40f64.to_radians(),
            stroke_angle: 25f64.to_radians(),
            stroke_rate: 1.2,
            push_force: 1.5,
            push_start: 2.0,
            push_duration: 0.4,
        }
    }
}

impl LoopScenarioSettings {
    /// Checks the ranges (the loop settings are checked when the loop is built).
    pub fn validate(&self) -> Result<(), SimError> {
        if let Some(d) = self.duration {
            check("duration", d, 0.0, 1e4, true, "(0, 1e4] s")?;
        }
        check(
            "record_every",
            self.record_every as f64,
            1.0,
            1e6,
            false,
            "[1, 1e6]",
        )?;
        check(
            "grasp_force",
            self.grasp_force,
            0.0,
            20.0,
            false,
            "[0, 20] N",
        )?;
        check(
            "knob_angle",
            self.knob_angle,
            0.0,
            std::f64::consts::TAU,
            true,
            "(0, 2 pi] rad",
        )?;
        check(
            "stroke_angle",
            self.stroke_angle,
            0.0,
            1.2,
            true,
            "(0, 1.2] rad",
        )?;
        check(
            "stroke_rate",
            self.stroke_rate,
            0.0,
            20.0,
            true,
            "(0, 20] rad/s",
        )?;
        check(
            "push_force",
            self.push_force,
            -50.0,
            50.0,
            false,
            "[-50, 50] N",
        )?;
        check("push_start", self.push_start, 0.0, 1e4, false, "[0, 1e4] s")?;
        check(
            "push_duration",
            self.push_duration,
            0.0,
            1e4,
            false,
            "[0, 1e4] s",
        )
    }
}

/// Smooth 0 -> 1 ramp (quintic minimum-jerk) over `tau` in [0, 1].
fn smooth(tau: f64) -> f64 {
    let s = tau.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

fn joint_config(model: &HandModel, pairs: &[(&str, f64)]) -> Result<Vec<f64>, SimError> {
    let mut q = vec![0.0; model.dof()];
    for (name, v) in pairs {
        let j = model
            .joint_index(name)
            .ok_or_else(|| SimError::MissingJoint(name.to_string()))?;
        q[j] = *v;
    }
    Ok(q)
}

fn tip_positions(model: &HandModel, q: &[f64]) -> Result<Vec<Vector3<f64>>, SimError> {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q)?;
    Ok((0..model.n_tips()).map(|t| data.tip_position(t)).collect())
}

fn tip_index(model: &HandModel, name: &str) -> Result<usize, SimError> {
    model.tip_index(name).ok_or_else(|| SimError::UnknownName {
        what: "fingertip",
        name: name.to_string(),
        known: model.tip_names().join(", "),
    })
}

/// Initial (open) posture shared by the scenarios: fingers slightly flexed, thumb open.
fn open_posture(model: &HandModel) -> Result<Vec<f64>, SimError> {
    joint_config(
        model,
        &[
            ("FFJ3", 0.2),
            ("FFJ2", 0.15),
            ("FFJ1", 0.15),
            ("MFJ3", 0.2),
            ("MFJ2", 0.15),
            ("MFJ1", 0.15),
            ("RFJ3", 0.2),
            ("RFJ2", 0.15),
            ("RFJ1", 0.15),
            ("LFJ3", 0.2),
            ("LFJ2", 0.15),
            ("LFJ1", 0.15),
            ("THJ4", 0.6),
            ("THJ5", 0.2),
            ("THJ1", 0.1),
        ],
    )
}

/// The sphere grasp: object, contact normals, used tips.
#[derive(Debug, Clone)]
struct SphereGrasp {
    center: Vector3<f64>,
    /// Fingertip-centre radius `R + tip_radius`, m.
    rho: f64,
    tips: Vec<usize>,
    normals: Vec<Vector3<f64>>,
    start: Vec<Vector3<f64>>,
    sphere: Sphere,
    stiffness: f64,
}

fn sphere_grasp(
    model: &HandModel,
    contact: &ContactParams,
    q_open: &[f64],
    mount: Option<Mount>,
) -> Result<SphereGrasp, SimError> {
    let q_grasp = joint_config(
        model,
        &[
            ("FFJ3", 0.75),
            ("FFJ2", 0.55),
            ("FFJ1", 0.55),
            ("MFJ3", 0.75),
            ("MFJ2", 0.55),
            ("MFJ1", 0.55),
            ("RFJ3", 0.75),
            ("RFJ2", 0.55),
            ("RFJ1", 0.55),
            ("THJ5", 0.35),
            ("THJ4", 1.1),
            ("THJ2", 0.1),
            ("THJ1", 0.35),
        ],
    )?;
    let grasp = tip_positions(model, &q_grasp)?;
    let start = tip_positions(model, q_open)?;
    let tips = ["fftip", "mftip", "rftip", "thtip"]
        .iter()
        .map(|n| tip_index(model, n))
        .collect::<Result<Vec<_>, _>>()?;
    let th = grasp[tips[3]];
    let fingers = (grasp[tips[0]] + grasp[tips[1]] + grasp[tips[2]]) / 3.0;
    let center = 0.5 * (th + fingers);
    let rho = tips
        .iter()
        .map(|&t| (grasp[t] - center).norm())
        .sum::<f64>()
        / tips.len() as f64;
    let normals = tips
        .iter()
        .map(|&t| (grasp[t] - center).normalize())
        .collect();
    let radius = rho - contact.tip_radius;
    Ok(SphereGrasp {
        center,
        rho,
        tips,
        normals,
        start,
        sphere: Sphere {
            center: center.into(),
            radius,
            mount,
        },
        stiffness: contact.stiffness,
    })
}

/// Phase times of the approach-touch-squeeze sequence, s.
const APPROACH: f64 = 0.6;
const TOUCH: f64 = 0.3;
const SQUEEZE: f64 = 0.2;
/// Clearance of the pre-contact points outside the surface, m.
const CLEARANCE: f64 = 0.012;

impl SphereGrasp {
    /// Targets and force references at `t` around the object centre `center`.
    fn plan(
        &self,
        t: f64,
        center: &Vector3<f64>,
        force: f64,
        targets: &mut [Vector3<f64>],
        forces: &mut [f64],
    ) {
        for (k, &tip) in self.tips.iter().enumerate() {
            let n = self.normals[k];
            let p0 = self.start[tip];
            let r0 = (p0 - self.center).norm();
            let n0 = (p0 - self.center) / r0;
            let pre = self.rho + CLEARANCE;
            let (r, dir) = if t < APPROACH {
                let s = smooth(t / APPROACH);
                (r0 + (pre - r0) * s, (n0 + (n - n0) * s).normalize())
            } else {
                let s = smooth((t - APPROACH) / TOUCH);
                (pre + (self.rho - pre) * s, n)
            };
            let f = force * smooth((t - APPROACH - TOUCH) / SQUEEZE);
            // feed-forward: aim inside by the static penetration F*/k of the contact spring
            targets[tip] = center + (r - f / self.stiffness) * dir;
            forces[tip] = f;
        }
    }

    fn hold_start(&self) -> f64 {
        APPROACH + TOUCH + SQUEEZE
    }
}

/// The knob task and its stroke state machine.
#[derive(Debug, Clone)]
struct KnobTask {
    knob: Knob,
    rho: f64,
    tips: Vec<usize>,
    /// Axial offset of each used tip along the axis, m.
    axial: Vec<f64>,
    /// Unit vectors spanning the plane normal to the axis: `e1` = middle contact normal,
    /// `e2 = axis x e1` (the direction a positive knob turn moves the rim).
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    start: Vec<Vector3<f64>>,
    goal: f64,
    /// Knob turn per stroke, rad: a stroke ends when the knob has turned by this much since
    /// it began (the fingertips roll on the knob, so the knob turns by more than their
    /// sweep: the stroke is measured on the knob).
    stroke: f64,
    /// Largest fingertip sweep of a stroke, rad (the fingers' reach around the knob).
    sweep: f64,
    /// Knob angle when the current stroke began, rad.
    knob_at_stroke: f64,
    rate: f64,
    force: f64,
    phase: KnobPhase,
    phase_t0: f64,
    /// Fingertip sweep angle (in the knob plane, from `e1`) at the phase start, rad.
    phi0: f64,
    phi: f64,
    radius_now: f64,
    strokes: usize,
    done_at: Option<f64>,
}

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

const PRESS: f64 = 0.15;
/// Fingertip sweep of a full stroke around the knob, rad (centred on the grasp posture; the
/// range measured to let the fingertips re-touch after a stroke).
const KNOB_SWEEP: f64 = 30.0 * std::f64::consts::PI / 180.0;
const UNLOAD: f64 = 0.12;
const LIFT: f64 = 0.12;

impl KnobTask {
    fn new(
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
        let tips = ["fftip", "mftip"]
            .iter()
            .map(|n| tip_index(model, n))
            .collect::<Result<Vec<_>, _>>()?;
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
            let z = (tips_k[tips[0]] - data.joint_origins[j]).normalize();
            let straight = (start[tips[0]] - data.joint_origins[j]).normalize();
            let _ = z;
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
            rate: s.stroke_rate,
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
    fn measured_sweep(&self, measured: &[Vector3<f64>]) -> f64 {
        let c = Vector3::from(self.knob.center);
        let mut s = 0.0;
        for &tip in &self.tips {
            let d = measured[tip] - c;
            s += d.dot(&self.e2).atan2(d.dot(&self.e1));
        }
        s / self.tips.len() as f64
    }

    /// Advances the state machine with the measured knob angle and fingertip centres
    /// (`measured`, `(n_tips)` m) and writes the targets.
    fn plan(
        &mut self,
        t: f64,
        knob_angle: f64,
        measured: &[Vector3<f64>],
        targets: &mut [Vector3<f64>],
        forces: &mut [f64],
    ) {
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
                if tau >= TOUCH {
                    self.enter(KnobPhase::Press, t);
                }
            }
            KnobPhase::Press => {
                f = self.force * smooth(tau / PRESS);
                if knob_angle >= self.goal {
                    // pressing alone (fingers landing with a tangential speed) finished it
                    self.done_at = Some(t);
                    self.phi = self.measured_sweep(measured).min(self.phi);
                    self.enter(KnobPhase::Unload, t);
                } else if tau >= PRESS {
                    self.enter(KnobPhase::Stroke, t);
                    self.knob_at_stroke = knob_angle;
                    self.strokes += 1;
                }
            }
            KnobPhase::Stroke => {
                f = self.force;
                self.phi = (self.phi0 + self.rate * tau).min(phi_start + self.sweep);
                if knob_angle >= self.goal
                    || knob_angle >= self.knob_at_stroke + self.stroke
                    || self.phi >= phi_start + self.sweep
                {
                    if knob_angle >= self.goal {
                        self.done_at = Some(t);
                    }
                    // stop where the fingers are: the tips lag their targets under the
                    // contact friction, and holding the commanded sweep would let them
                    // catch up and keep turning the knob while unloading
                    self.phi = self.measured_sweep(measured).min(self.phi);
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
                    let next = if self.done_at.is_some() {
                        KnobPhase::Done
                    } else {
                        KnobPhase::Return
                    };
                    self.enter(next, t);
                }
            }
            KnobPhase::Return => {
                let dur = ((self.phi0 - phi_start).abs() / (2.0 * self.rate)).max(0.1);
                self.phi = self.phi0 + (phi_start - self.phi0) * smooth(tau / dur);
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

    fn write_forces(&self, forces: &mut [f64], f: f64) {
        for &tip in &self.tips {
            forces[tip] = f;
        }
    }
}

enum Planner {
    Sphere(SphereGrasp),
    Knob(Box<KnobTask>),
}

/// Result of [`run_loop_scenario`].
#[derive(Debug, Clone)]
pub struct LoopOutput {
    /// Scenario name.
    pub name: &'static str,
    /// Per-motor trace: `t`, then per motor `NAME_ref, NAME_theta, NAME_joint, NAME_current,
    /// NAME_voltage, NAME_offset, NAME_load` (rad, rad, rad, A, V, rad, N m).
    pub motors: Trace,
    /// Per-fingertip trace: `t`, then per tip `TIP_{x,y,z}_ref, TIP_{x,y,z}, TIP_error,
    /// TIP_force_ref, TIP_force, TIP_gap` (m, m, m, N, N, m).
    pub tips: Trace,
    /// Joints and object: `t`, per joint `NAME_ref, NAME`, then `knob_angle, knob_speed,
    /// object_{x,y,z}, push_x, ik_error, latency` (rad, rad/s, m, N, m, s).
    pub state: Trace,
    /// The summary.
    pub summary: Summary,
    /// The run for the viewer (the model, measured joint angles, targets, contact forces and
    /// the object, at the trace rows, decimated to [`dexhand::record::MAX_FRAMES`]). The CLI
    /// adds its trace files and writes it as `recording.json`.
    pub recording: Recording,
}

/// Distribution of a timing, s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TimingStats {
    /// Median, s.
    pub median_s: f64,
    /// 99th percentile, s.
    pub p99_s: f64,
    /// Largest, s.
    pub max_s: f64,
    /// Mean, s.
    pub mean_s: f64,
}

impl TimingStats {
    /// From samples (sorted in place).
    pub fn from_samples(samples: &mut [f64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        samples.sort_by(|a, b| a.total_cmp(b));
        let pick = |p: f64| {
            samples[((p * (samples.len() - 1) as f64).round() as usize).min(samples.len() - 1)]
        };
        Self {
            median_s: pick(0.5),
            p99_s: pick(0.99),
            max_s: samples[samples.len() - 1],
            mean_s: samples.iter().sum::<f64>() / samples.len() as f64,
        }
    }
}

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
}

/// Per-stage timing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageTiming {
    /// Stage name.
    pub stage: &'static str,
    /// Calls.
    pub calls: u64,
    /// Mean per call, s.
    pub mean_s: f64,
    /// Longest call, s.
    pub max_s: f64,
    /// Total per simulated second, s/s.
    pub per_sim_second_s: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: &'static str,
    /// Description.
    pub description: &'static str,
    /// IK method name.
    pub ik_method: String,
    /// IK rate, Hz.
    pub ik_rate_hz: f64,
    /// IK iterations per tick.
    pub ik_iterations: usize,
    /// Fine step, s.
    pub plant_dt_s: f64,
    /// Contact update period, s.
    pub contact_dt_s: f64,
    /// Outer loop (`force`, `torque`, `position`).
    pub hybrid: &'static str,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// IK ticks run.
    pub ticks: u64,
    /// Wall-clock time of the loop, s.
    pub wall_s: f64,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
    /// Paced against the wall clock.
    pub realtime: bool,
    /// Tick latency (completion - release), s.
    pub latency: TimingStats,
    /// Tick compute time (completion - actual start), s.
    pub compute: TimingStats,
    /// Ticks whose latency exceeded the IK period (only meaningful with `realtime`).
    pub deadline_misses: u64,
    /// Of those, the ticks during which another task of this machine preempted the loop
    /// thread (an involuntary context switch since the previous tick ended). The others had
    /// the thread never switched out: the whole (virtual) machine stalled.
    pub deadline_misses_preempted: u64,
    /// The scheduling a paced run was granted (`None` unless `realtime`).
    pub realtime_scheduling: Option<crate::realtime::RealtimeGrant>,
    /// Per-stage timing.
    pub stages: Vec<StageTiming>,
    /// RMS of the measured fingertip-centre error to the targets over the free-motion
    /// phase (before the first touch), m, over the used tips.
    pub tip_error_free_rms_m: f64,
    /// Largest of the same, m.
    pub tip_error_free_max_m: f64,
    /// RMS of the measured tip error over the whole run (in contact the force loop pushes
    /// the tips past the surface targets on purpose), m.
    pub tip_error_rms_m: f64,
    /// Force reference of the grasping tips, N.
    pub force_reference_n: f64,
    /// Start of the force-evaluation window, s (`None`: no force task).
    pub force_window_start_s: Option<f64>,
    /// Force tracking per grasping tip over the window.
    pub force: Vec<ForceStats>,
    /// Largest `|F - F*|` over the tips and the window, N.
    pub force_max_abs_error_n: Option<f64>,
    /// Mean `|F - F*|` over the tips and the window, N.
    pub force_mean_abs_error_n: Option<f64>,
    /// Knob angle asked, rad.
    pub knob_angle_asked_rad: Option<f64>,
    /// Knob angle at the end, rad.
    pub knob_angle_achieved_rad: Option<f64>,
    /// Achieved - asked, rad.
    pub knob_angle_error_rad: Option<f64>,
    /// Strokes (grasps) used.
    pub knob_strokes: Option<usize>,
    /// Time the goal angle was reached, s.
    pub knob_goal_time_s: Option<f64>,
    /// Largest object displacement from rest, m (sphere).
    pub object_max_displacement_m: f64,
    /// Largest `J1 - J2` of the measured pairs over the run, rad (<= 0: the coupling held).
    pub max_coupling_violation_rad: f64,
    /// Largest fingertip normal force over the run, N.
    pub peak_force_n: f64,
}

/// Runs a scenario. See [`run_loop_scenario_with_progress`].
pub fn run_loop_scenario(
    model: &HandModel,
    kind: LoopScenario,
    settings: &LoopScenarioSettings,
) -> Result<LoopOutput, SimError> {
    run_loop_scenario_with_progress(model, kind, settings, &mut |_| {})
}

/// Runs a scenario on `model` (the Shadow Hand), calling `progress(fraction)` ~100 times.
pub fn run_loop_scenario_with_progress(
    model: &HandModel,
    kind: LoopScenario,
    settings: &LoopScenarioSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<LoopOutput, SimError> {
    settings.validate()?;
    let ls = &settings.loop_settings;
    ls.validate()?;
    let q_open = open_posture(model)?;
    let (planner, object) = match kind {
        LoopScenario::GraspSphere => {
            let g = sphere_grasp(model, &ls.contact, &q_open, None)?;
            let o = ObjectSpec::Sphere(g.sphere);
            (Planner::Sphere(g), o)
        }
        LoopScenario::SpherePush => {
            let g = sphere_grasp(model, &ls.contact, &q_open, Some(Mount::default()))?;
            let o = ObjectSpec::Sphere(g.sphere);
            (Planner::Sphere(g), o)
        }
        LoopScenario::KnobTurn => {
            let k = KnobTask::new(model, &ls.contact, &q_open, settings)?;
            let o = ObjectSpec::Knob(k.knob);
            (Planner::Knob(Box::new(k)), o)
        }
    };
    let mut planner = planner;
    let mut cl = ClosedLoop::new(model.clone(), ls.clone(), object, &q_open)?;
    let mut recording = Recording::new(kind.name(), format!("dexhand run {}", kind.name()));
    let mut rec = RecordedRun::new(
        method_name(&ls.ik_method),
        Some(recording.add_model(model)),
        "s",
    );
    rec.tip_radius = Some(ls.contact.tip_radius);
    rec.object = match object {
        ObjectSpec::None => None,
        ObjectSpec::Sphere(s) => Some(ObjectShape::Sphere {
            center: s.center,
            radius: s.radius,
        }),
        ObjectSpec::Knob(k) => Some(ObjectShape::Knob {
            center: k.center,
            axis: Vector3::from(k.axis).normalize().into(),
            radius: k.radius,
            half_length: k.half_length,
        }),
    };
    let nt = model.n_tips();
    let nm = cl.hand.len();
    let n = model.dof();
    let duration = settings.duration.unwrap_or(kind.default_duration());
    let period = cl.period();
    let n_ticks = (duration / period).round().max(1.0) as u64;
    let rows = (n_ticks / settings.record_every as u64 + 2) as usize;

    // trace columns
    let mut motor_names = vec!["t".to_string()];
    for spec in &cl.hand.motors {
        for c in [
            "ref", "theta", "joint", "current", "voltage", "offset", "load",
        ] {
            motor_names.push(format!("{}_{c}", spec.name));
        }
    }
    let mut tip_names = vec!["t".to_string()];
    for name in model.tip_names() {
        for c in [
            "x_ref",
            "y_ref",
            "z_ref",
            "x",
            "y",
            "z",
            "error",
            "force_ref",
            "force",
            "gap",
        ] {
            tip_names.push(format!("{name}_{c}"));
        }
    }
    let mut state_names = vec!["t".to_string()];
    for name in model.joint_names() {
        state_names.push(format!("{name}_ref"));
        state_names.push(name.clone());
    }
    for c in [
        "knob_angle",
        "knob_speed",
        "object_x",
        "object_y",
        "object_z",
        "push_x",
        "ik_error",
        "latency",
    ] {
        state_names.push(c.to_string());
    }
    let alloc = |k: usize| -> Vec<Vec<f64>> { (0..k).map(|_| Vec::with_capacity(rows)).collect() };
    let mut motor_cols = alloc(motor_names.len());
    let mut tip_cols = alloc(tip_names.len());
    let mut state_cols = alloc(state_names.len());

    let mut targets = cl.tip_targets.clone();
    let mut forces = vec![0.0; nt];
    let mut measured = vec![Vector3::zeros(); nt];
    let used: Vec<usize> = match &planner {
        Planner::Sphere(g) => g.tips.clone(),
        Planner::Knob(k) => k.tips.clone(),
    };
    let (force_window_start, first_touch) = match (&planner, kind) {
        (Planner::Sphere(g), _) => (Some(g.hold_start() + 0.3), APPROACH),
        (Planner::Knob(_), _) => (None, APPROACH),
    };
    let mut latencies = Vec::with_capacity(n_ticks as usize);
    let mut computes = Vec::with_capacity(n_ticks as usize);
    let mut misses = 0u64;
    let mut free_sq = 0.0;
    let mut free_n = 0usize;
    let mut free_max: f64 = 0.0;
    let mut all_sq = 0.0;
    let mut all_n = 0usize;
    let mut f_sum = vec![0.0; nt];
    let mut f_abs = vec![0.0; nt];
    let mut f_max = vec![0.0f64; nt];
    let mut f_n = 0usize;
    let mut peak_force: f64 = 0.0;
    let mut max_violation = f64::NEG_INFINITY;
    let mut max_disp: f64 = 0.0;
    let rest = cl.object.position;
    let period_d = Duration::from_secs_f64(period);
    let progress_every = (n_ticks / 100).max(1);
    cl.timer.reset();
    let scheduling = settings
        .realtime
        .then(crate::realtime::RealtimeScheduling::request);
    let mut misses_preempted = 0u64;
    let mut switches = if settings.realtime {
        crate::realtime::involuntary_switches()
    } else {
        None
    };
    let wall_start = Instant::now();
    for k in 0..n_ticks {
        let release = if let Some(rt) = &scheduling {
            let release = wall_start + period_d * k as u32;
            rt.wait_until(release);
            release
        } else {
            Instant::now()
        };
        let started = Instant::now();
        let t = cl.time;
        // targets stage: the planner reads the measured object
        match &mut planner {
            Planner::Sphere(g) => {
                let center = cl.object.position;
                g.plan(t, &center, settings.grasp_force, &mut targets, &mut forces);
            }
            Planner::Knob(task) => {
                for (k, m) in measured.iter_mut().enumerate() {
                    *m = cl.tip_position(k);
                }
                task.plan(t, cl.object.angle, &measured, &mut targets, &mut forces)
            }
        }
        if kind == LoopScenario::SpherePush {
            let on = t >= settings.push_start && t < settings.push_start + settings.push_duration;
            cl.push = Vector3::new(if on { settings.push_force } else { 0.0 }, 0.0, 0.0);
        }
        cl.set_targets(&targets, &forces)?;
        cl.tick()?;
        let done = Instant::now();
        let latency = done.duration_since(release).as_secs_f64();
        latencies.push(latency);
        computes.push(done.duration_since(started).as_secs_f64());
        if settings.realtime {
            // was the loop thread preempted since the last tick ended (spin or compute)?
            let now_switches = crate::realtime::involuntary_switches();
            let preempted = matches!((switches, now_switches), (Some(a), Some(b)) if b > a);
            switches = now_switches;
            if latency > period {
                misses += 1;
                misses_preempted += u64::from(preempted);
            }
        }
        // metrics
        let t_end = cl.time;
        for &tip in &used {
            let e = (cl.tip_position(tip) - cl.tip_targets[tip]).norm();
            all_sq += e * e;
            all_n += 1;
            if t_end <= first_touch {
                free_sq += e * e;
                free_n += 1;
                free_max = free_max.max(e);
            }
        }
        for c in &cl.contacts {
            peak_force = peak_force.max(c.normal_force);
        }
        if let Some(w) = force_window_start {
            if t_end >= w {
                for &tip in &used {
                    let f = cl.contacts[tip].normal_force;
                    let e = (f - cl.force_ref[tip]).abs();
                    f_sum[tip] += f;
                    f_abs[tip] += e;
                    f_max[tip] = f_max[tip].max(e);
                }
                f_n += 1;
            }
        }
        max_violation = max_violation.max(cl.max_coupling_violation());
        max_disp = max_disp.max((cl.object.position - rest).norm());
        // record
        if k % settings.record_every as u64 == 0 {
            let mut c = 0;
            let mut push = |cols: &mut Vec<Vec<f64>>, v: f64| {
                cols[c].push(v);
                c += 1;
            };
            push(&mut motor_cols, t_end);
            for m in 0..nm {
                let s = &cl.hand.states[m];
                for v in [
                    cl.motor_ref[m],
                    s.angle,
                    s.joint_angle,
                    s.current,
                    cl.voltage[m],
                    cl.offset[m],
                    cl.motor_load[m],
                ] {
                    push(&mut motor_cols, v);
                }
            }
            let mut c = 0;
            let mut push = |cols: &mut Vec<Vec<f64>>, v: f64| {
                cols[c].push(v);
                c += 1;
            };
            push(&mut tip_cols, t_end);
            for tip in 0..nt {
                let r = cl.tip_targets[tip];
                let p = cl.tip_position(tip);
                let ct = &cl.contacts[tip];
                for v in [
                    r.x,
                    r.y,
                    r.z,
                    p.x,
                    p.y,
                    p.z,
                    (p - r).norm(),
                    cl.force_ref[tip],
                    ct.normal_force,
                    if ct.gap.is_finite() { ct.gap } else { f64::NAN },
                ] {
                    push(&mut tip_cols, v);
                }
            }
            let mut c = 0;
            let mut push = |cols: &mut Vec<Vec<f64>>, v: f64| {
                cols[c].push(v);
                c += 1;
            };
            push(&mut state_cols, t_end);
            for j in 0..n {
                push(&mut state_cols, cl.q_ref[j]);
                push(&mut state_cols, cl.q[j]);
            }
            for v in [
                cl.object.angle,
                cl.object.speed,
                cl.object.position.x,
                cl.object.position.y,
                cl.object.position.z,
                cl.push.x,
                cl.ik_last.max_error,
                latency,
            ] {
                push(&mut state_cols, v);
            }
            // the viewer's frame: measured joints, targets, touching tips, object pose
            rec.time.push(t_end);
            rec.q.push(cl.q.clone());
            rec.targets.push(
                cl.tip_targets
                    .iter()
                    .map(|p| Some([p.x, p.y, p.z]))
                    .collect(),
            );
            rec.contacts.push(
                cl.contacts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| c.active && c.normal_force > 0.0)
                    .map(|(tip, c)| ContactForce {
                        tip,
                        point: c.point.into(),
                        force: c.force().into(),
                    })
                    .collect(),
            );
            match object {
                ObjectSpec::Sphere(_) => rec.object_position.push(cl.object.position.into()),
                ObjectSpec::Knob(_) => rec.object_angle.push(cl.object.angle),
                ObjectSpec::None => {}
            }
        }
        if k % progress_every == 0 {
            progress(k as f64 / n_ticks as f64);
        }
    }
    let wall = wall_start.elapsed().as_secs_f64();
    // back to normal scheduling before the summary and the recording
    let realtime_grant = scheduling.map(crate::realtime::RealtimeScheduling::finish);
    progress(1.0);
    let simulated = cl.time;

    let stages = Stage::ALL
        .iter()
        .map(|&s| {
            let st = cl.timer.stat(s);
            StageTiming {
                stage: s.name(),
                calls: st.calls,
                mean_s: st.mean_s(),
                max_s: st.max_s,
                per_sim_second_s: st.total_s / simulated,
            }
        })
        .collect();
    let force: Vec<ForceStats> = if f_n > 0 {
        used.iter()
            .map(|&tip| ForceStats {
                tip: model.tip_names()[tip].clone(),
                mean_n: f_sum[tip] / f_n as f64,
                mean_abs_error_n: f_abs[tip] / f_n as f64,
                max_abs_error_n: f_max[tip],
            })
            .collect()
    } else {
        Vec::new()
    };
    let (force_max, force_mean) = if force.is_empty() {
        (None, None)
    } else {
        (
            Some(force.iter().map(|f| f.max_abs_error_n).fold(0.0, f64::max)),
            Some(force.iter().map(|f| f.mean_abs_error_n).sum::<f64>() / force.len() as f64),
        )
    };
    let (asked, achieved, strokes, goal_time) = match &planner {
        Planner::Knob(task) => (
            Some(task.goal),
            Some(cl.object.angle),
            Some(task.strokes),
            task.done_at,
        ),
        Planner::Sphere(_) => (None, None, None, None),
    };
    let summary = Summary {
        scenario: kind.name(),
        description: kind.description(),
        ik_method: method_name(&ls.ik_method),
        ik_rate_hz: ls.ik_rate,
        ik_iterations: ls.ik_iterations,
        plant_dt_s: ls.plant_dt,
        contact_dt_s: ls.plant_dt * ls.contact_every as f64,
        hybrid: match ls.hybrid {
            dexhand::sim::HybridMode::Position => "position",
            dexhand::sim::HybridMode::Force(_) => "force",
            dexhand::sim::HybridMode::Torque(_) => "torque",
        },
        simulated_s: simulated,
        ticks: n_ticks,
        wall_s: wall,
        real_time_factor: if wall > 0.0 { simulated / wall } else { 0.0 },
        realtime: settings.realtime,
        latency: TimingStats::from_samples(&mut latencies),
        compute: TimingStats::from_samples(&mut computes),
        deadline_misses: misses,
        deadline_misses_preempted: misses_preempted,
        realtime_scheduling: realtime_grant,
        stages,
        tip_error_free_rms_m: if free_n > 0 {
            (free_sq / free_n as f64).sqrt()
        } else {
            0.0
        },
        tip_error_free_max_m: free_max,
        tip_error_rms_m: if all_n > 0 {
            (all_sq / all_n as f64).sqrt()
        } else {
            0.0
        },
        force_reference_n: settings.grasp_force,
        force_window_start_s: force_window_start,
        force,
        force_max_abs_error_n: force_max,
        force_mean_abs_error_n: force_mean,
        knob_angle_asked_rad: asked,
        knob_angle_achieved_rad: achieved,
        knob_angle_error_rad: achieved.zip(asked).map(|(a, b)| a - b),
        knob_strokes: strokes,
        knob_goal_time_s: goal_time,
        object_max_displacement_m: max_disp,
        max_coupling_violation_rad: max_violation,
        peak_force_n: peak_force,
    };
    Ok(LoopOutput {
        name: kind.name(),
        motors: Trace {
            names: motor_names,
            columns: motor_cols,
        },
        tips: Trace {
            names: tip_names,
            columns: tip_cols,
        },
        state: Trace {
            names: state_names,
            columns: state_cols,
        },
        summary,
        recording: {
            recording.add_run(rec);
            recording
        },
    })
}

/// The CLI name of a method (its [`dexhand::ik::IkMethod::NAMES`] entry with default
/// parameters), or its debug form.
pub fn method_name(m: &dexhand::ik::IkMethod) -> String {
    dexhand::ik::IkMethod::NAMES
        .iter()
        .find(|n| dexhand::ik::IkMethod::from_name(n).as_ref() == Some(m))
        .map_or_else(|| format!("{m:?}"), |n| n.to_string())
}
