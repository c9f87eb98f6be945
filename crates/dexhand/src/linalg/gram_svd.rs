//! Thin SVD of a small dense matrix through the eigendecomposition of its smaller Gram
//! matrix: `J J^T = U diag(sigma^2) U^T` (when `m <= n`), `sigma_i = sqrt(lambda_i)`,
//! `v_i = J^T u_i / sigma_i` (Eq. 3.78, which also fixes the signs of `v` to those of `u`).
//! For `m > n`, `J^T J` is decomposed instead and `u_i = J v_i / sigma_i` (Eq. 3.79).
//!
//! Squaring costs accuracy only for singular values below about `sqrt(eps) sigma_max`; such
//! components are treated as null (their `v` or `u` is set to zero), which is what every
//! SDLS-family solver does with them anyway.

use super::{lanes, LinalgError, SymmetricEigen, TreeGramEigen, LANES};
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
    /// `(kp)`: `1/sigma_i`, zero for null components and the padding (wide case only).
    scale: Vec<f64>,
    /// `(m)` scratch: the non-zero rows of one column of `J`.
    nonzero_rows: Vec<usize>,
    /// `(n)`: each column's non-zero rows as bits, from the AVX2 far side (`m <= 32`), and
    /// whether the last wide decomposition set them.
    column_masks: Vec<u64>,
    masks_valid: bool,
    /// Whether the AVX2 kernels run (set when the CPU has them; the tests clear it to check
    /// the portable code, which gives the same bits).
    pub(crate) simd: bool,
    flops: u64,
}

/// The far side of a wide decomposition in row layout, padded to `kp` (a multiple of four)
/// columns for the kernels that work across singular values: row `r` of `us` is
/// `(u_{r,i} / sigma_i)_i` and row `c` of `vt` is `(v_{c,i})_i`, both zero in the padding
/// and for the null components (`scale_i = 0`).
#[derive(Debug, Clone, Copy)]
pub struct WideRows<'a> {
    /// Singular values, `k` of them.
    pub k: usize,
    /// Padded row length.
    pub kp: usize,
    /// `(kp)`: `1/sigma_i`, or zero.
    pub scale: &'a [f64],
    /// `(m x kp)` row-major: `U diag(scale)`.
    pub us: &'a [f64],
    /// `(n x kp)` row-major: `V`.
    pub vt: &'a [f64],
    /// `(n)`: the non-zero rows of each column of `J` as bits, when known (`m <= 32`, from
    /// the AVX2 far side).
    pub column_masks: Option<&'a [u64]>,
    /// Whether kernels reading this may use AVX2 (the decomposition's choice).
    pub simd: bool,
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
            scale: vec![0.0; k.div_ceil(LANES) * LANES],
            nonzero_rows: vec![0; m],
            column_masks: vec![0; n],
            masks_valid: false,
            simd: super::simd_available(),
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
            self.finish_wide(j, false, flops, true);
            return Ok(());
        }
        let mut flops = { super::gram_columns(j, &mut self.gram) };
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
        self.blocked(j, blocks, true)
    }

    /// [`GramSvd::compute_blocked`] for a wide `J` whose far side is read in row layout
    /// ([`GramSvd::wide_rows`]) only: `sigma` and the row layout are set; on the tree path
    /// `u` and `v` are left as they were (the row layout is built from the eigenvectors
    /// directly), on the dense path `u` is set. A tall `J` gets the whole
    /// [`GramSvd::compute`].
    ///
    /// # Errors
    /// As [`GramSvd::compute`].
    pub fn compute_blocked_rows(
        &mut self,
        j: &DMatrix<f64>,
        blocks: &[(usize, usize)],
    ) -> Result<(), LinalgError> {
        self.blocked(j, blocks, false)
    }

    /// The far side in row layout after a wide decomposition (`None` for a tall shape).
    pub fn wide_rows(&self) -> Option<WideRows<'_>> {
        let (m, n) = self.shape();
        (m <= n).then(|| WideRows {
            k: m,
            kp: self.scale.len(),
            scale: &self.scale,
            us: &self.us,
            vt: &self.vt,
            column_masks: self.masks_valid.then_some(&self.column_masks[..]),
            simd: self.simd,
        })
    }

    fn blocked(
        &mut self,
        j: &DMatrix<f64>,
        blocks: &[(usize, usize)],
        fill_v: bool,
    ) -> Result<(), LinalgError> {
        self.check_shape(j)?;
        let (m, n) = self.shape();
        if m <= n && self.tree.compute(j, blocks)? {
            let flops = self.tree.flops();
            self.finish_wide(j, true, flops, fill_v);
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
    /// dense one): `sigma`, `U`, and `V = J^T U diag(1/sigma)` with the cutoff (into `v`
    /// too when `fill_v`).
    fn finish_wide(&mut self, j: &DMatrix<f64>, tree: bool, mut flops: u64, fill_v: bool) {
        let (values, vectors) = if tree {
            (&self.tree.values, &self.tree.vectors)
        } else {
            (&self.eigen.values, &self.eigen.vectors)
        };
        let smax = values[0].max(0.0).sqrt();
        let cutoff = 1e-7 * smax;
        #[cfg(target_arch = "x86_64")]
        let done = self.simd && {
            // SAFETY: `simd` is only set when the CPU supports AVX2
            unsafe { avx2::sigma_and_scale(values, cutoff, &mut self.sigma, &mut self.scale) };
            true
        };
        #[cfg(not(target_arch = "x86_64"))]
        let done = false;
        if !done {
            for (s, l) in self.sigma.iter_mut().zip(values) {
                *s = l.max(0.0).sqrt();
            }
            set_scale(&self.sigma, cutoff, &mut self.scale);
        }
        // the row layout reads the tree's eigenvectors where `u` is not asked for
        let source = if tree && !fill_v {
            FarSource::Tree
        } else {
            self.u.as_mut_slice().copy_from_slice(vectors.as_slice());
            FarSource::U
        };
        flops += self.far_side_wide(j, fill_v, source, tree);
        self.flops = flops;
    }
}

impl GramSvd {
    /// `V = J^T U diag(scale)` (`scale` set: zero columns below the cutoff) in the wide case, as
    /// `V^T[:, c] = sum_r J[r, c] (U diag(1/sigma))^T[:, r]` over the non-zero entries of
    /// each column of `J` (a finger's joint moves one 3-row block only): per four-lane chunk
    /// of the padded row, one accumulator over the column's non-zero rows, then (when
    /// `fill_v`) a transposition. Returns the flops.
    fn far_side_wide(
        &mut self,
        j: &DMatrix<f64>,
        fill_v: bool,
        source: FarSource,
        tree: bool,
    ) -> u64 {
        let (m, n) = j.shape();
        let k = m;
        let kp = self.scale.len();
        let u = match source {
            FarSource::Tree => self.tree.vectors.as_slice(),
            FarSource::U => self.u.as_slice(),
        };
        #[cfg(target_arch = "x86_64")]
        let transposed = if self.simd {
            // SAFETY: `simd` is only set when the CPU supports AVX2
            unsafe { avx2::scaled_transpose(u, m, k, &self.scale, &mut self.us) };
            true
        } else {
            false
        };
        #[cfg(not(target_arch = "x86_64"))]
        let transposed = false;
        if !transposed {
            for (r, row) in self.us.chunks_exact_mut(kp).enumerate() {
                for (i, (x, sc)) in row[..k].iter_mut().zip(&self.scale).enumerate() {
                    *x = u[i * m + r] * sc;
                }
            }
        }
        let mut flops = (k * m + k) as u64;
        let js = j.as_slice();
        #[cfg(target_arch = "x86_64")]
        let done = if self.simd && m <= 8 * LANES {
            let masks = &mut self.column_masks;
            // the tree path found the columns' non-zero rows already
            let known = match (tree, self.tree.column_rows()) {
                (true, Some(rows)) => {
                    masks.copy_from_slice(rows);
                    true
                }
                _ => false,
            };
            // SAFETY: `simd` is only set when the CPU supports AVX2
            flops += unsafe { avx2::far_side(&self.us, kp, js, m, masks, known, &mut self.vt) };
            true
        } else {
            false
        };
        #[cfg(not(target_arch = "x86_64"))]
        let done = false;
        self.masks_valid = done;
        if !done {
            flops += far_side_portable(&self.us, kp, js, m, &mut self.nonzero_rows, &mut self.vt);
        }
        if fill_v {
            let vs = self.v.as_mut_slice();
            for (c, row) in self.vt.chunks_exact(kp).enumerate() {
                for (i, x) in row[..k].iter().enumerate() {
                    vs[i * n + c] = *x;
                }
            }
        }
        flops
    }
}

/// `scale_i = 1 / sigma_i` for `sigma_i > cutoff` (and positive), zero for the others and
/// the padding.
fn set_scale(sigma: &[f64], cutoff: f64, scale: &mut [f64]) {
    for (i, sc) in scale.iter_mut().enumerate() {
        *sc = match sigma.get(i) {
            Some(&s) if s > cutoff && s > 0.0 => 1.0 / s,
            _ => 0.0,
        };
    }
}

/// Where the wide far side reads `U` from.
#[derive(Debug, Clone, Copy)]
enum FarSource {
    /// The tree eigensolver's vectors (`u` not filled).
    Tree,
    /// `u`.
    U,
}

/// `vt` row `c` `= sum_r J[r, c] us[r, :]` over the non-zero `J[r, c]` (column-major `js`
/// with `m` rows; `us` and `vt` row-major with rows of `kp`): per four-lane chunk, one
/// accumulator `acc + us * x` over the rows in ascending order. Returns the flops.
fn far_side_portable(
    us: &[f64],
    kp: usize,
    js: &[f64],
    m: usize,
    nonzero: &mut [usize],
    vt: &mut [f64],
) -> u64 {
    let k = m;
    let mut flops = 0;
    for (col, out) in js.chunks_exact(m).zip(vt.chunks_exact_mut(kp)) {
        let mut count = 0;
        for (r, &x) in col.iter().enumerate() {
            if x != 0.0 {
                nonzero[count] = r;
                count += 1;
            }
        }
        flops += (2 * k * count) as u64;
        for (c, out4) in out.chunks_exact_mut(LANES).enumerate() {
            let mut acc = [0.0; LANES];
            for &r in &nonzero[..count] {
                let x = col[r];
                let u4 = lanes(&us[r * kp + c * LANES..]);
                for t in 0..LANES {
                    acc[t] += u4[t] * x;
                }
            }
            out4.copy_from_slice(&acc);
        }
    }
    flops
}

/// [`far_side_portable`] in AVX2 intrinsics (the same products and sums in the same order,
/// so the same bits; no FMA), the non-zero rows found four at a time as a bit mask.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::LANES;
    use crate::linalg::simd::{load_unchecked, nonzero_mask, store, store_unchecked};
    use std::arch::x86_64::*;

    /// `masks` are each column's non-zero rows: found here, or given (`known`).
    ///
    /// # Safety
    /// The CPU must support AVX2, POPCNT and BMI1; `m <= 32` (up to eight chunks per row;
    /// larger `m` take the portable loop).
    #[target_feature(enable = "avx2,popcnt,bmi1")]
    pub(super) unsafe fn far_side(
        us: &[f64],
        kp: usize,
        js: &[f64],
        m: usize,
        masks: &mut [u64],
        known: bool,
        vt: &mut [f64],
    ) -> u64 {
        assert!(m <= kp && kp <= 8 * LANES && kp % LANES == 0);
        if !known {
            for (mask, col) in masks.iter_mut().zip(js.chunks_exact(m)) {
                // SAFETY: the caller's contract
                *mask = unsafe { nonzero_mask(col) };
            }
        }
        let masks = &masks[..];
        // SAFETY: the caller's contract, passed on
        unsafe {
            match kp / LANES {
                1 => far_side_chunks::<1>(us, js, m, masks, vt),
                2 => far_side_chunks::<2>(us, js, m, masks, vt),
                3 => far_side_chunks::<3>(us, js, m, masks, vt),
                4 => far_side_chunks::<4>(us, js, m, masks, vt),
                5 => far_side_chunks::<5>(us, js, m, masks, vt),
                6 => far_side_chunks::<6>(us, js, m, masks, vt),
                7 => far_side_chunks::<7>(us, js, m, masks, vt),
                _ => far_side_chunks::<8>(us, js, m, masks, vt),
            }
        }
    }

    /// `sigma = sqrt(max(values, 0))` and [`super::set_scale`]'s `scale` (the same
    /// operations, four at a time).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sigma_and_scale(
        values: &[f64],
        cutoff: f64,
        sigma: &mut [f64],
        scale: &mut [f64],
    ) {
        let k = sigma.len();
        assert!(values.len() >= k && scale.len() >= k && scale.len() % LANES == 0);
        let (zero, one) = (_mm256_setzero_pd(), _mm256_set1_pd(1.0));
        let cut = _mm256_set1_pd(cutoff);
        for at in (0..scale.len()).step_by(LANES) {
            let mut v = [0.0; LANES];
            let n = k.saturating_sub(at).min(LANES);
            // a whole chunk is read as it is (scalar stores read back by the vector load
            // below would stall it)
            if n == LANES {
                v = super::lanes(&values[at..]);
            } else {
                v[..n].copy_from_slice(&values[at..at + n]);
            }
            // SAFETY (the block): AVX2 is the caller's contract; `v` and the chunk of
            // `scale` hold four values
            unsafe {
                let s4 = _mm256_sqrt_pd(_mm256_max_pd(_mm256_loadu_pd(v.as_ptr()), zero));
                let keep = _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(s4, cut),
                    _mm256_cmp_pd::<_CMP_GT_OQ>(s4, zero),
                );
                let real = n as i32;
                let lanes = _mm256_castsi256_pd(_mm256_cmpgt_epi64(
                    _mm256_set1_epi64x(i64::from(real)),
                    _mm256_set_epi64x(3, 2, 1, 0),
                ));
                let sc = _mm256_and_pd(_mm256_and_pd(keep, lanes), _mm256_div_pd(one, s4));
                store(scale, at, sc);
                _mm256_storeu_pd(v.as_mut_ptr(), s4);
            }
            sigma[at..at + n].copy_from_slice(&v[..n]);
        }
    }

    /// `us[r kp + i] = u[i m + r] scale[i]` for `r < m`, `i < k` (`u` column-major `m x k`,
    /// `us` row-major with rows of `kp = scale.len()`): the portable loop's products, four
    /// columns at a time, 4 x 4 tiles transposed in registers.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn scaled_transpose(
        u: &[f64],
        m: usize,
        k: usize,
        scale: &[f64],
        us: &mut [f64],
    ) {
        let kp = scale.len();
        assert!(k <= kp && kp % LANES == 0 && u.len() >= m * k && us.len() >= m * kp);
        let zero = _mm256_setzero_pd();
        for i in (0..k).step_by(LANES) {
            // a last partial tile: the columns past k are zero, as their scale (the padding
            // lanes get `0 * 0`, the zero they hold)
            let cols = (k - i).min(LANES);
            // SAFETY (all blocks): AVX2 is the caller's contract; the indices are bounded by
            // the assert above (columns below k of m rows, row chunks below kp)
            unsafe {
                let sc = load_unchecked(scale, i);
                let column = |q: usize, r: usize| {
                    if q < cols {
                        load_unchecked(u, (i + q) * m + r)
                    } else {
                        zero
                    }
                };
                let mut r = 0;
                while r + LANES <= m {
                    let (c0, c1, c2, c3) = (column(0, r), column(1, r), column(2, r), column(3, r));
                    let t0 = _mm256_unpacklo_pd(c0, c1);
                    let t1 = _mm256_unpackhi_pd(c0, c1);
                    let t2 = _mm256_unpacklo_pd(c2, c3);
                    let t3 = _mm256_unpackhi_pd(c2, c3);
                    let r0 = _mm256_permute2f128_pd::<0x20>(t0, t2);
                    let r1 = _mm256_permute2f128_pd::<0x20>(t1, t3);
                    let r2 = _mm256_permute2f128_pd::<0x31>(t0, t2);
                    let r3 = _mm256_permute2f128_pd::<0x31>(t1, t3);
                    store_unchecked(us, r * kp + i, _mm256_mul_pd(r0, sc));
                    store_unchecked(us, (r + 1) * kp + i, _mm256_mul_pd(r1, sc));
                    store_unchecked(us, (r + 2) * kp + i, _mm256_mul_pd(r2, sc));
                    store_unchecked(us, (r + 3) * kp + i, _mm256_mul_pd(r3, sc));
                    r += LANES;
                }
                for r in r..m {
                    let entry = |q: usize| if q < cols { u[(i + q) * m + r] } else { 0.0 };
                    let x = _mm256_set_pd(entry(3), entry(2), entry(1), entry(0));
                    store_unchecked(us, r * kp + i, _mm256_mul_pd(x, sc));
                }
            }
        }
    }

    /// `C` chunks per row: the accumulators stay in registers, one broadcast per non-zero.
    #[target_feature(enable = "avx2,popcnt,bmi1")]
    unsafe fn far_side_chunks<const C: usize>(
        us: &[f64],
        js: &[f64],
        m: usize,
        masks: &[u64],
        vt: &mut [f64],
    ) -> u64 {
        let kp = C * LANES;
        // the rows read below: r < m, so `us` rows below m and entries of `col`
        assert!(m <= 64 && us.len() >= m * kp);
        let rows = if m == 64 { u64::MAX } else { (1 << m) - 1 };
        let mut flops = 0;
        for ((col, out), &mask) in js.chunks_exact(m).zip(vt.chunks_exact_mut(kp)).zip(masks) {
            // SAFETY (all blocks): AVX2, POPCNT and BMI1 are the caller's contract
            flops += 2 * (m as u64) * u64::from(mask.count_ones());
            let mut acc = [_mm256_setzero_pd(); C];
            let mut bits = mask & rows;
            while bits != 0 {
                let r = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                // SAFETY: r < m (the assert above)
                let (row, x) = unsafe { (us.as_ptr().add(r * kp), *col.get_unchecked(r)) };
                let x = _mm256_set1_pd(x);
                for (c, a) in acc.iter_mut().enumerate() {
                    // SAFETY: row r's chunk c is inside `us` (c < C, kp = C LANES)
                    *a = unsafe {
                        _mm256_add_pd(*a, _mm256_mul_pd(_mm256_loadu_pd(row.add(c * LANES)), x))
                    };
                }
            }
            for (c, a) in acc.iter().enumerate() {
                unsafe { store(out, c * LANES, *a) };
            }
        }
        flops
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random(m: usize, n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = crate::random::SplitMix64::new(seed);
        DMatrix::from_fn(m, n, |_, _| rng.uniform_in(-0.5, 0.5))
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

    /// The row layout is `U diag(1/sigma)` and `V` by rows (zero padding), the same with the
    /// AVX2 far side as with the portable one (bit for bit), for the hand's 15 rows and for
    /// 30 (two chunks more per row).
    #[test]
    fn row_layout_is_the_far_side_by_rows_in_both_kernels() {
        for (m, n, seed) in [(15usize, 24usize, 3u64), (30, 40, 4), (13, 20, 5)] {
            let blocks: Vec<(usize, usize)> = (0..m.div_ceil(3))
                .map(|b| (3 * b, 3.min(m - 3 * b)))
                .collect();
            let dense_part = random(m, n, seed);
            let nb = blocks.len();
            let j = DMatrix::from_fn(m, n, |r, c| {
                let owner = (c >= 2).then(|| ((c - 2) * nb / (n - 2)).min(nb - 1));
                match owner {
                    Some(b) if b != r / 3 => 0.0,
                    _ => dense_part[(r, c)],
                }
            });
            let mut full = GramSvd::new(m, n);
            full.compute_blocked(&j, &blocks).unwrap();
            let mut layouts = Vec::new();
            for simd in [false, crate::linalg::simd_available()] {
                let mut g = GramSvd::new(m, n);
                g.simd = simd;
                g.compute_blocked_rows(&j, &blocks).unwrap();
                let rows = g.wide_rows().unwrap();
                assert_eq!(rows.kp, m.div_ceil(4) * 4);
                for i in 0..rows.kp {
                    let s = g.sigma.get(i).copied().unwrap_or(0.0);
                    let expect = if i < m && s > 1e-7 * g.sigma[0] {
                        1.0 / s
                    } else {
                        0.0
                    };
                    assert_eq!(rows.scale[i], expect);
                    for r in 0..m {
                        let want = if i < m { full.u[(r, i)] * expect } else { 0.0 };
                        assert!((rows.us[r * rows.kp + i] - want).abs() < 1e-12 * expect.max(1.0));
                    }
                    for c in 0..n {
                        let want = if i < m { full.v[(c, i)] } else { 0.0 };
                        assert!((rows.vt[c * rows.kp + i] - want).abs() < 1e-12);
                    }
                }
                layouts.push((rows.us.to_vec(), rows.vt.to_vec()));
            }
            assert_eq!(layouts[0], layouts[1], "{m} x {n}: AVX2 and portable bits");
        }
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
