//! `dexhand view`: play a recorded run back in the browser (see the `dexhand-view` crate).

use anyhow::Result;
use clap::Args;
use dexhand_view::ModelGeometry;
use std::path::PathBuf;

/// Arguments of `dexhand view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A run's output folder (it holds recording.json), e.g. out/run/grasp-sphere-closed.
    dir: PathBuf,
    /// Port on 127.0.0.1 (0: any free port); not with `--export`.
    #[arg(long, default_value_t = 8765, conflicts_with = "export")]
    port: u16,
    /// Write DIR/viewer.html (one self-contained file that works offline) instead of serving.
    #[arg(long)]
    export: bool,
    /// The hand's URDF or MJCF file: its meshes and primitives are drawn on the recorded
    /// joints (matched by name, `FFJ3` = `rh_FFJ3`); without it, a stick figure.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// A folder to look up `package://NAME/...` meshes in (the package itself or a folder
    /// holding it; repeatable); searched before the model file's ancestors.
    #[arg(long, value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Leave the mesh files out (primitives and the stick figure only): a small export.
    #[arg(long)]
    no_meshes: bool,
}

/// Runs `dexhand view`.
pub fn run(args: ViewArgs) -> Result<()> {
    let geometry = match &args.model {
        Some(path) => Some(ModelGeometry::load(
            path,
            &args.package_path,
            !args.no_meshes,
        )?),
        None => None,
    };
    if args.export {
        let e = dexhand_view::export_page_with(&args.dir, geometry.as_ref())?;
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
    let server = dexhand_view::ViewServer::bind_with(&args.dir, args.port, geometry)?;
    for note in server.notes() {
        eprintln!("note: {note}");
    }
    println!(
        "dexhand view: {} at {} (Ctrl-C to stop)",
        args.dir.display(),
        server.url()
    );
    server.serve_forever();
    Ok(())
}
