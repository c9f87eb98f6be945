//! Forward kinematics of every joint and fingertip frame in one pass.

use crate::data::HandData;
use crate::error::InputError;
use crate::model::{HandModel, JointKind};
use nalgebra::{IsometryMatrix3, Rotation3, Translation3};

/// Computes every joint frame and fingertip frame for configuration `q` (`(n)`, rad or m,
/// model joint order) and stores them, and `q`, in `data`.
///
/// For joint `i` with parent `p`: `X_i = X_p * placement_i * motion_i(q_i)`, with
/// `motion = Rot(axis, q)` (revolute) or `Trans(q axis)` (prismatic); tip `t` on joint `j`:
/// `X_t = X_j * offset_t`. For a DH model this is the product of the textbook DH matrices
/// (docs/DESIGN.md section 0). Allocation-free.
///
/// # Errors
/// [`InputError::WrongLength`] if `q.len() != model.dof()`, [`InputError::NotFinite`] for a NaN
/// or infinite entry (named by joint). `data` is unchanged on error.
pub fn forward_kinematics(
    model: &HandModel,
    data: &mut HandData,
    q: &[f64],
) -> Result<(), InputError> {
    super::configuration::check_configuration(model, q)?;
    // every angle's sine and cosine first (up to SINCOS_AHEAD joints): the library calls run
    // back to back, and the products below have no call in their midst to spill around
    let ahead = q.len() <= SINCOS_AHEAD;
    let mut sin_cos = [(0.0, 1.0); SINCOS_AHEAD];
    if ahead {
        for ((sc, &qi), kind) in sin_cos.iter_mut().zip(q).zip(&model.kinds) {
            if is_z_revolute(kind) {
                *sc = qi.sin_cos();
            }
        }
    }
    // the previous joint's pose, kept at hand: it is the parent of most joints (a finger's
    // chain), and reading it back from `joint_poses` right after storing it stalls the load
    let mut previous = model.base;
    for (i, &qi) in q.iter().enumerate() {
        let parent = match model.parents[i] {
            Some(p) if p + 1 == i => previous,
            Some(p) => data.joint_poses[p],
            None => model.base,
        };
        let fixed = parent * model.placements[i];
        let pose = match model.kinds[i] {
            ref kind if is_z_revolute(kind) => {
                // z axis (every DH joint): R Rz(q) mixes the first two columns only
                let (s, c) = if ahead { sin_cos[i] } else { qi.sin_cos() };
                let r = fixed.rotation.matrix();
                let (c0, c1) = (r.column(0).into_owned(), r.column(1).into_owned());
                let mut m = *r;
                m.set_column(0, &(c0 * c + c1 * s));
                m.set_column(1, &(c1 * c - c0 * s));
                IsometryMatrix3::from_parts(fixed.translation, Rotation3::from_matrix_unchecked(m))
            }
            JointKind::Revolute { axis } => fixed * Rotation3::from_axis_angle(&axis, qi),
            JointKind::Prismatic { axis } => fixed * Translation3::from(axis.into_inner() * qi),
        };
        data.joint_axes[i] = pose.rotation * model.kinds[i].axis().into_inner();
        data.joint_origins[i] = pose.translation.vector;
        data.joint_poses[i] = pose;
        previous = pose;
        data.q[i] = qi;
    }
    for t in 0..model.n_tips() {
        let parent = match model.tip_parents[t] {
            Some(p) => data.joint_poses[p],
            None => model.base,
        };
        data.tip_poses[t] = parent * model.tip_offsets[t];
    }
    Ok(())
}

/// The most joints whose `sin_cos` [`forward_kinematics`] takes ahead, on the stack.
const SINCOS_AHEAD: usize = 32;

/// A revolute joint about its frame's z axis (every DH joint).
#[inline(always)]
fn is_z_revolute(kind: &JointKind) -> bool {
    matches!(kind, JointKind::Revolute { axis } if axis.x == 0.0 && axis.y == 0.0 && axis.z == 1.0)
}
