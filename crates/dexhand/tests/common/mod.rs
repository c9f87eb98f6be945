//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The `shared/` folder beside the checkout (or `$DEXHAND_SHARED`), if present.
/// Tests that need it print a skip message and return when it is absent: a user's clone
/// has no `../shared`. With `DEXHAND_REQUIRE_SHARED=1` (set by CI, which has it) an absent
/// folder is a failure instead of a skip.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("DEXHAND_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    if dir.join("models").is_dir() {
        return Some(dir);
    }
    let msg = format!(
        "{} not found (set DEXHAND_SHARED); test needs the official models",
        dir.display()
    );
    if std::env::var("DEXHAND_REQUIRE_SHARED").is_ok_and(|v| v == "1") {
        panic!("{msg}; DEXHAND_REQUIRE_SHARED=1, so this is a failure");
    }
    // straight to stderr, past the test harness's capture, so the skip is seen
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "SKIP: {msg}");
    None
}

/// The library's seeded generator, under the tests' short name (`Rng(seed)` builds one).
#[allow(unused_imports)] // a test file that draws nothing still includes this module
pub use dexhand::random::SplitMix64 as Rng;
