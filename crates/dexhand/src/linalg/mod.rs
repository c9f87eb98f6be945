//! Small dense linear algebra on preallocated buffers: every `compute`/`solve` here is
//! allocation-free once its workspace is built, so the IK hot loop allocates nothing.
//!
//! Operation counts follow one convention throughout dexhand: one `+`, `-`, `x`, `/` or
//! `sqrt` is one flop (comparisons, `abs` and copies are free).

pub mod cholesky;
pub mod gram_svd;
pub mod smallest_singular;
pub mod svd_estimate;
pub mod symmetric_eigen;

pub use cholesky::Cholesky;
pub use gram_svd::GramSvd;
pub use smallest_singular::{GramSide, SmallestSingular};
pub use svd_estimate::{SvdEstimate, SvdEstimateSettings};
pub use symmetric_eigen::SymmetricEigen;

/// A numerical failure of a decomposition (only for invalid input: NaN/inf, or a matrix that
/// is not positive definite where one is required).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LinalgError {
    /// Cholesky met a non-positive pivot.
    #[error("matrix is not positive definite (pivot {pivot} = {value:e})")]
    NotPositiveDefinite {
        /// Pivot index.
        pivot: usize,
        /// Its value.
        value: f64,
    },
    /// The iteration did not converge (NaN or infinite entries).
    #[error("eigenvalue iteration did not converge (non-finite input?)")]
    NotConverged,
    /// Sizes do not match the workspace.
    #[error("dimension mismatch: expected {expected:?}, got {got:?}")]
    Dimension {
        /// Expected shape.
        expected: (usize, usize),
        /// Given shape.
        got: (usize, usize),
    },
}

/// `out = a a^T` (full symmetric `m x m`) for `a` (`m x n`); skips zero entries, so the
/// block-sparse whole-hand Jacobian (finger columns touch 3 rows) costs little.
/// Returns the flops done (2 per multiply-add actually performed).
pub fn gram_rows(a: &nalgebra::DMatrix<f64>, out: &mut nalgebra::DMatrix<f64>) -> u64 {
    let (m, n) = a.shape();
    debug_assert_eq!(out.shape(), (m, m));
    out.as_mut_slice().fill(0.0);
    let mut flops = 0u64;
    let src = a.as_slice();
    let dst = out.as_mut_slice();
    for j in 0..n {
        let col = &src[j * m..(j + 1) * m];
        // rows [first, last] hold the non-zeros of this column
        let Some(first) = col.iter().position(|v| *v != 0.0) else {
            continue;
        };
        let last = m - 1 - col.iter().rev().position(|v| *v != 0.0).unwrap_or(0);
        for k in first..=last {
            let akj = col[k];
            if akj == 0.0 {
                continue;
            }
            let out_col = &mut dst[k * m + k..k * m + last + 1];
            for (o, c) in out_col.iter_mut().zip(&col[k..=last]) {
                *o += c * akj;
            }
            flops += 2 * (last + 1 - k) as u64;
        }
    }
    // mirror the lower triangle
    for k in 0..m {
        for i in k + 1..m {
            dst[i * m + k] = dst[k * m + i];
        }
    }
    flops
}

/// `out = a^T x` for `a` (`m x n`), `x` (`m`), `out` (`n`). Returns flops.
pub fn mul_transpose(a: &nalgebra::DMatrix<f64>, x: &[f64], out: &mut [f64]) -> u64 {
    let (m, n) = a.shape();
    let src = a.as_slice();
    for j in 0..n {
        let col = &src[j * m..(j + 1) * m];
        out[j] = col.iter().zip(x).map(|(a, b)| a * b).sum();
    }
    (2 * m * n) as u64
}

/// `out = a x` for `a` (`m x n`), `x` (`n`), `out` (`m`). Returns flops.
pub fn mul(a: &nalgebra::DMatrix<f64>, x: &[f64], out: &mut [f64]) -> u64 {
    let (m, n) = a.shape();
    let src = a.as_slice();
    out[..m].fill(0.0);
    for j in 0..n {
        let xj = x[j];
        if xj == 0.0 {
            continue;
        }
        for (o, v) in out[..m].iter_mut().zip(&src[j * m..(j + 1) * m]) {
            *o += v * xj;
        }
    }
    (2 * m * n) as u64
}

/// `max_i |x_i|`.
pub fn norm_inf(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |a, v| a.max(v.abs()))
}

/// Scales `x` so that `max |x_i| <= limit` (Buss & Kim's `ClampMaxAbs`); returns the scale.
pub fn clamp_max_abs(x: &mut [f64], limit: f64) -> f64 {
    let m = norm_inf(x);
    if m > limit && m > 0.0 {
        let s = limit / m;
        x.iter_mut().for_each(|v| *v *= s);
        s
    } else {
        1.0
    }
}
