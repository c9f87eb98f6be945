//! `dexhand svd`: singular values and vectors of a CSV matrix, by a full SVD or by Alg. 3.

use anyhow::{bail, Context};
use dexhand::linalg::{SvdEstimate, SvdEstimateSettings};
use nalgebra::DMatrix;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `dexhand svd`.
#[derive(clap::Args, Debug)]
pub struct SvdArgs {
    /// The matrix: one row per line, values separated by commas (no header).
    #[arg(long)]
    matrix: PathBuf,
    /// `full` (nalgebra's SVD) or `estimate` (the thesis's Alg. 3).
    #[arg(long, default_value = "full", value_parser = ["full", "estimate"])]
    method: String,
    /// Inverse iterations per value (estimate).
    #[arg(long, default_value_t = 3)]
    k: usize,
    /// Estimate only the D smallest values (estimate; default all).
    #[arg(long)]
    count: Option<usize>,
    /// Print JSON {"singular_values", "u", "v"} (u and v as lists of columns).
    #[arg(long)]
    json: bool,
}

/// Reads a CSV matrix; errors name the line and the value.
pub fn read_matrix(path: &PathBuf) -> anyhow::Result<DMatrix<f64>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row = line
            .split(',')
            .map(|s| {
                let v: f64 = s.trim().parse().with_context(|| {
                    format!(
                        "{}:{}: '{}' is not a number",
                        path.display(),
                        k + 1,
                        s.trim()
                    )
                })?;
                if !v.is_finite() {
                    bail!("{}:{}: value {v} is not finite", path.display(), k + 1);
                }
                Ok(v)
            })
            .collect::<anyhow::Result<Vec<f64>>>()?;
        if let Some(first) = rows.first() {
            if first.len() != row.len() {
                bail!(
                    "{}:{}: {} values, but the first row has {}",
                    path.display(),
                    k + 1,
                    row.len(),
                    first.len()
                );
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        bail!("{}: no rows", path.display());
    }
    let (m, n) = (rows.len(), rows[0].len());
    Ok(DMatrix::from_fn(m, n, |r, c| rows[r][c]))
}

/// Runs `dexhand svd`.
pub fn run(args: SvdArgs) -> anyhow::Result<()> {
    let a = read_matrix(&args.matrix)?;
    let (m, n) = a.shape();
    let k = m.min(n);
    // (sigma, u column, v column), sorted by descending sigma
    let mut triples: Vec<(f64, Vec<f64>, Vec<f64>)> = if args.method == "full" {
        let svd = a.clone().svd(true, true);
        let u = svd.u.context("SVD without U")?;
        let vt = svd.v_t.context("SVD without V")?;
        (0..k)
            .map(|i| {
                (
                    svd.singular_values[i],
                    u.column(i).iter().copied().collect(),
                    vt.row(i).iter().copied().collect(),
                )
            })
            .collect()
    } else {
        if args.k == 0 {
            bail!("--k must be >= 1");
        }
        if let Some(d) = args.count {
            if d == 0 || d > k {
                bail!("--count must be in 1..={k} for a {m} x {n} matrix");
            }
        }
        let mut est = SvdEstimate::new(
            m,
            n,
            SvdEstimateSettings {
                iterations: args.k,
                warm_start: false,
            },
        );
        est.compute(&a, args.count)
            .context("estimating the singular values")?;
        (0..est.count())
            .map(|i| {
                (
                    est.sigma[i],
                    est.u.column(i).iter().copied().collect(),
                    est.v.column(i).iter().copied().collect(),
                )
            })
            .collect()
    };
    triples.sort_by(|x, y| y.0.partial_cmp(&x.0).unwrap_or(std::cmp::Ordering::Equal));
    let sigma: Vec<f64> = triples.iter().map(|t| t.0).collect();
    if args.json {
        let u: Vec<&Vec<f64>> = triples.iter().map(|t| &t.1).collect();
        let v: Vec<&Vec<f64>> = triples.iter().map(|t| &t.2).collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"singular_values": sigma, "u": u, "v": v}))?
        );
    } else {
        println!(
            "{m} x {n} matrix, {} singular values ({}):",
            sigma.len(),
            args.method
        );
        for (i, s) in sigma.iter().enumerate() {
            println!("  sigma_{} = {s:.9e}", i + 1);
        }
    }
    Ok(())
}
