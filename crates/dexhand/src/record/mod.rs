//! Run recordings: what a viewer needs to play a run back, in one documented, versioned
//! file per output folder.
//!
//! # The format (`dexhand-recording`, version 1)
//!
//! A run's output folder holds [`FILE_NAME`] (`recording.json`), one compact JSON object:
//!
//! ```text
//! {
//!   "format": "dexhand-recording",      // always this string
//!   "version": 1,                       // readers reject other versions
//!   "title": "hand-grasp-sphere",       // what was run
//!   "source": "dexhand scenario run hand-grasp-sphere",
//!   "models": [ KinematicDescription ],  // each model once
//!   "runs": [ RecordedRun ]              // one or more runs (methods, tables...)
//! }
//! ```
//!
//! - A model ([`KinematicDescription`]) is the tree forward kinematics needs: the base
//!   placement, per joint `{name, parent, placement {translation, rotation}, motion, axis,
//!   lower, upper}` (parents first; rotations row-major; m and rad), per tip
//!   `{name, parent, offset}`.
//! - A run ([`RecordedRun`]) names its model by index (`null`: no hand motion, the run is
//!   its traces only), the unit of its time axis (`s`, `iteration`, `waypoint`, or the x
//!   column of a traces-only run), and holds per frame: `time`, `q` (joint coordinates in
//!   model order), `targets` (per tip `[x, y, z]` or `null`), `contacts` (touching tips with
//!   contact point and force on the finger, N), and, when the object moves,
//!   `object_position` / `object_angle`. `object` is the object at rest (a sphere, or a knob
//!   cylinder with axis, radius and half length), `tip_radius` the fingertip sphere radius
//!   of a contact model, `traces` the CSV files of the same folder whose columns are this
//!   run's signals (with the name of their time column).
//! - Units: SI (m, rad, s, N), world frame. Numbers are written in Rust's shortest
//!   round-trip form and read back exactly (the same `f64`).
//! - Size: runs are decimated to at most [`MAX_FRAMES`] frames, evenly spread and always
//!   with the first and last frame ([`RecordedRun::decimate`]); `recorded_frames` keeps the
//!   count before. The CSV traces keep their full resolution.
//!
//! [`Recording::from_json`] reads and checks a file ([`Recording::validate`]): a reader never
//! sees a recording whose frames disagree with its model.

mod description;
mod run;

pub use description::{
    JointDescription, JointMotion, KinematicDescription, Placement, TipDescription,
};
pub use run::{decimation_indices, ContactForce, ObjectShape, RecordedRun, TraceFile};

use crate::error::ModelError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The `format` field of every recording.
pub const FORMAT: &str = "dexhand-recording";
/// The version this library writes and reads.
pub const VERSION: u32 = 1;
/// The recording's file name inside a run's output folder.
pub const FILE_NAME: &str = "recording.json";
/// Largest number of frames a writer keeps per run.
pub const MAX_FRAMES: usize = 2000;

/// A recording could not be read, or it is inconsistent.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The folder has no recording.
    #[error("{dir} is not a dexhand run folder: it has no {FILE_NAME}")]
    Missing {
        /// The folder.
        dir: PathBuf,
    },
    /// The file could not be read.
    #[error("cannot read {path}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not JSON of the recording's shape.
    #[error("malformed recording")]
    Json(#[from] serde_json::Error),
    /// The `format` field is not [`FORMAT`].
    #[error("not a dexhand recording (format `{found}`, expected `{FORMAT}`)")]
    Format {
        /// The format found.
        found: String,
    },
    /// The version is not [`VERSION`].
    #[error("recording version {found} is not supported (this dexhand reads version {VERSION})")]
    Version {
        /// The version found.
        found: u32,
    },
    /// Some content is inconsistent (named by `context`).
    #[error("invalid recording: {context} has {what}")]
    Invalid {
        /// Where (run, model, field).
        context: String,
        /// What is wrong.
        what: String,
    },
    /// A recorded model does not build.
    #[error("invalid recording: model `{name}`")]
    Model {
        /// Model name.
        name: String,
        /// Cause.
        source: ModelError,
    },
}

impl RecordError {
    pub(crate) fn invalid(context: impl Into<String>, what: impl Into<String>) -> Self {
        Self::Invalid {
            context: context.into(),
            what: what.into(),
        }
    }
}

/// A recording: models (once each) and runs. See the module docs for the format.
///
/// # Examples
///
/// ```
/// use dexhand::model::builtin::shadow_hand;
/// use dexhand::record::{RecordedRun, Recording};
///
/// let hand = shadow_hand();
/// let mut rec = Recording::new("example", "a doc test");
/// let m = rec.add_model(&hand);
/// let mut run = RecordedRun::new("mid-range", Some(m), "s");
/// run.time.push(0.0);
/// run.q.push(hand.mid_range());
/// rec.add_run(run);
/// let text = rec.to_json().unwrap();        // what recording.json holds
/// assert_eq!(Recording::from_json(&text).unwrap(), rec);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// What was run (e.g. the scenario name).
    pub title: String,
    /// The command that produced it.
    pub source: String,
    /// Kinematic descriptions, referenced by index from the runs.
    pub models: Vec<KinematicDescription>,
    /// The runs.
    pub runs: Vec<RecordedRun>,
}

impl Recording {
    /// An empty recording of the current format and version.
    pub fn new(title: impl Into<String>, source: impl Into<String>) -> Self {
        Self {
            format: FORMAT.to_string(),
            version: VERSION,
            title: title.into(),
            source: source.into(),
            models: Vec::new(),
            runs: Vec::new(),
        }
    }

    /// The index of `model`'s description, adding it if no equal description is stored.
    pub fn add_model(&mut self, model: &crate::HandModel) -> usize {
        let d = KinematicDescription::from_model(model);
        match self.models.iter().position(|m| *m == d) {
            Some(i) => i,
            None => {
                self.models.push(d);
                self.models.len() - 1
            }
        }
    }

    /// Decimates `run` to [`MAX_FRAMES`] and adds it.
    pub fn add_run(&mut self, mut run: RecordedRun) {
        run.decimate(MAX_FRAMES);
        self.runs.push(run);
    }

    /// Compact JSON (the file's content).
    ///
    /// # Errors
    /// [`RecordError::Json`] (not expected for a valid recording; non-finite numbers would be
    /// written as `null` and are rejected by [`Recording::validate`] first).
    pub fn to_json(&self) -> Result<String, RecordError> {
        self.validate()?;
        Ok(serde_json::to_string(self)?)
    }

    /// Parses and checks a recording.
    ///
    /// # Errors
    /// [`RecordError::Json`], [`RecordError::Format`], [`RecordError::Version`], or what
    /// [`Recording::validate`] finds.
    pub fn from_json(text: &str) -> Result<Self, RecordError> {
        // format and version first, so that a future version fails with a clear message
        #[derive(Deserialize)]
        struct Header {
            format: Option<String>,
            version: Option<u32>,
        }
        let h: Header = serde_json::from_str(text)?;
        let format = h.format.unwrap_or_default();
        if format != FORMAT {
            return Err(RecordError::Format { found: format });
        }
        match h.version {
            Some(VERSION) => {}
            Some(found) => return Err(RecordError::Version { found }),
            None => {
                return Err(RecordError::invalid("the recording", "no `version` field"));
            }
        }
        let r: Recording = serde_json::from_str(text)?;
        r.validate()?;
        Ok(r)
    }

    /// Reads `dir/recording.json`.
    ///
    /// # Errors
    /// [`RecordError::Missing`] when the file does not exist, [`RecordError::Io`], or what
    /// [`Recording::from_json`] finds.
    pub fn load(dir: &Path) -> Result<Self, RecordError> {
        let path = dir.join(FILE_NAME);
        if !path.is_file() {
            return Err(RecordError::Missing {
                dir: dir.to_path_buf(),
            });
        }
        let text = std::fs::read_to_string(&path).map_err(|source| RecordError::Io {
            path: path.clone(),
            source,
        })?;
        Self::from_json(&text)
    }

    /// Checks the content: every model builds, every run names an existing model, every
    /// per-frame vector is empty or has one entry per frame, `q` rows have the model's
    /// length, targets one entry per tip, contact tips exist, every number is finite, time
    /// does not decrease, trace files are plain file names.
    ///
    /// # Errors
    /// [`RecordError::Invalid`] or [`RecordError::Model`], naming the run and field.
    pub fn validate(&self) -> Result<(), RecordError> {
        if self.format != FORMAT {
            return Err(RecordError::Format {
                found: self.format.clone(),
            });
        }
        if self.version != VERSION {
            return Err(RecordError::Version {
                found: self.version,
            });
        }
        for m in &self.models {
            m.to_model()?;
        }
        if self.runs.is_empty() {
            return Err(RecordError::invalid("the recording", "no runs"));
        }
        for (k, run) in self.runs.iter().enumerate() {
            validate_run(self, k, run)?;
        }
        Ok(())
    }
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn validate_run(rec: &Recording, k: usize, run: &RecordedRun) -> Result<(), RecordError> {
    let ctx = |field: &str| format!("run {k} (`{}`) {field}", run.label);
    let n = run.frames();
    if n == 0 {
        return Err(RecordError::invalid(ctx("time"), "no frames"));
    }
    if !finite(&run.time) {
        return Err(RecordError::invalid(ctx("time"), "a non-finite number"));
    }
    if let Some(i) = run.time.windows(2).position(|w| w[1] < w[0]) {
        return Err(RecordError::invalid(
            ctx("time"),
            format!("a decrease at frame {}", i + 1),
        ));
    }
    let len_ok = |len: usize, field: &str| {
        if len == 0 || len == n {
            Ok(())
        } else {
            Err(RecordError::invalid(
                ctx(field),
                format!("{len} entries for {n} frames"),
            ))
        }
    };
    len_ok(run.q.len(), "q")?;
    len_ok(run.targets.len(), "targets")?;
    len_ok(run.contacts.len(), "contacts")?;
    len_ok(run.object_position.len(), "object_position")?;
    len_ok(run.object_angle.len(), "object_angle")?;
    match run.model {
        None => {
            if !run.q.is_empty() || !run.targets.is_empty() || !run.contacts.is_empty() {
                return Err(RecordError::invalid(
                    ctx("model"),
                    "no model but joint angles, targets or contacts",
                ));
            }
        }
        Some(m) => {
            let model = rec.models.get(m).ok_or_else(|| {
                RecordError::invalid(
                    ctx("model"),
                    format!("index {m}, but there are {} models", rec.models.len()),
                )
            })?;
            if run.q.len() != n {
                return Err(RecordError::invalid(
                    ctx("q"),
                    "no joint angles for its model",
                ));
            }
            for (i, q) in run.q.iter().enumerate() {
                if q.len() != model.dof() {
                    return Err(RecordError::invalid(
                        ctx("q"),
                        format!(
                            "{} values at frame {i}, model `{}` has {} joints",
                            q.len(),
                            model.name,
                            model.dof()
                        ),
                    ));
                }
                if !finite(q) {
                    return Err(RecordError::invalid(
                        ctx("q"),
                        format!("a non-finite value at frame {i}"),
                    ));
                }
            }
            for (i, t) in run.targets.iter().enumerate() {
                if t.len() != model.n_tips() {
                    return Err(RecordError::invalid(
                        ctx("targets"),
                        format!(
                            "{} tips at frame {i}, the model has {}",
                            t.len(),
                            model.n_tips()
                        ),
                    ));
                }
                if !t.iter().flatten().all(|p| finite(p)) {
                    return Err(RecordError::invalid(
                        ctx("targets"),
                        format!("a non-finite value at frame {i}"),
                    ));
                }
            }
            for (i, cs) in run.contacts.iter().enumerate() {
                for c in cs {
                    if c.tip >= model.n_tips() {
                        return Err(RecordError::invalid(
                            ctx("contacts"),
                            format!("tip index {} at frame {i}", c.tip),
                        ));
                    }
                    if !finite(&c.point) || !finite(&c.force) {
                        return Err(RecordError::invalid(
                            ctx("contacts"),
                            format!("a non-finite value at frame {i}"),
                        ));
                    }
                }
            }
        }
    }
    if !run.object_position.iter().all(|p| finite(p)) || !finite(&run.object_angle) {
        return Err(RecordError::invalid(
            ctx("object motion"),
            "a non-finite value",
        ));
    }
    if let Some(r) = run.tip_radius {
        if !(r.is_finite() && r >= 0.0) {
            return Err(RecordError::invalid(
                ctx("tip_radius"),
                format!("the value {r}"),
            ));
        }
    }
    if let Some(o) = &run.object {
        let ok = match o {
            ObjectShape::Sphere { center, radius } => {
                finite(center) && *radius > 0.0 && radius.is_finite()
            }
            ObjectShape::Knob {
                center,
                axis,
                radius,
                half_length,
            } => {
                let norm = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
                finite(center)
                    && (norm - 1.0).abs() < 1e-6
                    && *radius > 0.0
                    && radius.is_finite()
                    && *half_length > 0.0
                    && half_length.is_finite()
            }
        };
        if !ok {
            return Err(RecordError::invalid(
                ctx("object"),
                "a non-finite or non-positive size, or a non-unit axis",
            ));
        }
    }
    for t in &run.traces {
        let plain = !t.file.is_empty()
            && Path::new(&t.file)
                .file_name()
                .is_some_and(|f| f == t.file.as_str())
            && t.file != ".."
            && t.file != ".";
        if !plain {
            return Err(RecordError::invalid(
                ctx("traces"),
                format!(
                    "the file name `{}`, which is not a plain name in the run folder",
                    t.file
                ),
            ));
        }
    }
    Ok(())
}
