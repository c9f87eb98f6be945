//! Report files of the chapter-4 runs: each run's `trace.csv`, `summary.json` and
//! `trace.png`/`trace.svg`, the console summary, and `control_report.md` ([`report_markdown`])
//! over the runs of `dexhand control run all` ([`report_jobs`]).

mod markdown;

pub use markdown::report_markdown;

use crate::chapter4::{JointError, JointResult, JointScenario, JointSettings};
use dexhand_report::{write_csv, write_json, Figure, LinePlot, ReportError, Series};
use serde_json::{json, Map, Value};
use std::path::Path;

/// One run to do: a scenario, the `KEY=VALUE` overrides of its defaults, and the folder
/// (under the output directory) it writes to.
#[derive(Debug, Clone, PartialEq)]
pub struct JointJob {
    /// The scenario.
    pub scenario: JointScenario,
    /// The output folder's name (the report finds the run by it).
    pub dir: String,
    /// `KEY=VALUE` overrides, applied in order.
    pub overrides: Vec<String>,
}

impl JointJob {
    /// The scenario's defaults with the TOML settings file `file` (if any), then the
    /// overrides, applied.
    pub fn settings(&self, file: Option<&Path>) -> Result<JointSettings, JointError> {
        let mut s = self.scenario.default_settings();
        if let Some(file) = file {
            s.load_file(file)?;
        }
        s.apply_overrides(&self.overrides)?;
        Ok(s)
    }
}

/// A finished run: its folder, result and wall-clock time.
#[derive(Debug, Clone)]
pub struct JointRun {
    /// The output folder's name.
    pub dir: String,
    /// The result.
    pub result: JointResult,
    /// Wall-clock time of the run, s.
    pub wall: f64,
}

/// The variants of the thesis figures that `all` runs besides the defaults: the scenario and
/// its overrides.
pub fn variants() -> Vec<(JointScenario, Vec<&'static str>)> {
    vec![
        (JointScenario::Speed, vec!["xi=5", "gamma=100"]),
        (JointScenario::Speed, vec!["xi=20", "gamma=20"]),
        (JointScenario::Position, vec!["lambda=8"]),
        (JointScenario::Position, vec!["lambda=80"]),
        (JointScenario::Position, vec!["law=sign"]),
        (JointScenario::Sine, vec!["feedforward=true"]),
        (JointScenario::Sampled, vec!["sample_inner=0.02"]),
        (JointScenario::Delay, vec!["delay_model=pade"]),
        (JointScenario::HybridForce, vec!["force_wave=sine"]),
        (JointScenario::HybridTorque, vec!["torque_wave=sine"]),
    ]
}

/// Every run of `dexhand control run all`, in report order: each scenario with `set`, then the
/// [`variants`] (folder `NAME_KEYVALUE_...`) with `set` and their own overrides.
pub fn report_jobs(set: &[String]) -> Vec<JointJob> {
    let mut jobs: Vec<JointJob> = JointScenario::ALL
        .into_iter()
        .map(|s| JointJob {
            scenario: s,
            dir: s.name().to_string(),
            overrides: set.to_vec(),
        })
        .collect();
    for (s, ov) in variants() {
        let dir = format!("{}_{}", s.name(), ov.join("_").replace('=', ""));
        let mut overrides: Vec<String> = set.to_vec();
        overrides.extend(ov.iter().map(|o| o.to_string()));
        jobs.push(JointJob {
            scenario: s,
            dir,
            overrides,
        });
    }
    jobs
}

/// Writes `dir/trace.csv`, `dir/summary.json` and, with `plots`, `dir/trace.png` and
/// `dir/trace.svg`; `wall` is the run's wall-clock time, s.
pub fn write_outputs(
    dir: &Path,
    r: &JointResult,
    wall: f64,
    plots: bool,
) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    write_csv(&dir.join("trace.csv"), &r.trace.names, &r.trace.columns)?;
    write_json(&dir.join("summary.json"), &summary_json(r, wall))?;
    if plots {
        figure(r).write_png_svg(&dir.join("trace"))?;
    }
    Ok(())
}

/// The content of `summary.json`: the scenario, its settings, the metrics with their units and
/// descriptions, and the run's cost.
pub fn summary_json(r: &JointResult, wall: f64) -> Value {
    let mut metrics = Map::new();
    let mut units = Map::new();
    let mut descriptions = Map::new();
    for m in &r.metrics {
        metrics.insert(m.name.clone(), m.value.map_or(Value::Null, |v| json!(v)));
        units.insert(m.name.clone(), json!(m.unit));
        descriptions.insert(m.name.clone(), json!(m.description));
    }
    json!({
        "scenario": r.scenario,
        "description": r.description,
        "settings": r.settings,
        "metrics": metrics,
        "metric_units": units,
        "metric_descriptions": descriptions,
        "steps": r.steps,
        "simulated_time_s": r.simulated_time,
        "wall_time_s": wall,
        "real_time_factor": if wall > 0.0 { r.simulated_time / wall } else { 0.0 },
    })
}

/// A panel: y label and `(column, legend, dashed)` entries.
type PanelSpec = (&'static str, &'static [(&'static str, &'static str, bool)]);

/// The figure of a run: one panel per quantity the trace records (force, angle, speed,
/// current, voltage), references dashed.
pub fn figure(r: &JointResult) -> Figure {
    let tr = &r.trace;
    let t = tr.column("t").unwrap_or(&[]).to_vec();
    let groups: [PanelSpec; 5] = [
        (
            "force (N)",
            &[
                ("force_ref", "F* reference", true),
                ("force", "F fingertip", false),
            ],
        ),
        (
            "angle (rad)",
            &[
                ("theta_ref", "theta* reference", true),
                ("theta", "theta gearbox", false),
                ("theta_joint", "joint angle", false),
                ("theta_averaged", "theta, averaged PWM", false),
            ],
        ),
        (
            "speed (rad/s)",
            &[
                ("omega_ref", "w* reference", true),
                ("omega", "w gearbox", false),
            ],
        ),
        (
            "current (A)",
            &[
                ("current_ref", "i* reference", true),
                ("current", "i motor", false),
                ("current_averaged", "i, averaged PWM", false),
            ],
        ),
        ("voltage (V)", &[("voltage", "u command", false)]),
    ];
    let mut panels = vec![];
    for (label, cols) in groups {
        let series: Vec<Series> = cols
            .iter()
            .filter_map(|(c, name, dashed)| {
                tr.column(c).map(|y| Series {
                    name: name.to_string(),
                    x: t.clone(),
                    y: y.to_vec(),
                    dashed: *dashed,
                })
            })
            .collect();
        if !series.is_empty() {
            panels.push(LinePlot {
                title: String::new(),
                x_label: "t (s)".into(),
                y_label: label.into(),
                series,
            });
        }
    }
    Figure::new(format!("{}: {}", r.scenario, r.description), panels)
}

/// A metric's value as the summary and the report print it (`n/a` when it does not exist).
pub fn format_value(v: Option<f64>) -> String {
    match v {
        None => "n/a".into(),
        Some(0.0) => "0".into(),
        Some(x) if x.abs() >= 1e4 || x.abs() < 1e-3 => format!("{x:.3e}"),
        Some(x) => format!("{x:.4}"),
    }
}

/// The console summary of a run: a line with its cost, then one line per metric.
pub fn summary_text(run: &JointRun) -> String {
    let r = &run.result;
    let mut s = format!(
        "{} ({:.2} s simulated in {:.2} s, {:.0}x real time)\n",
        run.dir,
        r.simulated_time,
        run.wall,
        r.simulated_time / run.wall.max(1e-9)
    );
    for m in &r.metrics {
        s.push_str(&format!(
            "  {:<36} {:>12} {}\n",
            m.name,
            format_value(m.value),
            m.unit
        ));
    }
    s
}
