//! The `dexhand` command-line tool.
mod commands;

use clap::{Parser, Subcommand};

/// dexhand: whole-hand kinematics, inverse kinematics and tendon-driven joint control.
#[derive(Parser)]
#[command(name = "dexhand", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Inspect a hand model.
    Model(commands::model::ModelArgs),
    /// Forward kinematics: fingertip positions for a configuration.
    Fk(commands::fk::FkArgs),
    /// Chapter-4 joint control scenarios (actuator model, sliding-mode hybrid control).
    Control(commands::control::ControlArgs),
    /// Chapter-3 IK experiments of the thesis (list, run NAME|all with report.md).
    Scenario(commands::scenario::ScenarioArgs),
    /// A short representative run on the built-in hand (sphere grasp, knob turn, hybrid control) with a report.
    Demo(commands::demo::DemoArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(a) => commands::model::run(a),
        Command::Fk(a) => commands::fk::run(a),
        Command::Control(args) => commands::control::run(args),
        Command::Scenario(a) => commands::scenario::run(a),
        Command::Demo(a) => commands::demo::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
