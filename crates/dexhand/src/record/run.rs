//! One recorded run: its frames (time, joint angles, targets, contacts, object pose) and the
//! trace files that go with it.

use serde::{Deserialize, Serialize};

/// The object a run manipulates, at rest (per-frame motion is in
/// [`RecordedRun::object_position`] and [`RecordedRun::object_angle`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ObjectShape {
    /// A sphere.
    Sphere {
        /// Centre at rest, m, world frame.
        center: [f64; 3],
        /// Radius, m.
        radius: f64,
    },
    /// A cylindrical knob turning about its axis.
    Knob {
        /// Centre of the cylinder, m, world frame.
        center: [f64; 3],
        /// Unit axis (world frame); positive angles turn about it (right-hand rule).
        axis: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Half of the cylinder's length along the axis, m.
        half_length: f64,
    },
}

/// One fingertip contact in one frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactForce {
    /// Tip index (model tip order).
    pub tip: usize,
    /// Contact point, m, world frame.
    pub point: [f64; 3],
    /// Force of the object on the finger, N, world frame.
    pub force: [f64; 3],
}

/// A CSV file of the run's folder whose columns are traces of this run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TraceFile {
    /// File name inside the run's folder (a plain name: no directory part).
    pub file: String,
    /// The column that is the time axis (same unit as [`RecordedRun::time`]).
    pub time_column: String,
}

/// One run: a hand motion (when `model` is set) with its targets, contacts and object, and
/// its traces. Per-frame vectors are parallel to `time`; an empty per-frame vector means
/// "not recorded" (a traces-only run has only `time`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedRun {
    /// Legend label (method, table...).
    pub label: String,
    /// Index into [`super::Recording::models`]; `None`: no hand motion (traces only).
    pub model: Option<usize>,
    /// Unit of `time`: `s` for simulations, `iteration` for IK solves, `waypoint`, or the
    /// name of the trace's x column for traces-only runs.
    pub time_unit: String,
    /// Frames before decimation (see [`RecordedRun::decimate`]).
    pub recorded_frames: usize,
    /// Fingertip sphere radius, m (for drawing; `None`: the run has no contact model).
    #[serde(default)]
    pub tip_radius: Option<f64>,
    /// The object, if any.
    #[serde(default)]
    pub object: Option<ObjectShape>,
    /// `(frames)`, non-decreasing, in `time_unit`.
    pub time: Vec<f64>,
    /// `(frames x n)` rad or m: joint coordinates in model order (empty without a model).
    #[serde(default)]
    pub q: Vec<Vec<f64>>,
    /// `(frames x n_tips)` m, world frame: each tip's target, `None` for an untargeted tip.
    #[serde(default)]
    pub targets: Vec<Vec<Option<[f64; 3]>>>,
    /// `(frames)`: the touching fingertips and their forces.
    #[serde(default)]
    pub contacts: Vec<Vec<ContactForce>>,
    /// `(frames)` m: the object's centre when it moves (empty: it stays at rest).
    #[serde(default)]
    pub object_position: Vec<[f64; 3]>,
    /// `(frames)` rad: the knob's angle about its axis (empty: not turned).
    #[serde(default)]
    pub object_angle: Vec<f64>,
    /// CSV files of this run's traces.
    #[serde(default)]
    pub traces: Vec<TraceFile>,
}

impl RecordedRun {
    /// An empty run (push frames into the public vectors, then [`RecordedRun::decimate`]).
    pub fn new(
        label: impl Into<String>,
        model: Option<usize>,
        time_unit: impl Into<String>,
    ) -> Self {
        Self {
            label: label.into(),
            model,
            time_unit: time_unit.into(),
            recorded_frames: 0,
            tip_radius: None,
            object: None,
            time: Vec::new(),
            q: Vec::new(),
            targets: Vec::new(),
            contacts: Vec::new(),
            object_position: Vec::new(),
            object_angle: Vec::new(),
            traces: Vec::new(),
        }
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.time.len()
    }

    /// Adds a trace file (builder style).
    #[must_use]
    pub fn with_trace(mut self, file: impl Into<String>, time_column: impl Into<String>) -> Self {
        self.traces.push(TraceFile {
            file: file.into(),
            time_column: time_column.into(),
        });
        self
    }

    /// Keeps at most `max_frames` frames (at least 2 when there are 2 or more), evenly spread
    /// over the recorded ones and always the first and the last (see [`decimation_indices`]),
    /// in every per-frame vector; sets `recorded_frames` to the count before.
    pub fn decimate(&mut self, max_frames: usize) {
        let n = self.time.len();
        self.recorded_frames = self.recorded_frames.max(n);
        let keep = decimation_indices(n, max_frames);
        if keep.len() == n {
            return;
        }
        fn pick<T: Clone>(v: &mut Vec<T>, keep: &[usize], n: usize) {
            if v.len() == n {
                *v = keep.iter().map(|&i| v[i].clone()).collect();
            }
        }
        pick(&mut self.time, &keep, n);
        pick(&mut self.q, &keep, n);
        pick(&mut self.targets, &keep, n);
        pick(&mut self.contacts, &keep, n);
        pick(&mut self.object_position, &keep, n);
        pick(&mut self.object_angle, &keep, n);
    }
}

/// The indices kept when `n` samples are thinned to at most `max` (`max` is raised to 2):
/// `round(k (n - 1) / (m - 1))` for `k = 0..m`, `m = min(n, max)`; strictly increasing,
/// first 0, last `n - 1`. With `n <= max` every index is kept.
pub fn decimation_indices(n: usize, max: usize) -> Vec<usize> {
    let max = max.max(2);
    if n <= max {
        return (0..n).collect();
    }
    let m = max;
    (0..m)
        .map(|k| ((k as f64) * (n - 1) as f64 / (m - 1) as f64).round() as usize)
        .collect()
}
