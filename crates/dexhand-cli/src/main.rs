//! The `dexhand` command-line tool.
mod commands;

use clap::error::ErrorKind;
use clap::{ArgMatches, CommandFactory, FromArgMatches, Parser, Subcommand};
use std::ffi::OsString;
use std::path::PathBuf;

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
    /// Human hand keypoints (JSON lines, 21 MediaPipe landmarks) to robot joint motion by
    /// whole-hand IK; `--input -` / `--out -` stream line by line.
    Retarget(commands::retarget::RetargetArgs),
    /// Play a recorded run back in the browser: `dexhand view DIR` serves it on 127.0.0.1,
    /// `dexhand view --export DIR` writes DIR/viewer.html; `dexhand view RUN.jsonl
    /// [--keypoints INPUT.jsonl]` plays a retargeted run with the human hand beside it.
    View(commands::view::ViewArgs),
}

/// The commands whose `--out` is a folder they fill after a long computation (a path of
/// subcommand names), so that [`commands::check_output_folder`] runs before they start.
const OUTPUT_FOLDER_COMMANDS: [&[&str]; 4] = [
    &["run"],
    &["control", "run"],
    &["scenario", "run"],
    &["demo"],
];

/// The command line's parser: the derived one, with every option and argument that takes a
/// value accepting a negative number as that value (`--duration -1` reaches the command's
/// own range check instead of clap's "unexpected argument" with a wrong tip).
fn command() -> clap::Command {
    accept_negative_numbers(Cli::command())
}

/// `cmd` and its subcommands, every value-taking argument with `allow_negative_numbers`.
fn accept_negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|arg| {
        if arg.get_action().takes_values() {
            arg.allow_negative_numbers(true)
        } else {
            arg
        }
    })
    .mut_subcommands(accept_negative_numbers)
}

/// The parsed command line of `args` (the program name first), or its usage error. clap's
/// "invalid UTF-8 was detected in one or more arguments" does not say which argument, so
/// that error is replaced by [`invalid_utf8_message`].
fn parse(args: &[OsString]) -> Result<ArgMatches, clap::Error> {
    command().try_get_matches_from(args).map_err(|e| {
        if e.kind() == ErrorKind::InvalidUtf8 {
            clap::Error::raw(ErrorKind::InvalidUtf8, invalid_utf8_message(args) + "\n")
        } else {
            e
        }
    })
}

/// Which argument of `args` clap refused for not being UTF-8 (a path may be any bytes, a
/// text value may not): the first one that still fails the parse when every other one is
/// made UTF-8, named by its flag, its position and the place of its first bad byte.
fn invalid_utf8_message(args: &[OsString]) -> String {
    let lossy = |a: &OsString| OsString::from(a.to_string_lossy().into_owned());
    let bad: Vec<usize> = (1..args.len())
        .filter(|&i| args[i].to_str().is_none())
        .collect();
    let refused = |i: usize| {
        let only_i: Vec<OsString> = args
            .iter()
            .enumerate()
            .map(|(k, a)| if k == i { a.clone() } else { lossy(a) })
            .collect();
        matches!(command().try_get_matches_from(only_i), Err(e) if e.kind() == ErrorKind::InvalidUtf8)
    };
    let Some(i) = bad
        .iter()
        .copied()
        .find(|&i| refused(i))
        .or(bad.first().copied())
    else {
        return "an argument is not valid UTF-8".into();
    };
    let at = std::str::from_utf8(args[i].as_encoded_bytes())
        .err()
        .map_or(0, |e| e.valid_up_to() + 1);
    let text = args[i].to_string_lossy();
    let previous = args[i - 1].to_string_lossy();
    let place = format!("argument {i}, byte {at}");
    match text.split_once('=') {
        Some((flag, value)) if flag.starts_with("--") => {
            format!("{flag}: the value '{value}' ({place}) is not valid UTF-8")
        }
        _ if previous.starts_with("--") && !previous.contains('=') => {
            format!("{previous}: the value '{text}' ({place}) is not valid UTF-8")
        }
        _ => format!("the argument '{text}' ({place}) is not valid UTF-8"),
    }
}

/// The output folder of `matches` when its command is one of [`OUTPUT_FOLDER_COMMANDS`]
/// (not for `run list`, which writes nothing).
fn output_folder(matches: &ArgMatches) -> Option<PathBuf> {
    let mut names = Vec::new();
    let mut m = matches;
    while let Some((name, sub)) = m.subcommand() {
        names.push(name);
        m = sub;
    }
    if !OUTPUT_FOLDER_COMMANDS.contains(&names.as_slice()) {
        return None;
    }
    if names == ["run"] && m.try_get_one::<String>("name").ok()?.map(String::as_str) == Some("list")
    {
        return None;
    }
    m.try_get_one::<PathBuf>("out").ok()?.cloned()
}

/// The error and its causes on one line, `outer: cause: cause ...`, each clause once: a cause
/// whose text is already printed is skipped, and so is a context that its own cause makes
/// redundant (see [`redundant_context`]).
fn error_line(error: &anyhow::Error) -> String {
    let messages: Vec<String> = error.chain().map(|e| e.to_string()).collect();
    let mut line = String::new();
    for (i, message) in messages.iter().enumerate() {
        let message = message.trim();
        if message.is_empty() || line.contains(message) {
            continue;
        }
        if messages
            .get(i + 1)
            .is_some_and(|cause| redundant_context(message, cause))
        {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(message);
    }
    line
}

/// Whether `cause` says all that `context` says: it contains `context`, or `context` ends with
/// a path (`writing dir/p.jsonl`) that `cause` names too (`i/o error on dir/p.jsonl`).
fn redundant_context(context: &str, cause: &str) -> bool {
    if cause.contains(context) {
        return true;
    }
    let last = context
        .rsplit(' ')
        .next()
        .unwrap_or_default()
        .trim_matches(|c| matches!(c, '\'' | '"' | '`'));
    last.len() >= 3 && (last.contains('/') || last.contains('.')) && cause.contains(last)
}

/// A standard output that fails (`> /dev/full`, a full disk) is an error with exit status 1,
/// not a crash: `println!` panics on a write error, and this hook turns exactly that panic
/// into the message and the exit status; every other panic keeps the default report.
fn stdout_errors_exit_cleanly() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(cause) = message.strip_prefix("failed printing to stdout: ") {
            eprintln!("error: cannot write to standard output: {cause}");
            std::process::exit(1);
        }
        default_hook(info);
    }));
}

fn main() -> std::process::ExitCode {
    // a closed pipe (`dexhand ... | head`) ends the process quietly, as for C tools, instead
    // of making `println!` panic
    #[cfg(unix)]
    // SAFETY: restoring the default action of SIGPIPE before any thread starts
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    stdout_errors_exit_cleanly();
    let args: Vec<OsString> = std::env::args_os().collect();
    let matches = parse(&args).unwrap_or_else(|e| e.exit());
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let checked = match output_folder(&matches) {
        Some(dir) => commands::check_output_folder(&dir),
        None => Ok(()),
    };
    let result = checked.and_then(|()| match cli.command {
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
        Command::Retarget(a) => commands::retarget::run(a),
        Command::View(args) => commands::view::run(args),
    });
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_line(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every subcommand path below `cmd`, with `cmd` itself.
    fn all_commands(
        cmd: &clap::Command,
        path: Vec<String>,
        out: &mut Vec<(Vec<String>, clap::Command)>,
    ) {
        out.push((path.clone(), cmd.clone()));
        for sub in cmd.get_subcommands() {
            let mut p = path.clone();
            p.push(sub.get_name().to_string());
            all_commands(sub, p, out);
        }
    }

    #[test]
    fn the_parser_is_consistent() {
        command().debug_assert();
    }

    #[test]
    fn every_value_taking_argument_accepts_a_negative_number() {
        let mut commands = Vec::new();
        all_commands(&command(), vec![], &mut commands);
        let mut checked = 0;
        for (path, cmd) in &commands {
            for arg in cmd.get_arguments() {
                if arg.get_action().takes_values() {
                    assert!(
                        arg.is_allow_negative_numbers_set(),
                        "{path:?} {}",
                        arg.get_id()
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 20, "only {checked} value-taking arguments found");
        let m = command()
            .try_get_matches_from(["dexhand", "run", "grasp-sphere-closed", "--duration", "-1"])
            .expect("-1 is parsed as the value of --duration");
        let (_, run) = m.subcommand().unwrap();
        assert_eq!(run.get_one::<f64>("duration"), Some(&-1.0));
    }

    #[test]
    fn output_folders_are_found_for_the_simulating_commands_only() {
        let folder = |args: &[&str]| {
            let mut argv = vec!["dexhand"];
            argv.extend_from_slice(args);
            output_folder(&command().try_get_matches_from(argv).unwrap())
        };
        let d = Some(PathBuf::from("d"));
        assert_eq!(folder(&["run", "grasp-sphere-closed", "--out", "d"]), d);
        assert_eq!(folder(&["control", "run", "speed", "--out", "d"]), d);
        assert_eq!(folder(&["scenario", "run", "all", "--out", "d"]), d);
        assert_eq!(folder(&["demo", "--out", "d"]), d);
        assert_eq!(folder(&["demo"]), Some(PathBuf::from("out/demo")));
        assert_eq!(folder(&["run", "list", "--out", "d"]), None);
        assert_eq!(folder(&["control", "list"]), None);
        assert_eq!(folder(&["problems", "--out", "d"]), None);
        // every listed command exists and has an `--out` folder
        for path in OUTPUT_FOLDER_COMMANDS {
            let mut cmd = command();
            for name in path {
                cmd = cmd
                    .find_subcommand(name)
                    .expect("listed command exists")
                    .clone();
            }
            assert!(
                cmd.get_arguments().any(|a| a.get_id() == "out"),
                "{path:?} has no --out"
            );
        }
    }

    #[test]
    fn an_error_line_says_each_clause_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let e = anyhow::Error::new(io)
            .context("cannot read a.toml: gone")
            .context("run");
        assert_eq!(error_line(&e), "run: cannot read a.toml: gone");
        let e = anyhow::anyhow!("cannot read dir/recording.json").context("dir/recording.json");
        assert_eq!(error_line(&e), "cannot read dir/recording.json");
        let e = anyhow::anyhow!("inner").context("outer");
        assert_eq!(error_line(&e), "outer: inner");
        let e = anyhow::anyhow!("i/o error on d/p.jsonl").context("writing d/p.jsonl");
        assert_eq!(error_line(&e), "i/o error on d/p.jsonl");
        // a context naming another path than its cause stays
        let e = anyhow::anyhow!("i/o error on d").context("writing d/p.jsonl");
        assert_eq!(error_line(&e), "writing d/p.jsonl: i/o error on d");
        let e = anyhow::anyhow!("unknown key `x`").context("scenario `speed`");
        assert_eq!(error_line(&e), "scenario `speed`: unknown key `x`");
    }
}
