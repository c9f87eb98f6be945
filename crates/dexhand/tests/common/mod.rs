//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The `shared/` folder beside the checkout (or `$DEXHAND_SHARED`), if present.
/// Tests that need it print a skip message and return when it is absent: a user's clone
/// has no `../shared`.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("DEXHAND_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    if dir.join("models").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIP: {} not found (set DEXHAND_SHARED); test needs the official models",
            dir.display()
        );
        None
    }
}

/// The library's seeded generator, under the tests' short name (`Rng(seed)` builds one).
pub use dexhand::random::SplitMix64 as Rng;
