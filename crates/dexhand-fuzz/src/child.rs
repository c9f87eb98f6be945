//! The library case runner (the child side): loads one model file with
//! `dexhand::model::load_model`, checks what it built, and prints one JSON line.
//!
//! A model that loads must be usable: finite limits and couplings, and forward kinematics,
//! Jacobians and a short IK solve that give finite results of a plausible size at the zero,
//! mid-range, limit and random in-limit configurations. A panic is caught and reported; a
//! stack overflow or an abort ends this process, which the parent sees.

use dexhand::ik::{IkMethod, IkSettings, IkSolve, Targets};
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::Coupling;
use dexhand::{HandData, HandModel};
use nalgebra::IsometryMatrix3;
use serde_json::json;

/// A coordinate beyond this (m) is an overflow accepted silently, not a hand: nine orders of
/// magnitude above any hand, far below where the arithmetic overflows.
pub const HUGE_METRES: f64 = 1e9;

/// Joints above which the IK check is skipped (its cost is not the loader's).
const IK_MAX_DOF: usize = 2000;

/// Runs the case runner on `args` (one `load_model` specification) and prints its JSON
/// result line: `{"result": "ok", "dof", "tips", "problems": [...]}`,
/// `{"result": "error", "message"}` or `{"result": "panic", "message"}`.
pub fn main_with_args(args: &[std::ffi::OsString]) -> std::process::ExitCode {
    let Some(spec) = args.first() else {
        eprintln!("usage: dexhand-fuzz-case MODEL_SPEC");
        return std::process::ExitCode::from(2);
    };
    let spec = spec.to_string_lossy().into_owned();
    let line = match std::panic::catch_unwind(|| load_and_check(&spec)) {
        Ok(v) => v,
        Err(payload) => {
            let message = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            json!({"result": "panic", "message": message})
        }
    };
    println!("{line}");
    std::process::ExitCode::SUCCESS
}

/// Loads the model `spec` and checks it (see the module doc).
pub fn load_and_check(spec: &str) -> serde_json::Value {
    match dexhand::model::load_model(spec) {
        Err(e) => json!({"result": "error", "message": error_chain(&e)}),
        Ok(model) => json!({
            "result": "ok",
            "dof": model.dof(),
            "tips": model.n_tips(),
            "problems": check_model(&model),
        }),
    }
}

/// `e` and its sources, joined by ": " (as the CLI prints errors).
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// What is wrong with a model that loaded, one line each, prefixed by the finding kind
/// (`nonfinite:`, `huge:` or `inconsistent:`); empty when nothing is.
pub fn check_model(model: &HandModel) -> Vec<String> {
    let mut problems = Vec::new();
    let names = model.joint_names();
    for (j, (l, u)) in model.lower().iter().zip(model.upper()).enumerate() {
        if !l.is_finite() || !u.is_finite() || l > u {
            problems.push(format!("nonfinite: joint '{}' limits [{l}, {u}]", names[j]));
        }
    }
    for c in model.couplings() {
        if let Coupling::Mimic {
            multiplier, offset, ..
        } = c
        {
            if !multiplier.is_finite() || !offset.is_finite() {
                problems.push(format!(
                    "nonfinite: mimic coupling multiplier {multiplier}, offset {offset}"
                ));
            }
        }
    }
    if !problems.is_empty() {
        return problems;
    }
    let mut data = HandData::new(model);
    let mut rng = 0x5EED_u64;
    let mut configs: Vec<(String, Vec<f64>)> = vec![
        ("zeros".into(), vec![0.0; model.dof()]),
        ("mid-range".into(), model.mid_range()),
        ("lower limits".into(), model.lower().to_vec()),
        ("upper limits".into(), model.upper().to_vec()),
    ];
    for k in 0..3 {
        // l (1 - t) + u t cannot overflow for finite l, u
        let q = model
            .lower()
            .iter()
            .zip(model.upper())
            .map(|(l, u)| {
                let t = uniform(&mut rng);
                l * (1.0 - t) + u * t
            })
            .collect();
        configs.push((format!("random in-limit configuration {k}"), q));
    }
    for (label, q) in &configs {
        if let Err(e) = forward_kinematics(model, &mut data, q) {
            problems.push(format!(
                "inconsistent: forward kinematics refuses the {label} ('{e}')"
            ));
            continue;
        }
        check_poses(model, &data, label, &mut problems);
        compute_jacobians(model, &mut data);
        let finite = data.jacobian_position.iter().all(|v| v.is_finite())
            && data.jacobian_orientation.iter().all(|v| v.is_finite());
        if !finite {
            problems.push(format!("nonfinite: Jacobian at the {label}"));
        }
        if !problems.is_empty() {
            return problems;
        }
    }
    if model.dof() <= IK_MAX_DOF {
        check_ik(
            model,
            &mut data,
            &configs[configs.len() - 1].1,
            &mut problems,
        );
    }
    problems
}

fn check_poses(model: &HandModel, data: &HandData, label: &str, problems: &mut Vec<String>) {
    let finite = |x: &IsometryMatrix3<f64>| {
        x.translation.vector.iter().all(|v| v.is_finite())
            && x.rotation.matrix().iter().all(|v| v.is_finite())
    };
    for (j, x) in data.joint_poses.iter().enumerate() {
        if !finite(x) {
            problems.push(format!(
                "nonfinite: joint '{}' frame at the {label}",
                model.joint_names()[j]
            ));
            return;
        }
    }
    for (t, x) in data.tip_poses.iter().enumerate() {
        let name = &model.tip_names()[t];
        if !finite(x) {
            problems.push(format!("nonfinite: tip '{name}' frame at the {label}"));
            return;
        }
        // the largest coordinate: a norm of finite coordinates can overflow
        let d = x.translation.vector.amax();
        if d > HUGE_METRES {
            problems.push(format!(
                "huge: tip '{name}' is {d:.3e} m from the root at the {label}"
            ));
            return;
        }
    }
}

/// Ten SDLS iterations from mid-range towards the tips' positions at `q`: the report must be
/// finite.
fn check_ik(model: &HandModel, data: &mut HandData, q: &[f64], problems: &mut Vec<String>) {
    if forward_kinematics(model, data, q).is_err() {
        return;
    }
    let mut targets = Targets::new(model);
    for t in 0..model.n_tips() {
        let p = data.tip_position(t);
        if let Err(e) = targets.set(model, &model.tip_names()[t], [p.x, p.y, p.z]) {
            problems.push(format!(
                "inconsistent: a fingertip's own position is refused as an IK target: {e}"
            ));
            return;
        }
    }
    let settings = IkSettings {
        max_iterations: 10,
        ..IkSettings::default()
    };
    let method = IkMethod::from_name("sdls").expect("sdls is a method name");
    let mut ik = match IkSolve::new(model, method, settings) {
        Ok(ik) => ik,
        Err(e) => {
            problems.push(format!("inconsistent: IK solver refuses the model: {e}"));
            return;
        }
    };
    match ik.solve(model, &targets, None) {
        Err(e) => problems.push(format!("inconsistent: IK refuses reachable targets: {e}")),
        Ok(r) => {
            if !r.max_error.is_finite() || r.q.iter().any(|v| !v.is_finite()) {
                problems.push(format!(
                    "nonfinite: IK result (max_error {}, q finite: {})",
                    r.max_error,
                    r.q.iter().all(|v| v.is_finite())
                ));
            }
        }
    }
}

/// Uniform in `[0, 1)` from a SplitMix64 state.
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}
