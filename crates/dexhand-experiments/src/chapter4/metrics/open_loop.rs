//! Metrics of `open-loop` (Fig. 4.14): the steady speeds of the voltage square against the
//! no-load speed, the speed peak when the play is crossed unloaded.

use super::{mean_of, Metrics, Peak, ScenarioRun};
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `open-loop`; returns the trace columns it records.
pub(super) fn open_loop(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let t = run.col("t");
    let end = s.duration;
    let act = run.setup.actuator;
    let half = s.voltage_period / 2.0;
    let omega = run.col("omega");
    let (mut pos, mut neg) = (vec![], vec![]);
    let mut k = 0;
    while (k as f64 + 1.0) * half <= end + 1e-9 {
        let a = k as f64 * half + 0.7 * half;
        let b = (k as f64 + 1.0) * half;
        if let Some(v) = metrics::mean_in(t, omega, a, b) {
            if k % 2 == 0 {
                pos.push(v)
            } else {
                neg.push(v)
            }
        }
        k += 1;
    }
    m.add(
        "steady_speed_positive",
        mean_of(&pos),
        "rad/s",
        "mean speed over the last 30 % of the +U half periods",
    );
    m.add(
        "steady_speed_negative",
        mean_of(&neg),
        "rad/s",
        "mean speed over the last 30 % of the -U half periods",
    );
    m.add(
        "no_load_speed",
        Some(act.no_load_speed(s.voltage_amp)),
        "rad/s",
        "U/(Kv N), the speed without any load",
    );
    m.add(
        "peak_speed",
        metrics::peak_abs(t, omega, 0.0, end),
        "rad/s",
        "largest |speed| (crossing the play unloaded)",
    );
    m.peaks("", &run.out.trace, end, &[Peak::Current]);
    let n_rev = (end / half).floor().max(1.0);
    m.add(
        "backlash_time_per_half_period",
        Some(metrics::time_with_flag(t, run.col("alpha"), 0.0, end) / n_rev),
        "s",
        "mean time with alpha = 1 per half period",
    );
    run.out.trace.select(&[
        "t",
        "voltage",
        "current",
        "omega",
        "theta",
        "theta_joint",
        "alpha",
    ])
}
