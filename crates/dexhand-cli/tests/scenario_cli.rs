//! `dexhand scenario list|run` and `dexhand demo` write what they promise.

mod common;

#[test]
fn scenario_list_names_every_scenario() {
    let out = common::dexhand()
        .args(["scenario", "list"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for n in [
        "index-reach",
        "index-unreachable",
        "jla-norms",
        "svd-k-study",
        "hand-grasp-sphere",
        "knob-turn",
        "flops",
    ] {
        assert!(text.contains(n), "{n}");
    }
}

#[test]
fn scenario_run_index_reach_writes_files() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&["scenario", "run", "index-reach", "--quick"], dir.path());
    let d = dir.path().join("index-reach");
    let s = common::read_json(&d.join("summary.json"));
    let bound = s["min_iterations_ceil_d_over_dx"].as_u64().unwrap() + 3;
    for r in s["runs"].as_array().unwrap() {
        assert_eq!(r["limits_ok"], true);
        assert_eq!(r["finite"], true);
        if r["label"] == "ESDLS full SVD" {
            assert!(r["iterations_to_0.1mm"].as_u64().unwrap() <= bound);
        }
    }
    for f in [
        "errors.png",
        "errors.svg",
        "esdls_full_svd.csv",
        "esdls_full_svd.png",
    ] {
        assert!(d.join(f).exists(), "{f}");
    }
}

#[test]
fn demo_writes_a_report() {
    let dir = tempfile::tempdir().unwrap();
    let t = std::time::Instant::now();
    common::run_into(&["demo", "--quick"], dir.path());
    assert!(t.elapsed().as_secs() < 120);
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(
        report.contains("hand-grasp-sphere")
            && report.contains("knob-turn")
            && report.contains("hybrid")
    );
    assert!(dir.path().join("hand-grasp-sphere/summary.json").exists());
    assert!(dir
        .path()
        .join("control/hybrid-force/summary.json")
        .exists());
    // the whole hand in one loop: its section, traces and summary
    assert!(report.contains("The whole hand in one loop (`grasp-sphere-closed`)"));
    let closed = dir.path().join("run/grasp-sphere-closed");
    let summary = common::read_json(&closed.join("summary.json"));
    assert_eq!(summary["scenario"], "grasp-sphere-closed");
    assert!(summary["ticks"].as_u64().unwrap() >= 1000);
    assert!(closed.join("fingertips.csv").exists() && closed.join("motors.csv").exists());
    // a human hand retargeted onto the built-in hand: one joint frame per keypoint frame,
    // within the limits, and the report says so
    assert!(report.contains("# Retargeting: a human hand onto the built-in hand"));
    let retarget = common::read_json(&dir.path().join("retarget/summary.json"));
    let frames = retarget["figures"]["frames"].as_u64().unwrap();
    let lines = std::fs::read_to_string(dir.path().join("retarget/shadow-vector.jsonl")).unwrap();
    assert!(
        frames > 100 && lines.lines().count() as u64 == frames,
        "{frames}"
    );
    assert_eq!(retarget["figures"]["limit_violations"], 0);
    assert_eq!(retarget["figures"]["jumps_over_0_3_rad"], 0);
}
