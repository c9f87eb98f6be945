//! Metrics of `speed` (Fig. 4.25-4.27): the step response of the speed over each half period
//! of the square reference, and the chattering.

use super::{col, mean_of, Metrics, Peak, ScenarioRun};
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `speed`; returns the trace columns it records.
pub(super) fn speed(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let t = run.col("t");
    let end = s.duration;
    let half = s.omega_period / 2.0;
    let omega = run.col("omega");
    let mut rise = vec![];
    let mut settle = vec![];
    let mut over = vec![];
    let mut sse = vec![];
    let mut never = 0.0;
    let mut k = 0;
    let mut prev = 0.0;
    while (k as f64) * half < end - 1e-9 {
        let a = k as f64 * half;
        let b = ((k as f64 + 1.0) * half).min(end);
        let target = if k % 2 == 0 {
            s.omega_amp
        } else {
            -s.omega_amp
        };
        let sm = metrics::step_metrics(t, omega, a, b - 1e-9, prev, target);
        if let Some(r) = sm.rise_time {
            rise.push(r)
        }
        match sm.settling_time_5pct {
            Some(v) => settle.push(v),
            None => never += 1.0,
        }
        if let Some(o) = sm.overshoot_pct {
            over.push(o)
        }
        if let Some(e) = sm.steady_state_error {
            sse.push(e.abs())
        }
        prev = target;
        k += 1;
    }
    m.add(
        "rise_time",
        mean_of(&rise),
        "s",
        "mean 10-90 % rise time of the speed over the half periods",
    );
    m.add(
        "settling_time_5pct",
        mean_of(&settle),
        "s",
        "mean time to stay in the 5 % band (half periods that settle)",
    );
    m.add(
        "half_periods_not_settled",
        Some(never),
        "",
        "half periods that never enter their 5 % band for good",
    );
    m.add("overshoot", mean_of(&over), "%", "mean speed overshoot");
    m.add(
        "steady_state_error",
        mean_of(&sse),
        "rad/s",
        "mean |w* - w| over the last 10 % of each half period",
    );
    let ch = &run.out.chatter;
    m.add(
        "chatter_current_rms",
        metrics::chatter_rms(col(ch, "t"), col(ch, "current"), 0.0, end),
        "A",
        "RMS of the high-passed (5 ms) current",
    );
    m.add(
        "chatter_voltage_rms",
        metrics::chatter_rms(col(ch, "t"), col(ch, "voltage"), 0.0, end),
        "V",
        "RMS of the high-passed voltage",
    );
    m.peaks("", &run.out.trace, end, &[Peak::Current, Peak::Voltage]);
    run.out.trace.select(&[
        "t",
        "omega_ref",
        "omega",
        "current_ref",
        "current",
        "voltage",
        "theta",
        "alpha",
    ])
}
