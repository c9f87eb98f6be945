//! Selectively damped least squares, exactly as Buss & Kim (2005).

use super::{IkError, IkSolver, StepContext, StepInfo};
use crate::linalg::{clamp_max_abs, lanes, GramSvd, WideRows, LANES};
use nalgebra::DMatrix;

/// SDLS (Buss & Kim 2005; thesis sec. 3.4, Eq. 3.65-3.74 as docs/DESIGN.md reads them). With the
/// SVD `J = sum sigma_i u_i v_i^T` and the rows grouped in end-effector blocks `l` (one per
/// targeted tip: 3, 6 or 5 rows, [`StepContext::row_blocks`]):
/// `rho_j = sum_l ||J_{l,j}||`, `N_i = sum_l ||u_{l,i}||`,
/// `M_i = sigma_i^-1 sum_j |v_{j,i}| rho_j`, `gamma_i = gamma_max min(1, N_i / M_i)`,
/// `phi_i = ClampMaxAbs(sigma_i^-1 (u_i . e) v_i, gamma_i)` (Eq. 3.73 misprints `sigma_i` for
/// `sigma_i^-1`), `dq = ClampMaxAbs(sum_i phi_i, gamma_max)`; components with
/// `sigma_i < 1e-10 sigma_max` are skipped. `M_i >= N_i` always holds (the thesis's "only for
/// small singular values" is false); what selects a component is the clamp
/// `||phi_i||_inf > gamma_i`.
///
/// The SVD comes from the eigenpairs of `J J^T` ([`GramSvd::compute_blocked`]): for the whole
/// hand, whose fingers share only the wrist, from the tree structure (five 3 x 3 blocks and
/// one rank-one update per wrist joint, [`crate::linalg::TreeGramEigen`]), otherwise by the
/// dense QR iteration. The extended and estimated variants keep the dense path: the closed
/// loop's default IK (reduced ESDLS) is sensitive to its step at the rounding level
/// (docs/DESIGN.md section 4, "Sensitivity").
///
/// For a wide `J` the combination runs across the singular values four at a time on the
/// SVD's row layout ([`GramSvd::wide_rows`], `combine_rows`): the same formulas as
/// [`sdls_combine`], summed in another order (equal to rounding).
#[derive(Debug, Clone)]
pub struct SdlsSolver {
    svd: GramSvd,
    rho: Vec<f64>,
    /// `(kp)`: the clamped coefficients `f_i` of `dq = V f`.
    coefficients: Vec<f64>,
}

impl Default for SdlsSolver {
    fn default() -> Self {
        Self {
            svd: GramSvd::new(0, 0),
            rho: Vec::new(),
            coefficients: Vec::new(),
        }
    }
}

impl IkSolver for SdlsSolver {
    fn name(&self) -> &'static str {
        "sdls"
    }

    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        let (m, n) = ctx.jacobian.shape();
        if self.svd.shape() != (m, n) {
            self.svd = GramSvd::new(m, n);
            self.rho = vec![0.0; n];
            self.coefficients = vec![0.0; m.div_ceil(LANES) * LANES];
        }
        let numerical = IkError::numerical("sdls");
        if m <= n {
            self.svd
                .compute_blocked_rows(ctx.jacobian, ctx.row_blocks)
                .map_err(numerical)?;
            let rows = self
                .svd
                .wide_rows()
                .expect("a wide shape has the row layout");
            let task = SdlsTask {
                jacobian: ctx.jacobian,
                error: ctx.error,
                blocks: ctx.row_blocks,
                gamma_max: ctx.gamma_max,
            };
            let (flops, damped) = combine_rows(
                &rows,
                &task,
                &mut self.rho,
                &mut self.coefficients[..rows.kp],
                dq,
            );
            return Ok(StepInfo {
                flops: flops + self.svd.flops(),
                damped_values: damped,
                sigma_min: self.svd.sigma.last().copied(),
                ..Default::default()
            });
        }
        self.svd
            .compute_blocked(ctx.jacobian, ctx.row_blocks)
            .map_err(numerical)?;
        let k = self.svd.sigma.len();
        let triples = SdlsTriples {
            sigma: &self.svd.sigma,
            u: &self.svd.u,
            v: &self.svd.v,
            count: k,
            jacobian: ctx.jacobian,
            error: ctx.error,
            blocks: ctx.row_blocks,
            gamma_max: ctx.gamma_max,
        };
        let (flops, damped) = sdls_combine(&triples, &mut self.rho, dq);
        Ok(StepInfo {
            flops: flops + self.svd.flops(),
            damped_values: damped,
            sigma_min: self.svd.sigma.last().copied(),
            ..Default::default()
        })
    }
}

/// What [`sdls_combine`] combines: `sigma[..count]` with `u` (`m x k`) and `v` (`n x k`)
/// columns in any order, for the task `jacobian` (`m x n`) and `error` (`(m)`), rows grouped
/// in `blocks` (`(start, len)`).
#[derive(Debug, Clone, Copy)]
pub struct SdlsTriples<'a> {
    /// Singular values.
    pub sigma: &'a [f64],
    /// Left singular vectors as columns.
    pub u: &'a DMatrix<f64>,
    /// Right singular vectors as columns.
    pub v: &'a DMatrix<f64>,
    /// How many of the triples to use.
    pub count: usize,
    /// The task matrix the triples decompose.
    pub jacobian: &'a DMatrix<f64>,
    /// The task error.
    pub error: &'a [f64],
    /// End-effector row blocks `(start, len)`.
    pub blocks: &'a [(usize, usize)],
    /// `gamma_max`, rad.
    pub gamma_max: f64,
}

/// The SDLS combination of singular triples (the formulas of [`SdlsSolver`]), shared by the
/// extended and estimated variants. `rho` is `(n)` scratch. Writes `dq`; returns `(flops,
/// clamped components)`.
///
/// `phi_i` is never formed: `||phi_i||_inf = |alpha_i / sigma_i| max_j |v_{j,i}|` (exact in
/// floating point, as scaling by a non-negative number is monotone), found in the same pass
/// as `M_i`, and the clamped `phi_i` is added to `dq` as one axpy of `v_i`.
pub fn sdls_combine(t: &SdlsTriples, rho: &mut [f64], dq: &mut [f64]) -> (u64, usize) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above)
            return unsafe { combine_avx2(t, rho, dq) };
        }
    }
    combine(t, rho, dq)
}

/// [`combine`] compiled for AVX2 (runtime-dispatched, identical results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn combine_avx2(t: &SdlsTriples, rho: &mut [f64], dq: &mut [f64]) -> (u64, usize) {
    combine(t, rho, dq)
}

/// Euclidean norm of each row block of `x`, summed. Zero blocks add nothing and skip their
/// square root: those with `sq = 0`, and, when `touched` gives `x`'s non-zero rows as bits
/// (`x.len() <= 64`), those it does not touch, without their sums (the same bits either way).
/// `block_at` (for disjoint ascending blocks, [`block_of_rows`]) gives each row's block: the
/// touched ones are then found from the bits, in ascending order (a finger's column touches
/// one block of five).
#[inline(always)]
fn block_norm_sum(
    x: &[f64],
    blocks: &[(usize, usize)],
    touched: Option<u64>,
    block_at: Option<&[u8; 64]>,
) -> f64 {
    let rows_of = |s: usize, l: usize| {
        if l == 0 {
            0
        } else {
            (u64::MAX >> (64 - l)) << s
        }
    };
    let norm = |s: usize, l: usize| {
        let mut sq = 0.0;
        for t in &x[s..s + l] {
            sq += t * t;
        }
        sq
    };
    let mut total = 0.0;
    match (touched, block_at) {
        (Some(mut mask), Some(block_at)) => {
            while mask != 0 {
                let r = mask.trailing_zeros() as usize;
                let Some(&(s, l)) = blocks.get(usize::from(block_at[r])) else {
                    // a row outside every block
                    mask &= mask - 1;
                    continue;
                };
                let sq = norm(s, l);
                if sq != 0.0 {
                    total += sq.sqrt();
                }
                mask &= !rows_of(s, l);
            }
        }
        _ => {
            for &(s, l) in blocks {
                if let Some(mask) = touched {
                    if mask & rows_of(s, l) == 0 {
                        continue;
                    }
                }
                let sq = norm(s, l);
                if sq != 0.0 {
                    total += sq.sqrt();
                }
            }
        }
    }
    total
}

/// Each row's block (`u8::MAX` for rows in none, and for every row when the blocks are not
/// disjoint and ascending, more than 255 or past row 64: `None`).
fn block_of_rows(blocks: &[(usize, usize)]) -> Option<[u8; 64]> {
    let ordered = blocks.windows(2).all(|w| w[0].0 + w[0].1 <= w[1].0);
    let fits = blocks.len() < usize::from(u8::MAX) && blocks.iter().all(|&(s, l)| s + l <= 64);
    if !(ordered && fits) {
        return None;
    }
    let mut at = [u8::MAX; 64];
    for (b, &(s, l)) in blocks.iter().enumerate() {
        at[s..s + l].fill(b as u8);
    }
    Some(at)
}

/// The task that [`combine_rows`] combines the singular triples for.
#[derive(Debug, Clone, Copy)]
pub struct SdlsTask<'a> {
    /// `(m x n)`: the task matrix the SVD decomposes.
    pub jacobian: &'a DMatrix<f64>,
    /// `(m)`: the task error.
    pub error: &'a [f64],
    /// End-effector row blocks `(start, len)`.
    pub blocks: &'a [(usize, usize)],
    /// `gamma_max`, rad.
    pub gamma_max: f64,
}

impl<'a> SdlsTask<'a> {
    /// The error's task rows (`jacobian.nrows()` of them), the blocks and `gamma_max`.
    fn parts(&self) -> (&'a [f64], &'a [(usize, usize)], f64) {
        (
            &self.error[..self.jacobian.nrows()],
            self.blocks,
            self.gamma_max,
        )
    }
}

/// The SDLS combination ([`sdls_combine`]'s formulas) on the row layout of a wide SVD,
/// across four singular values at a time: with `us = U diag(1/sigma)` and `vt = V` by rows,
/// `a_i = sum_r e_r us_{r,i} = (u_i . e) / sigma_i`, `N_i / M_i = sigma_i^2 (sum_l
/// ||us_{l,i}||) / (sum_j |v_{j,i}| rho_j)`, `||phi_i||_inf = |a_i| max_j |v_{j,i}|`, the
/// clamped coefficient `f_i` (zero for null components and padding), and `dq_j = sum_i f_i
/// v_{j,i}`, clamped to `gamma_max`. `rho` is `(n)` and `f` `(kp)` scratch. Returns `(flops,
/// clamped components)`, counted as [`sdls_combine`] counts them.
pub fn combine_rows(
    rows: &WideRows,
    task: &SdlsTask,
    rho: &mut [f64],
    f: &mut [f64],
    dq: &mut [f64],
) -> (u64, usize) {
    let (m, n) = task.jacobian.shape();
    let (blocks, gamma_max) = (task.blocks, task.gamma_max);
    let (rho, dq) = (&mut rho[..n], &mut dq[..n]);
    let js = task.jacobian.as_slice();
    let block_at = rows.column_masks.and_then(|_| block_of_rows(blocks));
    for (j, (r, col)) in rho.iter_mut().zip(js.chunks_exact(m)).enumerate() {
        let touched = rows.column_masks.map(|masks| masks[j]);
        *r = block_norm_sum(col, blocks, touched, block_at.as_ref());
    }
    let mut flops = (n * (2 * m + 2 * blocks.len())) as u64;
    #[cfg(target_arch = "x86_64")]
    let counts = if rows.simd {
        // SAFETY: `rows.simd` is only set when the CPU supports AVX2
        unsafe { avx2::coefficients(rows, task, rho, f, dq) }
    } else {
        coefficients(rows, task, rho, f, dq)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let counts = coefficients(rows, task, rho, f, dq);
    let (live, clamped) = counts;
    debug_assert!(live <= rows.k);
    flops += (live * (4 * m + 2 * blocks.len() + 4 * n + 9)) as u64;
    clamp_max_abs(dq, gamma_max);
    (flops, clamped)
}

/// The core of [`combine_rows`], portable: the coefficients `f` (four lanes at a time), then
/// `dq = V f` (before the final clamp). Returns `(live components, clamped components)`.
fn coefficients(
    rows: &WideRows,
    task: &SdlsTask,
    rho: &[f64],
    f: &mut [f64],
    dq: &mut [f64],
) -> (usize, usize) {
    let WideRows {
        kp, scale, us, vt, ..
    } = *rows;
    let (error, blocks, gamma_max) = task.parts();
    let mut clamped = 0;
    let mut live_count = 0;
    for (c, f4) in f.chunks_exact_mut(LANES).enumerate() {
        let at = c * LANES;
        let mut a = [0.0; LANES];
        for (r, &e) in error.iter().enumerate() {
            let u4 = lanes(&us[r * kp + at..]);
            for t in 0..LANES {
                a[t] += u4[t] * e;
            }
        }
        let mut nsum = [0.0; LANES];
        for &(s, l) in blocks {
            let mut sq = [0.0; LANES];
            for r in s..s + l {
                let u4 = lanes(&us[r * kp + at..]);
                for t in 0..LANES {
                    sq[t] += u4[t] * u4[t];
                }
            }
            for t in 0..LANES {
                nsum[t] += sq[t].sqrt();
            }
        }
        let (mut msum, mut vinf) = ([0.0; LANES], [0.0f64; LANES]);
        for (j, &rj) in rho.iter().enumerate() {
            let v4 = lanes(&vt[j * kp + at..]);
            for t in 0..LANES {
                let x = v4[t].abs();
                msum[t] += x * rj;
                vinf[t] = if x > vinf[t] { x } else { vinf[t] };
            }
        }
        let s4 = lanes(&scale[at..]);
        for t in 0..LANES {
            let live = s4[t] > 0.0;
            // N_i / M_i = sigma_i^2 nsum / msum, sigma_i = 1 / scale_i
            let ratio = nsum[t] / (msum[t] * s4[t] * s4[t]);
            let gamma = gamma_max * if ratio < 1.0 { ratio } else { 1.0 };
            let phi = a[t].abs() * vinf[t];
            let clamp = live && phi > gamma;
            clamped += usize::from(clamp);
            live_count += usize::from(live);
            f4[t] = if clamp {
                gamma / phi * a[t]
            } else if live {
                a[t]
            } else {
                0.0
            };
        }
    }
    for (d, row) in dq.iter_mut().zip(vt.chunks_exact(kp)) {
        let mut acc = [0.0; LANES];
        for (v4, f4) in row.chunks_exact(LANES).zip(f.chunks_exact(LANES)) {
            let (v4, f4) = (lanes(v4), lanes(f4));
            for t in 0..LANES {
                acc[t] += v4[t] * f4[t];
            }
        }
        *d = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    }
    (live_count, clamped)
}

/// [`coefficients`] in AVX2 intrinsics: the same operations in the same order (no FMA), so
/// the same bits.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{SdlsTask, WideRows, LANES};
    use crate::linalg::simd::{load_unchecked, store_unchecked};
    use std::arch::x86_64::*;

    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn coefficients(
        rows: &WideRows,
        task: &SdlsTask,
        rho: &[f64],
        f: &mut [f64],
        dq: &mut [f64],
    ) -> (usize, usize) {
        let (error, blocks, gamma_max) = task.parts();
        // the loads and stores below: `us` rows `r < m` and `vt` rows `j < n` of `kp`, chunks
        // of `scale` and `f` below kp, blocks inside `0..m`
        let (m, n, kp) = (error.len(), rho.len(), rows.kp);
        assert!(kp % LANES == 0 && rows.us.len() >= m * kp && rows.vt.len() >= n * kp);
        assert!(rows.scale.len() >= kp && f.len() >= kp && dq.len() <= n);
        assert!(blocks.iter().all(|&(s, l)| s + l <= m));
        let WideRows {
            kp, scale, us, vt, ..
        } = *rows;
        let (mut clamped, mut live_count) = (0, 0);
        let zero = _mm256_setzero_pd();
        let one = _mm256_set1_pd(1.0);
        let sign = _mm256_set1_pd(-0.0);
        let gmax = _mm256_set1_pd(gamma_max);
        // SAFETY (every block below): AVX2 is the caller's contract; loads and stores are
        // bounds-checked by `load`/`store`
        for at in (0..kp).step_by(LANES) {
            let mut a = zero;
            for (r, &e) in error.iter().enumerate() {
                a = unsafe {
                    _mm256_add_pd(
                        a,
                        _mm256_mul_pd(load_unchecked(us, r * kp + at), _mm256_set1_pd(e)),
                    )
                };
            }
            let mut nsum = zero;
            for &(s, l) in blocks {
                let mut sq = zero;
                for r in s..s + l {
                    unsafe {
                        let u4 = load_unchecked(us, r * kp + at);
                        sq = _mm256_add_pd(sq, _mm256_mul_pd(u4, u4));
                    }
                }
                nsum = _mm256_add_pd(nsum, _mm256_sqrt_pd(sq));
            }
            let (mut msum, mut vinf) = (zero, zero);
            for (j, &rj) in rho.iter().enumerate() {
                unsafe {
                    let x = _mm256_andnot_pd(sign, load_unchecked(vt, j * kp + at));
                    msum = _mm256_add_pd(msum, _mm256_mul_pd(x, _mm256_set1_pd(rj)));
                    vinf = _mm256_max_pd(x, vinf);
                }
            }
            let s4 = unsafe { load_unchecked(scale, at) };
            let live = _mm256_cmp_pd::<_CMP_GT_OQ>(s4, zero);
            let ratio = _mm256_div_pd(nsum, _mm256_mul_pd(_mm256_mul_pd(msum, s4), s4));
            let gamma = _mm256_mul_pd(gmax, _mm256_min_pd(ratio, one));
            let phi = _mm256_mul_pd(_mm256_andnot_pd(sign, a), vinf);
            let clamp = _mm256_and_pd(live, _mm256_cmp_pd::<_CMP_GT_OQ>(phi, gamma));
            let scaled = _mm256_mul_pd(_mm256_div_pd(gamma, phi), a);
            let f4 = _mm256_blendv_pd(_mm256_and_pd(live, a), scaled, clamp);
            clamped += _mm256_movemask_pd(clamp).count_ones() as usize;
            live_count += _mm256_movemask_pd(live).count_ones() as usize;
            unsafe { store_unchecked(f, at, f4) };
        }
        for (d, row) in dq.iter_mut().zip(vt.chunks_exact(kp)) {
            let mut acc = zero;
            for at in (0..kp).step_by(LANES) {
                acc = unsafe {
                    _mm256_add_pd(
                        acc,
                        _mm256_mul_pd(load_unchecked(row, at), load_unchecked(f, at)),
                    )
                };
            }
            let mut h = [0.0; LANES];
            unsafe { store_unchecked(&mut h, 0, acc) };
            *d = (h[0] + h[1]) + (h[2] + h[3]);
        }
        (live_count, clamped)
    }
}

#[inline(always)]
fn combine(t: &SdlsTriples, rho: &mut [f64], dq: &mut [f64]) -> (u64, usize) {
    let SdlsTriples {
        sigma,
        u,
        v,
        count,
        jacobian,
        error,
        blocks,
        gamma_max,
    } = *t;
    let (m, n) = jacobian.shape();
    let mut flops = 0u64;
    let js = jacobian.as_slice();
    let us = u.as_slice();
    let vs = v.as_slice();
    let (um, vn) = (u.nrows(), v.nrows());
    let (rho, dq, error) = (&mut rho[..n], &mut dq[..n], &error[..m]);
    // rho_j = sum_l ||J_{l,j}||
    for (r, col) in rho.iter_mut().zip(js.chunks_exact(m)) {
        *r = block_norm_sum(col, blocks, None, None);
    }
    flops += (n * (2 * m + 2 * blocks.len())) as u64;
    let smax = sigma[..count].iter().fold(0.0f64, |a, s| a.max(*s));
    dq.fill(0.0);
    let mut clamped = 0;
    for i in 0..count {
        let s = sigma[i];
        if !(s > 1e-10 * smax) {
            continue;
        }
        let ui = &us[i * um..i * um + m];
        let vi = &vs[i * vn..i * vn + n];
        let alpha: f64 = ui.iter().zip(error).map(|(a, b)| a * b).sum();
        let big_n = block_norm_sum(ui, blocks, None, None);
        // M_i sigma_i = sum_j |v_ji| rho_j and max_j |v_ji|, in one pass
        let mut big_m = 0.0;
        let mut v_inf: f64 = 0.0;
        for (vj, rj) in vi.iter().zip(rho.iter()) {
            let a = vj.abs();
            big_m += a * rj;
            v_inf = v_inf.max(a);
        }
        big_m /= s;
        let gamma_i = gamma_max * (big_n / big_m).min(1.0);
        let a = alpha / s;
        let phi_inf = a.abs() * v_inf;
        let f = if phi_inf > gamma_i {
            clamped += 1;
            gamma_i / phi_inf * a
        } else {
            a
        };
        for (d, vj) in dq.iter_mut().zip(vi) {
            *d += f * vj;
        }
        // alpha 2m, N 2m + 2 per block, M 2n + 1, gamma 2, a 1, ||phi|| 1, scale 2, dq 2n
        flops += (4 * m + 2 * blocks.len() + 4 * n + 9) as u64;
    }
    clamp_max_abs(dq, gamma_max);
    (flops, clamped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// A tree-shaped task: `shared` dense columns, `per_block` private ones per block of
    /// `rows` rows, block `zero_block` (if any) all zero (null singular values), the error
    /// scaled by `e_scale` (large: components clamp).
    fn task(
        n_blocks: usize,
        rows: usize,
        per_block: usize,
        shared: usize,
        zero_block: Option<usize>,
        e_scale: f64,
        seed: u64,
    ) -> (DMatrix<f64>, Vec<f64>, Vec<(usize, usize)>) {
        let mut rng = SplitMix64::new(seed);
        let m = n_blocks * rows;
        let n = shared + n_blocks * per_block;
        let mut j = DMatrix::zeros(m, n);
        for c in 0..n {
            for r in 0..m {
                let owner = (c >= shared).then(|| (c - shared) / per_block);
                if owner.is_none_or(|b| b == r / rows) && zero_block != Some(r / rows) {
                    j[(r, c)] = rng.uniform_in(-0.5, 0.5);
                }
            }
        }
        let e = (0..m)
            .map(|_| e_scale * rng.uniform_in(-0.5, 0.5))
            .collect();
        let blocks = (0..n_blocks).map(|b| (b * rows, rows)).collect();
        (j, e, blocks)
    }

    /// The row-layout combination equals `sdls_combine` on the same SVD (to rounding), and
    /// its AVX2 kernels give the portable code's bits: the hand's 5 x 3 rows, 6-row pose
    /// blocks (two padded chunks more), a 13-row task (three padding lanes), a zero block
    /// (null components), small and large errors (nothing or most components clamped).
    #[test]
    fn row_layout_equals_the_column_combination_and_simd_equals_portable() {
        let cases = [
            (5, 3, 4, 2, None, 0.003),
            (5, 3, 4, 2, None, 5.0),
            (5, 6, 7, 2, None, 0.05),
            (5, 6, 7, 3, Some(2), 5.0),
            (5, 3, 4, 1, None, 0.01),
            (5, 3, 4, 2, Some(4), 1.0),
        ];
        let mut clamped_seen = (false, false);
        for (case, &(nb, rows, per, shared, zero, scale)) in cases.iter().enumerate() {
            for seed in 0..5u64 {
                let (mut j, e, blocks) = task(nb, rows, per, shared, zero, scale, seed);
                let mut blocks = blocks;
                if case == 4 {
                    // 13 rows: the last block keeps one of its three
                    j = j.rows(0, 13).into_owned();
                    blocks[4] = (12, 1);
                }
                let e = &e[..j.nrows()];
                let (m, n) = j.shape();
                let gamma_max = std::f64::consts::FRAC_PI_4;
                let mut svd = GramSvd::new(m, n);
                svd.compute_blocked(&j, &blocks).unwrap();
                let triples = SdlsTriples {
                    sigma: &svd.sigma,
                    u: &svd.u,
                    v: &svd.v,
                    count: m,
                    jacobian: &j,
                    error: e,
                    blocks: &blocks,
                    gamma_max,
                };
                let mut rho = vec![0.0; n];
                let mut reference = vec![0.0; n];
                let (_, ref_clamped) = sdls_combine(&triples, &mut rho, &mut reference);
                let t = SdlsTask {
                    jacobian: &j,
                    error: e,
                    blocks: &blocks,
                    gamma_max,
                };
                let mut results = Vec::new();
                for simd in [false, crate::linalg::simd_available()] {
                    svd.simd = simd;
                    svd.compute_blocked_rows(&j, &blocks).unwrap();
                    let rows = svd.wide_rows().unwrap();
                    let mut f = vec![0.0; rows.kp];
                    let mut dq = vec![0.0; n];
                    let (_, clamped) = combine_rows(&rows, &t, &mut rho, &mut f, &mut dq);
                    assert_eq!(clamped, ref_clamped, "case {case} seed {seed}: clamped");
                    let big = reference.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                    for (x, y) in dq.iter().zip(&reference) {
                        assert!(x.is_finite());
                        assert!(
                            (x - y).abs() <= 1e-12 * big.max(1e-300),
                            "case {case} seed {seed}: {x} vs {y}"
                        );
                    }
                    results.push(dq);
                }
                assert_eq!(
                    results[0], results[1],
                    "case {case}: AVX2 and portable bits"
                );
                clamped_seen.0 |= ref_clamped == 0;
                clamped_seen.1 |= ref_clamped > 0;
            }
        }
        assert!(clamped_seen.0 && clamped_seen.1, "both regimes exercised");
    }
}
