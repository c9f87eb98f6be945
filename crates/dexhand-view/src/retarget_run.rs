//! A retargeted run as the page receives it: the retargeter's output file (one line per
//! input frame, [`crate::retarget_file`]) becomes a recording of one run on the robot model
//! it was solved for (the hand on each frame's `q`, each tip's target), its numbers become
//! traces (every joint angle, each tip's distance to its target, the solve time), and the
//! human keypoints of the input file, when given, are drawn beside the robot hand
//! ([`crate::human`]), matched to the output's frames by index.
//!
//! Joint and tip names are matched to the model's as [`HandModel::find_joint`] does (`FFJ3`
//! finds `rh_FFJ3`). Every joint needs a value on every frame that is not skipped, except a
//! mimic follower, which is derived from the independent joint it follows
//! ([`HandModel::follow`]). A skipped frame (no `q`) shows the
//! hand of the frame before it (of the first solved frame, at the start), leaves a gap in
//! the traces, and may have a bad keypoints line (no human hand is drawn on it).

use crate::human::{HumanHand, HumanPlacement};
use crate::retarget_file::{read_keypoints, read_output, KeypointLine, OutputLine, SKIPPED};
use crate::run_folder::{Signal, TraceData, ViewerData, TRACE_POINTS};
use crate::visuals::ModelGeometry;
use crate::ViewError;
use dexhand::record::{decimation_indices, RecordedRun, Recording, MAX_FRAMES};
use dexhand::HandModel;
use std::path::{Path, PathBuf};

/// What `dexhand view FILE.jsonl` shows: the output file, the input keypoints (optional) and
/// the robot model the run was solved for.
#[derive(Debug, Clone)]
pub struct RetargetSource {
    /// The retargeter's output (JSON lines).
    pub output: PathBuf,
    /// Its input, the human keypoints (JSON lines, the same number of frames).
    pub keypoints: Option<PathBuf>,
    /// The robot model of the run.
    pub model: HandModel,
}

/// The name of a file, for titles and messages.
fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

impl RetargetSource {
    /// Where `--export` writes the page: next to the output file, `NAME.viewer.html` for
    /// `NAME.jsonl`.
    pub fn export_path(&self) -> PathBuf {
        let stem = self
            .output
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "retarget".into());
        self.output.with_file_name(format!("{stem}.viewer.html"))
    }
}

/// The joint angles of each frame in model order (`None` for a skipped frame).
///
/// # Errors
/// [`ViewError::Line`] for a joint or tip name the model lacks, or a joint without a value.
fn joint_angles(
    source: &RetargetSource,
    lines: &[OutputLine],
) -> Result<Vec<Option<Vec<f64>>>, ViewError> {
    let model = &source.model;
    let bad = |line: usize, field: String, message: String| ViewError::Line {
        file: source.output.clone(),
        line,
        field,
        message,
    };
    // name -> index, once per distinct name
    let mut known: Vec<(String, usize)> = Vec::new();
    let mut rows = Vec::with_capacity(lines.len());
    for l in lines {
        let Some(pairs) = &l.q else {
            rows.push(None);
            continue;
        };
        let mut q = vec![f64::NAN; model.dof()];
        for (name, value) in pairs {
            let j = match known.iter().find(|(n, _)| n == name) {
                Some(&(_, j)) => j,
                None => {
                    let j = model.find_joint(name).map_err(|_| {
                        bad(
                            l.line,
                            format!("q.{name}"),
                            format!(
                                "is not a joint of the model `{}` (its joints: {})",
                                model.name(),
                                model.joint_names().join(", ")
                            ),
                        )
                    })?;
                    known.push((name.clone(), j));
                    j
                }
            };
            q[j] = *value;
        }
        for j in 0..q.len() {
            if q[j].is_nan() {
                if let Some(f) = model.follow(j).filter(|f| !q[f.leader].is_nan()) {
                    q[j] = f.value(q[f.leader]);
                }
            }
        }
        if let Some(j) = q.iter().position(|v| v.is_nan()) {
            return Err(bad(
                l.line,
                "q".into(),
                format!("has no value for the joint `{}`", model.joint_names()[j]),
            ));
        }
        rows.push(Some(q));
    }
    Ok(rows)
}

/// Per frame, each model tip's target and its distance to the tip's position (mm).
type TipFrames = Vec<(Vec<Option<[f64; 3]>>, Vec<f64>)>;

/// The tips of each frame in model order.
///
/// # Errors
/// [`ViewError::Line`] for a tip name the model lacks.
fn tip_frames(source: &RetargetSource, lines: &[OutputLine]) -> Result<TipFrames, ViewError> {
    let model = &source.model;
    let mut out = Vec::with_capacity(lines.len());
    for l in lines {
        let mut targets = vec![None; model.n_tips()];
        let mut errors = vec![f64::NAN; model.n_tips()];
        for (k, tip) in l.tips.iter().enumerate() {
            let t = model.find_tip(&tip.name).map_err(|_| ViewError::Line {
                file: source.output.clone(),
                line: l.line,
                field: format!("tips[{k}].name"),
                message: format!(
                    "is `{}`, not a fingertip of the model `{}` (its fingertips: {})",
                    tip.name,
                    model.name(),
                    model.tip_names().join(", ")
                ),
            })?;
            targets[t] = tip.target;
            if let (Some(p), Some(g)) = (tip.position, tip.target) {
                let d: f64 = (0..3).map(|i| (p[i] - g[i]).powi(2)).sum();
                errors[t] = d.sqrt() * 1e3;
            }
        }
        out.push((targets, errors));
    }
    Ok(out)
}

/// The run's traces: every joint angle (rad), each tip's distance to its target and their
/// largest (mm), the solve time (us); thinned to [`TRACE_POINTS`] rows.
fn traces(
    file: &str,
    model: &HandModel,
    lines: &[OutputLine],
    rows: &[Option<Vec<f64>>],
    tips: &TipFrames,
) -> TraceData {
    let keep = decimation_indices(lines.len(), TRACE_POINTS);
    let column = |f: &dyn Fn(usize) -> f64| keep.iter().map(|&i| f(i)).collect::<Vec<f64>>();
    let mut signals = vec![Signal {
        name: "max_error_mm".into(),
        values: column(&|i| {
            let e = &tips[i].1;
            e.iter()
                .copied()
                .filter(|x| !x.is_nan())
                .fold(f64::NAN, f64::max)
        }),
    }];
    for (t, name) in model.tip_names().iter().enumerate() {
        signals.push(Signal {
            name: format!("{name}_error_mm"),
            values: column(&|i| tips[i].1[t]),
        });
    }
    for (j, name) in model.joint_names().iter().enumerate() {
        signals.push(Signal {
            name: name.clone(),
            values: column(&|i| rows[i].as_ref().map_or(f64::NAN, |q| q[j])),
        });
    }
    signals.push(Signal {
        name: "time_us".into(),
        values: column(&|i| lines[i].time_us),
    });
    TraceData {
        file: file.to_string(),
        time_column: "t".into(),
        rows: lines.len(),
        time: column(&|i| lines[i].t),
        signals,
    }
}

impl ViewerData {
    /// Reads a retargeted run ([`RetargetSource`]) and puts the visuals of `geometry` on its
    /// model.
    ///
    /// # Errors
    /// What [`read_output`] and [`read_keypoints`] find; [`ViewError::Line`] for a joint or
    /// tip the model lacks or a joint without a value; [`ViewError::NoFrames`] when every
    /// frame is skipped; [`ViewError::FrameCount`] when the keypoints file has another
    /// number of frames.
    pub fn load_retarget(
        source: &RetargetSource,
        geometry: Option<&ModelGeometry>,
    ) -> Result<Self, ViewError> {
        let lines = read_output(&source.output)?;
        let rows = joint_angles(source, &lines)?;
        let tips = tip_frames(source, &lines)?;
        let Some(first) = rows.iter().flatten().next().cloned() else {
            return Err(ViewError::NoFrames {
                file: source.output.clone(),
                reason: "no frame with joint angles (every frame is skipped)",
            });
        };
        let name = file_name(&source.output);
        let model = &source.model;
        let mut recording = Recording::new(
            name.clone(),
            format!("retargeted run {name} on {}", model.name()),
        );
        let m = recording.add_model(model);
        let mut run = RecordedRun::new(name.clone(), Some(m), "s");
        let mut held = first;
        for ((l, q), (targets, _)) in lines.iter().zip(&rows).zip(&tips) {
            if let Some(q) = q {
                held.clone_from(q);
            }
            run.time.push(l.t);
            run.q.push(held.clone());
            run.targets.push(targets.clone());
        }
        let trace = traces(&name, model, &lines, &rows, &tips);
        let mut notes = Vec::new();
        let human = match &source.keypoints {
            None => None,
            Some(path) => {
                let read = read_keypoints(path)?;
                if read.len() != lines.len() {
                    return Err(ViewError::FrameCount {
                        keypoints: path.clone(),
                        keypoint_frames: read.len(),
                        output: source.output.clone(),
                        frames: lines.len(),
                    });
                }
                // a bad input line is an error unless the retargeter skipped its frame
                let mut frames = Vec::with_capacity(read.len());
                for (k, l) in read.into_iter().zip(&lines) {
                    match k {
                        Ok(k) => frames.push(Some(k)),
                        Err(_) if l.q.is_none() => frames.push(None),
                        Err(e) => return Err(e),
                    }
                }
                let good: Vec<KeypointLine> = frames.iter().flatten().cloned().collect();
                let apart = frames
                    .iter()
                    .zip(&lines)
                    .filter(|(k, l)| k.as_ref().is_some_and(|k| (k.t - l.t).abs() > 1e-6))
                    .count();
                if apart > 0 {
                    notes.push(format!(
                        "{}: the time of {apart} frames differs from {name}'s (frames are \
                         matched by index)",
                        file_name(path)
                    ));
                }
                let placement = HumanPlacement::beside(model, &good);
                Some(HumanHand::new(&frames, placement))
            }
        };
        let skipped = lines.iter().filter(|l| l.q.is_none()).count();
        if skipped > 0 {
            let frames = if skipped == 1 {
                "frame was"
            } else {
                "frames were"
            };
            notes.push(format!(
                "{skipped} {frames} skipped by the retargeter (`status: {SKIPPED}`): the hand \
                 holds the frame before"
            ));
        }
        let keep = decimation_indices(lines.len(), MAX_FRAMES);
        recording.add_run(run);
        recording
            .validate()
            .map_err(|source_error| ViewError::Recording {
                path: source.output.clone(),
                source: Box::new(source_error),
            })?;
        let human = human.map(|mut h| {
            h.keep(&keep);
            h
        });
        let frame_status = keep.iter().map(|&i| lines[i].status.clone()).collect();
        let mut data = Self::from_recording(name, recording, vec![vec![trace]], geometry);
        data.notes.extend(notes);
        data.human = human;
        data.frame_status = frame_status;
        Ok(data)
    }
}
