//! `dexhand run`: the closed-loop whole-hand scenarios (IK + 20 actuators + contacts).

use anyhow::{Context, Result};
use clap::Args;
use dexhand::ik::IkMethod;
use dexhand::sim::HandActuation;
use dexhand_experiments::closed_loop::ensemble::run_ensemble as run_ensemble_with;
use dexhand_experiments::closed_loop::{
    run_loop_scenario_with_progress, LoopOutput, LoopScenario, LoopScenarioSettings,
};
use dexhand_experiments::report::closed_loop as report;
use dexhand_experiments::settings::apply_overrides;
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
    /// Set one scenario setting, KEY=VALUE (repeatable; applied after the other flags): a
    /// field of the scenario settings, dotted for the loop's (`push_force=3`,
    /// `record_every=5`, `loop_settings.contact_every=1`, `loop_settings.ik_method=dls`,
    /// `loop_settings.contact.stiffness=2000`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run N copies under rounding-level perturbations (run i: the joint-error gain times
    /// 1 + i 1e-12) on all cores and write DIR/NAME/ensemble.json (each run's figures, their
    /// median, min and max) instead of one run's files.
    #[arg(long, value_name = "N")]
    ensemble: Option<usize>,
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
    let settings = apply_overrides(&settings, &args.set)?;
    let model = dexhand::model::builtin::shadow_hand();
    if let Some(n) = args.ensemble {
        let most = dexhand_experiments::closed_loop::ensemble::MAX_RUNS;
        anyhow::ensure!(
            (1..=most).contains(&n),
            "--ensemble {n}: expected 1 to {most} runs"
        );
        anyhow::ensure!(
            !args.realtime,
            "--ensemble runs as fast as possible on every core: it cannot be paced (--realtime)"
        );
        return run_ensemble(&model, kind, &settings, n, &args.out);
    }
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

/// `dexhand run NAME --ensemble N`: the runs on every core, `ensemble.json`, the spread.
fn run_ensemble(
    model: &dexhand::HandModel,
    kind: LoopScenario,
    settings: &LoopScenarioSettings,
    runs: usize,
    out: &Path,
) -> Result<()> {
    let dir = out.join(kind.name());
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("creating the output folder {}", dir.display()))?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let label = kind.name();
    let ensemble = run_ensemble_with(model, kind, settings, runs, threads, &|done, all| {
        eprint!("\r{label} ensemble: {done}/{all} runs");
        let _ = std::io::stderr().flush();
    })
    .with_context(|| format!("ensemble of `{label}`"))?;
    eprintln!();
    let path = dir.join("ensemble.json");
    dexhand_report::write_json(&path, &ensemble)?;
    print!("{}", report::ensemble_summary(&ensemble, &path));
    Ok(())
}

/// Writes the run's files into `dir`: the report's traces, summary and figure, and the
/// viewer's `recording.json`.
pub(crate) fn write_outputs(dir: &Path, out: &LoopOutput, plots: bool) -> Result<()> {
    report::write_outputs(dir, out, plots)?;
    use super::record::{closed_loop_recording, write_recording};
    write_recording(dir, &closed_loop_recording(out))?;
    Ok(())
}

/// The report section of one closed-loop run ([`report::report_section`]).
pub(crate) fn report_section(out: &LoopOutput, rel_dir: &str) -> String {
    report::report_section(out, rel_dir)
}

/// Prints the run's terminal summary ([`report::terminal_summary`]).
pub(crate) fn print_summary(out: &LoopOutput, dir: &Path) {
    print!("{}", report::terminal_summary(out, dir));
}
