//! Denavit-Hartenberg tables: the in-memory [`DhTable`] and the TOML file format of
//! `shadow_hand_dh.toml`.
//!
//! Convention (docs/DESIGN.md section 0): standard (distal) DH,
//! `T_{i-1,i} = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`, with `theta_i = q_i` the
//! joint coordinate. Eq. 3.2 of the thesis prints three wrong entries of this matrix; dexhand
//! uses the textbook one. Row `i` of a chain rotates about `z_{i-1}`, so in the tree joint `i`
//! sits at frame `i-1` and the fixed part `Rz(offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)` of its
//! row places the next joint (or, for the last row, the fingertip). A joint named in several
//! chains (the wrist) is one joint of the tree: the chains must agree on its placement, parent
//! and limits; one chain names a joint once.
//!
//! **Checks and caps.** Every row is finite, with `|a|, |d| <=`
//! [`MAX_LENGTH`] (after the mm to m conversion) and
//! `|alpha|, |offset| <=` [`MAX_COORDINATE`] rad
//! ([`ModelError::ValueOutOfBounds`]); a `[coupling]` entry names joints of the table
//! ([`ModelError::InvalidCoupling`]). A file is at most
//! [`MAX_FILE_BYTES`](crate::model::io::MAX_FILE_BYTES) = 64 MiB and a table at most
//! [`MAX_JOINTS`] joints ([`ModelError::LimitExceeded`],
//! [`ModelError::ModelTooLarge`]); merging the chains is linear in the rows.

use crate::error::ModelError;
use crate::model::builder::{check_bound, HandBuilder, JointSpec, TipSpec};
use crate::model::io::{check_text_size, read_model_file, MAX_COORDINATE, MAX_JOINTS, MAX_LENGTH};
use crate::model::HandModel;
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// One DH row, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct DhRow {
    /// Name of the joint this row rotates (shared rows across chains carry one name).
    pub joint: String,
    /// Link length `a` (m).
    pub a: f64,
    /// Link offset `d` (m).
    pub d: f64,
    /// Link twist `alpha` (rad).
    pub alpha: f64,
    /// Constant added to the joint coordinate, `theta = q + offset` (rad).
    pub theta_offset: f64,
    /// Lower limit of `q` (rad).
    pub lower: f64,
    /// Upper limit of `q` (rad).
    pub upper: f64,
}

impl DhRow {
    /// Every number finite, the lengths within [`MAX_LENGTH`], the angles within
    /// [`MAX_COORDINATE`]; `chain` and `row` name the row in the error.
    ///
    /// # Errors
    /// [`ModelError::InvalidValue`] or [`ModelError::ValueOutOfBounds`] naming the entry.
    pub fn check(&self, chain: &str, row: usize) -> Result<(), ModelError> {
        let entries = [
            ("a (m)", self.a, MAX_LENGTH),
            ("d (m)", self.d, MAX_LENGTH),
            ("alpha (rad)", self.alpha, MAX_COORDINATE),
            ("theta offset (rad)", self.theta_offset, MAX_COORDINATE),
        ];
        for (what, value, bound) in entries {
            let context = || format!("DH chain '{chain}' row {row} ({}) {what}", self.joint);
            if !value.is_finite() {
                return Err(ModelError::InvalidValue {
                    context: context(),
                    value,
                });
            }
            check_bound(value, bound, context)?;
        }
        Ok(())
    }

    /// The fixed part of the row, `Rz(offset) Tz(d) Tx(a) Rx(alpha)`: the next frame in the
    /// joint's moving frame.
    pub fn fixed_transform(&self) -> IsometryMatrix3<f64> {
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), self.theta_offset);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), self.alpha);
        let t = rz * Vector3::new(self.a, 0.0, self.d);
        IsometryMatrix3::from_parts(Translation3::from(t), rz * rx)
    }
}

/// One serial chain from the base to a fingertip.
#[derive(Debug, Clone, PartialEq)]
pub struct DhChain {
    /// Chain name (`FF`, `MF`, `RF`, `LF`, `TH`).
    pub name: String,
    /// Name of the fingertip frame at the end of the chain.
    pub tip: String,
    /// Rows from the base outwards.
    pub rows: Vec<DhRow>,
}

/// A hand as a set of DH chains that share a base frame (and, by name, their first joints).
#[derive(Debug, Clone, PartialEq)]
pub struct DhTable {
    /// Model name.
    pub name: String,
    /// DH frame 0 in the model's world frame.
    pub base: IsometryMatrix3<f64>,
    /// The chains.
    pub chains: Vec<DhChain>,
    /// `(distal, middle)` pairs with `q[distal] <= q[middle]` driven by one motor.
    pub underactuated: Vec<(String, String)>,
    /// `(joint, limit)` velocity limits, rad/s (a file's `[velocity]` table); joints without
    /// one get [`crate::model::builder::DEFAULT_REVOLUTE_VELOCITY`].
    pub velocities: Vec<(String, f64)>,
}

impl DhTable {
    /// Merges the chains into one tree and returns its builder. Linear in the number of rows.
    ///
    /// # Errors
    /// [`ModelError::InconsistentSharedJoint`] when two chains place one named joint
    /// differently (the thesis's printed tables do this: their LF and TH wrist twist has the
    /// other sign, docs/DESIGN.md section 1), [`ModelError::SharedJointDisagrees`] when they
    /// give it different parents or limits, [`ModelError::RepeatedJointInChain`] for a joint
    /// named twice in one chain, [`ModelError::ValueOutOfBounds`] for a length beyond
    /// [`MAX_LENGTH`] or an angle beyond [`MAX_COORDINATE`], [`ModelError::ModelTooLarge`]
    /// beyond [`MAX_JOINTS`] joints.
    pub fn to_builder(&self) -> Result<HandBuilder, ModelError> {
        /// A joint as the first chain naming it defined it.
        struct Defined<'a> {
            chain: &'a str,
            parent: Option<&'a str>,
            placement: IsometryMatrix3<f64>,
            lower: f64,
            upper: f64,
        }
        let mut builder = HandBuilder::new(self.name.clone()).base(self.base);
        let mut defined: HashMap<&str, Defined> = HashMap::new();
        for chain in &self.chains {
            if chain.rows.is_empty() {
                return Err(ModelError::Empty("row in a DH chain"));
            }
            let mut rows_of: HashMap<&str, usize> = HashMap::with_capacity(chain.rows.len());
            let mut parent: Option<&str> = None;
            let mut placement = IsometryMatrix3::identity();
            for (r, row) in chain.rows.iter().enumerate() {
                if let Some(first_row) = rows_of.insert(row.joint.as_str(), r) {
                    return Err(ModelError::RepeatedJointInChain {
                        chain: chain.name.clone(),
                        joint: row.joint.clone(),
                        first_row,
                        second_row: r,
                    });
                }
                row.check(&chain.name, r)?;
                if let Some(prev) = defined.get(row.joint.as_str()) {
                    let disagree = |what: &str, first: String, second: String| {
                        ModelError::SharedJointDisagrees {
                            joint: row.joint.clone(),
                            detail: format!(
                                "{what}: {first} in chain '{}', {second} in chain '{}'",
                                prev.chain, chain.name
                            ),
                        }
                    };
                    let parent_name = |p: Option<&str>| match p {
                        Some(p) => format!("'{p}'"),
                        None => "the base".to_string(),
                    };
                    if prev.parent != parent {
                        return Err(disagree(
                            "parent",
                            parent_name(prev.parent),
                            parent_name(parent),
                        ));
                    }
                    let difference = isometry_difference(&prev.placement, &placement);
                    if difference > 1e-9 {
                        return Err(ModelError::InconsistentSharedJoint {
                            joint: row.joint.clone(),
                            first: prev.chain.to_string(),
                            second: chain.name.clone(),
                            difference,
                        });
                    }
                    if prev.lower != row.lower || prev.upper != row.upper {
                        return Err(disagree(
                            "limits (rad)",
                            format!("[{}, {}]", prev.lower, prev.upper),
                            format!("[{}, {}]", row.lower, row.upper),
                        ));
                    }
                } else {
                    if defined.len() == MAX_JOINTS {
                        return Err(ModelError::ModelTooLarge {
                            what: "joint count",
                            value: MAX_JOINTS as u64 + 1,
                            limit: MAX_JOINTS as u64,
                        });
                    }
                    builder = builder.joint(JointSpec {
                        name: row.joint.clone(),
                        parent: parent.map(str::to_string),
                        placement,
                        revolute: true,
                        axis: Vector3::z(),
                        lower: row.lower,
                        upper: row.upper,
                    });
                    defined.insert(
                        row.joint.as_str(),
                        Defined {
                            chain: &chain.name,
                            parent,
                            placement,
                            lower: row.lower,
                            upper: row.upper,
                        },
                    );
                }
                parent = Some(row.joint.as_str());
                placement = row.fixed_transform();
            }
            builder = builder.tip(TipSpec {
                name: chain.tip.clone(),
                parent: parent.map(str::to_string),
                offset: placement,
            });
        }
        // a pair of joints outside the chosen chains (a one-finger table) is not a coupling
        for (distal, middle) in &self.underactuated {
            if defined.contains_key(distal.as_str()) && defined.contains_key(middle.as_str()) {
                builder = builder.underactuated(distal, middle);
            }
        }
        // a velocity for a joint outside the chosen chains (a one-finger table) is not used
        for (joint, limit) in &self.velocities {
            if defined.contains_key(joint.as_str()) {
                builder = builder.velocity_limit(joint, *limit);
            }
        }
        Ok(builder)
    }

    /// Merges the chains and builds the model.
    ///
    /// # Errors
    /// As [`DhTable::to_builder`] and [`HandBuilder::build`].
    pub fn build(&self) -> Result<HandModel, ModelError> {
        self.to_builder()?.build()
    }
}

fn isometry_difference(a: &IsometryMatrix3<f64>, b: &IsometryMatrix3<f64>) -> f64 {
    let r = (a.rotation.matrix() - b.rotation.matrix()).abs().max();
    let t = (a.translation.vector - b.translation.vector).abs().max();
    r.max(t)
}

/// Which table of a DH file to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhTableKind {
    /// `[official.<chain>].rows` with `[limits_official]`: the real hand.
    Official,
    /// `[thesis.<chain>].interpreted`: the thesis's Appendix A with its sign misprints repaired.
    ThesisInterpreted,
    /// `[thesis.<chain>].printed`: Appendix A as printed (limits reordered to `[lower, upper]`).
    ThesisPrinted,
}

impl DhTableKind {
    /// Parses `official`, `interpreted` or `printed`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "official" => Some(Self::Official),
            "interpreted" | "thesis-interpreted" => Some(Self::ThesisInterpreted),
            "printed" | "thesis-printed" => Some(Self::ThesisPrinted),
            _ => None,
        }
    }
}

/// The chain order dexhand uses (thesis joint numbering); other chains follow alphabetically.
pub const CHAIN_ORDER: [&str; 5] = ["FF", "MF", "RF", "LF", "TH"];

/// Reads a DH table file (the format of `shadow_hand_dh.toml`, lengths in mm) and builds the
/// model from one of its tables, optionally restricted to some chains.
///
/// File format: `[frame0].base_in_forearm` (4 x 4, mm) places DH frame 0; `[official.X]` has
/// `joints`, `tip_frame` and `rows = [[a_mm, d_mm, alpha_rad, offset_rad], ...]` with limits
/// from `[limits_official]` (rad); `[thesis.X]` has `printed`/`interpreted` rows
/// `[joint_no, a_mm, d_mm, alpha_rad, offset_rad, lower_deg, upper_deg]`, named through
/// `[joint_map]` (or `interpreted_joints` for the interpreted table); `[coupling]` maps each
/// `J1` to the `J2` it is tied to. Tip names drop an `rh_`/`lh_` prefix.
///
/// # Errors
/// [`ModelError::Io`], [`ModelError::LimitExceeded`] for a file over 64 MiB,
/// [`ModelError::Malformed`] (naming the key), [`ModelError::InvalidCoupling`] for a
/// `[coupling]` entry that is not a joint name or names a joint no chain has, and the errors
/// of [`DhTable::build`].
pub fn load_dh_file(
    path: &Path,
    kind: DhTableKind,
    chains: Option<&[String]>,
) -> Result<HandModel, ModelError> {
    let text = read_model_file(path, 0)?;
    parse_dh_str(&text, path, kind, chains)?.build()
}

/// Parses DH table text (see [`load_dh_file`]); `path` only names the source in errors.
///
/// # Errors
/// [`ModelError::Malformed`] naming the key that is missing or ill-typed.
pub fn parse_dh_str(
    text: &str,
    path: &Path,
    kind: DhTableKind,
    chains: Option<&[String]>,
) -> Result<DhTable, ModelError> {
    check_text_size(text, path)?;
    let bad = |message: String| ModelError::Malformed {
        path: PathBuf::from(path),
        message,
    };
    let doc: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| bad(e.to_string()))?;

    let base = match doc.get("frame0").and_then(|f| f.get("base_in_forearm")) {
        None => IsometryMatrix3::identity(),
        Some(v) => {
            let m = matrix4(v).ok_or_else(|| {
                bad("[frame0].base_in_forearm must be a 4 x 4 array of numbers".into())
            })?;
            let rot = Matrix3::from_fn(|r, c| m[r][c]);
            let orth = (rot.transpose() * rot - Matrix3::identity()).abs().max();
            if orth > 1e-9 || rot.determinant() < 0.0 {
                return Err(bad(format!(
                    "[frame0].base_in_forearm rotation is not a proper rotation (orthogonality error {orth:.2e})"
                )));
            }
            IsometryMatrix3::from_parts(
                Translation3::new(m[0][3] * 1e-3, m[1][3] * 1e-3, m[2][3] * 1e-3),
                Rotation3::from_matrix_unchecked(rot),
            )
        }
    };

    let section = match kind {
        DhTableKind::Official => "official",
        _ => "thesis",
    };
    let tables = doc
        .get(section)
        .and_then(|v| v.as_table())
        .ok_or_else(|| bad(format!("no [{section}.*] tables")))?;
    let mut names: Vec<&String> = tables.keys().collect();
    names.sort_by_key(|n| {
        (
            CHAIN_ORDER
                .iter()
                .position(|c| c == n)
                .unwrap_or(CHAIN_ORDER.len()),
            (*n).clone(),
        )
    });
    let wanted: Option<HashSet<&str>> = match chains {
        None => None,
        Some(wanted) => {
            for w in wanted {
                if !tables.contains_key(w) {
                    return Err(ModelError::UnknownName {
                        what: "chain",
                        name: w.clone(),
                    });
                }
            }
            Some(wanted.iter().map(String::as_str).collect())
        }
    };

    let mut out = Vec::new();
    // the joints of every chain of the table, chosen or not (for the couplings)
    let mut all_joints: HashSet<String> = HashSet::new();
    for name in names {
        let chosen = wanted.as_ref().is_none_or(|w| w.contains(name.as_str()));
        let parsed = tables[name]
            .as_table()
            .ok_or_else(|| format!("[{section}.{name}] is not a table"))
            .and_then(|t| {
                let rows = match kind {
                    DhTableKind::Official => official_rows(&doc, name, t),
                    _ => thesis_rows(&doc, name, t, kind == DhTableKind::ThesisInterpreted),
                };
                rows.map(|rows| (t, rows))
            });
        let (t, rows) = match (parsed, chosen) {
            (Ok(parsed), _) => parsed,
            (Err(message), true) => return Err(bad(message)),
            // a chain not chosen may be broken; its joints then couple nothing
            (Err(_), false) => continue,
        };
        all_joints.extend(rows.iter().map(|r| r.joint.clone()));
        if !chosen {
            continue;
        }
        let tip = match t.get("tip_frame").and_then(|v| v.as_str()) {
            Some(s) => strip_side_prefix(s).to_string(),
            None => format!("{}tip", name.to_ascii_lowercase()),
        };
        out.push(DhChain {
            name: name.clone(),
            tip,
            rows,
        });
    }
    if out.is_empty() {
        return Err(ModelError::Empty("DH chain"));
    }

    // `[coupling]`: `J1 = "J2"` entries (keys ending in J1); other keys are notes
    let mut underactuated = Vec::new();
    if let Some(c) = doc.get("coupling").and_then(|v| v.as_table()) {
        for (k, v) in c.iter().filter(|(k, _)| k.ends_with("J1")) {
            let Some(middle) = v.as_str() else {
                return Err(ModelError::InvalidCoupling(format!(
                    "[coupling] {k} = {v}: expected the name of the joint {k} is tied to"
                )));
            };
            for joint in [k.as_str(), middle] {
                if !all_joints.contains(joint) {
                    return Err(ModelError::InvalidCoupling(format!(
                        "[coupling] {k} = \"{middle}\" names the joint '{joint}', which no chain of the [{section}] table has"
                    )));
                }
            }
            underactuated.push((k.clone(), middle.to_string()));
        }
    }
    // `[velocity]`: `JOINT = rad/s` entries for joints of the table
    let mut velocities = Vec::new();
    if let Some(v) = doc.get("velocity") {
        let Some(table) = v.as_table() else {
            return Err(bad("[velocity] must be a table of JOINT = rad/s".into()));
        };
        for (joint, limit) in table {
            let limit = match limit {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(i) => *i as f64,
                other => {
                    return Err(bad(format!(
                        "[velocity] {joint} = {other}: expected a number (rad/s)"
                    )))
                }
            };
            if !all_joints.contains(joint.as_str()) {
                return Err(bad(format!(
                    "[velocity] {joint}: no chain of the [{section}] table has this joint"
                )));
            }
            velocities.push((joint.clone(), limit));
        }
    }
    let model_name = match kind {
        DhTableKind::Official => "dh-official",
        DhTableKind::ThesisInterpreted => "dh-thesis-interpreted",
        DhTableKind::ThesisPrinted => "dh-thesis-printed",
    };
    Ok(DhTable {
        name: model_name.to_string(),
        base,
        chains: out,
        underactuated,
        velocities,
    })
}

fn official_rows(doc: &toml::Table, chain: &str, t: &toml::Table) -> Result<Vec<DhRow>, String> {
    let joints = t
        .get("joints")
        .and_then(|v| v.as_array())
        .ok_or_else(|| format!("[official.{chain}].joints missing"))?;
    let rows = t
        .get("rows")
        .and_then(|v| v.as_array())
        .ok_or_else(|| format!("[official.{chain}].rows missing"))?;
    if joints.len() != rows.len() {
        return Err(format!(
            "[official.{chain}]: {} joints but {} rows",
            joints.len(),
            rows.len()
        ));
    }
    let limits = doc
        .get("limits_official")
        .and_then(|v| v.as_table())
        .ok_or("[limits_official] missing")?;
    let mut out = Vec::with_capacity(rows.len());
    for (k, (j, r)) in joints.iter().zip(rows).enumerate() {
        let joint = j
            .as_str()
            .ok_or_else(|| format!("[official.{chain}].joints[{k}] is not a string"))?;
        let r = numbers(r, 4).ok_or_else(|| {
            format!("[official.{chain}].rows[{k}] must be 4 numbers [a_mm, d_mm, alpha, offset]")
        })?;
        let lim = limits
            .get(joint)
            .and_then(|v| numbers(v, 2))
            .ok_or_else(|| format!("[limits_official].{joint} missing or not [lower, upper]"))?;
        out.push(DhRow {
            joint: joint.to_string(),
            a: r[0] * 1e-3,
            d: r[1] * 1e-3,
            alpha: r[2],
            theta_offset: r[3],
            lower: lim[0],
            upper: lim[1],
        });
    }
    Ok(out)
}

fn thesis_rows(
    doc: &toml::Table,
    chain: &str,
    t: &toml::Table,
    interpreted: bool,
) -> Result<Vec<DhRow>, String> {
    let key = if interpreted {
        "interpreted"
    } else {
        "printed"
    };
    let rows = t
        .get(key)
        .and_then(|v| v.as_array())
        .ok_or_else(|| format!("[thesis.{chain}].{key} missing"))?;
    let named = if interpreted {
        t.get("interpreted_joints").and_then(|v| v.as_array())
    } else {
        None
    };
    let map = doc.get("joint_map").and_then(|v| v.as_table());
    let mut out = Vec::with_capacity(rows.len());
    for (k, r) in rows.iter().enumerate() {
        let r = numbers(r, 7).ok_or_else(|| {
            format!("[thesis.{chain}].{key}[{k}] must be 7 numbers [no, a_mm, d_mm, alpha, offset, lower_deg, upper_deg]")
        })?;
        let joint = match named.and_then(|n| n.get(k)).and_then(|v| v.as_str()) {
            Some(s) => s.to_string(),
            None => {
                let no = format!("{}", r[0] as i64);
                map.and_then(|m| m.get(&no))
                    .and_then(|v| v.as_str())
                    .map(str::to_string)
                    .unwrap_or_else(|| format!("J{no}"))
            }
        };
        out.push(DhRow {
            joint,
            a: r[1] * 1e-3,
            d: r[2] * 1e-3,
            alpha: r[3],
            theta_offset: r[4],
            lower: r[5].to_radians(),
            upper: r[6].to_radians(),
        });
    }
    Ok(out)
}

fn numbers(v: &toml::Value, n: usize) -> Option<Vec<f64>> {
    let a = v.as_array()?;
    if a.len() != n {
        return None;
    }
    a.iter()
        .map(|x| {
            x.as_float()
                .or_else(|| x.as_integer().map(|i| i as f64))
                .filter(|f| f.is_finite())
        })
        .collect()
}

fn matrix4(v: &toml::Value) -> Option<[[f64; 4]; 4]> {
    let rows = v.as_array()?;
    if rows.len() != 4 {
        return None;
    }
    let mut m = [[0.0; 4]; 4];
    for (r, row) in rows.iter().enumerate() {
        let vals = numbers(row, 4)?;
        m[r].copy_from_slice(&vals);
    }
    Some(m)
}

/// Drops a leading `rh_` or `lh_` from a frame name.
pub fn strip_side_prefix(name: &str) -> &str {
    name.strip_prefix("rh_")
        .or_else(|| name.strip_prefix("lh_"))
        .unwrap_or(name)
}
