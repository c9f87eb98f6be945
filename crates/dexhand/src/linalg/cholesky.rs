//! Cholesky factorisation `A = L L^T` of a symmetric positive definite matrix, in place, with
//! triangular solves and a rank-one update; allocation-free.

use super::LinalgError;
use nalgebra::DMatrix;

/// Largest size factored on the stack with fixed-length column updates.
const SMALL: usize = 16;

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
        if self.dim() <= SMALL {
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked just above)
                    return unsafe { self.factor_small_avx2() };
                }
            }
            return self.factor_small();
        }
        self.factor_general()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn factor_small_avx2(&mut self) -> Result<(), LinalgError> {
        self.factor_small()
    }

    /// The same left-looking factorisation for `n <= 16` on a stack copy whose columns are
    /// padded to 16 rows, so that every column update is one fixed-length loop the compiler
    /// unrolls and vectorises (the general path's short, variable-length loops cost ~8
    /// instructions per flop at n = 15). Each entry sees the same operations in the same
    /// order as [`Cholesky::factor_general`]: the factors are bit-identical.
    #[inline(always)]
    fn factor_small(&mut self) -> Result<(), LinalgError> {
        let n = self.dim();
        let l = self.factor.as_mut_slice();
        let mut cols = [[0.0f64; SMALL]; SMALL];
        for (c, col) in cols.iter_mut().enumerate().take(n) {
            col[..n].copy_from_slice(&l[c * n..(c + 1) * n]);
        }
        let mut flops = 0u64;
        for j in 0..n {
            let mut cj = cols[j];
            for k in 0..j {
                let ljk = cols[k][j];
                if ljk == 0.0 {
                    continue;
                }
                // rows < j of cj are not part of L; they are discarded below
                let ck = &cols[k];
                for i in 0..SMALL {
                    cj[i] -= ck[i] * ljk;
                }
                flops += 2 * (n - j) as u64;
            }
            let d = cj[j];
            if !(d > 0.0) {
                return Err(LinalgError::NotPositiveDefinite { pivot: j, value: d });
            }
            let s = d.sqrt();
            let inv = 1.0 / s;
            for x in cj.iter_mut() {
                *x *= inv;
            }
            cj[j] = s;
            flops += 2 + (n - j - 1) as u64;
            cols[j] = cj;
            // only the lower triangle is written back (the upper keeps `A`, as in the
            // general path)
            l[j * n + j..(j + 1) * n].copy_from_slice(&cj[j..n]);
        }
        self.flops = flops;
        Ok(())
    }

    /// Left-looking column Cholesky for any `n`.
    fn factor_general(&mut self) -> Result<(), LinalgError> {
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
        let mut rng = crate::random::SplitMix64::new(seed);
        let a = DMatrix::from_fn(n, n + 3, |_, _| rng.uniform_in(-0.5, 0.5));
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
    fn small_path_is_bit_identical_to_the_general_path() {
        for n in [1, 2, 3, 7, 15, 16] {
            let a = spd(n, 40 + n as u64);
            let mut small = Cholesky::new(n);
            small.factor(&a).unwrap();
            let mut general = Cholesky::new(n);
            general.factor.copy_from(&a);
            general.factor_general().unwrap();
            assert_eq!(small.factor, general.factor, "n = {n}");
            assert_eq!(small.flops(), general.flops());
        }
        // a zero column below the diagonal (skipped updates) and a failing pivot
        let mut a = spd(6, 3);
        for r in 3..6 {
            a[(r, 1)] = 0.0;
            a[(1, r)] = 0.0;
        }
        let mut small = Cholesky::new(6);
        let mut general = Cholesky::new(6);
        let rs = small.factor(&a);
        general.factor.copy_from(&a);
        let rg = general.factor_general();
        assert_eq!(rs.is_ok(), rg.is_ok());
        if rs.is_ok() {
            assert_eq!(small.factor, general.factor);
        }
        let bad = -DMatrix::<f64>::identity(4, 4);
        assert!(matches!(
            Cholesky::new(4).factor(&bad),
            Err(LinalgError::NotPositiveDefinite { pivot: 0, .. })
        ));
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
