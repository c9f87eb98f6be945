//! Model sources and their error paths: DH tables (built-in and file), the thesis tables,
//! URDF, and every kind of bad input.

mod common;

use common::shared_dir;
use dexhand::kinematics::{forward_kinematics, parse_configuration};
use dexhand::model::builtin::{
    shadow_hand, thesis_rows, thesis_table, ThesisColumn, THESIS_MISPRINTS,
};
use dexhand::model::io::dh::{load_dh_file, parse_dh_str, DhTableKind};
use dexhand::model::io::urdf::parse_urdf_str;
use dexhand::model::load_model;
use dexhand::{HandData, HandModel, InputError, ModelError};
use std::path::Path;

#[test]
fn thesis_tables_load_with_lower_upper_limits() {
    let m = load_model("thesis").unwrap();
    assert_eq!(m.dof(), 24);
    assert_eq!(m.n_tips(), 5);
    for (i, name) in m.joint_names().iter().enumerate() {
        assert!(m.lower()[i] <= m.upper()[i], "{name}");
    }
    // Appendix A prints "10 -30" for the wrist: [-30, 10] deg
    let w = m.joint_index("WRJ2").unwrap();
    assert!((m.lower()[w] - (-30f64).to_radians()).abs() < 1e-12);
    assert!((m.upper()[w] - 10f64.to_radians()).abs() < 1e-12);
    let th1 = m.joint_index("THJ1").unwrap();
    assert!((m.lower()[th1] - (-90f64).to_radians()).abs() < 1e-12);
    // the index finger with the wrist, printed and interpreted
    for name in ["thesis-ff", "thesis-printed-ff"] {
        let ff = load_model(name).unwrap();
        assert_eq!(ff.dof(), 6);
        assert_eq!(ff.tip_names(), ["fftip"]);
    }
}

#[test]
fn thesis_printed_whole_hand_is_refused_with_the_reason() {
    // printed as is, LF and TH disagree with FF about the wrist (docs/DESIGN.md section 1)
    let err = thesis_table(false, &["FF", "MF", "RF", "LF", "TH"])
        .build()
        .unwrap_err();
    match err {
        ModelError::InconsistentSharedJoint {
            joint,
            first,
            second,
            ..
        } => {
            assert_eq!(joint, "WRJ1");
            assert_eq!(first, "FF");
            assert_eq!(second, "LF");
        }
        e => panic!("unexpected error {e}"),
    }
    // each printed chain alone loads
    for c in ["FF", "MF", "RF", "LF", "TH"] {
        thesis_table(false, &[c]).build().unwrap();
    }
}

const THESIS_CHAINS: [&str; 5] = ["FF", "MF", "RF", "LF", "TH"];

#[test]
fn thesis_interpreted_is_the_print_except_at_the_listed_misprints() {
    let mut differences = 0;
    for chain in THESIS_CHAINS {
        let printed = thesis_rows(false, chain).unwrap();
        let interpreted = thesis_rows(true, chain).unwrap();
        assert_eq!(printed.len(), interpreted.len(), "{chain}");
        for (p, i) in printed.iter().zip(&interpreted) {
            assert_eq!(p.number, i.number, "{chain}");
            for column in ThesisColumn::ALL {
                let fixes: Vec<_> = THESIS_MISPRINTS
                    .iter()
                    .filter(|f| f.chain == chain && f.row == p.number && f.column == column)
                    .collect();
                assert!(
                    fixes.len() <= 1,
                    "{chain} row {} {column:?} fixed twice",
                    p.number
                );
                match fixes.first() {
                    None => assert_eq!(p.get(column), i.get(column), "{chain} {}", p.number),
                    Some(fix) => {
                        assert_eq!(p.get(column), fix.printed, "{fix:?}");
                        assert_eq!(i.get(column), fix.repaired, "{fix:?}");
                        assert_ne!(fix.printed, fix.repaired, "{fix:?}");
                        assert!(!fix.why.is_empty());
                        differences += 1;
                    }
                }
            }
        }
    }
    // every listed misprint names a cell of the print (none is silently skipped)
    assert_eq!(differences, THESIS_MISPRINTS.len());
    assert!(thesis_rows(true, "XX").is_none());
    assert!(thesis_table(true, &["XX"]).chains.is_empty());
}

/// A configuration inside the limits that moves every joint (the one the snapshot below was
/// recorded at).
fn spread_configuration(m: &dexhand::HandModel) -> Vec<f64> {
    (0..m.dof())
        .map(|i| {
            let f = 0.25 + 0.5 * ((i * 7 % 11) as f64 / 10.0);
            m.lower()[i] + (m.upper()[i] - m.lower()[i]) * f
        })
        .collect()
}

#[test]
fn thesis_fingertips_match_the_snapshot_of_the_two_copy_tables() {
    // recorded from the built-in thesis tables when the printed and the interpreted table were
    // two full copies, before the interpreted one was derived from the misprint list
    // (interpreted, chains, fingertip positions in m)
    type Snapshot = (bool, &'static [&'static str], &'static [[f64; 3]]);
    let cases: [Snapshot; 4] = [
        (
            true,
            &THESIS_CHAINS,
            &[
                [
                    0.0029704916487099326,
                    -0.09044857435126381,
                    0.30420006828324664,
                ],
                [
                    -0.031212122862662662,
                    -0.08765097928626368,
                    0.3463118942389295,
                ],
                [
                    -0.0611236890766822,
                    -0.07469210851205131,
                    0.34289019912976526,
                ],
                [
                    -0.033165040158051884,
                    -0.08700323322406661,
                    0.2973697414619225,
                ],
                [
                    0.02280463049728568,
                    -0.07552739225837839,
                    0.3489496447738165,
                ],
            ],
        ),
        (
            false,
            &["FF"],
            &[[
                -0.06089137463976598,
                0.07044857435126382,
                0.2809562498495532,
            ]],
        ),
        (
            false,
            &["LF"],
            &[[
                -0.09246830462455176,
                0.0459153385455439,
                0.27852054847730934,
            ]],
        ),
        (
            false,
            &["TH"],
            &[[
                -0.0008518026911530701,
                -0.07347343730865055,
                0.22334207853842186,
            ]],
        ),
    ];
    for (interpreted, chains, tips) in cases {
        let m = thesis_table(interpreted, chains).build().unwrap();
        let mut data = HandData::new(&m);
        forward_kinematics(&m, &mut data, &spread_configuration(&m)).unwrap();
        assert_eq!(m.n_tips(), tips.len());
        for (t, expected) in tips.iter().enumerate() {
            let p = data.tip_position(t);
            for k in 0..3 {
                assert!(
                    (p[k] - expected[k]).abs() < 1e-12,
                    "{chains:?} interpreted={interpreted} tip {t}: {p:?}"
                );
            }
        }
    }
    // the built-in names are these tables
    for (name, interpreted, chains) in [
        ("thesis", true, &THESIS_CHAINS[..]),
        ("thesis-ff", true, &["FF"][..]),
        ("thesis-printed-ff", false, &["FF"][..]),
    ] {
        let a = load_model(name).unwrap();
        let b = thesis_table(interpreted, chains).build().unwrap();
        assert_eq!(a.joint_names(), b.joint_names(), "{name}");
        let q = spread_configuration(&a);
        let (mut da, mut db) = (HandData::new(&a), HandData::new(&b));
        forward_kinematics(&a, &mut da, &q).unwrap();
        forward_kinematics(&b, &mut db, &q).unwrap();
        for t in 0..a.n_tips() {
            assert_eq!(da.tip_position(t), db.tip_position(t), "{name}");
        }
    }
}

#[test]
fn each_thesis_repair_does_what_its_reason_says() {
    // joint axis (z of its frame) and origin at q = 0, in the forearm frame, mm
    let frames = |interpreted: bool, chain: &str| {
        let m = thesis_table(interpreted, &[chain]).build().unwrap();
        let mut data = HandData::new(&m);
        forward_kinematics(&m, &mut data, &vec![0.0; m.dof()]).unwrap();
        let joints: Vec<_> = (0..m.dof())
            .map(|i| {
                let x = data.joint_poses[i];
                let axis = x.rotation.matrix().column(2).into_owned();
                (m.joint_names()[i].clone(), axis, x.translation.vector * 1e3)
            })
            .collect();
        (joints, data.tip_position(0) * 1e3)
    };
    let find = |joints: &[(String, nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)], n: &str| {
        let (_, axis, origin) = joints.iter().find(|j| j.0 == n).unwrap();
        (*axis, *origin)
    };
    let parallel = |a: nalgebra::Vector3<f64>, b: nalgebra::Vector3<f64>| a.cross(&b).norm() < 1e-9;
    // the palm faces -y, the little finger is on the -x side, fingers point +z
    // wrist twist: printed, the index finger is mirrored onto the little finger's side
    let (_, printed_tip) = frames(false, "FF");
    let (_, tip) = frames(true, "FF");
    assert!((printed_tip.x + 33.0).abs() < 1e-9 && (tip.x - 33.0).abs() < 1e-9);
    // LFJ5 twist: printed, LFJ3 is not a flexion axis like FFJ3 (+x)
    let (printed, _) = frames(false, "LF");
    let (repaired, _) = frames(true, "LF");
    let x = nalgebra::Vector3::x();
    assert!(!parallel(find(&printed, "LFJ3").0, x));
    assert!(parallel(find(&repaired, "LFJ3").0, x));
    // thumb base: printed on the back of the hand (y > -10 mm, the wrist axes), repaired on
    // the palm side; the THJ5 axis is the same
    let (printed, _) = frames(false, "TH");
    let (repaired, _) = frames(true, "TH");
    let (p5, r5) = (find(&printed, "THJ5"), find(&repaired, "THJ5"));
    assert!((p5.1.y - (-1.5)).abs() < 1e-9 && (r5.1.y - (-18.5)).abs() < 1e-9);
    assert!((p5.0 - r5.0).norm() < 1e-12);
    // THJ4 offset: printed, the phalanx after THJ4 (joint 3 of WRJ2, WRJ1, THJ5, THJ4, row 22,
    // row 23, THJ1) runs back towards the wrist (-z)
    let next = |joints: &[(String, _, nalgebra::Vector3<f64>)]| joints[4].2.z - joints[3].2.z;
    assert!(next(&printed) < 0.0 && next(&repaired) > 0.0);
    // thumb middle: the joint parallel to THJ1 is THJ2, the one parallel to THJ4 is THJ3
    assert!(parallel(
        find(&repaired, "THJ2").0,
        find(&repaired, "THJ1").0
    ));
    assert!(parallel(
        find(&repaired, "THJ3").0,
        find(&repaired, "THJ4").0
    ));
    assert_eq!(find(&repaired, "THJ2").1, find(&repaired, "THJ3").1);
}

/// Asserts that the five fingertips of `a` and `b` agree within 1e-12 m at a random
/// configuration (of `b`, from `seed`).
fn assert_same_tips(a: &HandModel, b: &HandModel, seed: u64) {
    let q = common::Rng(seed).configuration(b);
    let (mut da, mut db) = (HandData::new(a), HandData::new(b));
    forward_kinematics(a, &mut da, &q).unwrap();
    forward_kinematics(b, &mut db, &q).unwrap();
    for t in 0..5 {
        assert!((da.tip_position(t) - db.tip_position(t)).norm() < 1e-12);
    }
}

#[test]
fn shared_dh_file_official_equals_builtin() {
    let Some(shared) = shared_dir() else { return };
    let path = shared.join("models/shadow_hand_dh.toml");
    let file = load_dh_file(&path, DhTableKind::Official, None).unwrap();
    let builtin = shadow_hand();
    assert_eq!(file.joint_names(), builtin.joint_names());
    assert_eq!(file.tip_names(), builtin.tip_names());
    // the file rounds limits to 1e-9 rad; the built-in table has the URDF's whole degrees
    for (a, b) in file
        .lower()
        .iter()
        .zip(builtin.lower())
        .chain(file.upper().iter().zip(builtin.upper()))
    {
        assert!((a - b).abs() < 1e-9);
    }
    assert_same_tips(&file, &builtin, 11);
    // the thesis tables of the file equal the built-in thesis tables
    let interp = load_model(&format!("{}#interpreted", path.display())).unwrap();
    let builtin_t = load_model("thesis").unwrap();
    assert_same_tips(&interp, &builtin_t, 5);
    let printed_ff = load_model(&format!("{}#printed:FF", path.display())).unwrap();
    assert_eq!(printed_ff.dof(), 6);
    assert!(matches!(
        load_model(&format!("{}#printed", path.display()))
            .unwrap_err()
            .without_file(),
        ModelError::InconsistentSharedJoint { .. }
    ));
    assert!(matches!(
        load_model(&format!("{}#official:XX", path.display()))
            .unwrap_err()
            .without_file(),
        ModelError::UnknownName { what: "chain", .. }
    ));
    assert!(matches!(
        load_model(&format!("{}#nonsense", path.display())),
        Err(ModelError::UnknownName { .. })
    ));
}

#[test]
fn shared_urdf_loads_with_fingertips_and_no_extra_leaves() {
    let Some(shared) = shared_dir() else { return };
    let m = load_model(
        shared
            .join("models/sr_common/sr_hand_e3m5_right.urdf")
            .to_str()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(
        m.tip_names(),
        ["rh_fftip", "rh_mftip", "rh_rftip", "rh_lftip", "rh_thtip"]
    );
    assert_eq!(m.joint_names()[0], "rh_WRJ2");
    assert_eq!(m.joint_index("FFJ3"), m.joint_index("rh_FFJ3"));
}

#[test]
fn unreadable_and_unknown_model_files() {
    let e = load_model("/nonexistent/hand.urdf").unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/hand.urdf"));
    let e = load_model("hand.obj").unwrap_err();
    assert!(matches!(e, ModelError::UnknownFormat { .. }));
    assert!(e.to_string().contains("shadow"));
}

fn urdf(s: &str) -> Result<dexhand::HandModel, ModelError> {
    parse_urdf_str(s, Path::new("t.urdf"), None)?.build()
}

#[test]
fn malformed_urdf_is_a_clear_error() {
    assert!(matches!(
        urdf("<robot name='x'><link name="),
        Err(ModelError::Malformed { .. })
    ));
    assert!(matches!(
        urdf("not xml at all"),
        Err(ModelError::Malformed { .. })
    ));
    // a joint naming a link that does not exist
    let e = urdf(
        r#"<robot name="x"><link name="a"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="zz"/>
        <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("zz"), "{e}");
    // two roots
    let e = urdf(r#"<robot name="x"><link name="a"/><link name="b"/></robot>"#).unwrap_err();
    assert!(matches!(e, ModelError::NotATree(_)));
    // unsupported joint type
    let e = urdf(
        r#"<robot name="x"><link name="a"/><link name="b"/>
        <joint name="f" type="floating"><parent link="a"/><child link="b"/></joint></robot>"#,
    )
    .unwrap_err();
    assert!(matches!(e, ModelError::UnsupportedJoint { .. }), "{e}");
    // one revolute joint `a -> b` with the axis `xyz` and the limits `lower`, `upper`
    let revolute = |xyz: &str, lower: f64, upper: f64| {
        format!(
            r#"<robot name="x"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="{xyz}"/>
        <limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    // limits upside down
    let e = urdf(&revolute("0 0 1", 1.0, -1.0)).unwrap_err();
    assert!(matches!(e, ModelError::InvalidLimits { .. }), "{e}");
    // zero axis
    let e = urdf(&revolute("0 0 0", -1.0, 1.0)).unwrap_err();
    assert!(matches!(e, ModelError::InvalidValue { .. }), "{e}");
    // a joint with no fingertip after it
    let e = urdf(r#"<robot name="x"><link name="a"/></robot>"#).unwrap_err();
    assert!(matches!(e, ModelError::Empty(_)), "{e}");
    // an unknown tip link
    let e = parse_urdf_str(
        r#"<robot name="x"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
        Path::new("t.urdf"),
        Some(&["nope".to_string()]),
    )
    .unwrap_err();
    assert!(e.to_string().contains("nope"));
}

#[test]
fn malformed_dh_text_names_the_key() {
    let bad = |t: &str| parse_dh_str(t, Path::new("x.toml"), DhTableKind::Official, None);
    assert!(matches!(
        bad("[[[ not toml"),
        Err(ModelError::Malformed { .. })
    ));
    let e =
        bad("[official.FF]\njoints = [\"A\"]\nrows = [[1, 2, 3]]\n[limits_official]\nA = [0, 1]")
            .unwrap_err();
    assert!(e.to_string().contains("rows[0]"), "{e}");
    let e = bad("[official.FF]\njoints = [\"A\"]\nrows = [[1, 2, 3, 0]]").unwrap_err();
    assert!(e.to_string().contains("limits_official"), "{e}");
    let e = bad("[frame0]\nbase_in_forearm = [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n[official.FF]\njoints=[]\nrows=[]")
        .unwrap_err();
    assert!(e.to_string().contains("rotation"), "{e}");
}

#[test]
fn configuration_errors_name_the_joint_and_value() {
    let m = shadow_hand();
    let e = parse_configuration(&m, "FFJ9=0.1").unwrap_err();
    assert!(matches!(&e, InputError::UnknownJoint { name, .. } if name == "FFJ9"));
    let e = parse_configuration(&m, "0.1,0.2").unwrap_err();
    assert_eq!(
        e,
        InputError::WrongLength {
            what: "joint configuration",
            expected: 24,
            got: 2
        }
    );
    let e = parse_configuration(&m, "FFJ3=nan").unwrap_err();
    assert!(matches!(&e, InputError::NotFinite { name, .. } if name == "FFJ3"));
    let e = parse_configuration(&m, "FFJ3=inf").unwrap_err();
    assert!(matches!(e, InputError::NotFinite { .. }));
    let e = parse_configuration(&m, "FFJ3=abc").unwrap_err();
    assert!(e.to_string().contains("abc"));
    let e = parse_configuration(&m, "FFJ3=0.1,FFJ3=0.2").unwrap_err();
    assert!(matches!(e, InputError::Repeated(_)));
    let q = parse_configuration(&m, "FFJ3=0.5, THJ1=-0.2").unwrap();
    assert_eq!(q[3], 0.5);
    assert_eq!(q[23], -0.2);
    assert_eq!(q.iter().filter(|v| **v != 0.0).count(), 2);
    let mut data = HandData::new(&m);
    let mut bad = vec![0.0; 24];
    bad[7] = f64::NAN;
    let e = forward_kinematics(&m, &mut data, &bad).unwrap_err();
    assert!(matches!(&e, InputError::NotFinite { name, .. } if name == "MFJ3"));
    assert!(forward_kinematics(&m, &mut data, &[0.0; 3]).is_err());
}

#[test]
fn builder_rejects_bad_trees() {
    use dexhand::model::{HandBuilder, JointSpec, TipSpec};
    use nalgebra::{IsometryMatrix3, Vector3};
    let j = |name: &str, parent: Option<&str>| JointSpec {
        name: name.into(),
        parent: parent.map(Into::into),
        placement: IsometryMatrix3::identity(),
        revolute: true,
        axis: Vector3::z(),
        lower: -1.0,
        upper: 1.0,
    };
    let tip = TipSpec {
        name: "t".into(),
        parent: Some("a".into()),
        offset: IsometryMatrix3::identity(),
    };
    // parent after child
    let e = HandBuilder::new("x")
        .joint(j("b", Some("a")))
        .joint(j("a", None))
        .tip(tip.clone())
        .build();
    assert!(matches!(e, Err(ModelError::UnknownName { .. })));
    // duplicate joint
    let e = HandBuilder::new("x")
        .joint(j("a", None))
        .joint(j("a", None))
        .tip(tip.clone())
        .build();
    assert!(matches!(e, Err(ModelError::DuplicateName { .. })));
    // no tip
    assert!(matches!(
        HandBuilder::new("x").joint(j("a", None)).build(),
        Err(ModelError::Empty(_))
    ));
    // coupling to itself / unknown
    let e = HandBuilder::new("x")
        .joint(j("a", None))
        .tip(tip.clone())
        .underactuated("a", "a")
        .build();
    assert!(matches!(e, Err(ModelError::InvalidCoupling(_))));
    let e = HandBuilder::new("x")
        .joint(j("a", None))
        .tip(tip.clone())
        .mimic("a", "q", 1.0, 0.0)
        .build();
    assert!(matches!(e, Err(ModelError::UnknownName { .. })));
    // NaN in a placement
    let mut bad = j("a", None);
    bad.placement.translation.vector.x = f64::NAN;
    assert!(matches!(
        HandBuilder::new("x").joint(bad).tip(tip).build(),
        Err(ModelError::InvalidValue { .. })
    ));
}
