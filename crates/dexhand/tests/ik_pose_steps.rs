//! IK steps with pose blocks (frame and direction targets) against the dense references of
//! `ik_reference`, and the extended method's pose rows against finite differences.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

mod common;
mod ik_reference;

use common::Rng;
use dexhand::ik::*;
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::builtin::shadow_hand;
use dexhand::{HandData, HandModel};
use ik_reference::*;
use nalgebra::{DMatrix, DVector};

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
    step_on(method, &task.ctx())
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
        let e = DVector::from_column_slice(task.task.error());
        assert!(e.norm() > 1e-3, "the test needs errors");
        assert_dense_formula_steps(&task.ctx(), 1e-7, " with pose blocks");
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
        let solve_at = |q: &[f64]| {
            let t = PoseTask::new(q.to_vec(), 900 + seed, kinds);
            let mut s = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
            s.step(&t.ctx(), &mut [0.0; 24]).unwrap();
            s
        };
        // a larger step than for positions: the null space is computed to ~1e-16 / sigma_min^2
        // and the direction tasks' sigma_min is ~1e-3
        let joints = [0usize, 1, 3, 5, 8, 12, 20, 23];
        let what = format!("seed {seed}, pose blocks");
        assert_extended_rows_equal_differences(&q, m, 1e-5, &joints, &what, solve_at);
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
            assert_rule_damping(rule, &info, (dx, smin, s[0]));
            assert!((info.sigma_min.unwrap() - smin).abs() < 1e-6 * s[0]);
        }
    }
}
