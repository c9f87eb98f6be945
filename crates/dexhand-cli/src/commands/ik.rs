//! `dexhand ik`: solve one problem, or a JSONL batch in parallel.

use super::ModelArg;
use anyhow::{bail, Context};
use dexhand::ik::{
    DampingRule, IkMethod, IkReport, IkSettings, IkSolve, OrientationTarget, StepControl, Targets,
};
use dexhand::kinematics::parse_configuration;
use dexhand::HandModel;
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use std::io::{BufRead, IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Method selection shared by `ik` and `bench ik`.
#[derive(clap::Args, Debug, Clone)]
pub struct MethodArgs {
    /// IK method: transpose, pinv, dls, dls-values, sdls, reduced-sdls, reduced-sdls-exact,
    /// esdls, esdls-estimate, reduced-esdls.
    #[arg(long, default_value = "sdls")]
    pub method: String,
    /// DLS damping rule: fixed:LAMBDA, condition:KAPPA_MAX (Eq. 3.39), joint-change:DTHETA
    /// (3.40), smallest:DTHETA (3.42), relative-error:DR (3.45), nakamura:EPS,LAMBDA_MAX (3.46).
    #[arg(long)]
    pub damping: Option<String>,
    /// Inverse iterations k of the estimating methods (reduced-*, esdls-estimate, dls).
    #[arg(long)]
    pub k: Option<usize>,
}

impl MethodArgs {
    /// The method descriptor, validated.
    pub fn method(&self) -> anyhow::Result<IkMethod> {
        let mut m = IkMethod::from_name(&self.method).with_context(|| {
            format!(
                "unknown method '{}' (methods: {})",
                self.method,
                IkMethod::NAMES.join(", ")
            )
        })?;
        if let Some(text) = &self.damping {
            let rule = DampingRule::parse(text).with_context(|| format!("--damping {text}"))?;
            m.set_damping(rule)
                .with_context(|| format!("--damping with method {}", self.method))?;
        }
        if let Some(k) = self.k {
            m.set_iterations(k)
                .with_context(|| format!("--k with method {}", self.method))?;
        }
        m.validate().context("method parameters")?;
        Ok(m)
    }
}

/// Arguments of `dexhand ik`.
#[derive(clap::Args, Debug)]
pub struct IkArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Targets, ';' between tips (metres, model root frame): "fftip=x,y,z" a position;
    /// "fftip=x,y,z@qw,qx,qy,qz" a position and the whole tip frame (unit quaternion, world
    /// frame); "fftip=x,y,z^nx,ny,nz" a position and one tip-frame axis (--direction-axis)
    /// along the direction n (the contact normal; any non-zero length).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    targets: Option<String>,
    /// Solve every problem of a JSONL file: {"targets": {"fftip": [x, y, z], "thtip":
    /// {"position": [x, y, z], "orientation": [w, x, y, z] | "direction": [x, y, z],
    /// "axis": [x, y, z], "weight": w}, ...}, "q0": {...}} ("axis": the tip axis a direction
    /// aims, default z).
    #[arg(long, conflicts_with = "targets")]
    batch: Option<PathBuf>,
    /// With --batch: write the results here (atomically) instead of stdout.
    #[arg(long, requires = "batch")]
    out: Option<PathBuf>,
    #[command(flatten)]
    method: MethodArgs,
    /// Start configuration, NAME=VALUE pairs or a full list (default: mid-range).
    #[arg(long, allow_hyphen_values = true)]
    q0: Option<String>,
    /// Iteration cap.
    #[arg(long, default_value_t = 500)]
    max_iter: usize,
    /// Tolerance on every targeted tip (m).
    #[arg(long, default_value_t = 1e-4)]
    tol: f64,
    /// The tip-frame axis that "^" targets aim (default z; the built-in hand's DH tip frames
    /// have x along the distal phalanx and the pad facing +y, the URDF's tips z and -y).
    #[arg(long, allow_hyphen_values = true, value_name = "AX,AY,AZ")]
    direction_axis: Option<String>,
    /// Tolerance on every orientation or direction target (deg).
    #[arg(long, default_value_t = 0.1)]
    orientation_tol: f64,
    /// Keep J1 <= J2 on the coupled distal pairs.
    #[arg(long)]
    couplings: bool,
    /// Step control: adaptive (a trust region on the per-tip clamp: a few long steps to far
    /// targets) or thesis (the fixed clamps dx_max = 3.5 mm, gamma_max = 45 deg).
    #[arg(long, default_value = "adaptive", value_name = "thesis|adaptive")]
    step_control: StepControl,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `dexhand ik`.
pub fn run(args: IkArgs) -> anyhow::Result<()> {
    let model = args.model.load()?;
    let method = args.method.method()?;
    let settings = IkSettings {
        max_iterations: args.max_iter,
        tolerance: args.tol,
        orientation_tolerance: args.orientation_tol.to_radians(),
        honour_couplings: args.couplings,
        step_control: args.step_control,
        ..IkSettings::default()
    };
    settings.validate().context("solver settings")?;
    if let Some(batch) = &args.batch {
        return run_batch(&model, method, settings, batch, args.out.as_ref());
    }
    let mut targets = Targets::parse(&model, args.targets.as_deref().unwrap_or_default())
        .context("reading --targets")?;
    if let Some(text) = &args.direction_axis {
        let axis: Vec<f64> = text
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("--direction-axis {text}: not a number"))?;
        let [ax, ay, az] = axis[..] else {
            bail!("--direction-axis {text}: expected 3 numbers AX,AY,AZ");
        };
        let directed: Vec<String> = (0..model.n_tips())
            .filter(|&t| matches!(targets.orientation(t), OrientationTarget::Direction { .. }))
            .map(|t| model.tip_names()[t].clone())
            .collect();
        if directed.is_empty() {
            bail!("--direction-axis applies to direction targets (TIP=x,y,z^nx,ny,nz), and there are none");
        }
        for name in directed {
            targets
                .set_direction_axis(&model, &name, [ax, ay, az])
                .context("--direction-axis")?;
        }
    }
    let q0 = match &args.q0 {
        Some(text) => Some(q0_from_text(&model, text)?),
        None => None,
    };
    let mut ik = IkSolve::new(&model, method, settings)?;
    let t0 = Instant::now();
    let report = ik.solve(&model, &targets, q0.as_deref())?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = report_json(&model, &targets, &report, elapsed);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{}: {} after {} iterations, max tip error {:.4} mm, limits {}, {:.0} us",
            method_name(&method),
            report.status.as_str(),
            report.iterations,
            report.max_error * 1e3,
            if report.limits_ok {
                "respected"
            } else {
                "VIOLATED"
            },
            elapsed * 1e6
        );
        for t in 0..model.n_tips() {
            if let Some(e) = report.tip_errors[t] {
                match report.tip_orientation_errors[t] {
                    Some(o) => println!(
                        "  {:<8} error {:.4} mm, orientation {:.4} deg",
                        model.tip_names()[t],
                        e * 1e3,
                        o.to_degrees()
                    ),
                    None => println!("  {:<8} error {:.4} mm", model.tip_names()[t], e * 1e3),
                }
            }
        }
        let q: Vec<String> = model
            .joint_names()
            .iter()
            .zip(&report.q)
            .map(|(n, v)| format!("{n}={v:.5}"))
            .collect();
        println!("  q: {}", q.join(","));
    }
    Ok(())
}

fn method_name(m: &IkMethod) -> String {
    m.build()
        .map(|s| dexhand::ik::IkSolver::name(&s).to_string())
        .unwrap_or_default()
}

fn q0_from_text(model: &HandModel, text: &str) -> anyhow::Result<Vec<f64>> {
    parse_configuration(model, text).context("reading --q0")
}

/// The result of one solve as JSON (the shape of `ik --json` and of each batch line).
pub fn report_json(model: &HandModel, targets: &Targets, report: &IkReport, seconds: f64) -> Value {
    let mut data = dexhand::HandData::new(model);
    dexhand::kinematics::forward_kinematics(model, &mut data, &report.q)
        .expect("the report's q is finite");
    let q: Map<String, Value> = model
        .joint_names()
        .iter()
        .zip(&report.q)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    let tips: Vec<Value> = (0..model.n_tips())
        .map(|t| {
            let p = data.tip_position(t);
            let mut o = json!({"name": model.tip_names()[t], "position": [p.x, p.y, p.z]});
            if let Some(target) = targets.position(t) {
                o["target"] = json!([target.x, target.y, target.z]);
                o["error"] = json!(report.tip_errors[t]);
            }
            let r = data.tip_poses[t].rotation;
            match targets.orientation(t) {
                OrientationTarget::Free => {}
                OrientationTarget::Full(q) => {
                    let now = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
                    o["orientation"] = json!([now.w, now.i, now.j, now.k]);
                    o["target_orientation"] = json!([q.w, q.i, q.j, q.k]);
                }
                OrientationTarget::Direction { direction, axis } => {
                    let now = r * axis.into_inner();
                    o["direction"] = json!([now.x, now.y, now.z]);
                    o["target_direction"] = json!([direction.x, direction.y, direction.z]);
                    o["axis"] = json!([axis.x, axis.y, axis.z]);
                }
            }
            if let Some(e) = report.tip_orientation_errors[t] {
                o["orientation_error_deg"] = json!(e.to_degrees());
            }
            o
        })
        .collect();
    let mut out = json!({
        "status": report.status.as_str(),
        "iterations": report.iterations,
        "max_error": report.max_error,
        "q": q,
        "tips": tips,
        "limits_ok": report.limits_ok,
        "time_us": seconds * 1e6,
    });
    if targets.has_orientation() {
        out["max_orientation_error_deg"] = json!(report.max_orientation_error.to_degrees());
    }
    out
}

/// One JSONL problem: targets by tip name, optional q0 by joint name.
fn parse_problem(model: &HandModel, line: &str) -> anyhow::Result<(Targets, Option<Vec<f64>>)> {
    let v: Value = serde_json::from_str(line).context("not valid JSON")?;
    let t = v
        .get("targets")
        .and_then(|t| t.as_object())
        .context("missing \"targets\" object")?;
    let mut targets = Targets::new(model);
    for (name, value) in t {
        read_target(model, &mut targets, name, value)?;
    }
    if targets.count() == 0 {
        bail!("no tip targeted");
    }
    let q0 = match v.get("q0") {
        None | Some(Value::Null) => None,
        Some(Value::Object(q)) => {
            let mut pairs = Vec::new();
            for (name, val) in q {
                let x = val
                    .as_f64()
                    .with_context(|| format!("q0 of {name}: {val} is not a number"))?;
                pairs.push((name.clone(), x));
            }
            Some(dexhand::kinematics::configuration_from_pairs(
                model, &pairs,
            )?)
        }
        Some(other) => bail!("q0 must be an object of joint values, got {other}"),
    };
    Ok((targets, q0))
}

/// `n` numbers of a JSON array.
fn json_numbers<const N: usize>(value: &Value, what: &str) -> anyhow::Result<[f64; N]> {
    let a = value
        .as_array()
        .filter(|a| a.len() == N)
        .with_context(|| format!("{what} must be an array of {N} numbers, got {value}"))?;
    let mut out = [0.0; N];
    for (k, c) in a.iter().enumerate() {
        out[k] = c
            .as_f64()
            .with_context(|| format!("{what}: {c} is not a number"))?;
    }
    Ok(out)
}

/// One JSONL target: `[x, y, z]`, or `{"position": [x, y, z], "orientation": [w, x, y, z] |
/// "direction": [x, y, z], "axis": [x, y, z], "weight": w}`.
fn read_target(
    model: &HandModel,
    targets: &mut Targets,
    name: &str,
    value: &Value,
) -> anyhow::Result<()> {
    let Some(o) = value.as_object() else {
        let p = json_numbers::<3>(value, &format!("target of {name}"))?;
        targets.set(model, name, p)?;
        return Ok(());
    };
    for key in o.keys() {
        if !["position", "orientation", "direction", "axis", "weight"].contains(&key.as_str()) {
            bail!("target of {name}: unknown key \"{key}\" (position, orientation, direction, axis, weight)");
        }
    }
    let p = json_numbers::<3>(
        o.get("position")
            .with_context(|| format!("target of {name} needs \"position\""))?,
        &format!("position of {name}"),
    )?;
    match (o.get("orientation"), o.get("direction")) {
        (Some(_), Some(_)) => {
            bail!("target of {name}: give \"orientation\" or \"direction\", not both")
        }
        (Some(q), None) => {
            let q = json_numbers::<4>(q, &format!("orientation of {name} ([w, x, y, z])"))?;
            targets.set_pose(model, name, p, q)?;
        }
        (None, Some(d)) => {
            let d = json_numbers::<3>(d, &format!("direction of {name}"))?;
            targets.set_direction(model, name, p, d)?;
            if let Some(a) = o.get("axis") {
                let a = json_numbers::<3>(a, &format!("axis of {name}"))?;
                targets.set_direction_axis(model, name, a)?;
            }
        }
        (None, None) => {
            targets.set(model, name, p)?;
        }
    }
    if o.contains_key("axis") && !o.contains_key("direction") {
        bail!("target of {name}: \"axis\" needs a \"direction\"");
    }
    if let Some(w) = o.get("weight") {
        let w = w
            .as_f64()
            .with_context(|| format!("weight of {name}: {w} is not a number"))?;
        targets.set_weight(model, name, w)?;
    }
    Ok(())
}

/// `(status, iterations, seconds)` of one solved batch problem.
type Solved = (String, usize, f64);

fn run_batch(
    model: &HandModel,
    method: IkMethod,
    settings: IkSettings,
    path: &PathBuf,
    out: Option<&PathBuf>,
) -> anyhow::Result<()> {
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let lines: Vec<String> = std::io::BufReader::new(file)
        .lines()
        .collect::<Result<_, _>>()
        .with_context(|| format!("reading {}", path.display()))?;
    let problems: Vec<(usize, &String)> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .collect();
    let total = problems.len();
    let done = AtomicUsize::new(0);
    let progress = std::io::stderr().is_terminal() && total >= 100;
    let wall = Instant::now();
    // one solver per worker thread, problems in parallel, results in input order
    let results: Vec<(Value, Option<Solved>)> = problems
        .par_iter()
        .map_init(
            || IkSolve::new(model, method, settings).expect("validated settings"),
            |ik, (k, line)| {
                let r = match parse_problem(model, line) {
                    Err(e) => (
                        json!({"status": "error", "line": k + 1, "error": format!("{e:#}")}),
                        None,
                    ),
                    Ok((targets, q0)) => {
                        let t0 = Instant::now();
                        match ik.solve(model, &targets, q0.as_deref()) {
                            Ok(report) => {
                                let secs = t0.elapsed().as_secs_f64();
                                let status = report.status.as_str().to_string();
                                (
                                    report_json(model, &targets, &report, secs),
                                    Some((status, report.iterations, secs)),
                                )
                            }
                            Err(e) => (
                                json!({"status": "error", "line": k + 1, "error": e.to_string()}),
                                None,
                            ),
                        }
                    }
                };
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                if progress && d % (total / 100).max(1) == 0 {
                    eprint!("\rsolving {d}/{total}");
                }
                r
            },
        )
        .collect();
    if progress {
        eprintln!();
    }
    let wall = wall.elapsed().as_secs_f64();
    let mut text = String::new();
    for (v, _) in &results {
        text.push_str(&serde_json::to_string(v)?);
        text.push('\n');
    }
    match out {
        Some(p) => dexhand_report::write_atomic(p, text.as_bytes())
            .with_context(|| format!("writing {}", p.display()))?,
        None => std::io::stdout().lock().write_all(text.as_bytes())?,
    }
    // summary
    let solved: Vec<&Solved> = results.iter().filter_map(|(_, s)| s.as_ref()).collect();
    let errors = total - solved.len();
    let converged = solved.iter().filter(|s| s.0 == "converged").count();
    let stalled = solved.iter().filter(|s| s.0 == "stalled").count();
    let mut iters: Vec<f64> = solved.iter().map(|s| s.1 as f64).collect();
    let mut times: Vec<f64> = solved.iter().map(|s| s.2 * 1e6).collect();
    let mean_time = if times.is_empty() {
        0.0
    } else {
        times.iter().sum::<f64>() / times.len() as f64
    };
    eprintln!(
        "{total} problems ({}): {converged} converged ({:.2} %), {stalled} stalled, {} max_iterations, {errors} errors",
        method_name(&method),
        100.0 * converged as f64 / total.max(1) as f64,
        solved.len() - converged - stalled
    );
    eprintln!(
        "iterations median {:.0}, p95 {:.0}; time per solve median {:.1} us, p95 {:.1} us, mean {:.1} us; wall {:.3} s on {} threads",
        percentile(&mut iters, 0.5),
        percentile(&mut iters, 0.95),
        percentile(&mut times, 0.5),
        percentile(&mut times, 0.95),
        mean_time,
        wall,
        rayon::current_num_threads()
    );
    Ok(())
}

/// The `p`-quantile (nearest rank) of `v` (sorted in place); 0 for an empty slice.
pub fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let k = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[k]
}
