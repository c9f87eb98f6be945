//! The kinematic description of a [`HandModel`] as a recording stores it: everything forward
//! kinematics needs (the tree, the placements, the axes), in plain numbers.

use super::RecordError;
use crate::model::{HandBuilder, HandModel, JointKind, JointSpec, TipSpec};
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};
use serde::{Deserialize, Serialize};

/// A rigid placement: `x_parent = rotation * x_child + translation`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// Translation, m.
    pub translation: [f64; 3],
    /// Rotation matrix, row-major (`rotation[r][c]`), orthonormal with determinant +1.
    pub rotation: [[f64; 3]; 3],
}

impl Placement {
    /// The placement of an isometry.
    pub fn from_isometry(iso: &IsometryMatrix3<f64>) -> Self {
        let r = iso.rotation.matrix();
        let t = iso.translation.vector;
        Self {
            translation: [t.x, t.y, t.z],
            rotation: [
                [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
            ],
        }
    }

    /// The isometry, after checking that every number is finite and that the rotation is
    /// orthonormal with determinant +1 (to 1e-6).
    ///
    /// # Errors
    /// [`RecordError::Invalid`] naming `context`.
    pub fn to_isometry(&self, context: &str) -> Result<IsometryMatrix3<f64>, RecordError> {
        let r = self.rotation;
        let m = Matrix3::new(
            r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
        );
        let t = Vector3::from(self.translation);
        if !m.iter().chain(t.iter()).all(|v| v.is_finite()) {
            return Err(RecordError::invalid(context, "a non-finite number"));
        }
        let defect = (m.transpose() * m - Matrix3::identity()).abs().max();
        if defect > 1e-6 || (m.determinant() - 1.0).abs() > 1e-6 {
            return Err(RecordError::invalid(
                context,
                format!("a rotation that is not orthonormal with determinant 1 (|R^T R - I| = {defect:.2e}, det = {:.6})", m.determinant()),
            ));
        }
        Ok(IsometryMatrix3::from_parts(
            Translation3::from(t),
            Rotation3::from_matrix_unchecked(m),
        ))
    }
}

/// Motion type of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointMotion {
    /// Rotation by `q` rad about the axis (right-hand rule).
    Revolute,
    /// Translation by `q` m along the axis.
    Prismatic,
}

/// One joint of the tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointDescription {
    /// Joint name.
    pub name: String,
    /// Index of the parent joint (smaller than this joint's), `None`: attached to the base.
    pub parent: Option<usize>,
    /// Joint frame at `q = 0` in the parent joint's moving frame (or the base frame).
    pub placement: Placement,
    /// Motion type.
    pub motion: JointMotion,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Lower limit (rad or m).
    pub lower: f64,
    /// Upper limit (rad or m).
    pub upper: f64,
}

/// One fingertip frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TipDescription {
    /// Tip name.
    pub name: String,
    /// Index of the joint that carries the tip, `None`: the base.
    pub parent: Option<usize>,
    /// Tip frame in its parent joint's moving frame.
    pub offset: Placement,
}

/// A model's kinematic tree in plain numbers (recorded once per model in a
/// [`super::Recording`]). Forward kinematics from it is exactly the library's
/// ([`crate::kinematics::forward_kinematics`]): for joint `i` with parent `p`,
/// `X_i = X_p * placement_i * motion_i(q_i)` (`X_p` = `base` for a root joint), and
/// `X_tip = X_parent * offset`.
///
/// Couplings (J1 <= J2) are not recorded: they constrain `q`, and the recorded `q` already
/// satisfies them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KinematicDescription {
    /// Model name.
    pub name: String,
    /// Placement of the tree's root frame in the world frame.
    pub base: Placement,
    /// Joints in coordinate order (`q[i]` moves `joints[i]`), parents first.
    pub joints: Vec<JointDescription>,
    /// Fingertips in tip order.
    pub tips: Vec<TipDescription>,
}

impl KinematicDescription {
    /// The description of `model`.
    pub fn from_model(model: &HandModel) -> Self {
        let joints = (0..model.dof())
            .map(|j| {
                let kind = model.kinds()[j];
                let a = kind.axis();
                JointDescription {
                    name: model.joint_names()[j].clone(),
                    parent: model.parent(j),
                    placement: Placement::from_isometry(&model.placements()[j]),
                    motion: match kind {
                        JointKind::Revolute { .. } => JointMotion::Revolute,
                        JointKind::Prismatic { .. } => JointMotion::Prismatic,
                    },
                    axis: [a.x, a.y, a.z],
                    lower: model.lower()[j],
                    upper: model.upper()[j],
                }
            })
            .collect();
        let tips = (0..model.n_tips())
            .map(|t| TipDescription {
                name: model.tip_names()[t].clone(),
                parent: model.tip_parent(t),
                offset: Placement::from_isometry(model.tip_offset(t)),
            })
            .collect();
        Self {
            name: model.name().to_string(),
            base: Placement::from_isometry(model.base()),
            joints,
            tips,
        }
    }

    /// Number of joint coordinates.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Number of fingertips.
    pub fn n_tips(&self) -> usize {
        self.tips.len()
    }

    /// Rebuilds the model through [`HandBuilder`] (which checks the tree, the axes and the
    /// limits), after checking the placements. The rebuilt model's forward kinematics equals
    /// the recorded model's.
    ///
    /// # Errors
    /// [`RecordError::Invalid`] for a bad placement or a parent index that does not precede
    /// its child, [`RecordError::Model`] for what [`HandBuilder::build`] rejects.
    pub fn to_model(&self) -> Result<HandModel, RecordError> {
        let context = |what: &str| format!("model `{}`: {what}", self.name);
        let mut b =
            HandBuilder::new(self.name.clone()).base(self.base.to_isometry(&context("base"))?);
        let parent_name = |p: Option<usize>, before: usize, what: &str| match p {
            None => Ok(None),
            Some(p) if p < before && p < self.joints.len() => Ok(Some(self.joints[p].name.clone())),
            Some(p) => Err(RecordError::invalid(
                context(what),
                format!("parent index {p}, which does not precede it"),
            )),
        };
        for (i, j) in self.joints.iter().enumerate() {
            let what = format!("joint `{}`", j.name);
            b = b.joint(JointSpec {
                name: j.name.clone(),
                parent: parent_name(j.parent, i, &what)?,
                placement: j.placement.to_isometry(&context(&what))?,
                revolute: j.motion == JointMotion::Revolute,
                axis: Vector3::from(j.axis),
                lower: j.lower,
                upper: j.upper,
            });
        }
        for t in &self.tips {
            let what = format!("tip `{}`", t.name);
            b = b.tip(TipSpec {
                name: t.name.clone(),
                parent: parent_name(t.parent, self.joints.len(), &what)?,
                offset: t.offset.to_isometry(&context(&what))?,
            });
        }
        b.build().map_err(|source| RecordError::Model {
            name: self.name.clone(),
            source,
        })
    }
}
