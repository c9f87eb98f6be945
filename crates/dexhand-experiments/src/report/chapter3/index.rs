//! `index-reach` and `index-unreachable` (Fig. 3.6, 3.9, 3.10): one CSV and figure per
//! method, `errors.png` comparing them, the report section and the terminal summary.

use super::tables::{find, iterations_of, opt, runs_lines, runs_table, verdict};
use super::traces::{centre_plot, error_plot, write_runs};
use crate::chapter3::index::IndexResult;
use crate::chapter3::Experiment;
use dexhand_report::{Figure, ReportError};
use std::path::Path;

/// The tips of the index task.
fn tips() -> Vec<String> {
    vec!["fftip".to_string()]
}

/// Writes `STEM.csv` (and plots) per method and `errors.png`/`.svg`.
pub(super) fn write_files(
    dir: &Path,
    experiment: Experiment,
    r: &IndexResult,
    plots: bool,
) -> Result<(), ReportError> {
    let joints = r.task.model.joint_names().to_vec();
    write_runs(dir, "", &r.runs, &tips(), &joints, plots)?;
    if plots {
        Figure::new(
            format!(
                "{}: index finger + wrist, {:.1} mm to the target",
                experiment.name(),
                r.task.distance * 1e3
            ),
            vec![
                error_plot("tip error", &r.runs),
                centre_plot("joint-to-centre error norm", &r.runs),
            ],
        )
        .write_png_svg(&dir.join("errors"))?;
    }
    Ok(())
}

/// The report section: the table of methods and the thesis's claims on `k` (reachable) or
/// on the oscillation (unreachable).
pub(super) fn report_section(experiment: Experiment, x: &IndexResult) -> String {
    let mut r = format!(
        "## `{}` (Fig. 3.6, 3.9, 3.10)\n\nIndex finger with the wrist ({}), start (0, 0, 0, 20, 20, 20) deg, target {:.1} mm away ({}). ![errors]({}/errors.png)\n\n",
        experiment.name(),
        x.task.model.name(),
        x.task.distance * 1e3,
        if x.task.reachable {
            "reachable: the fingertip of a configuration inside the limits"
        } else {
            "the thesis's (250, -33, 60) mm in its frame 0"
        },
        experiment.name()
    );
    r.push_str(&runs_table(&x.runs));
    if x.task.reachable {
        r.push_str(&reachable_claims(x));
    } else {
        r.push_str(&unreachable_claims(x));
    }
    r.push('\n');
    r
}

/// The claims on the reachable target: the dx_max bound, k = 1 slower, k = 3 as fast.
fn reachable_claims(x: &IndexResult) -> String {
    let it = |l: &str| iterations_of(&x.runs, l);
    let bound = x.task.min_iterations() + 3;
    let all = x
        .runs
        .iter()
        .all(|t| t.iterations_to_tolerance.is_some_and(|i| i <= bound));
    let mut r = format!(
        "\n- Every method converges within ceil(d / 3.5 mm) + 3 = {bound} iterations: {}.\n",
        verdict(Some(all))
    );
    r.push_str(&format!(
        "- Thesis (Fig. 3.10a): \"For k = 1, the convergence toward the desired position requires too much time\" (more iterations than the full SVD): {} (k = 1: {}, full SVD: {}).\n",
        verdict(it("ESDLS Alg.3 k=1").zip(it("ESDLS full SVD")).map(|(a, b)| a > b)),
        opt(it("ESDLS Alg.3 k=1")),
        opt(it("ESDLS full SVD"))
    ));
    r.push_str(&format!(
        "- Thesis (Fig. 3.10c): with k = 3 \"the fingertip reaches the desired point at the same time as the case of the ordinary SVD\" (within one iteration): {} (k = 3: {}).\n",
        verdict(
            it("ESDLS Alg.3 k=3")
                .zip(it("ESDLS full SVD"))
                .map(|(a, b)| a.abs_diff(b) <= 1)
        ),
        opt(it("ESDLS Alg.3 k=3"))
    ));
    r
}

/// The claims on the unreachable target: nothing converges, k = 2 oscillates.
fn unreachable_claims(x: &IndexResult) -> String {
    let osc = |l: &str| find(&x.runs, l).map(|t| t.oscillation);
    let mut r = format!(
        "\n- No method reaches the target (it is out of the workspace): {}.\n",
        verdict(Some(
            x.runs.iter().all(|t| t.iterations_to_tolerance.is_none())
        ))
    );
    r.push_str(&format!(
        "- Thesis (Fig. 3.10b): with k = 2 \"the finger exhibits some oscillation when coming close to the singularity\" (k = 2 oscillates more than the full SVD over the last 30 iterations): {} (k = 2: {:.4} rad, full SVD: {:.4} rad).\n",
        verdict(
            osc("ESDLS Alg.3 k=2")
                .zip(osc("ESDLS full SVD"))
                .map(|(a, b)| a > b)
        ),
        osc("ESDLS Alg.3 k=2").unwrap_or(f64::NAN),
        osc("ESDLS full SVD").unwrap_or(f64::NAN)
    ));
    r.push_str(&format!(
        "- SDLS and DLS at the unreachable target: oscillation {:.4} and {:.4} rad; the JLA task of ESDLS keeps moving the joints (its extra rows are one more SDLS block whose target -c g changes every step).\n",
        osc("SDLS").unwrap_or(f64::NAN),
        osc("DLS").unwrap_or(f64::NAN)
    ));
    r
}

/// The terminal summary: the target's distance and one line per method.
pub(super) fn summary_text(r: &IndexResult) -> String {
    let mut s = format!(
        "  target {:.1} mm away, at least {} iterations\n",
        r.task.distance * 1e3,
        r.task.min_iterations()
    );
    s.push_str(&runs_lines(&r.runs));
    s
}
