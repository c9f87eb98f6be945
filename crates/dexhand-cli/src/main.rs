//! The `dexhand` command-line tool.
mod commands;

use clap::{Parser, Subcommand};

/// dexhand: kinematics, inverse kinematics and joint control for dexterous hands.
#[derive(Parser)]
#[command(name = "dexhand", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Chapter-4 joint control scenarios (actuator model, sliding-mode hybrid control).
    Control(commands::control::ControlArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Control(args) => commands::control::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
