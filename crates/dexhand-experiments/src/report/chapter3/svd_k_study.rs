//! `svd-k-study` (Table 3.1): per matrix, the errors against `k` (`k_study_MxN.csv` and its
//! plot) and the singular values per `k` (`sigma_MxN.csv`); the report section and the
//! terminal summary.

use super::tables::{opt, verdict};
use super::traces::iters;
use crate::chapter3::svd_k_study::{MatrixStudy, SvdKStudyResult};
use crate::report::markdown_table;
use dexhand_report::{write_csv, LinePlot, ReportError, Series};
use std::path::Path;

/// `MxN` of a study's matrix.
fn size(s: &MatrixStudy) -> String {
    format!("{}x{}", s.matrix.nrows(), s.matrix.ncols())
}

/// The file stem of a study's errors against `k`: `k_study_MxN`.
pub(crate) fn k_study_stem(s: &MatrixStudy) -> String {
    format!("k_study_{}", size(s))
}

/// The file stem of a study's singular values: `sigma_MxN`.
pub(crate) fn sigma_stem(s: &MatrixStudy) -> String {
    format!("sigma_{}", size(s))
}

/// Writes `k_study_MxN.csv` (and its plot) and `sigma_MxN.csv` per matrix.
pub(super) fn write_files(dir: &Path, r: &SvdKStudyResult, plots: bool) -> Result<(), ReportError> {
    for s in &r.studies {
        write_k_study(dir, s, plots)?;
        write_sigma(dir, s)?;
    }
    Ok(())
}

/// `k_study_MxN.csv`: the errors and flops of each `k`; with `plots`, their log10 plot.
fn write_k_study(dir: &Path, s: &MatrixStudy, plots: bool) -> Result<(), ReportError> {
    let stem = k_study_stem(s);
    let ks: Vec<f64> = s.rows.iter().map(|r| r.k as f64).collect();
    let names = [
        "k",
        "max_abs_sigma_error",
        "max_rel_sigma_error",
        "frobenius_norm_difference",
        "frobenius_of_difference",
        "flops",
    ];
    let cols = vec![
        ks.clone(),
        s.rows.iter().map(|r| r.max_abs_error).collect(),
        s.rows.iter().map(|r| r.max_rel_error).collect(),
        s.rows.iter().map(|r| r.frobenius_norm_difference).collect(),
        s.rows.iter().map(|r| r.frobenius_of_difference).collect(),
        s.rows.iter().map(|r| r.flops as f64).collect(),
    ];
    write_csv(&dir.join(format!("{stem}.csv")), &names, &cols)?;
    if plots {
        let lg = |v: f64| v.max(1e-16).log10();
        LinePlot {
            title: s.label.clone(),
            x_label: "k (inverse iterations per value)".into(),
            y_label: "log10 error".into(),
            series: vec![
                Series::new(
                    "| ||J||F - ||J^||F | (thesis)",
                    ks.clone(),
                    s.rows
                        .iter()
                        .map(|r| lg(r.frobenius_norm_difference))
                        .collect(),
                ),
                Series::new(
                    "||J - J^||F",
                    ks.clone(),
                    s.rows
                        .iter()
                        .map(|r| lg(r.frobenius_of_difference))
                        .collect(),
                ),
                Series::new(
                    "max |sigma^ - sigma|",
                    ks,
                    s.rows.iter().map(|r| lg(r.max_abs_error)).collect(),
                ),
            ],
        }
        .write_png_svg(&dir.join(stem))?;
    }
    Ok(())
}

/// `sigma_MxN.csv`: the reference singular values and the estimate of each `k`.
fn write_sigma(dir: &Path, s: &MatrixStudy) -> Result<(), ReportError> {
    let mut names = vec!["index".to_string(), "full_svd".to_string()];
    let mut cols = vec![iters(s.sigma.len()), s.sigma.clone()];
    for row in &s.rows {
        names.push(format!("k{}", row.k));
        cols.push(row.sigma.clone());
    }
    write_csv(&dir.join(format!("{}.csv", sigma_stem(s))), &names, &cols)
}

/// The first `k` whose norm difference is below 1e-3.
fn first_k(s: &MatrixStudy) -> Option<usize> {
    s.rows
        .iter()
        .find(|r| r.frobenius_norm_difference < 1e-3)
        .map(|r| r.k)
}

/// The report section: one table per matrix and the thesis's claims on `k`.
pub(super) fn report_section(x: &SvdKStudyResult) -> String {
    let mut r = String::from("## `svd-k-study` (Table 3.1)\n\nAlg. 3 with k inverse iterations per value against nalgebra's SVD, on the extended Jacobian `[J; J_add]`. The thesis's measure is a difference of Frobenius norms `||J||_F - ||J^||_F`, which can be small while the matrices differ; the Frobenius norm of the difference `||J - J^||_F` is given too.\n\n");
    for s in &x.studies {
        r.push_str(&study_table(s));
    }
    if let Some(s6) = x.studies.first() {
        let k3 = s6
            .rows
            .iter()
            .find(|r| r.k == 3)
            .map(|r| r.frobenius_norm_difference);
        r.push_str(&format!(
            "- Thesis (6 x 6): \"from k = 3 the error norm becomes quite small and it is of the order of 1e-4\" (below 1e-3 at k = 3): {} (k = 3: {:.3e}; first k below 1e-3: {}).\n",
            verdict(k3.map(|v| v < 1e-3)),
            k3.unwrap_or(f64::NAN),
            opt(first_k(s6))
        ));
    }
    if let (Some(a), Some(b)) = (x.studies.first(), x.studies.get(1)) {
        let larger = first_k(a)
            .zip(first_k(b))
            .map(|(p, q)| q > p)
            .or(first_k(a).map(|_| first_k(b).is_none()));
        r.push_str(&format!(
            "- Thesis: \"whenever the matrix has a high dimension, the estimation algorithm should be iterated more times\" (the first k below 1e-3 is larger for 24 x 24): {} ({} for 6 x 6, {} for 24 x 24).\n\n",
            verdict(larger),
            opt(first_k(a)),
            opt(first_k(b))
        ));
    }
    r
}

/// The Markdown table of one matrix: the errors and flops of each `k`.
fn study_table(s: &MatrixStudy) -> String {
    let mut r = format!(
        "{} (singular values {:.4?}). ![k](svd-k-study/{}.png)\n\n",
        s.label,
        s.sigma,
        k_study_stem(s)
    );
    let header = [
        "k",
        "abs(norm difference) (thesis)",
        "norm of difference",
        "max abs sigma error",
        "max rel sigma error",
        "flops",
    ];
    r.push_str(&markdown_table(
        &header,
        s.rows.iter().map(|row| {
            [
                row.k.to_string(),
                format!("{:.3e}", row.frobenius_norm_difference),
                format!("{:.3e}", row.frobenius_of_difference),
                format!("{:.3e}", row.max_abs_error),
                format!("{:.3e}", row.max_rel_error),
                row.flops.to_string(),
            ]
        }),
    ));
    r.push('\n');
    r
}

/// The terminal summary: the errors of each `k` per matrix.
pub(super) fn summary_text(r: &SvdKStudyResult) -> String {
    let mut out = String::new();
    for s in &r.studies {
        out.push_str(&format!("  {}\n", s.label));
        for row in &s.rows {
            out.push_str(&format!(
                "    k={:<3} | ||J||F-||J^||F | = {:.3e}  ||J-J^||F = {:.3e}  max|dsigma| = {:.3e}\n",
                row.k, row.frobenius_norm_difference, row.frobenius_of_difference, row.max_abs_error
            ));
        }
    }
    out
}
