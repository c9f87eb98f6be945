//! `dexhand model info`.

use super::ModelArg;
use dexhand::model::Coupling;
use serde_json::json;

/// Arguments of `dexhand model`.
#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    #[command(subcommand)]
    action: ModelAction,
}

#[derive(clap::Subcommand, Debug)]
enum ModelAction {
    /// List joints (name, lower, upper, velocity limit, parent), fingertips and couplings.
    Info {
        #[command(flatten)]
        model: ModelArg,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// Runs `dexhand model ...`.
pub fn run(args: ModelArgs) -> anyhow::Result<()> {
    let ModelAction::Info { model, json } = args.action;
    let m = model.load()?;
    let name = |j: Option<usize>| j.map(|p| m.joint_names()[p].clone());
    let couplings: Vec<serde_json::Value> = m
        .couplings()
        .iter()
        .map(|c| match *c {
            Coupling::Underactuated { distal, middle } => json!({
                "kind": "underactuated",
                "distal": m.joint_names()[distal],
                "middle": m.joint_names()[middle],
                "relation": format!("{} <= {}, one motor drives their sum", m.joint_names()[distal], m.joint_names()[middle]),
            }),
            Coupling::Mimic { follower, leader, multiplier, offset } => json!({
                "kind": "mimic",
                "follower": m.joint_names()[follower],
                "leader": m.joint_names()[leader],
                "multiplier": multiplier,
                "offset": offset,
                "relation": format!("{} = {multiplier} * {} + {offset}", m.joint_names()[follower], m.joint_names()[leader]),
            }),
        })
        .collect();
    if json {
        let joints: Vec<_> = (0..m.dof())
            .map(|j| {
                let mut joint = json!({
                    "name": m.joint_names()[j],
                    "type": joint_type(&m, j),
                    "lower": m.lower()[j],
                    "upper": m.upper()[j],
                    "velocity": m.velocity_limits()[j],
                    "velocity_given": m.velocity_limit_given(j),
                    "parent": name(m.parent(j)),
                });
                // a range cut by mimic followers (infinite bounds, unbounded, are left out)
                let (lo, hi) = (m.coupled_lower()[j], m.coupled_upper()[j]);
                if lo.is_finite() && hi.is_finite() && (lo != m.lower()[j] || hi != m.upper()[j]) {
                    joint["coupled_range"] = json!([lo, hi]);
                }
                joint
            })
            .collect();
        let tips: Vec<_> = (0..m.n_tips())
            .map(|t| {
                json!({
                    "name": m.tip_names()[t],
                    "parent": name(m.tip_parent(t)),
                    "support": m.support(t).iter().map(|&j| m.joint_names()[j].clone()).collect::<Vec<_>>(),
                })
            })
            .collect();
        let out = json!({
            "name": m.name(),
            "dof": m.dof(),
            "independent": m.independent_joints().iter().map(|&j| m.joint_names()[j].clone()).collect::<Vec<_>>(),
            "followers": followers(&m),
            "joints": joints,
            "tips": tips,
            "couplings": couplings,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "model {}: {} joints ({} independent), {} fingertips",
        m.name(),
        m.dof(),
        m.independent_joints().len(),
        m.n_tips()
    );
    println!(
        "{:<4} {:<10} {:>10} {:>10} {:>9}  {:<10}",
        "#", "joint", "lower", "upper", "velocity", "parent"
    );
    for j in 0..m.dof() {
        let unit = match joint_type(&m, j) {
            "prismatic" => "m",
            "continuous" => "rad, continuous",
            _ => "rad",
        };
        // a velocity limit the file does not give is the default, marked *
        let given = if m.velocity_limit_given(j) { " " } else { "*" };
        println!(
            "{:<4} {:<10} {:>10.4} {:>10.4} {:>8.2}{given}  {:<10} {}",
            j,
            m.joint_names()[j],
            m.lower()[j],
            m.upper()[j],
            m.velocity_limits()[j],
            name(m.parent(j)).unwrap_or_else(|| "(base)".into()),
            unit
        );
    }
    if (0..m.dof()).any(|j| !m.velocity_limit_given(j)) {
        println!("* velocity limit not in the file: the default (2 rad/s, 0.1 m/s)");
    }
    println!("fingertips:");
    for t in 0..m.n_tips() {
        let support: Vec<&str> = m
            .support(t)
            .iter()
            .map(|&j| m.joint_names()[j].as_str())
            .collect();
        println!("  {:<10} on {}", m.tip_names()[t], support.join(" "));
    }
    if !couplings.is_empty() {
        println!("couplings:");
        for c in &couplings {
            match c.get("relation") {
                Some(r) => println!("  {}", r.as_str().unwrap_or_default()),
                None => println!("  {c}"),
            }
        }
    }
    Ok(())
}

/// `revolute`, `continuous` or `prismatic`.
fn joint_type(m: &dexhand::HandModel, j: usize) -> &'static str {
    if !m.kinds()[j].is_revolute() {
        "prismatic"
    } else if m.is_continuous(j) {
        "continuous"
    } else {
        "revolute"
    }
}

/// Each follower with its independent joint and the composed relation (chains resolved).
fn followers(m: &dexhand::HandModel) -> Vec<serde_json::Value> {
    (0..m.dof())
        .filter_map(|j| {
            m.follow(j).map(|f| {
                json!({
                    "name": m.joint_names()[j],
                    "leader": m.joint_names()[f.leader],
                    "multiplier": f.multiplier,
                    "offset": f.offset,
                })
            })
        })
        .collect()
}
