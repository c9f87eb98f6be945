//! `sphere-push-closed`: the grasp of `grasp-sphere-closed` ([`SphereGrasp`]) on a sphere
//! mounted on a spring-damper ([`Mount::default`]); from `push_start` the sphere is pushed
//! along world x by `push_force` for `push_duration`. The grasp tracks the sphere's measured
//! centre, as a tracked object.

use super::grasp::SphereGrasp;
use super::planner::{Evaluation, Plan, Planner};
use super::LoopScenarioSettings;
use dexhand::model::HandModel;
use dexhand::sim::fingertip_contact::ContactParams;
use dexhand::sim::object::{Mount, ObjectSpec};
use dexhand::sim::{LoopState, SimError};
use nalgebra::Vector3;

/// The grasp of a spring-mounted sphere and the push on it.
#[derive(Debug, Clone)]
pub struct SpherePush {
    grasp: SphereGrasp,
    /// Push along world x, N.
    force: f64,
    /// Push start, s.
    start: f64,
    /// Push duration, s.
    duration: f64,
}

impl SpherePush {
    /// The grasp with `settings.grasp_force` and the push of `settings`.
    pub fn new(
        model: &HandModel,
        contact: &ContactParams,
        q_open: &[f64],
        settings: &LoopScenarioSettings,
    ) -> Result<Self, SimError> {
        Ok(Self {
            grasp: SphereGrasp::new(
                model,
                contact,
                q_open,
                Some(Mount::default()),
                settings.grasp_force,
            )?,
            force: settings.push_force,
            start: settings.push_start,
            duration: settings.push_duration,
        })
    }
}

impl Planner for SpherePush {
    fn object(&self) -> ObjectSpec {
        self.grasp.object()
    }

    fn evaluation(&self) -> Evaluation {
        self.grasp.evaluation()
    }

    fn plan(&mut self, state: &LoopState, plan: &mut Plan) {
        self.grasp.plan(state, plan);
        let t = state.time;
        let on = t >= self.start && t < self.start + self.duration;
        plan.push = Vector3::new(if on { self.force } else { 0.0 }, 0.0, 0.0);
    }
}
