//! Report files of the closed-loop runs (`dexhand run NAME`): the three trace CSVs,
//! `summary.json`, the figure, the Markdown report section and the terminal summary. The
//! viewer's `recording.json` is written beside them by the caller, from
//! [`LoopOutput::recording`] with these CSV files listed as its traces.

use crate::closed_loop::ensemble::Ensemble;
use crate::closed_loop::{LoopOutput, Summary};
use dexhand::control::Trace;
use dexhand_report::{write_csv, write_json, Figure, LinePlot, ReportError, Series};
use std::fmt::Write as _;
use std::path::Path;

/// Per-motor trace file ([`crate::closed_loop::trace::MOTOR_TRACE`]).
pub const MOTORS_CSV: &str = "motors.csv";
/// Per-fingertip trace file ([`crate::closed_loop::trace::TIP_TRACE`]).
pub const FINGERTIPS_CSV: &str = "fingertips.csv";
/// Joints, object and loop trace file ([`crate::closed_loop::trace::STATE_TRACE`]).
pub const STATE_CSV: &str = "state.csv";
/// The summary file.
pub const SUMMARY_JSON: &str = "summary.json";
/// Stem of the figure (`.png` and `.svg`).
pub const FIGURE_STEM: &str = "closed_loop";

/// Writes the traces and the summary into `dir` (created if needed), and the figure when
/// `plots`.
pub fn write_outputs(dir: &Path, out: &LoopOutput, plots: bool) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    for (file, trace) in [
        (MOTORS_CSV, &out.motors),
        (FINGERTIPS_CSV, &out.tips),
        (STATE_CSV, &out.state),
    ] {
        write_csv(&dir.join(file), &trace.names, &trace.columns)?;
    }
    write_json(&dir.join(SUMMARY_JSON), &out.summary)?;
    if plots {
        figure(out).write_png_svg(&dir.join(FIGURE_STEM))?;
    }
    Ok(())
}

/// The column `col` of `trace` against `t`, dashed or not (`None` without that column).
fn series(trace: &Trace, col: &str, legend: &str, dashed: bool) -> Option<Series> {
    let t = trace.column("t")?.to_vec();
    let y = trace.column(col)?.to_vec();
    let s = Series::new(legend, t, y);
    Some(if dashed { s.dashed() } else { s })
}

fn panel(title: &str, y_label: &str, series: Vec<Option<Series>>) -> LinePlot {
    LinePlot {
        title: title.to_string(),
        x_label: "t (s)".to_string(),
        y_label: y_label.to_string(),
        series: series.into_iter().flatten().collect(),
    }
}

/// The run's figure: fingertip forces and errors, motor references and joints of FFJ3, FFJ0
/// and THJ5, the knob's angle (knob task) and the tick latency.
pub fn figure(out: &LoopOutput) -> Figure {
    let tips = ["fftip", "mftip", "rftip", "thtip"];
    let mut force = Vec::new();
    let mut error = Vec::new();
    for tip in tips {
        force.push(series(&out.tips, &format!("{tip}_force"), tip, false));
        error.push(series(&out.tips, &format!("{tip}_error"), tip, false));
    }
    force.push(series(&out.tips, "fftip_force_ref", "F* reference", true));
    let mut motors = Vec::new();
    for m in ["FFJ3", "FFJ0", "THJ5"] {
        motors.push(series(
            &out.motors,
            &format!("{m}_ref"),
            &format!("{m} ref"),
            true,
        ));
        motors.push(series(&out.motors, &format!("{m}_joint"), m, false));
    }
    let mut panels = vec![
        panel("fingertip normal force", "force (N)", force),
        panel("fingertip tracking error", "error (m)", error),
        panel("motor references and joint angles", "angle (rad)", motors),
    ];
    if out.summary.knob_angle_asked_rad.is_some() {
        panels.push(panel(
            "knob",
            "angle (rad)",
            vec![series(&out.state, "knob_angle", "knob angle", false)],
        ));
    }
    panels.push(panel(
        "tick latency",
        "latency (s)",
        vec![series(&out.state, "latency", "latency", false)],
    ));
    Figure::new(format!("{} (closed loop)", out.name), panels)
}

/// The report section of one closed-loop run: what it did and its key figures, beside its plot
/// (`rel_dir` relative to the report).
pub fn report_section(out: &LoopOutput, rel_dir: &str) -> String {
    let s = &out.summary;
    let mut text = format!(
        "\n# The whole hand in one loop (`{}`)\n\n{}: IK `{}` at {} Hz, 20 tendon-driven actuators \
         (fine step {} us), compliant fingertip contacts. ![closed loop]({rel_dir}/{FIGURE_STEM}.png)\n\n\
         | figure | value |\n|---|---|\n",
        s.scenario,
        s.description,
        s.ik_method,
        s.ik_rate_hz,
        s.plant_dt_s * 1e6,
    );
    text.push_str(&format!(
        "| simulated / wall | {:.2} s / {:.2} s ({:.1} x real time) |\n",
        s.simulated_s, s.wall_s, s.real_time_factor
    ));
    text.push_str(&format!(
        "| tick latency median / p99 / max | {:.1} / {:.1} / {:.1} us |\n",
        s.latency.median_s * 1e6,
        s.latency.p99_s * 1e6,
        s.latency.max_s * 1e6
    ));
    text.push_str(&format!(
        "| tip error, free motion rms (max) | {:.2} mm ({:.2} mm) |\n",
        s.tip_error_free_rms_m * 1e3,
        s.tip_error_free_max_m * 1e3
    ));
    if let (Some(mean), Some(max)) = (s.force_mean_abs_error_n, s.force_max_abs_error_n) {
        text.push_str(&format!(
            "| force {:.2} N: mean / max abs error (from t = {:.2} s) | {:.3} / {:.3} N |\n",
            s.force_reference_n,
            s.force_window_start_s.unwrap_or(0.0),
            mean,
            max
        ));
    }
    if let (Some(a), Some(b)) = (s.knob_angle_asked_rad, s.knob_angle_achieved_rad) {
        text.push_str(&format!(
            "| knob asked / achieved | {:.2} / {:.2} deg |\n",
            a.to_degrees(),
            b.to_degrees()
        ));
    }
    if !s.force.is_empty() {
        text.push_str(&format!(
            "| contact losses in the hold | {} |\n",
            contact_losses(s)
        ));
    }
    let fastest = &s.fastest_reference;
    text.push_str(&format!(
        "| fastest joint reference | {} {:.2} rad/s (limit {:.1}) |\n",
        fastest.joint, fastest.speed_rad_s, fastest.limit_rad_s
    ));
    text.push_str(&format!(
        "| peak contact force | {:.2} N |\n| max J1 - J2 | {:.1e} rad |\n",
        s.peak_force_n, s.max_coupling_violation_rad
    ));
    text
}

/// `TIP N, ...`: the contact losses of each grasping tip over the hold.
fn contact_losses(s: &Summary) -> String {
    let losses: Vec<String> = s
        .force
        .iter()
        .map(|f| format!("{} {}", f.tip, f.contact_losses))
        .collect();
    losses.join(", ")
}

/// The terminal summary of a run written to `dir`: one line per topic, each ending in a
/// newline.
pub fn terminal_summary(out: &LoopOutput, dir: &Path) -> String {
    let s = &out.summary;
    let mut text = String::new();
    // writing into a String cannot fail
    let _ = writeln!(
        text,
        "{} ({:.2} s simulated in {:.2} s, {:.2}x real time; IK {} at {} Hz, {} it/tick)",
        s.scenario,
        s.simulated_s,
        s.wall_s,
        s.real_time_factor,
        s.ik_method,
        s.ik_rate_hz,
        s.ik_iterations
    );
    let _ = writeln!(
        text,
        "  tick latency median {:.1} us, p99 {:.1} us, max {:.1} us; deadline misses {}{}",
        s.latency.median_s * 1e6,
        s.latency.p99_s * 1e6,
        s.latency.max_s * 1e6,
        s.deadline_misses,
        match &s.realtime_scheduling {
            Some(g) => format!(
                ", {} while preempted by another task (paced; {})",
                s.deadline_misses_preempted,
                g.describe()
            ),
            None => " (not paced: use --realtime)".to_string(),
        }
    );
    let _ = writeln!(
        text,
        "  tip error: free-motion rms {:.2} mm (max {:.2} mm), whole run rms {:.2} mm",
        s.tip_error_free_rms_m * 1e3,
        s.tip_error_free_max_m * 1e3,
        s.tip_error_rms_m * 1e3
    );
    if let (Some(mean), Some(max)) = (s.force_mean_abs_error_n, s.force_max_abs_error_n) {
        let _ = writeln!(
            text,
            "  force {:.2} N: mean |F - F*| {:.3} N, max {:.3} N (from t = {:.2} s)",
            s.force_reference_n,
            mean,
            max,
            s.force_window_start_s.unwrap_or(0.0)
        );
        let _ = writeln!(text, "  contact losses in the hold: {}", contact_losses(s));
    }
    if let (Some(a), Some(b)) = (s.knob_angle_asked_rad, s.knob_angle_achieved_rad) {
        let _ = writeln!(
            text,
            "  knob: asked {:.2} deg, achieved {:.2} deg ({} strokes)",
            a.to_degrees(),
            b.to_degrees(),
            s.knob_strokes.unwrap_or(0)
        );
    }
    let fastest = &s.fastest_reference;
    let _ = writeln!(
        text,
        "  fastest joint reference {} {:.2} rad/s (limit {:.1} rad/s)",
        fastest.joint, fastest.speed_rad_s, fastest.limit_rad_s
    );
    let _ = writeln!(
        text,
        "  max J1 - J2 {:.2e} rad; peak force {:.2} N; wrote {}",
        s.max_coupling_violation_rad,
        s.peak_force_n,
        dir.display()
    );
    text
}

/// The terminal summary of an ensemble written to `path`: per figure its median and range.
pub fn ensemble_summary(e: &Ensemble, path: &Path) -> String {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{}: {} runs ({})",
        e.scenario,
        e.runs.len(),
        e.perturbation
    );
    for (name, median) in &e.median {
        let _ = writeln!(
            text,
            "  {name:<28} median {median:.4}, range {:.4} .. {:.4}",
            e.min[name], e.max[name]
        );
    }
    let _ = writeln!(text, "  wrote {}", path.display());
    text
}
