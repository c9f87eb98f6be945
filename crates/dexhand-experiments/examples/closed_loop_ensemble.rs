//! The spread of a closed-loop scenario's figures under perturbations far below any physical
//! meaning: run `i = 0..N` multiplies the slow joint-error integrator's gain by
//! `1 + i * 1e-12` (run 0 is the default), which changes the loop's arithmetic at the
//! rounding level from the first tick on and nothing else. The closed loop turns such
//! differences into different trajectories (the one-iteration-per-tick extended SDLS crosses
//! points where its extended Jacobian is near singular and the branch it follows there
//! depends on them; contacts make and break, sheath friction sticks and slips), so one run's
//! force error is one sample: compare variants of the loop by these distributions, not by a
//! single run.
//! `cargo run --release -p dexhand-experiments --example closed_loop_ensemble -- grasp-sphere-closed 20`
//! (knob-turn-closed, sphere-push-closed likewise).
use dexhand::model::builtin::shadow_hand;
use dexhand_experiments::closed_loop::{run_loop_scenario, LoopScenario, LoopScenarioSettings};

fn quantiles(mut v: Vec<f64>) -> String {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    format!(
        "median {:.3}, quartiles {:.3}-{:.3}, range {:.3}-{:.3}",
        q(0.5),
        q(0.25),
        q(0.75),
        v[0],
        v[v.len() - 1]
    )
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "grasp-sphere-closed".into());
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20);
    if !(1..=10_000).contains(&runs) {
        eprintln!("usage: closed_loop_ensemble [SCENARIO] [RUNS in 1..=10000]");
        std::process::exit(2);
    }
    let kind = match LoopScenario::from_name(&name) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let model = shadow_hand();
    let (mut mean_err, mut max_err, mut free_rms, mut knob) = (vec![], vec![], vec![], vec![]);
    for i in 0..runs {
        let mut settings = LoopScenarioSettings::default();
        settings.loop_settings.joint_correction_gain *= 1.0 + i as f64 * 1e-12;
        let s = match run_loop_scenario(&model, kind, &settings) {
            Ok(out) => out.summary,
            Err(e) => {
                eprintln!("run {i}: {e}");
                std::process::exit(1);
            }
        };
        free_rms.push(s.tip_error_free_rms_m * 1e3);
        if let (Some(m), Some(x)) = (s.force_mean_abs_error_n, s.force_max_abs_error_n) {
            mean_err.push(m);
            max_err.push(x);
        }
        if let Some(a) = s.knob_angle_achieved_rad {
            knob.push(a.to_degrees());
        }
        eprintln!(
            "run {i}: free rms {:.3} mm, mean |F - F*| {:?} N, largest {:?} N, knob {:?} deg",
            s.tip_error_free_rms_m * 1e3,
            s.force_mean_abs_error_n,
            s.force_max_abs_error_n,
            s.knob_angle_achieved_rad.map(f64::to_degrees)
        );
    }
    println!("{name}, {runs} runs (joint-correction gain x (1 + i 1e-12)):");
    println!("  free-motion tip rms, mm: {}", quantiles(free_rms));
    if !mean_err.is_empty() {
        println!("  mean |F - F*| over the hold, N: {}", quantiles(mean_err));
        println!("  largest |F - F*|, N: {}", quantiles(max_err));
    }
    if !knob.is_empty() {
        println!("  knob angle achieved, deg: {}", quantiles(knob));
    }
}
