//! `dexhand demo`: a short, representative run on the built-in hand (the sphere grasp, a
//! knob turn, one hybrid force-control run of chapter 4, and the whole hand in one loop: the
//! closed-loop sphere grasp), with a generated report.

use super::{budget, control_overrides, run_chapter3};
use anyhow::{Context, Result};
use clap::Args;
use dexhand_experiments::chapter3::{Experiment, ModelSource};
use dexhand_experiments::chapter4::{run_joint_scenario, JointResult, JointScenario};
use dexhand_experiments::closed_loop::{run_loop_scenario, LoopScenario, LoopScenarioSettings};
use dexhand_experiments::report::chapter3::report_markdown;
use dexhand_report::write_text;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `dexhand demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output directory.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    /// Smaller budget (tests).
    #[arg(long)]
    quick: bool,
    /// Do not render PNG/SVG plots.
    #[arg(long)]
    no_plots: bool,
}

/// Runs `dexhand demo`.
pub fn run(args: DemoArgs) -> Result<()> {
    let start = Instant::now();
    let mut budget = budget(args.quick);
    budget.knob_cycles = budget.knob_cycles.min(2);
    let plots = !args.no_plots;
    let mut outputs = Vec::new();
    for s in [Experiment::HandGraspSphere, Experiment::KnobTurn] {
        outputs.push(run_chapter3(
            s,
            Some(ModelSource::Official),
            &budget,
            &args.out,
            plots,
        )?);
    }
    // chapter 4: one hybrid force-control run of FFJ3
    let scenario = JointScenario::HybridForce;
    let mut settings = scenario.default_settings();
    settings.apply_overrides(&control_overrides(args.quick))?;
    let t = Instant::now();
    let result = run_joint_scenario(scenario, &settings).context("hybrid-force")?;
    let wall = t.elapsed().as_secs_f64();
    let dir = args.out.join("control").join(scenario.name());
    super::control::write_outputs(&dir, &result, wall, plots)?;
    println!(
        "{} ({:.2} s simulated in {:.2} s)",
        scenario.name(),
        result.simulated_time,
        wall
    );
    for m in &result.metrics {
        println!("  {:<36} {:>12} {}", m.name, metric_value(m.value), m.unit);
    }
    // the whole hand in one loop: IK + 20 actuators + contacts
    let kind = LoopScenario::GraspSphere;
    let settings = LoopScenarioSettings {
        duration: args.quick.then_some(1.2),
        ..LoopScenarioSettings::default()
    };
    let model = dexhand::model::builtin::shadow_hand();
    let closed = run_loop_scenario(&model, kind, &settings).context(kind.name())?;
    let closed_dir = args.out.join("run").join(kind.name());
    super::run::write_outputs(&closed_dir, &closed, plots)?;
    super::run::print_summary(&closed, &closed_dir);
    let mut report = report_markdown(&outputs, None, &budget);
    report.push_str(&joint_section(scenario, &result));
    report.push_str(&super::run::report_section(
        &closed,
        &format!("run/{}", kind.name()),
    ));
    report.push_str("\nThe full set: `dexhand scenario run all` (chapter 3 and chapter 4, with the thesis's claims beside the measurements); the closed loop: `dexhand run list`. Watch any run with `dexhand view DIR`.\n");
    let path = args.out.join("report.md");
    write_text(&path, &report)?;
    println!(
        "demo done in {:.1} s; report: {}",
        start.elapsed().as_secs_f64(),
        path.display()
    );
    Ok(())
}

/// A metric's value with four decimals, or `n/a`.
fn metric_value(v: Option<f64>) -> String {
    v.map_or("n/a".into(), |v| format!("{v:.4}"))
}

/// The report section of the chapter-4 run: its description, trace plot and metrics.
fn joint_section(scenario: JointScenario, result: &JointResult) -> String {
    let mut section = format!(
        "\n# Chapter 4: one hybrid force-control run (`{}`)\n\n{}. ![trace](control/{}/trace.png)\n\n| metric | value | unit |\n|---|---|---|\n",
        scenario.name(),
        result.description,
        scenario.name()
    );
    for m in &result.metrics {
        section.push_str(&format!(
            "| {} | {} | {} |\n",
            m.name,
            metric_value(m.value),
            m.unit
        ));
    }
    section
}
