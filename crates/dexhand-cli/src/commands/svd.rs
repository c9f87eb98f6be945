//! `dexhand svd`: singular values and vectors of a CSV matrix, by a full SVD or by Alg. 3.

use anyhow::{bail, Context};
use dexhand::linalg::{SvdEstimate, SvdEstimateSettings};
use nalgebra::DMatrix;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The largest matrix side accepted: a full SVD of 1000 x 1000 takes about a second, and the
/// hand's Jacobians are 30 x 24.
pub const MAX_SIDE: usize = 1000;

/// The largest CSV file read (bytes): 1000 x 1000 values of 25 characters, and some.
const MAX_FILE_BYTES: u64 = 64 << 20;

/// Arguments of `dexhand svd`.
#[derive(clap::Args, Debug)]
pub struct SvdArgs {
    /// The matrix: one row per line, values separated by commas (no header); at most 1000
    /// rows and 1000 columns, entries small enough that the sum of their squares is finite
    /// (|a_ij| below about 1e150).
    #[arg(long)]
    matrix: PathBuf,
    /// `full` (nalgebra's SVD) or `estimate` (the thesis's Alg. 3).
    #[arg(long, default_value = "full", value_parser = ["full", "estimate"])]
    method: String,
    /// Inverse iterations per value, 1..=1000 (--method estimate only; default 3).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=SvdEstimateSettings::MAX_ITERATIONS as u64))]
    k: Option<u64>,
    /// Estimate only the D smallest values, 1..=min(rows, columns) (--method estimate only;
    /// default all).
    #[arg(long)]
    count: Option<usize>,
    /// Print JSON {"singular_values", "index", "u", "v"}: the values in descending order,
    /// "index" the place of each from the top (1 for the largest; with --count D of an
    /// m x n matrix, min(m, n) - D + 1 ..= min(m, n)), u and v as lists of columns.
    #[arg(long)]
    json: bool,
}

/// Reads a CSV matrix; errors name the line and the value.
pub fn read_matrix(path: &PathBuf) -> anyhow::Result<DMatrix<f64>> {
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(file, MAX_FILE_BYTES + 1),
        &mut bytes,
    )
    .with_context(|| format!("reading {}", path.display()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        bail!(
            "{}: larger than {} MiB (matrices have at most {MAX_SIDE} x {MAX_SIDE} values)",
            path.display(),
            MAX_FILE_BYTES >> 20
        );
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        anyhow::anyhow!("{}:{line}: not valid UTF-8", path.display())
    })?;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row = line
            .split(',')
            .take(MAX_SIDE + 1)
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
        if row.len() > MAX_SIDE || rows.len() == MAX_SIDE {
            bail!(
                "{}:{}: the matrix is larger than {MAX_SIDE} x {MAX_SIDE}",
                path.display(),
                k + 1
            );
        }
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
    let a = DMatrix::from_fn(m, n, |r, c| rows[r][c]);
    // the squared entries' sum bounds sigma_max^2 and is the Gram matrix's trace (Alg. 3)
    if !a.iter().map(|v| v * v).sum::<f64>().is_finite() {
        let (i, v) = a
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
            .map(|(i, v)| (i, *v))
            .unwrap_or_default();
        bail!(
            "{}: entries too large: the sum of their squares exceeds the f64 range (largest \
             entry {v:e} at row {}, column {}); scale the matrix down",
            path.display(),
            i % m + 1,
            i / m + 1
        );
    }
    Ok(a)
}

/// Warns (on stderr) of the estimated values below `1e-7 ||A||_F`: Alg. 3 resolves them only
/// to about `1e-13 ||A||_F` (its shift is `1e-13 tr(A A^T)`, and `diag(1e100, 1)` gives 0 for
/// its smaller value) and leaves their far-side vector at 0, so the reader learns that
/// `--method full` is the one to trust there. `smallest` are the values, smallest first, of
/// `k = min(m, n)`.
fn warn_unresolved(path: &Path, a: &DMatrix<f64>, smallest: &[f64], k: usize) {
    let floor = 1e-7 * a.norm();
    let unresolved: Vec<String> = smallest
        .iter()
        .enumerate()
        .filter(|(_, s)| **s < floor)
        .map(|(i, _)| format!("sigma_{}", k - i))
        .collect();
    if !unresolved.is_empty() {
        eprintln!(
            "warning: {}: {} below 1e-7 of the matrix's norm ({floor:.1e}), where Alg. 3 \
             resolves values only to about 1e-13 of it and gives no vector v; --method full \
             computes them exactly",
            path.display(),
            unresolved.join(", ")
        );
    }
}

/// Runs `dexhand svd`.
pub fn run(args: SvdArgs) -> anyhow::Result<()> {
    let estimate = args.method == "estimate";
    if !estimate && (args.k.is_some() || args.count.is_some()) {
        let flag = if args.k.is_some() { "--k" } else { "--count" };
        bail!("{flag} applies to --method estimate (the full SVD finds every value exactly)");
    }
    let a = read_matrix(&args.matrix)?;
    let (m, n) = a.shape();
    let k = m.min(n);
    // (sigma, u column, v column), sorted by descending sigma
    let mut triples: Vec<(f64, Vec<f64>, Vec<f64>)> = if !estimate {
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
        if let Some(d) = args.count {
            if d == 0 || d > k {
                bail!("--count {d} is out of range: 1..={k} for a {m} x {n} matrix");
            }
        }
        let settings = SvdEstimateSettings {
            iterations: usize::try_from(args.k.unwrap_or(3)).context("--k")?,
            warm_start: false,
        };
        settings.validate().context("--k")?;
        let mut est = SvdEstimate::new(m, n, settings);
        est.compute(&a, args.count).with_context(|| {
            format!("{}: estimating the singular values", args.matrix.display())
        })?;
        warn_unresolved(&args.matrix, &a, &est.sigma[..est.count()], k);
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
    let finite = |t: &(f64, Vec<f64>, Vec<f64>)| {
        t.0.is_finite() && t.1.iter().chain(&t.2).all(|v| v.is_finite())
    };
    if !triples.iter().all(finite) {
        bail!(
            "{}: the {} SVD gave a non-finite value: the entries are too large or too small",
            args.matrix.display(),
            args.method
        );
    }
    triples.sort_by(|x, y| y.0.total_cmp(&x.0));
    let sigma: Vec<f64> = triples.iter().map(|t| t.0).collect();
    // the place of each value from the top: an estimate of the D smallest holds the last D
    let index: Vec<usize> = (k - sigma.len() + 1..=k).collect();
    if args.json {
        let u: Vec<&Vec<f64>> = triples.iter().map(|t| &t.1).collect();
        let v: Vec<&Vec<f64>> = triples.iter().map(|t| &t.2).collect();
        println!(
            "{}",
            serde_json::to_string_pretty(
                &json!({"singular_values": sigma, "index": index, "u": u, "v": v})
            )?
        );
    } else {
        println!(
            "{m} x {n} matrix, {} of its {k} singular values ({}):",
            sigma.len(),
            args.method
        );
        for (i, s) in index.iter().zip(&sigma) {
            println!("  sigma_{i} = {s:.9e}");
        }
    }
    Ok(())
}
