//! End to end in headless Chromium: `dexhand view` serves a short closed-loop run; the page
//! draws the hand (three.js; the canvas is not blank where the hand is, read from
//! screenshots), the time slider (moved with the keyboard through WebDriver) changes the
//! drawn hand, a trace plot appears, and the joint positions the page computes equal the
//! library's forward kinematics. The exported `viewer.html` works from a file. With a model
//! file (`--model`: the official Shadow Hand URDF with its COLLADA meshes, the Menagerie
//! MJCF with its OBJ meshes, the Allegro URDF) the page loads every mesh (`data-meshes` is
//! `N/N`), served and exported; without one it draws the stick figure (`0/0`).
//! Screenshots go to `target/view-screenshots/`.
//!
//! Drives Debian's `chromedriver` over the WebDriver HTTP API. Without a browser the test
//! skips with a message, unless `DEXHAND_REQUIRE_BROWSER=1` (set by `.ci/run`), where it
//! fails. `DEXHAND_CHROMIUM` and `DEXHAND_CHROMEDRIVER` override the binaries. The tests
//! with model files skip (saying so) when the shared models are absent.

mod common;

use base64::Engine;
use dexhand::kinematics::forward_kinematics;
use dexhand::record::{RecordedRun, Recording, FILE_NAME};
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
                         "--enable-unsafe-swiftshader",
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

    /// Saves a screenshot of the window to `target/view-screenshots/NAME`.
    fn screenshot(&self, name: &str) -> PathBuf {
        let v = self.request("GET", &self.session_path("/screenshot"), None);
        save_png(v.as_str().expect("base64 screenshot"), name)
    }

    /// A screenshot of the 3D view, decoded in the page: the pixels of its central region
    /// that differ from the background, and a coarse grid of the whole view.
    fn scene_pixels(&self) -> ScenePixels {
        let id = self.element("#scene");
        let v = self.request(
            "GET",
            &self.session_path(&format!("/element/{id}/screenshot")),
            None,
        );
        let png = v.as_str().expect("base64 screenshot").to_string();
        let r = self.post(
            &self.session_path("/execute/async"),
            json!({ "script": DECODE_SCREENSHOT, "args": [png, BACKGROUND] }),
        );
        assert!(r.get("error").is_none(), "screenshot: {r}");
        ScenePixels {
            painted: r["painted"].as_u64().unwrap(),
            total: r["total"].as_u64().unwrap(),
            grid: r["grid"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect(),
        }
    }

    /// Waits until the page has loaded its meshes (`data-meshes` is set) and returns it.
    fn wait_meshes(&self) -> String {
        let start = Instant::now();
        loop {
            if let Some(m) = self
                .js("return document.body.dataset.meshes || null;")
                .as_str()
            {
                return m.to_string();
            }
            assert!(
                start.elapsed() < Duration::from_secs(120),
                "the page never set data-meshes: {}",
                self.js("return window.dexhandViewer && window.dexhandViewer.meshes();")
            );
            std::thread::sleep(Duration::from_millis(200));
        }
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

/// The 3D view's background colour.
const BACKGROUND: [u8; 3] = [251, 251, 252];

/// Decodes a base64 PNG in the page (`arguments`: png, background, callback): the pixels of
/// the central region (the middle half in each direction) that differ from the background
/// (summed |dr|+|dg|+|db| > 40), and a 48 x 32 grid of mean grey levels of the whole image.
const DECODE_SCREENSHOT: &str = r#"
const [png, bg, done] = arguments;
const img = new Image();
img.onerror = () => done({ error: 'the screenshot does not decode' });
img.onload = () => {
  const c = document.createElement('canvas');
  c.width = img.width; c.height = img.height;
  const ctx = c.getContext('2d');
  ctx.drawImage(img, 0, 0);
  const d = ctx.getImageData(0, 0, c.width, c.height).data;
  let painted = 0, total = 0;
  const gw = 48, gh = 32, grid = new Array(gw * gh).fill(0), count = new Array(gw * gh).fill(0);
  for (let y = 0; y < c.height; y++) {
    for (let x = 0; x < c.width; x++) {
      const i = 4 * (y * c.width + x);
      const g = Math.floor((x * gw) / c.width) + gw * Math.floor((y * gh) / c.height);
      grid[g] += (d[i] + d[i + 1] + d[i + 2]) / 3;
      count[g]++;
      if (x >= c.width / 4 && x < (3 * c.width) / 4 && y >= c.height / 4 && y < (3 * c.height) / 4) {
        total++;
        if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 40) painted++;
      }
    }
  }
  done({ painted, total, grid: grid.map((v, k) => v / Math.max(1, count[k])) });
};
img.src = 'data:image/png;base64,' + png;
"#;

/// What a screenshot of the 3D view shows.
struct ScenePixels {
    /// Central-region pixels that are not background.
    painted: u64,
    /// Central-region pixels.
    total: u64,
    /// Mean grey level per cell of a 48 x 32 grid.
    grid: Vec<f64>,
}

impl ScenePixels {
    /// Asserts that the hand covers at least `fraction` of the central region.
    fn assert_drawn(&self, fraction: f64, what: &str) {
        assert!(
            self.painted as f64 > fraction * self.total as f64,
            "{what}: the view is nearly blank where the hand is ({} of {} central pixels drawn)",
            self.painted,
            self.total
        );
    }

    /// Grid cells whose grey level differs by more than 20 from `other`'s.
    fn cells_changed(&self, other: &ScenePixels) -> usize {
        self.grid
            .iter()
            .zip(&other.grid)
            .filter(|(a, b)| (*a - *b).abs() > 20.0)
            .count()
    }
}

/// Writes a base64 PNG to `target/view-screenshots/NAME`.
fn save_png(b64: &str, name: &str) -> PathBuf {
    let png = base64::engine::general_purpose::STANDARD
        .decode(b64)
        .expect("decode screenshot");
    assert!(png.starts_with(b"\x89PNG"), "screenshot is a PNG");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("target dir")
        .join("view-screenshots");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, png).unwrap();
    eprintln!("screenshot: {}", path.display());
    path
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

/// Records `dexhand run grasp-sphere-closed` for 1.3 s (approach, touch and the start of the
/// squeeze: contact forces in the last frames) into `out`; returns the run folder.
fn record_grasp(out: &Path) -> PathBuf {
    let args = [
        "run",
        "grasp-sphere-closed",
        "--duration",
        "1.3",
        "--no-plots",
    ];
    common::run_into(&args, out);
    out.join("grasp-sphere-closed")
}

/// `dexhand view DIR --port 0 EXTRA...`: the child and the URL it prints.
fn serve(dir: &Path, extra: &[&str]) -> (Guard, String) {
    let mut child = Command::new(dexhand())
        .arg("view")
        .arg(dir)
        .args(["--port", "0"])
        .args(extra)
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
    let dir = record_grasp(tmp.path());
    let rec = Recording::load(&dir).unwrap();
    let (_server, url) = serve(&dir, &[]);
    let b = Browser::start(&chromium, &chromedriver);
    b.goto(&url);
    b.wait_viewer();

    // no model file: no meshes, the stick figure; the hand covers a fair part of the view
    assert_eq!(b.wait_meshes(), "0/0");
    let first = b.scene_pixels();
    first.assert_drawn(0.03, "stick figure");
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
    let before = b.js("const v = window.dexhandViewer;
         return { frame: v.frame(), stats: v.sceneStats(), plot: v.plotStats() };");
    assert_eq!(before["stats"]["parts"], json!(0), "no visual parts");
    assert_eq!(before["frame"], json!(0));
    assert_eq!(before["stats"]["tips"].as_array().unwrap().len(), 5);
    assert_eq!(before["stats"]["arrows"], json!(0), "no contact at t = 0");
    assert_eq!(before["stats"]["object"], json!("sphere"));
    assert!(before["stats"]["targets"].as_u64().unwrap() >= 4);

    // move the time slider like a user: focus it and press End
    let slider = b.element("#slider");
    b.send_keys(&slider, "\u{E010}");
    let after = b.js("const v = window.dexhandViewer;
         return { frame: v.frame(), stats: v.sceneStats(), plot: v.plotStats(),
                  slider: Number(document.getElementById('slider').value) };");
    assert_eq!(
        after["frame"].as_u64().unwrap() as usize,
        frames - 1,
        "{after}"
    );
    assert_eq!(after["slider"].as_u64().unwrap() as usize, frames - 1);
    let changed = b.scene_pixels().cells_changed(&first);
    assert!(
        changed >= 10,
        "moving the slider changed only {changed} grid cells"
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
    assert_eq!(b.wait_meshes(), "0/0");
    b.scene_pixels().assert_drawn(0.03, "exported page");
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
    let knob_turn = ["scenario", "run", "knob-turn", "--quick", "--no-plots"];
    common::run_into(&knob_turn, tmp.path());
    let ctl = tmp.path().join("control");
    let hybrid_force = [
        "control",
        "run",
        "hybrid-force",
        "--set",
        "duration=0.3",
        "--no-plots",
    ];
    common::run_into(&hybrid_force, &ctl);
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
    let (_server, url) = serve(&ctl.join("hybrid-force"), &[]);
    b.goto(&url);
    b.wait_viewer();
    let v = b.js("const v = window.dexhandViewer; return { geometry: v.geometry(0), stats: v.sceneStats(), plot: v.plotStats() };");
    assert_eq!(v["geometry"], Value::Null);
    assert_eq!(v["stats"]["tips"].as_array().unwrap().len(), 0);
    assert!(v["plot"]["points"].as_u64().unwrap() > 50, "{v}");
    b.screenshot("viewer-control-traces.png");
}

/// A run folder `root/NAME` recorded with `model`: 40 frames from 20 % to 70 % of each
/// joint's range (the fingers close).
fn write_sweep(root: &Path, name: &str, model: &HandModel) -> PathBuf {
    let mut rec = Recording::new(name, "tests/view_browser.rs");
    let m = rec.add_model(model);
    let mut run = RecordedRun::new("sweep", Some(m), "s");
    for k in 0..40 {
        let s = 0.2 + 0.5 * k as f64 / 39.0;
        run.time.push(k as f64 * 0.05);
        run.q.push(
            (0..model.dof())
                .map(|j| model.lower()[j] + s * (model.upper()[j] - model.lower()[j]))
                .collect(),
        );
    }
    rec.add_run(run);
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(FILE_NAME), rec.to_json().unwrap()).unwrap();
    dir
}

/// One page with a model file's meshes: every mesh loads (`data-meshes` = `N/N`, N > 0),
/// the hand is drawn where the camera looks, the wireframe toggle and the last frame change
/// the picture. Screenshots `NAME-*.png`. Returns N.
fn check_mesh_page(b: &Browser, url: &str, name: &str) -> usize {
    b.goto(url);
    b.wait_viewer();
    let meshes = b.wait_meshes();
    let state = b.js("return window.dexhandViewer.meshes();");
    eprintln!("{name}: meshes {state}");
    assert_eq!(state["failed"], json!([]), "{name}: {state}");
    let n = state["total"].as_u64().unwrap() as usize;
    assert!(n > 0, "{name}: no mesh to load");
    assert_eq!(meshes, format!("{n}/{n}"), "{name}");
    let stats = b.js("return window.dexhandViewer.sceneStats();");
    assert!(
        stats["parts"].as_u64().unwrap() >= n as u64,
        "{name}: {stats}"
    );
    let solid = b.scene_pixels();
    solid.assert_drawn(0.10, name);
    b.screenshot(&format!("{name}-solid.png"));
    b.js("window.dexhandViewer.display('wireframe');");
    let wire = b.scene_pixels();
    assert!(
        wire.cells_changed(&solid) >= 10,
        "{name}: the wireframe looks like the solid view"
    );
    b.screenshot(&format!("{name}-wireframe.png"));
    b.js("window.dexhandViewer.display('transparent');");
    b.screenshot(&format!("{name}-transparent.png"));
    b.js("window.dexhandViewer.display('solid'); window.dexhandViewer.setFrame(window.dexhandViewer.frameCount() - 1);");
    let last = b.scene_pixels();
    last.assert_drawn(0.10, name);
    assert!(
        last.cells_changed(&solid) >= 10,
        "{name}: the last frame looks like the first"
    );
    b.screenshot(&format!("{name}-last.png"));
    n
}

#[test]
fn viewer_draws_the_meshes_of_urdf_and_mjcf_hands_served_and_exported() {
    let Some((chromium, chromedriver)) = browser() else {
        return;
    };
    let Some(shared) = common::shared("the viewer's mesh tests") else {
        return;
    };
    let models = shared.join("models");
    let tmp = tempfile::tempdir().unwrap();
    // the built-in hand, with the official URDF (COLLADA meshes, package://) and the
    // Menagerie MJCF (OBJ meshes, classes, a world turned by the forearm's quaternion)
    let grasp = record_grasp(tmp.path());
    // the Allegro hand, recorded with its own URDF (OBJ meshes, relative paths)
    let allegro = models.join("dex-urdf/allegro_hand/allegro_hand_right.urdf");
    let allegro_model = dexhand::model::load_model(allegro.to_str().unwrap()).unwrap();
    let allegro_run = write_sweep(tmp.path(), "allegro-sweep", &allegro_model);
    let cases = [
        (
            "shadow-urdf",
            &grasp,
            models.join("sr_common/sr_hand_e3m5_right.urdf"),
        ),
        (
            "shadow-mjcf",
            &grasp,
            models.join("mujoco_menagerie/shadow_hand/right_hand.xml"),
        ),
        ("allegro-urdf", &allegro_run, allegro),
    ];
    let b = Browser::start(&chromium, &chromedriver);
    for (name, dir, model) in cases {
        let model = model.to_str().unwrap();
        let (_server, url) = serve(dir, &["--model", model]);
        let served = check_mesh_page(&b, &url, &format!("{name}-served"));
        if name == "shadow-urdf" {
            // the built-in hand's run as recorded: with meshes, the page's FK is still the
            // library's
            let rec = Recording::load(&grasp).unwrap();
            let shadow = dexhand::model::builtin::shadow_hand();
            let e = page_fk_error(&b, &rec, &shadow, 0, rec.runs[0].frames() / 2);
            assert!(e < 1e-9, "page FK differs by {e:.3e} m");
        }
        let out = Command::new(dexhand())
            .arg("view")
            .arg(dir)
            .args(["--export", "--model", model])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let said = String::from_utf8_lossy(&out.stdout);
        assert!(
            said.contains(&format!("{served} mesh files embedded")) && said.contains(" MB"),
            "{said}"
        );
        let file = format!("file://{}", dir.join("viewer.html").display());
        let exported = check_mesh_page(&b, &file, &format!("{name}-exported"));
        assert_eq!(served, exported, "{name}");
    }
    // --no-meshes: a small export with the stick figure
    run_dexhand(&[
        "view",
        grasp.to_str().unwrap(),
        "--export",
        "--no-meshes",
        "--model",
        models
            .join("sr_common/sr_hand_e3m5_right.urdf")
            .to_str()
            .unwrap(),
    ]);
    b.goto(&format!("file://{}", grasp.join("viewer.html").display()));
    b.wait_viewer();
    assert_eq!(b.wait_meshes(), "0/0");
    b.scene_pixels().assert_drawn(0.03, "--no-meshes");
    b.screenshot("shadow-no-meshes.png");
}
