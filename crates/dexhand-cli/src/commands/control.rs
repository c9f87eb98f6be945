//! `dexhand control`: the chapter-4 scenarios (list, run, run all + report). The runs and the
//! report files are `dexhand_experiments::{chapter4, report::chapter4}`; this file parses the
//! arguments, shows the progress and writes the recordings.

use super::print_listing;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use dexhand_experiments::chapter4::{run_joint_scenario_with_progress, KEYS};
use dexhand_experiments::chapter4::{JointResult, JointScenario, JointSettings};
use dexhand_experiments::report::chapter4::{self as report, JointJob, JointRun};
use dexhand_report::write_text;
use rayon::prelude::*;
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
        /// A TOML file of settings (`KEY = VALUE` lines, the keys of `dexhand control keys`,
        /// e.g. `lambda = 8.0`, `law = "sign"`), applied to each scenario's defaults before
        /// `--set`.
        #[arg(long, value_name = "FILE.toml")]
        settings: Option<PathBuf>,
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
            let all = "every scenario above plus the thesis variants, and control_report.md";
            let scenarios = JointScenario::ALL.map(|s| (s.name(), s.description()));
            print_listing(14, scenarios.into_iter().chain([("all", all)]));
            Ok(())
        }
        ControlCommand::Keys => {
            print_listing(20, KEYS.iter().copied());
            Ok(())
        }
        ControlCommand::Run {
            name,
            out,
            settings,
            set,
            no_plots,
        } => {
            let file = settings.as_deref();
            if name == "all" {
                run_all_with(&out, file, &set, !no_plots)
            } else {
                let scenario = JointScenario::from_name(&name)?;
                let job = JointJob {
                    scenario,
                    dir: scenario.name().to_string(),
                    overrides: set.clone(),
                };
                let done = run_job(&job, file, &out, !no_plots, true)?;
                print!("{}", report::summary_text(&done));
                Ok(())
            }
        }
    }
}

/// The settings of `job` (defaults, the settings file, the overrides).
fn job_settings(job: &JointJob, file: Option<&Path>) -> Result<JointSettings> {
    job.settings(file)
        .with_context(|| format!("scenario `{}`", job.scenario.name()))
}

/// Runs `job`, optionally showing its progress, and writes its files under `out`.
fn run_job(
    job: &JointJob,
    file: Option<&Path>,
    out: &Path,
    plots: bool,
    show_progress: bool,
) -> Result<JointRun> {
    let settings = job_settings(job, file)?;
    let start = Instant::now();
    let mut last = -1i64;
    let label = job.dir.clone();
    let result = run_joint_scenario_with_progress(job.scenario, &settings, &mut |f| {
        if show_progress {
            let pct = (f * 100.0) as i64;
            if pct / 5 != last / 5 {
                last = pct;
                eprint!("\r{label}: {pct:3}%");
                let _ = std::io::stderr().flush();
            }
        }
    })
    .with_context(|| format!("scenario `{}`", job.dir))?;
    if show_progress {
        eprintln!();
    }
    let wall = start.elapsed().as_secs_f64();
    write_outputs(&out.join(&job.dir), &result, wall, plots)?;
    Ok(JointRun {
        dir: job.dir.clone(),
        result,
        wall,
    })
}

/// Writes a run's files (see `dexhand_experiments::report::chapter4::write_outputs`) and its
/// recording for the viewer.
pub(crate) fn write_outputs(dir: &Path, r: &JointResult, wall: f64, plots: bool) -> Result<()> {
    report::write_outputs(dir, r, wall, plots)
        .with_context(|| format!("writing {}", dir.display()))?;
    let title = dir
        .file_name()
        .map_or_else(|| r.scenario.clone(), |f| f.to_string_lossy().into_owned());
    super::record::write_recording(dir, &super::record::control_recording(&title, r))?;
    Ok(())
}

/// Runs every scenario and the thesis variants in parallel and writes `out/control_report.md`.
pub fn run_all(out: &Path, set: &[String], plots: bool) -> Result<()> {
    run_all_with(out, None, set, plots)
}

/// [`run_all`] with the settings file `file` applied to every run before `set`.
fn run_all_with(out: &Path, file: Option<&Path>, set: &[String], plots: bool) -> Result<()> {
    let jobs = report::report_jobs(set);
    // validate every job's settings before spending time
    for j in &jobs {
        job_settings(j, file)?;
    }
    let total = jobs.len();
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let start = Instant::now();
    let results: Vec<Result<JointRun>> = jobs
        .par_iter()
        .map(|j| {
            let r = run_job(j, file, out, plots, false);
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
        print!("{}", report::summary_text(d));
    }
    let path = out.join("control_report.md");
    write_text(&path, &report::report_markdown(&done))?;
    println!("report: {}", path.display());
    if done.is_empty() {
        bail!("no scenario ran");
    }
    Ok(())
}
