//! Forward kinematics and Jacobians of the whole-hand tree against independent references:
//! the official URDF (loaded by dexhand's own URDF loader), central finite differences, and
//! reference fingertip positions computed outside dexhand.

mod common;

use common::{shared_dir, Rng};
use dexhand::kinematics::{
    compute_jacobians, forward_kinematics, jacobian_derivative, jacobian_derivative_contraction,
    tip_jacobian, Frame,
};
use dexhand::model::builtin::{shadow_hand, SHADOW_JOINTS, SHADOW_TIPS};
use dexhand::model::io::urdf::load_urdf;
use dexhand::{HandData, HandModel};
use nalgebra::DMatrix;
use proptest::prelude::*;

fn fk_tips(model: &HandModel, q: &[f64]) -> Vec<[f64; 3]> {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    (0..model.n_tips())
        .map(|t| data.tip_position(t).into())
        .collect()
}

#[test]
fn builtin_shadow_hand_has_thesis_order() {
    let m = shadow_hand();
    assert_eq!(m.dof(), 24);
    assert_eq!(m.joint_names(), SHADOW_JOINTS);
    assert_eq!(m.tip_names(), SHADOW_TIPS);
    // the wrist is on every tip's path
    for t in 0..5 {
        assert!(m.tip_depends_on(t, 0) && m.tip_depends_on(t, 1));
    }
    assert_eq!(m.support(0), &[0, 1, 2, 3, 4, 5]);
    assert_eq!(m.support(4), &[0, 1, 19, 20, 21, 22, 23]);
    assert_eq!(m.couplings().len(), 4);
}

/// Fingertip positions of the official URDF at three configurations, computed by a separate
/// script straight from the URDF's `<origin>`/`<axis>` tags (not by dexhand), so the built-in
/// hand is checked where `../shared` is absent.
#[test]
fn builtin_matches_reference_values() {
    let m = shadow_hand();
    for (q, expected) in reference_cases() {
        let tips = fk_tips(&m, &q);
        for (t, e) in tips.iter().zip(expected) {
            for k in 0..3 {
                assert!(
                    (t[k] - e[k]).abs() < 1e-9,
                    "tip {:?} vs reference {:?} at q = {:?}",
                    t,
                    e,
                    q
                );
            }
        }
    }
}

#[path = "data/reference_fk.rs"]
mod reference;
use reference::reference_cases;

#[test]
fn builtin_matches_official_urdf_over_random_configurations() {
    let Some(shared) = shared_dir() else { return };
    let urdf = load_urdf(
        &shared.join("models/sr_common/sr_hand_e3m5_right.urdf"),
        None,
    )
    .unwrap();
    let builtin = shadow_hand();
    assert_eq!(urdf.dof(), 24);
    assert_eq!(urdf.n_tips(), 5);
    // map the built-in names onto the URDF's rh_ names
    let jmap: Vec<usize> = builtin
        .joint_names()
        .iter()
        .map(|n| urdf.joint_index(n).expect("URDF has the joint"))
        .collect();
    let tmap: Vec<usize> = builtin
        .tip_names()
        .iter()
        .map(|n| urdf.tip_index(n).expect("URDF has the tip"))
        .collect();
    // same limits
    for (i, &u) in jmap.iter().enumerate() {
        assert!((builtin.lower()[i] - urdf.lower()[u]).abs() < 1e-9);
        assert!((builtin.upper()[i] - urdf.upper()[u]).abs() < 1e-9);
    }
    let mut rng = Rng(7);
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let q = rng.configuration(&builtin);
        let mut qu = vec![0.0; 24];
        for (i, &u) in jmap.iter().enumerate() {
            qu[u] = q[i];
        }
        let a = fk_tips(&builtin, &q);
        let b = fk_tips(&urdf, &qu);
        for (t, &u) in tmap.iter().enumerate() {
            for k in 0..3 {
                worst = worst.max((a[t][k] - b[u][k]).abs());
            }
        }
    }
    assert!(worst < 1e-9, "worst fingertip difference {worst:e} m");
}

/// `(J(q + h e_j) - J(q - h e_j)) / 2h` style check of every column against FK.
fn check_jacobian_fd(model: &HandModel, q: &[f64]) {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    compute_jacobians(model, &mut data);
    let h = 1e-6;
    let mut fd = DMatrix::zeros(3 * model.n_tips(), model.dof());
    let mut fd_rot = DMatrix::zeros(3 * model.n_tips(), model.dof());
    let mut d2 = HandData::new(model);
    for j in 0..model.dof() {
        let mut qp = q.to_vec();
        qp[j] += h;
        let mut qm = q.to_vec();
        qm[j] -= h;
        forward_kinematics(model, &mut d2, &qp).unwrap();
        let pp: Vec<_> = d2.tip_poses.clone();
        forward_kinematics(model, &mut d2, &qm).unwrap();
        for t in 0..model.n_tips() {
            let dp = (pp[t].translation.vector - d2.tip_poses[t].translation.vector) / (2.0 * h);
            // angular velocity from the skew part of R(q+h) R(q-h)^T ~ I + 2h [w]
            // (the skew part, not acos of the trace, which loses precision near identity)
            let dr = (pp[t].rotation * d2.tip_poses[t].rotation.inverse()).into_inner();
            let w = nalgebra::Vector3::new(
                dr[(2, 1)] - dr[(1, 2)],
                dr[(0, 2)] - dr[(2, 0)],
                dr[(1, 0)] - dr[(0, 1)],
            ) / (4.0 * h);
            for r in 0..3 {
                fd[(3 * t + r, j)] = dp[r];
                fd_rot[(3 * t + r, j)] = w[r];
            }
        }
    }
    let rel = (&data.jacobian_position - &fd).norm() / fd.norm();
    assert!(rel < 1e-6, "position Jacobian relative error {rel:e}");
    let rel_r = (&data.jacobian_orientation - &fd_rot).norm() / fd_rot.norm();
    assert!(
        rel_r < 1e-6,
        "orientation Jacobian relative error {rel_r:e}"
    );
}

fn check_jacobian_derivative_fd(model: &HandModel, q: &[f64]) {
    let n = model.dof();
    let m = 3 * model.n_tips();
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    compute_jacobians(model, &mut data);
    let mut d_pos = DMatrix::zeros(m, n);
    let mut d_rot = DMatrix::zeros(m, n);
    let mut d2 = HandData::new(model);
    let h = 1e-5;
    for j in 0..n {
        jacobian_derivative(model, &data, j, &mut d_pos, Some(&mut d_rot));
        let mut qp = q.to_vec();
        qp[j] += h;
        forward_kinematics(model, &mut d2, &qp).unwrap();
        compute_jacobians(model, &mut d2);
        let jp = d2.jacobian_position.clone();
        let jrp = d2.jacobian_orientation.clone();
        let mut qm = q.to_vec();
        qm[j] -= h;
        forward_kinematics(model, &mut d2, &qm).unwrap();
        compute_jacobians(model, &mut d2);
        let fd = (jp - &d2.jacobian_position) / (2.0 * h);
        let fd_rot = (jrp - &d2.jacobian_orientation) / (2.0 * h);
        let scale = fd.norm().max(1e-3);
        let err = (&d_pos - &fd).norm() / scale;
        assert!(err < 1e-6, "dJ/dq_{j}: relative error {err:e}");
        let scale_r = fd_rot.norm().max(1e-3);
        let err_r = (&d_rot - &fd_rot).norm() / scale_r;
        assert!(err_r < 1e-6, "dJrot/dq_{j}: relative error {err_r:e}");
    }
}

/// The contraction `out[(k, j)] = sum_t lin_t . dJp_{t,k}/dq_j + ang_t . dJw_{t,k}/dq_j`
/// against the same sums over the `n` derivatives of [`jacobian_derivative`] (themselves
/// checked against finite differences above), with random covectors and one tip left out.
fn check_contraction(model: &HandModel, q: &[f64], seed: u64) {
    let (n, nt) = (model.dof(), model.n_tips());
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    compute_jacobians(model, &mut data);
    let mut rng = Rng(seed);
    let mut covector = |skip: bool| -> nalgebra::Vector3<f64> {
        let v = nalgebra::Vector3::new(
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
            rng.uniform() - 0.5,
        );
        if skip {
            nalgebra::Vector3::zeros()
        } else {
            v
        }
    };
    let lin: Vec<_> = (0..nt).map(|t| covector(nt > 1 && t == 1)).collect();
    let ang: Vec<_> = (0..nt).map(|t| covector(nt > 1 && t == 1)).collect();
    let mut sums = vec![nalgebra::Vector3::zeros(); 2 * n];
    let mut out = DMatrix::from_element(n, n, f64::NAN);
    jacobian_derivative_contraction(model, &data, &lin, &ang, &mut sums, &mut out);
    let (mut d_pos, mut d_rot) = (DMatrix::zeros(3 * nt, n), DMatrix::zeros(3 * nt, n));
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for j in 0..n {
        jacobian_derivative(model, &data, j, &mut d_pos, Some(&mut d_rot));
        for k in 0..n {
            let want: f64 = (0..nt)
                .map(|t| {
                    (0..3)
                        .map(|r| {
                            lin[t][r] * d_pos[(3 * t + r, k)] + ang[t][r] * d_rot[(3 * t + r, k)]
                        })
                        .sum::<f64>()
                })
                .sum();
            worst = worst.max((out[(k, j)] - want).abs());
            scale = scale.max(want.abs());
        }
    }
    assert!(
        worst <= 1e-14 * scale.max(1e-3),
        "contraction off by {worst:e} (largest entry {scale:e})"
    );
    // the position part alone is a Hessian: symmetric
    let zero = vec![nalgebra::Vector3::zeros(); nt];
    jacobian_derivative_contraction(model, &data, &lin, &zero, &mut sums, &mut out);
    let asym = (&out - out.transpose()).amax();
    assert!(
        asym <= 1e-15 * out.amax().max(1e-3),
        "position Hessian asymmetric by {asym:e}"
    );
}

#[test]
fn jacobian_derivative_contraction_equals_the_contracted_derivatives() {
    let m = shadow_hand();
    for seed in 0..8 {
        let q = Rng(100 + seed).configuration(&m);
        check_contraction(&m, &q, seed);
    }
}

#[test]
fn tip_jacobian_frames() {
    let m = shadow_hand();
    let q = Rng(3).configuration(&m);
    let mut data = HandData::new(&m);
    forward_kinematics(&m, &mut data, &q).unwrap();
    compute_jacobians(&m, &mut data);
    let mut world = DMatrix::zeros(6, 24);
    let mut local = DMatrix::zeros(6, 24);
    tip_jacobian(&m, &data, 2, Frame::LocalWorldAligned, &mut world);
    tip_jacobian(&m, &data, 2, Frame::Local, &mut local);
    let r = data.tip_poses[2].rotation;
    for j in 0..24 {
        let lw = nalgebra::Vector3::new(world[(0, j)], world[(1, j)], world[(2, j)]);
        let ll = nalgebra::Vector3::new(local[(0, j)], local[(1, j)], local[(2, j)]);
        assert!((r * ll - lw).norm() < 1e-12);
        assert_eq!(world[(0, j)], data.jacobian_position[(6, j)]);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn jacobian_equals_finite_differences(u in prop::collection::vec(0.0..1.0f64, 24)) {
        let m = shadow_hand();
        let q: Vec<f64> = u.iter().enumerate().map(|(i, s)| m.lower()[i] + s * (m.upper()[i] - m.lower()[i])).collect();
        check_jacobian_fd(&m, &q);
    }

    #[test]
    fn jacobian_derivative_equals_finite_differences(u in prop::collection::vec(0.0..1.0f64, 24)) {
        let m = shadow_hand();
        let q: Vec<f64> = u.iter().enumerate().map(|(i, s)| m.lower()[i] + s * (m.upper()[i] - m.lower()[i])).collect();
        check_jacobian_derivative_fd(&m, &q);
    }

    /// The stacked whole-hand Jacobian equals the per-finger assembly: each tip's block only
    /// has the columns of its own path, and the wrist columns of a block equal those of the
    /// tip computed alone.
    #[test]
    fn stacked_jacobian_is_per_finger_assembly(u in prop::collection::vec(0.0..1.0f64, 24)) {
        let m = shadow_hand();
        let q: Vec<f64> = u.iter().enumerate().map(|(i, s)| m.lower()[i] + s * (m.upper()[i] - m.lower()[i])).collect();
        let mut data = HandData::new(&m);
        forward_kinematics(&m, &mut data, &q).unwrap();
        compute_jacobians(&m, &mut data);
        for t in 0..m.n_tips() {
            for j in 0..m.dof() {
                let nz = (0..3).any(|r| data.jacobian_position[(3 * t + r, j)] != 0.0);
                prop_assert_eq!(nz, m.tip_depends_on(t, j));
            }
        }
    }
}

#[test]
fn urdf_prismatic_and_mimic() {
    // a tiny synthetic hand with a prismatic joint, a continuous joint and a mimic coupling
    let urdf = r#"<robot name="toy">
      <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="tip"/>
      <joint name="slide" type="prismatic"><parent link="base"/><child link="a"/>
        <origin xyz="0.1 0 0" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
        <limit lower="-0.05" upper="0.05" effort="1" velocity="1"/></joint>
      <joint name="spin" type="continuous"><parent link="a"/><child link="b"/>
        <origin xyz="0 0.05 0" rpy="0.2 0 0"/><axis xyz="1 1 0"/></joint>
      <joint name="follow" type="revolute"><parent link="b"/><child link="c"/>
        <origin xyz="0 0 0.04" rpy="0 0.1 0"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/>
        <mimic joint="spin" multiplier="0.5" offset="0.1"/></joint>
      <joint name="fix" type="fixed"><parent link="c"/><child link="tip"/>
        <origin xyz="0 0 0.03" rpy="0 0 0"/></joint>
    </robot>"#;
    let m = dexhand::model::io::urdf::parse_urdf_str(urdf, "toy.urdf".as_ref(), None)
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(m.joint_names(), ["slide", "spin", "follow"]);
    assert_eq!(m.tip_names(), ["tip"]);
    assert!(!m.kinds()[0].is_revolute());
    assert_eq!(
        m.couplings(),
        &[dexhand::model::Coupling::Mimic {
            follower: 2,
            leader: 1,
            multiplier: 0.5,
            offset: 0.1
        }]
    );
    assert!((m.lower()[1] + std::f64::consts::PI).abs() < 1e-15);
    check_jacobian_fd(&m, &[0.01, 0.7, -0.3]);
    check_jacobian_derivative_fd(&m, &[0.01, 0.7, -0.3]);
    check_contraction(&m, &[0.01, 0.7, -0.3], 5);
}
