//! `knob-turn` (Fig. 3.15-3.17): one CSV (a row per waypoint) and figure per method; the
//! report section and the terminal summary.

use super::tables::verdict;
use super::traces::{iters, slug};
use crate::chapter3::knob_turn::{KnobResult, KnobRun, Phase, TURN_DEG};
use dexhand::HandModel;
use dexhand_report::{write_csv, Figure, LinePlot, ReportError, Series};
use std::path::Path;

/// The file stem of a method's files: the slug of its label.
pub(crate) fn knob_stem(run: &KnobRun) -> String {
    slug(&run.label)
}

/// The phase as a number of the CSV: 0 approach, 1 turn, 2 re-grasp.
fn phase_code(p: Phase) -> f64 {
    match p {
        Phase::Approach => 0.0,
        Phase::Turn => 1.0,
        Phase::Regrasp => 2.0,
    }
}

/// The first columns of the CSV; the joints (deg) follow.
const FIXED_COLUMNS: [&str; 7] = [
    "waypoint",
    "phase",
    "cycle",
    "angle_deg",
    "fftip_error_mm",
    "thtip_error_mm",
    "iterations",
];

/// The columns of one method's CSV, as `(names, columns)` of equal length, one row per
/// waypoint: waypoint, phase (0 approach, 1 turn, 2 re-grasp), cycle, finger angle (deg), the
/// two tips' errors (mm), IK iterations, then each joint (deg).
pub fn knob_columns(run: &KnobRun, joints: &[String]) -> (Vec<String>, Vec<Vec<f64>>) {
    let w = &run.waypoints;
    let mut names: Vec<String> = FIXED_COLUMNS.iter().map(|s| s.to_string()).collect();
    let mut cols = vec![
        iters(w.len()),
        w.iter().map(|p| phase_code(p.phase)).collect(),
        w.iter().map(|p| p.cycle as f64).collect(),
        w.iter().map(|p| p.angle_deg).collect(),
        w.iter().map(|p| p.errors[0] * 1e3).collect(),
        w.iter().map(|p| p.errors[1] * 1e3).collect(),
        w.iter().map(|p| p.iterations as f64).collect(),
    ];
    for (j, n) in joints.iter().enumerate() {
        names.push(format!("{n}_deg"));
        cols.push(w.iter().map(|p| p.q[j].to_degrees()).collect());
    }
    (names, cols)
}

/// Writes `STEM.csv` (and `STEM.png`/`.svg`) per method.
pub(super) fn write_files(dir: &Path, r: &KnobResult, plots: bool) -> Result<(), ReportError> {
    let joints = r.model.joint_names().to_vec();
    for run in &r.runs {
        let stem = knob_stem(run);
        let (names, cols) = knob_columns(run, &joints);
        write_csv(&dir.join(format!("{stem}.csv")), &names, &cols)?;
        if plots {
            knob_figure(run, &joints, &cols).write_png_svg(&dir.join(stem))?;
        }
    }
    Ok(())
}

/// The figure of one method from its CSV columns: tracking errors, the finger angle with
/// the phase, the joints.
fn knob_figure(run: &KnobRun, joints: &[String], cols: &[Vec<f64>]) -> Figure {
    let x = &cols[0];
    Figure::new(
        format!(
            "knob turn ({}), phase 0 approach / 1 turn / 2 re-grasp",
            run.label
        ),
        vec![
            LinePlot {
                title: "tracking error after each waypoint".into(),
                x_label: "waypoint".into(),
                y_label: "tip error (mm)".into(),
                series: vec![
                    Series::new("fftip", x.clone(), cols[4].clone()),
                    Series::new("thtip", x.clone(), cols[5].clone()),
                ],
            },
            LinePlot {
                title: "finger angle on the knob".into(),
                x_label: "waypoint".into(),
                y_label: "angle (deg)".into(),
                series: vec![
                    Series::new("angle", x.clone(), cols[3].clone()),
                    Series::new(
                        "phase x 10",
                        x.clone(),
                        cols[1].iter().map(|v| v * 10.0).collect(),
                    )
                    .dashed(),
                ],
            },
            LinePlot {
                title: "joint trajectories".into(),
                x_label: "waypoint".into(),
                y_label: "joint angle (deg)".into(),
                series: joints
                    .iter()
                    .enumerate()
                    .map(|(j, n)| {
                        Series::new(n.clone(), x.clone(), cols[FIXED_COLUMNS.len() + j].clone())
                    })
                    .collect(),
            },
        ],
    )
}

/// A number of a run's summary, NaN when missing.
fn figure_of(s: &serde_json::Value, key: &str) -> f64 {
    s[key].as_f64().unwrap_or(f64::NAN)
}

/// The range (deg) of wrist joint `joint` in a run's summary, 0 when missing.
fn wrist_range(s: &serde_json::Value, joint: &str) -> f64 {
    s["wrist_range_deg"][joint].as_f64().unwrap_or(0.0)
}

/// The report section: the knob, one row per method and the thesis's claims on the wrist.
pub(super) fn report_section(x: &KnobResult) -> String {
    let mut r = format!(
        "## `knob-turn` (Fig. 3.15-3.17)\n\nThumb and index with the wrist ({} joints) grasp a knob (contact circle radius {:.1} mm, centre {:.1?} mm, axis {:.3?}), turn it by {} deg, re-grasp (lift 8 mm, turn back, move in) and turn again, {} cycles. ![knob](knob-turn/reduced_esdls.png)\n\n| method | approach error (mm) | turn: max / mean error (mm) | re-grasp max error (mm) | wrist range WRJ2 / WRJ1 (deg) | iterations | limits |\n|---|---|---|---|---|---|---|\n",
        x.model.dof(),
        x.knob.radius * 1e3,
        x.knob.centre.map(|v| v * 1e3),
        x.knob.axis,
        TURN_DEG,
        x.cycles
    );
    for run in &x.runs {
        r.push_str(&method_row(run, &x.model));
    }
    if let Some(run) = x.runs.first() {
        let s = run.summary(&x.model);
        let w = wrist_range(&s, "WRJ2").max(wrist_range(&s, "WRJ1"));
        r.push_str(&format!(
            "\n- Thesis: \"the two joints of the wrist are involved in the performing of the task\" (a wrist joint moves by more than 1 deg with reduced ESDLS): {} ({w:.1} deg).\n",
            verdict(Some(w > 1.0))
        ));
        r.push_str(&format!(
            "- The turns are tracked within 0.1 mm at every waypoint with reduced ESDLS: {}.\n\n",
            verdict(Some(
                s["turn_max_error_mm"]
                    .as_f64()
                    .is_some_and(|e| e <= 0.1 + 1e-9)
            ))
        ));
    }
    r
}

/// One method's row of the report's table.
fn method_row(run: &KnobRun, model: &HandModel) -> String {
    let s = run.summary(model);
    format!(
        "| {} | {:.4} | {:.4} / {:.4} | {:.4} | {:.1} / {:.1} | {} | {} |\n",
        run.label,
        figure_of(&s, "approach_error_mm"),
        figure_of(&s, "turn_max_error_mm"),
        figure_of(&s, "turn_mean_error_mm"),
        figure_of(&s, "regrasp_max_error_mm"),
        wrist_range(&s, "WRJ2"),
        wrist_range(&s, "WRJ1"),
        s["total_iterations"],
        s["limits_ok"]
    )
}

/// The terminal summary: one line per method.
pub(super) fn summary_text(r: &KnobResult) -> String {
    let mut out = String::new();
    for run in &r.runs {
        let s = run.summary(&r.model);
        out.push_str(&format!(
            "  {:<16} approach {:.3} mm, turn max {:.3} mm, re-grasp max {:.3} mm, wrist range {:.1}/{:.1} deg, {} iterations\n",
            run.label,
            figure_of(&s, "approach_error_mm"),
            figure_of(&s, "turn_max_error_mm"),
            figure_of(&s, "regrasp_max_error_mm"),
            wrist_range(&s, "WRJ2"),
            wrist_range(&s, "WRJ1"),
            s["total_iterations"]
        ));
    }
    out
}
