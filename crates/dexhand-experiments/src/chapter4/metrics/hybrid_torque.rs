//! Metrics of `hybrid-torque` (Fig. 4.44-4.45): the current (joint torque) levels or sine
//! against the wall and the position-reference offset the torque PI generates.

use super::{mean_of, tracking_error, Metrics, Peak, ScenarioRun};
use crate::chapter4::Wave;
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `hybrid-torque`; returns the trace columns it records.
pub(super) fn hybrid_torque(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let t = run.col("t");
    let end = s.duration;
    let act = run.setup.actuator;
    let i = run.col("current");
    let ir = run.col("current_ref");
    let k = act.n_eta() * act.motor.torque_constant;
    m.add(
        "amps_per_newton_metre",
        Some(1.0 / k),
        "A/(N m)",
        "1/(N eta Kt): current per joint torque",
    );
    match s.torque_wave {
        Wave::Square => {
            let sm = metrics::step_metrics(
                t,
                i,
                s.torque_t_on,
                (s.torque_t_on + s.torque_half_period).min(end),
                0.0,
                s.torque_high / k,
            );
            m.step("first_", &sm, "A", "current for the first torque level");
            let err = tracking_error(i, ir);
            let mut levels = vec![];
            let mut a = s.torque_t_on;
            while a + s.torque_half_period <= end + 1e-9 {
                let b = a + s.torque_half_period;
                if let Some(e) = metrics::mean_in(t, &err, b - 1.0, b) {
                    levels.push(e.abs());
                }
                a = b;
            }
            let avg = mean_of(&levels);
            m.add(
                "mean_level_current_error",
                avg,
                "A",
                "mean over the levels of |mean(i* - i)| over each level's last 1 s",
            );
            m.add(
                "mean_level_torque_error",
                avg.map(|e| e * k),
                "N m",
                "the same as a joint torque",
            );
        }
        Wave::Sine => {
            let a = (s.torque_t_on + 1.0).min(end);
            m.add(
                "rms_current_error",
                metrics::rms_error(t, i, ir, a, end),
                "A",
                "RMS of i* - i from 1 s after the start",
            );
            m.add(
                "lag",
                metrics::lag(t, i, ir, a, end, 1.0),
                "s",
                "time shift of the reference that best matches the current",
            );
        }
    }
    m.add(
        "rms_current_error_all",
        metrics::rms_error(t, i, ir, s.torque_t_on, end),
        "A",
        "RMS of i* - i after the start",
    );
    m.add(
        "peak_force",
        metrics::peak_abs(t, run.col("force"), 0.0, end),
        "N",
        "largest fingertip force",
    );
    m.add(
        "mean_force",
        metrics::mean_in(t, run.col("force"), s.torque_t_on + 1.0, end),
        "N",
        "mean fingertip force after the start + 1 s",
    );
    run.reference_offset(m, "torque PI");
    m.peaks("", &run.out.trace, end, &[Peak::Voltage]);
    run.out.trace.select(&[
        "t",
        "current_ref",
        "current",
        "voltage",
        "theta_ref",
        "theta",
        "theta_joint",
        "force",
        "alpha",
    ])
}
