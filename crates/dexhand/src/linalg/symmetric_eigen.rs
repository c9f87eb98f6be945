//! Symmetric eigendecomposition `A = Q diag(values) Q^T` on preallocated buffers:
//! Householder reduction to tridiagonal form, then implicit QL/QR sweeps with Wilkinson
//! shifts (Golub & Van Loan, sec. 8.3), the rotations accumulated into `Q`.
//!
//! This is what the SDLS family needs in place of an SVD of `J`: the eigenpairs of the small
//! Gram matrix `J J^T` (15 x 15 for the hand's positions) give `sigma_i = sqrt(lambda_i)` and
//! `u_i`, and `v_i = J^T u_i / sigma_i` (see [`super::GramSvd`]).
//!
//! Layout: the working matrix and `Q` are stored column-major with the leading dimension
//! padded to a multiple of 4 (16 for `n = 15`), the padding rows kept at zero. Every column
//! operation (Householder products, each Givens rotation applied to two columns of `Q`) then
//! runs over whole 4-lane chunks, which the compiler maps onto one AVX2 instruction each
//! instead of falling back to scalar code for a trip count of 15. The padding lanes only
//! ever combine zeros, so the results are those of the unpadded algorithm; `flops()` counts
//! the arithmetic on the `n` real rows only.

use super::{LinalgError, LANES};
use nalgebra::DMatrix;

/// One chunk of a padded column.
type Lane = [f64; LANES];

/// `y += a x`, chunk by chunk.
#[inline(always)]
fn axpy(a: f64, x: &[Lane], y: &mut [Lane]) {
    for (y4, x4) in y.iter_mut().zip(x) {
        for t in 0..LANES {
            y4[t] += x4[t] * a;
        }
    }
}

/// Workspace and result of a symmetric eigendecomposition of an `n x n` matrix.
#[derive(Debug, Clone)]
pub struct SymmetricEigen {
    /// `(n)`: eigenvalues, descending, after [`SymmetricEigen::compute`].
    pub values: Vec<f64>,
    /// `(n x n)`: orthonormal eigenvectors as columns, in the order of `values`.
    pub vectors: DMatrix<f64>,
    /// Chunks per padded column (`ceil(n / LANES)`).
    cl: usize,
    /// `(cl x n)` chunks: working copy of the matrix (reduced in place), padding rows zero.
    work: Vec<Lane>,
    /// `(cl x n)` chunks: accumulated orthogonal factor, padding rows zero.
    q: Vec<Lane>,
    /// Diagonal of the tridiagonal form, then the unsorted eigenvalues.
    diag: Vec<f64>,
    /// Off-diagonal of the tridiagonal form.
    off: Vec<f64>,
    /// `(cl)` chunks: Householder vector (zero outside the active rows).
    v: Vec<Lane>,
    /// `(cl)` chunks: product scratch.
    p: Vec<Lane>,
    /// `(n)`: sort permutation.
    order: Vec<usize>,
    flops: u64,
}

impl SymmetricEigen {
    /// A workspace for `n x n` matrices.
    pub fn new(n: usize) -> Self {
        let cl = n.div_ceil(LANES);
        Self {
            values: vec![0.0; n],
            vectors: DMatrix::zeros(n, n),
            cl,
            work: vec![[0.0; LANES]; cl * n],
            q: vec![[0.0; LANES]; cl * n],
            diag: vec![0.0; n],
            off: vec![0.0; n],
            v: vec![[0.0; LANES]; cl],
            p: vec![[0.0; LANES]; cl],
            order: vec![0; n],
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
        self.flops = 0;
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA (checked just above)
                return unsafe { self.decompose_avx2(a) };
            }
        }
        self.decompose(a)
    }

    /// The same algorithm compiled for AVX2 + FMA (runtime-dispatched; results agree with the
    /// portable path to rounding).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn decompose_avx2(&mut self, a: &DMatrix<f64>) -> Result<(), LinalgError> {
        self.decompose(a)
    }

    #[inline(always)]
    fn decompose(&mut self, a: &DMatrix<f64>) -> Result<(), LinalgError> {
        if !self.load(a) {
            return Err(LinalgError::NotConverged);
        }
        self.tridiagonalize();
        self.implicit_ql()?;
        self.sort_descending();
        Ok(())
    }

    /// Copies `a` into the padded work matrix; `false` if an entry is not finite.
    #[inline(always)]
    fn load(&mut self, a: &DMatrix<f64>) -> bool {
        let (n, cl) = (self.dim(), self.cl);
        let src = a.as_slice();
        for (dst, col) in self
            .work
            .chunks_exact_mut(cl.max(1))
            .zip(src.chunks_exact(n.max(1)))
        {
            for (d4, s4) in dst.iter_mut().zip(col.chunks(LANES)) {
                d4[..s4.len()].copy_from_slice(s4);
            }
        }
        // x * 0 is 0 for finite x and NaN otherwise; lane-wise partial sums keep the test
        // off one long addition chain (the padding lanes are zero)
        let mut bad = [0.0f64; LANES];
        for x4 in &self.work {
            for t in 0..LANES {
                bad[t] += x4[t] * 0.0;
            }
        }
        (bad[0] + bad[1]) + (bad[2] + bad[3]) == 0.0
    }

    /// Householder reduction (Golub & Van Loan, Alg. 8.3.1): `work` becomes tridiagonal
    /// (diagonal in `diag`, sub-diagonal in `off[0..n-1]`), `q` the accumulated orthogonal
    /// `Q` with `A = Q T Q^T`.
    #[inline(always)]
    fn tridiagonalize(&mut self) {
        let (n, cl) = (self.dim(), self.cl);
        let a = &mut self.work[..];
        let q = &mut self.q[..];
        let at = |r: usize, c: usize| (c * cl + r / LANES, r % LANES);
        q.fill([0.0; LANES]);
        for i in 0..n {
            let (ch, t) = at(i, i);
            q[ch][t] = 1.0;
        }
        let mut flops = 0u64;
        for k in 0..n.saturating_sub(2) {
            // x = a[k+1.., k], copied chunk-wise into v from the chunk holding row k+1
            let len = n - k - 1;
            let c0 = (k + 1) / LANES;
            let v = &mut self.v[..];
            v.fill([0.0; LANES]);
            v[c0..].copy_from_slice(&a[k * cl + c0..(k + 1) * cl]);
            for r in c0 * LANES..=k + 1 {
                v[c0][r % LANES] = 0.0;
            }
            let x0 = a[k * cl + c0][(k + 1) % LANES];
            // tail = ||x[1..]||^2 (lane-wise partial sums)
            let mut sq = [0.0f64; LANES];
            for v4 in &v[c0..] {
                for t in 0..LANES {
                    sq[t] += v4[t] * v4[t];
                }
            }
            let tail = (sq[0] + sq[1]) + (sq[2] + sq[3]);
            let norm = (x0 * x0 + tail).sqrt();
            flops += 2 * len as u64 + 1;
            if tail == 0.0 {
                // already tridiagonal in this column
                self.off[k] = x0;
                continue;
            }
            let alpha = if x0 > 0.0 { -norm } else { norm };
            // v = x - alpha e1, normalised: ||v||^2 = (x0 - alpha)^2 + tail
            let v0 = x0 - alpha;
            v[c0][(k + 1) % LANES] = v0;
            let vn = (v0 * v0 + tail).sqrt();
            for v4 in &mut v[c0..] {
                for x in v4.iter_mut() {
                    *x /= vn;
                }
            }
            flops += len as u64 + 4;
            // trailing block B = a[k+1.., k+1..]; B <- H B H with H = I - 2 v v^T
            // p = B v, kk = v.p, w = 2 (p - kk v), B -= v w^T + w v^T. The products run over
            // whole chunks from the one holding row k+1; the rows <= k of p (entries outside
            // B) are cleared so that w vanishes there and the update leaves them as they are.
            let p = &mut self.p[..];
            p.fill([0.0; LANES]);
            for c in k + 1..n {
                let vc = v[c / LANES][c % LANES];
                axpy(vc, &a[c * cl + c0..(c + 1) * cl], &mut p[c0..]);
            }
            for r in c0 * LANES..=k {
                p[r / LANES][r % LANES] = 0.0;
            }
            let mut dot = [0.0f64; LANES];
            for (p4, v4) in p[c0..].iter().zip(&v[c0..]) {
                for t in 0..LANES {
                    dot[t] += p4[t] * v4[t];
                }
            }
            let kk = (dot[0] + dot[1]) + (dot[2] + dot[3]);
            for (p4, v4) in p.iter_mut().zip(v.iter()) {
                for t in 0..LANES {
                    p4[t] = 2.0 * (p4[t] - kk * v4[t]);
                }
            }
            for c in k + 1..n {
                let (vc, wc) = (v[c / LANES][c % LANES], p[c / LANES][c % LANES]);
                let col = &mut a[c * cl + c0..(c + 1) * cl];
                for ((b4, v4), p4) in col.iter_mut().zip(&v[c0..]).zip(&p[c0..]) {
                    for t in 0..LANES {
                        b4[t] -= v4[t] * wc + p4[t] * vc;
                    }
                }
            }
            flops += (2 * len * len + 2 * len + 3 * len + 4 * len * len) as u64;
            self.off[k] = alpha;
            // accumulate Q <- Q H on columns k+1.. : s = Q v, Q -= 2 s v^T (column-wise)
            let s = &mut self.p[..];
            s.fill([0.0; LANES]);
            for c in k + 1..n {
                axpy(v[c / LANES][c % LANES], &q[c * cl..(c + 1) * cl], s);
            }
            for c in k + 1..n {
                axpy(
                    -2.0 * v[c / LANES][c % LANES],
                    s,
                    &mut q[c * cl..(c + 1) * cl],
                );
            }
            flops += (4 * n * len + len) as u64;
        }
        for i in 0..n {
            let (ch, t) = at(i, i);
            self.diag[i] = a[ch][t];
        }
        if n >= 2 {
            let (ch, t) = at(n - 1, n - 2);
            self.off[n - 2] = a[ch][t];
        }
        if n >= 1 {
            self.off[n - 1] = 0.0;
        }
        self.flops += flops;
    }

    /// Implicit symmetric QR sweeps with Wilkinson shifts on the tridiagonal `(diag, off)`,
    /// rotations accumulated into `q` (Golub & Van Loan, Alg. 8.3.2/8.3.3).
    #[inline(always)]
    fn implicit_ql(&mut self) -> Result<(), LinalgError> {
        let (n, cl) = (self.dim(), self.cl);
        if n < 2 {
            return Ok(());
        }
        let d = &mut self.diag;
        let e = &mut self.off;
        let q = &mut self.q[..];
        let mut flops = 0u64;
        // an off-diagonal entry is negligible below eps times its neighbours, or below
        // sqrt(MIN_POSITIVE) ~ 1.5e-154 (LAPACK's `dsteqr` safe-minimum term): in a block of
        // entries that small the squares underflow, the shifts lose their meaning and the
        // relative test alone can cycle until the iteration cap
        let floor = f64::MIN_POSITIVE.sqrt();
        let mut h = n - 1;
        let mut iterations = 0usize;
        while h > 0 {
            // deflate converged trailing entries
            if e[h - 1].abs() <= f64::EPSILON * (d[h - 1].abs() + d[h].abs())
                || e[h - 1].abs() <= floor
            {
                e[h - 1] = 0.0;
                h -= 1;
                continue;
            }
            // start of the unreduced block ending at h
            let mut l = h - 1;
            while l > 0
                && e[l - 1].abs() > f64::EPSILON * (d[l - 1].abs() + d[l].abs())
                && e[l - 1].abs() > floor
            {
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
                // Q <- Q P^T on columns k, k+1 (whole padded columns)
                let (left, right) = q.split_at_mut((k + 1) * cl);
                let qk = &mut left[k * cl..];
                let qk1 = &mut right[..cl];
                for (u4, w4) in qk.iter_mut().zip(qk1.iter_mut()) {
                    let (a, b) = (*u4, *w4);
                    for t in 0..LANES {
                        u4[t] = c * a[t] + s * b[t];
                        w4[t] = -s * a[t] + c * b[t];
                    }
                }
                flops += 6 * n as u64;
            }
        }
        self.flops += flops;
        Ok(())
    }

    /// Writes `values` (descending) and `vectors` (the matching unpadded columns of `q`),
    /// a selection sort on the indices, deterministic for ties.
    #[inline(always)]
    fn sort_descending(&mut self) {
        let (n, cl) = (self.dim(), self.cl);
        for (i, o) in self.order.iter_mut().enumerate() {
            *o = i;
        }
        for i in 0..n {
            let mut best = i;
            for j in i + 1..n {
                if self.diag[self.order[j]] > self.diag[self.order[best]] {
                    best = j;
                }
            }
            self.order.swap(i, best);
        }
        let out = self.vectors.as_mut_slice();
        for (i, &src) in self.order.iter().enumerate() {
            self.values[i] = self.diag[src];
            let col = self.q[src * cl..(src + 1) * cl].iter().flatten();
            for (dst, x) in out[i * n..(i + 1) * n].iter_mut().zip(col) {
                *dst = *x;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_symmetric(n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = crate::random::SplitMix64::new(seed);
        let a = DMatrix::from_fn(n, n, |_, _| rng.uniform_in(-0.5, 0.5));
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

    /// `Q diag(values) Q^T` with a seeded random orthogonal `Q` (QR of a random matrix).
    fn with_spectrum(values: &[f64], seed: u64) -> DMatrix<f64> {
        let n = values.len();
        let q = random_symmetric(n, seed).qr().q();
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(values.to_vec()));
        let a = &q * d * q.transpose();
        // exactly symmetric
        (&a + a.transpose()) * 0.5
    }

    #[test]
    fn clustered_equal_and_graded_spectra() {
        // equal and near-equal eigenvalues (three alike fingers), 15 x 15 as in SDLS
        let mut vals = vec![0.0; 15];
        for (i, x) in vals.iter_mut().enumerate() {
            *x = match i % 5 {
                0..=2 => 0.04 + 1e-13 * i as f64,
                3 => 0.02,
                _ => 0.01 * (1.0 + i as f64),
            };
        }
        check(&with_spectrum(&vals, 7));
        // one eigenvalue of multiplicity 15 is a multiple of the identity: rotate it anyway
        check(&with_spectrum(&[2.5; 15], 8));
        // graded: eigenvalues from 1 down to 1e-14, and a graded Gram matrix
        let graded: Vec<f64> = (0..15i32).map(|i| 10f64.powi(-i)).collect();
        check(&with_spectrum(&graded, 9));
        let j = DMatrix::from_fn(15, 24, |r, c| {
            10f64.powi(-((r / 3) as i32)) * ((r * 7 + c * 3) % 11) as f64 / 11.0
        });
        check(&(&j * j.transpose()));
        // rank 2 (two wrist columns only) and zero
        let w = DMatrix::from_fn(15, 2, |r, c| (r as f64 - 7.0) * (c as f64 + 0.5));
        check(&(&w * w.transpose()));
        check(&DMatrix::zeros(15, 15));
        // every size that pads differently
        for n in 1..=17 {
            check(&random_symmetric(n, 1000 + n as u64));
        }
    }

    #[test]
    fn eigenvectors_match_nalgebra_up_to_sign() {
        // well-separated spectrum: each eigenvector is unique up to sign
        let vals: Vec<f64> = (0..15).map(|i| 3.0 - 0.2 * i as f64).collect();
        let a = with_spectrum(&vals, 11);
        let mut e = SymmetricEigen::new(15);
        e.compute(&a).unwrap();
        let reference = a.clone().symmetric_eigen();
        for i in 0..15 {
            let (r, _) = reference
                .eigenvalues
                .iter()
                .enumerate()
                .min_by(|x, y| {
                    (x.1 - e.values[i])
                        .abs()
                        .partial_cmp(&(y.1 - e.values[i]).abs())
                        .unwrap()
                })
                .unwrap();
            let dot = e.vectors.column(i).dot(&reference.eigenvectors.column(r));
            assert!((dot.abs() - 1.0).abs() < 1e-12, "vector {i}: |dot| = {dot}");
        }
    }

    #[test]
    fn a_block_of_vanishing_eigenvalues_deflates() {
        // the tridiagonal form met by the extended SDLS Gram matrix of a hand with joints out of
        // the solve (zero columns): a trailing block of entries below 1e-154, where the relative
        // deflation test alone cycled until the iteration cap (it returned `NotConverged`)
        let d = [
            0.0151, 0.0968, 0.0248, 0.0556, 2.25e-3, 1.69e-3, 2.23e-3, 2.52e-3, 8.46e-4, 2.24e-4,
            6.23e-4, -3.7e-18, -5.0e-18, -1.73e-18, 1.78e-18, -2.98e-47, -4.64e-109, 1.51e-109,
            1.38e-143, -6.60e-143, 9.76e-160, -9.09e-159, -6.37e-168, -8.40e-171,
        ];
        let e = [
            -0.0360, -9.50e-3, -0.0305, 7.47e-4, -7.96e-4, -1.26e-3, 6.89e-4, 1.04e-3, -1.93e-4,
            -1.42e-4, 1.01e-16, 4.61e-18, 2.01e-18, -5.16e-19, -9.52e-33, -4.86e-63, 2.40e-94,
            8.15e-123, 3.88e-139, -2.51e-157, 3.66e-160, -2.41e-163, 2.31e-169,
        ];
        let n = d.len();
        let mut a = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&d));
        for i in 0..n - 1 {
            a[(i + 1, i)] = e[i];
            a[(i, i + 1)] = e[i];
        }
        // (nalgebra's `symmetric_eigen` returns NaN eigenvalues for this matrix, so the
        // reference is the reconstruction, orthogonality and the trace)
        let mut eig = SymmetricEigen::new(n);
        eig.compute(&a).unwrap();
        let values = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(eig.values.clone()));
        let r = &eig.vectors * values * eig.vectors.transpose();
        assert!((r - &a).norm() < 1e-14 * a.norm(), "reconstruction");
        let o = eig.vectors.transpose() * &eig.vectors - DMatrix::identity(n, n);
        assert!(o.norm() < 1e-13, "orthogonality");
        let trace: f64 = eig.values.iter().sum();
        assert!((trace - a.trace()).abs() < 1e-15 * a.norm());
        assert!(eig.values.windows(2).all(|w| w[0] >= w[1]));
    }

    #[test]
    fn same_input_same_output() {
        let a = random_symmetric(15, 42);
        let mut e1 = SymmetricEigen::new(15);
        let mut e2 = SymmetricEigen::new(15);
        e1.compute(&a).unwrap();
        e2.compute(&random_symmetric(15, 5)).unwrap();
        e2.compute(&a).unwrap();
        assert_eq!(e1.values, e2.values);
        assert_eq!(e1.vectors, e2.vectors);
    }

    #[test]
    fn infinity_is_an_error_and_the_workspace_recovers() {
        let mut e = SymmetricEigen::new(15);
        let mut a = random_symmetric(15, 3);
        a[(14, 2)] = f64::INFINITY;
        assert_eq!(e.compute(&a), Err(LinalgError::NotConverged));
        check(&random_symmetric(15, 3));
        let b = random_symmetric(15, 3);
        e.compute(&b).unwrap();
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(e.values.clone()));
        assert!((&e.vectors * d * e.vectors.transpose() - &b).norm() < 1e-12 * b.norm());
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
