//! The targets stage's source: one [`Planner`] per scenario ([`super::grasp`],
//! [`super::knob`], [`super::push`]), chosen by [`ScenarioPlanner::new`].

use super::grasp::SphereGrasp;
use super::knob::KnobTurn;
use super::push::SpherePush;
use super::{LoopScenario, LoopScenarioSettings};
use dexhand::model::HandModel;
use dexhand::sim::object::ObjectSpec;
use dexhand::sim::{LoopState, SimError};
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

/// The planner of each [`LoopScenario`].
#[derive(Debug, Clone)]
pub enum ScenarioPlanner {
    /// `grasp-sphere-closed`.
    Grasp(SphereGrasp),
    /// `knob-turn-closed`.
    Knob(Box<KnobTurn>),
    /// `sphere-push-closed`.
    Push(SpherePush),
}

impl ScenarioPlanner {
    /// The planner of `kind` on `model`, starting from the open posture `q_open`.
    pub fn new(
        kind: LoopScenario,
        model: &HandModel,
        settings: &LoopScenarioSettings,
        q_open: &[f64],
    ) -> Result<Self, SimError> {
        let contact = &settings.loop_settings.contact;
        Ok(match kind {
            LoopScenario::GraspSphere => Self::Grasp(SphereGrasp::new(
                model,
                contact,
                q_open,
                None,
                settings.grasp_force,
            )?),
            LoopScenario::SpherePush => {
                Self::Push(SpherePush::new(model, contact, q_open, settings)?)
            }
            LoopScenario::KnobTurn => {
                Self::Knob(Box::new(KnobTurn::new(model, contact, q_open, settings)?))
            }
        })
    }
}

/// `$call` with `$p` bound to the scenario's planner.
macro_rules! each {
    ($self:ident, $p:ident => $call:expr) => {
        match $self {
            ScenarioPlanner::Grasp($p) => $call,
            ScenarioPlanner::Knob($p) => $call,
            ScenarioPlanner::Push($p) => $call,
        }
    };
}

impl Planner for ScenarioPlanner {
    fn object(&self) -> ObjectSpec {
        each!(self, p => p.object())
    }

    fn evaluation(&self) -> Evaluation {
        each!(self, p => p.evaluation())
    }

    fn plan(&mut self, state: &LoopState, plan: &mut Plan) {
        each!(self, p => p.plan(state, plan))
    }

    fn knob_outcome(&self) -> Option<KnobOutcome> {
        each!(self, p => p.knob_outcome())
    }
}
