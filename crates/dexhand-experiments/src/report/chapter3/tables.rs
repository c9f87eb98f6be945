//! Pieces shared by the report sections and terminal summaries: the table of solves, a
//! claim's verdict, an iteration count that may be missing.

use crate::chapter3::SolveTrace;
use crate::report::markdown_table;

/// An iteration count, or `not reached`.
pub(super) fn opt(v: Option<usize>) -> String {
    v.map_or("not reached".into(), |x| x.to_string())
}

/// The verdict on a thesis claim: holds, does not hold, or cannot be decided (`None`).
pub(super) fn verdict(ok: Option<bool>) -> &'static str {
    match ok {
        Some(true) => "**holds**",
        Some(false) => "**does not hold**",
        None => "cannot be decided",
    }
}

/// The solve labelled `label`.
pub(super) fn find<'a>(runs: &'a [SolveTrace], label: &str) -> Option<&'a SolveTrace> {
    runs.iter().find(|t| t.label == label)
}

/// The iterations to the tolerance of the solve labelled `label`, if it got there.
pub(super) fn iterations_of(runs: &[SolveTrace], label: &str) -> Option<usize> {
    find(runs, label).and_then(|t| t.iterations_to_tolerance)
}

/// The mean joint-to-centre error norm (rad) of a solve.
pub(super) fn mean_centre_error(t: &SolveTrace) -> f64 {
    t.centre_error.iter().sum::<f64>() / t.centre_error.len().max(1) as f64
}

/// The Markdown table of solves: status, iterations, errors, oscillation, flops, limits.
pub(super) fn runs_table(runs: &[SolveTrace]) -> String {
    let header = [
        "method",
        "status",
        "iterations to 0.1 mm",
        "final error (mm)",
        "oscillation, last 30 (rad)",
        "mean centre error (rad)",
        "flops/step",
        "limits respected",
    ];
    markdown_table(
        &header,
        runs.iter().map(|t| {
            [
                t.label.clone(),
                t.status.to_string(),
                opt(t.iterations_to_tolerance),
                format!("{:.4}", t.final_error() * 1e3),
                format!("{:.4}", t.oscillation),
                format!("{:.3}", mean_centre_error(t)),
                format!("{:.0}", t.mean_flops()),
                t.limits_ok.to_string(),
            ]
        }),
    )
}

/// The terminal lines of solves, one per solve.
pub(super) fn runs_lines(runs: &[SolveTrace]) -> String {
    let mut s = String::new();
    for t in runs {
        s.push_str(&format!(
            "  {:<30} {:<15} to 0.1 mm: {:>11}  final {:>9.3} mm  osc {:.4} rad  {:>8.0} flops/step\n",
            t.label,
            t.status,
            opt(t.iterations_to_tolerance),
            t.final_error() * 1e3,
            t.oscillation,
            t.mean_flops()
        ));
    }
    s
}
