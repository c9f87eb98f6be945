//! Metrics of `pwm`: the position step with switched PWM against the averaged bridge (the
//! scenario runs both).

use super::position::position_step_metrics;
use super::{col, Metrics, ScenarioRun, POSITION_COLUMNS};
use dexhand::actuation::PwmMode;
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `pwm`; returns the trace columns it records.
pub(super) fn pwm(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let setup = run.setup;
    let out = run.out;
    let base = run.base;
    let end = s.duration;
    let (sw, avg) = match (setup.pwm.mode, base) {
        (PwmMode::Switched, Some(b)) => (out, b),
        (_, Some(b)) => (b, out),
        _ => (out, out),
    };
    position_step_metrics(m, s, sw, "switched_", "switched PWM");
    position_step_metrics(m, s, avg, "averaged_", "averaged PWM");
    let st = col(&sw.trace, "t");
    let d_th: Vec<f64> = col(&sw.trace, "theta")
        .iter()
        .zip(col(&avg.trace, "theta"))
        .map(|(a, b)| a - b)
        .collect();
    let d_i: Vec<f64> = col(&sw.trace, "current")
        .iter()
        .zip(col(&avg.trace, "current"))
        .map(|(a, b)| a - b)
        .collect();
    m.add(
        "max_theta_difference",
        metrics::peak_abs(st, &d_th, 0.0, end),
        "rad",
        "largest |th_switched - th_averaged|",
    );
    m.add(
        "current_difference_rms",
        metrics::rms(st, &d_i, s.t_step, end),
        "A",
        "RMS of i_switched - i_averaged after the step (ripple and drift)",
    );
    let mut trace = sw.trace.select(POSITION_COLUMNS);
    trace.set_column("theta_averaged", col(&avg.trace, "theta").to_vec());
    trace.set_column("current_averaged", col(&avg.trace, "current").to_vec());
    trace
}
