//! `dexhand fk`.

use super::ModelArg;
use anyhow::{bail, Context};
use dexhand::kinematics::{forward_kinematics, parse_configuration};
use dexhand::{HandData, HandModel};
use serde_json::json;

/// Arguments of `dexhand fk`.
#[derive(clap::Args, Debug)]
pub struct FkArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Configuration: a comma list in model joint order (every joint, or only the independent
    /// ones), or NAME=VALUE pairs (rad; joints not named are 0). Mimic followers not given
    /// are derived from their leaders; a follower given must agree with its leader. Default
    /// (no --q): all independent joints 0. A value outside its joint's limits is used as
    /// given (FK of any finite q is defined), with a warning on stderr.
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Print JSON: {"tips": [{"name", "position": [x, y, z], "orientation": [w, x, y, z]}],
    /// "warnings": [...]} in metres; the orientation is the tip frame's unit quaternion (world
    /// frame), as `ik --targets "TIP=x,y,z@qw,qx,qy,qz"` takes it; "warnings" (present when
    /// there are any) names each joint out of its limits.
    #[arg(long)]
    json: bool,
}

/// Runs `dexhand fk`.
pub fn run(args: FkArgs) -> anyhow::Result<()> {
    let model = args.model.load()?;
    let q = match &args.q {
        Some(text) => parse_configuration(&model, text).context("reading --q")?,
        None => {
            let mut q = vec![0.0; model.dof()];
            dexhand::kinematics::derive_followers(&model, &mut q);
            q
        }
    };
    let warnings = limit_warnings(&model, &q);
    for w in &warnings {
        eprintln!("warning: --q {w}");
    }
    let mut data = HandData::new(&model);
    forward_kinematics(&model, &mut data, &q)?;
    if let Some(t) =
        (0..model.n_tips()).find(|&t| !data.tip_position(t).iter().all(|v| v.is_finite()))
    {
        bail!(
            "--q: the position of {} is not finite (prismatic joint values too large?)",
            model.tip_names()[t]
        );
    }
    let tips: Vec<_> = (0..model.n_tips())
        .map(|t| {
            let p = data.tip_position(t);
            let q = nalgebra::UnitQuaternion::from_rotation_matrix(&data.tip_poses[t].rotation);
            json!({
                "name": model.tip_names()[t],
                "position": [p.x, p.y, p.z],
                "orientation": [q.w, q.i, q.j, q.k],
            })
        })
        .collect();
    if args.json {
        let mut out = json!({ "tips": tips });
        if !warnings.is_empty() {
            out["warnings"] = json!(warnings);
        }
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{:<10} {:>10} {:>10} {:>10}   (mm, {} root frame)",
            "tip",
            "x",
            "y",
            "z",
            model.name()
        );
        for t in 0..model.n_tips() {
            let p = data.tip_position(t) * 1e3;
            println!(
                "{:<10} {:>10.3} {:>10.3} {:>10.3}",
                model.tip_names()[t],
                p.x,
                p.y,
                p.z
            );
        }
    }
    Ok(())
}

/// One message per joint of `q` outside its limits, naming the joint, the value and the
/// limits (rad, or m for a prismatic joint).
pub fn limit_warnings(model: &HandModel, q: &[f64]) -> Vec<String> {
    (0..model.dof())
        .filter(|&j| !model.is_continuous(j))
        .filter(|&j| !(model.lower()[j]..=model.upper()[j]).contains(&q[j]))
        .map(|j| {
            format!(
                "{} = {} is outside its limits [{:.4}, {:.4}]",
                model.joint_names()[j],
                q[j],
                model.lower()[j],
                model.upper()[j]
            )
        })
        .collect()
}
