//! The demo's retargeting: human hand keypoints onto the built-in hand, through
//! `dexhand retarget` itself. The input is the recording of a real hand that the shared folder
//! ships (`$DEXHAND_SHARED` or `../shared`: `data/retarget/mediapipe_right_hand.jsonl`), or,
//! without it, a generated hand moving open -> fist -> open -> pinch -> open.

use super::retarget::RetargetArgs;
use anyhow::{Context, Result};
use clap::Parser;
use dexhand::retarget::HumanHand;
use dexhand_report::write_text;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The shipped recording, relative to the shared folder.
const SHIPPED_FRAMES: &str = "data/retarget/mediapipe_right_hand.jsonl";

/// Frame rate and seconds per move of the generated hand.
const GENERATED_FPS: f64 = 30.0;
const GENERATED_MOVE_S: f64 = 1.5;

/// `dexhand retarget`'s arguments parsed from a list, so the demo runs the command as a user
/// would (and takes every default the command has).
#[derive(Parser)]
struct RetargetCommand {
    #[command(flatten)]
    args: RetargetArgs,
}

/// What the demo's retargeting did.
pub struct RetargetDemo {
    /// Where the keypoints came from (for the report).
    pub source: String,
    /// The keypoint file.
    pub input: PathBuf,
    /// The joint frames written.
    pub output: PathBuf,
    /// The command's JSON summary.
    pub summary: Value,
    /// The joint trajectories' PNG, if drawn.
    pub plot: Option<PathBuf>,
}

/// Retargets the demo's keypoints onto the built-in hand (vector mode) into `dir`, with the
/// joint trajectories' plot when `plots`.
pub fn run(dir: &Path, plots: bool) -> Result<RetargetDemo> {
    let (input, source) = match shipped_frames() {
        Some(path) => (
            path,
            "the shared folder's recording of a real human hand (MediaPipe)",
        ),
        None => {
            let path = dir.join("human.jsonl");
            let mut text = String::new();
            for frame in HumanHand::new().open_fist_pinch(GENERATED_FPS, GENERATED_MOVE_S) {
                let keypoints: Vec<[f64; 3]> =
                    frame.keypoints.iter().map(|k| [k.x, k.y, k.z]).collect();
                let _ = writeln!(text, "{}", json!({"t": frame.t, "keypoints": keypoints}));
            }
            write_text(&path, &text).with_context(|| format!("writing {}", path.display()))?;
            (
                path,
                "a generated human hand moving open, fist, pinch (no shared folder found)",
            )
        }
    };
    let output = dir.join("shadow-vector.jsonl");
    let summary_path = dir.join("summary.json");
    let plot = dir.join("joint_trajectories");
    let mut argv = vec![
        "retarget".as_ref(),
        "--model".as_ref(),
        "shadow".as_ref(),
        "--mode".as_ref(),
        "vector".as_ref(),
        "--input".as_ref(),
        input.as_os_str(),
        "--out".as_ref(),
        output.as_os_str(),
        "--json".as_ref(),
        summary_path.as_os_str(),
    ];
    if plots {
        argv.extend(["--plot".as_ref(), plot.as_os_str()]);
    }
    let command = RetargetCommand::try_parse_from(argv).context("the demo's retarget arguments")?;
    super::retarget::run(command.args).context("retarget")?;
    let text = std::fs::read_to_string(&summary_path)
        .with_context(|| format!("reading {}", summary_path.display()))?;
    let summary = serde_json::from_str(&text)
        .with_context(|| format!("reading {}", summary_path.display()))?;
    Ok(RetargetDemo {
        source: source.to_string(),
        input,
        output,
        summary,
        plot: plots.then(|| plot.with_extension("png")),
    })
}

/// The shipped recording, if the shared folder is found.
fn shipped_frames() -> Option<PathBuf> {
    let shared = std::env::var_os("DEXHAND_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared"));
    let path = shared.join(SHIPPED_FRAMES);
    path.is_file().then_some(path)
}

impl RetargetDemo {
    /// The overview line: what the retargeting did, in the summary's figures.
    pub fn works_line(&self) -> String {
        let f = &self.summary["figures"];
        let number = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
        format!(
            "`retarget` (the built-in hand, vector mode, {} frames of {}): median {:.0} us a frame, {} joint-limit violations, {} jumps over 0.3 rad, fastest joint {:.2} rad/s (limit {:.2}), mean vector angle error {:.2} deg",
            f["frames"],
            self.source,
            number(&f["time_us"]["median"]),
            f["limit_violations"],
            f["jumps_over_0_3_rad"],
            number(&f["largest_speed"]["speed"]),
            number(&f["largest_speed"]["limit"]),
            number(&f["vector_angle_error_deg"]["mean"]),
        )
    }

    /// The report's section: the figures and how to watch the run.
    pub fn markdown(&self, out: &Path) -> String {
        let relative = |p: &Path| {
            p.strip_prefix(out)
                .map_or_else(|_| p.display().to_string(), |r| r.display().to_string())
        };
        let plot = self.plot.as_ref().map_or(String::new(), |p| {
            format!(" ![joint trajectories]({})", relative(p))
        });
        format!(
            "\n# Retargeting: a human hand onto the built-in hand\n\nKeypoints: {} (`{}`). Joint frames: `{}`; summary: `{}`. Watch it beside the human hand: `dexhand view {} --keypoints {}`.{plot}\n\n```json\n{}\n```\n",
            self.source,
            self.input.display(),
            relative(&self.output),
            relative(&self.output.with_file_name("summary.json")),
            self.output.display(),
            self.input.display(),
            serde_json::to_string_pretty(&self.summary["figures"]).unwrap_or_default(),
        )
    }
}
