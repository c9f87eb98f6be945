//! Eigendecomposition of the Gram matrix `J J^T` of a **tree** Jacobian, from its structure.
//!
//! In a hand, a finger's joint moves one fingertip only: with the rows of `J` grouped in
//! end-effector blocks (one per tip), every column is either *private* (non-zero in one block
//! only) or *shared* (the wrist's two joints, non-zero in every block). Then
//!
//! `J J^T = blockdiag(J_1 J_1^T, ..., J_p J_p^T) + sum_s w_s w_s^T`,
//!
//! with `J_l` the private columns of block `l` (restricted to its rows) and `w_s` the shared
//! columns: a block-diagonal matrix of 3 x 3 blocks plus a rank-`r` term (`r = 2` for the
//! Shadow Hand). The blocks are decomposed on their own (a 3 x 3 eigenproblem each, by cyclic
//! Jacobi, four blocks at a time in the lanes of one AVX2 register), and each shared column is
//! then added as a symmetric rank-one update `D + z z^T` of the current
//! eigendecomposition (Bunch, Nielsen & Sorensen 1978, the step of Cuppen's divide and
//! conquer): the new eigenvalues are the roots of the secular equation
//! `f(lambda) = 1 + sum_j z_j^2 / (d_j - lambda) = 0`, one in each interval between poles,
//! found in coordinates shifted to the nearer pole so that every difference `d_j - lambda_i`
//! is accurate; the eigenvectors come from Gu & Eisenstat's (1994) recomputed `z_hat`
//! (`z_hat_j^2 = prod_i (lambda_i - d_j) / prod_{i != j} (d_i - d_j)`), which makes them
//! orthogonal to working precision however close the roots are. Components with a negligible
//! `z_j`, and pairs of nearly equal poles (FF, MF and RF in the same posture give identical
//! blocks), are deflated first (Dongarra & Sorensen 1987; `tol = 8 eps max(|d|, ||z||^2)`).
//!
//! The work is `O(m^2)` per secular solve and one `m x k x k` product per update, against the
//! `O(m^3)` tridiagonalization and ~200 rotations of the dense QR iteration
//! ([`super::SymmetricEigen`]): on the hand's Jacobians at random configurations about 0.64 x
//! the dense time, the secular solves taking about 6 sweeps per update (`docs/BENCHMARKS.md`
//! section 7). When the structure does not apply (one block, more than [`MAX_SHARED`] shared
//! columns, or more than 64 blocks), [`TreeGramEigen::compute`] says so and the caller falls
//! back to the dense decomposition.
//!
//! Parts: this file holds the workspace, [`TreeGramEigen::compute`] and the classification of
//! the columns into private and shared; `blocks` the per-block Gram matrices and their
//! eigendecompositions; `jacobi` the cyclic Jacobi kernels of the blocks; `rank_one` the
//! rank-one updates of the shared columns; `sort` the index sorts of the eigenvalues.

mod blocks;
mod jacobi;
mod rank_one;
mod sort;
#[cfg(test)]
mod tests;

use super::secular::SecularRoots;
use super::{all_finite, copy_short, LinalgError, LANES};
use blocks::BlockWork;
use nalgebra::DMatrix;
use sort::sort_indices_descending;

/// The most shared columns handled as rank-one updates (beyond, the dense path is cheaper).
pub const MAX_SHARED: usize = 4;

/// [`TreeGramEigen`]'s mark of a column that is not private to a block.
const NOT_PRIVATE: u32 = u32::MAX;

/// Workspace and result of the structured eigendecomposition of `J J^T` (`m x m`).
#[derive(Debug, Clone)]
pub struct TreeGramEigen {
    /// `(m)`: eigenvalues, descending, after a successful [`TreeGramEigen::compute`].
    pub values: Vec<f64>,
    /// `(m x m)`: orthonormal eigenvectors as columns, in the order of `values`.
    pub vectors: DMatrix<f64>,
    /// Leading dimension of `e` and `e_next`: `m` padded to a multiple of `4 LANES`.
    mp: usize,
    /// One Gram matrix and eigen workspace per row block (rebuilt when the blocks change).
    blocks: Vec<BlockWork>,
    /// `(m)`: the block of each row.
    block_of_row: Vec<u32>,
    /// `(n)`: the non-zero rows of each column of the last `J` as bits (`m <= 64` only),
    /// found while classifying the columns.
    column_rows: Vec<u64>,
    /// `(n)`: the block a private column belongs to ([`NOT_PRIVATE`] for the others).
    column_block: Vec<u32>,
    /// Indices of the shared columns of the last `compute`.
    shared: Vec<usize>,
    /// `(m)`: the current eigenvalues, aligned with the columns of `e`.
    d: Vec<f64>,
    /// `(mp x m)` column-major, padding rows zero: the current eigenvectors.
    e: Vec<f64>,
    /// `(mp x m)`: the next eigenvectors.
    e_next: Vec<f64>,
    /// `(mp)`: a shared column of `J`, padded.
    w: Vec<f64>,
    /// `(m)`: `z = E^T w`.
    z: Vec<f64>,
    /// `(m)`: eigenvalues aligned with `e_next`.
    d_next: Vec<f64>,
    /// `(m)`: sort order of `d` (ascending), then of the result.
    order: Vec<usize>,
    /// `(m)`: the poles in ascending order (modified by deflating rotations).
    ds: Vec<f64>,
    /// `(m)`: `z` in the same order.
    zs: Vec<f64>,
    /// `(m)`: whether each sorted component was deflated.
    deflated: Vec<bool>,
    /// `(m)`: the sorted indices kept for the secular equation.
    kept: Vec<usize>,
    /// `(m)`: offsets in `e` of the kept columns.
    cols: Vec<usize>,
    /// The secular equation's roots.
    sec: SecularRoots,
    /// Use the AVX2 + FMA kernels (detected at construction; `false` runs the portable code,
    /// which the tests compare against).
    simd: bool,
    /// `(m x mp)`: `diff[i * mp + j] = d_j - lambda_i` (kept indices, padded rows).
    diff: Vec<f64>,
    /// `(m)`: Gu-Eisenstat's recomputed weights.
    zhat: Vec<f64>,
    /// `(2 mp)`: an eigenvector of the update in the kept coordinates (portable path), or
    /// every vector's `1 / ||y_i||` (the AVX2 path, which keeps `y_i` in `diff`).
    y: Vec<f64>,
    flops: u64,
}

impl TreeGramEigen {
    /// A workspace for `m`-row Jacobians.
    pub fn new(m: usize) -> Self {
        // whole groups of four chunks, so the vector loops over a column have no remainder
        let mp = m.div_ceil(4 * LANES) * 4 * LANES;
        Self {
            values: vec![0.0; m],
            vectors: DMatrix::zeros(m, m),
            mp,
            blocks: Vec::new(),
            block_of_row: vec![0; m],
            column_rows: Vec::new(),
            column_block: Vec::new(),
            shared: Vec::with_capacity(MAX_SHARED),
            d: vec![0.0; m],
            e: vec![0.0; mp * m],
            e_next: vec![0.0; mp * m],
            w: vec![0.0; mp],
            z: vec![0.0; m],
            d_next: vec![0.0; m],
            order: vec![0; m],
            ds: vec![0.0; m],
            zs: vec![0.0; m],
            deflated: vec![false; m],
            kept: vec![0; m],
            cols: vec![0; m],
            sec: SecularRoots::new(m),
            simd: super::simd_available(),
            diff: vec![0.0; m * mp],
            zhat: vec![0.0; mp],
            y: vec![0.0; 2 * mp],
            flops: 0,
        }
    }

    /// Rows `m`.
    pub fn dim(&self) -> usize {
        self.values.len()
    }

    /// Flops of the last successful [`TreeGramEigen::compute`].
    pub fn flops(&self) -> u64 {
        self.flops
    }

    /// The non-zero rows of each column of the last successfully decomposed `J`, as bits
    /// (row `r` is bit `r`; `-0.0` counts as zero): `None` for `m > 64`.
    pub fn column_rows(&self) -> Option<&[u64]> {
        (self.dim() <= 64).then_some(&self.column_rows[..])
    }

    /// Decomposes `J J^T` for `j` (`m x n`) with its rows grouped in `blocks` (`(start, len)`,
    /// contiguous, covering `0..m` in order). Returns `Ok(false)` without a result when the
    /// structure does not apply: fewer than two blocks (or more than 64), blocks that do not
    /// tile the rows, or more than [`MAX_SHARED`] columns non-zero in more than one block.
    /// Allocation-free once the block sizes have been seen.
    ///
    /// # Errors
    /// [`LinalgError::Dimension`] for a wrong row count, [`LinalgError::NotConverged`] for
    /// non-finite entries.
    pub fn compute(
        &mut self,
        j: &DMatrix<f64>,
        blocks: &[(usize, usize)],
    ) -> Result<bool, LinalgError> {
        let m = self.dim();
        if j.nrows() != m {
            return Err(LinalgError::Dimension {
                expected: (m, j.ncols()),
                got: j.shape(),
            });
        }
        // the AVX2 classification of the columns checks their entries as it reads them
        let checked_later = self.simd && m <= 64;
        if !checked_later && !all_finite(j.as_slice()) {
            return Err(LinalgError::NotConverged);
        }
        if !self.set_blocks(blocks) {
            return if all_finite(j.as_slice()) {
                Ok(false)
            } else {
                Err(LinalgError::NotConverged)
            };
        }
        if self.column_rows.len() != j.ncols() {
            self.column_rows = vec![0; j.ncols()];
            self.column_block = vec![NOT_PRIVATE; j.ncols()];
        }
        #[cfg(target_arch = "x86_64")]
        {
            if self.simd {
                // SAFETY: `simd` is only set when the CPU supports AVX2 and FMA
                return unsafe { self.decompose_avx2(j) };
            }
        }
        self.decompose(j)
    }

    /// [`TreeGramEigen::decompose`] compiled for AVX2 + FMA (runtime-dispatched).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,popcnt,bmi1")]
    unsafe fn decompose_avx2(&mut self, j: &DMatrix<f64>) -> Result<bool, LinalgError> {
        self.decompose(j)
    }

    #[inline(always)]
    fn decompose(&mut self, j: &DMatrix<f64>) -> Result<bool, LinalgError> {
        let (m, n, mp) = (self.dim(), j.ncols(), self.mp);
        // classify the columns: private to one block (accumulated into its Gram matrix) or
        // shared by several
        self.shared.clear();
        let js = j.as_slice();
        let mut flops = 0u64;
        let mut finite = true;
        // the 3-row blocks' Gram matrices are summed in this pass, column by column (the
        // others after it)
        for blk in &mut self.blocks {
            blk.gram.fill(0.0);
        }
        for c in 0..n {
            let col = &js[c * m..(c + 1) * m];
            // the blocks this column touches, as bits (-0.0 counts as zero): from the
            // column's non-zero rows, found four at a time, when the rows fit in a mask
            let mut touched = 0u64;
            if m <= 64 {
                // the blocks tile the rows in order: a column is private exactly when its
                // first and last non-zero rows are in one block
                let (rows, col_finite) = self.nonzero_rows(col);
                finite &= col_finite;
                self.column_rows[c] = rows;
                if rows != 0 {
                    let first = self.block_of_row[rows.trailing_zeros() as usize];
                    let last = self.block_of_row[63 - rows.leading_zeros() as usize];
                    touched = if first == last { 1 << first } else { 0b11 };
                }
            } else {
                for (&x, &b) in col.iter().zip(&self.block_of_row) {
                    touched |= u64::from(x.to_bits() << 1 != 0) << b;
                }
            }
            self.column_block[c] = NOT_PRIVATE;
            if touched.count_ones() > 1 {
                if self.shared.len() == MAX_SHARED {
                    return if all_finite(js) {
                        Ok(false)
                    } else {
                        Err(LinalgError::NotConverged)
                    };
                }
                self.shared.push(c);
            } else if touched != 0 {
                let b = touched.trailing_zeros();
                self.column_block[c] = b;
                let blk = &mut self.blocks[b as usize];
                if blk.len == 3 {
                    let (x, g) = (&col[blk.start..blk.start + 3], &mut blk.gram[..9]);
                    g[0] += x[0] * x[0];
                    g[1] += x[1] * x[0];
                    g[2] += x[2] * x[0];
                    g[4] += x[1] * x[1];
                    g[5] += x[2] * x[1];
                    g[8] += x[2] * x[2];
                    flops += 12;
                }
            }
        }
        if !finite {
            return Err(LinalgError::NotConverged);
        }
        // each other block's Gram matrix over its private columns, in column order
        for (b, blk) in self.blocks.iter_mut().enumerate() {
            let (s, l) = (blk.start, blk.len);
            let columns = self.column_block.iter().enumerate();
            let mine = columns
                .filter(|(_, &owner)| owner == b as u32)
                .map(|(c, _)| c);
            if l != 3 {
                for c in mine {
                    let x = &js[c * m + s..c * m + s + l];
                    for q in 0..l {
                        for p in q..l {
                            blk.gram[q * l + p] += x[p] * x[q];
                        }
                    }
                    flops += (l * (l + 1)) as u64;
                }
            }
        }
        // the block-diagonal part: each block decomposed on its own
        self.e.fill(0.0);
        for blk in &mut self.blocks {
            let l = blk.len;
            for q in 0..l {
                for p in q + 1..l {
                    blk.gram[p * l + q] = blk.gram[q * l + p];
                }
            }
        }
        flops += self.decompose_blocks()?;
        for blk in &self.blocks {
            let (s, l) = (blk.start, blk.len);
            for q in 0..l {
                self.d[s + q] = blk.values[q];
                copy_short(
                    &mut self.e[(s + q) * mp + s..(s + q) * mp + s + l],
                    &blk.vectors[q * l..(q + 1) * l],
                );
            }
        }
        // the shared columns, one rank-one update each; the first one's E is block-diagonal,
        // so its `z` skips the chunks of zeros outside each column's block (adding `0 * w`
        // to a sum of products changes nothing: the same bits)
        for t in 0..self.shared.len() {
            let c = self.shared[t];
            copy_short(&mut self.w[..m], &js[c * m..(c + 1) * m]);
            let first = t == 0;
            #[cfg(target_arch = "x86_64")]
            if self.simd {
                // SAFETY: `simd` is only set when the CPU supports AVX2
                unsafe { dots4(&self.e, mp, &self.w, &mut self.z) };
                flops += (2 * m * m) as u64;
                flops += self.rank_one_update();
                continue;
            }
            for (i, zi) in self.z.iter_mut().enumerate() {
                let (lo, hi) = if first {
                    let blk = &self.blocks[self.block_of_row[i] as usize];
                    (
                        blk.start / LANES * LANES,
                        (blk.start + blk.len).div_ceil(LANES) * LANES,
                    )
                } else {
                    (0, mp)
                };
                *zi = dot_lanes(&self.e[i * mp + lo..i * mp + hi], &self.w[lo..hi]);
            }
            flops += (2 * m * m) as u64;
            flops += self.rank_one_update();
        }
        // finite entries whose squares overflow would leave infinities or NaN here: an error,
        // as the dense path reports them, never a silent NaN
        if !self.d.iter().all(|x| x.is_finite()) || !all_finite(&self.e) {
            return Err(LinalgError::NotConverged);
        }
        // descending order
        sort_indices_descending(&mut self.order, &self.d);
        for (dst, &src) in self.order.iter().enumerate() {
            self.values[dst] = self.d[src];
            copy_short(
                &mut self.vectors.as_mut_slice()[dst * m..(dst + 1) * m],
                &self.e[src * mp..src * mp + m],
            );
        }
        self.flops = flops;
        Ok(true)
    }
}

impl TreeGramEigen {
    /// The non-zero entries of `col` (at most 64) as bits (NaN counts, `-0.0` does not), and
    /// whether they are all finite (the AVX2 path; the portable one checks `J` beforehand and
    /// says `true`).
    #[inline(always)]
    fn nonzero_rows(&self, col: &[f64]) -> (u64, bool) {
        #[cfg(target_arch = "x86_64")]
        {
            if self.simd {
                // SAFETY: `simd` is only set when the CPU supports AVX2
                return unsafe { crate::linalg::simd::nonzero_mask_finite(col) };
            }
        }
        let mask = col
            .iter()
            .enumerate()
            .fold(0, |mask, (r, &x)| mask | u64::from(x != 0.0) << r);
        (mask, true)
    }
}

/// `z[i] = dot_lanes(e[i mp..(i + 1) mp], w[..mp])` for every `i < z.len()`, four columns at
/// a time in AVX2 registers: each column's lane sums in chunk order (a multiply, then an add),
/// and the four columns' `(a0 + a1) + (a2 + a3)` added across lanes together, so the same bits
/// as [`dot_lanes`] (over the whole column: the first update's chunks of zeros outside a
/// column's block add `+-0` to sums that are never `-0.0`, which changes nothing), without a
/// horizontal sum per column.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn dots4(e: &[f64], mp: usize, w: &[f64], z: &mut [f64]) {
    use crate::linalg::simd::lane_sums4;
    use std::arch::x86_64::*;
    let m = z.len();
    assert!(mp % LANES == 0 && e.len() >= m * mp && w.len() >= mp);
    let mut i = 0;
    while i + 4 <= m {
        let mut acc = [_mm256_setzero_pd(); 4];
        for at in (0..mp).step_by(LANES) {
            // SAFETY (the block): AVX2 is the caller's contract; columns i..i + 4 of mp rows
            // are inside `e` (the assert above), chunk `at` inside `w`
            unsafe {
                let wv = _mm256_loadu_pd(w.as_ptr().add(at));
                for (q, a) in acc.iter_mut().enumerate() {
                    let x = _mm256_loadu_pd(e.as_ptr().add((i + q) * mp + at));
                    *a = _mm256_add_pd(*a, _mm256_mul_pd(x, wv));
                }
            }
        }
        let sum = lane_sums4(&acc);
        let out = &mut z[i..i + 4];
        // SAFETY: `out` holds four values
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), sum) };
        i += 4;
    }
    for (i, zi) in z.iter_mut().enumerate().skip(i) {
        *zi = dot_lanes(&e[i * mp..(i + 1) * mp], &w[..mp]);
    }
}

/// `sum x_i y_i` over whole [`LANES`]-chunks, lane-wise partial sums added at the end.
#[inline(always)]
fn dot_lanes(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    for (x4, y4) in x.chunks_exact(LANES).zip(y.chunks_exact(LANES)) {
        for t in 0..LANES {
            acc[t] += x4[t] * y4[t];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}
