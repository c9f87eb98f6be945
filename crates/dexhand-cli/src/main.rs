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
    /// Closed-loop whole-hand scenarios: IK + 20 tendon-driven actuators + contacts
    /// (`dexhand run list`).
    Run(commands::run::RunArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(a) => commands::model::run(a),
        Command::Fk(a) => commands::fk::run(a),
        Command::Control(args) => commands::control::run(args),
        Command::Run(args) => commands::run::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
