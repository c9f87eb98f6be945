//! Hands beyond the Shadow Hand: mimic couplings (followers derived from their leaders in FK,
//! IK in the independent coordinates), continuous joints, refused loop closures and
//! ambiguous short names. The small models are written here; the Schunk SVH and the bimanual
//! Shadow URDF are read from the shared folder when it is present.

mod common;

use dexhand::error::{InputError, ModelError};
use dexhand::ik::problems::ReachableProblems;
use dexhand::ik::{IkMethod, IkSettings, IkSolve, IkStatus, Targets};
use dexhand::kinematics::{
    compute_jacobians, fold_followers, forward_kinematics, parse_configuration,
};
use dexhand::model::io::mjcf::{parse_mjcf_str, MjcfOptions};
use dexhand::model::io::urdf::{load_urdf, parse_urdf_str};
use dexhand::{HandData, HandModel};
use nalgebra::Vector3;
use std::path::Path;

fn urdf(text: &str) -> Result<HandModel, ModelError> {
    parse_urdf_str(text, Path::new("t.urdf"), None)?.build()
}

fn mjcf(text: &str) -> Result<HandModel, ModelError> {
    parse_mjcf_str(text, Path::new("t.xml"), &MjcfOptions::default())?.build()
}

/// A planar finger of three z-axis joints, 50, 40 and 30 mm long, whose second joint mimics
/// the first (`q2 = 0.5 q1 + 0.1`) and whose third mimics the second (`q3 = 2 q2 - 0.05`).
const CHAIN: &str = r#"<robot name="chain">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.6" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="0.5" offset="0.1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.04 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="2" offset="-0.05"/></joint>
  <joint name="end" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0.03 0 0"/></joint>
</robot>"#;

/// The chain's tip by planar geometry: `sum_i L_i (cos, sin)(q_1 + ... + q_i)`.
fn chain_tip(q1: f64) -> Vector3<f64> {
    let q2 = 0.5 * q1 + 0.1;
    let q3 = 2.0 * q2 - 0.05;
    let (a1, a2, a3) = (q1, q1 + q2, q1 + q2 + q3);
    Vector3::new(
        0.05 * a1.cos() + 0.04 * a2.cos() + 0.03 * a3.cos(),
        0.05 * a1.sin() + 0.04 * a2.sin() + 0.03 * a3.sin(),
        0.0,
    )
}

fn tip_positions(model: &HandModel, q: &[f64]) -> Vec<Vector3<f64>> {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    (0..model.n_tips()).map(|t| data.tip_position(t)).collect()
}

#[test]
fn a_chain_of_mimics_composes_and_its_limits_cut_the_leader_range() {
    let m = urdf(CHAIN).unwrap();
    assert_eq!(m.independent_joints(), [0]);
    let f3 = m.follow(2).unwrap();
    assert_eq!(f3.leader, 0);
    assert!((f3.multiplier - 1.0).abs() < 1e-15 && (f3.offset - 0.15).abs() < 1e-15);
    assert_eq!(m.followers(0).len(), 2);
    // j2 in [-0.2, 0.6] keeps q1 in [-0.6, 1.0]; j3 in [-1, 1] keeps q1 in [-1.15, 0.85]
    assert!((m.coupled_lower()[0] + 0.6).abs() < 1e-12);
    assert!((m.coupled_upper()[0] - 0.85).abs() < 1e-12);
    assert!((m.coupled_upper()[1] - 0.525).abs() < 1e-12);
    // leader-only FK (pairs, or one value per independent joint) is the planar geometry
    for q1 in [-0.6, -0.1, 0.3, 0.85] {
        let by_name = parse_configuration(&m, &format!("j1={q1}")).unwrap();
        let by_list = parse_configuration(&m, &format!("{q1}")).unwrap();
        assert_eq!(by_name, by_list);
        let p = tip_positions(&m, &by_name)[0];
        assert!((p - chain_tip(q1)).norm() < 1e-15, "q1 = {q1}: {p:?}");
    }
}

#[test]
fn a_follower_given_too_must_agree_with_its_leader() {
    let m = urdf(CHAIN).unwrap();
    // consistent: j2 = 0.5 * 0.2 + 0.1
    let q = parse_configuration(&m, "j1=0.2,j2=0.2").unwrap();
    assert!((q[2] - 0.35).abs() < 1e-15);
    let q = parse_configuration(&m, "0.2,0.2,0.35").unwrap();
    assert!((q[2] - 0.35).abs() < 1e-15);
    for text in ["j1=0.2,j2=0.5", "0.2,0.2,0.9"] {
        let e = parse_configuration(&m, text).unwrap_err();
        let follower = if text.contains('=') { "j2" } else { "j3" };
        assert!(
            matches!(&e, InputError::MimicViolated { follower: f, .. } if f == follower),
            "{text}: {e}"
        );
        assert!(e.to_string().contains(&format!("'{follower}'")), "{e}");
    }
}

#[test]
fn cycles_and_double_leaders_are_refused_by_name() {
    let cyclic = CHAIN.replace(
        r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>"#,
        r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/>
           <mimic joint="j3" multiplier="1" offset="0"/></joint>"#,
    );
    let e = urdf(&cyclic).unwrap_err().to_string();
    assert!(
        e.contains("cycle") && e.contains("j1") && e.contains("j3"),
        "{e}"
    );
    let e = parse_urdf_str(CHAIN, Path::new("t.urdf"), None)
        .unwrap()
        .mimic("j3", "j1", 1.0, 0.0)
        .build()
        .unwrap_err()
        .to_string();
    assert!(e.contains("'j3' mimics two joints"), "{e}");
    // a follower whose limits its leader can never reach
    let disjoint = CHAIN.replace(r#"offset="0.1""#, r#"offset="5""#);
    let e = urdf(&disjoint).unwrap_err().to_string();
    assert!(e.contains("no common range") && e.contains("'j2'"), "{e}");
}

/// The folded column of each independent joint is the derivative of FK along it with the
/// followers derived: central differences, step 1e-6.
fn check_folded_jacobian(m: &HandModel, q: &[f64]) {
    let mut data = HandData::new(m);
    forward_kinematics(m, &mut data, q).unwrap();
    compute_jacobians(m, &mut data);
    let mut j = data.jacobian_position.clone();
    fold_followers(m, &mut j);
    let h = 1e-6;
    for &l in m.independent_joints() {
        let shifted = |d: f64| {
            let mut qq = q.to_vec();
            qq[l] += d;
            dexhand::kinematics::derive_followers(m, &mut qq);
            tip_positions(m, &qq)
        };
        let (plus, minus) = (shifted(h), shifted(-h));
        for t in 0..m.n_tips() {
            let fd = (plus[t] - minus[t]) / (2.0 * h);
            for r in 0..3 {
                let a = j[(3 * t + r, l)];
                assert!(
                    (a - fd[r]).abs() < 1e-7,
                    "joint {l} tip {t}: {a} vs {}",
                    fd[r]
                );
            }
        }
    }
    for f in (0..m.dof()).filter(|&f| m.follow(f).is_some()) {
        assert!(j.column(f).iter().all(|v| *v == 0.0), "follower column {f}");
    }
}

/// IK on every problem keeps every mimic relation to 1e-9 rad and every file limit, and
/// converges on the reachable ones; the relations are checked against `mimics` (read by the
/// test from the file, not from the model).
fn check_ik_keeps_mimics(m: &HandModel, mimics: &[(usize, usize, f64, f64)], count: usize) {
    let mut ik = IkSolve::new(m, IkMethod::Sdls, IkSettings::default()).unwrap();
    let mut converged = 0;
    for p in ReachableProblems::new(m, 11).take(count) {
        let r = ik.solve(m, &p.targets, None).unwrap();
        converged += usize::from(r.status == IkStatus::Converged && r.limits_ok);
        // a chain is checked link by link: each follower against its direct leader
        for &(f, l, mult, off) in mimics {
            let err = (r.q[f] - (mult * r.q[l] + off)).abs();
            assert!(err <= 1e-9, "joint {f} breaks its mimic by {err:e} rad");
        }
        for j in 0..m.dof() {
            assert!(r.q[j] >= m.lower()[j] - 1e-12 && r.q[j] <= m.upper()[j] + 1e-12);
        }
    }
    assert!(converged * 100 >= 99 * count, "{converged} of {count}");
}

#[test]
fn ik_on_the_chain_keeps_its_mimics_and_limits() {
    let m = urdf(CHAIN).unwrap();
    check_folded_jacobian(&m, &parse_configuration(&m, "0.3").unwrap());
    check_ik_keeps_mimics(&m, &[(1, 0, 0.5, 0.1), (2, 1, 2.0, -0.05)], 50);
    // a target j1 alone could reach (q1 = 1.2) but j2 and j3 cannot follow: the IK stops on
    // the coupled limit q1 = 0.85 with every relation kept
    let mut targets = Targets::new(&m);
    let p = chain_tip(1.2);
    targets.set(&m, "tip", [p.x, p.y, p.z]).unwrap();
    let mut ik = IkSolve::new(&m, IkMethod::Sdls, IkSettings::default()).unwrap();
    let r = ik.solve(&m, &targets, None).unwrap();
    assert!(r.limits_ok && r.status != IkStatus::Converged, "{r:?}");
    assert!((r.q[0] - 0.85).abs() < 1e-9, "{:?}", r.q);
    assert!((r.q[2] - 1.0).abs() < 1e-9);
}

/// `(follower, leader, multiplier, offset)` of every `<mimic>` of a URDF text, read by
/// scanning the text (an independent reading of the file).
fn mimic_tags(text: &str, m: &HandModel) -> Vec<(usize, usize, f64, f64)> {
    let attr = |chunk: &str, key: &str| -> Option<String> {
        let start = chunk.find(&format!("{key}=\""))? + key.len() + 2;
        Some(chunk[start..start + chunk[start..].find('"')?].to_string())
    };
    text.split("<joint ")
        .skip(1)
        .filter_map(|chunk| {
            let chunk = &chunk[..chunk.find("</joint>").unwrap_or(chunk.len())];
            let mimic = &chunk[chunk.find("<mimic")?..];
            let follower = m.joint_index(&attr(chunk, "name")?)?;
            let leader = m.joint_index(&attr(mimic, "joint")?)?;
            let number = |k, default| attr(mimic, k).map_or(default, |v| v.parse().unwrap());
            Some((
                follower,
                leader,
                number("multiplier", 1.0),
                number("offset", 0.0),
            ))
        })
        .collect()
}

#[test]
fn schunk_svh_leader_only_fk_derives_its_followers_and_ik_keeps_them() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let path = shared.join("models/dex-urdf/schunk_hand/schunk_svh_hand_right.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let m = load_urdf(&path, None).unwrap();
    let mimics = mimic_tags(&text, &m);
    assert_eq!(mimics.len(), 11);
    assert_eq!(m.independent_joints().len(), m.dof() - mimics.len());
    let mut rng = common::Rng(5);
    for _ in 0..20 {
        let q = rng.configuration(&m);
        // leader-only pairs against the full configuration built from the file's tags
        let pairs: Vec<String> = m
            .independent_joints()
            .iter()
            .map(|&j| format!("{}={}", m.joint_names()[j], q[j]))
            .collect();
        let leader_only = parse_configuration(&m, &pairs.join(",")).unwrap();
        let mut full = leader_only.clone();
        for &(f, l, mult, off) in &mimics {
            full[f] = mult * q[l] + off;
        }
        let (a, b) = (tip_positions(&m, &leader_only), tip_positions(&m, &full));
        for t in 0..m.n_tips() {
            assert!((a[t] - b[t]).norm() < 1e-15, "tip {t}");
        }
        // the followers matter: zero followers put some tip millimetres away
        let mut zeros = leader_only.clone();
        for &(f, ..) in &mimics {
            zeros[f] = 0.0;
        }
        let c = tip_positions(&m, &zeros);
        let worst = (0..m.n_tips())
            .map(|t| (a[t] - c[t]).norm())
            .fold(0.0, f64::max);
        assert!(worst > 1e-3, "{worst}");
        check_folded_jacobian(&m, &leader_only);
    }
    check_ik_keeps_mimics(&m, &mimics, 100);
}

const SPINNER: &str = r#"<robot name="spin">
  <link name="base"/><link name="arm"/><link name="tip"/>
  <joint name="spin" type="continuous"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="end" type="fixed"><parent link="arm"/><child link="tip"/>
    <origin xyz="0.05 0 0"/></joint>
</robot>"#;

#[test]
fn a_continuous_joint_is_unbounded_and_the_ik_wraps_it_across_pi() {
    let m = urdf(SPINNER).unwrap();
    assert!(m.is_continuous(0));
    assert_eq!(m.coupled_lower()[0], f64::NEG_INFINITY);
    // from 3.0 rad to a target at -3.0 rad: 0.28 rad across +-pi, the short way
    let mut targets = Targets::new(&m);
    let a: f64 = -3.0;
    targets
        .set(&m, "tip", [0.05 * a.cos(), 0.05 * a.sin(), 0.0])
        .unwrap();
    let mut ik = IkSolve::new(&m, IkMethod::Sdls, IkSettings::default()).unwrap();
    let r = ik.solve(&m, &targets, Some(&[3.0])).unwrap();
    assert_eq!(r.status, IkStatus::Converged);
    assert!(
        r.limits_ok && r.iterations <= 10,
        "{} iterations",
        r.iterations
    );
    assert!((r.q[0] - a).abs() < 1e-2, "{:?}", r.q);
    let mut q = [4.0];
    dexhand::kinematics::clamp_to_limits(&m, &mut q);
    assert!((q[0] - (4.0 - std::f64::consts::TAU)).abs() < 1e-15);
}

/// A finger of three hinges (ranges in rad) whose MJCF ends with `equality`.
fn mjcf_with(equality: &str) -> String {
    format!(
        r#"<mujoco model="loop"><compiler angle="radian"/><worldbody>
           <body name="a"><joint name="ja" range="-1 1"/>
             <body name="b" pos="0 0 0.05"><joint name="jb" range="-1 1"/>
               <body name="c" pos="0 0 0.05"><joint name="jc" range="-1 1"/>
                 <site name="tip" pos="0 0 0.03"/></body></body></body>
           </worldbody><equality>{equality}</equality></mujoco>"#
    )
}

#[test]
fn mjcf_loop_closures_and_nonlinear_equalities_are_refused_by_name() {
    for (equality, needle) in [
        (
            r#"<connect name="four_bar" body1="a" body2="c" anchor="0 0 0"/>"#,
            r#"<equality><connect name="four_bar">"#,
        ),
        (r#"<weld body1="a" body2="c"/>"#, "<equality><weld>"),
        (
            r#"<joint name="cubic" joint1="jc" joint2="jb" polycoef="0 1 0 0.2 0"/>"#,
            r#"<equality><joint name="cubic">"#,
        ),
        (r#"<joint joint1="jc"/>"#, "<equality><joint>"),
    ] {
        let e = mjcf(&mjcf_with(equality)).unwrap_err();
        assert!(
            matches!(e, ModelError::UnsupportedConstraint { .. }),
            "{equality}: {e}"
        );
        let text = e.to_string();
        assert!(text.contains(needle) && text.contains("t.xml:"), "{text}");
    }
    // a linear joint equality is a mimic; an inactive loop closure constrains nothing
    let m = mjcf(&mjcf_with(
        r#"<joint joint1="jc" joint2="jb" polycoef="0.1 0.5 0 0 0"/>
           <connect body1="a" body2="c" anchor="0 0 0" active="false"/>"#,
    ))
    .unwrap();
    let f = m.follow(2).unwrap();
    assert_eq!((f.leader, f.multiplier, f.offset), (1, 0.5, 0.1));
}

/// Two hands' index fingers, `rh_` and `lh_`.
const TWO_HANDS: &str = r#"<robot name="two">
  <link name="base"/><link name="rh_f"/><link name="lh_f"/><link name="rh_fftip"/>
  <link name="lh_fftip"/>
  <joint name="rh_FFJ3" type="revolute"><parent link="base"/><child link="rh_f"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="lh_FFJ3" type="revolute"><parent link="base"/><child link="lh_f"/>
    <origin xyz="-0.1 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="rh_e" type="fixed"><parent link="rh_f"/><child link="rh_fftip"/><origin xyz="0 0 0.05"/></joint>
  <joint name="lh_e" type="fixed"><parent link="lh_f"/><child link="lh_fftip"/><origin xyz="0 0 0.05"/></joint>
</robot>"#;

fn assert_ambiguous(e: &InputError, name: &str, candidates: &[&str]) {
    let text = e.to_string();
    assert!(
        matches!(e, InputError::AmbiguousName { .. }),
        "{name}: {text}"
    );
    assert!(
        text.contains("ambiguous") && text.contains(&format!("'{name}'")),
        "{text}"
    );
    for c in candidates {
        assert!(text.contains(c), "{text} lacks {c}");
    }
}

#[test]
fn a_short_name_matching_several_joints_or_tips_is_ambiguous() {
    let m = urdf(TWO_HANDS).unwrap();
    let e = parse_configuration(&m, "FFJ3=0.5").unwrap_err();
    assert_ambiguous(&e, "FFJ3", &["rh_FFJ3", "lh_FFJ3"]);
    let e = Targets::new(&m).set(&m, "fftip", [0.0; 3]).unwrap_err();
    assert_ambiguous(&e, "fftip", &["rh_fftip", "lh_fftip"]);
    // full names, and a short name that one joint ends in, still resolve
    assert_eq!(parse_configuration(&m, "lh_FFJ3=0.5").unwrap(), [0.0, 0.5]);
    let e = parse_configuration(&m, "XXJ3=0.5").unwrap_err();
    assert!(matches!(e, InputError::UnknownJoint { .. }), "{e}");
}

#[test]
fn the_bimanual_shadow_urdf_reports_ambiguous_short_names() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let path = shared.join("models/dex-urdf/shadow_hand/bimanual.urdf");
    let m = load_urdf(&path, None).unwrap();
    let e = parse_configuration(&m, "FFJ3=0.5").unwrap_err();
    assert_ambiguous(&e, "FFJ3", &["rh_FFJ3", "lh_FFJ3"]);
    let q = parse_configuration(&m, "rh_FFJ3=0.5").unwrap();
    assert_eq!(q[m.joint_index("rh_FFJ3").unwrap()], 0.5);
}
