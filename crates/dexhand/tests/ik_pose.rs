//! Pose targets: the orientation error metric (log map, quaternion sign, bad quaternions),
//! the direction error, the task rows against finite differences of the errors, and whole
//! solves of pose and direction targets from FK of random in-limit configurations.
#![allow(clippy::needless_range_loop)]

mod common;

use common::Rng;
use dexhand::ik::pose_error::{
    direction_error, log_quaternion, orthonormal_complement, rotation_error,
};
use dexhand::ik::*;
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::builtin::shadow_hand;
use dexhand::{HandData, HandModel, InputError};
use nalgebra::{Rotation3, Unit, UnitQuaternion, Vector3};
use std::f64::consts::PI;

fn unit(v: Vector3<f64>) -> Unit<Vector3<f64>> {
    Unit::new_normalize(v)
}

fn quat_of(r: &Rotation3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(r);
    [q.w, q.i, q.j, q.k]
}

#[test]
fn rotation_error_is_the_log_map_of_known_rotations() {
    let axes = [
        Vector3::x(),
        Vector3::new(1.0, -2.0, 0.5).normalize(),
        Vector3::new(-0.3, 0.1, 0.9).normalize(),
    ];
    for a in axes {
        for angle in [0.0, 1e-9, 0.1, 1.0, 2.5, PI - 1e-7] {
            let target = UnitQuaternion::from_axis_angle(&unit(a), angle);
            let w = rotation_error(&target, &Rotation3::identity());
            assert!((w - a * angle).norm() < 1e-12, "{a:?} {angle}: {w:?}");
        }
    }
    // the error is R_target R^T in the world frame: current Rz(0.3), target Rz(0.3) Rx(0.5)
    // differ by 0.5 about Rz(0.3) x
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3);
    let target = UnitQuaternion::from_rotation_matrix(
        &(rz * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.5)),
    );
    let w = rotation_error(&target, &rz);
    assert!((w - rz * Vector3::x() * 0.5).norm() < 1e-12, "{w:?}");
    // no wrap-around: 179 deg and -179 deg about z are 2 deg apart (an Euler difference
    // would say 358 deg)
    let a = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 179f64.to_radians());
    let b = Rotation3::from_axis_angle(&Vector3::z_axis(), -179f64.to_radians());
    let w = rotation_error(&a, &b);
    assert!(
        (w.norm() - 2f64.to_radians()).abs() < 1e-12,
        "{}",
        w.norm().to_degrees()
    );
    assert!((w.normalize() - (-Vector3::z())).norm() < 1e-9);
    // a metric: symmetric in size, zero only for equal rotations, triangle inequality
    let mut rng = Rng(5);
    let mut random_rotation = || {
        let v = Vector3::new(
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
        );
        Rotation3::new(v * 5.0)
    };
    for _ in 0..200 {
        let (r1, r2, r3) = (random_rotation(), random_rotation(), random_rotation());
        let q = |r: &Rotation3<f64>| UnitQuaternion::from_rotation_matrix(r);
        let d12 = rotation_error(&q(&r1), &r2).norm();
        let d21 = rotation_error(&q(&r2), &r1).norm();
        let d13 = rotation_error(&q(&r1), &r3).norm();
        let d32 = rotation_error(&q(&r3), &r2).norm();
        assert!((d12 - d21).abs() < 1e-9);
        assert!(d12 <= d13 + d32 + 1e-9);
        assert!(d12 <= PI + 1e-12);
        // exp(w) R_current = R_target
        let w = rotation_error(&q(&r1), &r2);
        assert!(((Rotation3::new(w) * r2).matrix() - r1.matrix()).norm() < 1e-9);
        assert!(rotation_error(&q(&r1), &r1).norm() < 1e-7);
    }
}

#[test]
fn quaternion_sign_does_not_change_the_error_and_bad_quaternions_are_typed_errors() {
    let q = UnitQuaternion::from_axis_angle(&unit(Vector3::new(1.0, 1.0, 0.0)), 2.0);
    let minus = UnitQuaternion::new_unchecked(-q.into_inner());
    let current = Rotation3::from_axis_angle(&Vector3::y_axis(), -0.7);
    assert!((rotation_error(&q, &current) - rotation_error(&minus, &current)).norm() < 1e-12);
    assert!((log_quaternion(&q) - log_quaternion(&minus)).norm() < 1e-12);
    let model = shadow_hand();
    let mut t = Targets::new(&model);
    let p = [0.0, 0.0, 0.4];
    // -q is accepted and is the same target
    t.set_pose(&model, "fftip", p, [-q.w, -q.i, -q.j, -q.k])
        .unwrap();
    // zero, scaled and non-finite quaternions are refused, naming the tip
    for bad in [[0.0; 4], [2.0, 0.0, 0.0, 0.0], [0.5, 0.5, 0.0, 0.0]] {
        let e = t.set_pose(&model, "mftip", p, bad).unwrap_err();
        assert!(
            matches!(&e, InputError::NotUnit { name, .. } if name.contains("mftip")),
            "{bad:?}: {e}"
        );
    }
    let e = t
        .set_pose(&model, "mftip", p, [f64::NAN, 0.0, 0.0, 1.0])
        .unwrap_err();
    assert!(matches!(e, InputError::NotFinite { .. }), "{e}");
    // a typed-in 4-digit quaternion is accepted (norm within 1e-3 of 1)
    t.set_pose(&model, "mftip", p, [0.7072, 0.0, 0.707, 0.0])
        .unwrap();
    assert!(t.targeted().eq([0, 1]));
    // a zero direction and a zero axis are refused
    let e = t.set_direction(&model, "rftip", p, [0.0; 3]).unwrap_err();
    assert!(matches!(e, InputError::NotUnit { .. }), "{e}");
    let e = t
        .set_direction_axis(&model, "lftip", [0.0, 1.0, 0.0])
        .unwrap_err();
    assert!(matches!(e, InputError::Parse { .. }), "{e}");
    t.set_direction(&model, "rftip", p, [0.0, 0.0, -3.0])
        .unwrap();
    let e = t.set_direction_axis(&model, "rftip", [0.0; 3]).unwrap_err();
    assert!(matches!(e, InputError::NotUnit { .. }), "{e}");
}

#[test]
fn direction_error_is_the_smallest_rotation_between_the_directions() {
    let w = direction_error(&unit(Vector3::y()), &unit(Vector3::x()));
    assert!((w - Vector3::z() * PI / 2.0).norm() < 1e-12);
    assert!(direction_error(&unit(Vector3::x()), &unit(Vector3::x())).norm() < 1e-15);
    // opposite: pi about an axis orthogonal to the current direction
    let d = unit(Vector3::new(0.3, -0.4, 0.2));
    let w = direction_error(&unit(-d.into_inner()), &d);
    assert!((w.norm() - PI).abs() < 1e-12 && w.dot(&d).abs() < 1e-12);
    let mut rng = Rng(8);
    for _ in 0..200 {
        let mut v = || {
            unit(Vector3::new(
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
            ))
        };
        let (a, b) = (v(), v());
        let w = direction_error(&b, &a);
        // the rotation takes a onto b, is orthogonal to a, and its angle is acos(a . b)
        assert!((Rotation3::new(w) * a.into_inner() - b.into_inner()).norm() < 1e-9);
        assert!(w.dot(&a).abs() < 1e-12);
        assert!((w.norm() - a.dot(&b).clamp(-1.0, 1.0).acos()).abs() < 1e-9);
        let [b1, b2] = orthonormal_complement(&a);
        assert!((b1.norm() - 1.0).abs() < 1e-12 && (b2.norm() - 1.0).abs() < 1e-12);
        assert!(b1.dot(&a).abs() < 1e-12 && b2.dot(&a).abs() < 1e-12 && b1.dot(&b2).abs() < 1e-12);
    }
}

/// Targets for every tip at the frames of `q_target`: tips in `full` get the whole frame,
/// tips in `direction` the tip z axis, the others position only.
fn pose_targets(
    model: &HandModel,
    q_target: &[f64],
    full: &[usize],
    direction: &[usize],
) -> Targets {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q_target).unwrap();
    let mut t = Targets::new(model);
    for tip in 0..model.n_tips() {
        let name = &model.tip_names()[tip];
        let p = data.tip_position(tip);
        let p = [p.x, p.y, p.z];
        let r = data.tip_poses[tip].rotation;
        if full.contains(&tip) {
            t.set_pose(model, name, p, quat_of(&r)).unwrap();
        } else if direction.contains(&tip) {
            let d = r * Vector3::z();
            t.set_direction(model, name, p, [d.x, d.y, d.z]).unwrap();
        } else {
            t.set(model, name, p).unwrap();
        }
    }
    t
}

/// The task at `q` for `targets` (the driver's [`Task`]).
fn task_at(
    model: &HandModel,
    q: &[f64],
    targets: &Targets,
    settings: &IkSettings,
) -> (HandData, Task) {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    compute_jacobians(model, &mut data);
    let mut task = Task::new(model.dof());
    task.prepare(model, targets);
    task.fill(&data, targets, settings);
    (data, task)
}

#[test]
fn pose_and_direction_rows_are_the_derivatives_of_their_errors() {
    // targets at the current frames (zero error): the error after a small move is -J dq to
    // first order, so each row is minus the central difference of its error
    let model = shadow_hand();
    let settings = IkSettings {
        dx_max: f64::INFINITY,
        orientation_clamp: f64::INFINITY,
        ..IkSettings::default()
    };
    let mut rng = Rng(33);
    for _ in 0..5 {
        let q = rng.configuration(&model);
        let targets = pose_targets(&model, &q, &[0, 2, 4], &[1, 3]);
        let mut weighted = targets.clone();
        weighted.set_weight(&model, "thtip", 2.5).unwrap();
        let (_, task) = task_at(&model, &q, &weighted, &settings);
        assert_eq!(task.jacobian().nrows(), 6 + 5 + 6 + 5 + 6);
        assert_eq!(
            task.row_blocks(),
            [(0, 6), (6, 5), (11, 6), (17, 5), (22, 6)]
        );
        assert!(task.error().iter().all(|e| e.abs() < 1e-12));
        let h = 1e-6;
        for j in 0..24 {
            let mut qp = q.clone();
            qp[j] += h;
            let mut qm = q.clone();
            qm[j] -= h;
            // the rows of the iterate at q, the errors at q +- h with the basis of q
            let (_, tp) = task_at(&model, &qp, &weighted, &settings);
            let (_, tm) = task_at(&model, &qm, &weighted, &settings);
            for (bi, b) in task.blocks().iter().enumerate() {
                // a direction block's error, as the world vector b_1 e_3 + b_2 e_4 (it lies in
                // the plane of that iterate's basis)
                let direction_vector = |t: &Task| match t.blocks()[bi].kind {
                    BlockKind::Direction { basis, .. } => {
                        basis[0] * t.error()[b.start + 3] + basis[1] * t.error()[b.start + 4]
                    }
                    _ => unreachable!(),
                };
                for r in 0..b.rows() {
                    let row = b.start + r;
                    let fd = match b.kind {
                        // the basis moves with q: project both errors on the basis at q
                        BlockKind::Direction { basis, .. } if r >= 3 => {
                            let k = basis[r - 3];
                            -(k.dot(&direction_vector(&tp)) - k.dot(&direction_vector(&tm)))
                                / (2.0 * h)
                        }
                        _ => -(tp.error()[row] - tm.error()[row]) / (2.0 * h),
                    };
                    let got = task.jacobian()[(row, j)];
                    assert!(
                        (got - fd).abs() < 1e-6 * (1.0 + got.abs()),
                        "tip {} row {r} joint {j}: {got} vs {fd}",
                        b.tip
                    );
                }
            }
        }
        // weights and the orientation scale: the thumb's orientation rows are 2.5 L J_w
        let mut data = HandData::new(&model);
        forward_kinematics(&model, &mut data, &q).unwrap();
        compute_jacobians(&model, &mut data);
        let th = task.blocks()[4];
        for j in 0..24 {
            for r in 0..3 {
                let want =
                    2.5 * settings.orientation_scale * data.jacobian_orientation[(12 + r, j)];
                assert!((task.jacobian()[(th.start + 3 + r, j)] - want).abs() < 1e-15);
                let want = 2.5 * data.jacobian_position[(12 + r, j)];
                assert!((task.jacobian()[(th.start + r, j)] - want).abs() < 1e-15);
            }
        }
    }
}

#[test]
fn orientation_errors_are_clamped_like_position_errors() {
    let model = shadow_hand();
    let settings = IkSettings::default();
    let mut rng = Rng(4);
    let q = rng.configuration(&model);
    let q_far = rng.configuration(&model);
    let targets = pose_targets(&model, &q_far, &[0, 1, 2, 3, 4], &[]);
    let (data, task) = task_at(&model, &q, &targets, &settings);
    for b in task.blocks() {
        let e = task.error();
        let pos = Vector3::new(e[b.start], e[b.start + 1], e[b.start + 2]);
        let ori = Vector3::new(e[b.start + 3], e[b.start + 4], e[b.start + 5]);
        assert!(pos.norm() <= settings.dx_max * (1.0 + 1e-12));
        assert!(
            ori.norm() <= settings.orientation_scale * settings.orientation_clamp * (1.0 + 1e-12)
        );
        // along the log-map direction
        let q_t = match targets.orientation(b.tip) {
            OrientationTarget::Full(q) => *q,
            _ => unreachable!(),
        };
        let w = rotation_error(&q_t, &data.tip_poses[b.tip].rotation);
        if w.norm() > settings.orientation_clamp {
            assert!((ori.normalize() - w.normalize()).norm() < 1e-12);
            assert!((ori.norm() - 0.05 * 0.07).abs() < 1e-15);
        }
    }
}

/// `(converged, total)` of `method` on `count` problems: every tip targeted at the frames of
/// a random in-limit configuration with the given kinds; checks what a converged report
/// claims against FK of its `q`.
fn pose_rate(
    model: &HandModel,
    method: &str,
    count: usize,
    seed: u64,
    kinds: fn(usize) -> (Vec<usize>, Vec<usize>),
) -> (usize, usize) {
    let settings = IkSettings::default();
    let mut ik = IkSolve::new(model, IkMethod::from_name(method).unwrap(), settings).unwrap();
    let mut rng = Rng(seed);
    let mut data = HandData::new(model);
    let mut converged = 0;
    for k in 0..count {
        let q = rng.configuration(model);
        let (full, direction) = kinds(k);
        let targets = pose_targets(model, &q, &full, &direction);
        let r = ik.solve(model, &targets, None).unwrap();
        assert!(r.limits_ok, "{method}: outside the limits");
        if r.status != IkStatus::Converged {
            continue;
        }
        converged += 1;
        // independent check of the claim
        forward_kinematics(model, &mut data, &r.q).unwrap();
        for t in 0..model.n_tips() {
            let p = targets.position(t).unwrap();
            assert!(
                (p - data.tip_position(t)).norm() <= 1e-4,
                "{method}: position"
            );
            let rot = data.tip_poses[t].rotation;
            let angle = match targets.orientation(t) {
                OrientationTarget::Free => 0.0,
                OrientationTarget::Full(qt) => {
                    let c =
                        ((qt.to_rotation_matrix().transpose() * rot).matrix().trace() - 1.0) / 2.0;
                    c.clamp(-1.0, 1.0).acos()
                }
                OrientationTarget::Direction { direction, axis } => (rot * axis.into_inner())
                    .dot(direction)
                    .clamp(-1.0, 1.0)
                    .acos(),
            };
            assert!(
                angle <= 0.1f64.to_radians() * (1.0 + 1e-9) + 2e-8,
                "{method}: {} deg",
                angle.to_degrees()
            );
            assert_eq!(
                r.tip_orientation_errors[t].is_some(),
                full.contains(&t) || direction.contains(&t)
            );
        }
        assert!(r.max_orientation_error <= 0.1f64.to_radians() * (1.0 + 1e-12));
    }
    (converged, count)
}

/// Pose targets from FK of random in-limit configurations are
/// reached to 0.1 mm and 0.1 deg (checked against FK of the reported `q`) by every method
/// that converges on position targets (`ik_solve.rs`), with the rates per method printed.
/// Kinds: the whole frame of every tip (30 rows for 24 joints, consistent because the
/// targets come from a configuration), the z axis of every tip (25 rows), and mixed (one
/// frame, one direction, three positions: 20 rows).
#[test]
fn pose_targets_from_fk_are_reached_by_every_method_that_reaches_positions() {
    let model = shadow_hand();
    // (method, problems per kind, least fraction converged per kind: full, direction, mixed);
    // transpose reaches neither position nor pose targets in 500 iterations: reported only.
    // The undamped pinv on whole frames (30 rows, 24 joints) stalls on a third of them with
    // either step control: here 26/40 adaptive, 30/40 with the thesis's clamps; on 100 other
    // problems (seeds 100-102) 83, 96, 91 of 100 adaptive against 79, 97, 86
    let cases: [(&str, usize, [f64; 3]); 10] = [
        ("pinv", 40, [0.6, 0.9, 0.8]),
        ("dls", 40, [0.95, 0.95, 0.95]),
        ("dls-values", 40, [0.95, 0.95, 0.95]),
        ("sdls", 40, [0.95, 0.95, 0.95]),
        ("reduced-sdls", 40, [0.95, 0.95, 0.95]),
        ("reduced-sdls-exact", 10, [0.9, 0.9, 0.9]),
        // ESDLS with the thesis's JLA gains converges on ~40 % of position targets; with 30
        // or 25 rows the hand has no null space left and it is SDLS
        ("esdls", 40, [0.9, 0.9, 0.6]),
        ("esdls-estimate", 40, [0.9, 0.9, 0.6]),
        ("reduced-esdls", 40, [0.9, 0.9, 0.6]),
        ("transpose", 10, [0.0, 0.0, 0.0]),
    ];
    eprintln!("pose targets converged (0.1 mm, 0.1 deg), per method: full / direction / mixed");
    for (method, count, need) in cases {
        let rates = [
            pose_rate(&model, method, count, 1, |_| ((0..5).collect(), vec![])),
            pose_rate(&model, method, count, 2, |_| (vec![], (0..5).collect())),
            pose_rate(&model, method, count, 3, |k| {
                (vec![k % 5], vec![(k + 2) % 5])
            }),
        ];
        eprintln!(
            "  {method:<19} {}/{} {}/{} {}/{}",
            rates[0].0, rates[0].1, rates[1].0, rates[1].1, rates[2].0, rates[2].1
        );
        for (k, (done, total)) in rates.iter().enumerate() {
            assert!(
                *done as f64 >= need[k] * *total as f64,
                "{method}: kind {k}: {done}/{total}"
            );
        }
    }
}

#[test]
fn direction_targets_aim_the_chosen_tip_axis_and_tolerances_are_settings() {
    let model = shadow_hand();
    let mut rng = Rng(77);
    let mut data = HandData::new(&model);
    for _ in 0..10 {
        let q = rng.configuration(&model);
        forward_kinematics(&model, &mut data, &q).unwrap();
        // the pad normal (+y of the built-in DH tip frames) of the index finger and the thumb,
        // positions of the rest
        let mut targets = Targets::new(&model);
        for t in 0..5 {
            let name = &model.tip_names()[t];
            let p = data.tip_position(t);
            let n = data.tip_poses[t].rotation * Vector3::y();
            if t == 0 || t == 4 {
                targets
                    .set_direction(&model, name, [p.x, p.y, p.z], [n.x, n.y, n.z])
                    .unwrap();
                targets
                    .set_direction_axis(&model, name, [0.0, 2.0, 0.0])
                    .unwrap();
            } else {
                targets.set(&model, name, [p.x, p.y, p.z]).unwrap();
            }
        }
        let mut ik = IkSolve::new(&model, IkMethod::Sdls, IkSettings::default()).unwrap();
        let r = ik.solve(&model, &targets, None).unwrap();
        assert_eq!(r.status, IkStatus::Converged);
        forward_kinematics(&model, &mut data, &r.q).unwrap();
        for t in [0, 4] {
            let OrientationTarget::Direction { direction, .. } = *targets.orientation(t) else {
                unreachable!()
            };
            let got = data.tip_poses[t].rotation * Vector3::y();
            let angle = got.dot(&direction).clamp(-1.0, 1.0).acos();
            assert!(
                angle <= 0.1f64.to_radians() + 2e-8,
                "{} deg",
                angle.to_degrees()
            );
            assert!((r.tip_orientation_errors[t].unwrap() - angle).abs() < 1e-7);
        }
        assert!(r.tip_orientation_errors[1].is_none());
        // a looser orientation tolerance stops earlier, within it
        let loose = IkSettings {
            orientation_tolerance: 2f64.to_radians(),
            tolerance: 1e-3,
            ..IkSettings::default()
        };
        let mut ik = IkSolve::new(&model, IkMethod::Sdls, loose).unwrap();
        let r2 = ik.solve(&model, &targets, None).unwrap();
        assert_eq!(r2.status, IkStatus::Converged);
        assert!(r2.iterations <= r.iterations);
        assert!(r2.max_orientation_error <= 2f64.to_radians() && r2.max_error <= 1e-3);
    }
    // invalid orientation settings are typed errors
    for bad in [
        IkSettings {
            orientation_tolerance: 0.0,
            ..IkSettings::default()
        },
        IkSettings {
            orientation_scale: f64::NAN,
            ..IkSettings::default()
        },
        IkSettings {
            orientation_clamp: -1.0,
            ..IkSettings::default()
        },
    ] {
        assert!(matches!(bad.validate(), Err(InputError::OutOfRange { .. })));
    }
}

#[test]
fn parsed_pose_and_direction_targets_and_their_errors() {
    let model = shadow_hand();
    let t = Targets::parse(
        &model,
        "fftip=0.03,-0.01,0.43@1,0,0,0; thtip = 0.1,-0.02,0.35 ^ 0,0,-2 ; mftip=0.01,-0.01,0.44",
    )
    .unwrap();
    assert_eq!(t.count(), 3);
    assert!(matches!(t.orientation(0), OrientationTarget::Full(q) if q.angle() == 0.0));
    match t.orientation(4) {
        OrientationTarget::Direction { direction, axis } => {
            assert_eq!(direction.into_inner(), -Vector3::z());
            assert_eq!(axis.into_inner(), DEFAULT_DIRECTION_AXIS);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(*t.orientation(1), OrientationTarget::Free);
    assert!(t.has_orientation());
    assert_eq!(t.orientation(1).rows(), 3);
    assert_eq!(t.orientation(0).rows(), 6);
    assert_eq!(t.orientation(4).rows(), 5);
    for (text, check) in [
        ("fftip=0,0,0@1,0,0", "expected 4 quaternion"),
        ("fftip=0,0,0@1,0,0,0,0", "expected 4 quaternion"),
        ("fftip=0,0,0^1,0", "expected 3 direction"),
        ("fftip=0,0@1,0,0,0", "expected 3 coordinates"),
        ("fftip=0,0,0@1,x,0,0", "x"),
    ] {
        let e = Targets::parse(&model, text).unwrap_err();
        assert!(e.to_string().contains(check), "{text}: {e}");
    }
    let not_unit: fn(&InputError) -> bool = |e| matches!(e, InputError::NotUnit { .. });
    let not_finite: fn(&InputError) -> bool = |e| matches!(e, InputError::NotFinite { .. });
    let repeated: fn(&InputError) -> bool = |e| matches!(e, InputError::Repeated(_));
    for (text, is_expected) in [
        ("fftip=0,0,0@0,0,0,0", not_unit),
        ("fftip=0,0,0@2,0,0,0", not_unit),
        ("fftip=0,0,0^0,0,0", not_unit),
        ("fftip=0,0,0^nan,0,1", not_finite),
        ("fftip=0,0,0@1,0,0,0;fftip=0,0,0", repeated),
    ] {
        let e = Targets::parse(&model, text).unwrap_err();
        assert!(is_expected(&e), "{text}: {e:?}");
    }
}

/// What [`DEFAULT_DIRECTION_AXIS`] documents about the tip frames: the built-in hand's are
/// DH frames, `x` along the distal phalanx (from the last joint's axis to the tip), `z` the
/// last joint's axis, and for the four fingers the pad (where J1 moves the tip) faces `+y`;
/// the official URDF's tip links have `z` along the phalanx and the pad facing `-y`.
#[test]
fn tip_frames_are_the_documented_ones() {
    let check = |model: &HandModel, along_axis: Vector3<f64>, pad: Vector3<f64>| {
        let mut data = HandData::new(model);
        let mut rng = Rng(12);
        for _ in 0..20 {
            let q = rng.configuration(model);
            forward_kinematics(model, &mut data, &q).unwrap();
            compute_jacobians(model, &mut data);
            for t in 0..5 {
                let r = data.tip_poses[t].rotation;
                let last = *model.support(t).last().unwrap();
                let along = data.tip_position(t) - data.joint_origins[last];
                let a = data.joint_axes[last];
                let off_axis = along - a * a.dot(&along);
                assert!(
                    (off_axis.normalize() - r * along_axis).norm() < 1e-9,
                    "tip {t}"
                );
                if t < 4 {
                    let v = a.cross(&along);
                    assert!((v.normalize() - r * pad).norm() < 1e-9, "tip {t}");
                }
            }
        }
    };
    check(&shadow_hand(), Vector3::x(), Vector3::y());
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let urdf = dexhand::model::io::urdf::load_urdf(
        &shared.join("models/sr_common/sr_hand_e3m5_right.urdf"),
        None,
    )
    .unwrap();
    check(&urdf, Vector3::z(), -Vector3::y());
}
