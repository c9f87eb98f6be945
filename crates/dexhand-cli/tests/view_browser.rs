//! End to end in headless Chromium (issue #7): `dexhand view` serves a short closed-loop run;
//! the page draws the hand (the canvas is not blank), the time slider (moved with the
//! keyboard through WebDriver) changes the drawn hand, a trace plot appears, and the joint
//! positions the page computes equal the library's forward kinematics. The exported
//! `viewer.html` works from a file. Screenshots go to `target/test-artifacts/`.
//!
//! Drives Debian's `chromedriver` over the WebDriver HTTP API. Without a browser the test
//! skips with a message, unless `DEXHAND_REQUIRE_BROWSER=1` (set by `.ci/run`), where it
//! fails. `DEXHAND_CHROMIUM` and `DEXHAND_CHROMEDRIVER` override the binaries.

use base64::Engine;
use dexhand::kinematics::forward_kinematics;
use dexhand::record::Recording;
use dexhand::{HandData, HandModel};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn dexhand() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_dexhand"))
}

fn find_in_path(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for n in names {
            let p = dir.join(n);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// `$env` if set (and a file), else the first of `names` on `PATH`.
fn binary(env: &str, names: &[&str]) -> Option<PathBuf> {
    match std::env::var_os(env) {
        Some(p) => Some(PathBuf::from(p)).filter(|p| p.is_file()),
        None => find_in_path(names),
    }
}

/// The browser binaries, or `None` (after saying so) when the test should skip.
fn browser() -> Option<(PathBuf, PathBuf)> {
    let chromium = binary(
        "DEXHAND_CHROMIUM",
        &["chromium", "chromium-browser", "google-chrome"],
    );
    let driver = binary("DEXHAND_CHROMEDRIVER", &["chromedriver"]);
    match (chromium, driver) {
        (Some(c), Some(d)) => Some((c, d)),
        (c, d) => {
            let msg = format!(
                "headless browser test: chromium {} and chromedriver {} (install Debian's \
                 `chromium` and `chromium-driver`)",
                if c.is_some() { "found" } else { "NOT found" },
                if d.is_some() { "found" } else { "NOT found" },
            );
            if std::env::var("DEXHAND_REQUIRE_BROWSER").is_ok_and(|v| v == "1") {
                panic!("{msg}; DEXHAND_REQUIRE_BROWSER=1, so this is a failure");
            }
            // straight to stderr, past the test harness's capture, so the skip is seen
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), "SKIPPED: {msg}");
            None
        }
    }
}

/// A child process killed on drop.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A WebDriver session on a chromedriver child.
struct Browser {
    agent: ureq::Agent,
    base: String,
    session: String,
    _driver: Guard,
}

impl Browser {
    fn start(chromium: &Path, chromedriver: &Path) -> Self {
        let port = free_port();
        let driver = Guard(
            Command::new(chromedriver)
                .arg(format!("--port={port}"))
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("start chromedriver"),
        );
        let agent = ureq::AgentBuilder::new()
            .timeout(Duration::from_secs(60))
            .build();
        let base = format!("http://127.0.0.1:{port}");
        let start = Instant::now();
        loop {
            let ready = agent
                .get(&format!("{base}/status"))
                .call()
                .ok()
                .and_then(|r| r.into_json::<Value>().ok())
                .is_some_and(|v| v["value"]["ready"] == json!(true));
            if ready {
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "chromedriver did not become ready"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": chromium.to_string_lossy(),
                "args": ["--headless", "--no-sandbox", "--disable-gpu",
                         "--disable-background-networking", "--window-size=1400,850",
                         "--force-device-scale-factor=1"],
            },
        }}});
        let mut b = Browser {
            agent,
            base,
            session: String::new(),
            _driver: driver,
        };
        let v = b.post("/session", caps);
        b.session = v["sessionId"].as_str().expect("session id").to_string();
        b
    }

    fn request(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let url = format!("{}{}", self.base, path);
        let req = self.agent.request(method, &url);
        let res = match body {
            Some(b) => req.send_json(b),
            None => req.call(),
        };
        match res {
            Ok(r) => r.into_json::<Value>().expect("json reply")["value"].take(),
            Err(ureq::Error::Status(code, r)) => {
                panic!(
                    "webdriver {method} {path}: {code} {}",
                    r.into_string().unwrap_or_default()
                )
            }
            Err(e) => panic!("webdriver {method} {path}: {e}"),
        }
    }

    fn post(&self, path: &str, body: Value) -> Value {
        self.request("POST", path, Some(body))
    }

    fn session_path(&self, p: &str) -> String {
        format!("/session/{}{p}", self.session)
    }

    fn goto(&self, url: &str) {
        self.post(&self.session_path("/url"), json!({ "url": url }));
    }

    fn js(&self, script: &str) -> Value {
        self.post(
            &self.session_path("/execute/sync"),
            json!({ "script": script, "args": [] }),
        )
    }

    /// Waits until the page's viewer object exists (the page ran its scripts).
    fn wait_viewer(&self) {
        let start = Instant::now();
        while self.js("return !!window.dexhandViewer;") != json!(true) {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "the page never created window.dexhandViewer"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn element(&self, css: &str) -> String {
        let v = self.post(
            &self.session_path("/element"),
            json!({"using": "css selector", "value": css}),
        );
        v.as_object()
            .and_then(|o| o.values().next())
            .and_then(Value::as_str)
            .expect("element id")
            .to_string()
    }

    fn send_keys(&self, element: &str, text: &str) {
        self.post(
            &self.session_path(&format!("/element/{element}/value")),
            json!({ "text": text }),
        );
    }

    fn screenshot(&self, name: &str) -> PathBuf {
        let v = self.request("GET", &self.session_path("/screenshot"), None);
        let png = base64::engine::general_purpose::STANDARD
            .decode(v.as_str().expect("base64 screenshot"))
            .expect("decode screenshot");
        assert!(png.starts_with(b"\x89PNG"), "screenshot is a PNG");
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .parent()
            .expect("target dir")
            .join("test-artifacts");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, png).unwrap();
        eprintln!("screenshot: {}", path.display());
        path
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let url = format!("{}/session/{}", self.base, self.session);
            let _ = self.agent.delete(&url).call();
        }
    }
}

/// Pixels of canvas `id` that differ from its background (`bg`, summed |dr|+|dg|+|db| > 40).
const PAINTED: &str = r#"
const [id, bg] = arguments;
const c = document.getElementById(id);
const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
let n = 0;
for (let i = 0; i < d.length; i += 4) {
  if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 40) n++;
}
return { painted: n, total: c.width * c.height };
"#;

fn painted(b: &Browser, id: &str, bg: [u8; 3]) -> (u64, u64) {
    let v = b.post(
        &b.session_path("/execute/sync"),
        json!({ "script": PAINTED, "args": [id, bg] }),
    );
    (v["painted"].as_u64().unwrap(), v["total"].as_u64().unwrap())
}

/// Largest distance between the page's joint and tip positions for `frame` and the
/// library's FK of `model` at the recorded `q` (m).
fn page_fk_error(b: &Browser, rec: &Recording, model: &HandModel, run: usize, frame: usize) -> f64 {
    let g = b.js(&format!("return window.dexhandViewer.geometry({frame});"));
    let q = &rec.runs[run].q[frame];
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    let point = |v: &Value| -> [f64; 3] {
        let a = v.as_array().expect("point");
        [
            a[0].as_f64().unwrap(),
            a[1].as_f64().unwrap(),
            a[2].as_f64().unwrap(),
        ]
    };
    let joints = g["joints"].as_array().expect("joints");
    let tips = g["tips"].as_array().expect("tips");
    assert_eq!(joints.len(), model.dof());
    assert_eq!(tips.len(), model.n_tips());
    let mut worst: f64 = 0.0;
    for (j, p) in joints.iter().enumerate() {
        let p = point(p);
        let r = data.joint_origins[j];
        worst =
            worst.max(((p[0] - r.x).powi(2) + (p[1] - r.y).powi(2) + (p[2] - r.z).powi(2)).sqrt());
    }
    for (t, p) in tips.iter().enumerate() {
        let p = point(p);
        let r = data.tip_position(t);
        worst =
            worst.max(((p[0] - r.x).powi(2) + (p[1] - r.y).powi(2) + (p[2] - r.z).powi(2)).sqrt());
    }
    worst
}

fn run_dexhand(args: &[&str]) {
    let out = Command::new(dexhand()).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "dexhand {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `dexhand view DIR --port 0`: the child and the URL it prints.
fn serve(dir: &Path) -> (Guard, String) {
    let mut child = Command::new(dexhand())
        .arg("view")
        .arg(dir)
        .args(["--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let guard = Guard(child);
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://127.0.0.1:"))
        .unwrap_or_else(|| panic!("no URL in `{line}`"))
        .to_string();
    (guard, url)
}

#[test]
fn viewer_plays_a_closed_loop_run_in_headless_chromium() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    // 1.3 s: approach, touch and the start of the squeeze (contact forces in the last frames)
    run_dexhand(&[
        "run",
        "grasp-sphere-closed",
        "--duration",
        "1.3",
        "--no-plots",
        "--out",
        out,
    ]);
    let dir = tmp.path().join("grasp-sphere-closed");
    let rec = Recording::load(&dir).unwrap();
    let (_server, url) = serve(&dir);
    let b = Browser::start(&chromium, &chromedriver);
    b.goto(&url);
    b.wait_viewer();

    // the canvas is not blank: the hand covers a fair part of it
    let (n, total) = painted(&b, "scene", [251, 251, 252]);
    assert!(
        n * 50 > total,
        "scene canvas nearly blank: {n} of {total} pixels painted"
    );
    let frames = b
        .js("return window.dexhandViewer.frameCount();")
        .as_u64()
        .unwrap() as usize;
    assert_eq!(frames, rec.runs[0].frames());
    assert!(frames > 100, "{frames} frames");

    // what the page draws is the library's FK of the recorded joint angles
    let shadow = dexhand::model::builtin::shadow_hand();
    for f in [0, frames / 2, frames - 1] {
        let e = page_fk_error(&b, &rec, &shadow, 0, f);
        assert!(
            e < 1e-9,
            "frame {f}: page FK differs from the library by {e:.3e} m"
        );
    }

    // frame 0: fingertips drawn, no contact yet; keep its pixels and fingertip positions
    let before = b.js(
        "const v = window.dexhandViewer; const c = document.getElementById('scene');
         window.__before = c.getContext('2d').getImageData(0, 0, c.width, c.height).data.slice();
         return { frame: v.frame(), stats: v.sceneStats(), plot: v.plotStats() };",
    );
    assert_eq!(before["frame"], json!(0));
    assert_eq!(before["stats"]["tips"].as_array().unwrap().len(), 5);
    assert_eq!(before["stats"]["arrows"], json!(0), "no contact at t = 0");
    assert_eq!(before["stats"]["object"], json!("sphere"));
    assert!(before["stats"]["targets"].as_u64().unwrap() >= 4);

    // move the time slider like a user: focus it and press End
    let slider = b.element("#slider");
    b.send_keys(&slider, "\u{E010}");
    let after = b.js(
        "const v = window.dexhandViewer; const c = document.getElementById('scene');
         const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
         let changed = 0;
         for (let i = 0; i < d.length; i += 4) {
           if (Math.abs(d[i] - __before[i]) + Math.abs(d[i+1] - __before[i+1]) + Math.abs(d[i+2] - __before[i+2]) > 40) changed++;
         }
         return { frame: v.frame(), changed, stats: v.sceneStats(), plot: v.plotStats(),
                  slider: Number(document.getElementById('slider').value) };",
    );
    assert_eq!(
        after["frame"].as_u64().unwrap() as usize,
        frames - 1,
        "{after}"
    );
    assert_eq!(after["slider"].as_u64().unwrap() as usize, frames - 1);
    let changed = after["changed"].as_u64().unwrap();
    assert!(
        changed * 200 > total,
        "moving the slider changed only {changed} pixels"
    );
    let moved = before["stats"]["tips"]
        .as_array()
        .unwrap()
        .iter()
        .zip(after["stats"]["tips"].as_array().unwrap())
        .map(|(a, b)| {
            (a["x"].as_f64().unwrap() - b["x"].as_f64().unwrap())
                .hypot(a["y"].as_f64().unwrap() - b["y"].as_f64().unwrap())
        })
        .fold(0.0, f64::max);
    assert!(moved > 10.0, "fingertips moved {moved:.1} px on screen");
    assert!(
        after["stats"]["arrows"].as_u64().unwrap() >= 1,
        "contact-force arrows at the end: {after}"
    );

    // the trace plot: a signal is plotted, with the cursor following the slider
    assert!(before["plot"]["points"].as_u64().unwrap() > 100, "{before}");
    let (line_px, _) = painted(&b, "plot", [255, 255, 255]);
    assert!(line_px > 500, "plot canvas nearly blank: {line_px} pixels");
    assert!(
        after["plot"]["cursorX"].as_f64().unwrap()
            > before["plot"]["cursorX"].as_f64().unwrap() + 50.0,
        "the plot's cursor follows the time"
    );
    // pick another signal through the page's select element
    let picked = b.js(
        "const s = document.getElementById('signal-select');
         const o = Array.from(s.options).find(o => JSON.parse(o.value)[1] === 'FFJ3');
         s.value = o.value; s.dispatchEvent(new Event('change'));
         return { signal: window.dexhandViewer.signal(), plot: window.dexhandViewer.plotStats() };",
    );
    assert_eq!(picked["signal"], json!("FFJ3"));
    assert!(picked["plot"]["points"].as_u64().unwrap() > 100);
    b.screenshot("viewer-grasp-sphere-closed.png");

    // the exported page, from a file (no server, no network)
    run_dexhand(&["view", "--export", dir.to_str().unwrap()]);
    let file = dir.join("viewer.html");
    b.goto(&format!("file://{}", file.display()));
    b.wait_viewer();
    let (n, total) = painted(&b, "scene", [251, 251, 252]);
    assert!(
        n * 50 > total,
        "exported page: scene nearly blank ({n} of {total})"
    );
    let e = page_fk_error(&b, &rec, &shadow, 0, frames / 3);
    assert!(e < 1e-9, "exported page FK differs by {e:.3e} m");
    b.screenshot("viewer-exported.png");
}

#[test]
fn viewer_shows_a_chapter3_knob_turn_and_a_traces_only_control_run() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    run_dexhand(&[
        "scenario",
        "run",
        "knob-turn",
        "--quick",
        "--no-plots",
        "--out",
        out,
    ]);
    let ctl = tmp.path().join("control");
    run_dexhand(&[
        "control",
        "run",
        "hybrid-force",
        "--set",
        "duration=0.3",
        "--no-plots",
        "--out",
        ctl.to_str().unwrap(),
    ]);
    let knob = tmp.path().join("knob-turn");
    run_dexhand(&["view", "--export", knob.to_str().unwrap()]);
    let b = Browser::start(&chromium, &chromedriver);
    b.goto(&format!("file://{}", knob.join("viewer.html").display()));
    b.wait_viewer();
    let rec = Recording::load(&knob).unwrap();
    let model = dexhand_experiments::chapter3::ModelSource::Official
        .chains(&["FF", "TH"])
        .unwrap();
    let last = rec.runs[0].frames() - 1;
    let e = page_fk_error(&b, &rec, &model, 0, last);
    assert!(e < 1e-9, "knob-turn: page FK differs by {e:.3e} m");
    let s = b.js("window.dexhandViewer.setFrame(window.dexhandViewer.frameCount() - 1); return window.dexhandViewer.sceneStats();");
    assert_eq!(s["object"], json!("knob"));
    assert_eq!(s["tips"].as_array().unwrap().len(), 2);
    assert_eq!(s["targets"], json!(2));
    b.screenshot("viewer-knob-turn.png");

    // a single-joint control run has no hand: the page says so and plots its traces
    let (_server, url) = serve(&ctl.join("hybrid-force"));
    b.goto(&url);
    b.wait_viewer();
    let v = b.js("const v = window.dexhandViewer; return { geometry: v.geometry(0), stats: v.sceneStats(), plot: v.plotStats() };");
    assert_eq!(v["geometry"], Value::Null);
    assert_eq!(v["stats"]["tips"].as_array().unwrap().len(), 0);
    assert!(v["plot"]["points"].as_u64().unwrap() > 50, "{v}");
    b.screenshot("viewer-control-traces.png");
}
