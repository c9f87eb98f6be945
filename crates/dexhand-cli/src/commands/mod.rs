//! One file per subcommand; the argument types and steps that several share are here.

pub mod bench;
pub mod control;
pub mod demo;
pub mod fk;
pub mod ik;
pub mod model;
pub mod problems;
pub mod record;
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
    /// Loads the model.
    pub fn load(&self) -> anyhow::Result<HandModel> {
        dexhand::model::load_model(&self.model)
            .with_context(|| format!("loading model '{}'", self.model))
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
