//! Hand models: an immutable kinematic tree ([`HandModel`]), built and checked by one
//! [`HandBuilder`] from any source (the built-in tables in [`builtin`], DH table files in
//! [`io::dh`], URDF files in [`io::urdf`], MuJoCo MJCF files in [`io::mjcf`]).
//!
//! The tree is stored as flat index arrays in topological order (`parent[i] < i`), as in
//! Pinocchio's `Model` and MuJoCo's `mjModel`. Each joint has one scalar coordinate.

pub mod builder;
pub mod builtin;
mod hand_model;
pub mod io;
mod mimic;
pub mod visual;

pub use builder::{HandBuilder, JointSpec, TipSpec};
pub use hand_model::{Coupling, HandModel, JointKind};
pub use mimic::Follow;
pub use visual::{load_visuals, VisualError, VisualModel, VisualOptions};

use crate::error::ModelError;
use std::path::Path;

/// Loads a model from a specification string, as the CLI's `--model` takes it.
///
/// - a built-in name (see [`builtin::NAMES`]): `shadow` (the default), `thesis`, `thesis-ff`,
///   `thesis-printed-ff`;
/// - `FILE.urdf`: a URDF file; fingertips are the leaf links (see [`io::urdf`]);
/// - `FILE.toml[#TABLE[:CHAINS]]`: a DH table file in the format of `shadow_hand_dh.toml`;
///   `TABLE` is `official` (default), `interpreted` or `printed`, `CHAINS` a comma list of
///   chain names (`FF,MF,RF,LF,TH`; default all);
/// - `FILE.xml[#TIPS]`: a MuJoCo MJCF file (see [`io::mjcf`]); `TIPS` names the fingertips as
///   `NAME=SITE_OR_BODY[@x,y,z];...` (offset in m in that frame, see
///   [`io::mjcf::MjcfOptions::parse`]); default: the sites of the finger ends, or their last
///   bodies.
///
/// # Errors
/// A [`ModelError`] naming the file and what is wrong with it; [`ModelError::BadSpec`] for a
/// DH chain list that is empty or has an empty name.
pub fn load_model(spec: &str) -> Result<HandModel, ModelError> {
    if let Some(model) = builtin::by_name(spec) {
        return model;
    }
    let (path_part, selector) = match spec.rsplit_once('#') {
        Some((p, s))
            if p.to_ascii_lowercase().ends_with(".toml")
                || p.to_ascii_lowercase().ends_with(".xml") =>
        {
            (p, Some(s))
        }
        _ => (spec, None),
    };
    let path = Path::new(path_part);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("urdf") => io::urdf::load_urdf(path, None),
        Some("xml") => {
            let options = match selector {
                None => io::mjcf::MjcfOptions::default(),
                Some(tips) => io::mjcf::MjcfOptions::parse(tips, path)?,
            };
            io::mjcf::load_mjcf(path, &options)
        }
        Some("toml") => {
            let (table, chains) = match selector {
                None => (io::dh::DhTableKind::Official, None),
                Some(sel) => {
                    let (t, c) = match sel.split_once(':') {
                        Some((t, c)) => (t, Some(c)),
                        None => (sel, None),
                    };
                    let table =
                        io::dh::DhTableKind::parse(t).ok_or_else(|| ModelError::UnknownName {
                            what: "DH table (official, interpreted, printed)",
                            name: t.to_string(),
                        })?;
                    let chains = c.map(|c| chain_list(c, spec)).transpose()?;
                    (table, chains)
                }
            };
            io::dh::load_dh_file(path, table, chains.as_deref())
        }
        _ => Err(ModelError::UnknownFormat {
            path: path.to_path_buf(),
            builtins: builtin::NAMES.join(", "),
        }),
    }
}

/// The `CHAINS` of a DH specification `FILE.toml#TABLE:CHAINS`: a comma list of non-empty
/// names.
///
/// # Errors
/// [`ModelError::BadSpec`] naming `spec` for an empty list or an empty name in it.
fn chain_list(list: &str, spec: &str) -> Result<Vec<String>, ModelError> {
    let bad = |reason: &str| ModelError::BadSpec {
        spec: spec.to_string(),
        reason: format!("{reason} (expected TABLE:CHAIN[,CHAIN...], e.g. official:FF,TH)"),
    };
    if list.trim().is_empty() {
        return Err(bad("the chain list after ':' is empty"));
    }
    let chains: Vec<String> = list.split(',').map(|s| s.trim().to_string()).collect();
    if chains.iter().any(String::is_empty) {
        return Err(bad("the chain list has an empty name"));
    }
    Ok(chains)
}
