//! `dexhand run`: the closed-loop whole-hand scenarios (IK + 20 actuators + contacts).

use anyhow::{Context, Result};
use clap::Args;
use dexhand::ik::IkMethod;
use dexhand::sim::HandActuation;
use dexhand_experiments::closed_loop::{
    run_loop_scenario_with_progress, LoopOutput, LoopScenario, LoopScenarioSettings,
};
use dexhand_report::{write_csv, write_json, Figure, LinePlot, Series};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `dexhand run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario name, or `list`.
    name: String,
    /// Output directory (the run writes DIR/NAME/...).
    #[arg(long, default_value = "out/run")]
    out: PathBuf,
    /// Pace the IK loop against the wall clock (pinned, SCHED_FIFO when permitted, else
    /// nice -20) and report latency and deadline misses.
    #[arg(long)]
    realtime: bool,
    /// Simulated time, s (default: the scenario's).
    #[arg(long)]
    duration: Option<f64>,
    /// IK method (transpose, pinv, dls, dls-values, sdls, reduced-sdls, reduced-sdls-exact,
    /// esdls, esdls-estimate, reduced-esdls).
    #[arg(long, default_value = "reduced-esdls")]
    method: String,
    /// IK iterations per tick.
    #[arg(long, default_value_t = 1)]
    ik_iterations: usize,
    /// IK rate, Hz.
    #[arg(long, default_value_t = 1000.0)]
    ik_rate: f64,
    /// Per-motor actuator parameters (TOML: [default], [motor.NAME], [coupling]).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Do not render the PNG/SVG plots.
    #[arg(long)]
    no_plots: bool,
    /// Normal force per grasping fingertip, N (default 1).
    #[arg(long, allow_negative_numbers = true)]
    grasp_force: Option<f64>,
    /// `knob-turn-closed`: the knob angle to reach, deg (default 40).
    #[arg(long)]
    knob_angle: Option<f64>,
    /// `knob-turn-closed`: the knob turn per stroke before a re-grasp, deg (default 25).
    #[arg(long)]
    stroke_angle: Option<f64>,
}

/// Runs `dexhand run`.
pub fn run(args: RunArgs) -> Result<()> {
    if args.name == "list" {
        for s in LoopScenario::ALL {
            println!("{:<22} {}", s.name(), s.description());
        }
        return Ok(());
    }
    let kind = LoopScenario::from_name(&args.name)?;
    let mut settings = LoopScenarioSettings {
        duration: args.duration,
        realtime: args.realtime,
        ..LoopScenarioSettings::default()
    };
    settings.loop_settings.ik_method = IkMethod::from_name(&args.method).with_context(|| {
        format!(
            "unknown IK method `{}` (known: {})",
            args.method,
            IkMethod::NAMES.join(", ")
        )
    })?;
    if let Some(f) = args.grasp_force {
        settings.grasp_force = f;
    }
    if let Some(a) = args.knob_angle {
        anyhow::ensure!(
            a > 0.0 && a <= 360.0,
            "--knob-angle {a}: expected (0, 360] deg"
        );
        settings.knob_angle = a.to_radians();
    }
    if let Some(a) = args.stroke_angle {
        anyhow::ensure!(
            a > 0.0 && a <= 1.2f64.to_degrees(),
            "--stroke-angle {a}: expected (0, {:.1}] deg",
            1.2f64.to_degrees()
        );
        settings.stroke_angle = a.to_radians();
    }
    settings.loop_settings.ik_iterations = args.ik_iterations;
    settings.loop_settings.ik_rate = args.ik_rate;
    if let Some(p) = &args.params {
        settings.loop_settings.actuation = HandActuation::load(p)?;
    }
    let model = dexhand::model::builtin::shadow_hand();
    let mut last = -1i64;
    let label = kind.name();
    let out = run_loop_scenario_with_progress(&model, kind, &settings, &mut |f| {
        let pct = (f * 100.0) as i64;
        if pct / 5 != last / 5 {
            last = pct;
            eprint!("\r{label}: {pct:3}%");
            let _ = std::io::stderr().flush();
        }
    })
    .with_context(|| format!("scenario `{label}`"))?;
    eprintln!();
    let dir = args.out.join(kind.name());
    write_outputs(&dir, &out, !args.no_plots)?;
    print_summary(&out, &dir);
    Ok(())
}

pub(crate) fn write_outputs(dir: &Path, out: &LoopOutput, plots: bool) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_csv(
        &dir.join("motors.csv"),
        &out.motors.names,
        &out.motors.columns,
    )?;
    write_csv(
        &dir.join("fingertips.csv"),
        &out.tips.names,
        &out.tips.columns,
    )?;
    write_csv(&dir.join("state.csv"), &out.state.names, &out.state.columns)?;
    write_json(&dir.join("summary.json"), &out.summary)?;
    super::record::write_recording(dir, &super::record::closed_loop_recording(out))?;
    if plots {
        figure(out).write_png_svg(&dir.join("closed_loop"))?;
    }
    Ok(())
}

fn series(
    trace: &dexhand::control::Trace,
    col: &str,
    legend: &str,
    dashed: bool,
) -> Option<Series> {
    let t = trace.column("t")?.to_vec();
    let y = trace.column(col)?.to_vec();
    let s = Series::new(legend, t, y);
    Some(if dashed { s.dashed() } else { s })
}

fn panel(title: &str, y_label: &str, series: Vec<Option<Series>>) -> LinePlot {
    LinePlot {
        title: title.to_string(),
        x_label: "t (s)".to_string(),
        y_label: y_label.to_string(),
        series: series.into_iter().flatten().collect(),
    }
}

fn figure(out: &LoopOutput) -> Figure {
    let tips = ["fftip", "mftip", "rftip", "thtip"];
    let mut force = Vec::new();
    let mut error = Vec::new();
    for tip in tips {
        force.push(series(&out.tips, &format!("{tip}_force"), tip, false));
        error.push(series(&out.tips, &format!("{tip}_error"), tip, false));
    }
    force.push(series(&out.tips, "fftip_force_ref", "F* reference", true));
    let mut motors = Vec::new();
    for m in ["FFJ3", "FFJ0", "THJ5"] {
        motors.push(series(
            &out.motors,
            &format!("{m}_ref"),
            &format!("{m} ref"),
            true,
        ));
        motors.push(series(&out.motors, &format!("{m}_joint"), m, false));
    }
    let mut panels = vec![
        panel("fingertip normal force", "force (N)", force),
        panel("fingertip tracking error", "error (m)", error),
        panel("motor references and joint angles", "angle (rad)", motors),
    ];
    if out.summary.knob_angle_asked_rad.is_some() {
        panels.push(panel(
            "knob",
            "angle (rad)",
            vec![series(&out.state, "knob_angle", "knob angle", false)],
        ));
    }
    panels.push(panel(
        "tick latency",
        "latency (s)",
        vec![series(&out.state, "latency", "latency", false)],
    ));
    Figure::new(format!("{} (closed loop)", out.name), panels)
}

/// The report section of one closed-loop run: what it did and its key figures, beside its plot
/// (`rel_dir` relative to the report).
pub(crate) fn report_section(out: &LoopOutput, rel_dir: &str) -> String {
    let s = &out.summary;
    let mut text = format!(
        "\n# The whole hand in one loop (`{}`)\n\n{}: IK `{}` at {} Hz, 20 tendon-driven actuators \
         (fine step {} us), compliant fingertip contacts. ![closed loop]({rel_dir}/closed_loop.png)\n\n\
         | figure | value |\n|---|---|\n",
        s.scenario,
        s.description,
        s.ik_method,
        s.ik_rate_hz,
        s.plant_dt_s * 1e6,
    );
    text.push_str(&format!(
        "| simulated / wall | {:.2} s / {:.2} s ({:.1} x real time) |\n",
        s.simulated_s, s.wall_s, s.real_time_factor
    ));
    text.push_str(&format!(
        "| tick latency median / p99 / max | {:.1} / {:.1} / {:.1} us |\n",
        s.latency.median_s * 1e6,
        s.latency.p99_s * 1e6,
        s.latency.max_s * 1e6
    ));
    text.push_str(&format!(
        "| tip error, free motion rms (max) | {:.2} mm ({:.2} mm) |\n",
        s.tip_error_free_rms_m * 1e3,
        s.tip_error_free_max_m * 1e3
    ));
    if let (Some(mean), Some(max)) = (s.force_mean_abs_error_n, s.force_max_abs_error_n) {
        text.push_str(&format!(
            "| force {:.2} N: mean / max abs error (from t = {:.2} s) | {:.3} / {:.3} N |\n",
            s.force_reference_n,
            s.force_window_start_s.unwrap_or(0.0),
            mean,
            max
        ));
    }
    if let (Some(a), Some(b)) = (s.knob_angle_asked_rad, s.knob_angle_achieved_rad) {
        text.push_str(&format!(
            "| knob asked / achieved | {:.2} / {:.2} deg |\n",
            a.to_degrees(),
            b.to_degrees()
        ));
    }
    text.push_str(&format!(
        "| peak contact force | {:.2} N |\n| max J1 - J2 | {:.1e} rad |\n",
        s.peak_force_n, s.max_coupling_violation_rad
    ));
    text
}

pub(crate) fn print_summary(out: &LoopOutput, dir: &Path) {
    let s = &out.summary;
    println!(
        "{} ({:.2} s simulated in {:.2} s, {:.2}x real time; IK {} at {} Hz, {} it/tick)",
        s.scenario,
        s.simulated_s,
        s.wall_s,
        s.real_time_factor,
        s.ik_method,
        s.ik_rate_hz,
        s.ik_iterations
    );
    println!(
        "  tick latency median {:.1} us, p99 {:.1} us, max {:.1} us; deadline misses {}{}",
        s.latency.median_s * 1e6,
        s.latency.p99_s * 1e6,
        s.latency.max_s * 1e6,
        s.deadline_misses,
        match &s.realtime_scheduling {
            Some(g) => format!(
                ", {} while preempted by another task (paced; {})",
                s.deadline_misses_preempted,
                g.describe()
            ),
            None => " (not paced: use --realtime)".to_string(),
        }
    );
    println!(
        "  tip error: free-motion rms {:.2} mm (max {:.2} mm), whole run rms {:.2} mm",
        s.tip_error_free_rms_m * 1e3,
        s.tip_error_free_max_m * 1e3,
        s.tip_error_rms_m * 1e3
    );
    if let (Some(mean), Some(max)) = (s.force_mean_abs_error_n, s.force_max_abs_error_n) {
        println!(
            "  force {:.2} N: mean |F - F*| {:.3} N, max {:.3} N (from t = {:.2} s)",
            s.force_reference_n,
            mean,
            max,
            s.force_window_start_s.unwrap_or(0.0)
        );
    }
    if let (Some(a), Some(b)) = (s.knob_angle_asked_rad, s.knob_angle_achieved_rad) {
        println!(
            "  knob: asked {:.2} deg, achieved {:.2} deg ({} strokes)",
            a.to_degrees(),
            b.to_degrees(),
            s.knob_strokes.unwrap_or(0)
        );
    }
    println!(
        "  max J1 - J2 {:.2e} rad; peak force {:.2} N; wrote {}",
        s.max_coupling_violation_rad,
        s.peak_force_n,
        dir.display()
    );
}
