//! The analytic whole-tree Jacobian and its derivative along one joint.

use super::Frame;
use crate::data::HandData;
use crate::model::HandModel;
use nalgebra::{DMatrix, Vector3};

/// Fills `data.jacobian_position` and `data.jacobian_orientation` (each `3 n_tips x n`,
/// world-aligned) for the configuration of the last `forward_kinematics` call.
///
/// Column `j` of tip `t`'s block (docs/DESIGN.md section 2): for a revolute joint on the tip's
/// path, `z_j x (p_t - o_j)` (linear) and `z_j` (angular); for a prismatic one, `z_j` and 0;
/// zero for a joint not on the path. The wrist joints are on every tip's path, so they appear
/// in every block: this is the whole-hand Jacobian (15 x 24 for the Shadow Hand's positions).
/// Allocation-free.
pub fn compute_jacobians(model: &HandModel, data: &mut HandData) {
    jacobians(model, data, true);
}

/// [`compute_jacobians`] without zeroing the entries off the tips' supports first: for a
/// `data` whose entries there are zero already (only ever written by these two functions
/// for models with `model`'s supports). The same values, without the two matrices' fill.
pub(crate) fn compute_jacobians_on_supports(model: &HandModel, data: &mut HandData) {
    jacobians(model, data, false);
}

#[inline(always)]
fn jacobians(model: &HandModel, data: &mut HandData, zero: bool) {
    let (n, m) = (model.dof(), 3 * model.n_tips());
    let HandData {
        tip_poses,
        joint_axes,
        joint_origins,
        jacobian_position,
        jacobian_orientation,
        ..
    } = data;
    assert_eq!(
        jacobian_position.shape(),
        (m, n),
        "HandData made for this model"
    );
    assert_eq!(
        jacobian_orientation.shape(),
        (m, n),
        "HandData made for this model"
    );
    // column-major: tip t's three rows of column j are contiguous; only the joints on a
    // tip's path (its support) give it non-zero entries
    let (jp, jo) = (
        jacobian_position.as_mut_slice(),
        jacobian_orientation.as_mut_slice(),
    );
    if zero {
        jp.fill(0.0);
        jo.fill(0.0);
    }
    for (t, pose) in tip_poses.iter().enumerate() {
        let p = pose.translation.vector;
        for &j in model.support(t) {
            let z = joint_axes[j];
            let at = j * m + 3 * t;
            let (lin, ang) = if model.kinds[j].is_revolute() {
                (z.cross(&(p - joint_origins[j])), z)
            } else {
                (z, Vector3::zeros())
            };
            jp[at..at + 3].copy_from_slice(lin.as_slice());
            jo[at..at + 3].copy_from_slice(ang.as_slice());
        }
    }
}

/// Folds each follower's column into its independent joint's: `J[:, l] += m_f J[:, f]`,
/// then `J[:, f] = 0`, for every follower `f` of `l` with composed multiplier `m_f`
/// (docs/DESIGN.md section 11). Since `q_f = m_f q_l + c_f`, the folded column `l` is the
/// derivative of the task along the independent coordinate `q_l` with every follower derived.
/// `jacobian` is any matrix with one column per joint (the whole-hand Jacobians, a task
/// Jacobian). Allocation-free; nothing to do without mimics.
///
/// # Panics
/// If `jacobian` does not have `n` columns (a programming error).
pub fn fold_followers(model: &HandModel, jacobian: &mut DMatrix<f64>) {
    if !model.has_followers() {
        return;
    }
    let (m, n) = jacobian.shape();
    assert_eq!(n, model.dof(), "fold_followers: one column per joint");
    let data = jacobian.as_mut_slice();
    for &l in model.independent_joints() {
        for &(f, multiplier) in model.followers(l) {
            // the leader and follower columns, apart (f != l: a follower is not independent)
            let (col_l, col_f) = if l < f {
                let (a, b) = data.split_at_mut(f * m);
                (&mut a[l * m..(l + 1) * m], &mut b[..m])
            } else {
                let (a, b) = data.split_at_mut(l * m);
                (&mut b[..m], &mut a[f * m..(f + 1) * m])
            };
            for (x, y) in col_l.iter_mut().zip(col_f.iter_mut()) {
                *x += multiplier * *y;
                *y = 0.0;
            }
        }
    }
}

/// Copies tip `t`'s 6-row Jacobian (rows 0-2 linear, 3-5 angular) into `out` (`6 x n`),
/// expressed in `frame`. Call [`compute_jacobians`] first.
///
/// # Panics
/// If `out` is not `6 x n` or `t` is out of range (a programming error, not input).
pub fn tip_jacobian(
    model: &HandModel,
    data: &HandData,
    t: usize,
    frame: Frame,
    out: &mut DMatrix<f64>,
) {
    assert_eq!(
        out.shape(),
        (6, model.dof()),
        "tip_jacobian: out must be 6 x n"
    );
    let r_t = data.tip_poses[t].rotation.matrix().transpose();
    for j in 0..model.dof() {
        let mut lin = Vector3::zeros();
        let mut ang = Vector3::zeros();
        for r in 0..3 {
            lin[r] = data.jacobian_position[(3 * t + r, j)];
            ang[r] = data.jacobian_orientation[(3 * t + r, j)];
        }
        if frame == Frame::Local {
            lin = r_t * lin;
            ang = r_t * ang;
        }
        for r in 0..3 {
            out[(r, j)] = lin[r];
            out[(3 + r, j)] = ang[r];
        }
    }
}

/// Writes `dJ/dq_j`, the derivative of the whole-hand Jacobian along joint `j`, into
/// `out_position` (and `out_orientation` if given), each `3 n_tips x n`. The joint-limit task
/// of the extended SDLS (docs/DESIGN.md section 2: `J_add` from `dJ/dtheta`) needs only its
/// contraction with fixed covectors, [`jacobian_derivative_contraction`], which is tested
/// against this. Call [`compute_jacobians`] first.
///
/// With `w_k = z_k` for a revolute joint and 0 for a prismatic one, for joints `k`, `j` on
/// tip `t`'s path: if `k` is `j` or an ancestor of `j`, `dJ_k/dq_j = w_k x J_j` (only the tip
/// moves) and the angular part is 0; if `j` is an ancestor of `k`, `dJ_k/dq_j = w_j x J_k`
/// (the subtree turns rigidly) and the angular part is `w_j x w_k`. Zero elsewhere.
/// Allocation-free.
///
/// # Panics
/// If an output is not `3 n_tips x n` or `j >= n` (programming errors).
pub fn jacobian_derivative(
    model: &HandModel,
    data: &HandData,
    j: usize,
    out_position: &mut DMatrix<f64>,
    mut out_orientation: Option<&mut DMatrix<f64>>,
) {
    let n = model.dof();
    let m = 3 * model.n_tips();
    assert!(j < n, "jacobian_derivative: joint index out of range");
    assert_eq!(
        out_position.shape(),
        (m, n),
        "jacobian_derivative: out must be 3 n_tips x n"
    );
    let w = |k: usize| {
        if model.kinds[k].is_revolute() {
            data.joint_axes[k]
        } else {
            Vector3::zeros()
        }
    };
    let col = |t: usize, k: usize| {
        Vector3::new(
            data.jacobian_position[(3 * t, k)],
            data.jacobian_position[(3 * t + 1, k)],
            data.jacobian_position[(3 * t + 2, k)],
        )
    };
    let w_j = w(j);
    for t in 0..model.n_tips() {
        let on_path = model.tip_depends_on(t, j);
        let j_j = col(t, j);
        for k in 0..n {
            let (lin, ang) = if !on_path || !model.tip_depends_on(t, k) {
                (Vector3::zeros(), Vector3::zeros())
            } else if model.is_ancestor_or_self(k, j) {
                (w(k).cross(&j_j), Vector3::zeros())
            } else {
                (w_j.cross(&col(t, k)), w_j.cross(&w(k)))
            };
            for r in 0..3 {
                out_position[(3 * t + r, k)] = lin[r];
            }
            if let Some(o) = out_orientation.as_deref_mut() {
                for r in 0..3 {
                    o[(3 * t + r, k)] = ang[r];
                }
            }
        }
    }
}

/// The derivative of the Jacobian contracted with fixed per-tip covectors, without forming
/// any `dJ/dq_j`: `out[(k, j)] = sum_t lin_t . dJp_{t,k}/dq_j + ang_t . dJw_{t,k}/dq_j`
/// (`n x n`; `lin`, `ang`: `(n_tips)`, one linear and one angular covector per tip, zero for
/// a tip that does not count). For `ang = 0` it is the Hessian of `sum_t lin_t . p_t(q)`, a
/// symmetric matrix; the extended SDLS needs it as `d(J^T w)/dq` with `w` held fixed.
///
/// From the cases of [`jacobian_derivative`] and `a . (b x c) = b . (c x a)`: with
/// `S_b = sum_{t moved by b} Jp_{t,b} x lin_t` and `T_b = S_b + w_b x sum_{t moved by b}
/// ang_t`, `out[(k, j)] = w_k . S_j` when `k` is `j` or an ancestor of `j` (only the tip
/// moves), `w_j . T_k` when `j` is an ancestor of `k` (the subtree turns rigidly), 0
/// otherwise. `O(n n_tips + n^2)` against `O(n^2 n_tips)` for the `n` derivatives. `sums`
/// is scratch of `2 n` vectors. Call [`compute_jacobians`] first. Allocation-free.
///
/// # Panics
/// If `out` is not `n x n`, `lin` or `ang` not `(n_tips)`, or `sums` shorter than `2 n`
/// (programming errors).
pub fn jacobian_derivative_contraction(
    model: &HandModel,
    data: &HandData,
    lin: &[Vector3<f64>],
    ang: &[Vector3<f64>],
    sums: &mut [Vector3<f64>],
    out: &mut DMatrix<f64>,
) {
    let n = model.dof();
    let m = 3 * model.n_tips();
    assert_eq!(out.shape(), (n, n), "contraction: out must be n x n");
    assert!(
        lin.len() == model.n_tips() && ang.len() == model.n_tips(),
        "contraction: one covector per tip"
    );
    assert!(sums.len() >= 2 * n, "contraction: 2 n scratch vectors");
    let (s, t) = sums.split_at_mut(n);
    s.fill(Vector3::zeros());
    t[..n].fill(Vector3::zeros());
    let w = |k: usize| {
        if model.kinds[k].is_revolute() {
            data.joint_axes[k]
        } else {
            Vector3::zeros()
        }
    };
    let jp = data.jacobian_position.as_slice();
    for tip in 0..model.n_tips() {
        let (l, a) = (lin[tip], ang[tip]);
        for &b in model.support(tip) {
            let c = &jp[b * m + 3 * tip..b * m + 3 * tip + 3];
            s[b] += Vector3::new(c[0], c[1], c[2]).cross(&l);
            t[b] += a;
        }
    }
    for b in 0..n {
        t[b] = s[b] + w(b).cross(&t[b]);
    }
    let dst = out.as_mut_slice();
    for j in 0..n {
        let w_j = w(j);
        for (k, o) in dst[j * n..(j + 1) * n].iter_mut().enumerate() {
            *o = if model.is_ancestor_or_self(k, j) {
                w(k).dot(&s[j])
            } else if model.is_ancestor_or_self(j, k) {
                w_j.dot(&t[k])
            } else {
                0.0
            };
        }
    }
}
