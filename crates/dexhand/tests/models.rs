//! Model sources and their error paths: DH tables (built-in and file), the thesis tables,
//! URDF, and every kind of bad input.

mod common;

use common::shared_dir;
use dexhand::kinematics::{forward_kinematics, parse_configuration};
use dexhand::model::builtin::{shadow_hand, thesis_table};
use dexhand::model::io::dh::{load_dh_file, parse_dh_str, DhTableKind};
use dexhand::model::io::urdf::parse_urdf_str;
use dexhand::model::load_model;
use dexhand::{HandData, InputError, ModelError};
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
    // printed as is, LF and TH disagree with FF about the wrist (DESIGN.md section 1)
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
    let q = common::Rng(11).configuration(&builtin);
    let (mut a, mut b) = (HandData::new(&file), HandData::new(&builtin));
    forward_kinematics(&file, &mut a, &q).unwrap();
    forward_kinematics(&builtin, &mut b, &q).unwrap();
    for t in 0..5 {
        assert!((a.tip_position(t) - b.tip_position(t)).norm() < 1e-12);
    }
    // the thesis tables of the file equal the built-in thesis tables
    let interp = load_model(&format!("{}#interpreted", path.display())).unwrap();
    let builtin_t = load_model("thesis").unwrap();
    let q = common::Rng(5).configuration(&builtin_t);
    let (mut a, mut b) = (HandData::new(&interp), HandData::new(&builtin_t));
    forward_kinematics(&interp, &mut a, &q).unwrap();
    forward_kinematics(&builtin_t, &mut b, &q).unwrap();
    for t in 0..5 {
        assert!((a.tip_position(t) - b.tip_position(t)).norm() < 1e-12);
    }
    let printed_ff = load_model(&format!("{}#printed:FF", path.display())).unwrap();
    assert_eq!(printed_ff.dof(), 6);
    assert!(matches!(
        load_model(&format!("{}#printed", path.display())),
        Err(ModelError::InconsistentSharedJoint { .. })
    ));
    assert!(matches!(
        load_model(&format!("{}#official:XX", path.display())),
        Err(ModelError::UnknownName { what: "chain", .. })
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
    // limits upside down
    let e = urdf(
        r#"<robot name="x"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="1" upper="-1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap_err();
    assert!(matches!(e, ModelError::InvalidLimits { .. }), "{e}");
    // zero axis
    let e = urdf(
        r#"<robot name="x"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap_err();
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
