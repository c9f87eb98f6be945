//! The files of recorded IK solves: one CSV per solve (the schema of [`trace_columns`]) and
//! its figure, and the plots that compare solves.

use crate::chapter3::SolveTrace;
use dexhand_report::{write_csv, Figure, LinePlot, ReportError, Series};
use std::path::Path;

/// A file-name stem of a label (lowercase ASCII alphanumerics, `_` between words).
pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

/// The file stem of a solve's CSV and figure: `prefix` then the slug of its label.
pub fn trace_stem(prefix: &str, trace: &SolveTrace) -> String {
    format!("{prefix}{}", slug(&trace.label))
}

/// `0, 1, .., n - 1` as the x values of a plot.
pub(super) fn iters(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64).collect()
}

/// The columns of one solve's CSV, as `(names, columns)` of equal length: iteration, largest
/// tip error (mm), centre error (rad), each tip's error (mm), each joint (deg), the step's
/// flops (NaN on the final iterate, which takes no step).
pub fn trace_columns(
    t: &SolveTrace,
    tips: &[String],
    joints: &[String],
) -> (Vec<String>, Vec<Vec<f64>>) {
    let n = t.q.len();
    let mut names = vec![
        "iteration".to_string(),
        "max_error_mm".into(),
        "centre_error_rad".into(),
    ];
    let mut cols = vec![
        iters(n),
        t.max_error.iter().map(|e| e * 1e3).collect(),
        t.centre_error.clone(),
    ];
    for (k, tip) in tips.iter().enumerate() {
        names.push(format!("{tip}_error_mm"));
        cols.push(t.tip_errors.iter().map(|e| e[k] * 1e3).collect());
    }
    for (j, name) in joints.iter().enumerate() {
        names.push(format!("{name}_deg"));
        cols.push(t.q.iter().map(|q| q[j].to_degrees()).collect());
    }
    names.push("step_flops".into());
    cols.push(
        (0..n)
            .map(|i| t.flops.get(i).map_or(f64::NAN, |f| *f as f64))
            .collect(),
    );
    (names, cols)
}

/// A plot against the iteration (x = 0, 1, ..): one series per `(legend, values)`.
fn iteration_plot(
    title: &str,
    y_label: &str,
    series: impl Iterator<Item = (String, Vec<f64>)>,
) -> LinePlot {
    LinePlot {
        title: title.to_string(),
        x_label: "iteration".into(),
        y_label: y_label.into(),
        series: series
            .map(|(name, y)| Series::new(name, iters(y.len()), y))
            .collect(),
    }
}

/// The joint angles (deg) of one solve against the iteration.
pub(super) fn joints_plot(title: &str, t: &SolveTrace, joints: &[String]) -> LinePlot {
    let angles = joints.iter().enumerate().map(|(j, name)| {
        let deg = t.q.iter().map(|q| q[j].to_degrees()).collect();
        (name.clone(), deg)
    });
    iteration_plot(title, "joint angle (deg)", angles)
}

/// Each tip's error (mm) of one solve against the iteration.
pub(super) fn tip_errors_plot(title: &str, t: &SolveTrace, tips: &[String]) -> LinePlot {
    let errors = tips.iter().enumerate().map(|(k, tip)| {
        let mm = t.tip_errors.iter().map(|e| e[k] * 1e3).collect();
        (tip.clone(), mm)
    });
    iteration_plot(title, "tip error (mm)", errors)
}

/// The largest tip error (mm) of each solve against the iteration.
pub(super) fn error_plot(title: &str, runs: &[SolveTrace]) -> LinePlot {
    let errors = runs.iter().map(|t| {
        let mm = t.max_error.iter().map(|e| e * 1e3).collect();
        (t.label.clone(), mm)
    });
    iteration_plot(title, "largest tip error (mm)", errors)
}

/// The joint-to-centre error norm (rad) of each solve against the iteration.
pub(super) fn centre_plot(title: &str, runs: &[SolveTrace]) -> LinePlot {
    let norms = runs
        .iter()
        .map(|t| (t.label.clone(), t.centre_error.clone()));
    iteration_plot(title, "||q - centre|| (rad)", norms)
}

/// Writes `dir/STEM.csv` for each solve (and `STEM.png`/`.svg`, joints and tip errors, with
/// `plots`), `STEM` from [`trace_stem`].
///
/// # Errors
/// [`ReportError`] of a file.
pub(super) fn write_runs(
    dir: &Path,
    prefix: &str,
    runs: &[SolveTrace],
    tips: &[String],
    joints: &[String],
    plots: bool,
) -> Result<(), ReportError> {
    for t in runs {
        let stem = trace_stem(prefix, t);
        let (names, cols) = trace_columns(t, tips, joints);
        write_csv(&dir.join(format!("{stem}.csv")), &names, &cols)?;
        if plots {
            Figure::new(
                format!("{prefix}{}", t.label),
                vec![
                    joints_plot("joint trajectories", t, joints),
                    tip_errors_plot("tip errors", t, tips),
                ],
            )
            .write_png_svg(&dir.join(&stem))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slug_keeps_alphanumerics_and_joins_words_with_one_underscore() {
        assert_eq!(slug("ESDLS Alg.3 k=3"), "esdls_alg_3_k_3");
        assert_eq!(
            slug("reduced ESDLS (thesis Alg. 4)"),
            "reduced_esdls_thesis_alg_4"
        );
        assert_eq!(slug("  --DLS--  "), "dls");
    }
}
