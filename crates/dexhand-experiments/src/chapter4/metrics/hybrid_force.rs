//! Metrics of `hybrid-force` (Fig. 4.41-4.42): the force steps (or the sine) on the wall and
//! the position-reference offset the force PID generates.

use super::{tracking_error, Metrics, Peak, ScenarioRun};
use crate::chapter4::Wave;
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `hybrid-force`; returns the trace columns it records.
pub(super) fn hybrid_force(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let t = run.col("t");
    let end = s.duration;
    let f = run.col("force");
    let fr = run.col("force_ref");
    match s.force_wave {
        Wave::Square => {
            let t1 = s.force_t_switch.min(end);
            let sm = metrics::step_metrics(t, f, s.force_t_on, t1, 0.0, s.force_high);
            m.step("high_", &sm, "N", "force step 0 -> high");
            let sm = metrics::step_metrics(t, f, t1, end, s.force_high, s.force_low);
            m.step("low_", &sm, "N", "force step high -> low");
            let err: Vec<f64> = f.iter().zip(fr).map(|(y, r)| (r - y).abs()).collect();
            m.add(
                "high_mean_abs_error",
                metrics::mean_in(t, &err, t1 - 2.0, t1),
                "N",
                "mean |F* - F| over the last 2 s at the high level",
            );
            m.add(
                "low_mean_abs_error",
                metrics::mean_in(t, &err, end - 2.0, end),
                "N",
                "mean |F* - F| over the last 2 s at the low level",
            );
        }
        Wave::Sine => {
            let a = (s.force_t_on + 2.0).min(end);
            m.add(
                "rms_error",
                metrics::rms_error(t, f, fr, a, end),
                "N",
                "RMS of F* - F from 2 s after the start",
            );
            let err = tracking_error(f, fr);
            m.add(
                "max_error",
                metrics::peak_abs(t, &err, a, end),
                "N",
                "largest |F* - F| from 2 s after the start",
            );
            m.add(
                "lag",
                metrics::lag(t, f, fr, a, end, 2.0),
                "s",
                "time shift of the reference that best matches the force",
            );
        }
    }
    m.add(
        "peak_force",
        metrics::peak_abs(t, f, 0.0, end),
        "N",
        "largest fingertip force",
    );
    run.reference_offset(m, "force PID");
    m.peaks("", &run.out.trace, end, &[Peak::Current]);
    run.out.trace.select(&[
        "t",
        "force_ref",
        "force",
        "theta_ref",
        "theta",
        "theta_joint",
        "current_ref",
        "current",
        "voltage",
        "alpha",
    ])
}
