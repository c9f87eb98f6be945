//! `hand-grasp-sphere` (Fig. 3.11-3.13): per kinematic table, one CSV and figure per method
//! and `TABLE_tip_errors.png`; the report section and the terminal summary.

use super::tables::{iterations_of, opt, runs_lines, runs_table, verdict};
use super::traces::{tip_errors_plot, write_runs};
use crate::chapter3::grasp_sphere::GraspResult;
use dexhand_report::{Figure, ReportError};
use std::path::Path;

/// The file prefix of one table's files: `shadow_` or `thesis_`.
pub(crate) fn table_prefix(g: &GraspResult) -> String {
    format!("{}_", g.task.source.name())
}

/// Writes `TABLE_STEM.csv` (and plots) per method and `TABLE_tip_errors.png`/`.svg`.
pub(super) fn write_files(dir: &Path, rs: &[GraspResult], plots: bool) -> Result<(), ReportError> {
    for g in rs {
        let prefix = table_prefix(g);
        let tips = g.task.model.tip_names().to_vec();
        let joints = g.task.model.joint_names().to_vec();
        write_runs(dir, &prefix, &g.runs, &tips, &joints, plots)?;
        if plots {
            let panels = g
                .runs
                .iter()
                .map(|t| tip_errors_plot(&t.label, t, &tips))
                .collect();
            Figure::new(
                format!(
                    "sphere grasp, {} table: per-tip errors",
                    g.task.source.name()
                ),
                panels,
            )
            .write_png_svg(&dir.join(format!("{prefix}tip_errors")))?;
        }
    }
    Ok(())
}

/// The report section: per table, the methods and the thesis's claims on `k`.
pub(super) fn report_section(gs: &[GraspResult]) -> String {
    let mut r = String::from("## `hand-grasp-sphere` (Fig. 3.11-3.13)\n\nThe whole hand closes five fingertips on contact points of a 35 mm sphere, from the open hand. Contact points: the fingertips of a plausible grasp configuration, pushed radially onto the sphere around their least-squares centre (see `summary.json`).\n\n");
    for g in gs {
        r.push_str(&table_section(g));
    }
    r
}

/// The sub-section of one kinematic table.
fn table_section(g: &GraspResult) -> String {
    let table = g.task.source.name();
    let mut r = format!(
        "### {} table (fitted radius {:.1} mm; start distances {:.0?} mm) ![tips](hand-grasp-sphere/{}_tip_errors.png)\n\n",
        table,
        g.task.fitted_radius * 1e3,
        g.task
            .start_distances
            .iter()
            .map(|d| d * 1e3)
            .collect::<Vec<_>>(),
        table
    );
    r.push_str(&runs_table(&g.runs));
    let it = |l: &str| iterations_of(&g.runs, l);
    let full = it("ESDLS full SVD");
    r.push_str(&format!(
        "\n- ESDLS with the full SVD reaches all five contacts: {} ({}).\n",
        verdict(Some(full.is_some())),
        opt(full)
    ));
    let k3_slower = match (it("ESDLS Alg.3 k=3"), full) {
        (Some(a), Some(b)) => Some(a > b),
        (None, Some(_)) => Some(true),
        _ => None,
    };
    r.push_str(&format!(
        "- Thesis (Fig. 3.13a): \"for k = 3, the estimation algorithm costs more iterations to converge compared with the ordinary case\": {} (k = 3: {}).\n",
        verdict(k3_slower),
        opt(it("ESDLS Alg.3 k=3"))
    ));
    let k7_close = full.map(|f| {
        [it("ESDLS Alg.3 k=7"), it("ESDLS Alg.3 k=10")]
            .iter()
            .all(|k| k.is_some_and(|k| k.abs_diff(f) <= 2))
    });
    r.push_str(&format!(
        "- Thesis (Fig. 3.13c-d): \"from k = 7, the obtained results are quite similar to the case of the ordinary SVD\" (k = 7 and 10 within 2 iterations of the full SVD): {} (k = 7: {}, k = 10: {}).\n",
        verdict(k7_close),
        opt(it("ESDLS Alg.3 k=7")),
        opt(it("ESDLS Alg.3 k=10"))
    ));
    r.push_str(&format!(
        "- Reduced ESDLS (the thesis's Alg. 4): {}; the exact variant: {}. The thesis's reduced method is not the same step as SDLS on the whole hand (see `flops`).\n\n",
        opt(it("reduced ESDLS (thesis Alg. 4)")),
        opt(it("reduced ESDLS (exact)"))
    ));
    r
}

/// The terminal summary: per table, the start distances and one line per method.
pub(super) fn summary_text(rs: &[GraspResult]) -> String {
    let mut s = String::new();
    for g in rs {
        s.push_str(&format!(
            "  {} table, sphere r = 35 mm, tips {:.0?} mm from their contacts\n",
            g.task.source.name(),
            g.task
                .start_distances
                .iter()
                .map(|d| d * 1e3)
                .collect::<Vec<_>>()
        ));
        s.push_str(&runs_lines(&g.runs));
    }
    s
}
