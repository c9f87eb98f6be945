//! A fuzzer for dexhand's input formats, on stable Rust.
//!
//! It attacks the URDF, MJCF and DH-table loaders (`dexhand::model::load_model`) and the
//! CLI's own inputs: JSONL IK problems (`dexhand ik --batch`), CSV matrices
//! (`dexhand svd --matrix`) and flag values (`fk --q`, `ik --targets/--q0/--k`,
//! `problems --count`, ...). Inputs are seed files (`corpus/seeds/`, and the official models
//! of the shared folder when present) or generated models and problems, then edited by a
//! [`mutate::Plan`] that proptest generates: structure-aware edits (elements and attributes
//! deleted, repeated, swapped, nested 20,000 deep; chains of 100,000 joints; include cycles
//! and bombs; TOML values and JSON members replaced, keys given twice) and text edits
//! (numbers replaced by 0, -0, 1e308, 1e-320, NaN, inf, 2^64, ""; lines and bytes deleted,
//! repeated, cut; bytes that are not UTF-8).
//!
//! Every case runs in a child process (the library case runner `dexhand-fuzz-case`, or the
//! `dexhand` binary) with a time limit, an address-space limit and a file-size limit, so that
//! a stack overflow, an abort or a hang is a finding and not the end of the fuzzer. The
//! oracles ([`oracle`]): no crash, no panic, no hang; a model that loads gives finite, plausible
//! forward kinematics, Jacobians and IK ([`child`]); CLI output has no NaN, inf or `null`; an
//! error is a non-empty message that names the input (the file, a line, a flag, or a name
//! from the input) and says each part once; a JSONL problem with a key given twice is an
//! error; `ik --batch` exits non-zero when some problems are errors.
//!
//! Findings are deduplicated by signature (`FORMAT/KIND/normalised message`), shrunk with
//! proptest's value trees, and written to `target/fuzz-findings/FORMAT/`. The regression
//! cases ([`regressions`]) are the inputs of the attack and the findings kept from
//! fuzzing; `known_findings.txt` lists the ones expected to fail until the fixes in the
//! loaders and the CLI are merged.
//!
//! Run: `cargo run --release -p dexhand-fuzz --example fuzz -- --format all --seconds 600`
//! (per format; see the example's `--help`). The CLI formats need the `dexhand` binary:
//! `$DEXHAND_BIN`, or `target/release/dexhand` (built by `cargo build --release -p
//! dexhand-cli`, or by `cargo test --workspace --release`, which builds it before any test
//! runs). Unix only (signals, resource limits).

pub mod build;
pub mod case;
pub mod child;
pub mod driver;
pub mod exec;
pub mod finding;
pub mod generate;
pub mod mutate;
pub mod oracle;
pub mod regressions;
pub mod rng;

pub use case::{Case, Format, Run};
pub use driver::{fuzz_format, FormatReport, FuzzConfig};
pub use exec::{Limits, Tools};
pub use finding::{Finding, Kind, KnownFindings};
