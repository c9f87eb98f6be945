//! `dexhand view`: play a recorded run, or a retargeted run, back in the browser (see the
//! `dexhand-view` crate).

use super::ModelArg;
use anyhow::{bail, Result};
use clap::Args;
use dexhand_view::{ModelGeometry, RetargetSource, ViewSource};
use std::path::{Path, PathBuf};

/// Arguments of `dexhand view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A run's output folder (it holds recording.json), e.g. out/run/grasp-sphere-closed, or
    /// a retargeted run: the JSON-lines output of `dexhand retarget` (one line per frame).
    path: PathBuf,
    /// With a retargeted run: its input, the human keypoints (JSON lines, one frame per
    /// output line), drawn beside the robot hand.
    #[arg(long, value_name = "FILE")]
    keypoints: Option<PathBuf>,
    /// Port on 127.0.0.1 (0: any free port); not with `--export`.
    #[arg(long, default_value_t = 8765, conflicts_with = "export")]
    port: u16,
    /// Write one self-contained file that works offline instead of serving: DIR/viewer.html
    /// for a run folder, NAME.viewer.html next to a retargeted run's NAME.jsonl.
    #[arg(long)]
    export: bool,
    /// For a run folder: the hand's URDF or MJCF file, whose meshes and primitives are drawn
    /// on the recorded joints (matched by name, `FFJ3` = `rh_FFJ3`); without it, a stick
    /// figure. For a retargeted run: the model it was solved for, as `--model` of the other
    /// commands takes it (default: the built-in shadow); a URDF or MJCF file's meshes and
    /// primitives are drawn too.
    #[arg(long, value_name = "FILE|NAME")]
    model: Option<String>,
    /// A folder to look up `package://NAME/...` meshes in (the package itself or a folder
    /// holding it; repeatable); searched before the model file's ancestors.
    #[arg(long, value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Leave the mesh files out (primitives and the stick figure only): a small export.
    #[arg(long)]
    no_meshes: bool,
}

/// The file part of a model spec, when it is a URDF or MJCF file (`FILE.xml#TIPS` -> FILE).
fn visual_file(spec: &str) -> Option<&Path> {
    let file = match spec.rsplit_once('#') {
        Some((f, _)) if f.to_ascii_lowercase().ends_with(".xml") => f,
        _ => spec,
    };
    let ext = Path::new(file).extension()?.to_str()?.to_ascii_lowercase();
    matches!(ext.as_str(), "urdf" | "xml").then_some(Path::new(file))
}

/// Runs `dexhand view`.
pub fn run(args: ViewArgs) -> Result<()> {
    let load_geometry =
        |file: &Path| ModelGeometry::load(file, &args.package_path, !args.no_meshes);
    let (source, geometry) = if args.path.is_dir() {
        if let Some(k) = &args.keypoints {
            bail!(
                "--keypoints {} is for a retargeted run (a JSON-lines file), and {} is a run folder",
                k.display(),
                args.path.display()
            );
        }
        let geometry = match &args.model {
            Some(file) => Some(load_geometry(Path::new(file))?),
            None => None,
        };
        (ViewSource::Folder(args.path.clone()), geometry)
    } else if args.path.is_file() {
        let spec = args.model.clone().unwrap_or_else(|| "shadow".into());
        let model = ModelArg {
            model: spec.clone(),
        }
        .load()?;
        let geometry = match visual_file(&spec) {
            Some(file) => Some(load_geometry(file)?),
            None => None,
        };
        let source = RetargetSource {
            output: args.path.clone(),
            keypoints: args.keypoints.clone(),
            model,
        };
        (ViewSource::Retarget(Box::new(source)), geometry)
    } else {
        bail!(
            "{} is not a folder (a run folder) or a file (a retargeted run): it does not exist",
            args.path.display()
        );
    };
    if args.export {
        let e = dexhand_view::export_source(&source, geometry.as_ref())?;
        for note in &e.notes {
            eprintln!("note: {note}");
        }
        println!(
            "wrote {} ({:.1} MB, {} mesh file{} embedded)",
            e.path.display(),
            e.bytes as f64 / 1e6,
            e.meshes,
            if e.meshes == 1 { "" } else { "s" }
        );
        return Ok(());
    }
    let server = dexhand_view::ViewServer::bind_source(source, args.port, geometry)?;
    for note in server.notes() {
        eprintln!("note: {note}");
    }
    println!(
        "dexhand view: {} at {} (Ctrl-C to stop)",
        args.path.display(),
        server.url()
    );
    server.serve_forever();
    Ok(())
}
