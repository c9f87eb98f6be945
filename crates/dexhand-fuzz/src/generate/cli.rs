//! Random inputs of the CLI's own formats: JSONL IK problems for the built-in hand, CSV
//! matrices, and the values of command-line flags.

use crate::mutate::json::Json;
use crate::rng::Rng;
use dexhand::kinematics::forward_kinematics;
use dexhand::{HandData, HandModel};
use std::sync::OnceLock;

/// The built-in hand that CLI cases run on (`--model shadow`, the default).
pub fn shadow() -> &'static HandModel {
    static MODEL: OnceLock<HandModel> = OnceLock::new();
    MODEL.get_or_init(|| dexhand::model::load_model("shadow").expect("the built-in hand loads"))
}

/// A random in-limit configuration of `model`.
pub fn configuration(model: &HandModel, rng: &mut Rng) -> Vec<f64> {
    model
        .lower()
        .iter()
        .zip(model.upper())
        .map(|(l, u)| l * (1.0 - rng.uniform()) + u * rng.uniform())
        .map(|x| x.clamp(-3.0, 3.0))
        .collect()
}

/// The fingertip positions of `model` at a random in-limit configuration.
fn reachable(model: &HandModel, rng: &mut Rng) -> (Vec<f64>, Vec<[f64; 3]>) {
    let mut q = configuration(model, rng);
    for (j, v) in q.iter_mut().enumerate() {
        *v = v.clamp(model.lower()[j], model.upper()[j]);
    }
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, &q).expect("an in-limit configuration");
    let p = (0..model.n_tips())
        .map(|t| {
            let v = data.tip_position(t);
            [v.x, v.y, v.z]
        })
        .collect();
    (q, p)
}

/// One JSONL problem for the built-in hand: some tips targeted at reachable positions, as a
/// bare `[x, y, z]` or an object with an orientation, a direction (and axis) or a weight;
/// sometimes a `q0`.
pub fn problem(rng: &mut Rng) -> Json {
    let model = shadow();
    let (q, p) = reachable(model, rng);
    let mut targets = Vec::new();
    for (t, pt) in p.iter().enumerate() {
        if targets.is_empty() && t + 1 < model.n_tips() && rng.chance(0.4) {
            continue;
        }
        if !targets.is_empty() && rng.chance(0.3) {
            continue;
        }
        let pos = Json::nums(pt);
        let value = match rng.below(6) {
            0..=2 => pos,
            3 => {
                let u = rng.unit();
                let a = rng.range(0.0, 3.0);
                let (s, c) = (a / 2.0).sin_cos();
                Json::Obj(vec![
                    ("position".into(), pos),
                    (
                        "orientation".into(),
                        Json::nums(&[c, s * u[0], s * u[1], s * u[2]]),
                    ),
                ])
            }
            4 => {
                let mut o = vec![
                    ("position".into(), pos),
                    ("direction".into(), Json::nums(&rng.unit())),
                ];
                if rng.chance(0.5) {
                    o.push(("axis".into(), Json::nums(&rng.unit())));
                }
                Json::Obj(o)
            }
            _ => Json::Obj(vec![
                ("position".into(), pos),
                ("weight".into(), Json::num(rng.range(0.1, 3.0))),
            ]),
        };
        targets.push((model.tip_names()[t].clone(), value));
    }
    let mut top = vec![("targets".to_string(), Json::Obj(targets))];
    if rng.chance(0.3) {
        let q0: Vec<(String, Json)> = (0..model.dof())
            .filter(|_| rng.chance(0.3))
            .map(|j| (model.joint_names()[j].clone(), Json::num(q[j])))
            .collect();
        top.push(("q0".into(), Json::Obj(q0)));
    }
    Json::Obj(top)
}

/// 1 to 6 problems.
pub fn problems(rng: &mut Rng) -> Vec<Json> {
    (0..1 + rng.below(6)).map(|_| problem(rng)).collect()
}

/// A random matrix (1 to 8 rows and columns) of cells as text: ordinary values, integers,
/// zeros, and now and then a tiny or large one.
pub fn matrix(rng: &mut Rng) -> Vec<Vec<String>> {
    let (m, n) = (1 + rng.below(8), 1 + rng.below(8));
    (0..m)
        .map(|_| {
            (0..n)
                .map(|_| match rng.below(10) {
                    0 => "0".to_string(),
                    1 => format!("{}", rng.below(20) as i64 - 10),
                    2 => format!("{:e}", rng.range(-1.0, 1.0) * 1e-12),
                    3 => format!("{:e}", rng.range(-1.0, 1.0) * 1e12),
                    _ => format!("{}", rng.range(-1.0, 1.0)),
                })
                .collect()
        })
        .collect()
}

/// CSV text of `cells`.
pub fn csv_text(cells: &[Vec<String>]) -> Vec<u8> {
    let mut s = String::new();
    for row in cells {
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s.into_bytes()
}

/// A `--q` value: a full comma list in joint order, or some NAME=VALUE pairs.
pub fn q_text(rng: &mut Rng) -> String {
    let model = shadow();
    let q = configuration(model, rng);
    if rng.chance(0.5) {
        q.iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(",")
    } else {
        (0..model.dof())
            .filter(|_| rng.chance(0.3))
            .map(|j| format!("{}={:.4}", model.joint_names()[j], q[j]))
            .collect::<Vec<_>>()
            .join(",")
    }
}

/// A `--targets` value: reachable positions, some with `@quaternion` or `^direction`.
pub fn targets_text(rng: &mut Rng) -> String {
    let model = shadow();
    let (_, p) = reachable(model, rng);
    let mut items = Vec::new();
    for (t, pt) in p.iter().enumerate() {
        if !items.is_empty() && rng.chance(0.4) {
            continue;
        }
        let mut s = format!(
            "{}={:.5},{:.5},{:.5}",
            model.tip_names()[t],
            pt[0],
            pt[1],
            pt[2]
        );
        match rng.below(5) {
            0 => s.push_str("@1,0,0,0"),
            1 => {
                let u = rng.unit();
                s.push_str(&format!("^{:.3},{:.3},{:.3}", u[0], u[1], u[2]));
            }
            _ => {}
        }
        items.push(s);
    }
    items.join(";")
}
