//! Metrics of `hybrid-torque` (Fig. 4.44-4.45): the current (joint torque) levels or sine
//! against the wall and the position-reference offset the torque PI generates.

use super::{col, mean_of, Metrics, ScenarioRun};
use crate::chapter4::Wave;
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `hybrid-torque`; returns the trace columns it records.
pub(super) fn hybrid_torque(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let out = run.out;
    let tr = &out.trace;
    let t = col(tr, "t");
    let end = s.duration;
    let act = run.setup.actuator;
    let i = col(tr, "current");
    let ir = col(tr, "current_ref");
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
            let err: Vec<f64> = i.iter().zip(ir).map(|(y, r)| r - y).collect();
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
        metrics::peak_abs(t, col(tr, "force"), 0.0, end),
        "N",
        "largest fingertip force",
    );
    m.add(
        "mean_force",
        metrics::mean_in(t, col(tr, "force"), s.torque_t_on + 1.0, end),
        "N",
        "mean fingertip force after the start + 1 s",
    );
    let off: Vec<f64> = col(tr, "theta_ref")
        .iter()
        .map(|r| r - s.wall_angle)
        .collect();
    m.add(
        "peak_reference_offset",
        metrics::peak_abs(t, &off, 0.0, end),
        "rad",
        "largest position-reference offset from the torque PI",
    );
    m.add(
        "peak_voltage",
        metrics::peak_abs(t, col(tr, "voltage"), 0.0, end),
        "V",
        "largest |voltage|",
    );
    tr.select(&[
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
