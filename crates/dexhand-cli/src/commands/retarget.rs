//! `dexhand retarget`: human hand keypoints (JSON lines) to robot joint motion (JSON lines),
//! from a file or streamed line by line for teleoperation pipes.

use super::ModelArg;
use anyhow::{bail, Context};
use dexhand::retarget::{
    builtin_map, parse_frame, retarget_offline, BadFrame, FrameError, HandFrame, OfflineSettings,
    RetargetMap, RetargetMode, RetargetSettings, RetargetStep, Retargeter, RunSummary,
};
use dexhand::IkMethod;
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use serde_json::{json, Value};
use std::io::{BufRead, IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The longest input line accepted (bytes): a frame is about 1.5 kB.
const MAX_LINE_BYTES: usize = 1 << 16;

/// Frames between two progress lines on a terminal's stderr.
const PROGRESS_EVERY: usize = 1000;

/// Arguments of `dexhand retarget`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Input: one JSON object a line, {\"t\": s, \"keypoints\": [[x, y, z] x 21]} \
(MediaPipe order, metres, the wrist frame: x the palm normal, y from the little finger towards \
the thumb, z from the wrist towards the fingers). Output: one line per input line, {\"t\", \"q\": \
{joint: value}, \"tips\": [{\"name\", \"position\", \"target\"}], \"time_us\", \"status\", \
\"iterations\", \"held\"} (position mode also \"keypoint_of_tip\"); with --skip-bad a bad line gives \
{\"line\", \"status\": \"skipped\", \"error\"}. Exit status: 0 on success, 1 for a bad frame (without \
--skip-bad) or another error, 2 for a usage error."
)]
pub struct RetargetArgs {
    #[command(flatten)]
    pub model: ModelArg,
    /// Keypoint frames (JSON lines); `-` reads standard input line by line.
    #[arg(long, allow_hyphen_values = true)]
    pub input: String,
    /// Joint frames (JSON lines), written atomically at the end (kept in memory until then,
    /// about 1.5 kB a frame); `-` writes standard output, one line per input line, flushed.
    #[arg(long, allow_hyphen_values = true)]
    pub out: String,
    /// vector (origin-to-tip vectors, scaled), position (each tip follows its keypoint
    /// through one similarity transform), pinch (vectors, human pinches closed on the robot).
    #[arg(long, default_value = "vector")]
    pub mode: String,
    /// A TOML retargeting map (default: the built-in map recognised from the model's tip
    /// and joint names: Shadow Hand, Allegro, LEAP, Shadow-style five-finger hands).
    #[arg(long, value_name = "FILE.toml")]
    pub map: Option<PathBuf>,
    /// IK method (as `dexhand ik --method`).
    #[arg(long, default_value = "sdls")]
    pub method: String,
    /// IK iterations per frame (warm-started from the previous frame), 1..=10000.
    #[arg(long, default_value_t = RetargetSettings::default().iterations as u64,
          value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub iterations: u64,
    /// Ignore the model's joint velocity limits (the 0.3 rad bound per frame still holds).
    #[arg(long)]
    pub no_velocity_limits: bool,
    /// Print a summary as JSON: on standard output, or on standard error when the frames go
    /// to standard output; `--json FILE` writes it to FILE.
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "")]
    pub json: Option<String>,
    /// Track causally, frame by frame, also for a file input (standard input always is):
    /// without it a file is retargeted offline, with look-ahead inside the velocity limits
    /// (and position mode's transform fitted on the whole run); its time per frame is then
    /// the whole run's time over the frames.
    #[arg(long)]
    pub causal: bool,
    /// Keep going past a bad line: write {"line", "status": "skipped", "error"} for it.
    #[arg(long)]
    pub skip_bad: bool,
    /// Draw every joint's trajectory with its limits into STEM.png and STEM.svg.
    #[arg(long, value_name = "STEM")]
    pub plot: Option<PathBuf>,
}

/// The joint trajectories kept for `--plot`.
#[derive(Default)]
struct Trajectory {
    /// s, per frame.
    times: Vec<f64>,
    /// rad, per frame, in the model's joint order.
    q: Vec<Vec<f64>>,
}

impl Trajectory {
    fn push(trajectory: &mut Option<Self>, step: &RetargetStep) {
        if let Some(t) = trajectory {
            t.times.push(step.t);
            t.q.push(step.q.clone());
        }
    }
}

/// Where the frames go.
enum Sink {
    /// Standard output, a line at a time.
    Stdout(std::io::Stdout),
    /// A file, written atomically at the end.
    File(PathBuf, String),
}

impl Sink {
    fn line(&mut self, value: &impl Serialize) -> anyhow::Result<()> {
        let value = serde_json::to_string(value)?;
        match self {
            Self::Stdout(out) => {
                let mut out = out.lock();
                writeln!(out, "{value}")
                    .and_then(|()| out.flush())
                    .context("writing standard output")
            }
            Self::File(_, text) => {
                text.push_str(&value);
                text.push('\n');
                Ok(())
            }
        }
    }

    fn finish(self) -> anyhow::Result<()> {
        match self {
            Self::Stdout(_) => Ok(()),
            Self::File(path, text) => dexhand_report::write_text(&path, &text)
                .with_context(|| format!("writing {}", path.display())),
        }
    }
}

pub fn run(args: RetargetArgs) -> anyhow::Result<()> {
    let model = args.model.load()?;
    let mode: RetargetMode = args.mode.parse().context("--mode")?;
    let method = IkMethod::from_name(&args.method).with_context(|| {
        format!(
            "--method: unknown method '{}' (methods: {})",
            args.method,
            IkMethod::NAMES.join(", ")
        )
    })?;
    let map = match &args.map {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading map {}", path.display()))?;
            RetargetMap::from_toml(&text, &path.display().to_string())?
        }
        None => builtin_map(&model)?,
    };
    let settings = RetargetSettings {
        method,
        iterations: args.iterations as usize,
        velocity_limits: !args.no_velocity_limits,
        ..RetargetSettings::default()
    };
    let mut retargeter = Retargeter::new(&model, &map, mode, settings)?;
    let input_name = if args.input == "-" {
        "standard input".to_string()
    } else {
        args.input.clone()
    };
    let mut reader: Box<dyn BufRead> = if args.input == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let file =
            std::fs::File::open(&args.input).with_context(|| format!("reading {}", args.input))?;
        Box::new(std::io::BufReader::new(file))
    };
    let mut sink = if args.out == "-" {
        Sink::Stdout(std::io::stdout())
    } else {
        Sink::File(PathBuf::from(&args.out), String::new())
    };
    let keypoint_of_tip: Option<Value> = (mode == RetargetMode::Position).then(|| {
        let map = retargeter.map();
        Value::Object(
            map.tip
                .iter()
                .zip(&map.keypoint)
                .map(|(&t, &k)| (model.tip_names()[t].clone(), json!(k)))
                .collect(),
        )
    });
    let progress = args.input != "-" && std::io::stderr().is_terminal();
    let mut summary = RunSummary::new();
    let mut trajectory = args.plot.as_ref().map(|_| Trajectory::default());
    if args.input != "-" && !args.causal {
        let mut lines = Vec::new();
        let mut line = String::new();
        loop {
            let frame = match read_line(&mut reader, &mut line)
                .with_context(|| format!("reading {input_name}"))?
            {
                LineRead::End => break,
                LineRead::TooLong => Err(FrameError::Json {
                    message: format!("the line is longer than {MAX_LINE_BYTES} bytes"),
                }),
                LineRead::Line => parse_frame(line.trim_end()),
            };
            lines.push(frame);
        }
        retargeter = run_offline(
            &args,
            &model,
            &map,
            mode,
            settings,
            lines,
            &mut sink,
            &mut summary,
            &mut trajectory,
            keypoint_of_tip.as_ref(),
            &input_name,
        )?;
    } else {
        run_causal(
            &args,
            &model,
            &mut retargeter,
            &mut reader,
            &mut sink,
            &mut summary,
            &mut trajectory,
            keypoint_of_tip.as_ref(),
            &input_name,
            progress,
        )?;
    }
    sink.finish()?;
    if let (Some(stem), Some(t)) = (&args.plot, &trajectory) {
        dexhand_report::joint_trajectories_plot(
            stem,
            &t.times,
            model.joint_names(),
            &t.q,
            model.lower(),
            model.upper(),
        )
        .with_context(|| format!("--plot {}", stem.display()))?;
    }
    if let Some(target) = &args.json {
        let figures = summary.finish();
        let report = json!({
            "model": model.name(),
            "mode": mode.name(),
            "method": method.name(),
            "offline": args.input != "-" && !args.causal,
            "scale": retargeter.scale(),
            "translation": retargeter.translation().as_slice(),
            "figures": figures,
        });
        let text = serde_json::to_string_pretty(&report)?;
        match (target.as_str(), args.out.as_str()) {
            ("", "-") => eprintln!("{text}"),
            ("", _) => println!("{text}"),
            (path, _) => dexhand_report::write_text(Path::new(path), &format!("{text}\n"))
                .with_context(|| format!("writing {path}"))?,
        }
    }
    Ok(())
}

/// Retargets the parsed `lines` offline and writes one output line per input line.
#[allow(clippy::too_many_arguments)]
fn run_offline(
    args: &RetargetArgs,
    model: &dexhand::HandModel,
    map: &RetargetMap,
    mode: RetargetMode,
    settings: RetargetSettings,
    lines: Vec<Result<HandFrame, FrameError>>,
    sink: &mut Sink,
    summary: &mut RunSummary,
    trajectory: &mut Option<Trajectory>,
    keypoint_of_tip: Option<&Value>,
    input_name: &str,
) -> anyhow::Result<Retargeter> {
    let mut frames = Vec::with_capacity(lines.len());
    let mut line_of_frame = Vec::with_capacity(lines.len());
    // `None`: the line is a frame; `Some`: its error
    let mut errors: Vec<Option<FrameError>> = Vec::with_capacity(lines.len());
    for (i, line) in lines.into_iter().enumerate() {
        match line {
            Ok(f) => {
                frames.push(f);
                line_of_frame.push(i);
                errors.push(None);
            }
            Err(error) => errors.push(Some(error)),
        }
    }
    let start = Instant::now();
    let run = retarget_offline(
        model,
        map,
        mode,
        settings,
        OfflineSettings::default(),
        &frames,
    )?;
    let time_us = start.elapsed().as_secs_f64() * 1e6 / run.steps.len().max(1) as f64;
    for bad in run.rejected {
        errors[line_of_frame[bad.frame]] = Some(bad.error);
    }
    if let (false, Some((i, Some(error)))) = (
        args.skip_bad,
        errors.iter().enumerate().find(|(_, e)| e.is_some()),
    ) {
        bail!("{input_name} line {}: {}", i + 1, error);
    }
    let mut steps = run.steps.iter();
    for (i, error) in errors.iter().enumerate() {
        match error {
            None => {
                let Some(step) = steps.next() else { break };
                summary.add(&run.retargeter, step, time_us);
                Trajectory::push(trajectory, step);
                sink.line(&frame_line(
                    model,
                    &run.retargeter,
                    step,
                    time_us,
                    keypoint_of_tip,
                ))?;
            }
            Some(error) => {
                summary.add_bad_frame();
                sink.line(
                    &json!({"line": i + 1, "status": "skipped", "error": error.to_string()}),
                )?;
            }
        }
    }
    Ok(run.retargeter)
}

/// Retargets frame by frame, one output line per input line.
#[allow(clippy::too_many_arguments)]
fn run_causal(
    args: &RetargetArgs,
    model: &dexhand::HandModel,
    retargeter: &mut Retargeter,
    reader: &mut dyn BufRead,
    sink: &mut Sink,
    summary: &mut RunSummary,
    trajectory: &mut Option<Trajectory>,
    keypoint_of_tip: Option<&Value>,
    input_name: &str,
    progress: bool,
) -> anyhow::Result<()> {
    let mut line = String::new();
    let mut number = 0usize;
    loop {
        number += 1;
        let frame =
            match read_line(reader, &mut line).with_context(|| format!("reading {input_name}"))? {
                LineRead::End => break,
                LineRead::TooLong => Err(FrameError::Json {
                    message: format!("the line is longer than {MAX_LINE_BYTES} bytes"),
                }),
                LineRead::Line => parse_frame(line.trim_end()),
            };
        let step = frame.and_then(|f| {
            let start = Instant::now();
            retargeter.step(f.t, &f.keypoints)?;
            Ok(start.elapsed().as_secs_f64() * 1e6)
        });
        match step {
            Ok(time_us) => {
                let step = retargeter.last();
                summary.add(retargeter, step, time_us);
                Trajectory::push(trajectory, step);
                sink.line(&frame_line(
                    model,
                    retargeter,
                    step,
                    time_us,
                    keypoint_of_tip,
                ))?;
            }
            Err(error) => {
                let bad = BadFrame {
                    frame: number,
                    error,
                };
                if !args.skip_bad {
                    bail!("{input_name} line {}: {}", bad.frame, bad.error);
                }
                summary.add_bad_frame();
                sink.line(
                    &json!({"line": number, "status": "skipped", "error": bad.error.to_string()}),
                )?;
            }
        }
        if progress && number % PROGRESS_EVERY == 0 {
            eprint!("\r{number} frames");
        }
    }
    if progress && number > PROGRESS_EVERY {
        eprintln!();
    }
    Ok(())
}

/// How a read ended.
enum LineRead {
    /// A line is in the buffer.
    Line,
    /// The line was longer than [`MAX_LINE_BYTES`] (and has been read past).
    TooLong,
    /// End of input.
    End,
}

/// Reads one line into `line` (cleared first), at most [`MAX_LINE_BYTES`] of it kept.
fn read_line(mut reader: &mut dyn BufRead, line: &mut String) -> std::io::Result<LineRead> {
    line.clear();
    let n = (&mut reader)
        .take(MAX_LINE_BYTES as u64 + 1)
        .read_line(line)?;
    if n == 0 {
        return Ok(LineRead::End);
    }
    if line.len() > MAX_LINE_BYTES && !line.ends_with('\n') {
        // skip the rest of the long line
        let mut rest = Vec::new();
        reader.read_until(b'\n', &mut rest)?;
        return Ok(LineRead::TooLong);
    }
    Ok(LineRead::Line)
}

/// Joint values as a JSON object in the model's joint order.
struct Joints<'a> {
    names: &'a [String],
    values: &'a [f64],
}

impl Serialize for Joints<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.names.len()))?;
        for (name, value) in self.names.iter().zip(self.values) {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

/// One mapped tip of an output line.
#[derive(Serialize)]
struct TipLine<'a> {
    name: &'a str,
    position: &'a [f64],
    target: &'a [f64],
}

/// One output line, its fields in this order.
#[derive(Serialize)]
struct FrameLine<'a> {
    t: f64,
    q: Joints<'a>,
    tips: Vec<TipLine<'a>>,
    time_us: f64,
    status: &'static str,
    iterations: usize,
    held: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    keypoint_of_tip: Option<&'a Value>,
}

/// One output line.
fn frame_line<'a>(
    model: &'a dexhand::HandModel,
    retargeter: &'a Retargeter,
    step: &'a RetargetStep,
    time_us: f64,
    keypoint_of_tip: Option<&'a Value>,
) -> FrameLine<'a> {
    let tips = retargeter
        .map()
        .tip
        .iter()
        .enumerate()
        .map(|(i, &t)| TipLine {
            name: &model.tip_names()[t],
            position: step.tips[i].as_slice(),
            target: step.targets[i].as_slice(),
        })
        .collect();
    FrameLine {
        t: step.t,
        q: Joints {
            names: model.joint_names(),
            values: &step.q,
        },
        tips,
        time_us,
        status: step.status.as_str(),
        iterations: step.iterations,
        held: step.held,
        keypoint_of_tip,
    }
}
