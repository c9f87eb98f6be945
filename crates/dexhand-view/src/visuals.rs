//! A model file's visual geometry ([`dexhand::model::visual`]) on the frames of a recorded
//! model: which recorded joint carries each visual, and where in that joint's frame.
//!
//! The recording holds the kinematic tree it was run with ([`KinematicDescription`]), which
//! need not be the file's: the built-in Shadow Hand has DH frames, the official URDF its
//! link frames, the Menagerie MJCF a rotated world. What they share is the physical hand:
//! joints with the same names (`FFJ3` and `rh_FFJ3` match, by the suffix rule of
//! [`dexhand::HandModel::joint_index`]) turning about the same lines. So:
//!
//! 1. match the joints by name;
//! 2. align the file's world with the recording's: the rigid transform `W` that takes each
//!    matched file joint's axis onto the recorded one (Kabsch on the axis directions) and
//!    its origin onto the recorded axis line (least squares over the point-to-line
//!    distances), both at `q = 0`; the identity when it already fits;
//! 3. a visual of the file, rigid with its nearest matched joint `j` (or with the root), sits
//!    at the constant `X_j(0)^-1 W P` in `j`'s moving frame, `P` its pose at `q = 0` in the
//!    file; the page draws it at `X_j(q) X_j(0)^-1 W P`.
//!
//! A model whose matched joints do not line up after alignment (within
//! [`ALIGN_TOLERANCE_M`] and [`ALIGN_TOLERANCE_RAD`], e.g. the thesis's tables against the
//! real hand) gets no visuals: the page keeps its stick figure.

use crate::meshes::MeshTable;
use crate::ViewError;
use dexhand::model::visual::{load_visuals, VisualModel, VisualOptions, VisualShape};
use dexhand::record::{KinematicDescription, Placement, RecordError, Recording};
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Largest distance of a matched file joint's origin from the recorded axis line after
/// alignment, m.
pub const ALIGN_TOLERANCE_M: f64 = 2e-3;
/// Largest angle between a matched file joint's axis and the recorded one, rad.
pub const ALIGN_TOLERANCE_RAD: f64 = 0.02;

/// A shape as the page draws it (cylinders and capsules along `z`; full sizes).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PartShape {
    /// A box.
    Box {
        /// Edge lengths, m.
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A cylinder.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
    },
    /// A capsule.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the cylinder part, m.
        length: f64,
    },
    /// An ellipsoid.
    Ellipsoid {
        /// Radii, m.
        radii: [f64; 3],
    },
    /// A mesh of the page's mesh list.
    Mesh {
        /// Index in the mesh list.
        mesh: usize,
        /// Scale per axis.
        scale: [f64; 3],
    },
}

/// One visual on a recorded frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VisualPart {
    /// The recorded joint whose moving frame carries it (`None`: the base frame).
    pub joint: Option<usize>,
    /// Its pose in that frame.
    pub offset: Placement,
    /// What it looks like.
    pub shape: PartShape,
    /// RGBA (0..1), when the file gives one.
    pub color: Option<[f64; 4]>,
}

/// A model file's visuals on one recorded model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelVisuals {
    /// The model file's name.
    pub source: String,
    /// The parts.
    pub parts: Vec<VisualPart>,
    /// Recorded joints matched by a file joint.
    pub matched_joints: usize,
    /// The alignment's rotation, deg, and translation, mm (both 0: the same world).
    pub alignment: [f64; 2],
}

/// A model file's visuals and the mesh files they may load, read once (when the viewer
/// starts).
#[derive(Debug, Clone)]
pub struct ModelGeometry {
    /// The file's visual geometry.
    pub model: VisualModel,
    /// Its mesh files that the page may load (none with `meshes = false`).
    pub meshes: MeshTable,
    /// What was left out and why.
    pub notes: Vec<String>,
}

impl ModelGeometry {
    /// Reads `path` (`.urdf` or MJCF `.xml`); `package_path` is searched first for
    /// `package://` names; `meshes = false` leaves every mesh out (primitives stay).
    ///
    /// # Errors
    /// [`ViewError::Visuals`] when the file cannot be read.
    pub fn load(path: &Path, package_path: &[PathBuf], meshes: bool) -> Result<Self, ViewError> {
        let options = VisualOptions {
            package_path: package_path.to_vec(),
        };
        let model = load_visuals(path, &options).map_err(ViewError::Visuals)?;
        let mut notes = model.notes.clone();
        let table = if meshes {
            let (table, more) = MeshTable::new(&model);
            notes.extend(more);
            table
        } else {
            MeshTable::default()
        };
        Ok(Self {
            model,
            meshes: table,
            notes,
        })
    }

    /// The visuals on each of the recording's models (`None` where the file does not fit),
    /// and the notes (the file's, and why a model got none).
    pub fn attach(&self, recording: &Recording) -> (Vec<Option<ModelVisuals>>, Vec<String>) {
        let mut notes = self.notes.clone();
        let visuals = recording
            .models
            .iter()
            .map(|desc| match attach(desc, &self.model, &self.meshes) {
                Ok(v) => Some(v),
                Err(note) => {
                    notes.push(note);
                    None
                }
            })
            .collect();
        (visuals, notes)
    }
}

/// `file` names the recorded joint `recorded`: equal, or one is the other with a prefix
/// ending in `_`.
pub fn names_match(recorded: &str, file: &str) -> bool {
    let suffix = |long: &str, short: &str| {
        long.strip_suffix(short)
            .is_some_and(|prefix| prefix.ends_with('_'))
    };
    recorded == file || suffix(file, recorded) || suffix(recorded, file)
}

/// The recorded joint frames at `q = 0` (`X_j(0) = X_parent(0) placement_j`) and the base.
fn recorded_frames(
    desc: &KinematicDescription,
) -> Result<(IsometryMatrix3<f64>, Vec<IsometryMatrix3<f64>>), RecordError> {
    let base = desc.base.to_isometry("base")?;
    let mut frames: Vec<IsometryMatrix3<f64>> = Vec::with_capacity(desc.joints.len());
    for j in &desc.joints {
        let parent = match j.parent {
            Some(p) if p < frames.len() => frames[p],
            _ => base,
        };
        frames.push(parent * j.placement.to_isometry(&j.name)?);
    }
    Ok((base, frames))
}

/// One matched joint at `q = 0`: the recorded origin and axis, the file's origin and axis.
struct Pair {
    origin: Vector3<f64>,
    axis: Vector3<f64>,
    file_origin: Vector3<f64>,
    file_axis: Vector3<f64>,
}

/// The worst line distance (m) and axis angle (rad) of the pairs under `w`.
fn misfit(w: &IsometryMatrix3<f64>, pairs: &[Pair]) -> (f64, f64) {
    pairs.iter().fold((0.0f64, 0.0f64), |(d, a), p| {
        let o = w * nalgebra::Point3::from(p.file_origin);
        let off = o.coords - p.origin;
        let line = (off - p.axis * p.axis.dot(&off)).norm();
        let angle = (w.rotation * p.file_axis).angle(&p.axis);
        (d.max(line), a.max(angle))
    })
}

/// The file-to-recording transform `W` (module docs, step 2), or `None` when none fits.
fn align(pairs: &[Pair]) -> Option<IsometryMatrix3<f64>> {
    let fits = |w: &IsometryMatrix3<f64>| {
        let (d, a) = misfit(w, pairs);
        d <= ALIGN_TOLERANCE_M && a <= ALIGN_TOLERANCE_RAD
    };
    let identity = IsometryMatrix3::identity();
    if fits(&identity) {
        return Some(identity);
    }
    // rotation: Kabsch on the axes, R = V diag(1, 1, det(V U^T)) U^T for H = sum b a^T
    let h: Matrix3<f64> = pairs.iter().map(|p| p.file_axis * p.axis.transpose()).sum();
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let rotation = Rotation3::from_matrix_unchecked(r);
    // translation: (sum P_i) t = sum P_i (o_i - R f_i), P_i = I - a_i a_i^T
    let (mut lhs, mut rhs) = (Matrix3::zeros(), Vector3::zeros());
    for p in pairs {
        let proj = Matrix3::identity() - p.axis * p.axis.transpose();
        lhs += proj;
        rhs += proj * (p.origin - rotation * p.file_origin);
    }
    let t = lhs.try_inverse()? * rhs;
    let w = IsometryMatrix3::from_parts(Translation3::from(t), rotation);
    fits(&w).then_some(w)
}

/// The visuals of `file` on the recorded model `desc`; `meshes` gives the page's index of
/// each mesh file (a mesh without one is left out).
///
/// # Errors
/// Why the file does not fit the model (no joint matched, or no alignment fits), as a note.
pub fn attach(
    desc: &KinematicDescription,
    file: &VisualModel,
    meshes: &MeshTable,
) -> Result<ModelVisuals, String> {
    let source = file
        .source
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (base, frames) = recorded_frames(desc).map_err(|e| e.to_string())?;
    // file joint -> recorded joint, when exactly one file joint matches a recorded one
    let mut to_recorded: Vec<Option<usize>> = vec![None; file.joints.len()];
    let mut pairs = Vec::new();
    for (r, j) in desc.joints.iter().enumerate() {
        let mut found = file
            .joints
            .iter()
            .enumerate()
            .filter(|(_, f)| names_match(&j.name, &f.name));
        if let (Some((k, f)), None) = (found.next(), found.next()) {
            to_recorded[k] = Some(r);
            let x = &frames[r];
            pairs.push(Pair {
                origin: x.translation.vector,
                axis: (x.rotation * Vector3::from(j.axis)).normalize(),
                file_origin: f.origin,
                file_axis: f.axis,
            });
        }
    }
    if pairs.is_empty() {
        return Err(format!(
            "{source}: none of its joints is a joint of the recorded model `{}`",
            desc.name
        ));
    }
    let w = align(&pairs).ok_or_else(|| {
        let (d, a) = misfit(&IsometryMatrix3::identity(), &pairs);
        format!(
            "{source} does not fit the recorded model `{}`: its joints do not line up with the \
             recorded ones (off by up to {:.1} mm and {:.1} deg before alignment, and no rigid \
             alignment brings them within {} mm and {:.1} deg)",
            desc.name,
            d * 1e3,
            a.to_degrees(),
            ALIGN_TOLERANCE_M * 1e3,
            ALIGN_TOLERANCE_RAD.to_degrees()
        )
    })?;
    let mut parts = Vec::new();
    for v in &file.visuals {
        // the nearest matched joint at or above the visual's joint
        let mut j = v.joint;
        while let Some(k) = j {
            if to_recorded[k].is_some() {
                break;
            }
            j = file.joints[k].parent;
        }
        let joint = j.and_then(|k| to_recorded[k]);
        let frame = joint.map_or(base, |r| frames[r]);
        let offset = Placement::from_isometry(&(frame.inverse() * w * v.pose));
        let shape = match &v.shape {
            VisualShape::Box { half_extents } => PartShape::Box {
                size: half_extents.map(|h| 2.0 * h),
            },
            VisualShape::Sphere { radius } => PartShape::Sphere { radius: *radius },
            VisualShape::Cylinder {
                radius,
                half_length,
            } => PartShape::Cylinder {
                radius: *radius,
                length: 2.0 * half_length,
            },
            VisualShape::Capsule {
                radius,
                half_length,
            } => PartShape::Capsule {
                radius: *radius,
                length: 2.0 * half_length,
            },
            VisualShape::Ellipsoid { radii } => PartShape::Ellipsoid { radii: *radii },
            VisualShape::Mesh { file, scale } => match meshes.index_of(file) {
                Some(mesh) => PartShape::Mesh {
                    mesh,
                    scale: *scale,
                },
                None => continue,
            },
        };
        parts.push(VisualPart {
            joint,
            offset,
            shape,
            color: v.rgba,
        });
    }
    Ok(ModelVisuals {
        source,
        parts,
        matched_joints: pairs.len(),
        alignment: [
            w.rotation.angle().to_degrees(),
            w.translation.vector.norm() * 1e3,
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexhand::model::visual::{Visual, VisualJoint};
    use std::path::PathBuf;

    #[test]
    fn names_match_by_prefix_ending_in_underscore() {
        assert!(names_match("FFJ3", "rh_FFJ3"));
        assert!(names_match("rh_FFJ3", "FFJ3"));
        assert!(names_match("joint_1.0", "joint_1.0"));
        assert!(!names_match("J3", "rh_FFJ3"));
        assert!(!names_match("FFJ3", "rhFFJ3"));
        assert!(!names_match("FFJ3", "rh_FFJ3_b"));
    }

    /// A two-joint chain recorded in DH-like frames (joint frames turned about their axes),
    /// and the same chain as a file in a world turned by 90 deg about z and shifted.
    #[test]
    fn visuals_land_on_the_recorded_frames_after_alignment() {
        use dexhand::model::{HandBuilder, JointSpec, TipSpec};
        let iso = |t: [f64; 3], axis: Vector3<f64>, angle: f64| {
            IsometryMatrix3::from_parts(
                Translation3::from(Vector3::from(t)),
                Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle),
            )
        };
        // recorded: joint a at the origin about world y, joint b 0.05 up about world y
        let model = HandBuilder::new("rec")
            .joint(JointSpec {
                name: "A".into(),
                parent: None,
                // the joint frame's z is world y: rotate x by -90 deg
                placement: iso([0.0, 0.0, 0.0], Vector3::x(), -std::f64::consts::FRAC_PI_2),
                revolute: true,
                axis: Vector3::z(),
                lower: -1.0,
                upper: 1.0,
            })
            .joint(JointSpec {
                name: "B".into(),
                parent: Some("A".into()),
                // 0.05 along world z = -y of A's frame; extra turn about its own axis
                placement: iso([0.0, -0.05, 0.0], Vector3::z(), 0.3),
                revolute: true,
                axis: Vector3::z(),
                lower: -1.0,
                upper: 1.0,
            })
            .joint(JointSpec {
                name: "C".into(),
                parent: Some("A".into()),
                placement: iso([0.02, 0.0, 0.0], Vector3::z(), 0.0),
                revolute: true,
                axis: Vector3::y(),
                lower: -1.0,
                upper: 1.0,
            })
            .tip(TipSpec {
                name: "t".into(),
                parent: Some("B".into()),
                offset: IsometryMatrix3::identity(),
            })
            .build()
            .unwrap();
        let desc = KinematicDescription::from_model(&model);
        // the file's world: recorded = W file with W a turn about z and a shift
        let w = iso([0.1, 0.2, 0.3], Vector3::z(), std::f64::consts::FRAC_PI_2);
        let wi = w.inverse();
        let joint = |name: &str, parent, o: [f64; 3], a: [f64; 3]| VisualJoint {
            name: name.into(),
            parent,
            // origins anywhere on the axis line (here 10 mm along it)
            origin: (wi * nalgebra::Point3::from(Vector3::from(o) + 0.01 * Vector3::from(a)))
                .coords,
            axis: wi.rotation * Vector3::from(a),
        };
        let part_pose = iso([0.0, 0.0, 0.07], Vector3::x(), 0.2);
        let file = VisualModel {
            source: PathBuf::from("x/hand.urdf"),
            joints: vec![
                joint("rh_A", None, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
                joint("rh_B", Some(0), [0.0, 0.0, 0.05], [0.0, 1.0, 0.0]),
                joint("rh_C", Some(0), [0.02, 0.0, 0.0], [0.0, 0.0, 1.0]),
                joint("rh_D", Some(1), [0.0, 0.0, 0.06], [0.0, 1.0, 0.0]),
            ],
            visuals: vec![
                Visual {
                    body: "root".into(),
                    joint: None,
                    pose: wi,
                    shape: VisualShape::Sphere { radius: 0.01 },
                    rgba: None,
                },
                Visual {
                    body: "under_d".into(),
                    joint: Some(3),
                    pose: wi * part_pose,
                    shape: VisualShape::Box {
                        half_extents: [0.01, 0.02, 0.03],
                    },
                    rgba: Some([1.0, 0.0, 0.0, 1.0]),
                },
            ],
            mesh_folders: vec![],
            notes: vec![],
        };
        // C's axis is flipped between the two: the alignment does not fit
        let e = attach(&desc, &file, &MeshTable::default()).unwrap_err();
        assert!(e.contains("does not fit"), "{e}");
        let mut file = file;
        file.joints[2].axis = -file.joints[2].axis;
        let v = attach(&desc, &file, &MeshTable::default()).unwrap();
        assert_eq!(v.matched_joints, 3, "D is not recorded");
        assert!((v.alignment[0] - 90.0).abs() < 1e-6, "{:?}", v.alignment);
        // the root part is at the recorded world origin (the base is the identity)
        assert_eq!(v.parts[0].joint, None);
        let p0 = v.parts[0].offset.to_isometry("p0").unwrap();
        assert!(p0.translation.vector.norm() < 1e-9);
        // the part under D rides on B (D is not recorded) at its pose in the recorded world
        assert_eq!(v.parts[1].joint, Some(1));
        assert_eq!(
            v.parts[1].shape,
            PartShape::Box {
                size: [0.02, 0.04, 0.06]
            }
        );
        let (_, frames) = recorded_frames(&desc).unwrap();
        let at = frames[1] * v.parts[1].offset.to_isometry("p1").unwrap();
        assert!((at.translation.vector - part_pose.translation.vector).norm() < 1e-9);
        assert!(at.rotation.angle_to(&part_pose.rotation) < 1e-9);
    }
}
