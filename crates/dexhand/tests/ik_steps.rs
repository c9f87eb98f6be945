//! Each IK step against an independent reference built on nalgebra's dense SVD, SDLS's
//! invariants, the exact reduced variant against SDLS, and the extended method's rows
//! against finite differences and its basis independence.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

mod common;

use common::Rng;
use dexhand::ik::*;
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::builtin::shadow_hand;
use dexhand::{HandData, HandModel};
use nalgebra::{DMatrix, DVector};

/// A task as the driver builds it: every tip targeted at `offset` m from where it is.
struct Task {
    model: HandModel,
    data: HandData,
    q: Vec<f64>,
    j: DMatrix<f64>,
    e: Vec<f64>,
    blocks: Vec<TaskBlock>,
    row_blocks: Vec<(usize, usize)>,
    active: Vec<bool>,
}

impl Task {
    fn new(q: Vec<f64>, seed: u64, error_size: f64) -> Self {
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
    fn ctx(&self) -> StepContext<'_> {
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

fn step(method: IkMethod, task: &Task) -> (Vec<f64>, StepInfo) {
    let mut solver = method.build().unwrap();
    let mut dq = vec![0.0; 24];
    let info = solver.step(&task.ctx(), &mut dq).unwrap();
    (dq, info)
}

/// Reference SVD triples from nalgebra (sorted descending).
fn reference_svd(j: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>, DMatrix<f64>) {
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

fn clamp_max_abs(x: &mut DVector<f64>, limit: f64) {
    let m = x.amax();
    if m > limit {
        *x *= limit / m;
    }
}

/// Buss & Kim's SDLS written directly on nalgebra's SVD (the reference).
fn reference_sdls(
    j: &DMatrix<f64>,
    e: &[f64],
    gamma_max: f64,
) -> (DVector<f64>, Vec<(f64, f64, f64, f64)>) {
    let blocks: Vec<(usize, usize)> = (0..j.nrows() / 3).map(|b| (3 * b, 3)).collect();
    reference_sdls_blocks(j, e, &blocks, gamma_max)
}

/// Buss & Kim's SDLS on nalgebra's SVD with end-effector row blocks `(start, len)`.
fn reference_sdls_blocks(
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
fn reference_pinv(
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
fn reference_dls(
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
fn reference_dls_per_value(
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
fn reference_transpose(j: &DMatrix<f64>, e: &DVector<f64>) -> DVector<f64> {
    let jte = j.transpose() * e;
    let jjte = j * &jte;
    let mut dq = jte * (e.dot(&jjte) / jjte.norm_squared());
    clamp_max_abs(&mut dq, std::f64::consts::FRAC_PI_4);
    dq
}

fn random_q(seed: u64) -> Vec<f64> {
    Rng(seed).configuration(&shadow_hand())
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(d < tol, "{what}: max difference {d:e}");
}

#[test]
fn pinv_and_dls_steps_equal_the_dense_svd_formulas() {
    for seed in 0..20 {
        let task = Task::new(random_q(seed), seed, 3e-3);
        let (s, u, v) = reference_svd(&task.j);
        let e = DVector::from_column_slice(&task.e);
        // pseudoinverse, truncated at 1e-3 sigma_max
        let reference = reference_pinv(&s, &u, &v, &e, 1e-3);
        let (dq, _) = step(IkMethod::Pseudoinverse { truncation: 1e-3 }, &task);
        assert_close(&dq, reference.as_slice(), 1e-8, "pinv");
        // DLS, fixed lambda
        let lambda = 0.01;
        let reference = reference_dls(&s, &u, &v, &e, lambda);
        let (dq, info) = step(
            IkMethod::Dls {
                rule: DampingRule::Fixed { lambda },
                iterations: 2,
            },
            &task,
        );
        assert_close(&dq, reference.as_slice(), 1e-10, "dls");
        assert_eq!(info.damping, Some(lambda));
        // transpose: alpha J^T e with the optimal alpha
        let reference = reference_transpose(&task.j, &e);
        let (dq, _) = step(IkMethod::Transpose, &task);
        assert_close(&dq, reference.as_slice(), 1e-12, "transpose");
    }
}

#[test]
fn damping_rules_use_the_smallest_singular_value() {
    // many inverse iterations: the estimate equals the exact sigma_min, so lambda follows
    for seed in 0..10 {
        let task = Task::new(random_q(100 + seed), seed, 3e-3);
        let (s, _, _) = reference_svd(&task.j);
        let smin = *s.last().unwrap();
        let dx = task.e.iter().map(|v| v * v).sum::<f64>().sqrt();
        let rules = [
            DampingRule::SmallestSingular {
                max_joint_change: 0.05,
            },
            DampingRule::MaxRelativeError {
                max_relative_error: 0.1,
            },
            DampingRule::NakamuraChiaverini {
                epsilon: 0.05,
                lambda_max: 0.02,
            },
            DampingRule::MaxCondition { kappa_max: 50.0 },
            DampingRule::MaxJointChange {
                max_joint_change: 0.05,
            },
        ];
        for rule in rules {
            let (_, info) = step(
                IkMethod::Dls {
                    rule,
                    iterations: 200,
                },
                &task,
            );
            let want = rule.lambda(dx, smin, s[0]);
            let got = info.damping.unwrap();
            assert!(
                (got - want).abs() < 1e-6 * (1.0 + want),
                "{rule:?}: {got} vs {want}"
            );
            if rule.needs_sigma_min() {
                assert!((info.sigma_min.unwrap() - smin).abs() < 1e-6 * s[0]);
                // manipulability = product of singular values
                let mu: f64 = s.iter().product();
                assert!((info.manipulability.unwrap() - mu).abs() < 1e-6 * mu.max(1e-30));
            }
        }
    }
    // the formulas themselves
    let r = DampingRule::SmallestSingular {
        max_joint_change: 0.1,
    };
    assert_eq!(r.lambda(0.01, 0.2, 1.0), 0.0);
    assert!((r.lambda(0.01, 0.05, 1.0).powi(2) - (0.01 * 0.05 / 0.1 - 0.0025)).abs() < 1e-15);
    let r = DampingRule::MaxJointChange {
        max_joint_change: 0.1,
    };
    assert!((r.lambda(0.01, 0.0, 0.0) - 0.05).abs() < 1e-15);
    let r = DampingRule::NakamuraChiaverini {
        epsilon: 0.1,
        lambda_max: 0.02,
    };
    assert_eq!(r.lambda(1.0, 0.2, 1.0), 0.0);
    assert!((r.lambda(1.0, 0.0, 1.0) - 0.02).abs() < 1e-15);
}

#[test]
fn per_value_damping_damps_the_small_values_alone() {
    // the per-value step equals sum over components with sigma/(sigma^2 + mu_i^2), mu_i for
    // the damped small values and lambda for the rest
    let task = Task::new(random_q(7), 3, 3e-3);
    let (s, u, v) = reference_svd(&task.j);
    let e = DVector::from_column_slice(&task.e);
    let lambda = 1e-3;
    let rule = DampingRule::SmallestSingular {
        max_joint_change: 0.02,
    };
    let method = IkMethod::DlsPerValue {
        rule,
        lambda,
        max_values: 15,
        iterations: 300,
    };
    let (dq, info) = step(method, &task);
    let (reference, damped) = reference_dls_per_value(&s, &u, &v, &e, rule, lambda);
    assert_eq!(info.damped_values, damped);
    assert!(damped >= 1, "the test needs damped values");
    assert_close(&dq, reference.as_slice(), 1e-7, "dls-values");
}

#[test]
fn sdls_equals_buss_kim_on_a_dense_svd_and_keeps_its_invariants() {
    for seed in 0..30 {
        let task = Task::new(random_q(200 + seed), seed, 3.5e-3);
        let (dq, info) = step(IkMethod::Sdls, &task);
        let (reference, stats) = reference_sdls(&task.j, &task.e, std::f64::consts::FRAC_PI_4);
        assert_close(&dq, reference.as_slice(), 1e-9, "sdls");
        assert!(dq
            .iter()
            .all(|v| v.abs() <= std::f64::consts::FRAC_PI_4 + 1e-15));
        for (n, m, gamma, phi_inf) in stats {
            assert!(m >= n * (1.0 - 1e-12), "M_i >= N_i");
            assert!(phi_inf <= gamma * (1.0 + 1e-12));
        }
        let clamped = info.damped_values;
        assert!(clamped <= 15);
    }
}

/// SDLS on a subset of the tips (two and three fingers sharing the wrist; the SVD then comes
/// from the tree path with fewer blocks) and at the mid-range start, where FF, MF and RF sit
/// in the same posture (equal blocks, so the rank-one updates deflate), still equals Buss &
/// Kim on nalgebra's SVD.
#[test]
fn sdls_on_tip_subsets_and_equal_fingers_equals_buss_kim() {
    for (seed, tips) in [
        (1u64, vec![0usize, 4]),
        (2, vec![1, 2, 3]),
        (3, vec![0, 1, 2, 3]),
    ] {
        let mut task = Task::new(random_q(300 + seed), seed, 3.5e-3);
        let rows: Vec<usize> = tips.iter().flat_map(|&t| 3 * t..3 * t + 3).collect();
        task.j = DMatrix::from_fn(rows.len(), 24, |r, c| task.j[(rows[r], c)]);
        task.e = rows.iter().map(|&r| task.e[r]).collect();
        let (blocks, row_blocks) = position_blocks(&tips, &vec![1.0; tips.len()]);
        task.blocks = blocks;
        task.row_blocks = row_blocks;
        let (dq, _) = step(IkMethod::Sdls, &task);
        let (reference, _) = reference_sdls(&task.j, &task.e, std::f64::consts::FRAC_PI_4);
        assert_close(&dq, reference.as_slice(), 1e-9, "sdls on a tip subset");
    }
    let task = Task::new(shadow_hand().mid_range(), 9, 3.5e-3);
    let (dq, _) = step(IkMethod::Sdls, &task);
    let (reference, _) = reference_sdls(&task.j, &task.e, std::f64::consts::FRAC_PI_4);
    assert_close(&dq, reference.as_slice(), 1e-9, "sdls at mid-range");
}

#[test]
fn no_nan_at_exactly_singular_configurations() {
    // straight fingers and the wrist at zero: every finger is at a singularity
    let mut q = vec![0.0; 24];
    q[20] = 0.0;
    let task = Task::new(q, 1, 3.5e-3);
    let (s, _, _) = reference_svd(&task.j);
    assert!(*s.last().unwrap() < 1e-9, "the configuration is singular");
    for name in IkMethod::NAMES {
        let (dq, _) = step(IkMethod::from_name(name).unwrap(), &task);
        assert!(
            dq.iter().all(|v| v.is_finite()),
            "{name} gave a non-finite step"
        );
        if name != "pinv" {
            assert!(
                dq.iter()
                    .all(|v| v.abs() <= std::f64::consts::FRAC_PI_4 + 1e-12),
                "{name}"
            );
        }
    }
    // a zero Jacobian (no joint active)
    let mut task = Task::new(random_q(3), 1, 3.5e-3);
    task.j.fill(0.0);
    task.active.fill(false);
    for name in IkMethod::NAMES {
        let (dq, _) = step(IkMethod::from_name(name).unwrap(), &task);
        assert!(
            dq.iter().all(|v| v.is_finite() && v.abs() < 1e-6),
            "{name}: {dq:?}"
        );
    }
}

#[test]
fn exact_reduced_sdls_equals_sdls_and_the_thesis_variant_gap_is_measured() {
    let mut thesis_equal = 0;
    let mut thesis_gap: f64 = 0.0;
    let cases = 40;
    for seed in 0..cases {
        let task = Task::new(random_q(300 + seed), seed, 3.5e-3);
        let (sdls, _) = step(IkMethod::Sdls, &task);
        let exact = IkMethod::ReducedSdls {
            variant: ReducedVariant::Exact,
            iterations: 3,
        };
        let (dq, _) = step(exact, &task);
        assert_close(&dq, &sdls, 1e-9, "reduced exact vs sdls");
        let thesis = IkMethod::ReducedSdls {
            variant: ReducedVariant::Thesis,
            iterations: 3,
        };
        let (dq, _) = step(thesis, &task);
        let gap = dq
            .iter()
            .zip(&sdls)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if gap < 1e-6 {
            thesis_equal += 1;
        }
        thesis_gap = thesis_gap.max(gap);
    }
    eprintln!("thesis reduced SDLS equals SDLS (1e-6 rad) in {thesis_equal}/{cases} steps; worst gap {thesis_gap:.3e} rad");
}

/// Procrustes-aligned finite differences of `g = Ne^T grad psi` (K frozen) equal `J_add`.
#[test]
fn extended_rows_equal_finite_differences_of_the_optimality_condition() {
    let jla = JlaSettings::default();
    let model = shadow_hand();
    for seed in 0..6 {
        let mut q = random_q(400 + seed);
        // put a few joints inside the ramp so K != 0
        q[3] = model.upper()[3] - 0.04;
        q[8] = model.lower()[8] + 0.03;
        q[20] = model.upper()[20] - 0.05;
        let task = Task::new(q.clone(), seed, 3.5e-3);
        let mut solver = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
        let mut dq = vec![0.0; 24];
        solver.step(&task.ctx(), &mut dq).unwrap();
        let (je, _) = solver.extended_system();
        let je = je.clone();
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
            let t = Task::new(q.to_vec(), seed, 3.5e-3);
            let mut s = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
            let mut d = vec![0.0; 24];
            s.step(&t.ctx(), &mut d).unwrap();
            let ne = s.null_space().clone();
            // R = polar factor of ne^T ne0: ne R is the basis closest to ne0
            let svd = (ne.transpose() * &ne0).svd(true, true);
            let r = svd.u.unwrap() * svd.v_t.unwrap();
            (ne * r).transpose() * grad(q)
        };
        let h = 1e-6;
        for j in [0usize, 1, 3, 8, 12, 20, 23] {
            let mut qp = q.clone();
            qp[j] += h;
            let mut qm = q.clone();
            qm[j] -= h;
            let fd = (g_aligned(&qp) - g_aligned(&qm)) / (2.0 * h);
            let col: Vec<f64> = (15..24).map(|r| je[(r, j)]).collect();
            let err = (DVector::from_vec(col.clone()) - &fd).norm();
            assert!(
                err < 1e-5 * (1.0 + fd.norm()),
                "J_add column {j}: {col:?} vs {fd:?}"
            );
        }
    }
}

#[test]
fn extended_step_is_independent_of_the_null_space_basis() {
    let jla = JlaSettings::default();
    let model = shadow_hand();
    let mut q = random_q(500);
    q[4] = model.upper()[4] - 0.02;
    q[19] = model.lower()[19] + 0.03;
    let task = Task::new(q, 5, 3.5e-3);
    let mut rng = Rng(9);
    let rot = DMatrix::from_fn(9, 9, |_, _| rng.uniform() - 0.5).qr().q();
    for svd in [
        ExtendedSvd::Full,
        ExtendedSvd::Reduced {
            variant: ReducedVariant::Exact,
            iterations: 3,
        },
        ExtendedSvd::Reduced {
            variant: ReducedVariant::Thesis,
            iterations: 3,
        },
    ] {
        let mut a = ExtendedSdlsSolver::new(jla, svd);
        let mut b = ExtendedSdlsSolver::new(jla, svd);
        let (mut dq_a, mut dq_b) = (vec![0.0; 24], vec![0.0; 24]);
        a.step(&task.ctx(), &mut dq_a).unwrap();
        b.step_with_rotation(&task.ctx(), &rot, &mut dq_b).unwrap();
        // the full SVD's triples and the reduced solve's estimates (whose start vector turns
        // with the basis, `ExtendedSdlsSolver::equivariant_start`) do not depend on the basis,
        // not even after 3 inverse iterations of the thesis variant (a start fixed in the
        // basis's coordinates changes that step by 0.034 of 0.24 rad)
        let tol = 1e-9;
        assert_close(&dq_a, &dq_b, tol, "rotated null-space basis");
        assert!(dq_a.iter().any(|v| v.abs() > 1e-6));
    }
}

/// Regression: at an exactly singular configuration, null directions estimated at noise
/// level (~1e-10) must not leak through `G^-1` into a large step.
#[test]
fn reduced_steps_at_a_singular_configuration_do_not_leak() {
    let q = vec![0.0; 24];
    for seed in 0..12 {
        let task = Task::new(q.clone(), 900 + seed, 3.5e-3);
        let (sdls, _) = step(IkMethod::Sdls, &task);
        let exact = IkMethod::ReducedSdls {
            variant: ReducedVariant::Exact,
            iterations: 3,
        };
        let (dq, _) = step(exact, &task);
        assert_close(&dq, &sdls, 1e-9, "reduced exact at a singularity");
        let thesis = IkMethod::ReducedSdls {
            variant: ReducedVariant::Thesis,
            iterations: 3,
        };
        let (dq, _) = step(thesis, &task);
        let big = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            big(&dq) <= 2.0 * big(&sdls) + 1e-9,
            "seed {seed}: {} vs {}",
            big(&dq),
            big(&sdls)
        );
    }
}

/// A task with pose blocks, built as the driver builds it ([`Task`]): targets at the frames
/// of another random configuration; `kinds[t]` is 0 (position), 1 (frame), 2 (direction).
struct PoseTask {
    model: HandModel,
    data: HandData,
    q: Vec<f64>,
    task: dexhand::ik::Task,
    active: Vec<bool>,
}

impl PoseTask {
    fn new(q: Vec<f64>, target_seed: u64, kinds: [u8; 5]) -> Self {
        let model = shadow_hand();
        let settings = IkSettings::default();
        let mut data = HandData::new(&model);
        forward_kinematics(&model, &mut data, &random_q(target_seed)).unwrap();
        let mut targets = Targets::new(&model);
        for t in 0..5 {
            let name = &model.tip_names()[t];
            let p = data.tip_position(t);
            let p = [p.x, p.y, p.z];
            let r = data.tip_poses[t].rotation;
            match kinds[t] {
                1 => {
                    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
                    targets
                        .set_pose(&model, name, p, [q.w, q.i, q.j, q.k])
                        .unwrap();
                }
                2 => {
                    let d = r * nalgebra::Vector3::z();
                    targets
                        .set_direction(&model, name, p, [d.x, d.y, d.z])
                        .unwrap();
                }
                _ => {
                    targets.set(&model, name, p).unwrap();
                }
            }
        }
        forward_kinematics(&model, &mut data, &q).unwrap();
        compute_jacobians(&model, &mut data);
        let mut task = dexhand::ik::Task::new(24);
        task.prepare(&model, &targets);
        task.fill(&data, &targets, &settings);
        Self {
            model,
            data,
            q,
            task,
            active: vec![true; 24],
        }
    }
    fn ctx(&self) -> StepContext<'_> {
        self.task.context(
            &self.model,
            &self.data,
            &self.q,
            &self.active,
            std::f64::consts::FRAC_PI_4,
            0.05,
        )
    }
    fn j(&self) -> &DMatrix<f64> {
        self.task.jacobian()
    }
}

fn pose_step(method: IkMethod, task: &PoseTask) -> (Vec<f64>, StepInfo) {
    let mut solver = method.build().unwrap();
    let mut dq = vec![0.0; 24];
    let info = solver.step(&task.ctx(), &mut dq).unwrap();
    (dq, info)
}

/// Kinds of the pose tasks: 23 rows (frame, direction, two positions, frame), 25 rows
/// (directions everywhere), 30 rows (every frame: more rows than joints).
const POSE_KINDS: [[u8; 5]; 3] = [[1, 2, 0, 0, 1], [2, 2, 2, 2, 2], [1, 1, 1, 1, 1]];

#[test]
fn pose_block_steps_equal_the_dense_svd_formulas() {
    for seed in 0..12 {
        let kinds = POSE_KINDS[seed as usize % 3];
        let task = PoseTask::new(random_q(600 + seed), 700 + seed, kinds);
        let m = task.j().nrows();
        assert_eq!(m, [23, 25, 30][seed as usize % 3]);
        let (s, u, v) = reference_svd(task.j());
        let e = DVector::from_column_slice(task.task.error());
        assert!(e.norm() > 1e-3, "the test needs errors");
        let reference = reference_pinv(&s, &u, &v, &e, 1e-3);
        let (dq, _) = pose_step(IkMethod::Pseudoinverse { truncation: 1e-3 }, &task);
        assert_close(&dq, reference.as_slice(), 1e-7, "pinv with pose blocks");
        let lambda = 0.01;
        let reference = reference_dls(&s, &u, &v, &e, lambda);
        let (dq, _) = pose_step(
            IkMethod::Dls {
                rule: DampingRule::Fixed { lambda },
                iterations: 2,
            },
            &task,
        );
        assert_close(&dq, reference.as_slice(), 1e-10, "dls with pose blocks");
        let reference = reference_transpose(task.j(), &e);
        let (dq, _) = pose_step(IkMethod::Transpose, &task);
        assert_close(
            &dq,
            reference.as_slice(),
            1e-12,
            "transpose with pose blocks",
        );
        // SDLS with blocks of 6 and 5 rows, and the exact reduced variant equal to it
        let (dq, _) = pose_step(IkMethod::Sdls, &task);
        let (reference, stats) = reference_sdls_blocks(
            task.j(),
            task.task.error(),
            task.task.row_blocks(),
            std::f64::consts::FRAC_PI_4,
        );
        assert_close(&dq, reference.as_slice(), 1e-9, "sdls with pose blocks");
        for (n, m, gamma, phi_inf) in stats {
            assert!(m >= n * (1.0 - 1e-12) && phi_inf <= gamma * (1.0 + 1e-12));
        }
        let exact = IkMethod::ReducedSdls {
            variant: ReducedVariant::Exact,
            iterations: 3,
        };
        let (dq_exact, _) = pose_step(exact, &task);
        assert_close(
            &dq_exact,
            &dq,
            1e-8,
            "reduced exact vs sdls with pose blocks",
        );
    }
}

#[test]
fn per_value_damping_with_pose_blocks() {
    // a frame block on the index finger, positions elsewhere (18 rows of full rank)
    let task = PoseTask::new(random_q(650), 651, [1, 0, 0, 0, 0]);
    let (s, u, v) = reference_svd(task.j());
    let e = DVector::from_column_slice(task.task.error());
    let lambda = 1e-3;
    let rule = DampingRule::SmallestSingular {
        max_joint_change: 0.02,
    };
    let m = task.j().nrows();
    let method = IkMethod::DlsPerValue {
        rule,
        lambda,
        max_values: m,
        iterations: 300,
    };
    let (dq, info) = pose_step(method, &task);
    let (reference, damped) = reference_dls_per_value(&s, &u, &v, &e, rule, lambda);
    assert_eq!(info.damped_values, damped);
    assert!(damped >= 1, "the test needs damped values");
    assert_close(
        &dq,
        reference.as_slice(),
        1e-7,
        "dls-values with pose blocks",
    );
}

/// The extended rows with pose and direction blocks: `J_add` against central differences of
/// `g = Ne^T grad psi` (Procrustes-aligned bases), where `Ne` is the null space of the task
/// Jacobian with its 6- and 5-row blocks, and the step's independence of the basis.
#[test]
fn extended_rows_with_pose_blocks_equal_finite_differences() {
    let jla = JlaSettings::default();
    let model = shadow_hand();
    // the index finger's frame (18 rows), or the index and thumb directions (19 rows): tasks
    // of full row rank. (Two fingers that each need a wrist column, say a frame on one and a
    // direction on another, make the whole-hand task rank-deficient, and then the last n - m
    // eigenvectors of J^T J do not span its null space, for positions as well.)
    for seed in 0..4 {
        let kinds = if seed % 2 == 0 {
            [1, 0, 0, 0, 0]
        } else {
            [2, 0, 0, 0, 2]
        };
        let mut q = random_q(800 + seed);
        q[3] = model.upper()[3] - 0.04;
        q[8] = model.lower()[8] + 0.03;
        q[20] = model.upper()[20] - 0.05;
        let task = PoseTask::new(q.clone(), 900 + seed, kinds);
        let m = task.j().nrows();
        assert_eq!(m, [18, 19][seed as usize % 2]);
        let mut solver = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
        let mut dq = vec![0.0; 24];
        solver.step(&task.ctx(), &mut dq).unwrap();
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
            let t = PoseTask::new(q.to_vec(), 900 + seed, kinds);
            let mut s = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
            let mut d = vec![0.0; 24];
            s.step(&t.ctx(), &mut d).unwrap();
            let ne = s.null_space().clone();
            let svd = (ne.transpose() * &ne0).svd(true, true);
            let r = svd.u.unwrap() * svd.v_t.unwrap();
            (ne * r).transpose() * grad(q)
        };
        // a larger step than for positions: the null space is computed to ~1e-16 / sigma_min^2
        // and the direction tasks' sigma_min is ~1e-3
        let h = 1e-5;
        for j in [0usize, 1, 3, 5, 8, 12, 20, 23] {
            let mut qp = q.clone();
            qp[j] += h;
            let mut qm = q.clone();
            qm[j] -= h;
            let fd = (g_aligned(&qp) - g_aligned(&qm)) / (2.0 * h);
            let col: Vec<f64> = (m..24).map(|r| je[(r, j)]).collect();
            let err = (DVector::from_vec(col.clone()) - &fd).norm();
            assert!(
                err < 1e-5 * (1.0 + fd.norm()),
                "seed {seed}: J_add column {j}: {col:?} vs {fd:?}"
            );
        }
        // the step does not depend on the null-space basis
        let mut rng = Rng(seed + 1);
        let rot = DMatrix::from_fn(24 - m, 24 - m, |_, _| rng.uniform() - 0.5)
            .qr()
            .q();
        let mut b = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
        let mut dq_b = vec![0.0; 24];
        b.step_with_rotation(&task.ctx(), &rot, &mut dq_b).unwrap();
        assert_close(
            &dq,
            &dq_b,
            1e-9,
            "rotated null-space basis with pose blocks",
        );
    }
}

#[test]
fn damping_rules_use_the_smallest_singular_value_with_pose_blocks() {
    for seed in 0..6 {
        let kinds = if seed % 2 == 0 {
            [1, 0, 0, 0, 0]
        } else {
            [2, 0, 0, 0, 2]
        };
        let task = PoseTask::new(random_q(660 + seed), 670 + seed, kinds);
        let (s, _, _) = reference_svd(task.j());
        let smin = *s.last().unwrap();
        let dx = task.task.error().iter().map(|v| v * v).sum::<f64>().sqrt();
        for rule in [
            DampingRule::SmallestSingular {
                max_joint_change: 0.05,
            },
            DampingRule::NakamuraChiaverini {
                epsilon: 0.05,
                lambda_max: 0.02,
            },
            DampingRule::MaxCondition { kappa_max: 50.0 },
        ] {
            let (_, info) = pose_step(
                IkMethod::Dls {
                    rule,
                    iterations: 300,
                },
                &task,
            );
            let want = rule.lambda(dx, smin, s[0]);
            let got = info.damping.unwrap();
            assert!(
                (got - want).abs() < 1e-6 * (1.0 + want),
                "{rule:?}: {got} vs {want}"
            );
            assert!((info.sigma_min.unwrap() - smin).abs() < 1e-6 * s[0]);
        }
    }
}
