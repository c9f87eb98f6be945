//! `dexhand view`: play a recorded run back in the browser (see the `dexhand-view` crate).

use anyhow::Result;
use clap::Args;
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
}

/// Runs `dexhand view`.
pub fn run(args: ViewArgs) -> Result<()> {
    if args.export {
        let path = dexhand_view::export_page(&args.dir)?;
        println!("wrote {}", path.display());
        return Ok(());
    }
    let server = dexhand_view::ViewServer::bind(&args.dir, args.port)?;
    println!(
        "dexhand view: {} at {} (Ctrl-C to stop)",
        args.dir.display(),
        server.url()
    );
    server.serve_forever();
    Ok(())
}
