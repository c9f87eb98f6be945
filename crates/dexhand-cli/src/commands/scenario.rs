//! `dexhand scenario`: the chapter-3 IK experiments (list, run NAME|all, report.md).

use super::{budget, control_overrides, print_listing, run_chapter3};
use anyhow::Result;
use clap::{Args, Subcommand};
use dexhand_experiments::chapter3::{Experiment, ModelSource};
use dexhand_experiments::report::chapter3::report_markdown;
use dexhand_report::write_text;
use std::path::PathBuf;

/// Arguments of `dexhand scenario`.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    #[command(subcommand)]
    command: ScenarioCommand,
}

#[derive(Debug, Subcommand)]
enum ScenarioCommand {
    /// List the scenarios.
    List,
    /// Run a scenario (or `all`, which also runs the chapter-4 control scenarios and writes
    /// DIR/report.md).
    Run {
        /// Scenario name or `all`.
        name: String,
        /// Output directory.
        #[arg(long, default_value = "out/scenarios")]
        out: PathBuf,
        /// Kinematic table: `shadow` (official) or `thesis` (Appendix A, interpreted). Default:
        /// the thesis table for the index studies, both for the sphere grasp, shadow otherwise.
        #[arg(long)]
        model: Option<String>,
        /// Small budget (for tests and quick looks).
        #[arg(long)]
        quick: bool,
        /// Do not render PNG/SVG plots.
        #[arg(long)]
        no_plots: bool,
    },
}

/// Runs `dexhand scenario`.
pub fn run(args: ScenarioArgs) -> Result<()> {
    match args.command {
        ScenarioCommand::List => {
            let all = "every scenario above plus the chapter-4 control runs, and report.md";
            let experiments = Experiment::ALL.map(|s| (s.name(), s.description()));
            print_listing(18, experiments.into_iter().chain([("all", all)]));
            Ok(())
        }
        ScenarioCommand::Run {
            name,
            out,
            model,
            quick,
            no_plots,
        } => {
            let budget = budget(quick);
            let source = model.as_deref().map(ModelSource::from_name).transpose()?;
            let all = name == "all";
            let experiments = if all {
                Experiment::ALL.to_vec()
            } else {
                vec![Experiment::from_name(&name)?]
            };
            let mut outputs = Vec::new();
            for s in experiments {
                outputs.push(run_chapter3(s, source, &budget, &out, !no_plots)?);
            }
            if all {
                let control_dir = out.join("control");
                super::control::run_all(&control_dir, &control_overrides(quick), !no_plots)?;
                let report = report_markdown(&outputs, Some(&control_dir), &budget);
                let path = out.join("report.md");
                write_text(&path, &report)?;
                println!("report: {}", path.display());
            }
            Ok(())
        }
    }
}
