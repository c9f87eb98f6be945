//! MJCF (MuJoCo XML) loader: the subset robot hands use, parsed with `quick-xml` into one
//! [`HandBuilder`].
//!
//! Read:
//! - `<include file>` anywhere: replaced by the children of the included file's `<mujoco>`
//!   element; the path is relative to the directory of the main file (MuJoCo's rule);
//! - `<compiler angle="degree|radian" eulerseq="xyz" autolimits>`: MuJoCo's defaults (degrees,
//!   `xyz`, autolimits on). Angles in degrees are `euler`, `axisangle`, and a hinge's `range`
//!   and `ref`; quaternions and slide ranges are never converted;
//! - `<default>` classes, nested (a class inherits its parent's `joint` and `site` defaults),
//!   the top-level one being `main`; an element takes its own `class`, else the nearest
//!   enclosing `childclass` (of a `<body>` or `<frame>`, the element's own body included),
//!   else `main`;
//! - the `<worldbody>` tree: `<body>` and `<frame>` poses from `pos` and one of `quat`
//!   (`w x y z`, normalised), `axisangle`, `euler` (per `eulerseq`: lower case about the moving
//!   axes, upper case about the fixed ones), `xyaxes`, `zaxis`;
//! - `<joint>` of type `hinge` (the default) or `slide` with `axis` (default `0 0 1`), `pos`
//!   (a point of the axis in the body frame), `range`, `limited` and `ref`. A body's joints act
//!   in file order, each about its own anchor, as in `mj_kinematics`:
//!   `X_body(q) = X_body0 T(p_1) R(a_1, q_1 - ref_1) T(-p_1) T(p_2) ...`. A hinge without limits
//!   gets `[-pi, pi]` (one turn, as for a URDF continuous joint); a slide needs a range.
//!   `ball`, `free` and `<freejoint>` are refused ([`ModelError::UnsupportedJoint`]);
//! - `<site>`: fingertips (see below);
//! - couplings: a `<tendon><fixed>` over two joints, one the parent of the other, with equal
//!   positive coefficients (the Shadow Hand's `J0 = J1 + J2`, one motor) is
//!   [`crate::model::Coupling::Underactuated`] with the child as the distal joint; an
//!   `<equality><joint joint1 joint2 polycoef="c0 c1 0 0 0">` is
//!   [`crate::model::Coupling::Mimic`] `q1 = c1 q2 + c0`. Other tendons are transmissions,
//!   not kinematic relations, and are not read. Every other active equality (`connect`,
//!   `weld`, a nonlinear polynomial, a joint held at a constant) is refused
//!   ([`ModelError::UnsupportedConstraint`], naming it): a model never loads with a loop
//!   closure dropped.
//!
//! Everything else (geoms, inertials, assets, actuators, sensors...) does not change the
//! kinematics and is skipped.
//!
//! **Fingertips.** By default: every named `<site>` carried by a *finger-end* joint (a moving
//! joint with no moving descendant), named after the site; a finger-end joint that carries no
//! site gives one tip at the frame of its deepest body, named after that body. Sites on the
//! palm (the Menagerie's `grasp_site`) are not tips. [`MjcfOptions::tips`] names the tips
//! instead, each as a site or body plus an offset in its frame, which is how a model without
//! fingertip sites (the Menagerie Shadow Hand) gets its real fingertips:
//! `right_hand.xml#fftip=rh_ffdistal@0,0,0.026;...` (see [`MjcfOptions::parse`]).
//!
//! Every number must be finite, every `pos` within [`crate::model::io::MAX_LENGTH`] per
//! coordinate; every joint needs a name (dexhand addresses joints by name).
//!
//! **Caps.** The element tree is built, walked and dropped with explicit stacks, so any body
//! nesting depth is safe (a chain of 10,000 nested bodies loads on a 2 MiB thread stack), and
//! every step is linear in the size of the files. What a file may hold is capped:
//!
//! | cap | value | error |
//! |---|---|---|
//! | size of the main file and its includes together | [`MAX_FILE_BYTES`](crate::model::io::MAX_FILE_BYTES) = 64 MiB | [`ModelError::LimitExceeded`] |
//! | XML elements of the main file and its includes together | [`MAX_XML_ELEMENTS`](crate::model::io::MAX_XML_ELEMENTS) = 1,000,000 | [`ModelError::LimitExceeded`] |
//! | include depth (an include inside an include ...) | [`MAX_INCLUDE_DEPTH`](crate::model::io::MAX_INCLUDE_DEPTH) = 32 | [`ModelError::LimitExceeded`] |
//! | includes expanded, over all files | [`MAX_INCLUDES`](crate::model::io::MAX_INCLUDES) = 1,000 | [`ModelError::LimitExceeded`] |
//!
//! An include of a file that is already being read (a cycle) is a
//! [`ModelError::BadAttribute`] "the file includes itself". [`HandBuilder::build`] applies the
//! caps on the model (joints, tips; see [`crate::model::io`]).
//!
//! Parts: this file holds the options and the entry points; `xml` the element tree read by
//! `quick-xml`; `include` the splicing of `<include>`; `attrs` numbers, words, the compiler
//! settings and the lookup through default classes; `orientation` the poses (`pos` and the
//! five orientation attributes); `defaults` the `<default>` classes; `tree` the walk of the
//! body and frame tree; `joint` one `<joint>`; `tips` the fingertips; `couplings` the tendon
//! and equality couplings.

mod attrs;
mod couplings;
mod defaults;
mod include;
mod joint;
mod orientation;
mod tips;
mod tree;
mod xml;

use crate::error::ModelError;
use crate::model::builder::{HandBuilder, TipSpec};
use crate::model::io::{check_text_size, read_model_file};
use crate::model::HandModel;
use attrs::Compiler;
use couplings::read_couplings;
use defaults::read_defaults;
use include::Includes;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;
use std::rc::Rc;
use tree::Walker;
use xml::parse_xml;

/// A fingertip chosen by the caller: a site's or body's frame moved by `offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfTip {
    /// Tip name in the model (e.g. `fftip`).
    pub name: String,
    /// A `<site>` name, or else a `<body>` name.
    pub frame: String,
    /// Offset of the tip in that frame (m); the tip keeps the frame's orientation.
    pub offset: Vector3<f64>,
}

/// Options of the MJCF loader.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MjcfOptions {
    /// The fingertips; `None`: the default rule of the module doc.
    pub tips: Option<Vec<MjcfTip>>,
}

impl MjcfOptions {
    /// Parses the tip list of a model specification, `NAME=FRAME[@x,y,z];...` (offsets in m),
    /// e.g. `fftip=rh_ffdistal@0,0,0.026;thtip=rh_thdistal@0,0,0.0275`.
    ///
    /// # Errors
    /// [`ModelError::Malformed`] naming the entry (`path` only names the model in it).
    pub fn parse(text: &str, path: &Path) -> Result<Self, ModelError> {
        let bad = |item: &str, why: &str| ModelError::Malformed {
            path: path.to_path_buf(),
            message: format!("tip '{item}': {why} (expected NAME=SITE_OR_BODY[@x,y,z])"),
        };
        let mut tips = Vec::new();
        for item in text.split(';').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, rest) = item.split_once('=').ok_or_else(|| bad(item, "no '='"))?;
            let (frame, offset) = match rest.split_once('@') {
                None => (rest, Vector3::zeros()),
                Some((f, o)) => {
                    let v: Vec<f64> = o
                        .split(',')
                        .map(|x| x.trim().parse::<f64>())
                        .collect::<Result<_, _>>()
                        .map_err(|e| bad(item, &format!("offset: {e}")))?;
                    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                        return Err(bad(item, "the offset needs 3 finite numbers"));
                    }
                    (f, Vector3::new(v[0], v[1], v[2]))
                }
            };
            let (name, frame) = (name.trim(), frame.trim());
            if name.is_empty() || frame.is_empty() {
                return Err(bad(item, "empty name"));
            }
            tips.push(MjcfTip {
                name: name.to_string(),
                frame: frame.to_string(),
                offset,
            });
        }
        if tips.is_empty() {
            return Err(bad(text, "no tip given"));
        }
        Ok(Self { tips: Some(tips) })
    }
}

/// Reads an MJCF file (and its includes) and builds the model.
///
/// # Errors
/// [`ModelError::Io`] for an unreadable file or include (naming it),
/// [`ModelError::LimitExceeded`] beyond a cap of the module doc,
/// [`ModelError::Malformed`] for invalid XML or a root that is not `<mujoco>`,
/// [`ModelError::MissingAttribute`], [`ModelError::BadAttribute`] (bad numbers, counts or
/// words), [`ModelError::UnsupportedJoint`], [`ModelError::UnknownName`] (a class, tendon
/// joint or tip frame that does not exist), and the checks of [`HandBuilder::build`].
/// An error whose message names no file comes as [`ModelError::InFile`] naming `path`.
pub fn load_mjcf(path: &Path, options: &MjcfOptions) -> Result<HandModel, ModelError> {
    let text = read_model_file(path, 0)?;
    parse_mjcf_str(&text, path, options)
        .and_then(HandBuilder::build)
        .map_err(|e| e.in_file(path))
}

/// Parses MJCF text into a builder; `path` names the source in errors and locates includes
/// (relative to its directory).
///
/// # Errors
/// As [`load_mjcf`], without the [`ModelError::InFile`] wrapper of the main file (an
/// element's error with a line is wrapped with its file and line).
pub fn parse_mjcf_str(
    text: &str,
    path: &Path,
    options: &MjcfOptions,
) -> Result<HandBuilder, ModelError> {
    check_text_size(text, path)?;
    let file = Rc::new(path.to_path_buf());
    let mut includes = Includes::new(path, text.len() as u64);
    let root = parse_xml(text, &file, &mut includes)?;
    if root.name != "mujoco" {
        return Err(ModelError::Malformed {
            path: path.to_path_buf(),
            message: format!("the root element is <{}>, not <mujoco>", root.name),
        });
    }

    let compiler = Compiler::read(&root)?;
    let mut classes = HashMap::new();
    for d in root.children.iter().filter(|c| c.name == "default") {
        read_defaults(d, &mut classes)?;
    }
    let mut walker = Walker {
        compiler,
        classes,
        joints: Vec::new(),
        has_moving_child: Vec::new(),
        bodies: Vec::new(),
        sites: Vec::new(),
    };
    for w in root.children.iter().filter(|c| c.name == "worldbody") {
        walker.walk(w)?;
    }

    let name = root
        .attr("model")
        .map(str::to_string)
        .or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "mjcf".into());
    let mut builder = HandBuilder::new(name);
    let joint_name = |j: Option<usize>| j.map(|j| walker.joints[j].name.clone());
    for j in &walker.joints {
        builder = builder.joint(j.clone());
    }
    for tip in walker.tips(options)? {
        builder = builder.tip(TipSpec {
            name: tip.0,
            parent: joint_name(tip.1),
            offset: tip.2,
        });
    }
    builder = read_couplings(&root, &walker, builder)?;
    Ok(builder)
}
