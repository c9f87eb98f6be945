//! `dexhand retarget`: files and summaries, line-by-line streaming through a child process,
//! bad input naming its line and field, `--skip-bad`, TOML maps (a mimic finger).

mod common;

use common::{dexhand, fails_with};
use dexhand::retarget::{HandFrame, HumanHand};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::Stdio;

fn frame_line(f: &HandFrame) -> String {
    let k: Vec<[f64; 3]> = f.keypoints.iter().map(|p| [p.x, p.y, p.z]).collect();
    json!({"t": f.t, "keypoints": k}).to_string()
}

/// `lines` as a JSON-lines file `dir/name`; returns its path.
fn write_frames(dir: &Path, name: &str, lines: &[String]) -> String {
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path.to_str().unwrap().to_string()
}

/// Open -> fist -> open -> pinch -> open, 1.5 s a move: joint speeds within the Shadow
/// Hand's velocity limits, so position mode follows without lag.
fn generated_lines() -> Vec<String> {
    HumanHand::new()
        .open_fist_pinch(30.0, 1.5)
        .iter()
        .map(frame_line)
        .collect()
}

#[test]
fn a_file_gives_one_line_per_frame_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let lines = generated_lines();
    let input = write_frames(dir.path(), "in.jsonl", &lines);
    let out = dir.path().join("out.jsonl");
    let out_s = out.to_str().unwrap();
    let summary = common::run_json(&[
        "retarget", "--model", "shadow", "--input", &input, "--out", out_s, "--mode", "position",
        "--json",
    ]);
    let figures = &summary["figures"];
    assert_eq!(figures["frames"], lines.len());
    assert_eq!(figures["limit_violations"], 0);
    assert!(figures["largest_step"]["step"].as_f64().unwrap() <= 0.3);
    assert!(figures["time_us"]["median"].as_f64().unwrap() > 0.0);
    assert!(
        figures["tip_error_mm"]["mean"].as_f64().unwrap() <= 5.0,
        "{summary}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), lines.len());
    for row in &rows {
        assert_eq!(row["q"].as_object().unwrap().len(), 24);
        assert_eq!(row["tips"].as_array().unwrap().len(), 5);
        assert_eq!(row["keypoint_of_tip"]["thtip"], 4);
        assert!(row["status"].is_string() && row["time_us"].is_number());
    }
}

/// Streaming: each line written to the child's stdin is answered on its stdout before the
/// next one is written (a teleoperation pipe); the summary then goes to stderr.
#[test]
fn a_stream_answers_each_line_before_the_next_is_written() {
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("dexhand"))
        .args([
            "retarget", "--model", "shadow", "--input", "-", "--out", "-", "--json",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    for (i, line) in generated_lines().iter().take(5).enumerate() {
        writeln!(stdin, "{line}").unwrap();
        stdin.flush().unwrap();
        let mut answer = String::new();
        stdout.read_line(&mut answer).unwrap();
        let row: Value = serde_json::from_str(&answer).unwrap();
        assert_eq!(row["t"].as_f64().unwrap(), i as f64 / 30.0);
    }
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let summary: Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(summary["figures"]["frames"], 5);
}

#[test]
fn bad_lines_name_the_line_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let good = generated_lines();
    let mut few: Value = serde_json::from_str(&good[1]).unwrap();
    few["keypoints"].as_array_mut().unwrap().pop();
    let nan = good[1].replacen("0.0", "NaN", 1);
    let mut earlier: Value = serde_json::from_str(&good[1]).unwrap();
    earlier["t"] = json!(-1.0);
    for (bad, needle) in [
        (
            few.to_string(),
            "line 2: field `keypoints`: expected 21 keypoints, got 20",
        ),
        (nan, "line 2: field `keypoints`"),
        (
            earlier.to_string(),
            "line 2: field `t` = -1 is not after the previous frame's 0",
        ),
        ("{\"t\": 1".to_string(), "line 2: not a JSON object"),
    ] {
        let input = write_frames(
            dir.path(),
            "bad.jsonl",
            &[good[0].clone(), bad, good[2].clone()],
        );
        let out = dir.path().join("never.jsonl");
        let base = ["retarget", "--model", "shadow", "--input", &input, "--out"];
        fails_with(&[&base[..], &[out.to_str().unwrap()]].concat(), needle);
        assert!(!out.exists(), "a failed run writes no output");
        // --skip-bad writes a skipped line and goes on
        let o = dexhand()
            .args(base)
            .args(["-", "--skip-bad"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows: Vec<Value> = o
            .stdout
            .lines()
            .map(|l| serde_json::from_str(&l.unwrap()).unwrap())
            .collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(
            (rows[1]["status"].as_str(), rows[1]["line"].as_u64()),
            (Some("skipped"), Some(2))
        );
        let tail = needle.trim_start_matches("line 2: ");
        let error = rows[1]["error"].as_str().unwrap();
        assert!(error.starts_with(tail), "{error}");
        assert!(rows[2]["q"].is_object());
    }
}

#[test]
fn map_files_are_checked_entry_by_entry() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_frames(dir.path(), "in.jsonl", &generated_lines()[..3]);
    for (text, needle) in [
        ("[[tips]]\ntip = \"nosuch\"\nkeypoint = 8\n", "`tips[0].tip = \"nosuch\"`"),
        ("[[tips]]\ntip = \"fftip\"\nkeypoint = 8\nweight = 2\n", "weight"),
        ("vector_scale = 1.2\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n[locked]\nNOJOINT = 0\n[[tips]]\ntip = \"fftip\"\nkeypoint = 8\n", "`locked.NOJOINT`"),
    ] {
        let map = dir.path().join("map.toml");
        std::fs::write(&map, text).unwrap();
        fails_with(&["retarget", "--model", "shadow", "--input", &input, "--out", "-", "--map", map.to_str().unwrap()], needle);
    }
    fails_with(
        &[
            "retarget", "--model", "shadow", "--input", &input, "--out", "-", "--mode", "fly",
        ],
        "unknown retargeting mode 'fly'",
    );
}

/// A hand with mimic joints from a TOML map: every output keeps the mimic relations.
#[test]
fn a_mimic_finger_retargets_with_a_toml_map() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_frames(dir.path(), "in.jsonl", &generated_lines());
    let map = dir.path().join("finger.toml");
    std::fs::write(&map, "vector_scale = 0.7\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n[[tips]]\ntip = \"tip\"\nkeypoint = 8\n").unwrap();
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dexhand/tests/data/mimic_finger.urdf"
    );
    let o = dexhand()
        .args([
            "retarget",
            "--model",
            model,
            "--input",
            &input,
            "--out",
            "-",
            "--map",
            map.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for line in o.stdout.lines() {
        let row: Value = serde_json::from_str(&line.unwrap()).unwrap();
        let q = |n: &str| row["q"][n].as_f64().unwrap();
        assert!((q("j2") - (0.5 * q("j1") + 0.1)).abs() < 1e-9);
        assert!((q("j3") - (2.0 * q("j2") - 0.05)).abs() < 1e-9);
    }
}

/// `--plot STEM`: the joint trajectories as a PNG and an SVG, one line per joint.
#[test]
fn plot_draws_every_joint_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let input = write_frames(dir.path(), "in.jsonl", &generated_lines());
    let out = dir.path().join("out.jsonl");
    let stem = dir.path().join("q");
    dexhand()
        .args([
            "retarget", "--model", "shadow", "--input", &input, "--mode", "vector",
        ])
        .arg("--out")
        .arg(&out)
        .arg("--plot")
        .arg(&stem)
        .assert()
        .success();
    let png = std::fs::read(stem.with_extension("png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "not a PNG");
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    for joint in ["FFJ3", "THJ5", "WRJ1"] {
        assert!(svg.contains(joint), "{joint} is not in the plot's legend");
    }
}
