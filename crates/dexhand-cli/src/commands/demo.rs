//! `dexhand demo`: a short, representative run on the built-in hand (the whole hand in one
//! loop: the closed-loop sphere grasp; a knob turn; one hybrid force-control run of chapter 4;
//! the sphere grasp of chapter 3 with the thesis's methods; a human hand retargeted onto the
//! hand), with a generated report that says first what works and then which of the thesis's
//! results are negative.

use super::{budget, control_overrides, run_chapter3};
use anyhow::{Context, Result};
use clap::Args;
use dexhand_experiments::chapter3::knob_turn::KnobResult;
use dexhand_experiments::chapter3::{Experiment, ExperimentOutput, ExperimentResult, ModelSource};
use dexhand_experiments::chapter4::{run_joint_scenario, JointResult, JointScenario};
use dexhand_experiments::closed_loop::{
    run_loop_scenario, LoopOutput, LoopScenario, LoopScenarioSettings,
};
use dexhand_experiments::report::chapter3::report_markdown;
use dexhand_experiments::report::markdown_table;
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
    // chapter 3: the knob turn, then the sphere grasp with the thesis's methods
    let mut outputs = Vec::new();
    for s in [Experiment::KnobTurn, Experiment::HandGraspSphere] {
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
    let mut joint_settings = scenario.default_settings();
    joint_settings.apply_overrides(&control_overrides(args.quick))?;
    let t = Instant::now();
    let result = run_joint_scenario(scenario, &joint_settings).context("hybrid-force")?;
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
    // retargeting: a human hand's keypoints onto the built-in hand
    let retarget = super::demo_retarget::run(&args.out.join("retarget"), plots)?;
    let mut overview = Overview::of(&closed, &outputs, &result);
    overview.works.push(retarget.works_line());
    print!("{}", overview.text());
    let mut report = String::from("# dexhand demo\n\n");
    report.push_str(&overview.markdown());
    report.push_str(&super::run::report_section(
        &closed,
        &format!("run/{}", kind.name()),
    ));
    report.push_str(&joint_section(scenario, &result));
    report.push_str(&retarget.markdown(&args.out));
    report.push('\n');
    report.push_str(&report_markdown(&outputs, None, &budget));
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

/// What the demo's runs show, from their measurements: what works, and the thesis's methods
/// that do not reach their targets with the thesis's settings (its negative results).
struct Overview {
    /// One line per run that does what it is asked.
    works: Vec<String>,
    /// One line per run of the thesis's methods that falls short.
    negative: Vec<String>,
}

impl Overview {
    fn of(closed: &LoopOutput, outputs: &[ExperimentOutput], joint: &JointResult) -> Self {
        let mut works = Vec::new();
        let mut negative = Vec::new();
        let s = &closed.summary;
        if let (Some(mean), Some(max)) = (s.force_mean_abs_error_n, s.force_max_abs_error_n) {
            works.push(format!(
                "`{}` (the whole hand in one loop: IK + 20 tendon-driven actuators + contacts): {} fingertips hold {:.2} N each on a sphere, mean |F - F*| {mean:.3} N (max {max:.3} N) over the hold",
                s.scenario,
                s.force.len(),
                s.force_reference_n
            ));
        }
        for o in outputs {
            match &o.result {
                ExperimentResult::KnobTurn(r) => knob_lines(r, &mut works, &mut negative),
                ExperimentResult::GraspSphere(results) => {
                    for r in results {
                        let short: Vec<&str> = r
                            .runs
                            .iter()
                            .filter(|t| t.iterations_to_tolerance.is_none())
                            .map(|t| t.label.as_str())
                            .collect();
                        let reached: Vec<&str> = r
                            .runs
                            .iter()
                            .filter(|t| t.iterations_to_tolerance.is_some())
                            .map(|t| t.label.as_str())
                            .collect();
                        if !short.is_empty() {
                            negative.push(format!(
                                "`hand-grasp-sphere` ({} table): {} of {} ESDLS variants with the thesis's settings and joint-limit gains do not reach the {} contacts (reached: {})",
                                r.task.source.name(),
                                short.len(),
                                r.runs.len(),
                                r.task.contacts.len(),
                                if reached.is_empty() { "none".to_string() } else { reached.join(", ") }
                            ));
                        }
                    }
                }
                _ => {}
            }
        }
        if let (Some(high), Some(low)) = (
            joint.metric("high_mean_abs_error"),
            joint.metric("low_mean_abs_error"),
        ) {
            works.push(format!(
                "`{}` (one tendon-driven joint, hybrid force control on a wall): mean |F - F*| {high:.3} N on the high level, {low:.3} N on the low one",
                joint.scenario
            ));
        }
        Overview { works, negative }
    }

    /// The overview for the terminal.
    fn text(&self) -> String {
        let mut t = String::from("what works:\n");
        for line in &self.works {
            t.push_str(&format!("  {}\n", line.replace('`', "")));
        }
        if !self.negative.is_empty() {
            t.push_str("negative results of the thesis's methods (details in report.md):\n");
            for line in &self.negative {
                t.push_str(&format!("  {}\n", line.replace('`', "")));
            }
        }
        t
    }

    /// The overview as the report's first sections.
    fn markdown(&self) -> String {
        let mut t = String::from("## What works\n\n");
        for line in &self.works {
            t.push_str(&format!("- {line}.\n"));
        }
        if !self.negative.is_empty() {
            t.push_str("\n## Negative results of the thesis\n\nThe chapter-3 experiments run the thesis's own methods with the thesis's settings; where those fall short, the report says so:\n\n");
            for line in &self.negative {
                t.push_str(&format!("- {line}.\n"));
            }
        }
        t
    }
}

/// The knob-turn runs: a run within 1 mm over the turns works, the others fall short.
fn knob_lines(r: &KnobResult, works: &mut Vec<String>, negative: &mut Vec<String>) {
    for run in &r.runs {
        let summary = run.summary(&r.model);
        let turn = summary["turn_max_error_mm"].as_f64().unwrap_or(f64::NAN);
        let regrasp = summary["regrasp_max_error_mm"].as_f64().unwrap_or(f64::NAN);
        if turn < 1.0 {
            works.push(format!(
                "`knob-turn` ({}, thumb and index with the wrist): the fingertips follow the knob's turn within {turn:.3} mm, the re-grasps within {regrasp:.3} mm",
                run.label
            ));
        } else {
            negative.push(format!(
                "`knob-turn` ({}): the fingertips end up to {turn:.1} mm off the knob's turn",
                run.label
            ));
        }
    }
}

/// A metric's value with four decimals, or `n/a`.
fn metric_value(v: Option<f64>) -> String {
    v.map_or("n/a".into(), |v| format!("{v:.4}"))
}

/// The report section of the chapter-4 run: its description, trace plot and metrics.
fn joint_section(scenario: JointScenario, result: &JointResult) -> String {
    let mut section = format!(
        "\n# Chapter 4: one hybrid force-control run (`{}`)\n\n{}. ![trace](control/{}/trace.png)\n\n",
        scenario.name(),
        result.description,
        scenario.name()
    );
    section.push_str(&markdown_table(
        &["metric", "value", "unit"],
        result.metrics.iter().map(|m| {
            [
                m.name.to_string(),
                metric_value(m.value),
                m.unit.to_string(),
            ]
        }),
    ));
    section
}
