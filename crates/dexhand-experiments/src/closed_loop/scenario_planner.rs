//! [`ScenarioPlanner`]: the [`Planner`] of each [`LoopScenario`], chosen by
//! [`ScenarioPlanner::new`].

use super::grasp::SphereGrasp;
use super::knob::KnobTurn;
use super::planner::{Evaluation, KnobOutcome, Plan, Planner};
use super::push::SpherePush;
use super::{LoopScenario, LoopScenarioSettings};
use dexhand::model::HandModel;
use dexhand::sim::object::ObjectSpec;
use dexhand::sim::{LoopState, SimError};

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
