//! Metrics of `sampled` and `delay`: the position step of the configuration beside the same
//! step of its baseline run (continuous, or without the delay).

use super::position::position_step_metrics;
use super::{Metrics, ScenarioRun, POSITION_COLUMNS};
use dexhand::control::simulation::Trace;

/// The figures of merit of `sampled` (ZOH sampling against the continuous baseline).
pub(super) fn sampled(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    with_baseline(run, m, "continuous baseline")
}

/// The figures of merit of `delay` (feedback delay against the baseline without delay).
pub(super) fn delay(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    with_baseline(run, m, "baseline without delay")
}

/// The position-step metrics of the run, then those of the baseline prefixed `baseline_`.
fn with_baseline(run: &ScenarioRun<'_>, m: &mut Metrics, baseline: &str) -> Trace {
    let s = run.settings;
    let out = run.out;
    let base = run.base;
    position_step_metrics(m, s, out, "", "this configuration");
    if let Some(b) = base {
        position_step_metrics(m, s, b, "baseline_", baseline);
    }
    out.trace.select(POSITION_COLUMNS)
}
