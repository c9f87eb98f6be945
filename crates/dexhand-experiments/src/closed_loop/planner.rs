//! The targets stage's source: the [`Planner`] trait that each scenario's planner
//! ([`super::grasp`], [`super::knob`], [`super::push`]) implements, and what a planner
//! returns; [`super::scenario_planner`] picks the scenario's.

use dexhand::sim::object::ObjectSpec;
use dexhand::sim::LoopState;
use nalgebra::Vector3;

/// What a planner sets for one IK tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// `(n_tips)` m, world frame: fingertip-centre targets (a tip the scenario does not use
    /// keeps its start position).
    pub targets: Vec<Vector3<f64>>,
    /// `(n_tips)` N: normal-force references.
    pub forces: Vec<f64>,
    /// N, world frame: the external push on the object.
    pub push: Vector3<f64>,
}

impl Plan {
    /// The loop's current targets and references, no push.
    pub fn from_state(state: &LoopState) -> Self {
        Self {
            targets: state.tip_targets.clone(),
            forces: vec![0.0; state.force_ref.len()],
            push: Vector3::zeros(),
        }
    }
}

/// Which fingertips and time windows a scenario is evaluated over.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The fingertips the scenario moves.
    pub tips: Vec<usize>,
    /// End of the free-motion phase (the first touch), s: the free-motion tip error is taken
    /// up to here.
    pub free_motion_end: f64,
    /// Start of the force-evaluation window, s (`None`: no force task).
    pub force_window_start: Option<f64>,
}

/// The figures of a knob task at the end of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnobOutcome {
    /// Angle asked, rad.
    pub asked: f64,
    /// Strokes (grasps) used.
    pub strokes: usize,
    /// Time the goal angle was reached, s.
    pub goal_time: Option<f64>,
}

/// A scenario's planner: the object it manipulates, and per tick the fingertip targets,
/// force references and push, from the measured state.
pub trait Planner {
    /// The object the loop is built with.
    fn object(&self) -> ObjectSpec;

    /// The tips and windows of the summary's figures.
    fn evaluation(&self) -> Evaluation;

    /// Writes `plan` for the tick that starts at `state.time`; reads the measured hand and
    /// object of `state`.
    fn plan(&mut self, state: &LoopState, plan: &mut Plan);

    /// The knob's figures (`None`: not a knob task).
    fn knob_outcome(&self) -> Option<KnobOutcome> {
        None
    }
}
