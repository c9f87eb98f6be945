//! Helpers of the test files: the programs a case runs in, and the limits.
#![allow(dead_code)]

use dexhand_fuzz::{Limits, Tools};
use std::time::Duration;

/// The case runner built with these tests, and the `dexhand` binary if there is one. The
/// CLI formats need it: `cargo test --workspace --release` builds it (for the CLI's tests)
/// before any test runs; a lone `cargo test -p dexhand-fuzz` may not, and then the CLI cases
/// are skipped with a message, unless `DEXHAND_FUZZ_REQUIRE_BIN=1`, which makes that a failure.
pub fn tools() -> Tools {
    let dexhand = Tools::find_dexhand();
    if dexhand.is_none() {
        assert!(
            std::env::var_os("DEXHAND_FUZZ_REQUIRE_BIN").is_none(),
            "DEXHAND_FUZZ_REQUIRE_BIN is set, but there is no dexhand binary (set DEXHAND_BIN or build dexhand-cli)"
        );
        eprintln!(
            "SKIP: no dexhand binary (set DEXHAND_BIN or build dexhand-cli); CLI cases are skipped"
        );
    }
    Tools {
        case_runner: vec![env!("CARGO_BIN_EXE_dexhand-fuzz-case").into()],
        dexhand,
    }
}

/// `$NAME` as a number, else `default`.
pub fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The limits of one case: `$DEXHAND_FUZZ_TIMEOUT` seconds (default `timeout`), 2 GiB.
pub fn limits(timeout: f64) -> Limits {
    Limits {
        timeout: Duration::from_secs_f64(env_f64("DEXHAND_FUZZ_TIMEOUT", timeout)),
        ..Limits::default()
    }
}
