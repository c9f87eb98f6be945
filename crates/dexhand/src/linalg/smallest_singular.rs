//! The smallest singular value by Cholesky inverse iteration (Maciejewski & Klein; thesis
//! Alg. 1 and Alg. 2).
//!
//! Alg. 1 runs on `J J^T + lambda^2 I` and yields the output vector `u_m`; Alg. 2 runs on
//! `J^T J + lambda^2 I` and yields the input vector `v_m`. Both are the same iteration on a
//! different Gram matrix: `x' = (G + lambda^2 I)^-1 x`, `sigma^2 = 1 / ||x'|| - lambda^2`,
//! `x = x' / ||x'||`. One solve from `e_m` is biased (docs/DESIGN.md section 2), so the iteration
//! is repeated `iterations` times and can be warm-started from the previous call's vector.
//! On a wide `J` (fewer rows than columns, as the hand's 15 x 24), `J^T J` is singular and
//! Alg. 2 finds the null space (`sigma = 0`): "both algorithms are unable to estimate neither
//! null-space nor left null-space" (thesis, sec. 3.3.1); use Alg. 1 there.

use super::{gram_rows, Cholesky, LinalgError};
use nalgebra::DMatrix;

/// Which side of `J` the estimate works on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramSide {
    /// Alg. 1: `J J^T` (`m x m`), output vector `u`.
    Output,
    /// Alg. 2: `J^T J` (`n x n`), input vector `v`.
    Input,
}

/// The `k x k` Gram matrix of one side of `J`, shifted by a multiple of the identity, and its
/// Cholesky factor: the workspace of the inverse iterations of Alg. 1-3, with an iterate, the
/// flops of the last call and whether one ran (for a warm start).
#[derive(Debug, Clone)]
pub(super) struct ShiftedGram {
    pub(super) gram: DMatrix<f64>,
    pub(super) chol: Cholesky,
    pub(super) x: Vec<f64>,
    pub(super) warm: bool,
    pub(super) flops: u64,
}

impl ShiftedGram {
    pub(super) fn new(k: usize) -> Self {
        Self {
            gram: DMatrix::zeros(k, k),
            chol: Cholesky::new(k),
            x: vec![0.0; k],
            warm: false,
            flops: 0,
        }
    }

    /// `tr(G)`, of the Gram matrix as formed (before the shift).
    pub(super) fn trace(&self) -> f64 {
        (0..self.x.len()).map(|i| self.gram[(i, i)]).sum()
    }

    /// Adds `shift` to the diagonal and factors `G + shift I`; returns the flops.
    pub(super) fn factor_shifted(&mut self, shift: f64) -> Result<u64, LinalgError> {
        for i in 0..self.x.len() {
            self.gram[(i, i)] += shift;
        }
        self.chol.factor(&self.gram)?;
        Ok(self.chol.flops())
    }
}

/// Workspace of the smallest-singular-value estimate for `m x n` matrices.
#[derive(Debug, Clone)]
pub struct SmallestSingular {
    side: GramSide,
    work: ShiftedGram,
    /// The estimated singular vector (`u_m` for Alg. 1, `v_m` for Alg. 2), unit length.
    pub vector: Vec<f64>,
}

impl SmallestSingular {
    /// A workspace for `m x n` matrices on one side.
    pub fn new(m: usize, n: usize, side: GramSide) -> Self {
        let k = match side {
            GramSide::Output => m,
            GramSide::Input => n,
        };
        Self {
            side,
            work: ShiftedGram::new(k),
            vector: vec![0.0; k],
        }
    }

    /// Flops of the last call.
    pub fn flops(&self) -> u64 {
        self.work.flops
    }

    /// Estimates `sigma_min` of `j` with damping `lambda` (m) and `iterations >= 1`
    /// inverse iterations; `warm_start` starts from the previous call's vector. Returns the
    /// estimate (>= 0). Allocation-free.
    ///
    /// # Errors
    /// [`LinalgError`] for a wrong shape or non-finite entries (with `lambda = 0` and a
    /// singular Gram matrix, a tiny `1e-13 tr` is added to keep the factor defined).
    pub fn estimate(
        &mut self,
        j: &DMatrix<f64>,
        lambda: f64,
        iterations: usize,
        warm_start: bool,
    ) -> Result<f64, LinalgError> {
        let k = self.vector.len();
        let (m, n) = j.shape();
        let expected = match self.side {
            GramSide::Output => (k, j.ncols()),
            GramSide::Input => (j.nrows(), k),
        };
        if (m, n) != expected {
            return Err(LinalgError::Dimension {
                expected,
                got: (m, n),
            });
        }
        let w = &mut self.work;
        let mut flops = match self.side {
            GramSide::Output => gram_rows(j, &mut w.gram),
            GramSide::Input => {
                w.gram.gemm_tr(1.0, j, j, 0.0);
                (2 * m * n * n) as u64
            }
        };
        let l2 = lambda * lambda + 1e-13 * w.trace().max(f64::MIN_POSITIVE);
        flops += w.factor_shifted(l2)?;
        if !(warm_start && w.warm) {
            // e_m, the thesis's start (the last unit vector), mixed with a dense part so that
            // it is never an exact eigenvector of a matrix with zero rows
            let norm = ((k as f64) * 1e-2 + 1.0).sqrt();
            for (i, v) in self.vector.iter_mut().enumerate() {
                *v = if i + 1 == k { 1.0 } else { 0.1 } / norm;
            }
        }
        let mut s2 = 0.0;
        for _ in 0..iterations.max(1) {
            w.x.copy_from_slice(&self.vector);
            flops += w.chol.solve_in_place(&mut w.x);
            let norm = w.x.iter().map(|v| v * v).sum::<f64>().sqrt();
            s2 = 1.0 / norm - l2;
            for (v, x) in self.vector.iter_mut().zip(&w.x) {
                *v = x / norm;
            }
            flops += (3 * k + 3) as u64;
        }
        w.warm = true;
        w.flops = flops;
        Ok(s2.max(0.0).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::svd_estimate::tests::with_spectrum;

    #[test]
    fn both_algorithms_find_sigma_min_of_a_square_matrix() {
        let a = with_spectrum(6, 6, &[2.0, 1.5, 1.0, 0.8, 0.5, 0.05], 17);
        for side in [GramSide::Output, GramSide::Input] {
            let mut e = SmallestSingular::new(6, 6, side);
            let one = e.estimate(&a, 0.0, 1, false).unwrap();
            let many = e.estimate(&a, 0.0, 30, false).unwrap();
            assert!((many - 0.05).abs() < 1e-9, "{side:?}: {many}");
            // one solve is biased; repeating the solve removes the bias
            assert!((one - 0.05).abs() > (many - 0.05).abs());
            // warm start: already converged, one more iteration stays there
            let warm = e.estimate(&a, 0.0, 1, true).unwrap();
            assert!((warm - 0.05).abs() < 1e-9);
            // with damping lambda the estimate is still of sigma, not sigma^2 + lambda^2
            let damped = e.estimate(&a, 0.1, 60, false).unwrap();
            assert!((damped - 0.05).abs() < 1e-6, "{damped}");
        }
    }

    #[test]
    fn input_side_of_a_wide_matrix_is_its_null_space() {
        let a = with_spectrum(3, 5, &[1.0, 0.5, 0.2], 17);
        let mut out = SmallestSingular::new(3, 5, GramSide::Output);
        assert!((out.estimate(&a, 0.0, 40, false).unwrap() - 0.2).abs() < 1e-8);
        let mut inp = SmallestSingular::new(3, 5, GramSide::Input);
        assert!(inp.estimate(&a, 0.0, 40, false).unwrap() < 1e-6);
        assert!(inp.estimate(&DMatrix::zeros(4, 4), 0.0, 3, false).is_err());
    }
}
