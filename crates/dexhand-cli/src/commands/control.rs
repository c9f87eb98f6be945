//! `dexhand control`: the chapter-4 scenarios (list, run, run all + report).

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use dexhand_experiments::chapter4::{run_joint_scenario_with_progress, KEYS};
use dexhand_experiments::chapter4::{JointResult, JointScenario, JointSettings};
use dexhand_report::{write_csv, write_json, write_text, Figure, LinePlot, Series};
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `dexhand control`.
#[derive(Debug, Args)]
pub struct ControlArgs {
    #[command(subcommand)]
    command: ControlCommand,
}

#[derive(Debug, Subcommand)]
enum ControlCommand {
    /// List the scenarios with a one-line description.
    List,
    /// List the settings accepted by `--set`, with units and ranges.
    Keys,
    /// Run a scenario (or `all`), writing DIR/NAME/{trace.csv, summary.json, trace.png, trace.svg}.
    Run {
        /// JointScenario name, or `all` (also runs the variants of the thesis figures and writes
        /// DIR/control_report.md).
        name: String,
        /// Output directory.
        #[arg(long, default_value = "out/control")]
        out: PathBuf,
        /// Override a setting, KEY=VALUE (repeatable; see `dexhand control keys`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Do not render the PNG/SVG plots.
        #[arg(long)]
        no_plots: bool,
    },
}

/// Runs `dexhand control`.
pub fn run(args: ControlArgs) -> Result<()> {
    match args.command {
        ControlCommand::List => {
            for s in JointScenario::ALL {
                println!("{:<14} {}", s.name(), s.description());
            }
            println!(
                "{:<14} every scenario above plus the thesis variants, and control_report.md",
                "all"
            );
            Ok(())
        }
        ControlCommand::Keys => {
            for (k, d) in KEYS {
                println!("{k:<20} {d}");
            }
            Ok(())
        }
        ControlCommand::Run {
            name,
            out,
            set,
            no_plots,
        } => {
            if name == "all" {
                run_all(&out, &set, !no_plots)
            } else {
                let scenario = JointScenario::from_name(&name)?;
                let job = Job {
                    scenario,
                    dir: scenario.name().to_string(),
                    overrides: set.clone(),
                };
                let done = job.run(&out, !no_plots, true)?;
                print_summary(&done);
                Ok(())
            }
        }
    }
}

/// One scenario run with its overrides and output folder name.
struct Job {
    scenario: JointScenario,
    dir: String,
    overrides: Vec<String>,
}

struct Done {
    job_dir: String,
    result: JointResult,
    wall: f64,
}

impl Job {
    fn settings(&self) -> Result<JointSettings> {
        let mut s = self.scenario.default_settings();
        s.apply_overrides(&self.overrides)
            .with_context(|| format!("scenario `{}`", self.scenario.name()))?;
        Ok(s)
    }

    fn run(&self, out: &Path, plots: bool, show_progress: bool) -> Result<Done> {
        let settings = self.settings()?;
        let start = Instant::now();
        let mut last = -1i64;
        let label = self.dir.clone();
        let result = run_joint_scenario_with_progress(self.scenario, &settings, &mut |f| {
            if show_progress {
                let pct = (f * 100.0) as i64;
                if pct / 5 != last / 5 {
                    last = pct;
                    eprint!("\r{label}: {pct:3}%");
                    let _ = std::io::stderr().flush();
                }
            }
        })
        .with_context(|| format!("scenario `{}`", self.dir))?;
        if show_progress {
            eprintln!();
        }
        let wall = start.elapsed().as_secs_f64();
        let dir = out.join(&self.dir);
        write_outputs(&dir, &result, wall, plots)?;
        Ok(Done {
            job_dir: self.dir.clone(),
            result,
            wall,
        })
    }
}

pub(crate) fn write_outputs(dir: &Path, r: &JointResult, wall: f64, plots: bool) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_csv(&dir.join("trace.csv"), &r.trace.names, &r.trace.columns)?;
    let mut metrics = Map::new();
    let mut units = Map::new();
    let mut descriptions = Map::new();
    for m in &r.metrics {
        metrics.insert(m.name.clone(), m.value.map_or(Value::Null, |v| json!(v)));
        units.insert(m.name.clone(), json!(m.unit));
        descriptions.insert(m.name.clone(), json!(m.description));
    }
    let summary = json!({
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
    });
    write_json(&dir.join("summary.json"), &summary)?;
    let title = dir
        .file_name()
        .map_or_else(|| r.scenario.clone(), |f| f.to_string_lossy().into_owned());
    super::record::write_recording(dir, &super::record::control_recording(&title, r))?;
    if plots {
        figure(r).write_png_svg(&dir.join("trace"))?;
    }
    Ok(())
}

/// A panel: y label and `(column, legend, dashed)` entries.
type PanelSpec = (&'static str, &'static [(&'static str, &'static str, bool)]);

fn figure(r: &JointResult) -> Figure {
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

fn fmt(v: Option<f64>) -> String {
    match v {
        None => "n/a".into(),
        Some(0.0) => "0".into(),
        Some(x) if x.abs() >= 1e4 || x.abs() < 1e-3 => format!("{x:.3e}"),
        Some(x) => format!("{x:.4}"),
    }
}

fn print_summary(d: &Done) {
    let r = &d.result;
    println!(
        "{} ({:.2} s simulated in {:.2} s, {:.0}x real time)",
        d.job_dir,
        r.simulated_time,
        d.wall,
        r.simulated_time / d.wall.max(1e-9)
    );
    for m in &r.metrics {
        println!("  {:<36} {:>12} {}", m.name, fmt(m.value), m.unit);
    }
}

/// JointScenario variants of the thesis figures run by `all`, besides the defaults.
fn variants() -> Vec<(JointScenario, Vec<&'static str>)> {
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

/// Runs every scenario and the thesis variants in parallel and writes `out/control_report.md`.
pub fn run_all(out: &Path, set: &[String], plots: bool) -> Result<()> {
    let mut jobs: Vec<Job> = JointScenario::ALL
        .into_iter()
        .map(|s| Job {
            scenario: s,
            dir: s.name().to_string(),
            overrides: set.to_vec(),
        })
        .collect();
    for (s, ov) in variants() {
        let dir = format!("{}_{}", s.name(), ov.join("_").replace('=', ""));
        let mut overrides: Vec<String> = set.to_vec();
        overrides.extend(ov.iter().map(|o| o.to_string()));
        jobs.push(Job {
            scenario: s,
            dir,
            overrides,
        });
    }
    // validate every job's settings before spending time
    for j in &jobs {
        j.settings()?;
    }
    let total = jobs.len();
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let start = Instant::now();
    let results: Vec<Result<Done>> = jobs
        .par_iter()
        .map(|j| {
            let r = j.run(out, plots, false);
            let n = counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            eprintln!(
                "[{n}/{total}] {} done ({:.1} s elapsed)",
                j.dir,
                start.elapsed().as_secs_f64()
            );
            r
        })
        .collect();
    let mut done = vec![];
    for r in results {
        done.push(r?);
    }
    for d in &done {
        print_summary(d);
    }
    let report = report_markdown(&done);
    let path = out.join("control_report.md");
    write_text(&path, &report)?;
    println!("report: {}", path.display());
    if done.is_empty() {
        bail!("no scenario ran");
    }
    Ok(())
}

fn get<'a>(done: &'a [Done], dir: &str) -> Option<&'a JointResult> {
    done.iter().find(|d| d.job_dir == dir).map(|d| &d.result)
}

fn m(done: &[Done], dir: &str, metric: &str) -> Option<f64> {
    get(done, dir).and_then(|r| r.metric(metric))
}

fn verdict(ok: Option<bool>) -> &'static str {
    match ok {
        Some(true) => "holds in the model",
        Some(false) => "does **not** hold in the model",
        None => "cannot be decided (a metric is missing)",
    }
}

fn increasing(v: &[Option<f64>]) -> Option<bool> {
    let v: Option<Vec<f64>> = v.iter().copied().collect();
    v.map(|v| v.windows(2).all(|w| w[1] > w[0]))
}

fn table(done: &[Done], rows: &[(&str, &str)], cols: &[(&str, &str)]) -> String {
    let mut s = String::from("| run |");
    for (_, h) in cols {
        s.push_str(&format!(" {h} |"));
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(cols.len()));
    s.push('\n');
    for (dir, label) in rows {
        s.push_str(&format!("| {label} (`{dir}`) |"));
        for (metric, _) in cols {
            s.push_str(&format!(" {} |", fmt(m(done, dir, metric))));
        }
        s.push('\n');
    }
    s
}

/// The chapter-4 section of the report: the thesis's claims beside the measured figures.
fn report_markdown(done: &[Done]) -> String {
    let mut r = String::new();
    r.push_str(
        "# Chapter 4: tendon-driven joint control, thesis claims against the dexhand model\n\n",
    );
    r.push_str(
        "Generated by `dexhand control run all`. Every number below is measured from the \
         simulations in this folder (one sub-folder per run, with `trace.csv`, `summary.json` and \
         `trace.png`). The model follows `shared/DESIGN.md` section 3 (stable current law, gear \
         ratio in Eq. 4.37, Table 4.1 in mN m on the motor side, 0.03 rad backlash, Karnopp \
         sticking). Angles are gearbox angles in rad. Where the model disagrees with a claim, the \
         table says so: it reports what the equations do, not what the figure shows.\n\n",
    );
    r.push_str("| run | simulated (s) | wall (s) | real-time factor |\n|---|---|---|---|\n");
    for d in done {
        r.push_str(&format!(
            "| `{}` | {:.2} | {:.2} | {:.0} |\n",
            d.job_dir,
            d.result.simulated_time,
            d.wall,
            d.result.simulated_time / d.wall.max(1e-9)
        ));
    }

    // open loop
    r.push_str("\n## Open loop (Fig. 4.14)\n\n");
    r.push_str("> Thesis: \"At each change in the input, the speed response starts with high value (backlash phenomenon) and afterwards it decreases and becomes stable.\"\n\n");
    r.push_str(&table(
        done,
        &[("open-loop", "+-5 V square")],
        &[
            ("peak_speed", "peak speed (rad/s)"),
            ("steady_speed_positive", "steady speed + (rad/s)"),
            ("steady_speed_negative", "steady speed - (rad/s)"),
            ("no_load_speed", "no-load speed (rad/s)"),
            (
                "backlash_time_per_half_period",
                "play crossing per half period (s)",
            ),
        ],
    ));
    let peak = m(done, "open-loop", "peak_speed");
    let steady = m(done, "open-loop", "steady_speed_positive");
    r.push_str(&format!(
        "\nSpeed peak above the loaded steady speed after each reversal: {}.\n",
        verdict(peak.zip(steady).map(|(p, s)| p > s.abs()))
    ));

    // speed
    r.push_str("\n## Speed/current SMC (Fig. 4.25-4.27)\n\n");
    r.push_str("> Thesis: \"A high value of gamma leads to quite smooth speed and less shattering effect, whereas the reaching rate has been relatively increased (Fig. 4.25). Moreover, the speed and the current response exhibit a steady state error. On the other hand, the increasing of xi leads to a considerable reduction in the reaching rate but strongest shattering effect has been arisen (Fig. 4.26). [...] the better results are obtained for xi = 5 and gamma = 20.\"\n\n");
    let speed_rows = [
        ("speed_xi5_gamma100", "xi = 5, gamma = 100 (Fig. 4.25)"),
        ("speed_xi20_gamma20", "xi = 20, gamma = 20 (Fig. 4.26)"),
        ("speed", "xi = 5, gamma = 20 (Fig. 4.27)"),
    ];
    r.push_str(&table(
        done,
        &speed_rows,
        &[
            ("rise_time", "rise (s)"),
            ("settling_time_5pct", "5 % band (s)"),
            ("steady_state_error", "|ss error| (rad/s)"),
            ("chatter_current_rms", "chatter i RMS (A)"),
            ("chatter_voltage_rms", "chatter u RMS (V)"),
        ],
    ));
    let ch = |d: &str| m(done, d, "chatter_current_rms");
    r.push_str(&format!(
        "\n- \"larger xi chatters more\" (xi 5 -> 20 at gamma = 20): {}.\n",
        verdict(
            ch("speed")
                .zip(ch("speed_xi20_gamma20"))
                .map(|(a, b)| b > a)
        )
    ));
    r.push_str(&format!(
        "- \"larger gamma chatters less\" (gamma 20 -> 100 at xi = 5): {}.\n",
        verdict(
            ch("speed")
                .zip(ch("speed_xi5_gamma100"))
                .map(|(a, b)| b < a)
        )
    ));
    let sse = |d: &str| m(done, d, "steady_state_error");
    r.push_str(&format!(
        "- steady-state speed error present (> 1 % of 5 rad/s) at the default gains: {}.\n",
        verdict(sse("speed").map(|e| e > 0.05))
    ));
    r.push_str("\nNote: with the corrected law the current obeys `di/dt = xi sgn(s_i) + gamma s_i` while the voltage is not saturated; the speed-loop error comes from the friction: `i*` has the magnitude `(|b2 T_l_hat| + c|s|)/b1` times `tanh(s)`, which balances the friction only at a finite `s`.\n");

    // position
    r.push_str("\n## Position/speed/current SMC (Fig. 4.28-4.30)\n\n");
    r.push_str("> Thesis: \"for the small values of lambda, the actual position reaches the reference in relatively long time, but smooth trajectories are generated. However, when lambda is larger, the reaching time is small and leads to high frequency chattering. The suitable value lambda = 30 gives a good trade-off between the reaching rate and the chattering effect.\"\n\n");
    let pos_rows = [
        ("position_lambda8", "lambda = 8 (Fig. 4.28)"),
        ("position", "lambda = 30 (Fig. 4.29)"),
        ("position_lambda80", "lambda = 80 (Fig. 4.30)"),
        ("position_lawsign", "lambda = 30, sign() instead of tanh()"),
    ];
    r.push_str(&table(
        done,
        &pos_rows,
        &[
            ("rise_time", "rise (s)"),
            ("settling_time_5pct", "5 % band (s)"),
            ("overshoot", "overshoot (%)"),
            ("steady_state_error", "ss error (rad)"),
            (
                "chatter_current_rms_after_step",
                "chatter i RMS after step (A)",
            ),
            ("chatter_current_rms", "chatter i RMS hold (A)"),
            ("theta_peak_to_peak_hold", "hold p-p (rad)"),
        ],
    ));
    let lam = ["position_lambda8", "position", "position_lambda80"];
    let reach: Vec<Option<f64>> = lam.iter().map(|d| m(done, d, "rise_time")).collect();
    let reach_neg: Vec<Option<f64>> = reach.iter().map(|v| v.map(|x| -x)).collect();
    let chat: Vec<Option<f64>> = lam
        .iter()
        .map(|d| m(done, d, "chatter_current_rms_after_step"))
        .collect();
    r.push_str(&format!(
        "\n- reaching time (10-90 % rise) falls with lambda: {}.\n",
        verdict(increasing(&reach_neg))
    ));
    r.push_str(&format!(
        "- chattering (current, after the step) rises with lambda: {}.\n",
        verdict(increasing(&chat))
    ));
    let smooth = m(done, "position_lambda8", "overshoot").zip(m(
        done,
        "position_lambda8",
        "steady_state_error",
    ));
    if let Some((o, e)) = smooth {
        r.push_str(&format!(
            "- lambda = 8 is smooth (overshoot {o:.2} %) but stops {e:.4} rad short of the reference: \
             the friction band of the position loop shrinks as 1/lambda.\n"
        ));
    }

    // disturbance
    r.push_str("\n## Robustness to a load torque (Fig. 4.31)\n\n");
    r.push_str("> Thesis: the disturbance reaches \"500% of the maximum value of the resistive load dominated by the friction effect\"; \"the overall performance are extremely high in terms of robustness, accuracy and time response in spite of large perturbations\".\n\n");
    r.push_str(&table(
        done,
        &[("disturbance", "5 x peak friction")],
        &[
            ("peak_friction", "peak friction (N m)"),
            ("disturbance_torque", "load (N m)"),
            ("stall_torque", "stall (N m)"),
            ("max_deviation_disturbed", "max deviation (rad)"),
            ("mean_error_under_load", "error under load (rad)"),
            ("final_error", "final error (rad)"),
            ("peak_voltage", "peak u (V)"),
        ],
    ));

    // sine
    r.push_str("\n## Sine tracking (Fig. 4.36)\n\n");
    r.push_str("> Thesis (experiment, 20 ms sampling, w* = 0): \"the proposed controller reacts instantaneously with high accuracy\".\n\n");
    r.push_str(&table(
        done,
        &[
            ("sine", "w* = 0"),
            ("sine_feedforwardtrue", "w* = dtheta*/dt"),
        ],
        &[
            ("rms_error", "RMS error (rad)"),
            ("max_error", "max error (rad)"),
            ("lag", "lag (s)"),
            ("peak_voltage", "peak u (V)"),
        ],
    ));

    // sampling, delay, pwm
    r.push_str("\n## Sampling, delay and PWM (sec. 4.4.1, 4.4.3, Eq. 4.50-4.51)\n\n");
    r.push_str("> Thesis: \"The simulation results are quite satisfactory despite the fact that the control is sampled twice\" (conclusion); \"the experimental implementation of the SMC with delay leads to oscillating responses\"; the real-time system \"has a delay of almost 250ms to reach the desired position\" (Fig. 4.35); the 40 kHz PWM is \"significantly higher than the switching frequency of the control law\".\n\n");
    r.push_str(&table(
        done,
        &[
            ("position", "continuous"),
            ("sampled", "outer loop ZOH 20 ms"),
            ("sampled_sample_inner0.02", "both loops ZOH 20 ms"),
            ("delay", "0.4 s delay, exact"),
            ("delay_delay_modelpade", "0.4 s delay, Pade"),
        ],
        &[
            ("rise_time", "rise (s)"),
            ("settling_time_5pct", "5 % band (s)"),
            ("overshoot", "overshoot (%)"),
            ("steady_state_error", "ss error (rad)"),
            ("theta_peak_to_peak_hold", "hold p-p (rad)"),
        ],
    ));
    r.push('\n');
    r.push_str(&table(
        done,
        &[("pwm", "40 kHz switched vs averaged")],
        &[
            ("switched_rise_time", "rise switched (s)"),
            ("averaged_rise_time", "rise averaged (s)"),
            ("switched_settling_time_5pct", "5 % switched (s)"),
            ("averaged_settling_time_5pct", "5 % averaged (s)"),
            ("max_theta_difference", "max |dtheta| (rad)"),
            ("current_difference_rms", "current difference RMS (A)"),
        ],
    ));

    // hybrid
    r.push_str("\n## Hybrid position/speed/force control (Fig. 4.41-4.42)\n\n");
    r.push_str("> Thesis (experiment): the derivative gain \"leads to a small overshoot in the force response, but after the response converges quickly to the target\"; \"at each new force reference, there is a peak in position reference generated by the force controller\"; for the sine \"the real force follows with tracking errors relatively small\". The thesis could not simulate force; dexhand's wall (k = 1000 N/m, d = 0.5 N s/m, L = 0.096 m) is a DESIGN.md choice.\n\n");
    r.push_str(&table(
        done,
        &[("hybrid-force", "0 -> 1 -> 0.6 N")],
        &[
            ("high_rise_time", "rise 1 N (s)"),
            ("high_settling_time_5pct", "5 % band 1 N (s)"),
            ("high_overshoot", "overshoot 1 N (%)"),
            ("high_mean_abs_error", "error 1 N (N)"),
            ("low_settling_time_5pct", "5 % band 0.6 N (s)"),
            ("low_mean_abs_error", "error 0.6 N (N)"),
            ("peak_reference_offset", "peak offset (rad)"),
        ],
    ));
    r.push('\n');
    r.push_str(&table(
        done,
        &[("hybrid-force_force_wavesine", "0.8 + 0.3 sin(2 pi 0.1 t) N")],
        &[
            ("rms_error", "RMS error (N)"),
            ("max_error", "max error (N)"),
            ("lag", "lag (s)"),
        ],
    ));
    r.push_str("\n## Hybrid position/speed/torque control (Fig. 4.44-4.45)\n\n");
    r.push_str("> Thesis (experiment): \"the current response tracks the reference in relatively small time, without overshoot and with small tracking errors. In position response, the reference generated by the torque controller can not be reached\"; for the sine, \"tracking with high accuracy and no delay\".\n\n");
    r.push_str(&table(
        done,
        &[
            ("hybrid-torque", "0.10 / 0.06 N m square"),
            (
                "hybrid-torque_torque_wavesine",
                "0.08 + 0.02 sin(2 pi 0.5 t) N m",
            ),
        ],
        &[
            ("first_rise_time", "rise (s)"),
            ("first_overshoot", "overshoot (%)"),
            ("mean_level_torque_error", "level error (N m)"),
            ("rms_current_error_all", "RMS current error (A)"),
            ("lag", "lag (s)"),
            ("mean_force", "mean force (N)"),
        ],
    ));
    r
}
