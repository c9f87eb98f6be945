//! `knob-turn` (thesis Fig. 3.15-3.17): the thumb and the index finger, with the wrist (an
//! 11-joint model made of the FF and TH chains; a 6 x 11 task), grasp a cylindrical knob and
//! turn it, then re-grasp and turn again.
//!
//! The thesis gives no knob size or path. dexhand's choices, reachable by construction:
//! - the grasp: the index and thumb joints of the sphere grasp
//!   ([`super::grasp_sphere::grasp_configuration_deg`]) put the two fingertips on opposite
//!   sides of the knob; the knob centre is their midpoint, its radius half their distance
//!   minus 1 mm (the thesis puts the contact points "slightly inside" the object);
//! - the knob axis: the palm normal (the direction the index tip moves when FFJ3 flexes at
//!   the open hand), made orthogonal to the line between the tips;
//! - each cycle: turn by [`TURN_DEG`] (fingertip targets on the circle, `knob_steps`
//!   waypoints), lift off radially by [`LIFT`], turn back at the lifted radius, move back in
//!   (the re-grasp); the knob keeps the angle it was turned by;
//! - the first segment approaches the grasp from the open hand.
//!
//! Each waypoint is one IK solve (at most [`WAYPOINT_ITERATIONS`] iterations, 0.1 mm tolerance)
//! from the previous configuration; the tracking error is the tip error after it.

use super::grasp_sphere::grasp_configuration_deg;
use super::index::{esdls, reduced_esdls};
use super::{scenario_settings, Budget, ExperimentError, ModelSource};
use dexhand::ik::{ExtendedSvd, IkSolve, ReducedVariant, Targets};
use dexhand::kinematics::{clamp_to_limits, compute_jacobians, forward_kinematics};
use dexhand::model::HandModel;
use dexhand::HandData;
use nalgebra::{Rotation3, Unit, Vector3};

/// Turn per cycle (deg).
pub const TURN_DEG: f64 = 30.0;
/// Radial lift-off of the re-grasp (m).
pub const LIFT: f64 = 0.008;
/// Iteration cap per waypoint.
pub const WAYPOINT_ITERATIONS: usize = 30;
/// Iteration cap of the approach from the open hand.
pub const APPROACH_ITERATIONS: usize = 200;

/// What a waypoint belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// From the open hand to the first grasp.
    Approach,
    /// Turning the knob.
    Turn,
    /// Lifting, turning back and re-grasping.
    Regrasp,
}

impl Phase {
    /// `approach`, `turn`, `regrasp`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Approach => "approach",
            Self::Turn => "turn",
            Self::Regrasp => "regrasp",
        }
    }
}

/// One waypoint of the path and the solve that tracked it.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    /// The phase.
    pub phase: Phase,
    /// Cycle number (0 for the approach).
    pub cycle: usize,
    /// Finger angle on the knob relative to the grasp (deg).
    pub angle_deg: f64,
    /// Targets: index, thumb (m, world).
    pub targets: [[f64; 3]; 2],
    /// Tip errors after the solve: index, thumb (m).
    pub errors: [f64; 2],
    /// Iterations of the solve.
    pub iterations: usize,
    /// `(11)` rad: the configuration after the solve.
    pub q: Vec<f64>,
}

/// The knob of the chapter-3 turn: the circle its two contacts move on.
#[derive(Debug, Clone)]
pub struct KnobCircle {
    /// Centre (m, world).
    pub centre: [f64; 3],
    /// Unit axis.
    pub axis: [f64; 3],
    /// Radius of the contact circle (m).
    pub radius: f64,
}

/// One method's run along the path.
#[derive(Debug, Clone)]
pub struct KnobRun {
    /// Legend label.
    pub label: String,
    /// The waypoints.
    pub waypoints: Vec<Waypoint>,
}

impl KnobRun {
    fn errors(&self, phase: Phase) -> Vec<f64> {
        self.waypoints
            .iter()
            .filter(|w| w.phase == phase)
            .map(|w| w.errors[0].max(w.errors[1]))
            .collect()
    }

    /// Key figures.
    pub fn summary(&self, model: &HandModel) -> serde_json::Value {
        let turn = self.errors(Phase::Turn);
        let regrasp = self.errors(Phase::Regrasp);
        let wrist: Vec<f64> = ["WRJ2", "WRJ1"]
            .iter()
            .map(|n| {
                model.joint_index(n).map_or(0.0, |j| {
                    let v: Vec<f64> = self.waypoints.iter().map(|w| w.q[j]).collect();
                    let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
                    let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                    (hi - lo).to_degrees()
                })
            })
            .collect();
        let approach = self.waypoints.first();
        serde_json::json!({
            "label": self.label,
            "waypoints": self.waypoints.len(),
            "approach_error_mm": approach.map(|w| w.errors[0].max(w.errors[1]) * 1e3),
            "approach_iterations": approach.map(|w| w.iterations),
            "turn_max_error_mm": turn.iter().cloned().fold(0.0, f64::max) * 1e3,
            "turn_mean_error_mm": super::mean(&turn) * 1e3,
            "regrasp_max_error_mm": regrasp.iter().cloned().fold(0.0, f64::max) * 1e3,
            "total_iterations": self.waypoints.iter().map(|w| w.iterations).sum::<usize>(),
            "wrist_range_deg": {"WRJ2": wrist[0], "WRJ1": wrist[1]},
            "limits_ok": self.waypoints.iter().all(|w| dexhand::kinematics::within_limits(model, &w.q, 1e-9)),
            "finite": self.waypoints.iter().all(|w| w.q.iter().all(|v| v.is_finite()) && w.errors.iter().all(|v| v.is_finite())),
        })
    }
}

/// The result of `knob-turn`.
#[derive(Debug, Clone)]
pub struct KnobResult {
    /// The model (FF + TH chains).
    pub model: HandModel,
    /// The knob.
    pub knob: KnobCircle,
    /// Cycles run.
    pub cycles: usize,
    /// One run per method (reduced ESDLS as in the thesis's experiment, ESDLS full SVD).
    pub runs: Vec<KnobRun>,
}

impl KnobResult {
    /// Key figures.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "model": self.model.name(),
            "joints": self.model.joint_names(),
            "knob_centre_m": self.knob.centre,
            "knob_axis": self.knob.axis,
            "contact_radius_m": self.knob.radius,
            "turn_per_cycle_deg": TURN_DEG,
            "lift_m": LIFT,
            "cycles": self.cycles,
            "knob_turned_deg": TURN_DEG * self.cycles as f64,
            "waypoint_iteration_cap": WAYPOINT_ITERATIONS,
            "runs": self.runs.iter().map(|r| r.summary(&self.model)).collect::<Vec<_>>(),
        })
    }
}

/// Runs the knob task on `source`'s FF + TH chains.
///
/// # Errors
/// [`ExperimentError`].
pub fn run_knob_turn(
    source: ModelSource,
    budget: &Budget,
    progress: &mut dyn FnMut(f64),
) -> Result<KnobResult, ExperimentError> {
    let model = source.chains(&["FF", "TH"])?;
    let (ff, th) = (
        model.tip_index("fftip").expect("fftip"),
        model.tip_index("thtip").expect("thtip"),
    );
    let mut data = HandData::new(&model);
    // palm normal: how the index tip moves when FFJ3 flexes at the open hand
    let mut open = vec![0.0; model.dof()];
    clamp_to_limits(&model, &mut open);
    forward_kinematics(&model, &mut data, &open)?;
    compute_jacobians(&model, &mut data);
    let j3 = model.joint_index("FFJ3").expect("FFJ3");
    let flex = Vector3::new(
        data.jacobian_position[(3 * ff, j3)],
        data.jacobian_position[(3 * ff + 1, j3)],
        data.jacobian_position[(3 * ff + 2, j3)],
    );
    // the grasp
    let mut qg = vec![0.0; model.dof()];
    for (name, deg) in grasp_configuration_deg(source) {
        if let Some(j) = model.joint_index(name) {
            qg[j] = deg.to_radians();
        }
    }
    clamp_to_limits(&model, &mut qg);
    forward_kinematics(&model, &mut data, &qg)?;
    let (pf, pt) = (data.tip_position(ff), data.tip_position(th));
    let centre = 0.5 * (pf + pt);
    let radius = 0.5 * (pf - pt).norm() - 1e-3;
    let d = (pf - pt).normalize();
    let axis = Unit::new_normalize(flex - d * d.dot(&flex));
    let r_ff = (pf - centre).normalize();
    let point = |angle_deg: f64, r: f64, dir: Vector3<f64>| {
        let rot = Rotation3::from_axis_angle(&axis, angle_deg.to_radians());
        let p = centre + rot * dir * r;
        [p.x, p.y, p.z]
    };
    // the path
    let steps = budget.knob_steps.max(1);
    let lift_steps = (steps / 4).max(1);
    let mut path: Vec<(Phase, usize, f64, f64)> = vec![(Phase::Approach, 0, 0.0, radius)];
    for c in 1..=budget.knob_cycles {
        for s in 1..=steps {
            path.push((Phase::Turn, c, TURN_DEG * s as f64 / steps as f64, radius));
        }
        if c < budget.knob_cycles {
            for s in 1..=lift_steps {
                path.push((
                    Phase::Regrasp,
                    c,
                    TURN_DEG,
                    radius + LIFT * s as f64 / lift_steps as f64,
                ));
            }
            for s in 1..=steps {
                path.push((
                    Phase::Regrasp,
                    c,
                    TURN_DEG * (1.0 - s as f64 / steps as f64),
                    radius + LIFT,
                ));
            }
            for s in 1..=lift_steps {
                path.push((
                    Phase::Regrasp,
                    c,
                    0.0,
                    radius + LIFT * (1.0 - s as f64 / lift_steps as f64),
                ));
            }
        }
    }
    let methods = [
        ("reduced ESDLS", reduced_esdls(ReducedVariant::Thesis)),
        ("ESDLS full SVD", esdls(ExtendedSvd::Full)),
    ];
    let mut settings = scenario_settings(WAYPOINT_ITERATIONS, false);
    settings.record_trace = false;
    let total = (methods.len() * path.len()) as f64;
    let mut done = 0.0;
    let mut runs = Vec::new();
    for (label, method) in methods {
        let mut solve = IkSolve::new(&model, method, settings)?;
        let mut q = open.clone();
        let mut waypoints = Vec::new();
        for &(phase, cycle, angle, r) in &path {
            let a = point(angle, r, r_ff);
            let b = point(angle, r, -r_ff);
            let mut targets = Targets::new(&model);
            targets.set(&model, "fftip", a)?;
            targets.set(&model, "thtip", b)?;
            solve.settings.max_iterations = if phase == Phase::Approach {
                APPROACH_ITERATIONS
            } else {
                WAYPOINT_ITERATIONS
            };
            let rep = solve.solve(&model, &targets, Some(&q))?;
            q = rep.q.clone();
            waypoints.push(Waypoint {
                phase,
                cycle,
                angle_deg: angle,
                targets: [a, b],
                errors: [
                    rep.tip_errors[ff].unwrap_or(f64::NAN),
                    rep.tip_errors[th].unwrap_or(f64::NAN),
                ],
                iterations: rep.iterations,
                q: rep.q,
            });
            done += 1.0;
            progress(done / total);
        }
        runs.push(KnobRun {
            label: label.to_string(),
            waypoints,
        });
    }
    Ok(KnobResult {
        model,
        knob: KnobCircle {
            centre: [centre.x, centre.y, centre.z],
            axis: [axis.x, axis.y, axis.z],
            radius,
        },
        cycles: budget.knob_cycles,
        runs,
    })
}
