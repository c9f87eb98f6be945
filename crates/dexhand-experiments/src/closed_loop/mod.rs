//! Closed-loop scenarios of the whole hand: a planner per scenario feeds the targets stage of
//! the library's [`ClosedLoop`]; the runner paces the ticks, records the traces and the
//! viewer's frames, and sums up the run.
//!
//! - `grasp-sphere-closed` ([`grasp`]): FF, MF, RF and TH approach a fixed sphere, touch it
//!   and hold `grasp_force` (1 N) each; LF holds its place.
//! - `knob-turn-closed` ([`knob`]): FF and MF stroke the rim of a knob on a fixed axle to turn
//!   it by `knob_angle`, with re-grasps.
//! - `sphere-push-closed` ([`push`]): the sphere grasp on a spring-mounted sphere, pushed by
//!   `push_force` for `push_duration` from `push_start`.
//!
//! **Geometry (decision).** Each object is placed from a grasp posture of the model: the
//! fingertip centres of that posture (computed by FK) define the sphere's centre and radius,
//! or the knob's centre under the fingertip pads, so the targets are reachable by
//! construction on any model with the Shadow Hand's joints.
//!
//! The parts of a run: [`planner`] (the [`Planner`] trait and one planner per scenario),
//! [`pacer`] (as fast as possible or against the wall clock, and the tick timing), [`trace`]
//! (the CSV columns, each defined once), [`metrics`] and [`summary`] (`summary.json`),
//! [`recording`] (the viewer's frames), [`scenario_settings`] (the settings, serde tables).

pub mod ensemble;
pub mod grasp;
pub mod knob;
pub mod metrics;
pub mod pacer;
pub mod planner;
mod posture;
pub mod push;
pub mod recording;
pub mod scenario_planner;
pub mod scenario_settings;
pub mod summary;
pub mod trace;

pub use metrics::{FastestReference, ForceStats};
pub use pacer::{PacingReport, TimingStats};
pub use planner::Planner;
pub use scenario_planner::ScenarioPlanner;
pub use scenario_settings::LoopScenarioSettings;
pub use summary::{StageTiming, Summary};

use dexhand::control::Trace;
use dexhand::model::HandModel;
use dexhand::record::Recording;
use dexhand::sim::{ClosedLoop, SimError};
use metrics::LoopMetrics;
use pacer::Pacer;
use planner::Plan;
use recording::{loop_recording, FrameLog};
use serde::Serialize;
use summary::FinishedRun;
use trace::{LoopTraces, Sample};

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

/// Result of [`run_loop_scenario`].
#[derive(Debug, Clone)]
pub struct LoopOutput {
    /// Scenario name.
    pub name: &'static str,
    /// Per-motor trace, columns [`trace::MOTOR_TRACE`].
    pub motors: Trace,
    /// Per-fingertip trace, columns [`trace::TIP_TRACE`].
    pub tips: Trace,
    /// Joints, object and loop, columns [`trace::STATE_TRACE`].
    pub state: Trace,
    /// The summary.
    pub summary: Summary,
    /// The run for the viewer (the model, measured joint angles, targets, contact forces and
    /// the object, at the trace rows, decimated to [`dexhand::record::MAX_FRAMES`]). The CLI
    /// adds its trace files and writes it as `recording.json`.
    pub recording: Recording,
}

/// Runs a scenario. See [`run_loop_scenario_with_progress`].
pub fn run_loop_scenario(
    model: &HandModel,
    kind: LoopScenario,
    settings: &LoopScenarioSettings,
) -> Result<LoopOutput, SimError> {
    run_loop_scenario_with_progress(model, kind, settings, &mut |_| {})
}

/// Runs a scenario on `model` (the Shadow Hand), calling `progress(fraction)` ~100 times:
/// per IK tick, the planner's targets, the loop's tick, the tick's timing and figures, and
/// every `record_every` ticks a trace row and a viewer frame.
pub fn run_loop_scenario_with_progress(
    model: &HandModel,
    kind: LoopScenario,
    settings: &LoopScenarioSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<LoopOutput, SimError> {
    settings.validate()?;
    let ls = &settings.loop_settings;
    ls.validate()?;
    let q_open = posture::open_posture(model)?;
    let mut planner = ScenarioPlanner::new(kind, model, settings, &q_open)?;
    let object = planner.object();
    let mut cl = ClosedLoop::new(model.clone(), ls.clone(), object, &q_open)?;
    let duration = settings.duration.unwrap_or(kind.default_duration());
    let period = cl.model().period();
    let n_ticks = (duration / period).round().max(1.0) as u64;
    let record_every = settings.record_every as u64;
    let rows = (n_ticks / record_every + 2) as usize;
    let mut traces = LoopTraces::new(&cl, rows);
    let mut frames = FrameLog::with_capacity(rows);
    let mut plan = Plan::from_state(&cl.state);
    let mut metrics = LoopMetrics::new(planner.evaluation(), &cl.state, period);
    let progress_every = (n_ticks / 100).max(1);
    cl.timer.reset();
    let mut pacer = Pacer::new(settings.realtime, period, n_ticks);
    for k in 0..n_ticks {
        let release = pacer.release(k);
        // targets stage: the planner reads the measured hand and object
        planner.plan(&cl.state, &mut plan);
        cl.state.push = plan.push;
        cl.set_targets(&plan.targets, &plan.forces)?;
        cl.tick()?;
        let latency = pacer.complete(release);
        metrics.observe(&cl.state);
        if k % record_every == 0 {
            traces.push_row(&Sample { cl: &cl, latency });
            frames.push(&cl.state);
        }
        if k % progress_every == 0 {
            progress(k as f64 / n_ticks as f64);
        }
    }
    // back to normal scheduling before the summary and the recording
    let timing = pacer.finish();
    progress(1.0);
    let summary = Summary::new(FinishedRun {
        kind,
        settings,
        cl: &cl,
        ticks: n_ticks,
        timing,
        tracking: metrics.finish(model),
        knob: planner.knob_outcome(),
        force_window_start: metrics.force_window_start(),
    });
    Ok(LoopOutput {
        name: kind.name(),
        motors: traces.motors,
        tips: traces.tips,
        state: traces.state,
        summary,
        recording: loop_recording(kind, model, ls, &object, frames),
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
