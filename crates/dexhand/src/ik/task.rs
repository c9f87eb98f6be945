//! The task of one iteration: the weighted rows and clamped errors of every targeted tip, in
//! blocks of 3 (position), 6 (position + orientation) or 5 rows (position + direction).

use super::pose_error::{direction_error, orthonormal_complement, rotation_error};
use super::{IkSettings, OrientationTarget, StepContext, Targets};
use crate::data::HandData;
use crate::model::HandModel;
use nalgebra::{DMatrix, Unit, Vector3};

/// What the rows of one tip's block are (rows 0-2 are always its position).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BlockKind {
    /// 3 rows: `w J_p`.
    Position,
    /// 6 rows: `w J_p` and `w L J_w` (the tip's angular velocity, world frame).
    Pose,
    /// 5 rows: `w J_p` and `w L b_k^T J_w` for the two unit vectors `b_1`, `b_2` orthogonal to
    /// the tip's current direction `d` (the angular velocities that turn `d`; the turn about
    /// `d` leaves the direction as it is).
    Direction {
        /// `d`: the tip's direction axis in the world frame at this iterate.
        direction: Vector3<f64>,
        /// `b_1`, `b_2` ([`super::pose_error::orthonormal_complement`] of `d`).
        basis: [Vector3<f64>; 2],
    },
}

/// One targeted tip's rows in the task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskBlock {
    /// The model tip.
    pub tip: usize,
    /// Its weight `w` (multiplies every row and error of the block).
    pub weight: f64,
    /// First row of the block.
    pub start: usize,
    /// What the rows are.
    pub kind: BlockKind,
}

impl TaskBlock {
    /// Number of rows: 3, 6 or 5.
    pub fn rows(&self) -> usize {
        match self.kind {
            BlockKind::Position => 3,
            BlockKind::Pose => 6,
            BlockKind::Direction { .. } => 5,
        }
    }
}

/// Position-only blocks for `tips` (3 rows each, in order) and their `(start, len)` rows:
/// for callers that build a [`StepContext`] by hand.
pub fn position_blocks(tips: &[usize], weights: &[f64]) -> (Vec<TaskBlock>, Vec<(usize, usize)>) {
    let blocks: Vec<TaskBlock> = tips
        .iter()
        .zip(weights)
        .enumerate()
        .map(|(b, (&tip, &weight))| TaskBlock {
            tip,
            weight,
            start: 3 * b,
            kind: BlockKind::Position,
        })
        .collect();
    let rows = blocks.iter().map(|b| (b.start, 3)).collect();
    (blocks, rows)
}

/// The task rows of the targeted tips, built by [`Task::fill`] from the FK and Jacobians of
/// one iterate, and sized once per set of targeted tips and row counts.
///
/// Rows of tip `t` with weight `w`: `w J_p` with error `w clamp(p_target - p, dx_max)`; for an
/// orientation, `w L J_w` with error `w L clamp(log(R_target R^T), orientation_clamp)`; for a
/// direction `n` of the tip axis `a` (current `d = R a`), `w L b_k^T J_w` with error
/// `w L b_k . clamp(theta u)`, where `theta u` is the smallest rotation taking `d` to `n`
/// ([`super::pose_error::direction_error`], orthogonal to `d`, so its two components in
/// `b_1`, `b_2` are all of it). `L` is [`IkSettings::orientation_scale`].
#[derive(Debug, Clone)]
pub struct Task {
    blocks: Vec<TaskBlock>,
    row_blocks: Vec<(usize, usize)>,
    jacobian: DMatrix<f64>,
    error: Vec<f64>,
    orientation: bool,
}

impl Task {
    /// An empty task for a model with `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            blocks: Vec::new(),
            row_blocks: Vec::new(),
            jacobian: DMatrix::zeros(0, n),
            error: Vec::new(),
            orientation: false,
        }
    }

    /// Lays out the blocks for the targeted tips (allocates only when the tips or their row
    /// counts change).
    pub fn prepare(&mut self, model: &HandModel, targets: &Targets) {
        let same = self.blocks.len() == targets.count()
            && targets
                .targeted()
                .zip(&self.blocks)
                .all(|(t, b)| b.tip == t && b.rows() == targets.orientation(t).rows());
        if same {
            return;
        }
        self.blocks.clear();
        self.row_blocks.clear();
        let mut start = 0;
        for t in targets.targeted() {
            let kind = match targets.orientation(t) {
                OrientationTarget::Free => BlockKind::Position,
                OrientationTarget::Full(_) => BlockKind::Pose,
                OrientationTarget::Direction { .. } => BlockKind::Direction {
                    direction: Vector3::zeros(),
                    basis: [Vector3::zeros(); 2],
                },
            };
            let block = TaskBlock {
                tip: t,
                weight: targets.weight(t),
                start,
                kind,
            };
            self.row_blocks.push((start, block.rows()));
            start += block.rows();
            self.blocks.push(block);
        }
        self.orientation = self.blocks.iter().any(|b| b.rows() > 3);
        self.jacobian = DMatrix::zeros(start, model.dof());
        self.error = vec![0.0; start];
    }

    /// Fills the rows and errors at the iterate of `data` (call `forward_kinematics` and
    /// `compute_jacobians` first, and [`Task::prepare`] with the same targets).
    /// Allocation-free.
    pub fn fill(&mut self, data: &HandData, targets: &Targets, settings: &IkSettings) {
        let (m, n) = self.jacobian.shape();
        let full_m = data.jacobian_position.nrows();
        for b in &mut self.blocks {
            b.weight = targets.weight(b.tip);
        }
        // position rows (column-major copy), one block at a time: the ranges are checked once
        // per block, so the loop over the columns has no bounds checks
        {
            let src = data.jacobian_position.as_slice();
            let dst = self.jacobian.as_mut_slice();
            // every tip targeted in order with position rows only (the whole hand's usual
            // task): each column is the source column, weighted by blocks, in one pass
            let in_order = m == full_m
                && self
                    .blocks
                    .iter()
                    .enumerate()
                    .all(|(i, b)| b.tip == i && b.start == 3 * i);
            if in_order {
                let columns = src.chunks_exact(full_m).zip(dst.chunks_exact_mut(m));
                for (s_col, d_col) in columns.take(n) {
                    let rows = s_col.chunks_exact(3).zip(d_col.chunks_exact_mut(3));
                    for ((s3, d3), b) in rows.zip(&self.blocks) {
                        let w = b.weight;
                        d3.copy_from_slice(&[w * s3[0], w * s3[1], w * s3[2]]);
                    }
                }
            }
            for b in self.blocks.iter().filter(|_| !in_order) {
                let (w, d, s) = (b.weight, b.start, 3 * b.tip);
                assert!(
                    d + 3 <= m && s + 3 <= full_m,
                    "task rows inside the Jacobians"
                );
                let columns = src.chunks_exact(full_m).zip(dst.chunks_exact_mut(m));
                for (s_col, d_col) in columns.take(n) {
                    d_col[d] = w * s_col[s];
                    d_col[d + 1] = w * s_col[s + 1];
                    d_col[d + 2] = w * s_col[s + 2];
                }
            }
        }
        for b in &self.blocks {
            let target = targets.position(b.tip).expect("targeted tip");
            let mut e = target - data.tip_position(b.tip);
            let len = e.norm();
            if len > settings.dx_max {
                e *= settings.dx_max / len;
            }
            for r in 0..3 {
                self.error[b.start + r] = b.weight * e[r];
            }
        }
        if self.orientation {
            self.fill_orientation(data, targets, settings);
        }
    }

    fn fill_orientation(&mut self, data: &HandData, targets: &Targets, settings: &IkSettings) {
        let (m, n) = self.jacobian.shape();
        let full_m = data.jacobian_orientation.nrows();
        let src = data.jacobian_orientation.as_slice();
        let dst = self.jacobian.as_mut_slice();
        let clamp = |mut v: Vector3<f64>| {
            let len = v.norm();
            if len > settings.orientation_clamp {
                v *= settings.orientation_clamp / len;
            }
            v
        };
        for b in &mut self.blocks {
            let (t, s) = (b.tip, b.start + 3);
            let wl = b.weight * settings.orientation_scale;
            let rotation = &data.tip_poses[t].rotation;
            match *targets.orientation(t) {
                OrientationTarget::Free => {}
                OrientationTarget::Full(q) => {
                    let e = clamp(rotation_error(&q, rotation));
                    for r in 0..3 {
                        self.error[s + r] = wl * e[r];
                    }
                    for j in 0..n {
                        for r in 0..3 {
                            dst[j * m + s + r] = wl * src[j * full_m + 3 * t + r];
                        }
                    }
                    b.kind = BlockKind::Pose;
                }
                OrientationTarget::Direction { direction, axis } => {
                    let d = Unit::new_normalize(rotation * axis.into_inner());
                    let basis = orthonormal_complement(&d);
                    let e = clamp(direction_error(&direction, &d));
                    for k in 0..2 {
                        self.error[s + k] = wl * basis[k].dot(&e);
                    }
                    for j in 0..n {
                        let c = &src[j * full_m + 3 * t..j * full_m + 3 * t + 3];
                        for k in 0..2 {
                            let bk = &basis[k];
                            dst[j * m + s + k] = wl * (bk.x * c[0] + bk.y * c[1] + bk.z * c[2]);
                        }
                    }
                    b.kind = BlockKind::Direction {
                        direction: d.into_inner(),
                        basis,
                    };
                }
            }
        }
    }

    /// Folds the followers' columns into their leaders'
    /// ([`crate::kinematics::fold_followers`]): the task in the independent coordinates.
    /// Call after [`Task::fill`].
    pub fn fold_followers(&mut self, model: &HandModel) {
        crate::kinematics::fold_followers(model, &mut self.jacobian);
    }

    /// Zeroes column `j` (a joint out of this step's solve).
    pub fn zero_column(&mut self, j: usize) {
        let m = self.jacobian.nrows();
        self.jacobian.as_mut_slice()[j * m..(j + 1) * m].fill(0.0);
    }

    /// `(J^T e)_j`: joint `j`'s component of the steepest-descent direction of the task
    /// error (minus the gradient of `||e - J dq||^2 / 2` at `dq = 0`).
    pub fn gradient(&self, j: usize) -> f64 {
        let m = self.jacobian.nrows();
        let column = &self.jacobian.as_slice()[j * m..(j + 1) * m];
        column.iter().zip(&self.error).map(|(a, e)| a * e).sum()
    }

    /// `(m x n)`: the task Jacobian.
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.jacobian
    }

    /// `(m)` m: the task error.
    pub fn error(&self) -> &[f64] {
        &self.error
    }

    /// The blocks, one per targeted tip in tip order.
    pub fn blocks(&self) -> &[TaskBlock] {
        &self.blocks
    }

    /// `(start, len)` of each block's rows.
    pub fn row_blocks(&self) -> &[(usize, usize)] {
        &self.row_blocks
    }

    /// The step context of this task.
    #[allow(clippy::too_many_arguments)]
    pub fn context<'a>(
        &'a self,
        model: &'a HandModel,
        data: &'a HandData,
        q: &'a [f64],
        active: &'a [bool],
        gamma_max: f64,
        orientation_scale: f64,
    ) -> StepContext<'a> {
        StepContext {
            model,
            data,
            q,
            jacobian: &self.jacobian,
            error: &self.error,
            blocks: &self.blocks,
            row_blocks: &self.row_blocks,
            active,
            gamma_max,
            orientation_scale,
        }
    }
}
