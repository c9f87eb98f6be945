//! Every error of loading a model file names the input once: the loaders attach the file (and,
//! for an MJCF element, its line) to the errors whose own message names no file, and leave
//! alone those that already name one. A model specification with an empty DH chain list says
//! so and names the specification.

use dexhand::model::io::dh::{load_dh_file, DhTableKind};
use dexhand::model::io::mjcf::{load_mjcf, parse_mjcf_str, MjcfOptions};
use dexhand::model::io::urdf::load_urdf;
use dexhand::model::load_model;
use dexhand::ModelError;
use std::error::Error as _;
use std::path::{Path, PathBuf};

/// Writes `text` to a new folder as `name` and returns the folder (kept alive) and the path.
fn file(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(name);
    std::fs::write(&path, text).expect("write");
    (dir, path)
}

/// The message of `e` names `path` exactly once, and `e` repeats no cause: the whole chain
/// of sources is the message.
fn assert_names_once(e: &ModelError, path: &Path) {
    let m = e.to_string();
    let p = path.display().to_string();
    assert_eq!(m.matches(&p).count(), 1, "names {p} not once: {m}");
    assert!(e.source().is_none(), "a cause both shown and exposed: {m}");
}

/// The error of `load_urdf` for a file of the links `a` and `b` and the `joints`, and the
/// file's path (its folder kept alive).
fn urdf_error(joints: &str) -> (ModelError, PathBuf, tempfile::TempDir) {
    let (dir, path) = file(
        "hand.urdf",
        &format!(r#"<robot name="r"><link name="a"/><link name="b"/>{joints}</robot>"#),
    );
    (load_urdf(&path, None).unwrap_err(), path, dir)
}

#[test]
fn urdf_errors_of_the_builder_and_the_link_graph_name_the_file() {
    // no moving joint: the builder's error
    let (e, path, _d) =
        urdf_error(r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>"#);
    assert!(
        matches!(e.without_file(), ModelError::Empty("joint")),
        "{e}"
    );
    assert_names_once(&e, &path);
    assert_eq!(
        e.to_string(),
        format!("{}: the model has no joint", path.display())
    );
    // the link graph: an unknown parent, an unknown child, two roots, a cycle
    let joint = |parent: &str, child: &str, name: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        )
    };
    let cases = [
        (joint("zz", "b", "j"), "parent link"),
        (joint("a", "zz", "j"), "child link"),
        (String::new(), "root"),
        (joint("a", "b", "j") + &joint("b", "a", "k"), "cycle"),
    ];
    for (joints, words) in cases {
        let (e, path, _d) = urdf_error(&joints);
        assert!(e.to_string().contains(words), "{words}: {e}");
        assert!(
            matches!(
                e.without_file(),
                ModelError::UnknownName { .. } | ModelError::NotATree(_)
            ),
            "{e}"
        );
        assert_names_once(&e, &path);
    }
}

#[test]
fn a_urdf_without_links_says_so_and_not_that_it_found_no_root() {
    let (_d, path) = file("empty.urdf", r#"<robot name="r"></robot>"#);
    let e = load_urdf(&path, None).unwrap_err();
    assert!(matches!(e.without_file(), ModelError::Empty("link")), "{e}");
    assert!(!e.to_string().contains("found 0"), "{e}");
    assert_names_once(&e, &path);
}

#[test]
fn an_error_that_names_its_file_is_not_wrapped_again() {
    // a revolute joint without <limit>: the parser's error names the file and line
    let (e, path, _d) = urdf_error(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>"#,
    );
    assert!(matches!(e, ModelError::MissingElement { .. }), "{e}");
    assert_names_once(&e, &path);
    // malformed XML
    let (_d, path) = file("bad.xml", "<mujoco><worldbody></mujoco>");
    let e = load_mjcf(&path, &MjcfOptions::default()).unwrap_err();
    assert!(matches!(e, ModelError::Malformed { .. }), "{e}");
    assert_names_once(&e, &path);
    // wrapping twice changes nothing
    let wrapped = ModelError::Empty("joint").in_file(&path).in_file(&path);
    assert_names_once(&wrapped, &path);
}

#[test]
fn mjcf_errors_of_the_builder_name_the_file() {
    let (_d, path) = file(
        "nojoint.xml",
        r#"<mujoco><worldbody><body name="b"><site name="s"/></body></worldbody></mujoco>"#,
    );
    let e = load_mjcf(&path, &MjcfOptions::default()).unwrap_err();
    assert!(
        matches!(e.without_file(), ModelError::Empty("joint")),
        "{e}"
    );
    assert_names_once(&e, &path);
    // through load_model as well
    let e = load_model(&path.display().to_string()).unwrap_err();
    assert_names_once(&e, &path);
}

#[test]
fn two_top_level_defaults_are_named_with_the_file_and_line_of_the_second() {
    let text = "<mujoco>\n<default><joint range=\"0 1\"/></default>\n\
                <default><joint range=\"0 2\"/></default>\n\
                <worldbody/></mujoco>";
    let e = parse_mjcf_str(text, Path::new("two.xml"), &MjcfOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "two.xml:3: duplicate default class name 'main'"
    );
    assert!(
        matches!(e.without_file(), ModelError::DuplicateName { what: "default class", name } if name == "main"),
        "{e}"
    );
    // from a file: named once, not wrapped again by the loader
    let (_d, path) = file("two.xml", text);
    let e = load_mjcf(&path, &MjcfOptions::default()).unwrap_err();
    assert_names_once(&e, &path);
    assert!(
        e.to_string()
            .ends_with(":3: duplicate default class name 'main'"),
        "{e}"
    );
}

#[test]
fn an_unknown_tendon_or_equality_joint_is_named_with_its_element() {
    let body = r#"<worldbody><body name="b"><joint name="j" range="0 1"/><site name="s"/></body></worldbody>"#;
    let tendon = format!(
        "<mujoco>{body}\n<tendon><fixed name=\"t\">\n<joint joint=\"\" coef=\"1\"/></fixed></tendon></mujoco>"
    );
    let e = parse_mjcf_str(&tendon, Path::new("t.xml"), &MjcfOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "t.xml:3: unknown tendon joint ''");
    let equality = format!(
        "<mujoco>{body}\n<equality><joint joint1=\"j\" joint2=\"nope\"/></equality></mujoco>"
    );
    let e = parse_mjcf_str(&equality, Path::new("t.xml"), &MjcfOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "t.xml:2: unknown equality joint 'nope'");
    // an include's element is named in the included file
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("main.xml"),
        format!("<mujoco>{body}<include file=\"tendons.xml\"/></mujoco>"),
    )
    .unwrap();
    let inc = dir.path().join("tendons.xml");
    std::fs::write(
        &inc,
        "<mujoco>\n<tendon><fixed><joint joint=\"zz\" coef=\"1\"/></fixed></tendon></mujoco>",
    )
    .unwrap();
    let e = load_mjcf(&dir.path().join("main.xml"), &MjcfOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}:2: unknown tendon joint 'zz'", inc.display())
    );
}

const DH: &str = "[limits_official]\nFFJ2 = [0, 1.5]\nFFJ1 = [0, 1.5]\n\n[official.FF]\njoints = [\"FFJ2\", \"FFJ1\"]\nrows = [[45, 0, 0, 0], [25, 0, 0, 0]]\n";

#[test]
fn an_empty_dh_chain_list_is_named_as_such_with_the_specification() {
    let (_d, path) = file("hand.toml", DH);
    for list in ["", " ", "FF,", "FF,,MF", ","] {
        let spec = format!("{}#official:{list}", path.display());
        let e = load_model(&spec).unwrap_err();
        assert!(matches!(e, ModelError::BadSpec { .. }), "{e}");
        let m = e.to_string();
        assert!(m.contains(&format!("'{spec}'")), "{m}");
        assert!(m.contains("empty"), "{m}");
        assert!(!m.contains("unknown chain"), "{m}");
        assert_names_once(&e, &path);
    }
    // a list of known chains loads; an unknown chain is named with the file
    assert_eq!(
        load_model(&format!("{}#official:FF", path.display()))
            .unwrap()
            .dof(),
        2
    );
    let e = load_model(&format!("{}#official:XX", path.display())).unwrap_err();
    assert!(
        matches!(e.without_file(), ModelError::UnknownName { what: "chain", name } if name == "XX"),
        "{e}"
    );
    assert_names_once(&e, &path);
}

#[test]
fn dh_errors_of_merging_and_building_name_the_file() {
    // two chains that place a shared joint differently
    let text = format!(
        "{DH}\n[official.MF]\njoints = [\"FFJ2\", \"FFJ1\"]\nrows = [[45, 1, 0, 0], [25, 0, 0, 0]]\n"
    );
    let (_d, path) = file("shared.toml", &text);
    let e = load_dh_file(&path, DhTableKind::Official, None).unwrap_err();
    assert!(
        matches!(
            e.without_file(),
            ModelError::InconsistentSharedJoint { joint, .. } if joint == "FFJ1"
        ),
        "{e}"
    );
    assert_names_once(&e, &path);
    // a chosen chain that does not exist
    let e = load_dh_file(&path, DhTableKind::Official, Some(&["XX".to_string()])).unwrap_err();
    assert_names_once(&e, &path);
}

/// A model whose fingertip can lie beyond the IK's target bound is refused: every tip
/// position of an accepted model is a valid target.
#[test]
fn a_tip_that_can_reach_beyond_the_target_bound_is_refused() {
    let text = DH.replace(
        "[[45, 0, 0, 0], [25, 0, 0, 0]]",
        "[[600000, 0, 0, 0], [500000, 0, 0, 0]]",
    );
    let (_d, path) = file("far.toml", &text);
    let e = load_dh_file(&path, DhTableKind::Official, None).unwrap_err();
    assert!(
        matches!(e.without_file(), ModelError::ValueOutOfBounds { context, .. } if context.contains("fftip")),
        "{e}"
    );
    assert_names_once(&e, &path);
    let near = DH.replace(
        "[[45, 0, 0, 0], [25, 0, 0, 0]]",
        "[[400000, 0, 0, 0], [500000, 0, 0, 0]]",
    );
    let (_d, path) = file("near.toml", &near);
    assert!(load_dh_file(&path, DhTableKind::Official, None).is_ok());
}
