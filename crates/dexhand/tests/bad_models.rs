//! Hostile model files: every loader answers any input with a model or a typed error naming
//! the input, in bounded time and memory, never with a stack overflow, a panic, a hang, or a
//! non-finite number. Large inputs are generated here; deep ones are loaded on a thread with a
//! 2 MiB stack (Rust's default for spawned threads) to show that nothing recurses per level.

mod common;

use common::Rng;
use dexhand::kinematics::forward_kinematics;
use dexhand::model::io::dh::{parse_dh_str, DhTableKind};
use dexhand::model::io::mjcf::{load_mjcf, parse_mjcf_str, MjcfOptions};
use dexhand::model::io::urdf::{load_urdf, parse_urdf_str};
use dexhand::model::io::{
    MAX_FILE_BYTES, MAX_INCLUDES, MAX_INCLUDE_DEPTH, MAX_JOINTS, MAX_TIP_JOINT_PAIRS,
    MAX_URDF_DEPTH, MAX_XML_ELEMENTS,
};
use dexhand::model::{load_model, HandBuilder, JointSpec, TipSpec};
use dexhand::{HandData, HandModel, ModelError};
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};
use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

/// Runs `f` on a new thread with a 2 MiB stack and returns its result (a stack overflow
/// would abort the whole test binary).
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("no panic")
}

/// The fastest of three runs of `f`, with its result.
fn fastest<T>(f: impl Fn() -> T) -> (T, Duration) {
    let mut best = Duration::MAX;
    let mut out = None;
    for _ in 0..3 {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed());
        out = Some(r);
    }
    (out.expect("ran"), best)
}

fn urdf(text: &str) -> Result<HandModel, ModelError> {
    parse_urdf_str(text, Path::new("t.urdf"), None)?.build()
}

fn mjcf(text: &str) -> Result<HandModel, ModelError> {
    parse_mjcf_str(text, Path::new("t.xml"), &MjcfOptions::default())?.build()
}

/// A URDF serial chain of `n` revolute joints, each `step` m above the previous.
fn urdf_chain(n: usize, step: f64) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        writeln!(
            s,
            "<link name=\"l{i}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 {step}\"/><axis xyz=\"0 1 0\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
            i - 1
        )
        .unwrap();
    }
    s.push_str("</robot>\n");
    s
}

/// An MJCF chain of `n` nested bodies, each with one hinge.
fn mjcf_chain(n: usize) -> String {
    let mut s = String::from("<mujoco><worldbody>\n");
    for i in 1..=n {
        writeln!(
            s,
            "<body name=\"b{i}\" pos=\"0 0 0.01\"><joint name=\"j{i}\" axis=\"0 1 0\" range=\"-45 45\"/>"
        )
        .unwrap();
    }
    for _ in 0..n {
        s.push_str("</body>");
    }
    s.push_str("\n</worldbody></mujoco>\n");
    s
}

/// `inner` wrapped in `depth` nested `<tag>` elements.
fn nested(tag: &str, depth: usize, inner: &str) -> String {
    format!(
        "{}{inner}{}",
        format!("<{tag}>").repeat(depth),
        format!("</{tag}>").repeat(depth)
    )
}

fn limit_what(e: &ModelError) -> Option<(&'static str, u64, u64)> {
    match e {
        ModelError::LimitExceeded {
            what, value, limit, ..
        } => Some((what, *value, *limit)),
        _ => None,
    }
}

#[test]
fn ten_thousand_nested_mjcf_bodies_load_as_one_chain_on_a_small_stack() {
    let (model, fk_finite) = on_small_stack(|| {
        let model = mjcf(&mjcf_chain(10_000)).expect("a deep chain is a valid model");
        let mut data = HandData::new(&model);
        let q = vec![0.1; model.dof()];
        forward_kinematics(&model, &mut data, &q).unwrap();
        let finite = data.tip_position(0).iter().all(|x| x.is_finite());
        (model, finite)
    });
    assert_eq!(model.dof(), 10_000);
    assert_eq!(model.tip_names(), ["b10000"]);
    assert_eq!(model.parent(9_999), Some(9_998));
    assert_eq!(model.support(0).len(), 10_000);
    assert!(fk_finite);
    // deep nesting of anything else is built and dropped without recursion too
    let e = on_small_stack(|| {
        mjcf(&format!(
            "<mujoco>{}<worldbody>{}</worldbody></mujoco>",
            nested("custom", 100_000, ""),
            nested("frame", 50_000, "<body name=\"b\"/>")
        ))
        .unwrap_err()
    });
    assert!(matches!(e, ModelError::Empty("joint")), "{e}");
}

#[test]
fn twenty_thousand_nested_urdf_elements_are_refused_before_urdf_rs_parses_them() {
    let text = format!(
        "<robot name=\"r\"><link name=\"a\">{}</link></robot>",
        nested("unknown", 20_000, "")
    );
    let e = on_small_stack(move || urdf(&text).unwrap_err());
    assert_eq!(
        limit_what(&e),
        Some((
            "XML nesting depth",
            MAX_URDF_DEPTH as u64 + 1,
            MAX_URDF_DEPTH as u64
        )),
        "{e}"
    );
    assert!(e.to_string().contains("t.urdf"), "{e}");
    // at the cap, urdf-rs parses the file on the same small stack
    let at_cap = format!(
        "<robot name=\"r\"><link name=\"a\">{}</link><link name=\"b\"/>\
         <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>",
        nested("unknown", MAX_URDF_DEPTH - 2, "")
    );
    let model = on_small_stack(move || urdf(&at_cap)).expect("nesting at the cap loads");
    assert_eq!(model.dof(), 1);
}

#[test]
fn urdf_and_mjcf_chains_load_in_linear_time() {
    let texts: Vec<String> = [10_000, 20_000].map(|n| urdf_chain(n, 0.001)).into();
    let (m10, t10) = fastest(|| urdf(&texts[0]).unwrap());
    let (m20, t20) = fastest(|| urdf(&texts[1]).unwrap());
    eprintln!("URDF chain: 10,000 joints in {t10:?}, 20,000 in {t20:?}");
    assert_eq!((m10.dof(), m20.dof()), (10_000, 20_000));
    assert_eq!(m20.support(0).len(), 20_000);
    // linear: twice the joints, about twice the time (quadratic would be four times)
    assert!(
        t20 < t10 * 3 + Duration::from_millis(100),
        "20,000 joints took {t20:?}, 10,000 took {t10:?}"
    );
    let texts: Vec<String> = [10_000, 20_000].map(mjcf_chain).into();
    let (_, t10) = fastest(|| mjcf(&texts[0]).unwrap());
    let (_, t20) = fastest(|| mjcf(&texts[1]).unwrap());
    eprintln!("MJCF chain: 10,000 joints in {t10:?}, 20,000 in {t20:?}");
    assert!(
        t20 < t10 * 3 + Duration::from_millis(100),
        "20,000 joints took {t20:?}, 10,000 took {t10:?}"
    );
}

#[test]
fn a_chain_over_the_joint_cap_is_a_named_error_quickly() {
    let text = urdf_chain(MAX_JOINTS + 1, 0.001);
    let start = Instant::now();
    let e = urdf(&text).unwrap_err();
    // the streaming pre-scan refuses it before urdf-rs parses anything
    let refused_in = start.elapsed();
    eprintln!(
        "URDF chain of {} joints refused in {refused_in:?}",
        MAX_JOINTS + 1
    );
    assert!(refused_in < Duration::from_secs(20), "{refused_in:?}");
    assert_eq!(
        limit_what(&e),
        Some((
            "number of <joint> elements",
            MAX_JOINTS as u64 + 1,
            MAX_JOINTS as u64
        )),
        "{e}"
    );
    // the builder holds the same cap for every source
    let joint = |i: usize| JointSpec {
        name: format!("j{i}"),
        parent: i.checked_sub(1).map(|p| format!("j{p}")),
        placement: IsometryMatrix3::identity(),
        revolute: true,
        axis: Vector3::z(),
        lower: -1.0,
        upper: 1.0,
    };
    let tip = |name: String, parent: usize| TipSpec {
        name,
        parent: Some(format!("j{parent}")),
        offset: IsometryMatrix3::identity(),
    };
    let mut b = HandBuilder::new("big");
    for i in 0..=MAX_JOINTS {
        b = b.joint(joint(i));
    }
    let e = b.tip(tip("t".into(), 0)).build().unwrap_err();
    assert!(
        matches!(e, ModelError::ModelTooLarge { what: "joint count", value, .. } if value == MAX_JOINTS as u64 + 1),
        "{e}"
    );
    // the MJCF bodies too
    let e = on_small_stack(|| mjcf(&mjcf_chain(MAX_JOINTS + 1)).unwrap_err());
    assert!(matches!(e, ModelError::ModelTooLarge { .. }), "{e}");
    // fingertips x joints (the stacked Jacobian's size) is capped, not the joints alone
    let n = 2_000;
    let mut b = HandBuilder::new("broom");
    for i in 0..n {
        b = b.joint(joint(i));
    }
    for t in 0..=MAX_TIP_JOINT_PAIRS / n {
        b = b.tip(tip(format!("t{t}"), n - 1));
    }
    let e = b.build().unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::ModelTooLarge {
                what: "fingertip x joint count",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn more_xml_elements_than_the_cap_are_refused() {
    // the root and MAX_XML_ELEMENTS children: one too many
    let many = "<a/>".repeat(MAX_XML_ELEMENTS);
    let expected = Some((
        "number of XML elements",
        MAX_XML_ELEMENTS as u64 + 1,
        MAX_XML_ELEMENTS as u64,
    ));
    let e = mjcf(&format!("<mujoco>{many}</mujoco>")).unwrap_err();
    assert_eq!(limit_what(&e), expected, "{e}");
    let e = urdf(&format!("<robot name=\"r\">{many}</robot>")).unwrap_err();
    assert_eq!(limit_what(&e), expected, "{e}");
    // the MJCF count runs over the includes
    let half = "<a/>".repeat(MAX_XML_ELEMENTS / 2);
    let dir = files(&[
        (
            "main.xml".into(),
            format!("<mujoco>{half}<include file=\"more.xml\"/></mujoco>"),
        ),
        ("more.xml".into(), format!("<mujoco>{half}</mujoco>")),
    ]);
    let e = load_mjcf(&dir.path().join("main.xml"), &MjcfOptions::default()).unwrap_err();
    assert_eq!(limit_what(&e), expected, "{e}");
    assert!(e.to_string().contains("more.xml"), "{e}");
}

#[test]
fn ancestor_and_support_relations_match_the_parent_walk_on_any_tree() {
    let mut rng = Rng(7);
    for case in 0..30 {
        let n = 1 + case * 7;
        // parents in any topological order (not a preorder): a root or any earlier joint
        let parents: Vec<Option<usize>> = (0..n)
            .map(|i| {
                let r = rng.next_u64() as usize % (i + 1);
                (r < i).then_some(r)
            })
            .collect();
        let mut b = HandBuilder::new("tree");
        for (i, p) in parents.iter().enumerate() {
            b = b.joint(JointSpec {
                name: format!("j{i}"),
                parent: p.map(|p| format!("j{p}")),
                placement: IsometryMatrix3::identity(),
                revolute: true,
                axis: Vector3::z(),
                lower: -1.0,
                upper: 1.0,
            });
        }
        for t in 0..3 {
            let parent = (t > 0).then(|| rng.next_u64() as usize % n);
            b = b.tip(TipSpec {
                name: format!("t{t}"),
                parent: parent.map(|p| format!("j{p}")),
                offset: IsometryMatrix3::identity(),
            });
        }
        let m = b.build().unwrap();
        let path_to_root = |mut j: Option<usize>| {
            let mut path = Vec::new();
            while let Some(k) = j {
                path.push(k);
                j = parents[k];
            }
            path.reverse();
            path
        };
        for j in 0..n {
            let path = path_to_root(Some(j));
            for a in 0..n {
                assert_eq!(m.is_ancestor_or_self(a, j), path.contains(&a), "{a} {j}");
            }
        }
        for t in 0..3 {
            let path = path_to_root(m.tip_parent(t));
            assert_eq!(m.support(t), &path[..]);
            for j in 0..n {
                assert_eq!(m.tip_depends_on(t, j), path.contains(&j));
            }
        }
    }
}

/// Writes `files` (name, text) into a new temporary directory.
fn files(files: &[(String, String)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    dir
}

#[test]
fn an_include_bomb_stops_at_the_include_cap() {
    // each file includes the next one twice, 25 levels: 2^25 includes uncapped
    let mut list = Vec::new();
    for i in 0..25 {
        list.push((
            format!("f{i}.xml"),
            format!(
                "<mujoco><include file=\"f{0}.xml\"/><include file=\"f{0}.xml\"/></mujoco>",
                i + 1
            ),
        ));
    }
    list.push(("f25.xml".into(), "<mujoco/>".into()));
    let dir = files(&list);
    let start = Instant::now();
    let e = load_mjcf(&dir.path().join("f0.xml"), &MjcfOptions::default()).unwrap_err();
    assert_eq!(
        limit_what(&e),
        Some((
            "number of includes",
            MAX_INCLUDES as u64 + 1,
            MAX_INCLUDES as u64
        )),
        "{e}"
    );
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn a_deep_include_chain_reports_its_depth_and_only_a_cycle_includes_itself() {
    let chain = |levels: usize| {
        let mut list = Vec::new();
        for i in 0..levels {
            list.push((
                format!("f{i}.xml"),
                format!("<mujoco><include file=\"f{}.xml\"/></mujoco>", i + 1),
            ));
        }
        list.push((
            format!("f{levels}.xml"),
            "<mujoco><worldbody><body name=\"b\"><joint name=\"j\" range=\"0 1\"/></body>\
             </worldbody></mujoco>"
                .to_string(),
        ));
        files(&list)
    };
    // MAX_INCLUDE_DEPTH nested includes load
    let dir = chain(MAX_INCLUDE_DEPTH);
    let m = load_mjcf(&dir.path().join("f0.xml"), &MjcfOptions::default()).unwrap();
    assert_eq!(m.dof(), 1);
    // one more is refused with the depth, naming the file, not as a cycle
    let dir = chain(MAX_INCLUDE_DEPTH + 1);
    let e = load_mjcf(&dir.path().join("f0.xml"), &MjcfOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains(&format!(
            "include depth {} exceeds the limit {MAX_INCLUDE_DEPTH} at",
            MAX_INCLUDE_DEPTH + 1
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!("f{}.xml", MAX_INCLUDE_DEPTH + 1)),
        "{text}"
    );
    assert!(!text.contains("includes itself"), "{text}");
    // a real cycle
    let dir = files(&[
        (
            "a.xml".into(),
            "<mujoco><include file=\"b.xml\"/></mujoco>".into(),
        ),
        (
            "b.xml".into(),
            "<mujoco><include file=\"a.xml\"/></mujoco>".into(),
        ),
    ]);
    let e = load_mjcf(&dir.path().join("a.xml"), &MjcfOptions::default()).unwrap_err();
    assert!(
        matches!(&e, ModelError::BadAttribute { reason, .. } if reason.contains("includes itself")),
        "{e}"
    );
}

#[test]
fn files_over_the_size_cap_are_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["big.urdf", "big.xml", "big.toml"] {
        let path = dir.path().join(name);
        let f = std::fs::File::create(&path).unwrap();
        f.set_len(MAX_FILE_BYTES + 1).unwrap(); // sparse: nothing is written
        let e = load_model(path.to_str().unwrap()).unwrap_err();
        assert_eq!(
            limit_what(&e),
            Some(("file size in bytes", MAX_FILE_BYTES + 1, MAX_FILE_BYTES)),
            "{name}: {e}"
        );
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn a_urdf_cycle_is_named_with_its_joints_and_links() {
    let joint = |name: &str, parent: &str, child: &str| {
        format!(
            "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/>\
             <child link=\"{child}\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
        )
    };
    // no root at all: a -> b -> c -> a
    let text = format!(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}{}</robot>",
        joint("ab", "a", "b"),
        joint("bc", "b", "c"),
        joint("ca", "c", "a")
    );
    let e = urdf(&text).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ModelError::NotATree(_)), "{e}");
    for part in ["cycle", "'ab' (a -> b)", "'bc' (b -> c)", "'ca' (c -> a)"] {
        assert!(msg.contains(part), "{msg}");
    }
    // a root with a tree, and a cycle beside it
    let text = format!(
        "<robot name=\"r\"><link name=\"root\"/><link name=\"x\"/><link name=\"p\"/><link name=\"q\"/>{}{}{}</robot>",
        joint("rx", "root", "x"),
        joint("pq", "p", "q"),
        joint("qp", "q", "p")
    );
    let msg = urdf(&text).unwrap_err().to_string();
    assert!(
        msg.contains("cycle") && msg.contains("'pq' (p -> q)") && msg.contains("'qp' (q -> p)"),
        "{msg}"
    );
    // many roots: named, the list cut short
    let links: String = (0..50).map(|i| format!("<link name=\"r{i}\"/>")).collect();
    let msg = urdf(&format!("<robot name=\"r\">{links}</robot>"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("found 50 (r0, r1,") && msg.contains("42 more"),
        "{msg}"
    );
}

#[test]
fn a_urdf_revolute_or_prismatic_joint_without_limit_is_refused() {
    for kind in ["revolute", "prismatic"] {
        let text = format!(
            "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n\
             <joint name=\"free_{kind}\" type=\"{kind}\"><parent link=\"a\"/><child link=\"b\"/>\
             <axis xyz=\"0 0 1\"/></joint></robot>"
        );
        let e = urdf(&text).unwrap_err();
        assert!(
            matches!(&e, ModelError::MissingElement { element: "limit", line: 2, owner, .. } if owner == &format!("{kind} joint 'free_{kind}'")),
            "{e}"
        );
    }
    // a continuous joint needs none: one turn
    let m = urdf(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\
         <joint name=\"c\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
    )
    .unwrap();
    assert_eq!(
        (m.lower()[0], m.upper()[0]),
        (-std::f64::consts::PI, std::f64::consts::PI)
    );
}

fn dh(text: &str) -> Result<HandModel, ModelError> {
    parse_dh_str(text, Path::new("t.toml"), DhTableKind::Official, None)?.build()
}

const DH_LIMITS: &str = "[limits_official]\nA = [-1, 1]\nB = [-1, 1]\nC = [-1, 1]\nD = [-1, 2]\n";

#[test]
fn a_joint_twice_in_one_dh_chain_is_named_with_its_rows() {
    let e = dh(&format!(
        "[official.FF]\njoints = [\"A\", \"B\", \"A\"]\nrows = [[1,0,0,0],[1,0,0,0],[1,0,0,0]]\n{DH_LIMITS}"
    ))
    .unwrap_err();
    assert!(
        matches!(&e, ModelError::RepeatedJointInChain { chain, joint, first_row: 0, second_row: 2 } if chain == "FF" && joint == "A"),
        "{e}"
    );
    assert!(!e.to_string().contains("inf"), "{e}");
    // two chains that give a shared joint different parents or limits say so
    let e = dh(&format!(
        "[official.FF]\njoints = [\"A\", \"B\"]\nrows = [[1,0,0,0],[1,0,0,0]]\n\
         [official.MF]\njoints = [\"B\"]\nrows = [[1,0,0,0]]\n{DH_LIMITS}"
    ))
    .unwrap_err();
    assert!(
        matches!(&e, ModelError::SharedJointDisagrees { joint, detail } if joint == "B" && detail.contains("parent")),
        "{e}"
    );
}

#[test]
fn dh_couplings_must_name_joints_of_the_table() {
    let table = |coupling: &str| {
        format!(
            "[official.FF]\njoints = [\"FFJ2\", \"FFJ1\"]\nrows = [[1,0,0,0],[1,0,0,0]]\n\
             [official.MF]\njoints = [\"MFJ2\", \"MFJ1\"]\nrows = [[1,0,0,0],[1,0,0,0]]\n\
             [limits_official]\nFFJ2 = [0, 1]\nFFJ1 = [0, 1]\nMFJ2 = [0, 1]\nMFJ1 = [0, 1]\n\
             [coupling]\n{coupling}\nmodel = \"a note, not a coupling\"\n"
        )
    };
    let e = dh(&table("FFJ1 = \"NOPE\"")).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ModelError::InvalidCoupling(_)), "{e}");
    assert!(
        msg.contains("FFJ1 = \"NOPE\"") && msg.contains("'NOPE'"),
        "{msg}"
    );
    let e = dh(&table("XXJ1 = \"FFJ2\"")).unwrap_err();
    assert!(e.to_string().contains("'XXJ1'"), "{e}");
    let e = dh(&table("FFJ1 = 3")).unwrap_err();
    assert!(matches!(e, ModelError::InvalidCoupling(_)), "{e}");
    // the joints of a chain that is not chosen are known: the coupling is just not built
    let text = table("FFJ1 = \"FFJ2\"\nMFJ1 = \"MFJ2\"");
    let ff = parse_dh_str(
        &text,
        Path::new("t.toml"),
        DhTableKind::Official,
        Some(&["FF".to_string()]),
    )
    .unwrap()
    .build()
    .unwrap();
    assert_eq!((ff.dof(), ff.couplings().len()), (2, 1));
    assert_eq!(dh(&text).unwrap().couplings().len(), 2);
}

#[test]
fn overflowing_numbers_are_refused_by_every_loader() {
    // DH lengths (mm) and angles
    for (row, needle) in [
        ("[1e308, 0, 0, 0]", "a (m)"),
        ("[0, -1e307, 0, 0]", "d (m)"),
        ("[0, 0, 1e300, 0]", "alpha (rad)"),
        ("[0, 0, 0, 1e10]", "theta offset (rad)"),
    ] {
        let e = dh(&format!(
            "[official.FF]\njoints = [\"A\"]\nrows = [{row}]\n{DH_LIMITS}"
        ))
        .unwrap_err();
        assert!(
            matches!(&e, ModelError::ValueOutOfBounds { context, .. } if context.contains(needle) && context.contains("'FF' row 0")),
            "{row}: {e}"
        );
    }
    let e = dh(&format!(
        "[frame0]\nbase_in_forearm = [[1,0,0,1e300],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n\
         [official.FF]\njoints = [\"A\"]\nrows = [[1,0,0,0]]\n{DH_LIMITS}"
    ))
    .unwrap_err();
    assert!(matches!(e, ModelError::ValueOutOfBounds { .. }), "{e}");
    // URDF origins and limits
    let joint = |origin: &str, limit: &str| {
        format!(
            "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"prismatic\">\
             <parent link=\"a\"/><child link=\"b\"/><origin xyz=\"{origin}\"/>\
             <limit {limit} effort=\"1\" velocity=\"1\"/></joint></robot>"
        )
    };
    let e = urdf(&joint("0 1e308 0", "lower=\"0\" upper=\"1\"")).unwrap_err();
    assert!(
        matches!(&e, ModelError::ValueOutOfBounds { context, .. } if context.contains("'j' origin")),
        "{e}"
    );
    let e = urdf(&joint("0 0 0", "lower=\"0\" upper=\"1e300\"")).unwrap_err();
    assert!(
        matches!(&e, ModelError::ValueOutOfBounds { context, .. } if context.contains("upper limit")),
        "{e}"
    );
    // MJCF positions, of bodies, joints and sites
    for body in [
        r#"<body name="b" pos="0 0 1e300"><joint name="j" range="0 1"/></body>"#,
        r#"<body name="b"><joint name="j" pos="-1e300 0 0" range="0 1"/></body>"#,
        r#"<body name="b"><joint name="j" range="0 1"/><site name="s" pos="0 2e3 0"/></body>"#,
    ] {
        let e = mjcf(&format!("<mujoco><worldbody>{body}</worldbody></mujoco>")).unwrap_err();
        assert!(
            matches!(&e, ModelError::BadAttribute { attribute: "pos", reason, .. } if reason.contains("exceeds the bound")),
            "{e}"
        );
    }
    // the builder: a rotation that is not one, a far tip
    let spec = |placement| JointSpec {
        name: "j".into(),
        parent: None,
        placement,
        revolute: true,
        axis: Vector3::z(),
        lower: -1.0,
        upper: 1.0,
    };
    let tip = |offset| TipSpec {
        name: "t".into(),
        parent: Some("j".into()),
        offset,
    };
    let scaled = IsometryMatrix3::from_parts(
        Translation3::identity(),
        Rotation3::from_matrix_unchecked(Matrix3::identity() * 1e200),
    );
    let e = HandBuilder::new("x")
        .joint(spec(scaled))
        .tip(tip(IsometryMatrix3::identity()))
        .build()
        .unwrap_err();
    assert!(matches!(e, ModelError::InvalidValue { .. }), "{e}");
    let far = IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, 1e9), Rotation3::identity());
    let e = HandBuilder::new("x")
        .joint(spec(IsometryMatrix3::identity()))
        .tip(tip(far))
        .build()
        .unwrap_err();
    assert!(matches!(e, ModelError::ValueOutOfBounds { .. }), "{e}");
    // a long chain at the length bound reaches beyond the IK's target bound: refused
    let e = urdf(&urdf_chain(2_000, 1e3)).unwrap_err();
    assert!(matches!(e, ModelError::ValueOutOfBounds { .. }), "{e}");
    // what is accepted has finite kinematics: a long chain just inside the reach bound
    let m = urdf(&urdf_chain(2_000, 0.45)).unwrap();
    let mut data = HandData::new(&m);
    forward_kinematics(&m, &mut data, m.upper()).unwrap();
    assert!(data.tip_position(0).iter().all(|x| x.is_finite()));
}

#[test]
fn many_attributes_and_deep_defaults_cost_linear_time() {
    // 200,000 attributes on one element: read once, a repeated one found
    let attrs: String = (0..200_000).map(|i| format!(" a{i}=\"{i}\"")).collect();
    let start = Instant::now();
    let e = mjcf(&format!("<mujoco{attrs}><worldbody/></mujoco>")).unwrap_err();
    assert!(matches!(e, ModelError::Empty("joint")), "{e}");
    let e = mjcf(&format!("<mujoco{attrs} a7=\"x\"/>")).unwrap_err();
    assert!(
        matches!(&e, ModelError::Malformed { message, .. } if message.contains("'a7'")),
        "{e}"
    );
    // 20,000 nested default classes, each with many attributes
    let mut defaults = String::new();
    for i in 0..20_000 {
        write!(
            defaults,
            "<default class=\"c{i}\"><joint range=\"-1 1\" x{i}=\"1\" y{i}=\"2\"/>"
        )
        .unwrap();
    }
    defaults.push_str(&"</default>".repeat(20_000));
    let text = format!(
        "<mujoco><default>{defaults}</default><worldbody><body name=\"b\">\
         <joint name=\"j\" class=\"c19999\"/></body></worldbody></mujoco>"
    );
    let m = on_small_stack(move || mjcf(&text)).unwrap();
    assert_eq!(m.lower()[0], -1f64.to_radians());
    assert!(
        start.elapsed() < Duration::from_secs(30),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn deep_toml_nesting_is_a_parse_error() {
    let e = on_small_stack(|| {
        dh(&format!(
            "x = {}1{}\n",
            "[".repeat(100_000),
            "]".repeat(100_000)
        ))
        .unwrap_err()
    });
    assert!(matches!(e, ModelError::Malformed { .. }), "{e}");
    let e = on_small_stack(|| {
        let keys: Vec<String> = (0..100_000).map(|i| format!("k{i}")).collect();
        dh(&format!("[{}]\n", keys.join("."))).unwrap_err()
    });
    assert!(matches!(e, ModelError::Malformed { .. }), "{e}");
}

#[test]
fn a_deep_urdf_from_a_file_is_refused_by_load_urdf() {
    let text = format!(
        "<robot name=\"r\"><link name=\"a\">{}</link></robot>",
        nested("x", 20_000, "")
    );
    let dir = files(&[("deep.urdf".into(), text)]);
    let path = dir.path().join("deep.urdf");
    let e = on_small_stack(move || load_urdf(&path, None).unwrap_err());
    assert!(e.to_string().contains("deep.urdf"), "{e}");
    assert!(limit_what(&e).is_some(), "{e}");
}
