//! `dexhand problems`: seeded reachable IK problems as JSON lines.

use super::ModelArg;
use anyhow::Context;
use dexhand::ik::problems::reachable_problems;
use serde_json::{json, Map, Value};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `dexhand problems`.
#[derive(clap::Args, Debug)]
pub struct ProblemsArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Number of problems.
    #[arg(long, default_value_t = 1000)]
    count: usize,
    /// Seed of the generator (same seed, same problems).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write here (atomically) instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `dexhand problems`: every tip targeted at its FK position in a random in-limit
/// configuration (reachable by construction); no q0, so solvers start mid-range.
pub fn run(args: ProblemsArgs) -> anyhow::Result<()> {
    let model = args.model.load()?;
    let mut text = String::new();
    for p in reachable_problems(&model, args.count, args.seed) {
        let targets: Map<String, Value> = (0..model.n_tips())
            .filter_map(|t| {
                p.targets
                    .position(t)
                    .map(|v| (model.tip_names()[t].clone(), json!([v.x, v.y, v.z])))
            })
            .collect();
        text.push_str(&serde_json::to_string(&json!({ "targets": targets }))?);
        text.push('\n');
    }
    match &args.out {
        Some(p) => dexhand_report::write_atomic(p, text.as_bytes())
            .with_context(|| format!("writing {}", p.display()))?,
        None => std::io::stdout().lock().write_all(text.as_bytes())?,
    }
    Ok(())
}
