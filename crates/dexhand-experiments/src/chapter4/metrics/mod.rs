//! The figures of merit of each scenario, one file per scenario: each reads the run's trace
//! (and the baseline run of the scenarios that compare against one), adds its metrics and
//! returns the trace columns the scenario records.

mod baseline;
mod disturbance;
mod hybrid_force;
mod hybrid_torque;
mod open_loop;
mod position;
mod pwm;
mod sine;
mod speed;

use super::{JointScenario, JointSettings};
use dexhand::control::metrics::{self, StepMetrics};
use dexhand::control::simulation::{SimOutput, SimulationSetup, Trace};
use serde::Serialize;

/// One figure of merit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metric {
    /// Name (snake_case).
    pub name: String,
    /// Value, or `None` when it does not exist (e.g. never settles).
    pub value: Option<f64>,
    /// Unit.
    pub unit: String,
    /// What it is.
    pub description: String,
}

/// What the metrics of a scenario read: its settings and setup, the simulation's output and,
/// for `sampled`, `delay` and `pwm`, the baseline run.
#[derive(Clone, Copy)]
pub(super) struct ScenarioRun<'a> {
    /// The settings the scenario ran with.
    pub settings: &'a JointSettings,
    /// The simulation built from them.
    pub setup: &'a SimulationSetup,
    /// The simulation's output.
    pub out: &'a SimOutput,
    /// The baseline run, for the scenarios that compare against one.
    pub base: Option<&'a SimOutput>,
}

impl<'a> ScenarioRun<'a> {
    /// The column `name` of the run's trace (empty if absent).
    pub fn col(&self, name: &str) -> &'a [f64] {
        col(&self.out.trace, name)
    }

    /// Adds `peak_reference_offset`: the largest offset of the position reference from the
    /// wall angle, which the outer loop `controller` of a hybrid scenario generates.
    pub fn reference_offset(&self, m: &mut Metrics, controller: &str) {
        let s = self.settings;
        let off: Vec<f64> = self
            .col("theta_ref")
            .iter()
            .map(|r| r - s.wall_angle)
            .collect();
        m.add(
            "peak_reference_offset",
            metrics::peak_abs(self.col("t"), &off, 0.0, s.duration),
            "rad",
            &format!("largest position-reference offset from the {controller}"),
        );
    }
}

/// The metrics of `scenario` added to `m`; returns the trace columns the scenario records.
pub(super) fn scenario_metrics(
    scenario: JointScenario,
    run: &ScenarioRun<'_>,
    m: &mut Metrics,
) -> Trace {
    match scenario {
        JointScenario::OpenLoop => open_loop::open_loop(run, m),
        JointScenario::Speed => speed::speed(run, m),
        JointScenario::Position => position::position(run, m),
        JointScenario::Disturbance => disturbance::disturbance(run, m),
        JointScenario::Sine => sine::sine(run, m),
        JointScenario::Sampled => baseline::sampled(run, m),
        JointScenario::Delay => baseline::delay(run, m),
        JointScenario::Pwm => pwm::pwm(run, m),
        JointScenario::HybridForce => hybrid_force::hybrid_force(run, m),
        JointScenario::HybridTorque => hybrid_torque::hybrid_torque(run, m),
    }
}

/// The metrics of one run, in the order they are added.
pub(super) struct Metrics(pub Vec<Metric>);

impl Metrics {
    /// Adds one metric (a non-finite value is `None`).
    pub fn add(&mut self, name: &str, value: Option<f64>, unit: &str, description: &str) {
        self.0.push(Metric {
            name: name.to_string(),
            value: value.filter(|v| v.is_finite()),
            unit: unit.to_string(),
            description: description.to_string(),
        });
    }

    /// Adds the whole-run peaks `peaks` of `tr` over `[0, end]`, in that order, each named
    /// `{prefix}peak_...`.
    pub fn peaks(&mut self, prefix: &str, tr: &Trace, end: f64, peaks: &[Peak]) {
        let t = col(tr, "t");
        for p in peaks {
            let (name, column, unit, description) = p.spec();
            self.add(
                &format!("{prefix}{name}"),
                metrics::peak_abs(t, col(tr, column), 0.0, end),
                unit,
                description,
            );
        }
    }

    /// Adds the step-response metrics of `m` (rise, settling, overshoot, steady-state error),
    /// each named `{prefix}...`, described as `{what}: ...`.
    pub fn step(&mut self, prefix: &str, m: &StepMetrics, unit: &str, what: &str) {
        self.add(
            &format!("{prefix}rise_time"),
            m.rise_time,
            "s",
            &format!("{what}: 10-90 % rise time"),
        );
        self.add(
            &format!("{prefix}settling_time_5pct"),
            m.settling_time_5pct,
            "s",
            &format!("{what}: time from the step to stay within the 5 % band (none: never)"),
        );
        self.add(
            &format!("{prefix}overshoot"),
            m.overshoot_pct,
            "%",
            &format!("{what}: overshoot"),
        );
        self.add(
            &format!("{prefix}steady_state_error"),
            m.steady_state_error,
            unit,
            &format!("{what}: mean reference minus response over the last 10 % of the window"),
        );
    }
}

/// A whole-run peak that several scenarios report.
#[derive(Debug, Clone, Copy)]
pub(super) enum Peak {
    /// `peak_current`, A.
    Current,
    /// `peak_voltage`, V.
    Voltage,
    /// `peak_speed`, rad/s.
    Speed,
}

impl Peak {
    /// The metric's name, the trace column it reads, its unit and description.
    fn spec(self) -> (&'static str, &'static str, &'static str, &'static str) {
        match self {
            Peak::Current => ("peak_current", "current", "A", "largest |current|"),
            Peak::Voltage => ("peak_voltage", "voltage", "V", "largest |voltage|"),
            Peak::Speed => ("peak_speed", "omega", "rad/s", "largest |speed|"),
        }
    }
}

/// The columns every position-step scenario records.
pub(super) const POSITION_COLUMNS: &[&str] = &[
    "t",
    "theta_ref",
    "theta",
    "theta_joint",
    "omega",
    "current_ref",
    "current",
    "voltage",
    "alpha",
];

/// The column `name` of `tr` (empty if absent).
pub(super) fn col<'a>(tr: &'a Trace, name: &str) -> &'a [f64] {
    tr.column(name).unwrap_or(&[])
}

/// The tracking error `r - y`, sample by sample.
pub(super) fn tracking_error(y: &[f64], r: &[f64]) -> Vec<f64> {
    y.iter().zip(r).map(|(y, r)| r - y).collect()
}

/// The mean of `v` (`None` if empty).
pub(super) fn mean_of(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        None
    } else {
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_are_named_by_prefix_and_read_their_own_columns_in_order() {
        let mut tr = Trace::with_columns(&["t"], 3);
        tr.set_column("t", vec![0.0, 0.5, 1.0]);
        tr.set_column("current", vec![0.1, -0.4, 0.2]);
        tr.set_column("voltage", vec![3.0, -1.0, 2.0]);
        tr.set_column("omega", vec![0.0, 7.0, -9.0]);
        let mut m = Metrics(vec![]);
        m.peaks("p_", &tr, 1.0, &[Peak::Voltage, Peak::Speed, Peak::Current]);
        let got: Vec<(&str, Option<f64>, &str)> =
            m.0.iter()
                .map(|x| (x.name.as_str(), x.value, x.unit.as_str()))
                .collect();
        assert_eq!(
            got,
            [
                ("p_peak_voltage", Some(3.0), "V"),
                ("p_peak_speed", Some(9.0), "rad/s"),
                ("p_peak_current", Some(0.4), "A"),
            ]
        );
        // the window ends at `end`
        let mut m = Metrics(vec![]);
        m.peaks("", &tr, 0.6, &[Peak::Speed]);
        assert_eq!(m.0[0].value, Some(7.0));
    }

    #[test]
    fn tracking_error_is_reference_minus_response() {
        assert_eq!(tracking_error(&[1.0, 2.0], &[1.5, 1.0]), [0.5, -1.0]);
    }
}
