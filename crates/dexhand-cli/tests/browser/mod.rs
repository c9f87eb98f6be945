//! The headless-browser harness of the viewer's browser tests: Debian's `chromedriver`
//! over the WebDriver HTTP API, screenshots decoded in the page, `dexhand view` as a child
//! process. Without a browser a test skips with a message, unless
//! `DEXHAND_REQUIRE_BROWSER=1`, where it fails.
#![allow(dead_code)]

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

pub fn dexhand() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_dexhand"))
}

pub fn find_in_path(names: &[&str]) -> Option<PathBuf> {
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
pub fn binary(env: &str, names: &[&str]) -> Option<PathBuf> {
    match std::env::var_os(env) {
        Some(p) => Some(PathBuf::from(p)).filter(|p| p.is_file()),
        None => find_in_path(names),
    }
}

/// The browser binaries, or `None` (after saying so) when the test should skip.
pub fn browser() -> Option<(PathBuf, PathBuf)> {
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
pub struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A WebDriver session on a chromedriver child.
pub struct Browser {
    agent: ureq::Agent,
    base: String,
    session: String,
    _driver: Guard,
}

impl Browser {
    pub fn start(chromium: &Path, chromedriver: &Path) -> Self {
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

    pub fn request(&self, method: &str, path: &str, body: Option<Value>) -> Value {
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

    pub fn post(&self, path: &str, body: Value) -> Value {
        self.request("POST", path, Some(body))
    }

    pub fn session_path(&self, p: &str) -> String {
        format!("/session/{}{p}", self.session)
    }

    pub fn goto(&self, url: &str) {
        self.post(&self.session_path("/url"), json!({ "url": url }));
    }

    pub fn js(&self, script: &str) -> Value {
        self.post(
            &self.session_path("/execute/sync"),
            json!({ "script": script, "args": [] }),
        )
    }

    /// Waits until the page's viewer object exists (the page ran its scripts).
    pub fn wait_viewer(&self) {
        let start = Instant::now();
        while self.js("return !!window.dexhandViewer;") != json!(true) {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "the page never created window.dexhandViewer"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    pub fn element(&self, css: &str) -> String {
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

    pub fn send_keys(&self, element: &str, text: &str) {
        self.post(
            &self.session_path(&format!("/element/{element}/value")),
            json!({ "text": text }),
        );
    }

    /// Saves a screenshot of the window to `target/view-screenshots/NAME`.
    pub fn screenshot(&self, name: &str) -> PathBuf {
        let v = self.request("GET", &self.session_path("/screenshot"), None);
        save_png(v.as_str().expect("base64 screenshot"), name)
    }

    /// A screenshot of the 3D view, decoded in the page: the pixels of its central region
    /// that differ from the background, and a coarse grid of the whole view.
    pub fn scene_pixels(&self) -> ScenePixels {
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
            purple: r["purple"].as_u64().unwrap(),
            grid: r["grid"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect(),
        }
    }

    /// Waits until the page has loaded its meshes (`data-meshes` is set) and returns it.
    pub fn wait_meshes(&self) -> String {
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
pub const BACKGROUND: [u8; 3] = [251, 251, 252];

/// Decodes a base64 PNG in the page (`arguments`: png, background, callback): the pixels of
/// the central region (the middle half in each direction) that differ from the background
/// (summed |dr|+|dg|+|db| > 40), the pixels of the whole image in the human hand's purple
/// (blue above green by more than 60, which no grey, orange or green of the robot hand
/// reaches), and a 48 x 32 grid of mean grey levels of the whole image.
pub const DECODE_SCREENSHOT: &str = r#"
const [png, bg, done] = arguments;
const img = new Image();
img.onerror = () => done({ error: 'the screenshot does not decode' });
img.onload = () => {
  const c = document.createElement('canvas');
  c.width = img.width; c.height = img.height;
  const ctx = c.getContext('2d');
  ctx.drawImage(img, 0, 0);
  const d = ctx.getImageData(0, 0, c.width, c.height).data;
  let painted = 0, total = 0, purple = 0;
  const gw = 48, gh = 32, grid = new Array(gw * gh).fill(0), count = new Array(gw * gh).fill(0);
  for (let y = 0; y < c.height; y++) {
    for (let x = 0; x < c.width; x++) {
      const i = 4 * (y * c.width + x);
      const g = Math.floor((x * gw) / c.width) + gw * Math.floor((y * gh) / c.height);
      grid[g] += (d[i] + d[i + 1] + d[i + 2]) / 3;
      count[g]++;
      if (d[i + 2] - d[i + 1] > 60) purple++;
      if (x >= c.width / 4 && x < (3 * c.width) / 4 && y >= c.height / 4 && y < (3 * c.height) / 4) {
        total++;
        if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 40) painted++;
      }
    }
  }
  done({ painted, total, purple, grid: grid.map((v, k) => v / Math.max(1, count[k])) });
};
img.src = 'data:image/png;base64,' + png;
"#;

/// What a screenshot of the 3D view shows.
pub struct ScenePixels {
    /// Central-region pixels that are not background.
    painted: u64,
    /// Central-region pixels.
    total: u64,
    /// Pixels in the human hand's purple.
    pub purple: u64,
    /// Mean grey level per cell of a 48 x 32 grid.
    grid: Vec<f64>,
}

impl ScenePixels {
    /// Asserts that the hand covers at least `fraction` of the central region.
    pub fn assert_drawn(&self, fraction: f64, what: &str) {
        assert!(
            self.painted as f64 > fraction * self.total as f64,
            "{what}: the view is nearly blank where the hand is ({} of {} central pixels drawn)",
            self.painted,
            self.total
        );
    }

    /// Grid cells whose grey level differs by more than 20 from `other`'s.
    pub fn cells_changed(&self, other: &ScenePixels) -> usize {
        self.grid
            .iter()
            .zip(&other.grid)
            .filter(|(a, b)| (*a - *b).abs() > 20.0)
            .count()
    }
}

/// Writes a base64 PNG to `target/view-screenshots/NAME`.
pub fn save_png(b64: &str, name: &str) -> PathBuf {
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
pub const PAINTED: &str = r#"
const [id, bg] = arguments;
const c = document.getElementById(id);
const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
let n = 0;
for (let i = 0; i < d.length; i += 4) {
  if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 40) n++;
}
return { painted: n, total: c.width * c.height };
"#;

pub fn painted(b: &Browser, id: &str, bg: [u8; 3]) -> (u64, u64) {
    let v = b.post(
        &b.session_path("/execute/sync"),
        json!({ "script": PAINTED, "args": [id, bg] }),
    );
    (v["painted"].as_u64().unwrap(), v["total"].as_u64().unwrap())
}

/// Largest distance between the page's joint and tip positions for `frame` and the
/// library's FK of `model` at the recorded `q` (m).
pub fn page_fk_error(
    b: &Browser,
    rec: &Recording,
    model: &HandModel,
    run: usize,
    frame: usize,
) -> f64 {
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

pub fn run_dexhand(args: &[&str]) {
    let out = Command::new(dexhand()).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "dexhand {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `dexhand view DIR --port 0 EXTRA...`: the child and the URL it prints.
pub fn serve(dir: &Path, extra: &[&str]) -> (Guard, String) {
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
