//! Helpers shared by the viewer's tests (also included by the CLI's view tests): one HTTP
//! GET, the page's markup outside its scripts, and a retargeted run on the built-in Shadow
//! Hand written as `dexhand retarget` writes it.
#![allow(dead_code)]

use dexhand::kinematics::forward_kinematics;
use dexhand::model::builtin::shadow_hand;
use dexhand::{HandData, HandModel};
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// One HTTP/1.0 GET (no chunked reply) with a `Host` header; returns (status, body).
pub fn get(port: u16, path: &str, host: &str) -> (u16, String) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.0\r\nHost: {host}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut reply = String::new();
    s.read_to_string(&mut reply).unwrap();
    let status = reply
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap();
    let body = reply
        .split_once("\r\n\r\n")
        .map(|x| x.1)
        .unwrap_or("")
        .to_string();
    (status, body)
}

/// The page without the content of its `<script>` elements.
pub fn outside_scripts(html: &str) -> String {
    let mut out = String::new();
    let mut rest = html;
    while let Some(start) = rest.find("<script") {
        out.push_str(&rest[..start]);
        match rest[start..].find("</script>") {
            Some(end) => rest = &rest[start + end + "</script>".len()..],
            None => return out,
        }
    }
    out.push_str(rest);
    out
}

/// A retargeted run written by [`write_retarget_run`].
pub struct RetargetRun {
    /// The output file (`run.jsonl`).
    pub output: PathBuf,
    /// The input keypoints (`keypoints.jsonl`).
    pub keypoints: PathBuf,
    /// The model (the built-in Shadow Hand).
    pub model: HandModel,
    /// `(frames x 24)` the joint angles written, model order.
    pub q: Vec<Vec<f64>>,
    /// `(frames x 21)` the keypoints written.
    pub points: Vec<Vec<[f64; 3]>>,
    /// The output's lines as JSON values (to edit and write again).
    pub lines: Vec<Value>,
}

/// A human hand closing in the human wrist frame (x palm normal, y towards the thumb, z
/// towards the fingers): each finger joint bent by `close` rad towards the palm.
pub fn human_keypoints(close: f64) -> Vec<[f64; 3]> {
    let mut points = vec![[0.0; 3]; 21];
    let bend = |start: [f64; 3], along: [f64; 3], lengths: [f64; 3]| {
        let mut p = start;
        let mut out = vec![p];
        for (k, l) in lengths.iter().enumerate() {
            let a = close * (k + 1) as f64;
            let d = [a.sin(), along[1] * a.cos(), along[2] * a.cos()];
            p = [p[0] + l * d[0], p[1] + l * d[1], p[2] + l * d[2]];
            out.push(p);
        }
        out
    };
    for (finger, y) in [(5usize, 0.03), (9, 0.01), (13, -0.01), (17, -0.03)] {
        let chain = bend([0.0, y, 0.09], [0.0, 0.0, 1.0], [0.045, 0.028, 0.022]);
        points[finger..finger + 4].copy_from_slice(&chain);
    }
    let thumb = bend([0.0, 0.025, 0.03], [0.0, 0.6, 0.8], [0.04, 0.032, 0.028]);
    points[1..5].copy_from_slice(&thumb);
    points
}

/// Writes `dir/run.jsonl` and `dir/keypoints.jsonl`: `frames` frames at 30 Hz of the Shadow
/// Hand closing from 10 % to 60 % of every joint's range, tips at FK of `q`, each target
/// 1 mm above its tip along x, and the human hand closing with it.
pub fn write_retarget_run(dir: &Path, frames: usize) -> RetargetRun {
    let model = shadow_hand();
    let mut data = HandData::new(&model);
    let (mut q_all, mut points, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    let mut keypoint_text = String::new();
    for i in 0..frames {
        let t = i as f64 / 30.0;
        let s = 0.1 + 0.5 * i as f64 / (frames.max(2) - 1) as f64;
        let q: Vec<f64> = (0..model.dof())
            .map(|j| model.lower()[j] + s * (model.upper()[j] - model.lower()[j]))
            .collect();
        forward_kinematics(&model, &mut data, &q).unwrap();
        let tips: Vec<Value> = (0..model.n_tips())
            .map(|k| {
                let p = data.tip_position(k);
                json!({"name": model.tip_names()[k], "position": [p.x, p.y, p.z],
                       "target": [p.x + 1e-3, p.y, p.z]})
            })
            .collect();
        let names = model.joint_names();
        let q_json: serde_json::Map<String, Value> = names
            .iter()
            .zip(&q)
            .map(|(n, v)| (n.clone(), json!(v)))
            .collect();
        lines.push(
            json!({"t": t, "q": q_json, "tips": tips, "time_us": 25.0 + i as f64,
                          "status": "converged"}),
        );
        let k = human_keypoints(0.2 + 1.0 * s);
        keypoint_text.push_str(&json!({"t": t, "keypoints": k}).to_string());
        keypoint_text.push('\n');
        q_all.push(q);
        points.push(k);
    }
    std::fs::create_dir_all(dir).unwrap();
    let output = dir.join("run.jsonl");
    let keypoints = dir.join("keypoints.jsonl");
    write_lines(&output, &lines);
    std::fs::write(&keypoints, keypoint_text).unwrap();
    RetargetRun {
        output,
        keypoints,
        model,
        q: q_all,
        points,
        lines,
    }
}

/// Writes JSON values one a line.
pub fn write_lines(path: &Path, lines: &[Value]) {
    let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
    std::fs::write(path, text).unwrap();
}
