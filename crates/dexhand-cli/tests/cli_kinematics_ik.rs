//! The `dexhand` binary: model info, FK, IK (single and batch), problems, svd, bench, and
//! every error path of their inputs (non-zero exit, a message naming the culprit, no panic).

mod common;
use common::{dexhand, fails_with, model_file_fails, numbers, run_json, shared};

use serde_json::Value;

#[test]
fn model_info_lists_joints_tips_and_couplings() {
    let v = run_json(&["model", "info", "--json"]);
    assert_eq!(v["dof"], 24);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints[0]["name"], "WRJ2");
    assert_eq!(joints[1]["parent"], "WRJ2");
    assert_eq!(joints[0]["parent"], Value::Null);
    assert!((joints[3]["lower"].as_f64().unwrap() + 15f64.to_radians()).abs() < 1e-12);
    assert_eq!(v["tips"].as_array().unwrap().len(), 5);
    assert_eq!(v["couplings"].as_array().unwrap().len(), 4);
    // --model with no value is the built-in hand; the table form prints too
    let out = dexhand()
        .args(["model", "info", "--model"])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("FFJ1 <= FFJ2"));
    let v = run_json(&["model", "info", "--model", "thesis-ff", "--json"]);
    assert_eq!(v["dof"], 6);
}

#[test]
fn fk_accepts_lists_and_pairs_and_matches_the_library() {
    let pairs = run_json(&["fk", "--q", "FFJ3=0.5,THJ4=1.0", "--json"]);
    let mut q = vec![0.0; 24];
    q[3] = 0.5;
    q[20] = 1.0;
    let list: Vec<String> = q.iter().map(|v| v.to_string()).collect();
    let listed = run_json(&["fk", "--q", &list.join(","), "--json"]);
    assert_eq!(pairs, listed);
    let model = dexhand::model::builtin::shadow_hand();
    let mut data = dexhand::HandData::new(&model);
    dexhand::kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
    for (t, tip) in pairs["tips"].as_array().unwrap().iter().enumerate() {
        assert_eq!(tip["name"], model.tip_names()[t]);
        let p = numbers(&tip["position"]);
        assert!((data.tip_position(t) - nalgebra::Vector3::from_vec(p)).norm() < 1e-15);
    }
}

#[test]
fn fk_and_model_errors_name_the_culprit() {
    fails_with(&["fk", "--q", "FFJ9=0.1"], "FFJ9");
    fails_with(&["fk", "--q", "0.1,0.2"], "expected 24 values, got 2");
    fails_with(&["fk", "--q", "FFJ3=nan"], "FFJ3");
    fails_with(&["fk", "--q", "FFJ3=inf"], "not finite");
    fails_with(&["fk", "--q", "FFJ3=abc"], "abc");
    fails_with(
        &["fk", "--model", "/nonexistent/hand.urdf"],
        "/nonexistent/hand.urdf",
    );
    fails_with(&["fk", "--model", "hand.obj"], "unknown model format");
    let dir = tempfile::tempdir().unwrap();
    model_file_fails(
        dir.path(),
        "bad.urdf",
        "<robot name='x'><link name=",
        "bad.urdf",
    );
    model_file_fails(
        dir.path(),
        "bad.toml",
        "[official.FF]\njoints = [\"A\"]\nrows = [[1, 2, 3]]\n[limits_official]\nA = [0, 1]",
        "rows[0]",
    );
}

#[test]
fn official_urdf_and_dh_file_through_the_cli() {
    let Some(shared) = shared("the official-model CLI checks") else {
        return;
    };
    let urdf = shared.join("models/sr_common/sr_hand_e3m5_right.urdf");
    let a = run_json(&[
        "fk",
        "--model",
        urdf.to_str().unwrap(),
        "--q",
        "FFJ3=0.4,THJ1=0.3",
        "--json",
    ]);
    let b = run_json(&["fk", "--q", "FFJ3=0.4,THJ1=0.3", "--json"]);
    for (x, y) in a["tips"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["tips"].as_array().unwrap())
    {
        for k in 0..3 {
            let d = x["position"][k].as_f64().unwrap() - y["position"][k].as_f64().unwrap();
            assert!(d.abs() < 1e-9);
        }
    }
    let dh = shared.join("models/shadow_hand_dh.toml");
    let v = run_json(&[
        "model",
        "info",
        "--model",
        &format!("{}#printed:FF", dh.display()),
        "--json",
    ]);
    assert_eq!(v["dof"], 6);
    fails_with(
        &[
            "model",
            "info",
            "--model",
            &format!("{}#printed", dh.display()),
        ],
        "WRJ1",
    );
}

#[test]
fn ik_solves_to_the_tolerance_and_reports_json() {
    // targets from FK of a configuration
    let fk = run_json(&["fk", "--q", "FFJ3=0.6,MFJ3=0.4,THJ4=0.9,THJ5=0.3", "--json"]);
    let targets: Vec<String> = fk["tips"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let p = t["position"].as_array().unwrap();
            format!("{}={},{},{}", t["name"].as_str().unwrap(), p[0], p[1], p[2])
        })
        .collect();
    let targets = targets.join(";");
    for method in ["sdls", "dls", "reduced-sdls", "pinv", "dls-values"] {
        let v = run_json(&["ik", "--targets", &targets, "--method", method, "--json"]);
        assert_eq!(v["status"], "converged", "{method}");
        assert!(v["max_error"].as_f64().unwrap() <= 1e-4);
        assert_eq!(v["limits_ok"], true);
        assert_eq!(v["q"].as_object().unwrap().len(), 24);
        assert!(v["iterations"].as_u64().unwrap() > 0);
    }
    let v = run_json(&[
        "ik",
        "--targets",
        &targets,
        "--method",
        "dls",
        "--damping",
        "smallest:0.1",
        "--json",
    ]);
    assert_eq!(v["status"], "converged");
    // a subset, with q0
    let v = run_json(&[
        "ik",
        "--targets",
        "fftip=0.033,-0.06,0.42",
        "--q0",
        "FFJ3=0.2",
        "--json",
    ]);
    assert_eq!(v["tips"].as_array().unwrap().len(), 5);
    assert!(v["tips"][1].get("target").is_none());
    // unreachable: stalls, inside the limits
    let v = run_json(&["ik", "--targets", "fftip=0.5,0,0", "--json"]);
    assert_eq!(v["status"], "stalled");
    assert_eq!(v["limits_ok"], true);
    assert!(v["iterations"].as_u64().unwrap() <= 100);
}

#[test]
fn ik_input_errors() {
    fails_with(&["ik", "--targets", "xxtip=0,0,0"], "xxtip");
    fails_with(&["ik", "--targets", "fftip=nan,0,0"], "not finite");
    fails_with(&["ik", "--targets", "fftip=0,0"], "expected 3 coordinates");
    fails_with(
        &["ik", "--targets", "fftip=0,0,0", "--method", "magic"],
        "unknown method",
    );
    fails_with(
        &[
            "ik",
            "--targets",
            "fftip=0,0,0",
            "--method",
            "dls",
            "--damping",
            "condition:0.5",
        ],
        "kappa_max",
    );
    fails_with(&["ik", "--targets", "fftip=0,0,0", "--tol=-1"], "tolerance");
    fails_with(&["ik", "--targets", "fftip=0,0,0", "--q0", "FFJ3=x"], "x");
    fails_with(
        &["ik", "--batch", "/nonexistent.jsonl"],
        "/nonexistent.jsonl",
    );
}

#[test]
fn ik_batch_solves_in_order_and_reports_bad_lines() {
    let dir = tempfile::tempdir().unwrap();
    let problems = dir.path().join("p.jsonl");
    let gen = dexhand()
        .args([
            "problems",
            "--count",
            "40",
            "--seed",
            "3",
            "--out",
            problems.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(gen.status.success());
    let mut text = std::fs::read_to_string(&problems).unwrap();
    text.push_str(
        "{\"targets\": {\"fftip\": [0, 0]}}\nnot json\n{\"targets\": {\"zztip\": [0, 0, 0.4]}}\n",
    );
    std::fs::write(&problems, &text).unwrap();
    let out_path = dir.path().join("r.jsonl");
    let out = dexhand()
        .args([
            "ik",
            "--batch",
            problems.to_str().unwrap(),
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    // bad lines make the exit non-zero, after every line's result is written
    let summary = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{summary}");
    assert!(summary.contains("43 problems"), "{summary}");
    assert!(summary.contains("3 errors"), "{summary}");
    assert!(
        summary.contains("3 of 43 problems failed (lines 41, 42, 43)"),
        "{summary}"
    );
    let lines: Vec<Value> = std::fs::read_to_string(&out_path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 43);
    assert!(
        lines[..40]
            .iter()
            .filter(|l| l["status"] == "converged")
            .count()
            >= 39
    );
    for l in &lines[40..] {
        assert_eq!(l["status"], "error");
        assert!(l["line"].as_u64().unwrap() >= 41);
    }
    assert!(lines[42]["error"].as_str().unwrap().contains("zztip"));
    // the batch equals one-at-a-time solves
    let first: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    let t: Vec<String> = first["targets"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| format!("{k}={},{},{}", v[0], v[1], v[2]))
        .collect();
    let single = run_json(&["ik", "--targets", &t.join(";"), "--json"]);
    assert_eq!(single["q"], lines[0]["q"]);
    assert_eq!(single["iterations"], lines[0]["iterations"]);
}

#[test]
fn svd_full_and_estimate_agree_on_a_known_spectrum() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.csv");
    // diag(3, 2, 1) rotated by a permutation with signs: singular values 3, 2, 1
    std::fs::write(&m, "0,2,0,0\n-3,0,0,0\n0,0,0,1\n").unwrap();
    let m = m.to_str().unwrap();
    let full = run_json(&svd(m, &["--json"]));
    let s = numbers(&full["singular_values"]);
    assert!((s[0] - 3.0).abs() < 1e-12 && (s[1] - 2.0).abs() < 1e-12 && (s[2] - 1.0).abs() < 1e-12);
    assert_eq!(full["u"].as_array().unwrap().len(), 3);
    assert_eq!(full["v"][0].as_array().unwrap().len(), 4);
    let est = run_json(&svd(m, &["--method", "estimate", "--k", "30", "--json"]));
    let e = numbers(&est["singular_values"]);
    for (a, b) in s.iter().zip(&e) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    let one = run_json(&svd(
        m,
        &[
            "--method", "estimate", "--count", "1", "--k", "30", "--json",
        ],
    ));
    assert_eq!(one["singular_values"].as_array().unwrap().len(), 1);
    assert!((one["singular_values"][0].as_f64().unwrap() - 1.0).abs() < 1e-6);
    std::fs::write(m, "1,2\n3\n").unwrap();
    fails_with(&svd(m, &[]), ":2:");
    std::fs::write(m, "1,x\n").unwrap();
    fails_with(&svd(m, &[]), "'x'");
    std::fs::write(m, "1,2\n").unwrap();
    fails_with(
        &svd(m, &["--method", "estimate", "--count", "5"]),
        "--count",
    );
}

/// The arguments `svd --matrix MATRIX OPTIONS`.
fn svd<'a>(matrix: &'a str, options: &[&'a str]) -> Vec<&'a str> {
    [&["svd", "--matrix", matrix], options].concat()
}

#[test]
fn bench_ik_reports_every_asked_method() {
    let v = run_json(&[
        "bench",
        "ik",
        "--problems",
        "5",
        "--methods",
        "dls,sdls",
        "--json",
    ]);
    for m in ["dls", "sdls"] {
        assert!(v["step_us"][m].as_f64().unwrap() > 0.0);
        assert!(v["solve_us"][m]["median"].as_f64().unwrap() > 0.0);
        assert!(v["solve_us"][m]["success_rate"].as_f64().unwrap() >= 0.8);
        // the undamped steps are a subset of the timed steps
        let u = &v["step_undamped_us"][m];
        let (k, of) = (u["steps"].as_u64().unwrap(), u["of"].as_u64().unwrap());
        assert!(of == 25 && k <= of, "{u}");
        assert_eq!(u["median"].is_null(), k == 0);
    }
    // DLS damps no singular value selectively: every step counts as undamped
    assert_eq!(v["step_undamped_us"]["dls"]["steps"].as_u64(), Some(25));
}
