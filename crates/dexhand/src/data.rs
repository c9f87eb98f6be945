//! [`HandData`]: the preallocated workspace of the kinematic algorithms.

use crate::model::HandModel;
use nalgebra::{DMatrix, IsometryMatrix3, Vector3};

/// Mutable results of the kinematic algorithms for one [`HandModel`], sized once by
/// [`HandData::new`]. Hot functions take `(&HandModel, &mut HandData, ..)` and allocate
/// nothing.
#[derive(Debug, Clone)]
pub struct HandData {
    // -- written by `forward_kinematics`
    /// `(n)` rad or m: the configuration of the last `forward_kinematics` call.
    pub q: Vec<f64>,
    /// `(n)`: each joint's moving frame (after its motion) in the world frame.
    pub joint_poses: Vec<IsometryMatrix3<f64>>,
    /// `(n)` unit vectors, world frame: each joint's axis.
    pub joint_axes: Vec<Vector3<f64>>,
    /// `(n)` m, world frame: each joint frame's origin (a point on the axis).
    pub joint_origins: Vec<Vector3<f64>>,
    /// `(n_tips)`: each fingertip frame in the world frame.
    pub tip_poses: Vec<IsometryMatrix3<f64>>,

    // -- written by `compute_jacobians`
    /// `(3 n_tips x n)` m/rad, world-aligned axes: rows `3t..3t+3` map `dq` to the linear
    /// velocity of tip `t`'s origin. Columns of joints a tip does not depend on are zero.
    pub jacobian_position: DMatrix<f64>,
    /// `(3 n_tips x n)` rad/rad, world frame: rows `3t..3t+3` map `dq` to tip `t`'s angular
    /// velocity.
    pub jacobian_orientation: DMatrix<f64>,
}

impl HandData {
    /// Allocates every buffer for `model`; the configuration is all zeros (call
    /// `forward_kinematics` before reading the frames).
    pub fn new(model: &HandModel) -> Self {
        let n = model.dof();
        let m = 3 * model.n_tips();
        Self {
            q: vec![0.0; n],
            joint_poses: vec![IsometryMatrix3::identity(); n],
            joint_axes: vec![Vector3::zeros(); n],
            joint_origins: vec![Vector3::zeros(); n],
            tip_poses: vec![IsometryMatrix3::identity(); model.n_tips()],
            jacobian_position: DMatrix::zeros(m, n),
            jacobian_orientation: DMatrix::zeros(m, n),
        }
    }

    /// Tip `t`'s position in the world frame (m). Call `forward_kinematics` first.
    pub fn tip_position(&self, t: usize) -> Vector3<f64> {
        self.tip_poses[t].translation.vector
    }
}
