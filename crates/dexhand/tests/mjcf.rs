//! The MJCF loader: the Menagerie Shadow Hand against the built-in hand and the official URDF,
//! the MJCF features on small synthetic files checked against closed forms, and every kind
//! of malformed file.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{shared_dir, Rng};
use dexhand::kinematics::forward_kinematics;
use dexhand::model::builtin::shadow_hand;
use dexhand::model::io::mjcf::{load_mjcf, parse_mjcf_str, MjcfOptions, MjcfTip};
use dexhand::model::io::urdf::load_urdf;
use dexhand::model::{load_model, Coupling};
use dexhand::{HandData, HandModel, ModelError};
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};
use std::path::Path;

/// The Menagerie hand's fingertips: the distal bodies plus the URDF's tip offsets
/// (`rh_FFtip` ... `rh_thtip`: 26 mm along the distal z axis, 27.5 mm for the thumb).
const MENAGERIE_TIPS: &str = "fftip=rh_ffdistal@0,0,0.026;mftip=rh_mfdistal@0,0,0.026;\
rftip=rh_rfdistal@0,0,0.026;lftip=rh_lfdistal@0,0,0.026;thtip=rh_thdistal@0,0,0.0275";

/// The frame we align: the Menagerie places the URDF root `rh_forearm` in its world with
/// `quat="1 -1 1 -1"`, so a Menagerie world vector `v` is `R_f^T v` in the URDF (and
/// built-in) frame.
fn forearm_rotation() -> Rotation3<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(1.0, -1.0, 1.0, -1.0)).to_rotation_matrix()
}

fn menagerie(shared: &Path) -> HandModel {
    let path = shared.join("models/mujoco_menagerie/shadow_hand/right_hand.xml");
    load_model(&format!("{}#{MENAGERIE_TIPS}", path.display())).unwrap()
}

#[test]
fn menagerie_shadow_hand_matches_the_builtin_hand_and_the_urdf_joint_by_joint() {
    let Some(shared) = shared_dir() else { return };
    let mj = menagerie(&shared);
    let builtin = shadow_hand();
    let urdf = load_urdf(
        &shared.join("models/sr_common/sr_hand_e3m5_right.urdf"),
        None,
    )
    .unwrap();
    assert_eq!(mj.dof(), 24);
    assert_eq!(
        mj.tip_names(),
        ["fftip", "mftip", "rftip", "lftip", "thtip"]
    );
    // names map without the rh_ prefix, in the same (thesis) order
    let map: Vec<usize> = builtin
        .joint_names()
        .iter()
        .map(|n| mj.joint_index(n).unwrap_or_else(|| panic!("{n}")))
        .collect();
    assert_eq!(map, (0..24).collect::<Vec<_>>());
    for (i, n) in builtin.joint_names().iter().enumerate() {
        assert_eq!(mj.joint_names()[i], format!("rh_{n}"));
    }
    // limits: the MJCF prints 6 digits (1.5708 for pi/2)
    let mut limit_gap: f64 = 0.0;
    for i in 0..24 {
        limit_gap = limit_gap
            .max((mj.lower()[i] - builtin.lower()[i]).abs())
            .max((mj.upper()[i] - builtin.upper()[i]).abs());
    }
    assert!(limit_gap < 5e-6, "limits differ by {limit_gap:e} rad");
    // the four J0 tendons are the built-in hand's J1 <= J2 pairs
    let pairs = |m: &HandModel| -> Vec<(usize, usize)> {
        m.couplings()
            .iter()
            .filter_map(|c| match *c {
                Coupling::Underactuated { distal, middle } => Some((distal, middle)),
                _ => None,
            })
            .collect()
    };
    assert_eq!(pairs(&mj), pairs(&builtin));
    assert_eq!(pairs(&mj).len(), 4);

    let rft = forearm_rotation().transpose();
    let (mut dm, mut db, mut du) = (
        HandData::new(&mj),
        HandData::new(&builtin),
        HandData::new(&urdf),
    );
    // per finger (WR, FF, MF, RF, LF, TH): the largest tip, axis, axis-line and tip-frame
    // differences over random configurations, against both references
    let fingers = ["WR", "FF", "MF", "RF", "LF", "TH"];
    let finger_of = |name: &str| fingers.iter().position(|f| name.starts_with(f)).unwrap();
    let (mut tip, mut axis, mut line, mut frame) =
        ([0.0f64; 6], [0.0f64; 6], [0.0f64; 6], [0.0f64; 6]);
    let mut rng = Rng(2024);
    for _ in 0..200 {
        let q = rng.configuration(&builtin);
        forward_kinematics(&mj, &mut dm, &q).unwrap();
        forward_kinematics(&builtin, &mut db, &q).unwrap();
        forward_kinematics(&urdf, &mut du, &q).unwrap();
        for t in 0..5 {
            let f = t + 1;
            let p = rft * dm.tip_position(t);
            tip[f] = tip[f]
                .max((p - db.tip_position(t)).norm())
                .max((p - du.tip_position(t)).norm());
            // the distal body frames keep the URDF tip links' orientation
            let r = rft * dm.tip_poses[t].rotation;
            frame[f] = frame[f].max(r.angle_to(&du.tip_poses[t].rotation));
        }
        for j in 0..24 {
            let f = finger_of(&builtin.joint_names()[j]);
            let a = rft * dm.joint_axes[j];
            axis[f] = axis[f]
                .max((a - db.joint_axes[j]).norm())
                .max((a - du.joint_axes[j]).norm());
            // the MJCF anchor lies on the reference joint's axis line
            let o = rft * dm.joint_origins[j] - db.joint_origins[j];
            line[f] = line[f].max(o.cross(&db.joint_axes[j]).norm());
        }
    }
    eprintln!(
        "Menagerie vs built-in and URDF, in the rh_forearm frame, 200 random configurations:"
    );
    eprintln!("finger  tip (mm)   axis (rad)  axis line (mm)  tip frame (deg)");
    for f in 0..6 {
        eprintln!(
            "{:<6}  {:.3e}  {:.3e}   {:.3e}       {:.3e}",
            fingers[f],
            tip[f] * 1e3,
            axis[f],
            line[f] * 1e3,
            frame[f].to_degrees()
        );
    }
    eprintln!("limits: largest difference {limit_gap:.3e} rad");
    // the wrist, FF, MF, RF and the thumb agree to the MJCF's printed digits
    for f in [0, 1, 2, 3, 5] {
        for (gap, tol, what, unit) in [
            (tip, 1e-6, "tips", " m"),
            (axis, 5e-6, "axes", ""),
            (line, 1e-6, "axis lines", " m"),
            (frame, 5e-6, "tip frames", " rad"),
        ] {
            assert!(
                gap[f] < tol,
                "{}: {what} differ by {:e}{unit}",
                fingers[f],
                gap[f]
            );
        }
    }
    // the little finger really differs: the Menagerie tilts LFJ5 by exactly 55 deg (axis
    // 0.573576 0 0.819152) where the URDF has 0.9599 rad (3.1e-5 rad less), and puts the LF
    // knuckle 65.79 mm up the metacarpal where the URDF's (53.97275, 37.79463) mm is
    // 65.889 mm: 0.1 mm
    assert!((axis[4] - 3.1e-5).abs() < 0.3e-5, "LF axes: {:e}", axis[4]);
    assert!(
        (line[4] - 0.99e-4).abs() < 0.03e-4,
        "LF axis lines: {:e}",
        line[4]
    );
    assert!(tip[4] > 0.9e-4 && tip[4] < 1.1e-4, "LF tips: {:e}", tip[4]);
}

#[test]
fn menagerie_default_tips_are_the_finger_end_bodies() {
    let Some(shared) = shared_dir() else { return };
    let path = shared.join("models/mujoco_menagerie/shadow_hand/right_hand.xml");
    let m = load_mjcf(&path, &MjcfOptions::default()).unwrap();
    // no fingertip sites in this file: the distal bodies; the palm's grasp_site is no tip
    assert_eq!(
        m.tip_names(),
        [
            "rh_ffdistal",
            "rh_mfdistal",
            "rh_rfdistal",
            "rh_lfdistal",
            "rh_thdistal"
        ]
    );
    assert_eq!(m.name(), "right_shadow_hand");
    // the scene includes the hand (and adds a free-floating object: refused, typed)
    let scene = shared.join("models/mujoco_menagerie/shadow_hand/scene_right.xml");
    let e = load_mjcf(&scene, &MjcfOptions::default()).unwrap_err();
    assert!(
        matches!(e.without_file(), ModelError::UnsupportedJoint { kind, .. } if kind == "free"),
        "{e}"
    );
}

fn mjcf(text: &str) -> Result<HandModel, ModelError> {
    parse_mjcf_str(text, Path::new("test.xml"), &MjcfOptions::default())?.build()
}

fn rot(axis: Vector3<f64>, angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle)
}

/// A body at `P` (rotated by `R0`) with a hinge at anchor `p`, axis `a`, `ref`, and a site at
/// `s`: `tip(q) = P + R0 (p + R(a, q - ref) (s - p))` (MuJoCo's joint about its anchor).
#[test]
fn hinge_anchor_ref_and_degrees_follow_mujoco_kinematics() {
    let xml = r#"<mujoco model="one">
      <compiler angle="degree"/>
      <worldbody>
        <body name="b" pos="0.1 0.2 0.3" axisangle="0 0 1 90">
          <joint name="j" type="hinge" pos="0.01 0 0" axis="0 1 0" range="-30 60" ref="10"/>
          <site name="tip" pos="0.05 0.02 0.04"/>
        </body>
      </worldbody></mujoco>"#;
    let m = mjcf(xml).unwrap();
    assert_eq!(m.name(), "one");
    assert_eq!(m.tip_names(), ["tip"]);
    assert!((m.lower()[0] - (-30f64).to_radians()).abs() < 1e-15);
    assert!((m.upper()[0] - 60f64.to_radians()).abs() < 1e-15);
    let mut d = HandData::new(&m);
    let r0 = rot(Vector3::z(), std::f64::consts::FRAC_PI_2);
    let (big_p, p, s) = (
        Vector3::new(0.1, 0.2, 0.3),
        Vector3::new(0.01, 0.0, 0.0),
        Vector3::new(0.05, 0.02, 0.04),
    );
    for q in [-0.4, 0.0, 0.3, 1.0] {
        forward_kinematics(&m, &mut d, &[q]).unwrap();
        let want = big_p + r0 * (p + rot(Vector3::y(), q - 10f64.to_radians()) * (s - p));
        assert!((d.tip_position(0) - want).norm() < 1e-14, "q = {q}");
        // the tip frame turns with the body
        let want_r = r0 * rot(Vector3::y(), q - 10f64.to_radians());
        assert!(d.tip_poses[0].rotation.angle_to(&want_r) < 1e-12);
    }
}

#[test]
fn radians_euler_sequences_xyaxes_and_zaxis_give_the_stated_rotations() {
    let (a, b, c) = (0.3, -0.7, 1.1);
    let site = |compiler: &str, orientation: &str| -> Rotation3<f64> {
        let xml = format!(
            r#"<mujoco><compiler {compiler}/><worldbody><body name="b" {orientation}>
            <joint name="j" range="-1 1"/><site name="s"/></body></worldbody></mujoco>"#
        );
        let m = mjcf(&xml).unwrap();
        let mut d = HandData::new(&m);
        forward_kinematics(&m, &mut d, &[0.0]).unwrap();
        d.tip_poses[0].rotation
    };
    let (rx, ry, rz) = (
        rot(Vector3::x(), a),
        rot(Vector3::y(), b),
        rot(Vector3::z(), c),
    );
    let euler = format!(r#"euler="{a} {b} {c}""#);
    // lower case: moving axes, R = Rx(a) Ry(b) Rz(c); upper case: fixed axes, Rz Ry Rx
    assert!(site(r#"angle="radian""#, &euler).angle_to(&(rx * ry * rz)) < 1e-12);
    assert!(site(r#"angle="radian" eulerseq="XYZ""#, &euler).angle_to(&(rz * ry * rx)) < 1e-12);
    let zyx = rot(Vector3::z(), a) * rot(Vector3::y(), b) * rot(Vector3::x(), c);
    assert!(site(r#"angle="radian" eulerseq="zyx""#, &euler).angle_to(&zyx) < 1e-12);
    // degrees are the default
    let deg = format!(
        r#"euler="{} {} {}""#,
        a.to_degrees(),
        b.to_degrees(),
        c.to_degrees()
    );
    assert!(site("", &deg).angle_to(&(rx * ry * rz)) < 1e-12);
    // quaternions are never in degrees, and are normalised
    let q = UnitQuaternion::from_rotation_matrix(&(rx * ry));
    let quat = format!(
        r#"quat="{} {} {} {}""#,
        2.0 * q.w,
        2.0 * q.i,
        2.0 * q.j,
        2.0 * q.k
    );
    assert!(site("", &quat).angle_to(&(rx * ry)) < 1e-12);
    // xyaxes: the columns; zaxis: the smallest rotation taking z there
    let r = site("", r#"xyaxes="0 1 0 -1 0 0""#);
    assert!(r.angle_to(&rot(Vector3::z(), std::f64::consts::FRAC_PI_2)) < 1e-12);
    let r = site("", r#"zaxis="1 0 0""#);
    assert!(r.angle_to(&rot(Vector3::y(), std::f64::consts::FRAC_PI_2)) < 1e-12);
}

#[test]
fn nested_defaults_childclass_slide_joints_and_two_joints_in_one_body() {
    let xml = r#"<mujoco>
      <compiler angle="radian"/>
      <default>
        <joint axis="1 0 0" range="-1 1"/>
        <default class="finger">
          <joint range="0 1.5"/>
          <default class="side"><joint axis="0 1 0"/></default>
        </default>
        <default class="rail"><joint type="slide" axis="0 0 1" range="0 0.02"/></default>
      </default>
      <worldbody>
        <body name="base">
          <joint name="lift" class="rail"/>
          <body name="f" childclass="finger" pos="0 0 0.1">
            <joint name="abd" class="side"/>
            <joint name="flex"/>
            <body name="f2" pos="0 0 0.05">
              <joint name="dist"/>
              <site name="ftip" pos="0 0 0.03"/>
            </body>
          </body>
          <body name="g" pos="0.02 0 0.1">
            <joint name="plain"/>
          </body>
        </body>
      </worldbody></mujoco>"#;
    let m = mjcf(xml).unwrap();
    assert_eq!(m.joint_names(), ["lift", "abd", "flex", "dist", "plain"]);
    // class side inherits finger's range and overrides the axis; flex takes the childclass
    assert_eq!((m.lower()[1], m.upper()[1]), (0.0, 1.5));
    assert_eq!(m.kinds()[1].axis().into_inner(), Vector3::y());
    assert_eq!(m.kinds()[2].axis().into_inner(), Vector3::x());
    assert_eq!((m.lower()[2], m.upper()[2]), (0.0, 1.5));
    // outside the childclass: main
    assert_eq!((m.lower()[4], m.upper()[4]), (-1.0, 1.0));
    assert!(!m.kinds()[0].is_revolute());
    assert_eq!((m.lower()[0], m.upper()[0]), (0.0, 0.02));
    // tips: the site of the finger end; the other end (plain) has no site: its body
    assert_eq!(m.tip_names(), ["ftip", "g"]);
    // FK against the closed form: lift along z, abd about y then flex about x (same anchor)
    let (lift, abd, flex, dist) = (0.01, 0.2, 0.5, 0.7);
    let mut d = HandData::new(&m);
    forward_kinematics(&m, &mut d, &[lift, abd, flex, dist, 0.3]).unwrap();
    let r1 = rot(Vector3::y(), abd) * rot(Vector3::x(), flex);
    let want = Vector3::new(0.0, 0.0, lift + 0.1)
        + r1 * (Vector3::new(0.0, 0.0, 0.05)
            + rot(Vector3::x(), dist) * Vector3::new(0.0, 0.0, 0.03));
    assert!((d.tip_position(0) - want).norm() < 1e-14);
    // the abd joint is the parent of flex, flex of dist
    assert_eq!(m.parent(2), Some(1));
    assert_eq!(m.parent(3), Some(2));
}

#[test]
fn includes_tendons_and_equalities_become_the_model_and_its_couplings() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("defaults.xml"),
        r#"<mujoco><compiler angle="radian"/><default><joint range="0 1.5"/></default></mujoco>"#,
    )
    .unwrap();
    std::fs::write(
        dir.path().join("finger.xml"),
        r#"<mujoco><worldbody><body name="p"><joint name="J3"/>
           <body name="m" pos="0 0 0.04"><joint name="J2"/>
           <body name="d" pos="0 0 0.025"><joint name="J1"/><site name="tip" pos="0 0 0.02"/>
           </body></body></body>
           <body name="t"><joint name="T1"/><body name="t2"><joint name="T2"/></body></body>
           </worldbody></mujoco>"#,
    )
    .unwrap();
    let main = dir.path().join("hand.xml");
    std::fs::write(
        &main,
        r#"<mujoco model="inc"><include file="defaults.xml"/><include file="finger.xml"/>
           <tendon><fixed name="J0"><joint joint="J2" coef="1"/><joint joint="J1" coef="1"/></fixed>
           <fixed name="other"><joint joint="J3" coef="1"/><joint joint="J1" coef="2"/></fixed></tendon>
           <equality><joint joint1="T2" joint2="T1" polycoef="0.1 0.5 0 0 0"/></equality>
           </mujoco>"#,
    )
    .unwrap();
    let m = load_model(main.to_str().unwrap()).unwrap();
    assert_eq!(m.joint_names(), ["J3", "J2", "J1", "T1", "T2"]);
    assert_eq!(m.upper()[2], 1.5);
    assert_eq!(m.tip_names(), ["tip", "t2"]);
    assert_eq!(
        m.couplings(),
        [
            Coupling::Underactuated {
                distal: 2,
                middle: 1
            },
            Coupling::Mimic {
                follower: 4,
                leader: 3,
                multiplier: 0.5,
                offset: 0.1
            }
        ]
    );
    // named tips: a body plus an offset, a site
    let m = load_mjcf(
        &main,
        &MjcfOptions {
            tips: Some(vec![
                MjcfTip {
                    name: "end".into(),
                    frame: "d".into(),
                    offset: Vector3::new(0.0, 0.0, 0.02),
                },
                MjcfTip {
                    name: "s".into(),
                    frame: "tip".into(),
                    offset: Vector3::zeros(),
                },
            ]),
        },
    )
    .unwrap();
    let mut d = HandData::new(&m);
    forward_kinematics(&m, &mut d, &[0.3, 0.2, 0.1, 0.0, 0.0]).unwrap();
    assert!((d.tip_position(0) - d.tip_position(1)).norm() < 1e-15);
    // a missing include names the file
    std::fs::remove_file(dir.path().join("finger.xml")).unwrap();
    let e = load_mjcf(&main, &MjcfOptions::default()).unwrap_err();
    assert!(
        matches!(&e, ModelError::Io { path, .. } if path.ends_with("finger.xml")),
        "{e}"
    );
}

#[test]
fn malformed_mjcf_files_get_typed_errors_that_name_the_problem() {
    let wrap = |body: &str| {
        format!(
            r#"<mujoco><compiler angle="radian"/><worldbody><body name="b">
            {body}<site name="s"/></body></worldbody></mujoco>"#
        )
    };
    // the one joint `j` and a fixed tendon of `tendon_joint`
    let with_tendon = |tendon_joint: &str| {
        format!(
            "{}<tendon><fixed>{tendon_joint}</fixed></tendon></mujoco>",
            wrap(r#"<joint name="j" range="0 1"/>"#).trim_end_matches("</mujoco>")
        )
    };
    // bad XML
    let e = mjcf("<mujoco><worldbody></mujoco>").unwrap_err();
    assert!(matches!(e, ModelError::Malformed { .. }), "{e}");
    let e = mjcf("<mujoco><worldbody>").unwrap_err();
    assert!(
        matches!(&e, ModelError::Malformed { message, .. } if message.contains("never closed")),
        "{e}"
    );
    let e = mjcf("<robot/>").unwrap_err();
    assert!(e.to_string().contains("<mujoco>"), "{e}");
    let e = mjcf(r#"<mujoco a="1" a="2"/>"#).unwrap_err();
    assert!(matches!(e, ModelError::Malformed { .. }), "{e}");
    // missing attributes, with the line
    let e = mjcf(&wrap(r#"<joint range="0 1"/>"#)).unwrap_err();
    assert!(
        matches!(
            &e,
            ModelError::MissingAttribute {
                attribute: "name",
                line: 2,
                ..
            }
        ),
        "{e}"
    );
    for (xml, missing) in [
        (wrap(r#"<joint name="s1" type="slide"/>"#), "range"),
        ("<mujoco><include/></mujoco>".to_string(), "file"),
        (with_tendon(r#"<joint coef="1"/>"#), "joint"),
    ] {
        let e = mjcf(&xml).unwrap_err();
        assert!(
            matches!(&e, ModelError::MissingAttribute { attribute, .. } if *attribute == missing),
            "{missing}: {e}"
        );
    }
    // unknown and unsupported joint types
    let e = mjcf(&wrap(r#"<joint name="j" type="spherical"/>"#)).unwrap_err();
    assert!(
        matches!(&e, ModelError::BadAttribute { attribute, value, .. } if *attribute == "type" && &**value == "spherical"),
        "{e}"
    );
    let e = mjcf(&wrap(r#"<joint name="j" type="ball"/>"#)).unwrap_err();
    assert!(
        matches!(&e, ModelError::UnsupportedJoint { kind, .. } if kind == "ball"),
        "{e}"
    );
    let e = mjcf(&wrap(r#"<freejoint name="f"/>"#)).unwrap_err();
    assert!(matches!(e, ModelError::UnsupportedJoint { .. }), "{e}");
    // bad numbers: not a number, not finite, wrong count, zero quaternion, two orientations
    for (attrs, needle) in [
        (r#"range="0 x""#, "'x' is not a number"),
        (r#"range="0 nan""#, "not finite"),
        (r#"range="0 inf""#, "not finite"),
        (r#"range="0 1 2""#, "expected 2 numbers, got 3"),
        (r#"axis="1 0""#, "expected 3 numbers, got 2"),
        (r#"range="0 1" limited="maybe""#, "'true' or 'false'"),
    ] {
        let e = mjcf(&wrap(&format!(r#"<joint name="j" {attrs}/>"#))).unwrap_err();
        assert!(
            matches!(&e, ModelError::BadAttribute { reason, .. } if reason.contains(needle)),
            "{attrs}: {e}"
        );
    }
    let e = mjcf(
        r#"<mujoco><worldbody><body name="b" quat="0 0 0 0"><joint name="j" range="0 1"/>
        </body></worldbody></mujoco>"#,
    )
    .unwrap_err();
    assert!(
        matches!(
            &e,
            ModelError::BadAttribute {
                attribute: "quat",
                ..
            }
        ),
        "{e}"
    );
    let e = mjcf(
        r#"<mujoco><worldbody><body name="b" quat="1 0 0 0" euler="0 0 1">
        <joint name="j" range="0 1"/></body></worldbody></mujoco>"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("more than one orientation"), "{e}");
    let e = mjcf(r#"<mujoco><compiler angle="grad"/></mujoco>"#).unwrap_err();
    assert!(matches!(e, ModelError::BadAttribute { .. }), "{e}");
    // unknown names
    let e = mjcf(&wrap(r#"<joint name="j" class="nope" range="0 1"/>"#)).unwrap_err();
    assert!(
        matches!(
            &e,
            ModelError::UnknownName {
                what: "default class",
                ..
            }
        ),
        "{e}"
    );
    let e = mjcf(&with_tendon(r#"<joint joint="zz" coef="1"/>"#)).unwrap_err();
    assert!(e.to_string().contains("zz"), "{e}");
    // a joint with upside-down limits, a zero axis (the builder's checks)
    let e = mjcf(&wrap(r#"<joint name="j" range="1 0"/>"#)).unwrap_err();
    assert!(matches!(e, ModelError::InvalidLimits { .. }), "{e}");
    let e = mjcf(&wrap(r#"<joint name="j" range="0 1" axis="0 0 0"/>"#)).unwrap_err();
    assert!(matches!(e, ModelError::InvalidValue { .. }), "{e}");
    // a joint outside a body
    let e = mjcf(r#"<mujoco><worldbody><joint name="j"/></worldbody></mujoco>"#).unwrap_err();
    assert!(e.to_string().contains("child of a <body>"), "{e}");
    // no joints
    let e = mjcf("<mujoco><worldbody><body name=\"b\"/></worldbody></mujoco>").unwrap_err();
    assert!(matches!(e, ModelError::Empty(_)), "{e}");
    // a bad tip list in the model specification
    let e = load_model("hand.xml#fftip").unwrap_err();
    assert!(matches!(e, ModelError::Malformed { .. }), "{e}");
    let e = load_model("hand.xml#fftip=d@1,2").unwrap_err();
    assert!(e.to_string().contains("3 finite numbers"), "{e}");
    let e = load_model("/nonexistent/hand.xml").unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }), "{e}");
    // the error stays small enough to be wrapped in other errors with a name (clippy's
    // result_large_err limit is 128 bytes)
    assert!(
        std::mem::size_of::<ModelError>() <= 104,
        "{}",
        std::mem::size_of::<ModelError>()
    );
}

#[test]
fn frames_compose_like_bodies_and_pass_their_childclass() {
    let framed = r#"<mujoco><default><default class="c"><joint axis="0 1 0" range="-90 90"/>
        </default></default><worldbody>
        <frame pos="0.01 0 0.1" euler="0 0 90" childclass="c">
          <body name="b" pos="0 0.02 0"><joint name="j"/><site name="s" pos="0 0 0.05"/></body>
        </frame></worldbody></mujoco>"#;
    let plain = r#"<mujoco><worldbody>
        <body name="a" pos="0.01 0 0.1" euler="0 0 90"><body name="b" pos="0 0.02 0">
          <joint name="j" axis="0 1 0" range="-90 90"/><site name="s" pos="0 0 0.05"/>
        </body></body></worldbody></mujoco>"#;
    let (a, b) = (mjcf(framed).unwrap(), mjcf(plain).unwrap());
    assert_eq!((a.lower()[0], a.upper()[0]), (b.lower()[0], b.upper()[0]));
    assert!((a.upper()[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    let (mut da, mut db) = (HandData::new(&a), HandData::new(&b));
    for q in [-0.5, 0.0, 0.8] {
        forward_kinematics(&a, &mut da, &[q]).unwrap();
        forward_kinematics(&b, &mut db, &[q]).unwrap();
        assert!((da.tip_position(0) - db.tip_position(0)).norm() < 1e-15);
        assert!(
            (da.tip_poses[0].rotation.matrix() - db.tip_poses[0].rotation.matrix()).norm() < 1e-15
        );
    }
    // and the body in the frame is where the closed form puts it
    forward_kinematics(&a, &mut da, &[0.0]).unwrap();
    let want = Vector3::new(0.01, 0.0, 0.1)
        + rot(Vector3::z(), std::f64::consts::FRAC_PI_2) * Vector3::new(0.0, 0.02, 0.05);
    assert!((da.tip_position(0) - want).norm() < 1e-15);
}
