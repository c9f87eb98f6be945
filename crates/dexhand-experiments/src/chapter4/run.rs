//! The runner: simulates a scenario (and its baseline, for the scenarios that compare
//! against one) and returns the trace and the metrics.

use super::metrics::{scenario_metrics, Metric, Metrics, ScenarioRun};
use super::{JointError, JointScenario, JointSettings};
use dexhand::actuation::{Pwm, PwmMode};
use dexhand::control::simulation::{simulate_with_progress, SimulationSetup, Trace};
use dexhand::control::CascadeSpec;
use serde::Serialize;

/// Result of [`run_joint_scenario`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointResult {
    /// JointScenario name.
    pub scenario: String,
    /// One-line description.
    pub description: String,
    /// Settings used.
    pub settings: JointSettings,
    /// Recorded columns (the scenario's subset of the trace columns).
    #[serde(skip)]
    pub trace: Trace,
    /// Figures of merit.
    pub metrics: Vec<Metric>,
    /// Integration steps simulated (all runs of the scenario).
    pub steps: u64,
    /// Simulated time (all runs of the scenario), s.
    pub simulated_time: f64,
}

impl JointResult {
    /// The value of the metric `name`.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.value)
    }
}

/// Runs a scenario with its settings. See [`run_joint_scenario_with_progress`].
pub fn run_joint_scenario(
    scenario: JointScenario,
    settings: &JointSettings,
) -> Result<JointResult, JointError> {
    run_joint_scenario_with_progress(scenario, settings, &mut |_| {})
}

/// Runs a scenario, reporting the fraction done (over all its simulations) to `progress`.
pub fn run_joint_scenario_with_progress(
    scenario: JointScenario,
    settings: &JointSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<JointResult, JointError> {
    let setup = settings.setup(scenario)?;
    let baseline = baseline(scenario, &setup);
    let runs = if baseline.is_some() { 2.0 } else { 1.0 };
    let main = simulate_with_progress(&setup, &mut |f| progress(f / runs))?;
    let base = match &baseline {
        Some(b) => Some(simulate_with_progress(b, &mut |f| {
            progress((1.0 + f) / runs)
        })?),
        None => None,
    };
    let mut steps = main.steps;
    let mut simulated_time = setup.duration;
    if let Some(b) = &base {
        steps += b.steps;
        simulated_time += setup.duration;
    }
    let mut m = Metrics(vec![]);
    let run = ScenarioRun {
        settings,
        setup: &setup,
        out: &main,
        base: base.as_ref(),
    };
    let trace = scenario_metrics(scenario, &run, &mut m);
    Ok(JointResult {
        scenario: scenario.name().to_string(),
        description: scenario.description().to_string(),
        settings: settings.clone(),
        trace,
        metrics: m.0,
        steps,
        simulated_time,
    })
}

/// The baseline run of the scenarios that compare against one: `sampled` without sampling,
/// `delay` without the delay, `pwm` with the other bridge model.
fn baseline(scenario: JointScenario, setup: &SimulationSetup) -> Option<SimulationSetup> {
    match scenario {
        JointScenario::Sampled => Some(SimulationSetup {
            cascade: CascadeSpec {
                sample_motion: 0.0,
                sample_current: 0.0,
                ..setup.cascade
            },
            ..setup.clone()
        }),
        JointScenario::Delay => Some(SimulationSetup {
            delay: 0.0,
            ..setup.clone()
        }),
        JointScenario::Pwm => Some(SimulationSetup {
            pwm: Pwm {
                mode: if setup.pwm.mode == PwmMode::Switched {
                    PwmMode::Averaged
                } else {
                    PwmMode::Switched
                },
                ..setup.pwm
            },
            ..setup.clone()
        }),
        _ => None,
    }
}
