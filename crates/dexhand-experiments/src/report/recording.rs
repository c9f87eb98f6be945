//! The viewer's `recording.json` of each output folder (format: `dexhand::record`), built
//! from the results the runs return, next to the CSV files their writers produce.
//!
//! What each kind of run records (the chapter-3 experiments' in [`super::chapter3`]):
//! - chapter-3 IK experiments: the model once, one run per method (per table), one frame per
//!   iteration (`q`, the targets), the sphere or the knob (turned with the fingers); the run's
//!   CSV as its trace;
//! - `svd-k-study` and `flops` (numerical studies) and the chapter-4 single-joint control
//!   runs: no hand motion, traces only (the slider moves the plot's cursor);
//! - closed-loop runs: the library's recording (measured joints, targets, contact forces, the
//!   object's motion) with `fingertips.csv`, `state.csv`, `motors.csv`.

use super::WriteError;
use crate::chapter4::JointResult;
use crate::closed_loop::LoopOutput;
use dexhand::record::{
    decimation_indices, RecordedRun, Recording, TraceFile, FILE_NAME, MAX_FRAMES,
};
use std::path::Path;

/// The trace files of a closed-loop run, each over the column `t`.
const CLOSED_LOOP_TRACES: [&str; 3] = ["fingertips.csv", "state.csv", "motors.csv"];

/// Writes `dir/recording.json` atomically (compact JSON, checked first).
///
/// # Errors
/// [`WriteError::Recording`] for an inconsistent recording, [`WriteError::File`] if the file
/// cannot be written.
pub fn write_recording(dir: &Path, recording: &Recording) -> Result<(), WriteError> {
    dexhand_report::write_text(&dir.join(FILE_NAME), &recording.to_json()?)?;
    Ok(())
}

/// A traces-only run over the x column `x_name` with values `x`.
pub(super) fn traces_only(label: String, csv: String, x_name: &str, x: &[f64]) -> RecordedRun {
    let mut run = RecordedRun::new(label, None, x_name).with_trace(csv, x_name);
    run.recorded_frames = x.len();
    run.time = decimation_indices(x.len(), MAX_FRAMES)
        .into_iter()
        .map(|i| x[i])
        .collect();
    run
}

/// The recording of a chapter-4 single-joint run: traces only (`trace.csv` over `t`).
pub fn control_recording(title: &str, r: &JointResult) -> Recording {
    let mut rec = Recording::new(title, format!("dexhand control run {}", r.scenario));
    let t = r.trace.column("t").unwrap_or(&[]);
    let mut run = traces_only(r.scenario.clone(), "trace.csv".into(), "t", t);
    run.time_unit = "s".into();
    rec.add_run(run);
    rec
}

/// The closed-loop recording with its trace files.
pub fn closed_loop_recording(out: &LoopOutput) -> Recording {
    let mut rec = out.recording.clone();
    for run in &mut rec.runs {
        for file in CLOSED_LOOP_TRACES {
            run.traces.push(TraceFile {
                file: file.into(),
                time_column: "t".into(),
            });
        }
    }
    rec
}
