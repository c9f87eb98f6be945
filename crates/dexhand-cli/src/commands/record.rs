//! The viewer's `recording.json` of each output folder (format: `dexhand::record`), built
//! from the results the subcommands already hold, next to the CSV files they write.
//!
//! What each kind of run records:
//! - chapter-3 IK scenarios: the model once, one run per method (per table), one frame per
//!   iteration (`q`, the targets), the sphere or the knob (turned with the fingers); the run's
//!   CSV as its trace;
//! - `svd-k-study` and `flops` (numerical studies) and the chapter-4 single-joint control
//!   runs: no hand motion, traces only (the slider moves the plot's cursor);
//! - closed-loop runs (`dexhand run`): the library's recording (measured joints, targets,
//!   contact forces, the object's motion) with `fingertips.csv`, `state.csv`, `motors.csv`.

use super::scenario::{slug, Output};
use anyhow::Result;
use dexhand::ik::Targets;
use dexhand::record::{
    decimation_indices, ObjectShape, RecordedRun, Recording, FILE_NAME, MAX_FRAMES,
};
use dexhand::HandModel;
use dexhand_experiments::chapter3::knob_turn::{Phase, TURN_DEG};
use dexhand_experiments::chapter3::SolveTrace;
use dexhand_experiments::chapter4::JointResult;
use std::path::Path;

/// Half length of the knob drawn for the chapter-3 `knob-turn` (the scenario has only the
/// contact circle), m.
const KNOB_HALF_LENGTH: f64 = 0.01;

/// Writes `dir/recording.json` atomically (compact JSON, checked first).
pub fn write_recording(dir: &Path, recording: &Recording) -> Result<()> {
    dexhand_report::write_text(&dir.join(FILE_NAME), &recording.to_json()?)?;
    Ok(())
}

/// `(tips)`: each tip's target, `None` when untargeted.
fn target_row(model: &HandModel, targets: &Targets) -> Vec<Option<[f64; 3]>> {
    (0..model.n_tips())
        .map(|k| targets.position(k).map(|p| [p.x, p.y, p.z]))
        .collect()
}

/// One IK solve: a frame per recorded iterate, the same targets throughout.
fn solve_run(
    label: String,
    model_index: usize,
    trace: &SolveTrace,
    targets: Vec<Option<[f64; 3]>>,
    csv: String,
) -> RecordedRun {
    let mut run =
        RecordedRun::new(label, Some(model_index), "iteration").with_trace(csv, "iteration");
    for (i, q) in trace.q.iter().enumerate() {
        run.time.push(i as f64);
        run.q.push(q.clone());
        run.targets.push(targets.clone());
    }
    run
}

/// A traces-only run over the x column `x_name` with values `x`.
fn traces_only(label: String, csv: String, x_name: &str, x: &[f64]) -> RecordedRun {
    let mut run = RecordedRun::new(label, None, x_name).with_trace(csv, x_name);
    run.recorded_frames = x.len();
    run.time = decimation_indices(x.len(), MAX_FRAMES)
        .into_iter()
        .map(|i| x[i])
        .collect();
    run
}

/// The recording of a chapter-3 scenario's output (file names as `scenario::write_files`).
pub fn scenario_recording(o: &Output) -> Result<Recording> {
    let name = o.name();
    let mut rec = Recording::new(name, format!("dexhand scenario run {name}"));
    match o {
        Output::Index(_, r, _) => {
            let m = rec.add_model(&r.task.model);
            let targets = target_row(&r.task.model, &r.task.targets()?);
            for t in &r.runs {
                let csv = format!("{}.csv", slug(&t.label));
                rec.add_run(solve_run(t.label.clone(), m, t, targets.clone(), csv));
            }
        }
        Output::Jla(r, _) => {
            for (prefix, (task, runs)) in [
                ("reachable_", &r.reachable),
                ("unreachable_", &r.unreachable),
            ] {
                let m = rec.add_model(&task.model);
                let targets = target_row(&task.model, &task.targets()?);
                for t in runs {
                    let label = format!("{}, {}", prefix.trim_end_matches('_'), t.label);
                    let csv = format!("{prefix}{}.csv", slug(&t.label));
                    rec.add_run(solve_run(label, m, t, targets.clone(), csv));
                }
            }
        }
        Output::Svd(r, _) => {
            for s in &r.studies {
                let size = format!("{}x{}", s.matrix.nrows(), s.matrix.ncols());
                let ks: Vec<f64> = s.rows.iter().map(|r| r.k as f64).collect();
                rec.add_run(traces_only(
                    format!("{size}: error against k"),
                    format!("k_study_{size}.csv"),
                    "k",
                    &ks,
                ));
                let index: Vec<f64> = (0..s.sigma.len()).map(|i| i as f64).collect();
                rec.add_run(traces_only(
                    format!("{size}: singular values"),
                    format!("sigma_{size}.csv"),
                    "index",
                    &index,
                ));
            }
        }
        Output::Grasp(gs, _) => {
            for g in gs {
                let m = rec.add_model(&g.task.model);
                let targets = target_row(&g.task.model, &g.task.targets()?);
                let table = g.task.source.name();
                for t in &g.runs {
                    let csv = format!("{table}_{}.csv", slug(&t.label));
                    let mut run =
                        solve_run(format!("{table}: {}", t.label), m, t, targets.clone(), csv);
                    run.object = Some(ObjectShape::Sphere {
                        center: g.task.centre,
                        radius: dexhand_experiments::chapter3::grasp_sphere::SPHERE_RADIUS,
                    });
                    rec.add_run(run);
                }
            }
        }
        Output::Knob(r, _) => {
            let m = rec.add_model(&r.model);
            let tips = [r.model.tip_index("fftip"), r.model.tip_index("thtip")];
            for k in &r.runs {
                let mut run = RecordedRun::new(k.label.clone(), Some(m), "waypoint")
                    .with_trace(format!("{}.csv", slug(&k.label)), "waypoint");
                run.object = Some(ObjectShape::Knob {
                    center: r.knob.centre,
                    axis: r.knob.axis,
                    radius: r.knob.radius,
                    half_length: KNOB_HALF_LENGTH,
                });
                for (i, w) in k.waypoints.iter().enumerate() {
                    run.time.push(i as f64);
                    run.q.push(w.q.clone());
                    let mut row = vec![None; r.model.n_tips()];
                    for (slot, tip) in tips.iter().enumerate() {
                        if let Some(t) = tip {
                            row[*t] = Some(w.targets[slot]);
                        }
                    }
                    run.targets.push(row);
                    // the knob turns with the fingers and keeps its angle while they re-grasp
                    let turned = match w.phase {
                        Phase::Approach => 0.0,
                        Phase::Turn => (w.cycle.saturating_sub(1)) as f64 * TURN_DEG + w.angle_deg,
                        Phase::Regrasp => w.cycle as f64 * TURN_DEG,
                    };
                    run.object_angle.push(turned.to_radians());
                }
                rec.add_run(run);
            }
        }
        Output::Flops(r, _) => {
            for t in &r.tables {
                let d: Vec<f64> = t.rows.iter().map(|r| r.d as f64).collect();
                rec.add_run(traces_only(
                    t.label.clone(),
                    format!("flops_{}x{}.csv", t.size, t.size),
                    "d",
                    &d,
                ));
            }
        }
    }
    Ok(rec)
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
pub fn closed_loop_recording(out: &dexhand_experiments::closed_loop::LoopOutput) -> Recording {
    let mut rec = out.recording.clone();
    for run in &mut rec.runs {
        for file in ["fingertips.csv", "state.csv", "motors.csv"] {
            run.traces.push(dexhand::record::TraceFile {
                file: file.into(),
                time_column: "t".into(),
            });
        }
    }
    rec
}
