//! `dexhand model info`, `fk` and `bench hands` on hands with mimic and continuous joints.

mod common;

use common::{fails_with, numbers, run_json};

/// A finger whose second joint mimics the first (`q2 = 0.5 q1 + 0.1`), on a continuous base.
const FINGER: &str = r#"<robot name="finger">
  <link name="base"/><link name="l0"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="spin" type="continuous"><parent link="base"/><child link="l0"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.6" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="0.5" offset="0.1"/></joint>
  <joint name="end" type="fixed"><parent link="l2"/><child link="tip"/>
    <origin xyz="0 0 0.04"/></joint>
</robot>"#;

fn finger_file() -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("finger.urdf");
    std::fs::write(&path, FINGER).unwrap();
    let spec = path.to_str().unwrap().to_string();
    (dir, spec)
}

#[test]
fn model_info_lists_the_continuous_joint_the_mimic_and_the_independent_joints() {
    let (_dir, spec) = finger_file();
    let info = run_json(&["model", "info", "--model", &spec, "--json"]);
    assert_eq!(info["joints"][0]["type"], "continuous");
    assert_eq!(info["joints"][1]["type"], "revolute");
    assert_eq!(info["independent"], serde_json::json!(["spin", "j1"]));
    assert_eq!(info["followers"][0]["name"], "j2");
    assert_eq!(info["followers"][0]["leader"], "j1");
    let mimic = &info["couplings"][0];
    assert_eq!(mimic["kind"], "mimic");
    assert_eq!(
        (mimic["multiplier"].as_f64(), mimic["offset"].as_f64()),
        (Some(0.5), Some(0.1))
    );
    // j2 in [-0.2, 0.6] keeps j1 in [-0.6, 1.0]
    let range = numbers(&info["joints"][1]["coupled_range"]);
    assert!((range[0] + 0.6).abs() < 1e-12 && (range[1] - 1.0).abs() < 1e-12);
}

#[test]
fn fk_of_the_leaders_alone_derives_the_follower_and_refuses_a_wrong_one() {
    let (_dir, spec) = finger_file();
    let tips = |q: &str| {
        let out = run_json(&["fk", "--model", &spec, "--q", q, "--json"]);
        numbers(&out["tips"][0]["position"])
    };
    let leaders = tips("j1=0.4");
    let full = tips("spin=0,j1=0.4,j2=0.3");
    let list = tips("0,0.4");
    assert_eq!(leaders, full);
    assert_eq!(leaders, list);
    // the tip by geometry: j1 and j2 = 0.3 turn about y, 50 and 40 mm
    let (a1, a2) = (0.4f64, 0.7f64);
    let want = [
        0.05 * a1.sin() + 0.04 * a2.sin(),
        0.0,
        0.05 * a1.cos() + 0.04 * a2.cos(),
    ];
    for (g, w) in leaders.iter().zip(want) {
        assert!((g - w).abs() < 1e-15, "{leaders:?} vs {want:?}");
    }
    fails_with(&["fk", "--model", &spec, "--q", "j1=0.4,j2=0.5"], "'j2'");
}

#[test]
fn bench_hands_prints_the_success_rate_per_model() {
    let (_dir, spec) = finger_file();
    let out = run_json(&[
        "bench",
        "hands",
        "--model",
        &spec,
        "--model",
        "shadow",
        "--problems",
        "20",
        "--json",
    ]);
    let rows = out["models"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for row in rows {
        assert!(row["success_rate"].as_f64().unwrap() >= 0.95, "{row}");
        assert_eq!(row["worst_mimic_error"].as_f64(), Some(0.0));
    }
}
