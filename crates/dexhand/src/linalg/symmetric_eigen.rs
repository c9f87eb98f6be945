//! Symmetric eigendecomposition `A = Q diag(values) Q^T` on preallocated buffers:
//! Householder reduction to tridiagonal form, then implicit QL/QR sweeps with Wilkinson
//! shifts (Golub & Van Loan, sec. 8.3), the rotations accumulated into `Q`.
//!
//! This is what the SDLS family needs in place of an SVD of `J`: the eigenpairs of the small
//! Gram matrix `J J^T` (15 x 15 for the hand's positions) give `sigma_i = sqrt(lambda_i)` and
//! `u_i`, and `v_i = J^T u_i / sigma_i` (see [`super::GramSvd`]).

use super::LinalgError;
use nalgebra::DMatrix;

/// Workspace and result of a symmetric eigendecomposition of an `n x n` matrix.
#[derive(Debug, Clone)]
pub struct SymmetricEigen {
    /// `(n)`: eigenvalues, descending, after [`SymmetricEigen::compute`].
    pub values: Vec<f64>,
    /// `(n x n)`: orthonormal eigenvectors as columns, in the order of `values`.
    pub vectors: DMatrix<f64>,
    /// Working copy of the matrix (reduced in place).
    work: DMatrix<f64>,
    /// Off-diagonal of the tridiagonal form.
    off: Vec<f64>,
    /// Householder vector scratch.
    v: Vec<f64>,
    p: Vec<f64>,
    flops: u64,
}

impl SymmetricEigen {
    /// A workspace for `n x n` matrices.
    pub fn new(n: usize) -> Self {
        Self {
            values: vec![0.0; n],
            vectors: DMatrix::zeros(n, n),
            work: DMatrix::zeros(n, n),
            off: vec![0.0; n],
            v: vec![0.0; n],
            p: vec![0.0; n],
            flops: 0,
        }
    }

    /// Size `n`.
    pub fn dim(&self) -> usize {
        self.values.len()
    }

    /// Flops of the last [`SymmetricEigen::compute`].
    pub fn flops(&self) -> u64 {
        self.flops
    }

    /// Decomposes the symmetric matrix `a` (`n x n`; both triangles are read and assumed
    /// equal). Allocation-free.
    ///
    /// # Errors
    /// [`LinalgError::Dimension`] for a wrong size, [`LinalgError::NotConverged`] if the QL
    /// iteration fails (only for NaN or infinite input).
    pub fn compute(&mut self, a: &DMatrix<f64>) -> Result<(), LinalgError> {
        let n = self.dim();
        if a.shape() != (n, n) {
            return Err(LinalgError::Dimension {
                expected: (n, n),
                got: a.shape(),
            });
        }
        if a.iter().any(|x| !x.is_finite()) {
            return Err(LinalgError::NotConverged);
        }
        self.work.as_mut_slice().copy_from_slice(a.as_slice());
        self.flops = 0;
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA (checked just above)
                return unsafe { self.decompose_avx2() };
            }
        }
        self.decompose()
    }

    /// The same algorithm compiled for AVX2 + FMA (runtime-dispatched; results agree with the
    /// portable path to rounding).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn decompose_avx2(&mut self) -> Result<(), LinalgError> {
        self.decompose()
    }

    #[inline(always)]
    fn decompose(&mut self) -> Result<(), LinalgError> {
        self.tridiagonalize();
        self.implicit_ql()?;
        self.sort_descending();
        Ok(())
    }

    /// Householder reduction: `work` becomes tridiagonal (diagonal in `values`, sub-diagonal
    /// in `off[0..n-1]`), `vectors` the accumulated orthogonal `Q` with `A = Q T Q^T`.
    #[inline(always)]
    fn tridiagonalize(&mut self) {
        let n = self.dim();
        let a = self.work.as_mut_slice();
        let q = self.vectors.as_mut_slice();
        q.fill(0.0);
        for i in 0..n {
            q[i * n + i] = 1.0;
        }
        let mut flops = 0u64;
        for k in 0..n.saturating_sub(2) {
            // x = a[k+1.., k]
            let len = n - k - 1;
            let x = &a[k * n + k + 1..k * n + n];
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            flops += 2 * len as u64 + 1;
            let tail: f64 = x[1..].iter().map(|v| v * v).sum();
            if tail == 0.0 {
                // already tridiagonal in this column
                self.off[k] = x[0];
                continue;
            }
            let alpha = if x[0] > 0.0 { -norm } else { norm };
            // v = x - alpha e1, normalised
            let v = &mut self.v[..len];
            v.copy_from_slice(x);
            v[0] -= alpha;
            let vn = v.iter().map(|t| t * t).sum::<f64>().sqrt();
            v.iter_mut().for_each(|t| *t /= vn);
            flops += 4 * len as u64 + 2;
            // trailing block B = a[k+1.., k+1..]; B <- H B H with H = I - 2 v v^T
            // p = B v, kk = v.p, w = 2 (p - kk v), B -= v w^T + w v^T
            let p = &mut self.p[..len];
            p.fill(0.0);
            for (c, vc) in v.iter().enumerate() {
                let col = &a[(k + 1 + c) * n + k + 1..(k + 1 + c) * n + n];
                for (pr, br) in p.iter_mut().zip(col) {
                    *pr += br * vc;
                }
            }
            let kk: f64 = p.iter().zip(v.iter()).map(|(a, b)| a * b).sum();
            for (pr, vr) in p.iter_mut().zip(v.iter()) {
                *pr = 2.0 * (*pr - kk * vr);
            }
            for c in 0..len {
                let (vc, wc) = (v[c], p[c]);
                let col = &mut a[(k + 1 + c) * n + k + 1..(k + 1 + c) * n + n];
                for ((b, vr), pr) in col.iter_mut().zip(v.iter()).zip(p.iter()) {
                    *b -= vr * wc + pr * vc;
                }
            }
            flops += (2 * len * len + 2 * len + 3 * len + 4 * len * len) as u64;
            self.off[k] = alpha;
            // accumulate Q <- Q H on columns k+1.. : s = Q v, Q -= 2 s v^T (column-wise)
            let sq = &mut self.p[..n];
            sq.fill(0.0);
            for c in 0..len {
                let vc = v[c];
                let col = &q[(k + 1 + c) * n..(k + 2 + c) * n];
                for (sr, qr) in sq.iter_mut().zip(col) {
                    *sr += qr * vc;
                }
            }
            for c in 0..len {
                let f = 2.0 * v[c];
                let col = &mut q[(k + 1 + c) * n..(k + 2 + c) * n];
                for (qr, sr) in col.iter_mut().zip(sq.iter()) {
                    *qr -= sr * f;
                }
            }
            flops += (4 * n * len) as u64;
        }
        for i in 0..n {
            self.values[i] = a[i * n + i];
        }
        if n >= 2 {
            self.off[n - 2] = a[(n - 2) * n + n - 1];
        }
        if n >= 1 {
            self.off[n - 1] = 0.0;
        }
        self.flops += flops;
    }

    /// Implicit symmetric QR sweeps with Wilkinson shifts on the tridiagonal `(values, off)`,
    /// rotations accumulated into `vectors` (Golub & Van Loan, Alg. 8.3.2/8.3.3).
    #[inline(always)]
    fn implicit_ql(&mut self) -> Result<(), LinalgError> {
        let n = self.dim();
        if n < 2 {
            return Ok(());
        }
        let d = &mut self.values;
        let e = &mut self.off;
        let q = self.vectors.as_mut_slice();
        let mut flops = 0u64;
        let mut h = n - 1;
        let mut iterations = 0usize;
        while h > 0 {
            // deflate converged trailing entries
            if e[h - 1].abs() <= f64::EPSILON * (d[h - 1].abs() + d[h].abs()) {
                e[h - 1] = 0.0;
                h -= 1;
                continue;
            }
            // start of the unreduced block ending at h
            let mut l = h - 1;
            while l > 0 && e[l - 1].abs() > f64::EPSILON * (d[l - 1].abs() + d[l].abs()) {
                l -= 1;
            }
            iterations += 1;
            if iterations > 60 * n {
                return Err(LinalgError::NotConverged);
            }
            // Wilkinson shift from the trailing 2 x 2
            let t = 0.5 * (d[h - 1] - d[h]);
            let b2 = e[h - 1] * e[h - 1];
            let denom = t + if t >= 0.0 { 1.0 } else { -1.0 } * (t * t + b2).sqrt();
            let mu = if denom != 0.0 {
                d[h] - b2 / denom
            } else {
                d[h]
            };
            let mut x = d[l] - mu;
            let mut z = e[l];
            flops += 10;
            for k in l..h {
                let r = (x * x + z * z).sqrt();
                let (c, s) = if r == 0.0 { (1.0, 0.0) } else { (x / r, z / r) };
                if k > l {
                    e[k - 1] = r;
                }
                let (a, b, cc) = (d[k], e[k], d[k + 1]);
                let cs = c * s;
                d[k] = c * c * a + 2.0 * cs * b + s * s * cc;
                d[k + 1] = s * s * a - 2.0 * cs * b + c * c * cc;
                e[k] = (c * c - s * s) * b + cs * (cc - a);
                flops += 25;
                if k + 1 < h {
                    x = e[k];
                    z = s * e[k + 1];
                    e[k + 1] *= c;
                    flops += 2;
                }
                // Q <- Q P^T on columns k, k+1
                let (left, right) = q.split_at_mut((k + 1) * n);
                let qk = &mut left[k * n..(k + 1) * n];
                let qk1 = &mut right[..n];
                for (u, w) in qk.iter_mut().zip(qk1.iter_mut()) {
                    let (a, b) = (*u, *w);
                    *u = c * a + s * b;
                    *w = -s * a + c * b;
                }
                flops += 6 * n as u64;
            }
        }
        self.flops += flops;
        Ok(())
    }

    #[inline(always)]
    fn sort_descending(&mut self) {
        let n = self.dim();
        for i in 0..n {
            let mut best = i;
            for j in i + 1..n {
                if self.values[j] > self.values[best] {
                    best = j;
                }
            }
            if best != i {
                self.values.swap(i, best);
                self.vectors.swap_columns(i, best);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_symmetric(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        let a = DMatrix::from_fn(n, n, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        &a + a.transpose()
    }

    fn check(a: &DMatrix<f64>) {
        let n = a.nrows();
        let mut e = SymmetricEigen::new(n);
        e.compute(a).unwrap();
        // reconstruction and orthogonality
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(e.values.clone()));
        let r = &e.vectors * d * e.vectors.transpose();
        assert!((r - a).norm() < 1e-12 * (1.0 + a.norm()), "reconstruction");
        let o = e.vectors.transpose() * &e.vectors - DMatrix::identity(n, n);
        assert!(o.norm() < 1e-12, "orthogonality");
        // against nalgebra's eigenvalues
        let mut reference: Vec<f64> = a
            .clone()
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .copied()
            .collect();
        reference.sort_by(|x, y| y.partial_cmp(x).unwrap());
        for (x, y) in e.values.iter().zip(&reference) {
            assert!((x - y).abs() < 1e-12 * (1.0 + a.norm()));
        }
        for w in e.values.windows(2) {
            assert!(w[0] >= w[1]);
        }
    }

    #[test]
    fn random_matrices_of_several_sizes() {
        for n in [1, 2, 3, 5, 15, 24, 30] {
            for seed in 0..5 {
                check(&random_symmetric(n, seed + 100 * n as u64));
            }
        }
    }

    #[test]
    fn degenerate_and_diagonal_and_zero() {
        check(&DMatrix::identity(6, 6));
        check(&DMatrix::zeros(5, 5));
        let mut a =
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![3.0, 1.0, 3.0, 0.0, -2.0]));
        a[(0, 4)] = 1e-9;
        a[(4, 0)] = 1e-9;
        check(&a);
        // rank-deficient Gram matrix
        let j = DMatrix::from_fn(8, 3, |r, c| (r as f64 + 1.0) * (c as f64 - 1.0));
        check(&(&j * j.transpose()));
    }

    #[test]
    fn nan_is_an_error() {
        let mut a = DMatrix::identity(3, 3);
        a[(1, 1)] = f64::NAN;
        assert_eq!(
            SymmetricEigen::new(3).compute(&a),
            Err(LinalgError::NotConverged)
        );
    }
}
