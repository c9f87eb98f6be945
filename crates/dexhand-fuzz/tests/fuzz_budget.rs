//! A short fuzz of each format: the first `$DEXHAND_FUZZ_CASES` cases (default 500) of seed
//! `$DEXHAND_FUZZ_SEED` (default 1), or fewer if `$DEXHAND_FUZZ_SECONDS` (default 30) run out
//! first, give no finding beyond the `fuzz` entries of `known_findings.txt`. A case count, not
//! a time, so that every machine runs the same cases (a slow one a prefix of them). Findings
//! are written to `target/fuzz-findings/ci/`.

mod common;

use dexhand_fuzz::build::Seeds;
use dexhand_fuzz::driver::summary;
use dexhand_fuzz::{fuzz_format, Format, FuzzConfig, KnownFindings};
use std::path::PathBuf;

fn findings_dir() -> Option<PathBuf> {
    // target/PROFILE/deps/TEST -> target/fuzz-findings/ci
    let exe = std::env::current_exe().ok()?;
    Some(exe.ancestors().nth(3)?.join("fuzz-findings").join("ci"))
}

fn budget(format: Format) {
    let tools = common::tools();
    if !format.is_library() && tools.dexhand.is_none() {
        return;
    }
    let config = FuzzConfig {
        seconds: common::env_f64("DEXHAND_FUZZ_SECONDS", 30.0),
        max_cases: Some(common::env_f64("DEXHAND_FUZZ_CASES", 500.0) as u64),
        seed: common::env_f64("DEXHAND_FUZZ_SEED", 1.0) as u64,
        limits: common::limits(30.0),
        jobs: 1,
        big: 5_000,
        shrink_seconds: 0.0,
        findings_dir: findings_dir(),
        known: KnownFindings::bundled(),
        progress: false,
    };
    // the corpus seeds only: the same cases with or without the shared models
    let report = fuzz_format(format, &config, &tools, &Seeds::load(None)).unwrap();
    let text = summary(std::slice::from_ref(&report));
    eprint!("{text}");
    assert!(report.cases > 0, "no case ran");
    assert_eq!(
        report.new_findings().count(),
        0,
        "new findings (fix them, or list them as `fuzz FORMAT/KIND` in known_findings.txt):\n{text}"
    );
}

#[test]
fn fuzz_urdf() {
    budget(Format::Urdf);
}

#[test]
fn fuzz_mjcf() {
    budget(Format::Mjcf);
}

#[test]
fn fuzz_dh() {
    budget(Format::Dh);
}

#[test]
fn fuzz_jsonl() {
    budget(Format::Jsonl);
}

#[test]
fn fuzz_csv() {
    budget(Format::Csv);
}

#[test]
fn fuzz_args() {
    budget(Format::Args);
}
