//! One file per subcommand; the argument types and steps that several share are here.

pub mod bench;
pub mod control;
pub mod demo;
mod demo_retarget;
pub mod fk;
pub mod ik;
pub mod model;
pub mod problems;
pub mod record;
pub mod retarget;
pub mod run;
pub mod scenario;
pub mod svd;
pub mod view;

use anyhow::Context;
use dexhand::HandModel;
use dexhand_experiments::chapter3::{
    run_experiment, Budget, Experiment, ExperimentOutput, ModelSource,
};
use dexhand_experiments::report::chapter3::{summary_text, write_experiment};
use std::io::Write;
use std::path::Path;

/// `--model [NAME|PATH]`: a built-in name or a model file; no value means the built-in hand.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArg {
    /// Hand model: a built-in name (shadow, thesis, thesis-ff, thesis-printed-ff), a URDF
    /// file, an MJCF file FILE.xml[#TIP=SITE_OR_BODY[@x,y,z];...] (default tips: the sites of
    /// the finger ends, else their last bodies), or a DH table
    /// FILE.toml[#official|interpreted|printed[:FF,MF,...]].
    #[arg(long, value_name = "NAME|PATH", num_args = 0..=1, default_value = "shadow", default_missing_value = "shadow")]
    pub model: String,
}

impl ModelArg {
    /// Loads the model; an error that does not name the model file says which model it is.
    pub fn load(&self) -> anyhow::Result<HandModel> {
        dexhand::model::load_model(&self.model).map_err(|e| {
            // `FILE.xml#TIP=...`: the loader's messages name FILE
            let file = self.model.split('#').next().unwrap_or(&self.model);
            naming_once(e, file, || format!("loading model '{}'", self.model))
        })
    }
}

/// `error` with the context `what()` unless its message (causes included) already names
/// `input`: a message names its input once.
pub fn naming_once(
    error: impl Into<anyhow::Error>,
    input: &str,
    what: impl FnOnce() -> String,
) -> anyhow::Error {
    let error = error.into();
    if format!("{error:#}").contains(input) {
        error
    } else {
        error.context(what())
    }
}

/// Checks, before a long run, that the output folder `dir` can be created and written: creates
/// it, writes and removes a probe file, then removes the folders it created (the command
/// creates them again when it writes its files). The error names the folder.
pub fn check_output_folder(dir: &Path) -> anyhow::Result<()> {
    // the folders that do not exist yet, deepest first
    let missing: Vec<&Path> = dir
        .ancestors()
        .take_while(|d| !d.as_os_str().is_empty() && std::fs::symlink_metadata(d).is_err())
        .collect();
    let probed = probe_output_folder(dir);
    for d in missing {
        let _ = std::fs::remove_dir(d);
    }
    probed
}

/// Creates `dir` and writes and removes a probe file in it.
fn probe_output_folder(dir: &Path) -> anyhow::Result<()> {
    if let Err(e) = std::fs::create_dir_all(dir) {
        // the system's "File exists" does not say which component is in the way
        if let Some(file) = dir.ancestors().find(|d| d.is_file()) {
            anyhow::bail!(
                "cannot create the output folder {}: {} is a file, not a folder",
                dir.display(),
                file.display()
            );
        }
        return Err(e)
            .with_context(|| format!("cannot create the output folder {}", dir.display()));
    }
    let probe = dir.join(format!(".dexhand-write-check-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("cannot write in the output folder {}", dir.display()))?;
    std::fs::remove_file(&probe)
        .with_context(|| format!("cannot write in the output folder {}", dir.display()))
}

/// Prints one `NAME DESCRIPTION` line per row, the names padded to `width`: the listing of
/// the `list` and `keys` subcommands.
pub fn print_listing<'a>(width: usize, rows: impl IntoIterator<Item = (&'a str, &'a str)>) {
    for (name, description) in rows {
        println!("{name:<width$} {description}");
    }
}

/// The chapter-3 budget of `--quick` (small) or the default one.
pub fn budget(quick: bool) -> Budget {
    if quick {
        Budget::quick()
    } else {
        Budget::default()
    }
}

/// Overrides of the chapter-4 runs under `--quick` (shorter simulations).
pub fn control_overrides(quick: bool) -> Vec<String> {
    if quick {
        vec!["duration=0.5".into()]
    } else {
        vec![]
    }
}

/// Runs one chapter-3 experiment with its progress on stderr, writes `out/NAME/` and prints
/// its summary.
pub fn run_chapter3(
    experiment: Experiment,
    source: Option<ModelSource>,
    budget: &Budget,
    out: &Path,
    plots: bool,
) -> anyhow::Result<ExperimentOutput> {
    let label = experiment.name();
    let mut last = -1i64;
    let mut progress = |f: f64| {
        let pct = (f * 100.0) as i64;
        if pct / 10 != last / 10 {
            last = pct;
            eprint!("\r{label}: {pct:3}%");
            let _ = std::io::stderr().flush();
        }
    };
    let o = run_experiment(experiment, source, budget, &mut progress)?;
    eprintln!();
    write_experiment(out, &o, plots)?;
    print!("{}", summary_text(&o));
    Ok(o)
}
