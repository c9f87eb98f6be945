//! `dexhand bench ik`: the speed of every IK method on the built-in hand, with fixed seeds;
//! `dexhand bench hands`: the default IK's success rate on reachable all-tip problems of any
//! models.

use super::ik::percentile;
use anyhow::{bail, Context};
use dexhand::ik::problems::ReachableProblems;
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
        /// Problems per method for the whole solves, 1..=100000 (the steps are timed on
        /// the first 200).
        #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=MAX_PROBLEMS))]
        problems: u64,
        /// Seed of the problems.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// Only these methods (comma list, each once; default all).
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
    /// Success rate of one IK method with default settings on seeded reachable problems
    /// (every tip targeted at FK of a random in-limit configuration of the independent
    /// joints), solved from mid-range, per model: converged to the tolerance (0.1 mm) with
    /// every limit and mimic relation kept.
    Hands {
        /// A model, as --model of the other commands; repeat for several.
        #[arg(long = "model", value_name = "NAME|PATH", required = true)]
        models: Vec<String>,
        /// Problems per model, 1..=100000.
        #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=MAX_PROBLEMS))]
        problems: u64,
        /// Seed of the problems.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// IK method.
        #[arg(long, default_value = "sdls")]
        method: String,
        /// Print JSON {"models": [{"model", "spec", "problems", "success_rate", ...}]}.
        #[arg(long)]
        json: bool,
    },
}

/// The most problems per method: 100000 whole solves of every method take tens of minutes.
const MAX_PROBLEMS: u64 = 100_000;

/// Runs `dexhand bench ik` or `dexhand bench hands`.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let (problems, seed, methods, json, step_control) = match args.what {
        BenchWhat::Ik {
            problems,
            seed,
            methods,
            json,
            step_control,
        } => (problems, seed, methods, json, step_control),
        BenchWhat::Hands {
            models,
            problems,
            seed,
            method,
            json,
        } => return run_hands(&models, problems, seed, &method, json),
    };
    let model = dexhand::model::builtin::shadow_hand();
    let names: Vec<String> = match methods {
        Some(m) => m.split(',').map(|s| s.trim().to_string()).collect(),
        None => IkMethod::NAMES.iter().map(|s| s.to_string()).collect(),
    };
    // every name checked before the first timing
    let mut methods = Vec::with_capacity(names.len());
    for (k, name) in names.iter().enumerate() {
        let method = IkMethod::from_name(name).with_context(|| {
            format!(
                "--methods: unknown method '{name}' (methods: {})",
                IkMethod::NAMES.join(", ")
            )
        })?;
        if names[..k].contains(name) {
            bail!("--methods: '{name}' is given twice");
        }
        methods.push(method);
    }
    let problems = usize::try_from(problems).context("--problems")?;
    // the problems are made afresh for each method (the same seed, the same problems), so
    // memory does not grow with --problems
    let set = || ReachableProblems::new(&model, seed).take(problems);
    let mut step_us = Map::new();
    let mut step_undamped_us = Map::new();
    let mut solve_us = Map::new();
    for (name, method) in names.iter().zip(methods) {
        let mut ik = IkSolve::new(&model, method, solve_settings(step_control))?;
        // steps: the first 5 iterations of each problem from mid-range, each timed alone
        // (and apart, the steps that damped no singular value: the reduced methods' best case)
        let mut steps = Vec::new();
        let mut undamped = Vec::new();
        for p in set().take(200) {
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
        let mut times = Vec::with_capacity(problems);
        let mut converged = 0usize;
        let mut iterations = 0usize;
        let mut counts = Vec::with_capacity(problems);
        for p in set() {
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
        let rate = converged as f64 / problems as f64;
        if !json {
            eprintln!(
                "{name:<20} step {step:8.2} us   solve median {median:9.1} us  p95 {p95:9.1} us  mean {mean:9.1} us  converged {:.1} %  mean iterations {:.1}",
                100.0 * rate,
                iterations as f64 / problems as f64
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
                   "mean_iterations": iterations as f64 / problems as f64,
                   "iterations": counts}),
        );
    }
    let out: Value = json!({"step_us": step_us, "step_undamped_us": step_undamped_us, "solve_us": solve_us, "problems": problems, "seed": seed,
                            "model": model.name(), "step_control": step_control.to_string()});
    if json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    Ok(())
}

/// `dexhand bench hands`: per model, the share of problems solved with limits and mimics
/// kept, the iterations and the time per solve.
fn run_hands(
    specs: &[String],
    problems: u64,
    seed: u64,
    method: &str,
    json: bool,
) -> anyhow::Result<()> {
    let method: IkMethod = method
        .parse()
        .map_err(|e| anyhow::anyhow!("--method: {e}"))?;
    let problems = usize::try_from(problems).context("--problems")?;
    let mut rows = Vec::with_capacity(specs.len());
    for spec in specs {
        let model = super::ModelArg {
            model: spec.clone(),
        }
        .load()?;
        let mut ik = IkSolve::new(&model, method, IkSettings::default())?;
        let (mut converged, mut kept, mut iterations) = (0usize, 0usize, 0usize);
        let mut worst_mimic = 0.0f64;
        let mut errors = Vec::with_capacity(problems);
        let mut times = Vec::with_capacity(problems);
        for p in ReachableProblems::new(&model, seed).take(problems) {
            let t0 = Instant::now();
            let r = ik.solve(&model, &p.targets, None)?;
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            let ok = r.status == IkStatus::Converged;
            converged += usize::from(ok);
            kept += usize::from(ok && r.limits_ok);
            iterations += r.iterations;
            errors.push(r.max_error);
            for j in 0..model.dof() {
                if let Some(f) = model.follow(j) {
                    worst_mimic = worst_mimic.max((r.q[j] - f.value(r.q[f.leader])).abs());
                }
            }
        }
        let n = problems as f64;
        let rate = kept as f64 / n;
        let mean_iterations = iterations as f64 / n;
        let (median_us, p95_us) = (percentile(&mut times, 0.5), percentile(&mut times, 0.95));
        let p99_error = percentile(&mut errors, 0.99);
        if !json {
            eprintln!(
                "{:<16} {:>3} joints ({:>2} independent), {} tips: {:5.1} % converged with limits and mimics kept ({converged} converged), mean iterations {mean_iterations:6.1}, solve median {median_us:8.0} us p95 {p95_us:8.0} us, p99 error {:.3} mm, worst mimic error {worst_mimic:.1e} rad",
                model.name(),
                model.dof(),
                model.independent_joints().len(),
                model.n_tips(),
                100.0 * rate,
                p99_error * 1e3,
            );
        }
        rows.push(json!({
            "model": model.name(), "spec": spec, "problems": problems, "seed": seed,
            "method": method.name(), "success_rate": rate, "converged": converged,
            "mean_iterations": mean_iterations, "solve_median_us": median_us,
            "solve_p95_us": p95_us, "p99_error_m": p99_error, "worst_mimic_error": worst_mimic,
        }));
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "models": rows }))?
        );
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
