//! URDF loader (parsing by the `urdf-rs` crate).
//!
//! Revolute, continuous, prismatic and fixed joints are read; fixed joints are folded into
//! the placements of what follows them, so the model has one coordinate per moving joint, in
//! depth-first order of the link tree (children in file order). `<mimic>` tags become
//! [`crate::model::Coupling::Mimic`]. A continuous joint has no limits in URDF; dexhand gives
//! it `[-pi, pi]` (one turn), since every solver needs a finite range.
//!
//! Fingertips are the links named by the caller, or by default every *leaf link* whose
//! nearest moving ancestor joint has no moving descendant (the end of a finger): this picks
//! `rh_fftip` ... `rh_thtip` of the Shadow Hand and skips leaves hung on the palm such as
//! `rh_imu`.

use crate::error::ModelError;
use crate::model::builder::{HandBuilder, JointSpec, TipSpec};
use crate::model::HandModel;
use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Reads a URDF file and builds the model; `tips` names the fingertip links (default: the
/// finger-end leaf links, see the module doc).
///
/// # Errors
/// [`ModelError::Io`] if unreadable, [`ModelError::Malformed`] for invalid XML/URDF,
/// [`ModelError::NotATree`], [`ModelError::UnsupportedJoint`], [`ModelError::UnknownName`] for
/// a tip link that does not exist, and the checks of [`HandBuilder::build`].
pub fn load_urdf(path: &Path, tips: Option<&[String]>) -> Result<HandModel, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_urdf_str(&text, path, tips)?.build()
}

/// Parses URDF text into a builder; `path` only names the source in errors.
///
/// # Errors
/// As [`load_urdf`].
pub fn parse_urdf_str(
    text: &str,
    path: &Path,
    tips: Option<&[String]>,
) -> Result<HandBuilder, ModelError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Malformed {
        path: PathBuf::from(path),
        message: e.to_string(),
    })?;

    let mut link_names: HashMap<&str, usize> = HashMap::new();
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
    let mut has_parent = vec![false; robot.links.len()];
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
        if has_parent[c] {
            return Err(ModelError::NotATree(format!(
                "link '{}' is the child of two joints",
                j.child.link
            )));
        }
        has_parent[c] = true;
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| !has_parent[i]).collect();
    if roots.len() != 1 {
        return Err(ModelError::NotATree(format!(
            "expected one root link, found {} ({})",
            roots.len(),
            roots
                .iter()
                .map(|&i| robot.links[i].name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }

    let mut builder = HandBuilder::new(robot.name.clone());
    // per link: (nearest moving ancestor joint index in the model, placement in its frame)
    let mut link_frame: Vec<Option<(Option<usize>, IsometryMatrix3<f64>)>> =
        vec![None; robot.links.len()];
    let mut joint_names: Vec<String> = Vec::new();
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
                        joint_names.push(j.name.clone());
                        (Some(joint_names.len() - 1), IsometryMatrix3::identity())
                    }
                    ref other => {
                        return Err(ModelError::UnsupportedJoint {
                            joint: j.name.clone(),
                            kind: format!("{other:?}").to_lowercase(),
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
        return Err(ModelError::NotATree(
            "some links are not reachable from the root".into(),
        ));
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
            for (_, parent) in joint_parent_indices(&builder, &joint_names) {
                if let Some(p) = parent {
                    inner[p] = true;
                }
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

/// `(joint index, parent joint index)` for the joints added to `builder`.
fn joint_parent_indices(builder: &HandBuilder, names: &[String]) -> Vec<(usize, Option<usize>)> {
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let parent = builder
                .find_joint(n)
                .and_then(|s| s.parent.as_ref())
                .and_then(|p| names.iter().position(|x| x == p));
            (i, parent)
        })
        .collect()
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
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Ok(IsometryMatrix3::from_parts(
        Translation3::new(x, y, z),
        Rotation3::from_euler_angles(r, pi, ya),
    ))
}
