//! Reference IK steps on nalgebra's dense SVD and the tasks they are checked on, shared by
//! `ik_steps.rs` and `ik_pose_steps.rs`.
#![allow(dead_code)]

use crate::common::Rng;
use dexhand::ik::*;
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::builtin::shadow_hand;
use dexhand::{HandData, HandModel};
use nalgebra::{DMatrix, DVector};

/// A task as the driver builds it: every tip targeted at `offset` m from where it is.
pub struct Task {
    pub model: HandModel,
    pub data: HandData,
    pub q: Vec<f64>,
    pub j: DMatrix<f64>,
    pub e: Vec<f64>,
    pub blocks: Vec<TaskBlock>,
    pub row_blocks: Vec<(usize, usize)>,
    pub active: Vec<bool>,
}

impl Task {
    pub fn new(q: Vec<f64>, seed: u64, error_size: f64) -> Self {
        let model = shadow_hand();
        let mut data = HandData::new(&model);
        forward_kinematics(&model, &mut data, &q).unwrap();
        compute_jacobians(&model, &mut data);
        let j = data.jacobian_position.clone();
        let mut rng = Rng(seed);
        let e: Vec<f64> = (0..15)
            .map(|_| (rng.uniform() - 0.5) * 2.0 * error_size)
            .collect();
        let (blocks, row_blocks) = position_blocks(&[0, 1, 2, 3, 4], &[1.0; 5]);
        Self {
            model,
            data,
            q,
            j,
            e,
            blocks,
            row_blocks,
            active: vec![true; 24],
        }
    }
    pub fn ctx(&self) -> StepContext<'_> {
        StepContext {
            model: &self.model,
            data: &self.data,
            q: &self.q,
            jacobian: &self.j,
            error: &self.e,
            blocks: &self.blocks,
            row_blocks: &self.row_blocks,
            active: &self.active,
            gamma_max: std::f64::consts::FRAC_PI_4,
            orientation_scale: 0.05,
        }
    }
}

pub fn step(method: IkMethod, task: &Task) -> (Vec<f64>, StepInfo) {
    step_on(method, &task.ctx())
}

/// One step of a fresh solver of `method` on a step context of the 24-joint hand.
pub fn step_on(method: IkMethod, ctx: &StepContext) -> (Vec<f64>, StepInfo) {
    let mut solver = method.build().unwrap();
    let mut dq = vec![0.0; 24];
    let info = solver.step(ctx, &mut dq).unwrap();
    (dq, info)
}

/// The pseudoinverse (truncated at 1e-3 `sigma_max`, to `pinv_tol`), fixed-lambda DLS and
/// transpose steps on a context equal the dense-SVD formulas; `label` names the task.
pub fn assert_dense_formula_steps(ctx: &StepContext, pinv_tol: f64, label: &str) {
    let (s, u, v) = reference_svd(ctx.jacobian);
    let e = DVector::from_column_slice(ctx.error);
    let reference = reference_pinv(&s, &u, &v, &e, 1e-3);
    let (dq, _) = step_on(IkMethod::Pseudoinverse { truncation: 1e-3 }, ctx);
    assert_close(&dq, reference.as_slice(), pinv_tol, &format!("pinv{label}"));
    let lambda = 0.01;
    let reference = reference_dls(&s, &u, &v, &e, lambda);
    let rule = DampingRule::Fixed { lambda };
    let (dq, info) = step_on(
        IkMethod::Dls {
            rule,
            iterations: 2,
        },
        ctx,
    );
    assert_close(&dq, reference.as_slice(), 1e-10, &format!("dls{label}"));
    assert_eq!(info.damping, Some(lambda));
    // transpose: alpha J^T e with the optimal alpha
    let reference = reference_transpose(ctx.jacobian, &e);
    let (dq, _) = step_on(IkMethod::Transpose, ctx);
    assert_close(
        &dq,
        reference.as_slice(),
        1e-12,
        &format!("transpose{label}"),
    );
}

/// Reference SVD triples from nalgebra (sorted descending).
pub fn reference_svd(j: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>, DMatrix<f64>) {
    let svd = j.clone().svd(true, true);
    let u = svd.u.unwrap();
    let vt = svd.v_t.unwrap();
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|a, b| {
        svd.singular_values[*b]
            .partial_cmp(&svd.singular_values[*a])
            .unwrap()
    });
    let s: Vec<f64> = order.iter().map(|&i| svd.singular_values[i]).collect();
    let u = DMatrix::from_fn(u.nrows(), s.len(), |r, c| u[(r, order[c])]);
    let v = DMatrix::from_fn(vt.ncols(), s.len(), |r, c| vt[(order[c], r)]);
    (s, u, v)
}

pub fn clamp_max_abs(x: &mut DVector<f64>, limit: f64) {
    let m = x.amax();
    if m > limit {
        *x *= limit / m;
    }
}

/// Buss & Kim's SDLS written directly on nalgebra's SVD (the reference).
pub fn reference_sdls(
    j: &DMatrix<f64>,
    e: &[f64],
    gamma_max: f64,
) -> (DVector<f64>, Vec<(f64, f64, f64, f64)>) {
    let blocks: Vec<(usize, usize)> = (0..j.nrows() / 3).map(|b| (3 * b, 3)).collect();
    reference_sdls_blocks(j, e, &blocks, gamma_max)
}

/// Buss & Kim's SDLS on nalgebra's SVD with end-effector row blocks `(start, len)`.
pub fn reference_sdls_blocks(
    j: &DMatrix<f64>,
    e: &[f64],
    blocks: &[(usize, usize)],
    gamma_max: f64,
) -> (DVector<f64>, Vec<(f64, f64, f64, f64)>) {
    let (s, u, v) = reference_svd(j);
    let e = DVector::from_column_slice(e);
    let n = j.ncols();
    let rho: Vec<f64> = (0..n)
        .map(|c| {
            blocks
                .iter()
                .map(|&(st, l)| j.view((st, c), (l, 1)).norm())
                .sum()
        })
        .collect();
    let mut dq = DVector::zeros(n);
    let mut stats = Vec::new();
    for i in 0..s.len() {
        if s[i] < 1e-10 * s[0] {
            continue;
        }
        let ui = u.column(i);
        let vi = v.column(i);
        let big_n: f64 = blocks.iter().map(|&(st, l)| ui.rows(st, l).norm()).sum();
        let big_m: f64 = (0..n).map(|c| vi[c].abs() * rho[c]).sum::<f64>() / s[i];
        let gamma = gamma_max * (big_n / big_m).min(1.0);
        let mut phi: DVector<f64> = vi * (ui.dot(&e) / s[i]);
        clamp_max_abs(&mut phi, gamma);
        stats.push((big_n, big_m, gamma, phi.amax()));
        dq += phi;
    }
    clamp_max_abs(&mut dq, gamma_max);
    (dq, stats)
}

/// Pseudoinverse step from a dense SVD, truncated below `truncation sigma_max`.
pub fn reference_pinv(
    s: &[f64],
    u: &DMatrix<f64>,
    v: &DMatrix<f64>,
    e: &DVector<f64>,
    truncation: f64,
) -> DVector<f64> {
    let mut dq = DVector::zeros(v.nrows());
    for i in 0..s.len() {
        if s[i] > truncation * s[0] {
            dq += v.column(i) * (u.column(i).dot(e) / s[i]);
        }
    }
    dq
}

/// DLS step from a dense SVD: `sum sigma / (sigma^2 + lambda^2) (u.e) v`.
pub fn reference_dls(
    s: &[f64],
    u: &DMatrix<f64>,
    v: &DMatrix<f64>,
    e: &DVector<f64>,
    lambda: f64,
) -> DVector<f64> {
    let mut dq = DVector::zeros(v.nrows());
    for i in 0..s.len() {
        dq += v.column(i) * (s[i] / (s[i] * s[i] + lambda * lambda) * u.column(i).dot(e));
    }
    dq
}

/// Per-value DLS step from a dense SVD (sec. 3.3.2): from the smallest value up, each value
/// whose own rule damping exceeds `lambda` gets it, the rest `lambda`. Returns the step and the
/// number of damped values.
pub fn reference_dls_per_value(
    s: &[f64],
    u: &DMatrix<f64>,
    v: &DMatrix<f64>,
    e: &DVector<f64>,
    rule: DampingRule,
    lambda: f64,
) -> (DVector<f64>, usize) {
    let dx = e.norm();
    let mut dq = DVector::zeros(v.nrows());
    let mut damped = 0;
    let mut still_damping = true;
    for i in (0..s.len()).rev() {
        let mu = rule.lambda(dx, s[i], 0.0);
        let d = if still_damping && mu > lambda {
            damped += 1;
            mu
        } else {
            still_damping = false;
            lambda
        };
        dq += v.column(i) * (s[i] / (s[i] * s[i] + d * d) * u.column(i).dot(e));
    }
    (dq, damped)
}

/// Jacobian-transpose step `alpha J^T e` with the optimal `alpha`, clamped to 45 deg.
pub fn reference_transpose(j: &DMatrix<f64>, e: &DVector<f64>) -> DVector<f64> {
    let jte = j.transpose() * e;
    let jjte = j * &jte;
    let mut dq = jte * (e.dot(&jjte) / jjte.norm_squared());
    clamp_max_abs(&mut dq, std::f64::consts::FRAC_PI_4);
    dq
}

pub fn random_q(seed: u64) -> Vec<f64> {
    Rng(seed).configuration(&shadow_hand())
}

pub fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(d < tol, "{what}: max difference {d:e}");
}

/// The extended rows `J_add` of ESDLS at `q` (task rows `m..24`) equal Procrustes-aligned
/// central differences (step `h`, over `joints`) of `g = Ne^T grad psi`, with the weights `K`
/// frozen at `q`; `solve_at(q)` returns a full-SVD ESDLS solver after one step at `q`.
pub fn assert_extended_rows_equal_differences(
    q: &[f64],
    m: usize,
    h: f64,
    joints: &[usize],
    what: &str,
    solve_at: impl Fn(&[f64]) -> ExtendedSdlsSolver,
) {
    let jla = JlaSettings::default();
    let model = shadow_hand();
    let solver = solve_at(q);
    let je = solver.extended_system().0.clone();
    let ne0 = solver.null_space().clone();
    let k: Vec<f64> = (0..24)
        .map(|i| jla.weight(q[i], model.lower()[i], model.upper()[i]))
        .collect();
    let grad = |q: &[f64]| -> DVector<f64> {
        DVector::from_fn(24, |i, _| {
            let range = model.upper()[i] - model.lower()[i];
            let x = (q[i] - 0.5 * (model.lower()[i] + model.upper()[i])) / range;
            k[i] * 2.0 * x / range
        })
    };
    let g_aligned = |q: &[f64]| -> DVector<f64> {
        let ne = solve_at(q).null_space().clone();
        // R = polar factor of ne^T ne0: ne R is the basis closest to ne0
        let svd = (ne.transpose() * &ne0).svd(true, true);
        let r = svd.u.unwrap() * svd.v_t.unwrap();
        (ne * r).transpose() * grad(q)
    };
    for &j in joints {
        let mut qp = q.to_vec();
        qp[j] += h;
        let mut qm = q.to_vec();
        qm[j] -= h;
        let fd = (g_aligned(&qp) - g_aligned(&qm)) / (2.0 * h);
        let col: Vec<f64> = (m..24).map(|r| je[(r, j)]).collect();
        let err = (DVector::from_vec(col.clone()) - &fd).norm();
        assert!(
            err < 1e-5 * (1.0 + fd.norm()),
            "{what}: J_add column {j}: {col:?} vs {fd:?}"
        );
    }
}

/// The damping a DLS step reported equals its rule's `lambda(dx, sigma_min, sigma_max)` to
/// 1e-6 relative.
pub fn assert_rule_damping(rule: DampingRule, info: &StepInfo, (dx, smin, smax): (f64, f64, f64)) {
    let want = rule.lambda(dx, smin, smax);
    let got = info.damping.unwrap();
    assert!(
        (got - want).abs() < 1e-6 * (1.0 + want),
        "{rule:?}: {got} vs {want}"
    );
}
