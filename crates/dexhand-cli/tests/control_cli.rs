//! `dexhand control` end to end.

mod common;

#[test]
fn run_position_writes_trace_summary_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(
        &["control", "run", "position", "--set", "duration=0.3"],
        dir.path(),
    );
    let d = dir.path().join("position");
    let csv = std::fs::read_to_string(d.join("trace.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "t,theta_ref,theta,theta_joint,omega,current_ref,current,voltage,alpha"
    );
    assert!(csv.lines().count() > 250);
    let summary = common::read_json(&d.join("summary.json"));
    assert_eq!(summary["scenario"], "position");
    assert!(summary["metrics"]["rise_time"].is_number());
    assert!(d.join("trace.png").exists() && d.join("trace.svg").exists());
}

#[test]
fn bad_input_exits_non_zero_with_a_message() {
    let out = common::dexhand()
        .args([
            "control",
            "run",
            "position",
            "--set",
            "la=-1",
            "--out",
            "/nonexistent-unused",
        ])
        .assert()
        .failure();
    let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(err.contains("la"), "{err}");
    common::dexhand()
        .args(["control", "run", "nope"])
        .assert()
        .failure();
    let list = common::dexhand()
        .args(["control", "list"])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&list.get_output().stdout).to_string();
    assert!(text.contains("hybrid-force") && text.contains("open-loop"));
}
