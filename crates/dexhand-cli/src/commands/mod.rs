//! One file per subcommand.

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
