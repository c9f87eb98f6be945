//! The fuzzer: runs generated and mutated inputs of each format until the time or case
//! budget, prints progress and the distinct findings, writes each finding (its input files and
//! symptom) to `target/fuzz-findings/FORMAT/`, and exits non-zero if there is any.
//!
//! ```text
//! cargo run --release -p dexhand-fuzz --example fuzz -- --format all --seconds 600
//! cargo run --release -p dexhand-fuzz --example fuzz -- --format urdf,mjcf --seconds 60 --cases 5000 --seed 7
//! ```
//!
//! `--seconds` is per format. The CLI formats (jsonl, csv, args) run the `dexhand` binary:
//! `$DEXHAND_BIN`, else `dexhand` beside this example's profile folder (`target/release/`).

use clap::Parser;
use dexhand_fuzz::build::{shared_dir, Seeds};
use dexhand_fuzz::{fuzz_format, Format, FuzzConfig, KnownFindings, Limits, Tools};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Fuzz dexhand's input formats.
#[derive(Parser, Debug)]
#[command(name = "fuzz")]
struct Args {
    /// Formats: urdf, mjcf, dh, jsonl, csv, args, a comma list, or all.
    #[arg(long, default_value = "all")]
    format: String,
    /// Seconds per format.
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Cases per format at most.
    #[arg(long)]
    cases: Option<u64>,
    /// Seed of the plan generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (each runs one child process at a time).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Time limit of one case (s): a case still running then is a hang.
    #[arg(long, default_value_t = 10.0)]
    timeout: f64,
    /// Address-space limit of one case (MiB).
    #[arg(long, default_value_t = 2048)]
    memory_mib: u64,
    /// Most elements of a generated large structure (nesting depth, chain length).
    #[arg(long, default_value_t = 20_000)]
    big: usize,
    /// Seconds spent shrinking each new finding.
    #[arg(long, default_value_t = 30.0)]
    shrink_seconds: f64,
    /// Where findings are written (default: target/fuzz-findings).
    #[arg(long)]
    findings: Option<PathBuf>,
    /// Treat the findings of crates/dexhand-fuzz/known_findings.txt as expected (reported,
    /// not failures).
    #[arg(long)]
    allow_known: bool,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
}

fn main() -> ExitCode {
    let raw: Vec<std::ffi::OsString> = std::env::args_os().collect();
    // the library case runner: this executable re-run by itself
    if raw.get(1).is_some_and(|a| a == "--child") {
        return dexhand_fuzz::child::main_with_args(&raw[2..]);
    }
    let args = Args::parse();
    let formats: Vec<Format> = if args.format == "all" {
        Format::ALL.to_vec()
    } else {
        let mut v = Vec::new();
        for name in args.format.split(',').map(str::trim) {
            match Format::parse(name) {
                Some(f) => v.push(f),
                None => {
                    eprintln!(
                        "error: --format {name}: not one of urdf, mjcf, dh, jsonl, csv, args, all"
                    );
                    return ExitCode::from(2);
                }
            }
        }
        v
    };
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: cannot locate this executable: {e}");
            return ExitCode::FAILURE;
        }
    };
    let tools = Tools {
        case_runner: vec![exe.clone().into_os_string(), "--child".into()],
        dexhand: Tools::find_dexhand(),
    };
    // target/release/examples/fuzz -> target/fuzz-findings
    let findings = args.findings.clone().unwrap_or_else(|| {
        exe.ancestors()
            .nth(3)
            .map(|t| t.join("fuzz-findings"))
            .unwrap_or_else(|| PathBuf::from("fuzz-findings"))
    });
    let shared = shared_dir();
    match &shared {
        Some(d) => eprintln!(
            "seeds: the corpus and the official models of {}",
            d.display()
        ),
        None => eprintln!(
            "seeds: the corpus only (no shared models found; set DEXHAND_SHARED to add them)"
        ),
    }
    match &tools.dexhand {
        Some(d) => eprintln!("dexhand binary: {}", d.display()),
        None => eprintln!("dexhand binary: none (set DEXHAND_BIN); the CLI formats are skipped"),
    }
    let seeds = Seeds::load(shared.as_deref());
    let config = FuzzConfig {
        seconds: args.seconds,
        max_cases: args.cases,
        seed: args.seed,
        limits: Limits {
            timeout: Duration::from_secs_f64(args.timeout),
            memory: args.memory_mib << 20,
            ..Limits::default()
        },
        jobs: args.jobs,
        big: args.big,
        shrink_seconds: args.shrink_seconds,
        findings_dir: Some(findings.clone()),
        known: if args.allow_known {
            KnownFindings::bundled()
        } else {
            KnownFindings::default()
        },
        progress: !args.quiet,
    };
    let mut reports = Vec::new();
    for f in formats {
        if !f.is_library() && tools.dexhand.is_none() {
            eprintln!("[{}] skipped: no dexhand binary", f.name());
            continue;
        }
        match fuzz_format(f, &config, &tools, &seeds) {
            Ok(r) => reports.push(r),
            Err(e) => {
                eprintln!("error: fuzzing {}: {e}", f.name());
                return ExitCode::FAILURE;
            }
        }
    }
    print!("{}", dexhand_fuzz::driver::summary(&reports));
    let new: usize = reports.iter().map(|r| r.new_findings().count()).sum();
    if new > 0 {
        println!("{new} distinct findings, written to {}", findings.display());
        ExitCode::FAILURE
    } else {
        println!("no findings");
        ExitCode::SUCCESS
    }
}
