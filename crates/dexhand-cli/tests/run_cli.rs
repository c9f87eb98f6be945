//! `dexhand run` end to end.

mod common;

#[test]
fn run_grasp_writes_traces_summary_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(
        &["run", "grasp-sphere-closed", "--duration", "0.3"],
        dir.path(),
    );
    let d = dir.path().join("grasp-sphere-closed");
    for f in ["motors.csv", "fingertips.csv", "state.csv"] {
        let csv = std::fs::read_to_string(d.join(f)).unwrap();
        assert!(csv.lines().next().unwrap().starts_with("t,"), "{f}");
        assert!(csv.lines().count() > 100);
    }
    let summary = common::read_json(&d.join("summary.json"));
    assert_eq!(summary["scenario"], "grasp-sphere-closed");
    assert!(summary["real_time_factor"].as_f64().unwrap() > 0.0);
    assert!(d.join("closed_loop.png").exists() && d.join("closed_loop.svg").exists());
}

#[test]
fn run_list_and_unknown_names() {
    common::dexhand().args(["run", "list"]).assert().success();
    common::dexhand()
        .args(["run", "nope", "--out", "/nonexistent-unused"])
        .assert()
        .failure();
    common::dexhand()
        .args(["run", "grasp-sphere-closed", "--method", "nope"])
        .assert()
        .failure();
}

#[test]
fn run_knob_angle_and_force_flags_are_checked_and_used() {
    let base = ["run", "knob-turn-closed", "--out", "/nonexistent-unused"];
    for (flag, value, needle) in [
        ("--knob-angle", "1000", "--knob-angle"),
        ("--knob-angle", "nan", "--knob-angle"),
        ("--stroke-angle", "0", "--stroke-angle"),
        ("--grasp-force", "-1", "grasp_force"),
    ] {
        let mut args = base.to_vec();
        args.extend([flag, value]);
        common::fails_with(&args, needle);
    }
    // the asked angle reaches the summary
    let dir = tempfile::tempdir().unwrap();
    common::run_into(
        &[
            "run",
            "knob-turn-closed",
            "--knob-angle",
            "20",
            "--duration",
            "0.2",
            "--no-plots",
        ],
        dir.path(),
    );
    let summary = common::read_json(&dir.path().join("knob-turn-closed/summary.json"));
    let asked = summary["knob_angle_asked_rad"].as_f64().unwrap();
    assert!((asked - 20f64.to_radians()).abs() < 1e-12);
}

#[test]
fn run_ensemble_writes_every_run_and_the_spread() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(
        &[
            "run",
            "grasp-sphere-closed",
            "--duration",
            "1.6",
            "--ensemble",
            "3",
        ],
        dir.path(),
    );
    let d = dir.path().join("grasp-sphere-closed");
    // an ensemble writes its own file, not one run's traces
    assert!(!d.join("summary.json").exists());
    let e = common::read_json(&d.join("ensemble.json"));
    assert!(e["perturbation"].as_str().unwrap().contains("1e-12"));
    let runs = e["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (i, r) in runs.iter().enumerate() {
        assert_eq!(r["run"], i);
        assert!(r["force_mean_abs_error_n"].as_f64().unwrap() >= 0.0);
        assert!(r["fastest_reference_to_limit"].as_f64().unwrap() <= 1.0 + 1e-9);
    }
    // the median of three runs is the middle one, between the extremes
    let figure = "force_max_abs_error_n";
    let mut values: Vec<f64> = runs.iter().map(|r| r[figure].as_f64().unwrap()).collect();
    values.sort_by(f64::total_cmp);
    assert_eq!(e["median"][figure].as_f64().unwrap(), values[1]);
    assert_eq!(e["min"][figure].as_f64().unwrap(), values[0]);
    assert_eq!(e["max"][figure].as_f64().unwrap(), values[2]);
    // the flags are checked
    common::fails_with(
        &[
            "run",
            "grasp-sphere-closed",
            "--ensemble",
            "0",
            "--out",
            "/nonexistent-unused",
        ],
        "--ensemble 0",
    );
    common::fails_with(
        &[
            "run",
            "grasp-sphere-closed",
            "--ensemble",
            "2",
            "--realtime",
            "--out",
            "/nonexistent-unused",
        ],
        "--realtime",
    );
}
