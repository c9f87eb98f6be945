//! The viewer's `recording.json` of a chapter-3 experiment: the model once, one run per
//! method (per table), one frame per iteration (`q`, the targets), the sphere or the knob
//! (turned with the fingers), the run's CSV as its trace; the numerical studies (`svd-k-study`,
//! `flops`) traces only.

use super::{
    flops_stem, k_study_stem, knob_stem, sigma_stem, table_prefix, target_sets, trace_stem,
};
use crate::chapter3::grasp_sphere::{GraspResult, SPHERE_RADIUS};
use crate::chapter3::index::IndexResult;
use crate::chapter3::jla_norms::JlaNormsResult;
use crate::chapter3::knob_turn::{KnobResult, Phase, Waypoint, TURN_DEG};
use crate::chapter3::svd_k_study::SvdKStudyResult;
use crate::chapter3::{ExperimentError, ExperimentOutput, ExperimentResult, SolveTrace};
use crate::report::recording::traces_only;
use dexhand::ik::Targets;
use dexhand::record::{ObjectShape, RecordedRun, Recording};
use dexhand::HandModel;

/// Half length of the knob drawn for the chapter-3 `knob-turn` (the experiment has only the
/// contact circle), m.
const KNOB_HALF_LENGTH: f64 = 0.01;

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

/// The recording of a chapter-3 experiment's output (file names as its writers in
/// [`super`]).
///
/// # Errors
/// [`ExperimentError`] if a task's targets cannot be rebuilt.
pub fn scenario_recording(o: &ExperimentOutput) -> Result<Recording, ExperimentError> {
    let name = o.name();
    let mut rec = Recording::new(name, format!("dexhand scenario run {name}"));
    match &o.result {
        ExperimentResult::Index(r) => add_index(&mut rec, r)?,
        ExperimentResult::JlaNorms(r) => add_jla_norms(&mut rec, r)?,
        ExperimentResult::SvdKStudy(r) => add_svd_k_study(&mut rec, r),
        ExperimentResult::GraspSphere(gs) => {
            for g in gs {
                add_grasp(&mut rec, g)?;
            }
        }
        ExperimentResult::KnobTurn(r) => add_knob_turn(&mut rec, r),
        ExperimentResult::Flops(r) => {
            for t in &r.tables {
                let d: Vec<f64> = t.rows.iter().map(|r| r.d as f64).collect();
                let csv = format!("{}.csv", flops_stem(t));
                rec.add_run(traces_only(t.label.clone(), csv, "d", &d));
            }
        }
    }
    Ok(rec)
}

/// The index task: the model and one run per method.
fn add_index(rec: &mut Recording, r: &IndexResult) -> Result<(), ExperimentError> {
    let m = rec.add_model(&r.task.model);
    let targets = target_row(&r.task.model, &r.task.targets()?);
    for t in &r.runs {
        let csv = format!("{}.csv", trace_stem("", t));
        rec.add_run(solve_run(t.label.clone(), m, t, targets.clone(), csv));
    }
    Ok(())
}

/// Both target sets of `jla-norms`: a model and one run per order for each.
fn add_jla_norms(rec: &mut Recording, r: &JlaNormsResult) -> Result<(), ExperimentError> {
    for (prefix, (task, runs)) in target_sets(r) {
        let m = rec.add_model(&task.model);
        let targets = target_row(&task.model, &task.targets()?);
        for t in runs {
            let label = format!("{}, {}", prefix.trim_end_matches('_'), t.label);
            let csv = format!("{}.csv", trace_stem(prefix, t));
            rec.add_run(solve_run(label, m, t, targets.clone(), csv));
        }
    }
    Ok(())
}

/// Per matrix of `svd-k-study`: the errors against `k` and the singular values (traces only).
fn add_svd_k_study(rec: &mut Recording, r: &SvdKStudyResult) {
    for s in &r.studies {
        let size = format!("{}x{}", s.matrix.nrows(), s.matrix.ncols());
        let ks: Vec<f64> = s.rows.iter().map(|r| r.k as f64).collect();
        rec.add_run(traces_only(
            format!("{size}: error against k"),
            format!("{}.csv", k_study_stem(s)),
            "k",
            &ks,
        ));
        let index: Vec<f64> = (0..s.sigma.len()).map(|i| i as f64).collect();
        rec.add_run(traces_only(
            format!("{size}: singular values"),
            format!("{}.csv", sigma_stem(s)),
            "index",
            &index,
        ));
    }
}

/// One table of the sphere grasp: its model and one run per method, with the sphere.
fn add_grasp(rec: &mut Recording, g: &GraspResult) -> Result<(), ExperimentError> {
    let m = rec.add_model(&g.task.model);
    let targets = target_row(&g.task.model, &g.task.targets()?);
    let table = g.task.source.name();
    let prefix = table_prefix(g);
    for t in &g.runs {
        let csv = format!("{}.csv", trace_stem(&prefix, t));
        let mut run = solve_run(format!("{table}: {}", t.label), m, t, targets.clone(), csv);
        run.object = Some(ObjectShape::Sphere {
            center: g.task.centre,
            radius: SPHERE_RADIUS,
        });
        rec.add_run(run);
    }
    Ok(())
}

/// The knob turn: the model and one run per method, a frame per waypoint, the knob turning
/// with the fingers.
fn add_knob_turn(rec: &mut Recording, r: &KnobResult) {
    let m = rec.add_model(&r.model);
    let tips = [r.model.tip_index("fftip"), r.model.tip_index("thtip")];
    for k in &r.runs {
        let mut run = RecordedRun::new(k.label.clone(), Some(m), "waypoint")
            .with_trace(format!("{}.csv", knob_stem(k)), "waypoint");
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
            run.object_angle.push(knob_angle_deg(w).to_radians());
        }
        rec.add_run(run);
    }
}

/// The knob's angle at a waypoint, deg: it turns with the fingers and keeps its angle while
/// they re-grasp.
fn knob_angle_deg(w: &Waypoint) -> f64 {
    match w.phase {
        Phase::Approach => 0.0,
        Phase::Turn => (w.cycle.saturating_sub(1)) as f64 * TURN_DEG + w.angle_deg,
        Phase::Regrasp => w.cycle as f64 * TURN_DEG,
    }
}
