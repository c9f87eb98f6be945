//! Cholesky factorisation `A = L L^T` of a symmetric positive definite matrix, in place, with
//! triangular solves and a rank-one update; allocation-free.

use super::LinalgError;
use nalgebra::DMatrix;

/// A preallocated Cholesky factor of an `n x n` matrix (the lower triangle of `factor`).
#[derive(Debug, Clone)]
pub struct Cholesky {
    /// `(n x n)`: the factor `L` in the lower triangle after [`Cholesky::factor`].
    pub factor: DMatrix<f64>,
    flops: u64,
}

impl Cholesky {
    /// A workspace for `n x n` matrices.
    pub fn new(n: usize) -> Self {
        Self {
            factor: DMatrix::zeros(n, n),
            flops: 0,
        }
    }

    /// Size `n`.
    pub fn dim(&self) -> usize {
        self.factor.nrows()
    }

    /// Factors `a` (only its lower triangle is read). Flops: `n^3/3 + O(n^2)`.
    ///
    /// # Errors
    /// [`LinalgError::NotPositiveDefinite`] at the first pivot `<= 0` (or NaN).
    pub fn factor(&mut self, a: &DMatrix<f64>) -> Result<(), LinalgError> {
        let n = self.dim();
        if a.shape() != (n, n) {
            return Err(LinalgError::Dimension {
                expected: (n, n),
                got: a.shape(),
            });
        }
        self.factor.as_mut_slice().copy_from_slice(a.as_slice());
        self.factor_in_place()
    }

    /// Factors the matrix already stored in `self.factor` (lower triangle).
    ///
    /// # Errors
    /// As [`Cholesky::factor`].
    pub fn factor_in_place(&mut self) -> Result<(), LinalgError> {
        let n = self.dim();
        let l = self.factor.as_mut_slice();
        let mut flops = 0u64;
        // column-major, left-looking: column j from the columns before it
        for j in 0..n {
            let (left, right) = l.split_at_mut(j * n);
            let col_j = &mut right[j..n];
            for k in 0..j {
                let col_k = &left[k * n + j..(k + 1) * n];
                let ljk = col_k[0];
                if ljk == 0.0 {
                    continue;
                }
                for (a, b) in col_j.iter_mut().zip(col_k) {
                    *a -= b * ljk;
                }
                flops += 2 * (n - j) as u64;
            }
            let d = col_j[0];
            if !(d > 0.0) {
                return Err(LinalgError::NotPositiveDefinite { pivot: j, value: d });
            }
            let s = d.sqrt();
            col_j[0] = s;
            let inv = 1.0 / s;
            for x in &mut col_j[1..] {
                *x *= inv;
            }
            flops += 2 + (n - j - 1) as u64;
        }
        self.flops = flops;
        Ok(())
    }

    /// Solves `L L^T x = b` in place (`b` becomes `x`). Flops: `2 n^2`.
    pub fn solve_in_place(&self, b: &mut [f64]) -> u64 {
        let n = self.dim();
        let l = self.factor.as_slice();
        let b = &mut b[..n];
        // forward: L y = b
        for j in 0..n {
            let col = &l[j * n + j..(j + 1) * n];
            let yj = b[j] / col[0];
            b[j] = yj;
            for (bi, lij) in b[j + 1..].iter_mut().zip(&col[1..]) {
                *bi -= lij * yj;
            }
        }
        // backward: L^T x = y
        for j in (0..n).rev() {
            let col = &l[j * n + j..(j + 1) * n];
            let mut s = b[j];
            for (lij, bi) in col[1..].iter().zip(&b[j + 1..]) {
                s -= lij * bi;
            }
            b[j] = s / col[0];
        }
        (2 * n * n) as u64
    }

    /// Updates the factor to that of `A + alpha x x^T` for `alpha > 0` (a rank-one update in
    /// `O(n^2)`; `x` is overwritten). Flops: about `4 n^2`.
    pub fn rank_one_update(&mut self, alpha: f64, x: &mut [f64]) -> u64 {
        let n = self.dim();
        let l = self.factor.as_mut_slice();
        let s = alpha.sqrt();
        x.iter_mut().for_each(|v| *v *= s);
        for k in 0..n {
            let lkk = l[k * n + k];
            let r = (lkk * lkk + x[k] * x[k]).sqrt();
            let c = r / lkk;
            let sn = x[k] / lkk;
            l[k * n + k] = r;
            for i in k + 1..n {
                let lik = (l[k * n + i] + sn * x[i]) / c;
                x[i] = c * x[i] - sn * lik;
                l[k * n + i] = lik;
            }
        }
        (4 * n * n + 6 * n) as u64
    }

    /// Flops of the last [`Cholesky::factor`].
    pub fn flops(&self) -> u64 {
        self.flops
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        let a = DMatrix::from_fn(n, n + 3, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        &a * a.transpose() + DMatrix::identity(n, n) * 1e-3
    }

    #[test]
    fn factor_and_solve_match_nalgebra() {
        let a = spd(9, 1);
        let mut c = Cholesky::new(9);
        c.factor(&a).unwrap();
        let b: Vec<f64> = (0..9).map(|i| i as f64 - 3.0).collect();
        let mut x = b.clone();
        c.solve_in_place(&mut x);
        let r = &a * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b);
        assert!(r.norm() < 1e-10);
    }

    #[test]
    fn rank_one_update_equals_refactor() {
        let a = spd(7, 2);
        let mut c = Cholesky::new(7);
        c.factor(&a).unwrap();
        let u: Vec<f64> = (0..7).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut w = u.clone();
        c.rank_one_update(2.5, &mut w);
        let uu = nalgebra::DVector::from_vec(u);
        let mut d = Cholesky::new(7);
        d.factor(&(a + &uu * uu.transpose() * 2.5)).unwrap();
        for i in 0..7 {
            for j in 0..=i {
                assert!((c.factor[(i, j)] - d.factor[(i, j)]).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn not_positive_definite_is_an_error() {
        let mut a = DMatrix::identity(3, 3);
        a[(2, 2)] = -1.0;
        let mut c = Cholesky::new(3);
        assert!(matches!(
            c.factor(&a),
            Err(LinalgError::NotPositiveDefinite { pivot: 2, .. })
        ));
        a[(2, 2)] = f64::NAN;
        assert!(c.factor(&a).is_err());
    }
}
