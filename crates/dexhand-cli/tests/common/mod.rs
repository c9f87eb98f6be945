//! Helpers shared by the CLI test files: run the binary, read its JSON, check its errors,
//! find the project's shared models.
#![allow(dead_code)]

use assert_cmd::Command;
use serde_json::Value;
use std::path::PathBuf;

/// The built `dexhand` binary.
pub fn dexhand() -> Command {
    Command::cargo_bin("dexhand").unwrap()
}

/// Runs `dexhand ARGS`, asserts success, parses stdout as JSON.
pub fn run_json(args: &[&str]) -> Value {
    let out = dexhand().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs `dexhand ARGS`, asserts a non-zero exit whose stderr names `needle` and no panic.
pub fn fails_with(args: &[&str], needle: &str) {
    let out = dexhand().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "{args:?}: stderr {err:?} lacks {needle:?}"
    );
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
}

/// The shared folder (`$DEXHAND_SHARED` or `../shared` beside the checkout), or `None` after
/// printing a skip message naming `what` needs it; see [`shared_in`].
pub fn shared(what: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("DEXHAND_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    shared_in(dir, shared_required(), what)
}

/// Whether `DEXHAND_REQUIRE_SHARED=1` (set by CI, which has the shared folder).
pub fn shared_required() -> bool {
    std::env::var("DEXHAND_REQUIRE_SHARED").is_ok_and(|v| v == "1")
}

/// `dir` if it holds `models/`; else a panic when `required`, or `None` after a skip message
/// on stderr (past the test harness's capture, so the skip is seen).
pub fn shared_in(dir: PathBuf, required: bool, what: &str) -> Option<PathBuf> {
    if dir.join("models").is_dir() {
        return Some(dir);
    }
    let msg = format!(
        "{} not found (set DEXHAND_SHARED); {what} need it",
        dir.display()
    );
    if required {
        panic!("{msg}; DEXHAND_REQUIRE_SHARED=1, so this is a failure");
    }
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "SKIP: {msg}");
    None
}

/// Runs `dexhand ARGS --out DIR` and asserts success.
pub fn run_into(args: &[&str], dir: &std::path::Path) {
    dexhand()
        .args(args)
        .arg("--out")
        .arg(dir)
        .assert()
        .success();
}

/// The JSON file at `path`, parsed.
pub fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The numbers of a JSON array.
pub fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Writes `content` to `dir/name`, asserts that `dexhand model info --model` on it fails with
/// `needle`, and returns the file's path.
pub fn model_file_fails(dir: &std::path::Path, name: &str, content: &str, needle: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    fails_with(
        &["model", "info", "--model", path.to_str().unwrap()],
        needle,
    );
    path
}
