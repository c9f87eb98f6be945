//! URDF loader (parsing by the `urdf-rs` crate).
//!
//! Revolute, continuous, prismatic and fixed joints are read; fixed joints are folded into
//! the placements of what follows them, so the model has one coordinate per moving joint, in
//! depth-first order of the link tree (children in file order). `<mimic>` tags become
//! [`crate::model::Coupling::Mimic`]. A continuous joint has no limits in URDF: it is
//! unbounded ([`crate::model::HandModel::is_continuous`]; the IK wraps it), with `[-pi, pi]`
//! (one turn) as the range seeds and samples come from.
//!
//! Fingertips are the links named by the caller, or by default every *leaf link* whose
//! nearest moving ancestor joint has no moving descendant (the end of a finger): this picks
//! `rh_fftip` ... `rh_thtip` of the Shadow Hand and skips leaves hung on the palm such as
//! `rh_imu`.
//!
//! A revolute or prismatic joint needs a `<limit>` (as for urdfdom): without one `urdf-rs`
//! would give it the range `[0, 0]`, a frozen joint, so it is refused
//! ([`ModelError::MissingElement`]). Every `<origin>` translates by at most
//! [`crate::model::io::MAX_LENGTH`] per coordinate. A link graph that is not one tree is
//! refused with the reason: several roots (named), a link with two parents, or a cycle (its
//! joints and links named).
//!
//! **Caps.** Before `urdf-rs` (which parses recursively) sees the text, a streaming pre-scan
//! (`scan`) refuses:
//!
//! | cap | value | error |
//! |---|---|---|
//! | file size | [`MAX_FILE_BYTES`](crate::model::io::MAX_FILE_BYTES) = 64 MiB | [`ModelError::LimitExceeded`] |
//! | XML elements | [`MAX_XML_ELEMENTS`](crate::model::io::MAX_XML_ELEMENTS) = 1,000,000 | [`ModelError::LimitExceeded`] |
//! | XML nesting depth | [`MAX_URDF_DEPTH`](crate::model::io::MAX_URDF_DEPTH) = 128 | [`ModelError::LimitExceeded`] |
//! | `<joint>` elements | [`MAX_JOINTS`](crate::model::io::MAX_JOINTS) = 100,000 | [`ModelError::LimitExceeded`] |
//!
//! and [`HandBuilder::build`] applies the caps on the model (see [`crate::model::io`]). The
//! rest of the loader is linear in the number of links and joints, without recursion.

mod scan;

use crate::error::ModelError;
use crate::model::builder::{check_bound, HandBuilder, JointSpec, TipSpec};
use crate::model::io::{check_text_size, read_model_file, MAX_LENGTH};
use crate::model::HandModel;
use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Reads a URDF file and builds the model; `tips` names the fingertip links (default: the
/// finger-end leaf links, see the module doc).
///
/// # Errors
/// [`ModelError::Io`] if unreadable, [`ModelError::LimitExceeded`] beyond a cap of the module
/// doc, [`ModelError::Malformed`] for invalid XML/URDF, [`ModelError::NotATree`],
/// [`ModelError::UnsupportedJoint`], [`ModelError::MissingElement`] for a revolute or prismatic
/// joint without `<limit>`, [`ModelError::ValueOutOfBounds`] for an origin too far,
/// [`ModelError::UnknownName`] for a tip link that does not exist, and the checks of
/// [`HandBuilder::build`].
/// An error whose message names no file comes as [`ModelError::InFile`] naming `path`.
pub fn load_urdf(path: &Path, tips: Option<&[String]>) -> Result<HandModel, ModelError> {
    let text = read_model_file(path, 0)?;
    parse_urdf_str(&text, path, tips)
        .and_then(HandBuilder::build)
        .map_err(|e| e.in_file(path))
}

/// Parses URDF text into a builder; `path` only names the source in errors.
///
/// # Errors
/// As [`load_urdf`], without the [`ModelError::InFile`] wrapper.
pub fn parse_urdf_str(
    text: &str,
    path: &Path,
    tips: Option<&[String]>,
) -> Result<HandBuilder, ModelError> {
    check_text_size(text, path)?;
    let scanned = scan::scan(text, path)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Malformed {
        path: PathBuf::from(path),
        message: e.to_string(),
    })?;
    if robot.links.is_empty() {
        return Err(ModelError::Empty("link"));
    }

    let mut link_names: HashMap<&str, usize> = HashMap::with_capacity(robot.links.len());
    for (i, l) in robot.links.iter().enumerate() {
        if link_names.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::DuplicateName {
                what: "link",
                name: l.name.clone(),
            });
        }
    }
    // children of each link, in file order; every link has at most one parent joint
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut parent_joint_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut link_pairs = Vec::with_capacity(robot.joints.len());
    for (ji, j) in robot.joints.iter().enumerate() {
        let p = *link_names
            .get(j.parent.link.as_str())
            .ok_or_else(|| ModelError::UnknownName {
                what: "parent link",
                name: j.parent.link.clone(),
            })?;
        let c = *link_names
            .get(j.child.link.as_str())
            .ok_or_else(|| ModelError::UnknownName {
                what: "child link",
                name: j.child.link.clone(),
            })?;
        if parent_joint_of[c].is_some() {
            return Err(ModelError::NotATree(format!(
                "link '{}' is the child of two joints",
                j.child.link
            )));
        }
        parent_joint_of[c] = Some(ji);
        children[p].push(ji);
        link_pairs.push((p, c));
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint_of[i].is_none())
        .collect();
    if roots.is_empty() && !robot.links.is_empty() {
        return Err(cycle_error(&robot, &parent_joint_of, &link_pairs, 0));
    }
    if roots.len() != 1 {
        return Err(ModelError::NotATree(format!(
            "expected one root link, found {} ({})",
            roots.len(),
            name_list(
                roots.iter().map(|&i| robot.links[i].name.as_str()),
                roots.len()
            )
        )));
    }

    let mut builder = HandBuilder::new(robot.name.clone());
    // per link: (nearest moving ancestor joint index in the model, placement in its frame)
    let mut link_frame: Vec<Option<(Option<usize>, IsometryMatrix3<f64>)>> =
        vec![None; robot.links.len()];
    let mut joint_names: Vec<String> = Vec::new();
    // per model joint: its parent model joint
    let mut joint_parents: Vec<Option<usize>> = Vec::new();
    // depth-first from the root, children in file order; a joint is added when its child
    // link is popped, so parents precede children (preorder)
    struct Pending {
        link: usize,
        via: Option<usize>,
        parent_joint: Option<usize>,
        acc: IsometryMatrix3<f64>,
    }
    let mut stack = vec![Pending {
        link: roots[0],
        via: None,
        parent_joint: None,
        acc: IsometryMatrix3::identity(),
    }];
    let mut visited = 0usize;
    while let Some(Pending {
        link,
        via,
        parent_joint,
        acc,
    }) = stack.pop()
    {
        visited += 1;
        let frame = match via {
            None => (parent_joint, acc),
            Some(ji) => {
                let j = &robot.joints[ji];
                let placement = acc * pose(&j.origin, &j.name)?;
                use urdf_rs::JointType as T;
                match j.joint_type {
                    T::Fixed => (parent_joint, placement),
                    T::Revolute | T::Continuous | T::Prismatic => {
                        let (lower, upper) = if j.joint_type == T::Continuous {
                            (-std::f64::consts::PI, std::f64::consts::PI)
                        } else {
                            let scanned = scanned.get(ji).copied();
                            if let Some(s) = scanned.filter(|s| !s.has_limit) {
                                return Err(ModelError::MissingElement {
                                    path: path.to_path_buf(),
                                    line: s.line,
                                    element: "limit",
                                    owner: format!(
                                        "{} joint '{}'",
                                        joint_kind(&j.joint_type),
                                        j.name
                                    ),
                                    note: " (URDF requires its lower and upper limits)",
                                });
                            }
                            (j.limit.lower, j.limit.upper)
                        };
                        builder = builder.joint(JointSpec {
                            name: j.name.clone(),
                            parent: parent_joint.map(|p| joint_names[p].clone()),
                            placement,
                            revolute: j.joint_type != T::Prismatic,
                            axis: Vector3::from(j.axis.xyz.0),
                            lower,
                            upper,
                        });
                        if j.joint_type == T::Continuous {
                            builder = builder.continuous(&j.name);
                        }
                        // velocity 0 (and a continuous joint's absent <limit>) says nothing
                        if j.limit.velocity != 0.0 {
                            builder = builder.velocity_limit(&j.name, j.limit.velocity);
                        }
                        joint_names.push(j.name.clone());
                        joint_parents.push(parent_joint);
                        (Some(joint_names.len() - 1), IsometryMatrix3::identity())
                    }
                    ref other => {
                        return Err(ModelError::UnsupportedJoint {
                            joint: j.name.clone(),
                            kind: joint_kind(other),
                        })
                    }
                }
            }
        };
        link_frame[link] = Some(frame);
        for &ji in children[link].iter().rev() {
            stack.push(Pending {
                link: link_names[robot.joints[ji].child.link.as_str()],
                via: Some(ji),
                parent_joint: frame.0,
                acc: frame.1,
            });
        }
    }
    if visited != robot.links.len() {
        // a link the walk missed has a parent joint, and so do its ancestors: they cycle
        let start = link_frame.iter().position(Option::is_none).unwrap_or(0);
        return Err(cycle_error(&robot, &parent_joint_of, &link_pairs, start));
    }

    let tip_links: Vec<usize> = match tips {
        Some(names) => names
            .iter()
            .map(|n| {
                link_names
                    .get(n.as_str())
                    .copied()
                    .ok_or_else(|| ModelError::UnknownName {
                        what: "tip link",
                        name: n.clone(),
                    })
            })
            .collect::<Result<_, _>>()?,
        None => {
            // a moving joint with a moving descendant is not a finger end
            let mut inner = vec![false; joint_names.len()];
            for p in joint_parents.iter().flatten() {
                inner[*p] = true;
            }
            (0..robot.links.len())
                .filter(|&l| children[l].is_empty())
                .filter(|&l| match link_frame[l] {
                    Some((Some(j), _)) => !inner[j],
                    _ => false,
                })
                .collect()
        }
    };
    for l in tip_links {
        let (parent, offset) = link_frame[l].expect("every link was visited");
        builder = builder.tip(TipSpec {
            name: robot.links[l].name.clone(),
            parent: parent.map(|p| joint_names[p].clone()),
            offset,
        });
    }
    for j in &robot.joints {
        if let Some(m) = &j.mimic {
            builder = builder.mimic(
                &j.name,
                &m.joint,
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0),
            );
        }
    }
    Ok(builder)
}

/// The cycle reached by following parent joints up from link `start` (every link on the way
/// has a parent joint), as a [`ModelError::NotATree`] naming its joints and links.
fn cycle_error(
    robot: &urdf_rs::Robot,
    parent_joint_of: &[Option<usize>],
    link_pairs: &[(usize, usize)],
    start: usize,
) -> ModelError {
    // step number at which each link was reached
    let mut reached = vec![usize::MAX; robot.links.len()];
    let mut path = Vec::new();
    let mut link = start;
    while reached[link] == usize::MAX {
        reached[link] = path.len();
        let Some(ji) = parent_joint_of[link] else {
            // a root: never reached from a link the walk from the one root missed
            return ModelError::NotATree(format!(
                "link '{}' is not reachable from the root",
                robot.links[start].name
            ));
        };
        path.push(ji);
        link = link_pairs[ji].0;
    }
    // the joints from `link` back to `link`, root-ward; listed parent to child
    let mut cycle: Vec<usize> = path[reached[link]..].to_vec();
    cycle.reverse();
    let steps = cycle.iter().map(|&ji| {
        let j = &robot.joints[ji];
        format!("'{}' ({} -> {})", j.name, j.parent.link, j.child.link)
    });
    ModelError::NotATree(format!(
        "the joints {} form a cycle",
        name_list(steps, cycle.len())
    ))
}

/// `revolute`, `floating`, ... as the file spells it.
fn joint_kind(kind: &urdf_rs::JointType) -> String {
    format!("{kind:?}").to_lowercase()
}

/// At most 8 items joined by commas, then how many more.
fn name_list<S: AsRef<str>>(items: impl Iterator<Item = S>, count: usize) -> String {
    const SHOWN: usize = 8;
    let mut out: Vec<String> = items.take(SHOWN).map(|s| s.as_ref().to_string()).collect();
    if count > SHOWN {
        out.push(format!("... {} more", count - SHOWN));
    }
    out.join(", ")
}

/// URDF `<origin xyz rpy>`: `R = Rz(yaw) Ry(pitch) Rx(roll)`, then the translation.
fn pose(p: &urdf_rs::Pose, joint: &str) -> Result<IsometryMatrix3<f64>, ModelError> {
    for v in p.xyz.0.iter().chain(p.rpy.0.iter()) {
        if !v.is_finite() {
            return Err(ModelError::InvalidValue {
                context: format!("joint '{joint}' origin"),
                value: *v,
            });
        }
    }
    for &v in &p.xyz.0 {
        check_bound(v, MAX_LENGTH, || format!("joint '{joint}' origin xyz (m)"))?;
    }
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Ok(IsometryMatrix3::from_parts(
        Translation3::new(x, y, z),
        Rotation3::from_euler_angles(r, pi, ya),
    ))
}
