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

/// A small deterministic generator (SplitMix64) for reproducible random configurations.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A configuration uniform inside the limits of `model`.
    pub fn configuration(&mut self, model: &dexhand::HandModel) -> Vec<f64> {
        model
            .lower()
            .iter()
            .zip(model.upper())
            .map(|(l, u)| l + (u - l) * self.uniform())
            .collect()
    }
}
