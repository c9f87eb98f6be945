//! `dexhand fk`.

use super::ModelArg;
use anyhow::Context;
use dexhand::kinematics::{forward_kinematics, parse_configuration};
use dexhand::HandData;
use serde_json::json;

/// Arguments of `dexhand fk`.
#[derive(clap::Args, Debug)]
pub struct FkArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Configuration: a comma list in model joint order, or NAME=VALUE pairs (rad; joints not
    /// named are 0). Default: all zeros.
    #[arg(long, default_value = "", allow_hyphen_values = true)]
    q: String,
    /// Print JSON: {"tips": [{"name", "position": [x, y, z], "orientation": [w, x, y, z]}]}
    /// in metres; the orientation is the tip frame's unit quaternion (world frame), as
    /// `ik --targets "TIP=x,y,z@qw,qx,qy,qz"` takes it.
    #[arg(long)]
    json: bool,
}

/// Runs `dexhand fk`.
pub fn run(args: FkArgs) -> anyhow::Result<()> {
    let model = args.model.load()?;
    let q = parse_configuration(&model, &args.q).context("reading --q")?;
    let mut data = HandData::new(&model);
    forward_kinematics(&model, &mut data, &q)?;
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
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "tips": tips }))?
        );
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
