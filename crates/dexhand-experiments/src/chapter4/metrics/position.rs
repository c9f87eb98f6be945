//! Metrics of `position` (Fig. 4.28-4.30), and the position-step metrics that `sampled`,
//! `delay` and `pwm` share.

use super::{col, Metrics, Peak, ScenarioRun, POSITION_COLUMNS};
use crate::chapter4::JointSettings;
use dexhand::control::metrics;
use dexhand::control::simulation::{SimOutput, Trace};

/// The figures of merit of `position`; returns the trace columns it records.
pub(super) fn position(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    position_step_metrics(m, run.settings, run.out, "", "position step");
    run.out.trace.select(POSITION_COLUMNS)
}

/// The metrics of a position step `theta_from -> theta_to` at `t_step` in `out`, each named
/// `{prefix}...`: the step response, the chattering and the limit cycles of the hold window
/// (the last 40 % of the step window), the peaks, and the time spent crossing the play.
pub(super) fn position_step_metrics(
    m: &mut Metrics,
    s: &JointSettings,
    out: &SimOutput,
    prefix: &str,
    what: &str,
) {
    let tr = &out.trace;
    let t = col(tr, "t");
    let end = s.duration;
    let sm = metrics::step_metrics(t, col(tr, "theta"), s.t_step, end, s.theta_from, s.theta_to);
    m.step(prefix, &sm, "rad", what);
    let hold = end - 0.4 * (end - s.t_step);
    let ch = &out.chatter;
    let ct = col(ch, "t");
    m.add(
        &format!("{prefix}chatter_current_rms"),
        metrics::chatter_rms(ct, col(ch, "current"), hold, end),
        "A",
        &format!(
            "{what}: RMS of the high-passed (5 ms) current over the last 40 % of the step window"
        ),
    );
    m.add(
        &format!("{prefix}chatter_current_ref_rms"),
        metrics::chatter_rms(ct, col(ch, "current_ref"), hold, end),
        "A",
        &format!("{what}: RMS of the high-passed current reference over the same window"),
    );
    m.add(
        &format!("{prefix}chatter_current_rms_after_step"),
        metrics::chatter_rms(ct, col(ch, "current"), s.t_step, end),
        "A",
        &format!("{what}: RMS of the high-passed current from the step to the end"),
    );
    m.add(
        &format!("{prefix}theta_peak_to_peak_hold"),
        metrics::peak_to_peak(t, col(tr, "theta"), hold, end),
        "rad",
        &format!("{what}: peak-to-peak gearbox angle over the hold window (limit cycles)"),
    );
    m.peaks(
        prefix,
        tr,
        end,
        &[Peak::Current, Peak::Voltage, Peak::Speed],
    );
    m.add(
        &format!("{prefix}backlash_time"),
        Some(metrics::time_with_flag(t, col(tr, "alpha"), s.t_step, end)),
        "s",
        "time spent crossing the play (alpha = 1) after the step",
    );
}
