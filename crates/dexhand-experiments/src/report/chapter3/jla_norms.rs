//! `jla-norms` (Fig. 3.7, 3.8): per target set, one CSV and figure per order p and a figure
//! of the norms; the report section and the terminal summary.

use super::tables::{mean_centre_error, runs_lines, runs_table, verdict};
use super::traces::{centre_plot, error_plot, joints_plot, write_runs};
use crate::chapter3::index::IndexTask;
use crate::chapter3::jla_norms::{min_margin, JlaNormsResult};
use crate::chapter3::SolveTrace;
use dexhand_report::{Figure, LinePlot, ReportError};
use std::path::Path;

/// The two target sets with the file prefix of each: `reachable_` and `unreachable_`.
pub(crate) fn target_sets(
    r: &JlaNormsResult,
) -> [(&'static str, &(IndexTask, Vec<SolveTrace>)); 2] {
    [
        ("reachable_", &r.reachable),
        ("unreachable_", &r.unreachable),
    ]
}

/// Writes `PREFIX_STEM.csv` (and plots) per order and `PREFIX_norms.png`/`.svg` per set.
pub(super) fn write_files(dir: &Path, r: &JlaNormsResult, plots: bool) -> Result<(), ReportError> {
    let joints = r.reachable.0.model.joint_names().to_vec();
    let tips = vec!["fftip".to_string()];
    for (prefix, (_, runs)) in target_sets(r) {
        write_runs(dir, prefix, runs, &tips, &joints, plots)?;
        if plots {
            let mut panels: Vec<LinePlot> = runs
                .iter()
                .map(|t| joints_plot(&t.label, t, &joints))
                .collect();
            panels.push(centre_plot("joint-to-centre error norm", runs));
            panels.push(error_plot("tip error", runs));
            Figure::new(
                format!("ESDLS, p = 2, 4, 6, {}target", prefix.replace('_', " ")),
                panels,
            )
            .write_png_svg(&dir.join(format!("{prefix}norms")))?;
        }
    }
    Ok(())
}

/// The report section: both tables and the thesis's claims on tracking time, limits,
/// centring and oscillation.
pub(super) fn report_section(x: &JlaNormsResult) -> String {
    let (reachable, unreachable) = (&x.reachable.1, &x.unreachable.1);
    let mut r = String::from("## `jla-norms` (Fig. 3.7, 3.8)\n\nESDLS (full SVD) with p = 2, 4, 6 on the index task. ![reachable](jla-norms/reachable_norms.png) ![unreachable](jla-norms/unreachable_norms.png)\n\nReachable:\n\n");
    r.push_str(&runs_table(reachable));
    r.push_str("\nUnreachable:\n\n");
    r.push_str(&runs_table(unreachable));
    let its: Vec<Option<usize>> = reachable
        .iter()
        .map(|t| t.iterations_to_tolerance)
        .collect();
    r.push_str(&format!(
        "\n- Thesis: \"the tracking time is the same for all p\": {} (iterations {:?}).\n",
        verdict(Some(
            its.windows(2).all(|w| w[0] == w[1]) && its[0].is_some()
        )),
        its
    ));
    let lim = reachable.iter().chain(unreachable).all(|t| t.limits_ok);
    let margin = reachable
        .iter()
        .map(|t| min_margin(&x.reachable.0, t))
        .fold(f64::INFINITY, f64::min);
    r.push_str(&format!(
        "- Thesis: \"none of the joint variables violate their limits and all perform far from them\": limits respected {} (the driver enforces them); smallest margin on the reachable runs {:.2} deg.\n",
        verdict(Some(lim)),
        margin.to_degrees()
    ));
    let mc: Vec<f64> = reachable.iter().map(mean_centre_error).collect();
    r.push_str(&format!(
        "- Thesis: \"the motion of the joint variables for p = 2 is closer to their centres\" (smallest mean centre error, strictly): {} (mean ||q - centre|| {:.4}, {:.4}, {:.4} rad). Note: K_i of Eq. 3.86 is 0 farther than tau from a limit, so psi and its gradient vanish in the middle of the ranges; the norms can differ only near limits.\n",
        verdict(Some(mc[0] < mc[1] && mc[0] < mc[2])),
        mc[0],
        mc[1],
        mc[2]
    ));
    let osc: Vec<f64> = unreachable.iter().map(|t| t.oscillation).collect();
    r.push_str(&format!(
        "- Thesis (Fig. 3.8): \"except for p = 2, the rest of orders exhibit oscillations at the singularity\" (p = 4 and 6 oscillate more than p = 2): {} (max joint change over the last 30 iterations {:.4}, {:.4}, {:.4} rad for p = 2, 4, 6).\n\n",
        verdict(Some(osc[1] > osc[0] && osc[2] > osc[0])),
        osc[0],
        osc[1],
        osc[2]
    ));
    r
}

/// The terminal summary: one line per order, reachable then unreachable.
pub(super) fn summary_text(r: &JlaNormsResult) -> String {
    runs_lines(&r.reachable.1) + &runs_lines(&r.unreachable.1)
}
