//! Each IK step against an independent reference built on nalgebra's dense SVD, SDLS's
//! invariants, the exact reduced variant against SDLS, and the extended method's rows
//! against finite differences and its basis independence.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

mod common;
mod ik_reference;

use common::Rng;
use dexhand::ik::*;
use dexhand::model::builtin::shadow_hand;
use ik_reference::Task;
use ik_reference::*;
use nalgebra::{DMatrix, DVector};

#[test]
fn pinv_and_dls_steps_equal_the_dense_svd_formulas() {
    for seed in 0..20 {
        let task = Task::new(random_q(seed), seed, 3e-3);
        assert_dense_formula_steps(&task.ctx(), 1e-8, "");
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
            assert_rule_damping(rule, &info, (dx, smin, s[0]));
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
        let solve_at = |q: &[f64]| {
            let t = Task::new(q.to_vec(), seed, 3.5e-3);
            let mut s = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
            s.step(&t.ctx(), &mut [0.0; 24]).unwrap();
            s
        };
        let joints = [0usize, 1, 3, 8, 12, 20, 23];
        assert_extended_rows_equal_differences(&q, 15, 1e-6, &joints, "positions", solve_at);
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
