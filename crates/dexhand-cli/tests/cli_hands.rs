//! `dexhand model info`, `fk` and `bench hands` on hands with mimic and continuous joints.

mod common;

use common::{fails_with, numbers, run_json};

/// A finger on a continuous base whose two last joints mimic its first in a chain
/// (`j2 = 0.5 j1 + 0.1`, `j3 = 2 j2 - 0.05`), shared with the Python tests.
const FINGER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../dexhand/tests/data/mimic_finger.urdf"
);

#[test]
fn model_info_lists_the_continuous_joint_the_mimic_and_the_independent_joints() {
    let spec = FINGER;
    let info = run_json(&["model", "info", "--model", spec, "--json"]);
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
    // j2 in [-0.2, 0.6] keeps j1 in [-0.6, 1.0]; j3 = 2 j2 - 0.05 in [-1, 1] keeps it below 0.85
    let range = numbers(&info["joints"][1]["coupled_range"]);
    assert!(
        (range[0] + 0.6).abs() < 1e-12 && (range[1] - 0.85).abs() < 1e-12,
        "{range:?}"
    );
}

#[test]
fn fk_of_the_leaders_alone_derives_the_follower_and_refuses_a_wrong_one() {
    let spec = FINGER;
    let tips = |q: &str| {
        let out = run_json(&["fk", "--model", spec, "--q", q, "--json"]);
        numbers(&out["tips"][0]["position"])
    };
    let leaders = tips("j1=0.4");
    let full = tips("spin=0,j1=0.4,j2=0.3,j3=0.55");
    let list = tips("0,0.4");
    assert_eq!(leaders, full);
    assert_eq!(leaders, list);
    // the tip by geometry: j1, j2 = 0.3 and j3 = 0.55 turn about y, 50, 40 and 30 mm
    let (a1, a2, a3) = (0.4f64, 0.7f64, 1.25f64);
    let want = [
        0.05 * a1.sin() + 0.04 * a2.sin() + 0.03 * a3.sin(),
        0.0,
        0.05 * a1.cos() + 0.04 * a2.cos() + 0.03 * a3.cos(),
    ];
    for (g, w) in leaders.iter().zip(want) {
        assert!((g - w).abs() < 1e-15, "{leaders:?} vs {want:?}");
    }
    fails_with(&["fk", "--model", spec, "--q", "j1=0.4,j2=0.5"], "'j2'");
}

#[test]
fn bench_hands_prints_the_success_rate_per_model() {
    let spec = FINGER;
    let out = run_json(&[
        "bench",
        "hands",
        "--model",
        spec,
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
