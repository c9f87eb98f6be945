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
//! ([`super::SymmetricEigen`]): on the hand's Jacobians at random configurations 0.64 x the
//! dense time (`cargo bench -p dexhand --bench linalg`, `gram_eigen`: 6.8 against 10.5 us on
//! this host in its fast state, 9.1 against 14.3 us in its slow one), the secular
//! solves taking 6-7 sweeps per update. When the structure does not apply (one block, more
//! than [`MAX_SHARED`] shared columns, or more than 64 blocks), [`TreeGramEigen::compute`]
//! says so and the caller falls back to the dense decomposition.

use super::secular::SecularRoots;
use super::{all_finite, lanes, LinalgError, SymmetricEigen, LANES};
use nalgebra::DMatrix;

/// The most shared columns handled as rank-one updates (beyond, the dense path is cheaper).
pub const MAX_SHARED: usize = 4;

/// Blocks up to this size are decomposed by cyclic Jacobi, larger ones by
/// [`SymmetricEigen`] (the `match` in `decompose_blocks` lists every size up to it).
const JACOBI_MAX: usize = 8;

/// 3 x 3 blocks decomposed together by [`jacobi3_lanes`]: two groups of four lanes.
const JACOBI3_GROUP: usize = 2 * LANES;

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
    /// `(2 mp)`: two eigenvectors of the update in the kept coordinates (the SIMD path makes
    /// two at a time).
    y: Vec<f64>,
    flops: u64,
}

#[derive(Debug, Clone)]
struct BlockWork {
    start: usize,
    len: usize,
    /// `(l x l)` column-major Gram matrix of the block's private columns (overwritten).
    gram: Vec<f64>,
    /// `(l)` eigenvalues and `(l x l)` column-major eigenvectors.
    values: Vec<f64>,
    vectors: Vec<f64>,
    /// The dense path for blocks larger than [`JACOBI_MAX`].
    dense: Option<(DMatrix<f64>, SymmetricEigen)>,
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
        if !all_finite(j.as_slice()) {
            return Err(LinalgError::NotConverged);
        }
        if !self.set_blocks(blocks) {
            return Ok(false);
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
        // classify the columns: private to one block (accumulated into its Gram matrix at
        // once) or shared by several
        self.shared.clear();
        for blk in &mut self.blocks {
            blk.gram.fill(0.0);
        }
        let js = j.as_slice();
        let mut flops = 0u64;
        for c in 0..n {
            let col = &js[c * m..(c + 1) * m];
            // the blocks this column touches, as bits (branch-free; -0.0 counts as zero)
            let mut touched = 0u64;
            for (&x, &b) in col.iter().zip(&self.block_of_row) {
                touched |= u64::from(x.to_bits() << 1 != 0) << b;
            }
            if touched.count_ones() > 1 {
                if self.shared.len() == MAX_SHARED {
                    return Ok(false);
                }
                self.shared.push(c);
            } else if touched != 0 {
                let blk = &mut self.blocks[touched.trailing_zeros() as usize];
                let (s, l) = (blk.start, blk.len);
                let x = &col[s..s + l];
                for q in 0..l {
                    for p in q..l {
                        blk.gram[q * l + p] += x[p] * x[q];
                    }
                }
                flops += (l * (l + 1)) as u64;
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
                self.e[(s + q) * mp + s..(s + q) * mp + s + l]
                    .copy_from_slice(&blk.vectors[q * l..(q + 1) * l]);
            }
        }
        // the shared columns, one rank-one update each
        for t in 0..self.shared.len() {
            let c = self.shared[t];
            self.w[..m].copy_from_slice(&js[c * m..(c + 1) * m]);
            for (i, zi) in self.z.iter_mut().enumerate() {
                *zi = dot_lanes(&self.e[i * mp..(i + 1) * mp], &self.w);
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
            self.vectors
                .column_mut(dst)
                .copy_from_slice(&self.e[src * mp..src * mp + m]);
        }
        self.flops = flops;
        Ok(true)
    }

    /// Eigendecomposes every block's Gram matrix into its `values` and `vectors`: 3 x 3
    /// blocks four at a time in the lanes of one cyclic Jacobi ([`jacobi3_lanes`], AVX2),
    /// other sizes up to [`JACOBI_MAX`] by cyclic Jacobi each ([`jacobi_fixed`]), larger
    /// ones densely.
    /// Returns the flops.
    #[inline(always)]
    fn decompose_blocks(&mut self) -> Result<u64, LinalgError> {
        let mut flops = 0u64;
        let lanes3 = self.simd;
        let mut group = [usize::MAX; JACOBI3_GROUP];
        let mut filled = 0;
        for bi in 0..self.blocks.len() {
            let blk = &mut self.blocks[bi];
            let l = blk.len;
            if let Some((g, eig)) = &mut blk.dense {
                g.as_mut_slice().copy_from_slice(&blk.gram);
                eig.compute(g)?;
                flops += eig.flops();
                blk.values.copy_from_slice(&eig.values);
                blk.vectors.copy_from_slice(eig.vectors.as_slice());
            } else if l == 3 && lanes3 {
                group[filled] = bi;
                filled += 1;
                if filled == JACOBI3_GROUP {
                    flops += self.jacobi3_group(&group, filled);
                    group = [usize::MAX; JACOBI3_GROUP];
                    filled = 0;
                }
            } else {
                let (g, v) = (&mut blk.gram, &mut blk.vectors);
                flops += match l {
                    1 => jacobi_fixed::<1>(g, v),
                    2 => jacobi_fixed::<2>(g, v),
                    3 => jacobi_fixed::<3>(g, v),
                    4 => jacobi_fixed::<4>(g, v),
                    5 => jacobi_fixed::<5>(g, v),
                    6 => jacobi_fixed::<6>(g, v),
                    7 => jacobi_fixed::<7>(g, v),
                    _ => jacobi_fixed::<JACOBI_MAX>(g, v),
                };
                for q in 0..l {
                    blk.values[q] = blk.gram[q * l + q];
                }
            }
        }
        if filled > 0 {
            flops += self.jacobi3_group(&group, filled);
        }
        Ok(flops)
    }

    /// Up to [`JACOBI3_GROUP`] 3 x 3 blocks (the first `filled` indices of `group`,
    /// `usize::MAX` for an empty lane) through [`jacobi3_lanes`]: one group of four lanes,
    /// or two. Returns the flops.
    #[inline(always)]
    fn jacobi3_group(&mut self, group: &[usize; JACOBI3_GROUP], filled: usize) -> u64 {
        // lanes: the six distinct entries a00 a11 a22 a01 a02 a12 (empty lanes: zero)
        let mut a = [[[0.0; LANES]; 6]; 2];
        for (at, &bi) in group.iter().enumerate() {
            if let Some(blk) = self.blocks.get(bi) {
                let g = &blk.gram;
                let entries = [g[0], g[4], g[8], g[3], g[6], g[7]];
                for (x, e) in a[at / LANES].iter_mut().zip(entries) {
                    x[at % LANES] = e;
                }
            }
        }
        let mut v = [[[0.0; LANES]; 9]; 2];
        #[cfg(target_arch = "x86_64")]
        // SAFETY: only called when `simd` is set, i.e. the CPU supports AVX2, FMA and POPCNT
        let rotations = unsafe {
            if filled <= LANES {
                let (a1, v1) = (
                    std::array::from_mut(&mut a[0]),
                    std::array::from_mut(&mut v[0]),
                );
                jacobi3_lanes::<1>(a1, v1)
            } else {
                jacobi3_lanes::<2>(&mut a, &mut v)
            }
        };
        #[cfg(not(target_arch = "x86_64"))]
        let rotations = {
            let _ = filled;
            0
        };
        for (at, &bi) in group.iter().enumerate() {
            if let Some(blk) = self.blocks.get_mut(bi) {
                let (ag, vg, lane) = (&a[at / LANES], &v[at / LANES], at % LANES);
                for q in 0..3 {
                    blk.values[q] = ag[q][lane];
                }
                for (x, vv) in blk.vectors.iter_mut().zip(vg) {
                    *x = vv[lane];
                }
            }
        }
        rotations * 40
    }

    /// Checks that `blocks` tile the rows and (re)builds the per-block workspaces when their
    /// sizes changed.
    fn set_blocks(&mut self, blocks: &[(usize, usize)]) -> bool {
        let m = self.dim();
        if blocks.len() < 2 || blocks.len() > 64 {
            return false;
        }
        let mut next = 0;
        for &(s, l) in blocks {
            if s != next || l == 0 {
                return false;
            }
            next = s + l;
        }
        if next != m {
            return false;
        }
        let same = self.blocks.len() == blocks.len()
            && self
                .blocks
                .iter()
                .zip(blocks)
                .all(|(b, &(s, l))| b.start == s && b.len == l);
        if !same {
            for (b, &(s, l)) in blocks.iter().enumerate() {
                self.block_of_row[s..s + l].fill(b as u32);
            }
            self.blocks = blocks
                .iter()
                .map(|&(s, l)| BlockWork {
                    start: s,
                    len: l,
                    gram: vec![0.0; l * l],
                    values: vec![0.0; l],
                    vectors: vec![0.0; l * l],
                    dense: (l > JACOBI_MAX).then(|| (DMatrix::zeros(l, l), SymmetricEigen::new(l))),
                })
                .collect();
        }
        true
    }

    /// Replaces the decomposition `(d, E)` of `A` by that of `A + w w^T`, with `z = E^T w` in
    /// `self.z`. Returns the flops.
    #[inline(always)]
    fn rank_one_update(&mut self) -> u64 {
        let (m, mp) = (self.dim(), self.mp);
        let mut flops = 0u64;
        let znorm2: f64 = self.z.iter().map(|x| x * x).sum();
        flops += 2 * m as u64;
        if znorm2 == 0.0 {
            return flops;
        }
        // poles in ascending order
        sort_indices(&mut self.order, &self.d, false);
        for s in 0..m {
            self.ds[s] = self.d[self.order[s]];
            self.zs[s] = self.z[self.order[s]];
        }
        let dmax = self.ds.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let tol = 8.0 * f64::EPSILON * dmax.max(znorm2);
        let znorm = znorm2.sqrt();
        // deflation: negligible weights, then nearly equal poles (a rotation in their plane
        // moves the weight of the first onto the second; the columns of E rotate with it)
        let mut last_kept: Option<usize> = None;
        let mut k = 0;
        for s in 0..m {
            if self.zs[s].abs() * znorm <= tol {
                self.deflated[s] = true;
                continue;
            }
            self.deflated[s] = false;
            if let Some(p) = last_kept {
                let (zp, zq) = (self.zs[p], self.zs[s]);
                let r = (zp * zp + zq * zq).sqrt();
                let (c, sn) = (zq / r, zp / r);
                let off = c * sn * (self.ds[s] - self.ds[p]);
                flops += 8;
                if off.abs() <= tol {
                    // new basis: b_p = c e_p - sn e_s (weight 0), b_s = sn e_p + c e_s
                    let (dp, dq) = (self.ds[p], self.ds[s]);
                    self.ds[p] = c * c * dp + sn * sn * dq;
                    self.ds[s] = sn * sn * dp + c * c * dq;
                    self.zs[p] = 0.0;
                    self.zs[s] = r;
                    self.deflated[p] = true;
                    k -= 1;
                    let (cp, cs) = (self.order[p] * mp, self.order[s] * mp);
                    for row in 0..m {
                        let ep = self.e[cp + row];
                        let es = self.e[cs + row];
                        self.e[cp + row] = c * ep - sn * es;
                        self.e[cs + row] = sn * ep + c * es;
                    }
                    flops += (6 * m + 8) as u64;
                }
            }
            self.kept[k] = s;
            k += 1;
            last_kept = Some(s);
        }
        // the kept poles are strictly increasing (equal ones were deflated)
        for t in 0..k {
            self.sec.dk[t] = self.ds[self.kept[t]];
            let z = self.zs[self.kept[t]];
            self.sec.zz[t] = z * z;
        }
        flops += self.sec.solve(k, znorm2, self.simd).0;
        for jx in 0..k {
            self.cols[jx] = self.order[self.kept[jx]] * mp;
        }
        self.update_vectors(k);
        flops += (k * (7 * k + 3 + 2 * k * m)) as u64;
        let mut col = k;
        for s in 0..m {
            if self.deflated[s] {
                let src = self.order[s] * mp;
                self.e_next[col * mp..(col + 1) * mp].copy_from_slice(&self.e[src..src + mp]);
                self.d_next[col] = self.ds[s];
                col += 1;
            }
        }
        debug_assert_eq!(col, m);
        std::mem::swap(&mut self.e, &mut self.e_next);
        std::mem::swap(&mut self.d, &mut self.d_next);
        flops
    }

    /// The update's eigenvectors from the roots (Gu & Eisenstat): the differences
    /// `diff[i][j] = d_j - lambda_i` (accurate through the shifted coordinates), the weights
    /// `zhat_j^2 = (lambda_j - d_j) prod_{i != j} (lambda_i - d_j) / (d_i - d_j)` for which
    /// the computed roots are exact, and `E_next[:, i] = sum_j y_j E[:, kept_j]` with
    /// `y = zhat / diff[i]` normalized; `d_next[i] = lambda_i`.
    #[inline(always)]
    fn update_vectors(&mut self, k: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            if self.simd {
                // SAFETY: `simd` is only set when the CPU supports AVX2 and FMA
                unsafe { avx2::update_vectors(self, k) };
                return;
            }
        }
        self.update_vectors_portable(k);
    }

    /// [`TreeGramEigen::update_vectors`] in portable code.
    #[inline(always)]
    fn update_vectors_portable(&mut self, k: usize) {
        let (mp, kp) = (self.mp, k.div_ceil(LANES) * LANES);
        let sec = &self.sec;
        // d_j - lambda_i (accurate through the shifted coordinates) and Gu-Eisenstat's
        // weights, for which the computed roots are exact:
        // zhat_j^2 = (lambda_j - d_j) prod_{i != j} (lambda_i - d_j) / (d_i - d_j)
        for at in (0..kp).step_by(LANES) {
            let d4 = lanes(&sec.dk[at..]);
            let mut z4 = [1.0; LANES];
            for i in 0..k {
                let (di, o, t) = (sec.dk[i], sec.org[i], sec.tau[i]);
                let mut x4 = [0.0; LANES];
                for l in 0..LANES {
                    let x = (d4[l] - o) - t;
                    x4[l] = x;
                    let ratio = x / (d4[l] - di);
                    z4[l] *= if at + l == i { -x } else { ratio };
                }
                self.diff[i * mp + at..i * mp + at + LANES].copy_from_slice(&x4);
            }
            self.zhat[at..at + LANES].copy_from_slice(&z4);
        }
        for jx in 0..k {
            let z = self.zs[self.kept[jx]];
            self.zhat[jx] = self.zhat[jx].max(0.0).sqrt().copysign(z);
        }
        // new eigenvectors: E_next[:, i] = sum_j y_j E[:, kept_j], y = zhat / (d - lambda_i)
        // normalized; the deflated columns carried over
        for i in 0..k {
            let row = &self.diff[i * mp..i * mp + kp];
            let mut norm2 = 0.0;
            for jx in 0..k {
                let y = self.zhat[jx] / row[jx];
                self.y[jx] = y;
                norm2 += y * y;
            }
            let scale = 1.0 / norm2.sqrt();
            for at in (0..mp).step_by(LANES) {
                let mut acc = [0.0; LANES];
                for jx in 0..k {
                    let w = self.y[jx] * scale;
                    let src = lanes(&self.e[self.cols[jx] + at..]);
                    for l in 0..LANES {
                        acc[l] += w * src[l];
                    }
                }
                self.e_next[i * mp + at..i * mp + at + LANES].copy_from_slice(&acc);
            }
            self.d_next[i] = sec.org[i] + sec.tau[i];
        }
    }
}

/// `order = 0..n` sorted by `key` descending, ties in index order (as
/// [`sort_indices`]`(.., true)`): the ascending sort reversed, then each run of equal keys
/// turned back, because the last update leaves `key` nearly ascending (its roots ascend,
/// the deflated poles follow), where the ascending insertion sort moves little and the
/// descending one moves every entry to the front.
#[inline(always)]
fn sort_indices_descending(order: &mut [usize], key: &[f64]) {
    sort_indices(order, key, false);
    order.reverse();
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && key[order[end]] == key[order[start]] {
            end += 1;
        }
        order[start..end].reverse();
        start = end;
    }
}

/// `order = 0..n` sorted by `key` (ascending, or descending), by insertion: `n` is the
/// row count (15 for the hand), where this beats the general sort's setup; ties keep the
/// index order, so the result is deterministic. `key` is finite (checked on input).
#[inline(always)]
fn sort_indices(order: &mut [usize], key: &[f64], descending: bool) {
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    for i in 1..order.len() {
        let item = order[i];
        let k = key[item];
        let mut j = i;
        while j > 0 {
            let prev = key[order[j - 1]];
            let before = if descending { prev < k } else { prev > k };
            if !before {
                break;
            }
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = item;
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

/// Cyclic Jacobi on `4 G` symmetric 3 x 3 matrices at once, one per lane of `G` groups of
/// four: `a[g]` holds the entries `a00 a11 a22 a01 a02 a12` (the diagonal ends as the
/// eigenvalues), `v[g]` receives the eigenvectors (column-major, `v[g][3 q + p]` = row `p`
/// of vector `q`). The pairs `(0,1), (0,2), (1,2)` are rotated in turn with the update
/// `a_pp -= t a_pq`, `a_qq += t a_pq` (Golub & Van Loan, sec. 8.5; Rutishauser's form); a
/// lane whose `|a_pq|` is below `eps sqrt(|a_pp a_qq|)` or below `eps ||a||_F` is left as it
/// is (identity rotation), and the sweeps stop when no lane rotates. A rotation is one long
/// chain of square roots and divisions, so the groups' independent chains run side by side
/// (the hand's five blocks: two groups in the time of one); a group with nothing left to
/// rotate is unchanged by the further sweeps of another. Returns the rotations done
/// (summed over lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
unsafe fn jacobi3_lanes<const G: usize>(
    a: &mut [[[f64; LANES]; 6]; G],
    v: &mut [[[f64; LANES]; 9]; G],
) -> u64 {
    use std::arch::x86_64::*;
    let ld = |x: &[f64; LANES]| unsafe { _mm256_loadu_pd(x.as_ptr()) };
    let one = _mm256_set1_pd(1.0);
    let zero = _mm256_setzero_pd();
    let sign = _mm256_set1_pd(-0.0);
    let eps = _mm256_set1_pd(f64::EPSILON);
    let abs = |x: __m256d| _mm256_andnot_pd(sign, x);
    let mut m: [[__m256d; 6]; G] = [[zero; 6]; G];
    let mut q: [[__m256d; 9]; G] = [[zero; 9]; G];
    let mut floor = [zero; G];
    for g in 0..G {
        for (r, x) in m[g].iter_mut().zip(a[g].iter()) {
            *r = ld(x);
        }
        q[g][0] = one;
        q[g][4] = one;
        q[g][8] = one;
        let mg = &m[g];
        // ||a||_F^2 = diagonal^2 + 2 off-diagonal^2
        let diag2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(mg[0], mg[0]), _mm256_mul_pd(mg[1], mg[1])),
            _mm256_mul_pd(mg[2], mg[2]),
        );
        let off2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(mg[3], mg[3]), _mm256_mul_pd(mg[4], mg[4])),
            _mm256_mul_pd(mg[5], mg[5]),
        );
        floor[g] = _mm256_mul_pd(
            eps,
            _mm256_sqrt_pd(_mm256_add_pd(diag2, _mm256_add_pd(off2, off2))),
        );
    }
    // (p, q, r, index of a_pq, index of a_rp, index of a_rq)
    const PAIRS: [(usize, usize, usize, usize, usize, usize); 3] =
        [(0, 1, 2, 3, 4, 5), (0, 2, 1, 4, 3, 5), (1, 2, 0, 5, 3, 4)];
    let mut rotations = 0u64;
    for _sweep in 0..30 {
        let mut any = 0;
        for &(p, qi, _r, ipq, irp, irq) in &PAIRS {
            for g in 0..G {
                let (m, q) = (&mut m[g], &mut q[g]);
                let (app, aqq, apq) = (m[p], m[qi], m[ipq]);
                let small = _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_LE_OQ>(
                        abs(apq),
                        _mm256_mul_pd(eps, _mm256_sqrt_pd(abs(_mm256_mul_pd(app, aqq)))),
                    ),
                    _mm256_cmp_pd::<_CMP_LE_OQ>(abs(apq), floor[g]),
                );
                let mask = _mm256_movemask_pd(small);
                if mask == 0b1111 {
                    continue;
                }
                any |= !mask & 0b1111;
                rotations += u64::from((!mask & 0b1111).count_ones());
                let theta = _mm256_div_pd(_mm256_sub_pd(aqq, app), _mm256_add_pd(apq, apq));
                let big = _mm256_cmp_pd::<_CMP_GT_OQ>(abs(theta), _mm256_set1_pd(1e100));
                let root = _mm256_sqrt_pd(_mm256_fmadd_pd(theta, theta, one));
                let t_normal = _mm256_div_pd(
                    _mm256_or_pd(_mm256_and_pd(sign, theta), one),
                    _mm256_add_pd(abs(theta), root),
                );
                let t_big = _mm256_div_pd(_mm256_set1_pd(0.5), theta);
                let t = _mm256_blendv_pd(t_normal, t_big, big);
                let t = _mm256_blendv_pd(t, zero, small);
                let c = _mm256_div_pd(one, _mm256_sqrt_pd(_mm256_fmadd_pd(t, t, one)));
                let s = _mm256_mul_pd(t, c);
                let tapq = _mm256_mul_pd(t, apq);
                m[p] = _mm256_sub_pd(app, tapq);
                m[qi] = _mm256_add_pd(aqq, tapq);
                m[ipq] = _mm256_blendv_pd(zero, apq, small);
                let (arp, arq) = (m[irp], m[irq]);
                m[irp] = _mm256_fmsub_pd(c, arp, _mm256_mul_pd(s, arq));
                m[irq] = _mm256_fmadd_pd(s, arp, _mm256_mul_pd(c, arq));
                for row in 0..3 {
                    let (vp, vq) = (q[3 * p + row], q[3 * qi + row]);
                    q[3 * p + row] = _mm256_fmsub_pd(c, vp, _mm256_mul_pd(s, vq));
                    q[3 * qi + row] = _mm256_fmadd_pd(s, vp, _mm256_mul_pd(c, vq));
                }
            }
        }
        if any == 0 {
            break;
        }
    }
    for g in 0..G {
        for (x, r) in a[g].iter_mut().zip(m[g].iter()) {
            unsafe { _mm256_storeu_pd(x.as_mut_ptr(), *r) };
        }
        for (x, r) in v[g].iter_mut().zip(q[g].iter()) {
            unsafe { _mm256_storeu_pd(x.as_mut_ptr(), *r) };
        }
    }
    rotations
}

/// Cyclic Jacobi on the symmetric `L x L` column-major `a_flat` (overwritten; its diagonal
/// ends as the eigenvalues), the eigenvectors into `v_flat` as columns (Golub & Van Loan,
/// sec. 8.5), on fixed-size arrays (one instantiation per block size up to [`JACOBI_MAX`]).
/// Sweeps until every off-diagonal entry is below `eps sqrt(|a_pp a_qq|)` or below the
/// rounding floor `eps ||a||_F` (the dense QR iteration's accuracy). Returns the flops.
#[inline(always)]
fn jacobi_fixed<const L: usize>(a_flat: &mut [f64], v_flat: &mut [f64]) -> u64 {
    let mut a = [[0.0; L]; L];
    for (q, col) in a.iter_mut().enumerate() {
        col.copy_from_slice(&a_flat[q * L..(q + 1) * L]);
    }
    let mut v = [[0.0; L]; L];
    for (p, col) in v.iter_mut().enumerate() {
        col[p] = 1.0;
    }
    let norm2: f64 = a.iter().flatten().map(|x| x * x).sum();
    let floor = f64::EPSILON * norm2.sqrt();
    let mut flops = (2 * L * L) as u64;
    for _sweep in 0..30 {
        let mut rotated = false;
        for p in 0..L {
            for q in p + 1..L {
                let apq = a[q][p];
                let (app, aqq) = (a[p][p], a[q][q]);
                if apq.abs() <= f64::EPSILON * (app * aqq).abs().sqrt() || apq.abs() <= floor {
                    continue;
                }
                rotated = true;
                let theta = (aqq - app) / (2.0 * apq);
                let t = if theta.abs() > 1e100 {
                    0.5 / theta
                } else {
                    1.0_f64.copysign(theta) / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for r in 0..L {
                    let (arp, arq) = (a[p][r], a[q][r]);
                    a[p][r] = c * arp - s * arq;
                    a[q][r] = s * arp + c * arq;
                }
                for col in a.iter_mut() {
                    let (apr, aqr) = (col[p], col[q]);
                    col[p] = c * apr - s * aqr;
                    col[q] = s * apr + c * aqr;
                }
                a[q][p] = 0.0;
                a[p][q] = 0.0;
                for r in 0..L {
                    let (vp, vq) = (v[p][r], v[q][r]);
                    v[p][r] = c * vp - s * vq;
                    v[q][r] = s * vp + c * vq;
                }
                flops += (18 * L + 12) as u64;
            }
        }
        if !rotated {
            break;
        }
    }
    for q in 0..L {
        a_flat[q * L..(q + 1) * L].copy_from_slice(&a[q]);
        v_flat[q * L..(q + 1) * L].copy_from_slice(&v[q]);
    }
    flops
}

/// [`TreeGramEigen::update_vectors`] in AVX2 + FMA intrinsics, four lanes per register.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{TreeGramEigen, LANES};
    use crate::linalg::simd::{load_unchecked, store_unchecked};
    use std::arch::x86_64::*;

    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn update_vectors(t: &mut TreeGramEigen, k: usize) {
        // the loads and stores below: `dk`, `zhat` at chunks below kp; `diff` and `e_next` at
        // `i mp + at` with i < k and at < mp; `y` at `p mp + at`, p < 2
        assert!(k <= t.dim() && t.mp % (4 * LANES) == 0);
        assert!(t.sec.dk.len() >= k.div_ceil(LANES) * LANES && t.zhat.len() >= t.mp);
        assert!(t.diff.len() >= k * t.mp && t.e_next.len() >= k * t.mp && t.y.len() >= 2 * t.mp);
        let (mp, kp) = (t.mp, k.div_ceil(LANES) * LANES);
        let sec = &t.sec;
        let one = _mm256_set1_pd(1.0);
        let sign = _mm256_set1_pd(-0.0);
        unsafe {
            for at in (0..kp).step_by(LANES) {
                let d4 = load_unchecked(&sec.dk, at);
                let a = at as f64;
                let idx = _mm256_set_pd(a + 3.0, a + 2.0, a + 1.0, a);
                let mut z4 = one;
                for i in 0..k {
                    let o = _mm256_set1_pd(sec.org[i]);
                    let tau = _mm256_set1_pd(sec.tau[i]);
                    let di = _mm256_set1_pd(sec.dk[i]);
                    let x = _mm256_sub_pd(_mm256_sub_pd(d4, o), tau);
                    store_unchecked(&mut t.diff, i * mp + at, x);
                    let ratio = _mm256_div_pd(x, _mm256_sub_pd(d4, di));
                    let own = _mm256_cmp_pd::<_CMP_EQ_OQ>(idx, _mm256_set1_pd(i as f64));
                    let factor = _mm256_blendv_pd(ratio, _mm256_xor_pd(sign, x), own);
                    z4 = _mm256_mul_pd(z4, factor);
                }
                store_unchecked(&mut t.zhat, at, z4);
            }
            for jx in 0..k {
                let z = t.zs[t.kept[jx]];
                t.zhat[jx] = t.zhat[jx].max(0.0).sqrt().copysign(z);
            }
            // zero weights in the padding lanes: their y is zero, so the norms need no mask
            t.zhat[k..kp].fill(0.0);
            // two eigenvectors at a time: each column chunk of E is loaded once for both
            let e = t.e.as_ptr();
            let mut i = 0;
            while i < k {
                let pair = (k - i).min(2);
                let mut scale = [0.0; 2];
                for (p, sc) in scale.iter_mut().enumerate().take(pair) {
                    let mut n2 = _mm256_setzero_pd();
                    for at in (0..kp).step_by(LANES) {
                        let y = _mm256_div_pd(
                            load_unchecked(&t.zhat, at),
                            load_unchecked(&t.diff, (i + p) * mp + at),
                        );
                        store_unchecked(&mut t.y, p * mp + at, y);
                        n2 = _mm256_fmadd_pd(y, y, n2);
                    }
                    let mut h = [0.0; LANES];
                    _mm256_storeu_pd(h.as_mut_ptr(), n2);
                    *sc = 1.0 / ((h[0] + h[1]) + (h[2] + h[3])).sqrt();
                }
                // four row chunks per column: independent accumulators, so the FMA latency
                // chain is k long (mp is a multiple of 4 LANES)
                for at in (0..mp).step_by(4 * LANES) {
                    let mut acc = [[_mm256_setzero_pd(); 4]; 2];
                    for jx in 0..k {
                        let w0 = _mm256_set1_pd(t.y[jx] * scale[0]);
                        let w1 = _mm256_set1_pd(t.y[mp + jx] * scale[1]);
                        let col = t.cols[jx] + at;
                        debug_assert!(col + 4 * LANES <= t.e.len());
                        // SAFETY: `cols[jx]` is a column offset (a multiple of mp below
                        // m mp) and at + 16 <= mp, so the 16 values are inside `e`
                        let src = e.add(col);
                        for c in 0..4 {
                            let x = _mm256_loadu_pd(src.add(c * LANES));
                            acc[0][c] = _mm256_fmadd_pd(w0, x, acc[0][c]);
                            acc[1][c] = _mm256_fmadd_pd(w1, x, acc[1][c]);
                        }
                    }
                    for (p, cols) in acc.iter().enumerate().take(pair) {
                        for (c, a) in cols.iter().enumerate() {
                            store_unchecked(&mut t.e_next, (i + p) * mp + at + c * LANES, *a);
                        }
                    }
                }
                for p in 0..pair {
                    t.d_next[i + p] = sec.org[i + p] + sec.tau[i + p];
                }
                i += pair;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::testing::lcg;

    /// The descending sort by reversed runs is the stable descending insertion sort, ties
    /// (in index order) included.
    #[test]
    fn descending_sort_equals_the_stable_descending_insertion_sort() {
        let mut seed = 5u64;
        for n in 0..20 {
            for _ in 0..20 {
                let key: Vec<f64> = (0..n)
                    .map(|_| {
                        (lcg(&mut seed) * 6.0).round()
                            + if n % 2 == 0 { 0.0 } else { lcg(&mut seed) }
                    })
                    .collect();
                let (mut a, mut b) = (vec![0; n], vec![0; n]);
                sort_indices(&mut a, &key, true);
                sort_indices_descending(&mut b, &key);
                assert_eq!(a, b, "{key:?}");
            }
        }
    }

    /// A tree-shaped `m x n` matrix: `shared` dense columns, then `per_block` private
    /// columns per block of `rows` rows.
    fn tree_matrix(
        n_blocks: usize,
        rows: usize,
        per_block: usize,
        shared: usize,
        seed: u64,
    ) -> (DMatrix<f64>, Vec<(usize, usize)>) {
        let m = n_blocks * rows;
        let n = shared + n_blocks * per_block;
        let mut s = seed;
        let mut j = DMatrix::zeros(m, n);
        for c in 0..shared {
            for r in 0..m {
                j[(r, c)] = lcg(&mut s);
            }
        }
        for b in 0..n_blocks {
            for c in 0..per_block {
                for r in 0..rows {
                    j[(b * rows + r, shared + b * per_block + c)] = lcg(&mut s);
                }
            }
        }
        let blocks = (0..n_blocks).map(|b| (b * rows, rows)).collect();
        (j, blocks)
    }

    /// Eigenvalues against nalgebra's, orthonormality, and `A V = V diag(values)`, for the
    /// SIMD kernels (where the CPU has them) and the portable code.
    fn check(j: &DMatrix<f64>, blocks: &[(usize, usize)]) {
        check_with(j, blocks, false);
        if crate::linalg::simd_available() {
            check_with(j, blocks, true);
        }
    }

    fn check_with(j: &DMatrix<f64>, blocks: &[(usize, usize)], simd: bool) {
        let m = j.nrows();
        let a = j * j.transpose();
        let mut eig = TreeGramEigen::new(m);
        eig.simd = simd;
        assert!(eig.compute(j, blocks).unwrap(), "structure applies");
        let mut reference: Vec<f64> = a.clone().symmetric_eigenvalues().iter().copied().collect();
        reference.sort_by(|x, y| y.total_cmp(x));
        let scale = reference[0].max(1.0);
        for (x, y) in eig.values.iter().zip(&reference) {
            assert!((x - y).abs() < 1e-12 * scale, "eigenvalue {x} vs {y}");
        }
        for w in eig.values.windows(2) {
            assert!(w[0] >= w[1], "descending");
        }
        let v = &eig.vectors;
        let ortho = (v.transpose() * v - DMatrix::identity(m, m)).amax();
        assert!(ortho < 1e-13, "orthonormal: {ortho:e}");
        let residual = (&a * v
            - v * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(eig.values.clone())))
        .amax();
        assert!(residual < 1e-12 * scale, "residual {residual:e}");
    }

    #[test]
    fn matches_dense_on_random_trees() {
        for seed in 0..40 {
            for shared in 0..=3 {
                let (j, blocks) = tree_matrix(5, 3, 4, shared, seed * 7 + shared as u64);
                check(&j, &blocks);
            }
        }
        // pose blocks (6 rows), direction blocks (5 rows), single-row blocks
        for (n_blocks, rows, per_block) in [(3, 6, 7), (4, 5, 6), (6, 1, 2)] {
            let (j, blocks) = tree_matrix(n_blocks, rows, per_block, 2, 11 + rows as u64);
            check(&j, &blocks);
        }
    }

    #[test]
    fn identical_blocks_and_zero_weights_deflate_exactly() {
        // three identical finger blocks (FF, MF, RF in the same posture), a wrist column
        // that is zero on one block, and a rank-deficient block
        let (mut j, blocks) = tree_matrix(5, 3, 4, 2, 3);
        for b in 1..3 {
            for c in 0..4 {
                for r in 0..3 {
                    j[(b * 3 + r, 2 + b * 4 + c)] = j[(r, 2 + c)];
                }
            }
        }
        for r in 0..3 {
            j[(3 + r, 0)] = j[(r, 0)];
            j[(6 + r, 0)] = j[(r, 0)];
            j[(r, 1)] = 0.0;
        }
        for c in 0..4 {
            j[(14, 2 + 4 * 4 + c)] = 0.0;
        }
        check(&j, &blocks);
        // no shared column at all: the block eigendecompositions alone
        let (j, blocks) = tree_matrix(4, 3, 3, 0, 5);
        check(&j, &blocks);
        // a zero matrix
        let j = DMatrix::zeros(6, 8);
        check(&j, &[(0, 3), (3, 3)]);
    }

    #[test]
    fn widely_spread_spectrum() {
        // blocks scaled over 8 orders of magnitude, a strong shared column
        let (mut j, blocks) = tree_matrix(5, 3, 4, 2, 9);
        for b in 0..5 {
            let s = 10f64.powi(-2 * b as i32);
            for r in 0..3 {
                for c in 2..j.ncols() {
                    j[(b * 3 + r, c)] *= s;
                }
            }
        }
        for r in 0..15 {
            j[(r, 0)] *= 100.0;
        }
        check(&j, &blocks);
    }

    #[test]
    fn declines_what_it_cannot_structure() {
        let (j, blocks) = tree_matrix(5, 3, 4, 5, 1);
        let mut eig = TreeGramEigen::new(15);
        assert!(!eig.compute(&j, &blocks).unwrap(), "5 shared columns");
        let (j, _) = tree_matrix(5, 3, 4, 2, 1);
        assert!(!eig.compute(&j, &[(0, 15)]).unwrap(), "one block");
        assert!(!eig.compute(&j, &[(0, 3), (6, 9)]).unwrap(), "a gap");
        let mut bad = j.clone();
        bad[(4, 7)] = f64::NAN;
        assert_eq!(eig.compute(&bad, &blocks), Err(LinalgError::NotConverged));
        // finite entries whose squares overflow: an error, not NaN
        let huge = j.map(|x| x * 1e200);
        assert_eq!(eig.compute(&huge, &blocks), Err(LinalgError::NotConverged));
        // and the workspace still works afterwards
        assert!(eig.compute(&j, &blocks).unwrap());
        assert!(eig.values.iter().all(|x| x.is_finite()));
    }
}
