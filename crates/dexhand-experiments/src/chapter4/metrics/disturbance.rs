//! Metrics of `disturbance` (Fig. 4.31): the position held against a load torque that is a
//! multiple of the peak friction.

use super::{tracking_error, Metrics, Peak, ScenarioRun, POSITION_COLUMNS};
use dexhand::control::metrics;
use dexhand::control::simulation::Trace;

/// The figures of merit of `disturbance`; returns the trace columns it records.
pub(super) fn disturbance(run: &ScenarioRun<'_>, m: &mut Metrics) -> Trace {
    let s = run.settings;
    let t = run.col("t");
    let end = s.duration;
    let act = run.setup.actuator;
    let amp = s.disturbance_factor * s.peak_friction();
    m.add(
        "peak_friction",
        Some(s.peak_friction()),
        "N m",
        "largest load-side friction over the step range",
    );
    m.add(
        "disturbance_torque",
        Some(amp),
        "N m",
        "load torque amplitude",
    );
    m.add(
        "stall_torque",
        Some(act.n_eta() * act.motor.torque_constant * s.u_max / act.motor.resistance),
        "N m",
        "N eta Kt u_max / Ra",
    );
    let sm = metrics::step_metrics(
        t,
        run.col("theta"),
        s.t_step,
        s.dist_t_on,
        s.theta_from,
        s.theta_to,
    );
    m.step("", &sm, "rad", "step before the disturbance");
    let err = tracking_error(run.col("theta"), run.col("theta_ref"));
    let tail = (s.dist_t_off + s.dist_ramp + 0.3).min(end);
    m.add(
        "max_deviation_disturbed",
        metrics::peak_abs(t, &err, s.dist_t_on, tail),
        "rad",
        "largest |th* - th| from the load onset to 0.3 s after its removal",
    );
    m.add(
        "mean_error_under_load",
        metrics::mean_in(t, &err, s.dist_t_on + s.dist_ramp + 0.3, s.dist_t_off),
        "rad",
        "mean th* - th while the load is held (after 0.3 s)",
    );
    m.add(
        "final_error",
        metrics::mean_in(t, &err, end - 0.2, end),
        "rad",
        "mean th* - th over the last 0.2 s",
    );
    m.peaks("", &run.out.trace, end, &[Peak::Current, Peak::Voltage]);
    run.out.trace.select(POSITION_COLUMNS)
}
