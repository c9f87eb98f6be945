//! Metrics of `sine` (Fig. 4.36): tracking error and lag of the sine position reference.

use super::{col, tracking_error, Metrics, Peak, ScenarioRun, POSITION_COLUMNS};
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `sine`; returns the trace columns it records.
pub(super) fn sine(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let t = run.col("t");
    let end = s.duration;
    let th = run.col("theta");
    let r = run.col("theta_ref");
    let a = 1.0f64.min(end / 2.0);
    m.add(
        "rms_error",
        metrics::rms_error(t, th, r, a, end),
        "rad",
        "RMS of th* - th after 1 s",
    );
    let err = tracking_error(th, r);
    m.add(
        "max_error",
        metrics::peak_abs(t, &err, a, end),
        "rad",
        "largest |th* - th| after 1 s",
    );
    m.add(
        "lag",
        metrics::lag(t, th, r, a, end, 0.5),
        "s",
        "time shift of the reference that best matches the response",
    );
    m.peaks("", &run.out.trace, end, &[Peak::Voltage, Peak::Current]);
    let ch = &run.out.chatter;
    m.add(
        "chatter_current_rms",
        metrics::chatter_rms(col(ch, "t"), col(ch, "current"), a, end),
        "A",
        "RMS of the high-passed current after 1 s",
    );
    run.out.trace.select(POSITION_COLUMNS)
}
