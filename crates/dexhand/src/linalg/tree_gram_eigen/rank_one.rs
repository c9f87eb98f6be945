//! The shared columns: each one a symmetric rank-one update `D + z z^T` of the current
//! eigendecomposition, with deflation, the secular equation's roots and Gu & Eisenstat's
//! eigenvectors (portable code and AVX2 + FMA kernels).

use super::sort::sort_indices;
use super::TreeGramEigen;
use crate::linalg::{copy_short, lanes, LANES};

impl TreeGramEigen {
    /// Replaces the decomposition `(d, E)` of `A` by that of `A + w w^T`, with `z = E^T w` in
    /// `self.z`. Returns the flops.
    #[inline(always)]
    pub(super) fn rank_one_update(&mut self) -> u64 {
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
                flops += 8;
                if clearly_apart(zp, zq, self.ds[s] - self.ds[p], tol) {
                    // the rotation's off-diagonal term is above `tol` (its bound says so)
                    self.kept[k] = s;
                    k += 1;
                    last_kept = Some(s);
                    continue;
                }
                let r = (zp * zp + zq * zq).sqrt();
                let (c, sn) = (zq / r, zp / r);
                let off = c * sn * (self.ds[s] - self.ds[p]);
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
                copy_short(
                    &mut self.e_next[col * mp..(col + 1) * mp],
                    &self.e[src..src + mp],
                );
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

/// Whether the deflating rotation of two poles `gap = d_s - d_p` apart with weights `zp`,
/// `zq` has an off-diagonal term `|zp zq gap| / (zp^2 + zq^2)` clearly above `tol`, by the
/// bound `|zp zq| / (zp^2 + zq^2) >= min / (2 max)` of `|zp|`, `|zq|`: with the margin of
/// `2.000001` against rounding, `true` implies that the exact test (`sqrt`, two divisions)
/// would not deflate; `false` leaves it to that test.
#[inline(always)]
fn clearly_apart(zp: f64, zq: f64, gap: f64, tol: f64) -> bool {
    let (a, b) = (zp.abs(), zq.abs());
    let (small, large) = if a < b { (a, b) } else { (b, a) };
    small * gap.abs() > 2.000001 * large * tol
}

/// [`TreeGramEigen::update_vectors`] in AVX2 + FMA intrinsics, four lanes per register.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::TreeGramEigen;
    use crate::linalg::simd::{lane_sums4, load_unchecked, store_unchecked};
    use crate::linalg::LANES;
    use std::arch::x86_64::*;

    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn update_vectors(t: &mut TreeGramEigen, k: usize) {
        // the loads and stores below: `dk`, `zhat` and `y` at chunks below kp; `diff` and
        // `e_next` at `i mp + at` with i < k and at < mp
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
                let roots = sec.org[..k].iter().zip(&sec.tau[..k]).zip(&sec.dk[..k]);
                for (i, ((&o, &tau), &di)) in roots.enumerate() {
                    let (o, tau, di) = (_mm256_set1_pd(o), _mm256_set1_pd(tau), _mm256_set1_pd(di));
                    let x = _mm256_sub_pd(_mm256_sub_pd(d4, o), tau);
                    store_unchecked(&mut t.diff, i * mp + at, x);
                    let ratio = _mm256_div_pd(x, _mm256_sub_pd(d4, di));
                    let own = _mm256_cmp_pd::<_CMP_EQ_OQ>(idx, _mm256_set1_pd(i as f64));
                    let factor = _mm256_blendv_pd(ratio, _mm256_xor_pd(sign, x), own);
                    z4 = _mm256_mul_pd(z4, factor);
                }
                store_unchecked(&mut t.zhat, at, z4);
            }
            // zhat = sqrt(max(zhat^2, 0)) with the sign of z, four at a time (the weights'
            // signs gathered); zero weights in the padding lanes: their y is zero, so the
            // norms need no mask
            let magnitude = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
            for at in (0..kp).step_by(LANES) {
                // built in registers (scalar stores read back by a vector load would stall)
                let z = |l: usize| {
                    if at + l < k {
                        t.zs[t.kept[at + l]]
                    } else {
                        0.0
                    }
                };
                let z = _mm256_set_pd(z(3), z(2), z(1), z(0));
                let z2 = _mm256_max_pd(load_unchecked(&t.zhat, at), _mm256_setzero_pd());
                let r = _mm256_or_pd(
                    _mm256_and_pd(magnitude, _mm256_sqrt_pd(z2)),
                    _mm256_andnot_pd(magnitude, z),
                );
                // the padding lanes: zero (their z is zero, but -0.0 or NaN must not pass)
                let a = at as f64;
                let idx = _mm256_set_pd(a + 3.0, a + 2.0, a + 1.0, a);
                let real = _mm256_cmp_pd::<_CMP_LT_OQ>(idx, _mm256_set1_pd(k as f64));
                store_unchecked(&mut t.zhat, at, _mm256_and_pd(real, r));
            }
            // y_i = zhat / diff_i in place of diff_i, and every vector's scale
            // 1 / ||y_i|| before the products: the norms of four vectors are summed across
            // lanes together (the same sums, `(h0 + h1) + (h2 + h3)`) and take one square
            // root and one division, so their latencies overlap instead of delaying each
            // vector's products in turn
            let zero = _mm256_setzero_pd();
            for i0 in (0..kp).step_by(LANES) {
                let mut n2 = [zero; LANES];
                for (p, n) in n2.iter_mut().enumerate() {
                    let i = i0 + p;
                    if i >= k {
                        break;
                    }
                    for at in (0..kp).step_by(LANES) {
                        let y = _mm256_div_pd(
                            load_unchecked(&t.zhat, at),
                            load_unchecked(&t.diff, i * mp + at),
                        );
                        store_unchecked(&mut t.diff, i * mp + at, y);
                        *n = _mm256_fmadd_pd(y, y, *n);
                    }
                }
                let norm2 = lane_sums4(&n2);
                // rows past k: 1 / 0, never read
                store_unchecked(&mut t.y, i0, _mm256_div_pd(one, _mm256_sqrt_pd(norm2)));
            }
            // two eigenvectors at a time: each column chunk of E is loaded once for both
            let e = t.e.as_ptr();
            let mut i = 0;
            while i < k {
                let pair = (k - i).min(2);
                // a last single vector is paired with itself (the copy is not stored)
                let rows = [i * mp, (i + pair - 1) * mp];
                let scale = [t.y[i], t.y[i + pair - 1]];
                // the two vectors' y and the kept columns' offsets (sliced once: no bounds
                // checks in the loop)
                let (y0, y1) = (&t.diff[rows[0]..rows[0] + k], &t.diff[rows[1]..rows[1] + k]);
                let cols = &t.cols[..k];
                // four row chunks per column: independent accumulators, so the FMA latency
                // chain is k long (mp is a multiple of 4 LANES)
                for at in (0..mp).step_by(4 * LANES) {
                    let mut acc = [[_mm256_setzero_pd(); 4]; 2];
                    for ((&a, &b), &c) in y0.iter().zip(y1).zip(cols) {
                        let w0 = _mm256_set1_pd(a * scale[0]);
                        let w1 = _mm256_set1_pd(b * scale[1]);
                        let col = c + at;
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
    use super::clearly_apart;

    /// The cheap bound never claims "apart" for a pair the exact test would deflate: over
    /// weights and gaps around the tolerance (ratios of weights from 1e-8 to 1), `true`
    /// implies an exact off-diagonal term above `tol`; and it is conclusive for pairs well
    /// apart.
    #[test]
    fn clearly_apart_implies_the_exact_test_keeps_the_pair() {
        let tol = 1e-15;
        let (mut conclusive, mut cases) = (0, 0);
        for zp_exp in -8..=0 {
            for zq in [0.3, -0.7, 1.0, 2.5] {
                let zp = 10f64.powi(zp_exp) * 0.37;
                for gap_scale in [0.5, 0.999, 1.0, 1.001, 2.0, 2.1, 10.0, 1e6, 1e12] {
                    for sign in [1.0, -1.0] {
                        // gaps around where the exact term crosses tol
                        let exact_at_tol = tol * (zp * zp + zq * zq) / (zp * zq).abs();
                        let gap = sign * gap_scale * exact_at_tol;
                        let r = (zp * zp + zq * zq).sqrt();
                        let off = (zq / r) * (zp / r) * gap;
                        cases += 1;
                        if clearly_apart(zp, zq, gap, tol) {
                            conclusive += 1;
                            assert!(off.abs() > tol, "zp {zp} zq {zq} gap {gap}: {off}");
                        }
                    }
                }
            }
        }
        assert!(conclusive > cases / 4, "{conclusive} of {cases}");
        assert!(clearly_apart(1.0, 1.0, 1.0, 1e-12));
        assert!(!clearly_apart(1.0, 1.0, 1e-13, 1e-12));
    }
}
