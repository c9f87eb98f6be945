//! `dexhand bench ik`: the speed of every IK method on the built-in hand, with fixed seeds.

use super::ik::percentile;
use anyhow::Context;
use dexhand::ik::problems::reachable_problems;
use dexhand::ik::{IkMethod, IkSettings, IkSolve, IkStatus, StepControl};
use serde_json::{json, Map, Value};
use std::time::Instant;

/// Arguments of `dexhand bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    what: BenchWhat,
}

#[derive(clap::Subcommand, Debug)]
enum BenchWhat {
    /// Median time per step and per whole solve of each IK method.
    Ik {
        /// Problems per method for the whole solves.
        #[arg(long, default_value_t = 200)]
        problems: usize,
        /// Seed of the problems.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// Only these methods (comma list; default all).
        #[arg(long)]
        methods: Option<String>,
        /// Print JSON {"step_us": {...}, "step_undamped_us": {method: {"median", "steps",
        /// "of"}}, "solve_us": {...}} (the undamped median is over the steps that damped no
        /// singular value, null if none did not).
        #[arg(long)]
        json: bool,
        /// Step control of the whole solves (the steps are timed with the fixed clamps):
        /// adaptive or thesis.
        #[arg(long, default_value = "adaptive", value_name = "thesis|adaptive")]
        step_control: StepControl,
    },
}

/// Runs `dexhand bench ik`.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let BenchWhat::Ik {
        problems,
        seed,
        methods,
        json,
        step_control,
    } = args.what;
    let model = dexhand::model::builtin::shadow_hand();
    let names: Vec<String> = match methods {
        Some(m) => m.split(',').map(|s| s.trim().to_string()).collect(),
        None => IkMethod::NAMES.iter().map(|s| s.to_string()).collect(),
    };
    let set = reachable_problems(&model, problems.max(1), seed);
    let mut step_us = Map::new();
    let mut step_undamped_us = Map::new();
    let mut solve_us = Map::new();
    for name in &names {
        let method =
            IkMethod::from_name(name).with_context(|| format!("unknown method '{name}'"))?;
        let mut ik = IkSolve::new(&model, method, solve_settings(step_control))?;
        // steps: the first 5 iterations of each problem from mid-range, each timed alone
        // (and apart, the steps that damped no singular value: the reduced methods' best case)
        let mut steps = Vec::new();
        let mut undamped = Vec::new();
        for p in set.iter().take(200) {
            let mut q = model.mid_range();
            for _ in 0..5 {
                let t0 = Instant::now();
                let info = ik.iterate(&model, &p.targets, &mut q)?;
                let us = t0.elapsed().as_secs_f64() * 1e6;
                steps.push(us);
                if info.damped_values == 0 {
                    undamped.push(us);
                }
            }
        }
        let n_steps = steps.len();
        let n_undamped = undamped.len();
        let step_undamped = (!undamped.is_empty()).then(|| percentile(&mut undamped, 0.5));
        // whole solves
        let mut times = Vec::with_capacity(set.len());
        let mut converged = 0usize;
        let mut iterations = 0usize;
        let mut counts = Vec::with_capacity(set.len());
        for p in &set {
            let t0 = Instant::now();
            let r = ik.solve(&model, &p.targets, None)?;
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            converged += usize::from(r.status == IkStatus::Converged && r.limits_ok);
            iterations += r.iterations;
            counts.push(r.iterations);
        }
        let counts = iteration_counts(&mut counts);
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        let step = percentile(&mut steps, 0.5);
        let (median, p95) = (percentile(&mut times, 0.5), percentile(&mut times, 0.95));
        let rate = converged as f64 / set.len() as f64;
        if !json {
            eprintln!(
                "{name:<20} step {step:8.2} us   solve median {median:9.1} us  p95 {p95:9.1} us  mean {mean:9.1} us  converged {:.1} %  mean iterations {:.1}",
                100.0 * rate,
                iterations as f64 / set.len() as f64
            );
            eprintln!(
                "{:<20} iterations median {} p95 {} ({step_control} step control)",
                "", counts["median"], counts["p95"]
            );
        }
        if !json {
            if let Some(u) = step_undamped {
                eprintln!(
                    "{:<20} step with no damped value {u:8.2} us ({n_undamped} of {n_steps} steps)",
                    ""
                );
            }
        }
        step_us.insert(name.clone(), json!(step));
        step_undamped_us.insert(
            name.clone(),
            json!({"median": step_undamped, "steps": n_undamped, "of": n_steps}),
        );
        solve_us.insert(
            name.clone(),
            json!({"median": median, "p95": p95, "mean": mean, "success_rate": rate,
                   "mean_iterations": iterations as f64 / set.len() as f64,
                   "iterations": counts}),
        );
    }
    let out: Value = json!({"step_us": step_us, "step_undamped_us": step_undamped_us, "solve_us": solve_us, "problems": set.len(), "seed": seed,
                            "model": model.name(), "step_control": step_control.to_string()});
    if json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    Ok(())
}

/// The driver settings of the whole solves: the defaults with the step control asked for.
fn solve_settings(step_control: StepControl) -> IkSettings {
    IkSettings {
        step_control,
        ..IkSettings::default()
    }
}

/// `{"median", "p95", "mean"}` of the solves' iteration counts (sorts `counts`).
fn iteration_counts(counts: &mut [usize]) -> Value {
    if counts.is_empty() {
        return json!({"median": null, "p95": null, "mean": null});
    }
    counts.sort_unstable();
    let at =
        |q: f64| counts[((q * counts.len() as f64).ceil() as usize).clamp(1, counts.len()) - 1];
    let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
    json!({"median": at(0.5), "p95": at(0.95), "mean": mean})
}
