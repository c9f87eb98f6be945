//! Thin SVD of a small dense matrix through the eigendecomposition of its smaller Gram
//! matrix: `J J^T = U diag(sigma^2) U^T` (when `m <= n`), `sigma_i = sqrt(lambda_i)`,
//! `v_i = J^T u_i / sigma_i` (Eq. 3.78, which also fixes the signs of `v` to those of `u`).
//! For `m > n`, `J^T J` is decomposed instead and `u_i = J v_i / sigma_i` (Eq. 3.79).
//!
//! Squaring costs accuracy only for singular values below about `sqrt(eps) sigma_max`; such
//! components are treated as null (their `v` or `u` is set to zero), which is what every
//! SDLS-family solver does with them anyway.

use super::{axpy_lanes, LinalgError, SymmetricEigen, TreeGramEigen, LANES};
use nalgebra::DMatrix;

/// A preallocated thin SVD `J = U diag(sigma) V^T` of an `m x n` matrix, `k = min(m, n)`.
#[derive(Debug, Clone)]
pub struct GramSvd {
    /// `(k)`: singular values, descending.
    pub sigma: Vec<f64>,
    /// `(m x k)`: left singular vectors as columns.
    pub u: DMatrix<f64>,
    /// `(n x k)`: right singular vectors as columns (zero for null components).
    pub v: DMatrix<f64>,
    gram: DMatrix<f64>,
    eigen: SymmetricEigen,
    /// The structured decomposition of `J J^T` for tree Jacobians (wide case).
    tree: TreeGramEigen,
    /// `(m x kp)` row-major, `kp = k` padded to [`LANES`]: `U diag(1/sigma)` transposed
    /// (wide case only).
    us: Vec<f64>,
    /// `(n x kp)` row-major: `V` before its transposition into `v` (wide case only).
    vt: Vec<f64>,
    flops: u64,
}

impl GramSvd {
    /// A workspace for `m x n` matrices.
    pub fn new(m: usize, n: usize) -> Self {
        let k = m.min(n);
        Self {
            sigma: vec![0.0; k],
            u: DMatrix::zeros(m, k),
            v: DMatrix::zeros(n, k),
            gram: DMatrix::zeros(k, k),
            eigen: SymmetricEigen::new(k),
            tree: TreeGramEigen::new(if m <= n { m } else { 0 }),
            us: vec![0.0; m * k.div_ceil(LANES) * LANES],
            vt: vec![0.0; n * k.div_ceil(LANES) * LANES],
            flops: 0,
        }
    }

    /// The shape `(m, n)` this workspace is for.
    pub fn shape(&self) -> (usize, usize) {
        (self.u.nrows(), self.v.nrows())
    }

    /// Flops of the last [`GramSvd::compute`].
    pub fn flops(&self) -> u64 {
        self.flops
    }

    /// Decomposes `j`. Components with `sigma_i <= 1e-7 sigma_max` (where squaring has lost
    /// their accuracy) get zero singular vectors on the far side. Allocation-free.
    ///
    /// # Errors
    /// [`LinalgError::Dimension`] for a wrong shape, [`LinalgError::NotConverged`] for
    /// non-finite entries.
    pub fn compute(&mut self, j: &DMatrix<f64>) -> Result<(), LinalgError> {
        self.check_shape(j)?;
        let (m, n) = self.shape();
        if m <= n {
            let flops = super::gram_rows(j, &mut self.gram);
            self.eigen.compute(&self.gram)?;
            let flops = flops + self.eigen.flops();
            self.finish_wide(j, false, flops);
            return Ok(());
        }
        let mut flops = {
            self.gram.gemm_tr(1.0, j, j, 0.0);
            (2 * m * n * n) as u64
        };
        self.eigen.compute(&self.gram)?;
        flops += self.eigen.flops();
        let k = n;
        let smax = self.eigen.values[0].max(0.0).sqrt();
        let cutoff = 1e-7 * smax;
        for i in 0..k {
            self.sigma[i] = self.eigen.values[i].max(0.0).sqrt();
        }
        self.v
            .as_mut_slice()
            .copy_from_slice(self.eigen.vectors.as_slice());
        for i in 0..k {
            let s = self.sigma[i];
            let mut far_col = self.u.column_mut(i);
            far_col.fill(0.0);
            if s > cutoff && s > 0.0 {
                for c in 0..n {
                    let w = self.v[(c, i)] / s;
                    far_col.axpy(w, &j.column(c), 1.0);
                }
                flops += (2 * m * n + n) as u64;
            }
        }
        self.flops = flops;
        Ok(())
    }

    /// [`GramSvd::compute`] for a Jacobian whose rows are grouped in end-effector `blocks`
    /// (`(start, len)`): when `J` is wide and tree-shaped (every column but at most
    /// [`super::tree_gram_eigen::MAX_SHARED`] non-zero in one block only: the whole hand,
    /// whose fingers share the wrist), `J J^T` is decomposed from that structure
    /// ([`TreeGramEigen`]: the blocks' small eigenproblems, then one rank-one update per
    /// shared column) instead of by the dense QR iteration; otherwise this is
    /// [`GramSvd::compute`]. Same result to rounding, same cutoff. Allocation-free once the
    /// block sizes have been seen.
    ///
    /// # Errors
    /// As [`GramSvd::compute`].
    pub fn compute_blocked(
        &mut self,
        j: &DMatrix<f64>,
        blocks: &[(usize, usize)],
    ) -> Result<(), LinalgError> {
        self.check_shape(j)?;
        let (m, n) = self.shape();
        if m <= n && self.tree.compute(j, blocks)? {
            let flops = self.tree.flops();
            self.finish_wide(j, true, flops);
            return Ok(());
        }
        self.compute(j)
    }

    fn check_shape(&self, j: &DMatrix<f64>) -> Result<(), LinalgError> {
        let (m, n) = self.shape();
        if j.shape() != (m, n) {
            return Err(LinalgError::Dimension {
                expected: (m, n),
                got: j.shape(),
            });
        }
        Ok(())
    }

    /// The wide case after the eigendecomposition of `J J^T` (from the tree path or the
    /// dense one): `sigma`, `U`, and `V = J^T U diag(1/sigma)` with the cutoff.
    fn finish_wide(&mut self, j: &DMatrix<f64>, tree: bool, mut flops: u64) {
        let (values, vectors) = if tree {
            (&self.tree.values, &self.tree.vectors)
        } else {
            (&self.eigen.values, &self.eigen.vectors)
        };
        let smax = values[0].max(0.0).sqrt();
        let cutoff = 1e-7 * smax;
        for (s, l) in self.sigma.iter_mut().zip(values) {
            *s = l.max(0.0).sqrt();
        }
        self.u.as_mut_slice().copy_from_slice(vectors.as_slice());
        flops += self.far_side_wide(j, cutoff);
        self.flops = flops;
    }
}

impl GramSvd {
    /// `V = J^T U diag(1/sigma)` (zero columns for `sigma_i <= cutoff`) in the wide case, as
    /// `V^T[:, c] = sum_r J[r, c] (U diag(1/sigma))^T[:, r]` over the non-zero entries of
    /// each column of `J` (a finger's joint moves one 3-row block only): one padded
    /// `k`-vector axpy per non-zero, then a transposition. Returns the flops.
    fn far_side_wide(&mut self, j: &DMatrix<f64>, cutoff: f64) -> u64 {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked just above)
                return unsafe { self.far_side_wide_avx2(j, cutoff) };
            }
        }
        self.far_side_wide_impl(j, cutoff)
    }

    /// The same loops compiled for AVX2 (runtime-dispatched, identical results).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn far_side_wide_avx2(&mut self, j: &DMatrix<f64>, cutoff: f64) -> u64 {
        self.far_side_wide_impl(j, cutoff)
    }

    #[inline(always)]
    fn far_side_wide_impl(&mut self, j: &DMatrix<f64>, cutoff: f64) -> u64 {
        let (m, n) = j.shape();
        let k = m;
        let kp = k.div_ceil(LANES) * LANES;
        let u = self.u.as_slice();
        let mut flops = 0u64;
        for i in 0..k {
            let s = self.sigma[i];
            let scale = if s > cutoff && s > 0.0 { 1.0 / s } else { 0.0 };
            for r in 0..m {
                self.us[r * kp + i] = u[i * m + r] * scale;
            }
        }
        flops += (k * m + k) as u64;
        let js = j.as_slice();
        for (col, acc) in js.chunks_exact(m).zip(self.vt.chunks_exact_mut(kp)) {
            acc.fill(0.0);
            for (r, &x) in col.iter().enumerate() {
                if x != 0.0 {
                    axpy_lanes(x, &self.us[r * kp..(r + 1) * kp], acc);
                    flops += 2 * k as u64;
                }
            }
        }
        let vs = self.v.as_mut_slice();
        for (c, row) in self.vt.chunks_exact(kp).enumerate() {
            for (i, x) in row[..k].iter().enumerate() {
                vs[i * n + c] = *x;
            }
        }
        flops
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random(m: usize, n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        DMatrix::from_fn(m, n, |_, _| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
    }

    /// The tree path of `compute_blocked` gives the SVD of `compute` (values to rounding,
    /// the same `U` columns up to sign, an exact reconstruction), and falls back to it when
    /// the matrix has no tree structure.
    #[test]
    fn blocked_equals_dense_on_trees_and_falls_back_otherwise() {
        let blocks: Vec<(usize, usize)> = (0..5).map(|b| (3 * b, 3)).collect();
        for seed in 0..20u64 {
            // two shared columns, then 4-5 private ones per 3-row block (the hand's shape)
            let dense_part = random(15, 24, seed + 100);
            let j = DMatrix::from_fn(15, 24, |r, c| {
                let owner = if c < 2 {
                    None
                } else {
                    Some(((c - 2) * 5 / 22).min(4))
                };
                match owner {
                    Some(b) if b != r / 3 => 0.0,
                    _ => dense_part[(r, c)],
                }
            });
            let mut tree = GramSvd::new(15, 24);
            tree.compute_blocked(&j, &blocks).unwrap();
            let mut dense = GramSvd::new(15, 24);
            dense.compute(&j).unwrap();
            for (a, b) in tree.sigma.iter().zip(&dense.sigma) {
                assert!((a - b).abs() < 1e-12, "sigma {a} vs {b}");
            }
            for i in 0..15 {
                let dot = tree.u.column(i).dot(&dense.u.column(i)).abs();
                assert!((dot - 1.0).abs() < 1e-8, "u_{i} differs: |dot| = {dot}");
            }
            let r = &tree.u
                * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(tree.sigma.clone()))
                * tree.v.transpose();
            assert!((r - &j).amax() < 1e-12, "reconstruction");
        }
        // a dense matrix: every column shared, so the dense path decides (same result)
        let j = random(15, 24, 7);
        let (mut a, mut b) = (GramSvd::new(15, 24), GramSvd::new(15, 24));
        a.compute_blocked(&j, &blocks).unwrap();
        b.compute(&j).unwrap();
        assert_eq!(a.sigma, b.sigma);
        let mut bad = j.clone();
        bad[(3, 3)] = f64::NAN;
        assert!(a.compute_blocked(&bad, &blocks).is_err());
    }

    #[test]
    fn matches_nalgebra_svd_wide_and_tall() {
        for (m, n) in [(15, 24), (6, 6), (24, 9), (3, 7)] {
            let a = random(m, n, (m * 31 + n) as u64);
            let mut g = GramSvd::new(m, n);
            g.compute(&a).unwrap();
            let reference = a.clone().svd(false, false).singular_values;
            let mut sorted: Vec<f64> = reference.iter().copied().collect();
            sorted.sort_by(|x, y| y.partial_cmp(x).unwrap());
            for (x, y) in g.sigma.iter().zip(&sorted) {
                assert!((x - y).abs() < 1e-10, "{m}x{n}: {x} vs {y}");
            }
            let r = &g.u
                * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(g.sigma.clone()))
                * g.v.transpose();
            assert!((r - &a).norm() < 1e-10, "{m}x{n} reconstruction");
        }
    }
}
