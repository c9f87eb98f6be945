//! Joint velocity limits: read from URDF `<limit velocity>` and DH `[velocity]` tables, the
//! official values on the built-in Shadow Hand, a documented default elsewhere, and errors
//! that name the joint.

mod common;

use common::shared_dir;
use dexhand::model::builder::{DEFAULT_PRISMATIC_VELOCITY, DEFAULT_REVOLUTE_VELOCITY};
use dexhand::model::builtin::{shadow_hand, SHADOW_FAST_JOINTS};
use dexhand::model::io::dh::{parse_dh_str, DhTableKind};
use dexhand::model::io::urdf::parse_urdf_str;
use dexhand::model::load_model;
use dexhand::ModelError;
use std::path::Path;

/// A URDF chain `a -> b -> c`: revolute `r` (limit velocity `v`), prismatic `p` (no
/// velocity attribute value: 0), fingertip link `c`.
fn urdf(v: &str) -> String {
    format!(
        r#"<robot name="x"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="r" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="{v}"/></joint>
        <joint name="p" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
        <limit lower="0" upper="0.1" effort="1" velocity="0"/></joint></robot>"#
    )
}

fn load_urdf_text(text: &str) -> Result<dexhand::HandModel, ModelError> {
    parse_urdf_str(text, Path::new("t.urdf"), None)?.build()
}

#[test]
fn urdf_velocity_is_read_and_zero_means_the_default() {
    let m = load_urdf_text(&urdf("3.5")).unwrap();
    assert_eq!(m.velocity_limits(), [3.5, DEFAULT_PRISMATIC_VELOCITY]);
    assert!(m.velocity_limit_given(0));
    assert!(!m.velocity_limit_given(1));
    for bad in ["-1", "1e9", "nan"] {
        let e = load_urdf_text(&urdf(bad)).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("joint 'r' velocity limit"), "{bad}: {text}");
    }
}

#[test]
fn builtin_shadow_hand_carries_the_official_ratings() {
    let m = shadow_hand();
    for (j, name) in m.joint_names().iter().enumerate() {
        let expected = if SHADOW_FAST_JOINTS.contains(&name.as_str()) {
            4.0
        } else {
            2.0
        };
        assert_eq!(m.velocity_limits()[j], expected, "{name}");
        assert!(m.velocity_limit_given(j), "{name}");
    }
    // the thesis's tables model the same hand (their joints in another order)
    let t = load_model("thesis").unwrap();
    for (j, name) in t.joint_names().iter().enumerate() {
        let k = m.joint_index(name).unwrap();
        assert_eq!(t.velocity_limits()[j], m.velocity_limits()[k], "{name}");
    }
}

#[test]
fn official_urdf_matches_the_builtin_ratings() {
    let Some(shared) = shared_dir() else { return };
    let path = shared.join("models/sr_common/sr_hand_c6m2_right.urdf");
    let urdf = load_model(path.to_str().unwrap()).unwrap();
    let builtin = shadow_hand();
    for (j, name) in builtin.joint_names().iter().enumerate() {
        let k = urdf
            .joint_names()
            .iter()
            .position(|n| n.ends_with(name.as_str()))
            .unwrap_or_else(|| panic!("{name} in the official URDF"));
        assert_eq!(
            urdf.velocity_limits()[k],
            builtin.velocity_limits()[j],
            "{name}"
        );
        assert!(urdf.velocity_limit_given(k));
    }
}

/// A one-joint DH table with an optional extra section.
fn dh(extra: &str) -> Result<dexhand::HandModel, ModelError> {
    let text = format!(
        "[official.FF]\njoints = [\"A\"]\nrows = [[10, 0, 0, 0]]\n[limits_official]\nA = [0, 90]\n{extra}"
    );
    parse_dh_str(&text, Path::new("x.toml"), DhTableKind::Official, None)?.build()
}

#[test]
fn dh_velocity_table_and_default() {
    let m = dh("").unwrap();
    assert_eq!(m.velocity_limits(), [DEFAULT_REVOLUTE_VELOCITY]);
    assert!(!m.velocity_limit_given(0));
    let m = dh("[velocity]\nA = 5").unwrap();
    assert_eq!(m.velocity_limits(), [5.0]);
    assert!(m.velocity_limit_given(0));
    let e = dh("[velocity]\nB = 5").unwrap_err().to_string();
    assert!(e.contains("[velocity] B") && e.contains("x.toml"), "{e}");
    let e = dh("[velocity]\nA = \"fast\"").unwrap_err().to_string();
    assert!(
        e.contains("[velocity] A") && e.contains("expected a number"),
        "{e}"
    );
    let e = dh("[velocity]\nA = 0").unwrap_err().to_string();
    assert!(e.contains("joint 'A' velocity limit"), "{e}");
}
