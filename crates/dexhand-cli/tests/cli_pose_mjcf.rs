//! The `dexhand` binary with pose targets (`@` quaternions, `^` directions, JSONL objects)
//! and MJCF models, and their error paths.

mod common;
use common::{dexhand, fails_with, model_file_fails, numbers, run_json, shared};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;

fn joined(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// `(position, quaternion, z axis, y axis)` of each tip at `q`, from `dexhand fk --json`.
#[allow(clippy::type_complexity)]
fn frames(q: &str) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
    let v = run_json(&["fk", "--q", q, "--json"]);
    v["tips"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let q = numbers(&t["orientation"]);
            let r = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
            let (z, y) = (r * Vector3::z(), r * Vector3::y());
            (
                numbers(&t["position"]),
                q,
                vec![z.x, z.y, z.z],
                vec![y.x, y.y, y.z],
            )
        })
        .collect()
}

const Q: &str = "WRJ1=0.2,FFJ4=0.1,FFJ3=0.5,FFJ2=0.3,FFJ1=0.2,MFJ3=0.4,THJ5=0.3,THJ4=1,THJ2=0.2";

#[test]
fn ik_reaches_quaternion_and_direction_targets_and_reports_orientation_errors() {
    let f = frames(Q);
    let targets = format!(
        "fftip={}@{};thtip={}^{};mftip={}",
        joined(&f[0].0),
        joined(&f[0].1),
        joined(&f[4].0),
        joined(&f[4].2),
        joined(&f[1].0)
    );
    let v = run_json(&["ik", "--targets", &targets, "--json"]);
    assert_eq!(v["status"], "converged", "{v}");
    assert!(v["max_error"].as_f64().unwrap() <= 1e-4);
    let worst = v["max_orientation_error_deg"].as_f64().unwrap();
    assert!(worst <= 0.1, "{worst} deg");
    let tips = v["tips"].as_array().unwrap();
    assert!(tips[0]["orientation_error_deg"].as_f64().unwrap() <= 0.1);
    assert_eq!(numbers(&tips[0]["target_orientation"]).len(), 4);
    assert!(tips[4]["orientation_error_deg"].as_f64().unwrap() <= 0.1);
    assert_eq!(numbers(&tips[4]["axis"]), [0.0, 0.0, 1.0]);
    assert!(tips[1].get("orientation_error_deg").is_none());
    // the reported direction is within 0.1 deg of the target's
    let (d, n) = (
        numbers(&tips[4]["direction"]),
        numbers(&tips[4]["target_direction"]),
    );
    let cos: f64 = d.iter().zip(&n).map(|(a, b)| a * b).sum();
    assert!(cos.clamp(-1.0, 1.0).acos().to_degrees() <= 0.1 + 1e-6);
    // the pad normal of the built-in tips is their +y axis
    let pad = format!(
        "fftip={}^{};mftip={}",
        joined(&f[0].0),
        joined(&f[0].3),
        joined(&f[1].0)
    );
    let v = run_json(&[
        "ik",
        "--targets",
        &pad,
        "--direction-axis",
        "0,1,0",
        "--json",
    ]);
    assert_eq!(v["status"], "converged", "{v}");
    assert_eq!(numbers(&v["tips"][0]["axis"]), [0.0, 1.0, 0.0]);
    assert!(v["max_orientation_error_deg"].as_f64().unwrap() <= 0.1);
    fails_with(
        &["ik", "--targets", &pad, "--direction-axis", "0,1"],
        "expected 3 numbers",
    );
    fails_with(
        &["ik", "--targets", &pad, "--direction-axis", "0,0,0"],
        "direction axis of fftip: norm 0",
    );
    fails_with(
        &[
            "ik",
            "--targets",
            &format!("fftip={}", joined(&f[0].0)),
            "--direction-axis",
            "0,1,0",
        ],
        "there are none",
    );
    // position-only output has no orientation fields
    let v = run_json(&[
        "ik",
        "--targets",
        &format!("fftip={}", joined(&f[0].0)),
        "--json",
    ]);
    assert!(v.get("max_orientation_error_deg").is_none());
    // the text output names the orientation error; a looser tolerance is an option
    let out = dexhand()
        .args(["ik", "--targets", &targets, "--orientation-tol", "1"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("converged") && text.contains("orientation"),
        "{text}"
    );
}

#[test]
fn pose_target_syntax_errors_name_the_problem() {
    let p = "0.03,-0.05,0.42";
    // the orientation part after the position, and what the error names
    for (orientation, needle) in [
        ("@1,0,0", "expected 4 quaternion components"),
        ("@0,0,0,0", "orientation quaternion of fftip: norm 0"),
        ("@2,0,0,0", "norm 2"),
        ("^0,0,0", "direction of fftip: norm 0"),
        ("^1,0", "expected 3 direction components"),
        ("@1,0,zero,0", "zero"),
        ("^nan,0,1", "not finite"),
    ] {
        fails_with(
            &["ik", "--targets", &format!("fftip={p}{orientation}")],
            needle,
        );
    }
    fails_with(
        &[
            "ik",
            "--targets",
            &format!("fftip={p}"),
            "--orientation-tol=-1",
        ],
        "--orientation-tol -1: expected a finite tolerance > 0 (deg)",
    );
}

#[test]
fn jsonl_problems_take_pose_objects_and_report_bad_ones() {
    let f = frames(Q);
    let arr = |v: &[f64]| serde_json::to_string(v).unwrap();
    let good = format!(
        r#"{{"targets": {{"fftip": {{"position": {}, "orientation": {}, "weight": 2}}, "thtip": {{"position": {}, "direction": {}, "axis": [0, 0, 1]}}, "mftip": {}}}}}"#,
        arr(&f[0].0),
        arr(&f[0].1),
        arr(&f[4].0),
        arr(&f[4].2),
        arr(&f[1].0)
    );
    let p = arr(&f[0].0);
    let bad = [
        format!(r#"{{"targets": {{"fftip": {{"position": {p}, "orientation": [1, 0, 0]}}}}}}"#),
        format!(
            r#"{{"targets": {{"fftip": {{"position": {p}, "orientation": [1, 0, 0, 0], "direction": [0, 0, 1]}}}}}}"#
        ),
        format!(r#"{{"targets": {{"fftip": {{"position": {p}, "axis": [0, 0, 1]}}}}}}"#),
        format!(r#"{{"targets": {{"fftip": {{"position": {p}, "rotation": [1, 0, 0, 0]}}}}}}"#),
        r#"{"targets": {"fftip": {"orientation": [1, 0, 0, 0]}}}"#.to_string(),
        format!(r#"{{"targets": {{"fftip": {{"position": {p}, "orientation": [0, 0, 0, 0]}}}}}}"#),
        format!(r#"{{"targets": {{"fftip": {{"position": {p}, "weight": -1}}}}}}"#),
    ];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.jsonl");
    std::fs::write(&path, format!("{good}\n{}\n", bad.join("\n"))).unwrap();
    let out = dexhand()
        .args(["ik", "--batch", path.to_str().unwrap()])
        .output()
        .unwrap();
    // the bad lines make the exit non-zero, after every line's result is written
    assert!(
        !out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 1 + bad.len());
    assert_eq!(lines[0]["status"], "converged", "{}", lines[0]);
    assert!(lines[0]["max_orientation_error_deg"].as_f64().unwrap() <= 0.1);
    let needles = [
        "array of 4 numbers",
        "not both",
        "needs a \\\"direction\\\"",
        "unknown key",
        "needs \\\"position\\\"",
        "norm 0",
        "tip weight",
    ];
    for (k, needle) in needles.iter().enumerate() {
        let l = &lines[1 + k];
        assert_eq!(l["status"], "error", "{l}");
        let msg = l["error"].to_string();
        assert!(msg.contains(needle), "line {}: {msg} lacks {needle}", k + 2);
    }
}

#[test]
fn mjcf_models_work_in_every_model_command() {
    // a two-joint finger of our own: always available
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("finger.xml");
    std::fs::write(
        &file,
        r#"<mujoco model="finger"><compiler angle="degree"/>
        <worldbody><body name="proximal"><joint name="J2" axis="1 0 0" range="0 90"/>
        <body name="distal" pos="0 0 0.04"><joint name="J1" axis="1 0 0" range="0 90"/>
        <site name="tip" pos="0 0 0.03"/></body></body></worldbody></mujoco>"#,
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let v = run_json(&["model", "info", "--model", f, "--json"]);
    assert_eq!(v["dof"], 2);
    assert_eq!(v["tips"][0]["name"], "tip");
    assert_eq!(v["tips"][0]["parent"], "J1");
    let v = run_json(&["fk", "--model", f, "--q", "J2=0,J1=0", "--json"]);
    assert_eq!(numbers(&v["tips"][0]["position"]), [0.0, 0.0, 0.07]);
    let v = run_json(&[
        "ik",
        "--model",
        f,
        "--targets",
        "tip=0,-0.05,0.03",
        "--json",
    ]);
    assert_eq!(v["status"], "converged", "{v}");
    // a named tip: the distal body plus an offset
    let spec = format!("{f}#end=distal@0,0,0.03");
    let v = run_json(&["fk", "--model", &spec, "--q", "J2=0,J1=0", "--json"]);
    assert_eq!(v["tips"][0]["name"], "end");
    assert_eq!(numbers(&v["tips"][0]["position"]), [0.0, 0.0, 0.07]);
    // errors name the file, line and attribute
    let bad = model_file_fails(
        dir.path(),
        "bad.xml",
        "<mujoco>\n<worldbody><body><joint name=\"j\" range=\"0 x\"/></body></worldbody></mujoco>",
        "bad.xml:2: attribute range=\"0 x\": 'x' is not a number (in <joint>)",
    );
    std::fs::write(&bad, "<mujoco><worldbody>").unwrap();
    fails_with(&["fk", "--model", bad.to_str().unwrap()], "never closed");
    fails_with(&["fk", "--model", &format!("{f}#end=nowhere")], "nowhere");

    // the Menagerie Shadow Hand with its fingertips
    let Some(shared) = shared("the Menagerie CLI checks") else {
        return;
    };
    let hand = shared.join("models/mujoco_menagerie/shadow_hand/right_hand.xml");
    let spec = format!(
        "{}#fftip=rh_ffdistal@0,0,0.026;thtip=rh_thdistal@0,0,0.0275",
        hand.display()
    );
    let v = run_json(&["model", "info", "--model", &spec, "--json"]);
    assert_eq!(v["dof"], 24);
    assert_eq!(v["couplings"].as_array().unwrap().len(), 4);
    let fk = run_json(&["fk", "--model", &spec, "--q", "FFJ3=0.4,THJ4=0.8", "--json"]);
    let p = numbers(&fk["tips"][0]["position"]);
    let v = run_json(&[
        "ik",
        "--model",
        &spec,
        "--targets",
        &format!("fftip={}", joined(&p)),
        "--json",
    ]);
    assert_eq!(v["status"], "converged", "{v}");
}
