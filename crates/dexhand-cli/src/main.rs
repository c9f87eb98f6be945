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
    /// Inverse kinematics of the whole hand (one problem, or a JSONL batch in parallel).
    Ik(commands::ik::IkArgs),
    /// Seeded reachable IK problems as JSON lines.
    Problems(commands::problems::ProblemsArgs),
    /// Singular values of a CSV matrix (full SVD or the thesis's Alg. 3).
    Svd(commands::svd::SvdArgs),
    /// Speed of the IK methods on this machine.
    Bench(commands::bench::BenchArgs),
    /// Chapter-4 joint control scenarios (actuator model, sliding-mode hybrid control).
    Control(commands::control::ControlArgs),
    /// Chapter-3 IK experiments of the thesis (list, run NAME|all with report.md).
    Scenario(commands::scenario::ScenarioArgs),
    /// A short representative run on the built-in hand (sphere grasp, knob turn, hybrid control) with a report.
    Demo(commands::demo::DemoArgs),
    /// Closed-loop whole-hand scenarios: IK + 20 tendon-driven actuators + contacts
    /// (`dexhand run list`).
    Run(commands::run::RunArgs),
    /// Play a recorded run back in the browser: `dexhand view DIR` serves it on 127.0.0.1,
    /// `dexhand view --export DIR` writes DIR/viewer.html.
    View(commands::view::ViewArgs),
}

fn main() -> std::process::ExitCode {
    // a closed pipe (`dexhand ... | head`) ends the process quietly, as for C tools, instead
    // of making `println!` panic
    #[cfg(unix)]
    // SAFETY: restoring the default action of SIGPIPE before any thread starts
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Model(a) => commands::model::run(a),
        Command::Fk(a) => commands::fk::run(a),
        Command::Ik(a) => commands::ik::run(a),
        Command::Problems(a) => commands::problems::run(a),
        Command::Svd(a) => commands::svd::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Control(args) => commands::control::run(args),
        Command::Scenario(a) => commands::scenario::run(a),
        Command::Demo(a) => commands::demo::run(a),
        Command::Run(args) => commands::run::run(args),
        Command::View(args) => commands::view::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
