//! URDF visuals (the file parsed by `urdf-rs`): every `<visual>` of every link, at its
//! `<origin>`: `mesh` (with `scale`), `box`, `cylinder`, `capsule`, `sphere`. The colour is
//! the visual's material colour, or that of the robot-level `<material>` it names. Fixed,
//! floating and planar joints are rigid here (`q = 0`). Moving joints are listed in
//! depth-first order of the link tree, children in file order, as [`crate::model::io::urdf`]
//! orders them.

use super::{
    finite, MeshResolver, Visual, VisualError, VisualJoint, VisualModel, VisualOptions, VisualShape,
};
use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// Reads the visuals of URDF text; `path` names the file and locates relative meshes.
///
/// # Errors
/// [`VisualError::Malformed`] for invalid URDF, a link with two parents, a joint naming a
/// link that does not exist, or a non-finite number.
pub fn parse_urdf_visuals(
    text: &str,
    path: &Path,
    options: &VisualOptions,
) -> Result<VisualModel, VisualError> {
    let malformed = |message: String| VisualError::Malformed {
        path: path.to_path_buf(),
        message,
    };
    let robot = urdf_rs::read_from_string(text).map_err(|e| malformed(e.to_string()))?;
    let index: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut has_parent = vec![false; robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let link = |name: &str| {
            index
                .get(name)
                .copied()
                .ok_or_else(|| malformed(format!("joint `{}` names no link `{name}`", j.name)))
        };
        let (p, c) = (link(&j.parent.link)?, link(&j.child.link)?);
        if std::mem::replace(&mut has_parent[c], true) {
            return Err(malformed(format!(
                "link `{}` is the child of two joints",
                j.child.link
            )));
        }
        children[p].push(ji);
    }
    let mut resolver = MeshResolver::new(path, options);
    let base = resolver.model_dir.clone();
    let mut joints: Vec<VisualJoint> = Vec::new();
    let mut visuals = Vec::new();
    // depth first from each root, children in file order
    let mut stack: Vec<Pending> = (0..robot.links.len())
        .rev()
        .filter(|&l| !has_parent[l])
        .map(|link| Pending {
            link,
            via: None,
            frame: IsometryMatrix3::identity(),
            joint: None,
        })
        .collect();
    let mut visited = 0;
    while let Some(Pending {
        link: l,
        via,
        frame,
        mut joint,
    }) = stack.pop()
    {
        visited += 1;
        if let Some(ji) = via {
            let j = &robot.joints[ji];
            use urdf_rs::JointType as T;
            if matches!(j.joint_type, T::Revolute | T::Continuous | T::Prismatic) {
                let axis = Vector3::from(j.axis.xyz.0);
                if !finite(&j.axis.xyz.0) || !(axis.norm() > 1e-12) {
                    return Err(malformed(format!("joint `{}`: a zero axis", j.name)));
                }
                joints.push(VisualJoint {
                    name: j.name.clone(),
                    parent: joint,
                    origin: frame.translation.vector,
                    axis: frame.rotation * axis.normalize(),
                });
                joint = Some(joints.len() - 1);
            }
        }
        let link = &robot.links[l];
        for v in &link.visual {
            let pose = frame
                * urdf_pose(&v.origin).ok_or_else(|| {
                    malformed(format!("link `{}`: a non-finite visual origin", link.name))
                })?;
            let shape = match &v.geometry {
                urdf_rs::Geometry::Box { size } => VisualShape::Box {
                    half_extents: size.0.map(|s| s / 2.0),
                },
                urdf_rs::Geometry::Sphere { radius } => VisualShape::Sphere { radius: *radius },
                urdf_rs::Geometry::Cylinder { radius, length } => VisualShape::Cylinder {
                    radius: *radius,
                    half_length: length / 2.0,
                },
                urdf_rs::Geometry::Capsule { radius, length } => VisualShape::Capsule {
                    radius: *radius,
                    half_length: length / 2.0,
                },
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    match resolver.resolve(filename, &base, &link.name) {
                        Some(file) => VisualShape::Mesh {
                            file,
                            scale: scale.as_ref().map_or([1.0; 3], |s| s.0),
                        },
                        None => continue,
                    }
                }
            };
            let rgba = v.material.as_ref().and_then(|m| {
                m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
                    robot
                        .materials
                        .iter()
                        .find(|r| r.name == m.name)
                        .and_then(|r| r.color.as_ref().map(|c| c.rgba.0))
                })
            });
            visuals.push(Visual {
                body: link.name.clone(),
                joint,
                pose,
                shape,
                rgba,
            });
        }
        for &ji in children[l].iter().rev() {
            let j = &robot.joints[ji];
            let child_frame = frame
                * urdf_pose(&j.origin)
                    .ok_or_else(|| malformed(format!("joint `{}`: a non-finite origin", j.name)))?;
            stack.push(Pending {
                link: index[j.child.link.as_str()],
                via: Some(ji),
                frame: child_frame,
                joint,
            });
        }
    }
    if visited != robot.links.len() {
        return Err(malformed("the links do not form a tree".into()));
    }
    Ok(resolver.into_model(joints, visuals))
}

/// A link waiting in the depth-first walk.
struct Pending {
    link: usize,
    /// The joint into it (`None`: a root).
    via: Option<usize>,
    /// Its world frame at `q = 0`.
    frame: IsometryMatrix3<f64>,
    /// The nearest moving joint above `via`.
    joint: Option<usize>,
}

fn urdf_pose(p: &urdf_rs::Pose) -> Option<IsometryMatrix3<f64>> {
    if !finite(&p.xyz.0) || !finite(&p.rpy.0) {
        return None;
    }
    let [r, pi, y] = p.rpy.0;
    Some(IsometryMatrix3::from_parts(
        Translation3::from(Vector3::from(p.xyz.0)),
        Rotation3::from_euler_angles(r, pi, y),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::visual::normalise;
    use crate::model::visual::test_support::{folder_with_file, near};

    #[test]
    fn urdf_visuals_are_placed_at_q_zero_and_tagged_with_their_joint() {
        let mesh = Path::new("hand_description/meshes/palm.stl");
        let (tmp, palm) = folder_with_file(mesh, "solid x\nendsolid x\n");
        let urdf = r#"<robot name="t">
          <material name="Red"><color rgba="1 0 0 1"/></material>
          <link name="base">
            <visual><origin xyz="0 0 0.1"/><geometry><box size="0.2 0.1 0.02"/></geometry>
              <material name="Red"/></visual>
          </link>
          <link name="palm">
            <visual><geometry><mesh filename="package://hand_description/meshes/palm.stl" scale="0.001 0.001 0.001"/></geometry></visual>
            <visual><geometry><mesh filename="package://nowhere/x.stl"/></geometry></visual>
          </link>
          <link name="finger">
            <visual><origin xyz="0 0 0.02" rpy="0 1.5707963267948966 0"/>
              <geometry><cylinder radius="0.01" length="0.04"/></geometry></visual>
          </link>
          <joint name="fixed" type="fixed"><parent link="base"/><child link="palm"/>
            <origin xyz="0 0 0.05"/></joint>
          <joint name="j1" type="revolute"><parent link="palm"/><child link="finger"/>
            <origin xyz="0.03 0 0.1" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/>
            <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
        </robot>"#;
        let model_dir = tmp.path().join("hand_description").join("urdf");
        std::fs::create_dir_all(&model_dir).unwrap();
        let path = model_dir.join("t.urdf");
        let vm = parse_urdf_visuals(urdf, &path, &VisualOptions::default()).unwrap();
        assert_eq!(vm.joints.len(), 1);
        assert_eq!(vm.joints[0].name, "j1");
        assert!(near(&vm.joints[0].origin, [0.03, 0.0, 0.15]));
        // the axis x of the joint frame turned by 90 deg about z is world y
        assert!(near(&vm.joints[0].axis, [0.0, 1.0, 0.0]));
        assert_eq!(vm.visuals.len(), 3, "the unresolved package is skipped");
        let b = &vm.visuals[0];
        assert_eq!((b.body.as_str(), b.joint), ("base", None));
        assert_eq!(
            b.rgba,
            Some([1.0, 0.0, 0.0, 1.0]),
            "the robot-level material"
        );
        assert_eq!(
            b.shape,
            VisualShape::Box {
                half_extents: [0.1, 0.05, 0.01]
            }
        );
        let p = &vm.visuals[1];
        assert!(near(&p.pose.translation.vector, [0.0, 0.0, 0.05]));
        match &p.shape {
            VisualShape::Mesh { file, scale } => {
                assert_eq!(file, &normalise(&palm));
                assert_eq!(scale, &[0.001; 3]);
            }
            s => panic!("{s:?}"),
        }
        let f = &vm.visuals[2];
        assert_eq!(f.joint, Some(0));
        // 0.02 along the joint frame's z (world z) from the joint origin
        assert!(near(&f.pose.translation.vector, [0.03, 0.0, 0.17]));
        assert!(
            vm.notes.iter().any(|n| n.contains("package `nowhere`")),
            "{:?}",
            vm.notes
        );
        assert!(vm
            .mesh_folders
            .contains(&tmp.path().join("hand_description")));
    }
}
