//! The roots of the secular equation of a symmetric rank-one update `D + z z^T`:
//! `f(lambda) = 1 + sum_j z_j^2 / (d_j - lambda) = 0`, with the poles `d` strictly
//! increasing and every `z_j != 0` (after deflation): one root in each `(d_i, d_{i+1})` and
//! the last in `(d_{k-1}, d_{k-1} + ||z||^2]` (Golub 1973; Bunch, Nielsen & Sorensen 1978).
//!
//! Each root is found as an offset `tau` from the nearer of its two poles (the *origin*,
//! chosen by the sign of `f` at the interval's midpoint), so that every difference
//! `d_j - lambda_i = (d_j - d_origin) - tau_i` keeps full relative accuracy, which is what
//! makes the eigenvectors of the update accurate (see [`super::TreeGramEigen`]). The step is
//! the two-pole osculatory rational model: each side's sum (`psi`, poles left of the root;
//! `phi`, poles right of it) is replaced by `A + B / (pole - x)` matching its value and slope
//! at the iterate, and the model's root in the interval is taken (a quadratic); a bracket
//! updated from the sign of `f` and bisection safeguard it. The first step is taken from the
//! midpoint evaluation itself. A root is finished when `f` is zero to rounding, or after a
//! model step shorter than `2^-26` of its offset (the step converges at least quadratically,
//! so the evaluation that would confirm it changes nothing). On the hand's Jacobians an
//! update takes about 5.9 sweeps (docs/BENCHMARKS.md, the step control's section; the other
//! starts and stopping tests measured are in its section 15).
//!
//! All roots iterate together: the sums over the poles are laid out with the roots in
//! [`LANES`]-chunks (one chunk of roots outermost, the poles innermost, four accumulators),
//! chunks whose roots are all finished are skipped, and the per-root step is elementwise
//! over the chunks: the AVX2 kernels do each chunk in one register, the portable code has
//! the same layout and arithmetic.

use super::{lanes, LANES};

/// Sweep cap (bisection alone reaches full precision well within it).
const MAX_SWEEPS: usize = 200;

/// A root is finished after a model step shorter than this times its offset: the step
/// converges at least quadratically, so the next one would change it at rounding level
/// only, and the evaluation that would confirm it is saved.
const CONVERGED_STEP: f64 = 1.0 / (1u64 << 26) as f64;

/// Workspace and result of the secular roots (arrays padded to whole [`LANES`]-chunks; the
/// padding lanes get a far pole of zero weight, are computed and never read).
#[derive(Debug, Clone)]
pub(crate) struct SecularRoots {
    /// Poles (ascending) and squared weights, written by the caller.
    pub dk: Vec<f64>,
    pub zz: Vec<f64>,
    /// Each root's origin pole (its index and value) and its offset `lambda_i = org_i + tau_i`.
    pub origin: Vec<usize>,
    pub org: Vec<f64>,
    pub tau: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    lo_pole: Vec<f64>,
    hi_pole: Vec<f64>,
    psi: Vec<f64>,
    dpsi: Vec<f64>,
    phi: Vec<f64>,
    dphi: Vec<f64>,
    /// `1.0` for a finished root, `0.0` otherwise (a number, for the vector step).
    done: Vec<f64>,
}

impl SecularRoots {
    /// A workspace for up to `m` roots.
    pub fn new(m: usize) -> Self {
        let mp = m.div_ceil(LANES) * LANES;
        let v = || vec![0.0; mp];
        Self {
            dk: vec![0.0; mp + LANES],
            zz: v(),
            origin: vec![0; mp],
            org: v(),
            tau: v(),
            lo: v(),
            hi: v(),
            lo_pole: v(),
            hi_pole: v(),
            psi: v(),
            dpsi: v(),
            phi: v(),
            dphi: v(),
            done: vec![0.0; mp],
        }
    }

    /// Solves for the `k` roots of the poles `dk[..k]` and weights `zz[..k]` (`z_j^2`, summing
    /// to `znorm2`), with the AVX2 kernels if `simd` (only pass `true` when
    /// [`super::simd_available`]). Writes `origin`, `org` and `tau`; returns
    /// `(flops, sweeps)`.
    #[inline(always)]
    pub fn solve(&mut self, k: usize, znorm2: f64, simd: bool) -> (u64, usize) {
        let kp = k.div_ceil(LANES) * LANES;
        let dmax = self.dk[..k].iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let far = 2.0 * (dmax + znorm2) + 1.0;
        // the padding, and one chunk beyond it for the kernels' loads of `dk[i + 1]`
        self.dk[k..kp + LANES].fill(far);
        self.zz[k..kp].fill(0.0);
        #[cfg(target_arch = "x86_64")]
        if simd {
            // SAFETY: `simd` is only passed when the CPU supports AVX2
            unsafe { avx2::midpoints(self, k, znorm2) };
            self.sums(k, simd);
            // SAFETY: as above
            unsafe { avx2::origins(self, k, znorm2) };
            return self.iterate(k, simd, (7 * k * k) as u64);
        }
        // sweep 0: each root's interval midpoint, in coordinates at its left pole
        for i in 0..kp {
            self.org[i] = self.dk[i];
            self.tau[i] = if i + 1 < k {
                0.5 * (self.dk[i + 1] - self.dk[i])
            } else {
                0.5 * znorm2
            };
        }
        self.done[..kp].fill(0.0);
        self.sums(k, simd);
        let flops = (7 * k * k) as u64;
        // every array below holds at least kp entries (the padded length); the selects are
        // branch-free, as the side of each root is as good as random
        assert!([
            &self.dk,
            &self.psi,
            &self.phi,
            &self.tau,
            &self.org,
            &self.lo_pole
        ]
        .iter()
        .all(|a| a.len() >= kp));
        assert!([&self.hi_pole, &self.lo, &self.hi, &self.done]
            .iter()
            .all(|a| a.len() >= kp));
        assert!(self.origin.len() >= kp && kp >= 1);
        for i in 0..kp {
            let last = i + 1 >= k;
            let half = self.tau[i];
            let f = 1.0 + self.psi[i] + self.phi[i];
            // origin: the left pole if the root is left of the midpoint (or the last root),
            // else the right one; the offset `(d_i - org) + half` is `half` at the left pole
            let right = !last & !(f > 0.0);
            self.origin[i] = i + usize::from(right);
            let next = self.dk[(i + 1).min(kp - 1)];
            let org = if right { next } else { self.dk[i] };
            self.org[i] = org;
            self.lo_pole[i] = self.dk[i] - org;
            if last {
                self.hi_pole[i] = 4.0 * znorm2 + 1.0;
                self.lo[i] = 0.0;
                // the root may sit at the bound itself (one pole: lambda = d + z^2): the bracket
                // is open, so it reaches a little beyond
                self.hi[i] = znorm2 * (1.0 + 16.0 * f64::EPSILON);
                self.tau[i] = half;
            } else {
                self.hi_pole[i] = next - org;
                self.lo[i] = self.lo_pole[i];
                self.hi[i] = self.hi_pole[i];
                self.tau[i] = self.lo_pole[i] + half;
            }
            self.done[i] = if i >= k { 1.0 } else { 0.0 };
        }
        self.iterate(k, simd, flops)
    }

    /// The sweeps from the first step on (after the midpoints' sums and the origins):
    /// returns `(flops, sweeps)` with `flops` those of the first sums.
    #[inline(always)]
    fn iterate(&mut self, k: usize, simd: bool, mut flops: u64) -> (u64, usize) {
        self.step(k, simd);
        flops += (30 * k) as u64;
        let mut sweeps = 1;
        while sweeps < MAX_SWEEPS && self.done[..k].contains(&0.0) {
            self.sums(k, simd);
            self.step(k, simd);
            flops += (7 * k * k + 30 * k) as u64;
            sweeps += 1;
        }
        (flops, sweeps)
    }

    /// The sums at every unfinished root's iterate (chunks of finished roots are skipped):
    /// `psi_i = sum_{j <= i} zz_j / (dk_j - lambda_i)`, `phi_i` over `j > i`, and their
    /// derivatives (each term once more divided by `dk_j - lambda_i`), with
    /// `dk_j - lambda_i = (dk_j - org_i) - tau_i`.
    #[inline(always)]
    fn sums(&mut self, k: usize, simd: bool) {
        #[cfg(target_arch = "x86_64")]
        {
            if simd {
                // SAFETY: `simd` is only passed when the CPU supports AVX2 and FMA
                unsafe { avx2::sums(self, k) };
                return;
            }
        }
        let _ = simd;
        self.sums_portable(k);
    }

    /// [`SecularRoots::sums`] in portable code.
    #[inline(always)]
    fn sums_portable(&mut self, k: usize) {
        let kp = k.div_ceil(LANES) * LANES;
        let (dk, zz) = (&self.dk[..k], &self.zz[..k]);
        for at in (0..kp).step_by(LANES) {
            if self.done[at..at + LANES].iter().all(|&d| d != 0.0) {
                continue;
            }
            let (o4, t4) = (lanes(&self.org[at..]), lanes(&self.tau[at..]));
            let (mut ps, mut dps) = ([0.0; LANES], [0.0; LANES]);
            let (mut ph, mut dph) = ([0.0; LANES], [0.0; LANES]);
            for (jx, (&dj, &zj)) in dk.iter().zip(zz).enumerate() {
                for l in 0..LANES {
                    let r = 1.0 / ((dj - o4[l]) - t4[l]);
                    let term = zj * r;
                    let dterm = term * r;
                    // pole jx is left of root at + l when jx <= at + l
                    let left = jx <= at + l;
                    ps[l] += if left { term } else { 0.0 };
                    dps[l] += if left { dterm } else { 0.0 };
                    ph[l] += if left { 0.0 } else { term };
                    dph[l] += if left { 0.0 } else { dterm };
                }
            }
            self.psi[at..at + LANES].copy_from_slice(&ps);
            self.dpsi[at..at + LANES].copy_from_slice(&dps);
            self.phi[at..at + LANES].copy_from_slice(&ph);
            self.dphi[at..at + LANES].copy_from_slice(&dph);
        }
    }

    /// One safeguarded step of every unfinished root from the sums at its iterate:
    /// converged if `|f| <= 8 k eps (1 + |psi| + |phi|)` (the rounding of `f`'s evaluation);
    /// else the bracket shrinks to the iterate on the side of `f`'s sign, and the new
    /// iterate is the rational model's root if it is inside the bracket, the bracket's
    /// midpoint otherwise. A root whose bracket has collapsed to rounding, or whose model
    /// step was below [`CONVERGED_STEP`] of its offset, is finished too.
    #[inline(always)]
    fn step(&mut self, k: usize, simd: bool) {
        #[cfg(target_arch = "x86_64")]
        {
            if simd {
                // SAFETY: `simd` is only passed when the CPU supports AVX2 and FMA
                unsafe { avx2::step(self, k) };
                return;
            }
        }
        let _ = simd;
        self.step_portable(k);
    }

    /// [`SecularRoots::step`] in portable code.
    #[inline(always)]
    fn step_portable(&mut self, k: usize) {
        let kp = k.div_ceil(LANES) * LANES;
        let tol = 8.0 * (k as f64) * f64::EPSILON;
        for i in 0..kp {
            if self.done[i] != 0.0 {
                continue;
            }
            let (psi, dpsi, phi, dphi, tau) = (
                self.psi[i],
                self.dpsi[i],
                self.phi[i],
                self.dphi[i],
                self.tau[i],
            );
            let f = 1.0 + psi + phi;
            if f.abs() <= tol * (1.0 + psi.abs() + phi.abs()) {
                self.done[i] = 1.0;
                continue;
            }
            let (lo, hi) = if f < 0.0 {
                (tau, self.hi[i])
            } else {
                (self.lo[i], tau)
            };
            self.lo[i] = lo;
            self.hi[i] = hi;
            // psi ~ a1 + b1 / (p - x), phi ~ a2 + b2 / (q - x), p and q the poles around
            let (pp, qq) = (self.lo_pole[i] - tau, self.hi_pole[i] - tau);
            let b1 = dpsi * pp * pp;
            let a1 = psi - dpsi * pp;
            let b2 = dphi * qq * qq;
            let a2 = phi - dphi * qq;
            let c = 1.0 + a1 + a2;
            // c (pp - h)(qq - h) + b1 (qq - h) + b2 (pp - h) = 0 for the step h
            let qb = -(c * (pp + qq) + b1 + b2);
            let qc = c * pp * qq + b1 * qq + b2 * pp;
            let next = tau + quadratic_root_between(c, qb, qc, pp, qq);
            let model = next > lo && next < hi;
            self.tau[i] = if model { next } else { 0.5 * (lo + hi) };
            let converging = model && (next - tau).abs() <= CONVERGED_STEP * next.abs();
            if converging || hi - lo <= 4.0 * f64::EPSILON * lo.abs().max(hi.abs()) {
                self.done[i] = 1.0;
            }
        }
    }
}

/// The root of `a h^2 + b h + c = 0` strictly between `lo` and `hi` (the poles relative to
/// the iterate), or NaN if there is none. Uses the cancellation-free pair
/// `q = -(b + sign(b) sqrt(disc)) / 2`, roots `q / a` and `c / q`.
#[inline(always)]
fn quadratic_root_between(a: f64, b: f64, c: f64, lo: f64, hi: f64) -> f64 {
    let disc = b * b - 4.0 * a * c;
    if disc.is_nan() || disc < 0.0 {
        return f64::NAN;
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let r1 = q / a;
    let r2 = c / q;
    if r2 > lo && r2 < hi {
        r2
    } else if r1 > lo && r1 < hi {
        r1
    } else {
        f64::NAN
    }
}

/// The two kernels in AVX2 intrinsics, four roots per register: the portable loops'
/// arithmetic, operation for operation (no fused multiply-adds), with selects for the
/// branches.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{SecularRoots, LANES};
    use crate::linalg::simd::{load_unchecked, store_unchecked};
    use std::arch::x86_64::*;

    /// The lane indices `at..at + 4` as numbers.
    #[inline(always)]
    unsafe fn indices(at: usize) -> __m256d {
        let a = at as f64;
        _mm256_set_pd(a + 3.0, a + 2.0, a + 1.0, a)
    }

    /// The first iterates of [`SecularRoots::solve`]: each root's interval midpoint in
    /// coordinates at its left pole (the portable loop's arithmetic, a chunk at a time).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn midpoints(s: &mut SecularRoots, k: usize, znorm2: f64) {
        let kp = k.div_ceil(LANES) * LANES;
        assert!(
            s.dk.len() >= kp + LANES && [&s.org, &s.tau, &s.done].iter().all(|a| a.len() >= kp)
        );
        let (half, tail) = (_mm256_set1_pd(0.5), _mm256_set1_pd(0.5 * znorm2));
        let inner_end = _mm256_set1_pd((k as f64) - 1.0);
        for at in (0..kp).step_by(LANES) {
            // SAFETY (the block): AVX2 is the caller's contract; the indices are below the
            // lengths asserted above
            unsafe {
                let d0 = load_unchecked(&s.dk, at);
                let d1 = load_unchecked(&s.dk, at + 1);
                // i + 1 < k
                let inner = _mm256_cmp_pd::<_CMP_LT_OQ>(indices(at), inner_end);
                let mid = _mm256_mul_pd(half, _mm256_sub_pd(d1, d0));
                store_unchecked(&mut s.org, at, d0);
                store_unchecked(&mut s.tau, at, _mm256_blendv_pd(tail, mid, inner));
                store_unchecked(&mut s.done, at, _mm256_setzero_pd());
            }
        }
    }

    /// The origins, brackets and first offsets of [`SecularRoots::solve`] from the sums at
    /// the midpoints (the portable loop's arithmetic and selects, a chunk at a time).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn origins(s: &mut SecularRoots, k: usize, znorm2: f64) {
        let kp = k.div_ceil(LANES) * LANES;
        assert!(s.dk.len() >= kp + LANES && s.origin.len() >= kp);
        assert!(
            [&s.psi, &s.phi, &s.tau, &s.org, &s.lo_pole, &s.hi_pole, &s.lo, &s.hi, &s.done]
                .iter()
                .all(|a| a.len() >= kp)
        );
        let one = _mm256_set1_pd(1.0);
        let zero = _mm256_setzero_pd();
        let last_pole = _mm256_set1_pd(4.0 * znorm2 + 1.0);
        let last_hi = _mm256_set1_pd(znorm2 * (1.0 + 16.0 * f64::EPSILON));
        let (last_from, padding_from) =
            (_mm256_set1_pd((k as f64) - 1.0), _mm256_set1_pd(k as f64));
        for at in (0..kp).step_by(LANES) {
            // SAFETY (the block): AVX2 is the caller's contract; the indices are below the
            // lengths asserted above
            unsafe {
                let idx = indices(at);
                // i + 1 >= k
                let last = _mm256_cmp_pd::<_CMP_GE_OQ>(idx, last_from);
                let half = load_unchecked(&s.tau, at);
                let f = _mm256_add_pd(
                    _mm256_add_pd(one, load_unchecked(&s.psi, at)),
                    load_unchecked(&s.phi, at),
                );
                // !last & !(f > 0)
                let right = _mm256_andnot_pd(last, _mm256_cmp_pd::<_CMP_NGT_UQ>(f, zero));
                let bits = _mm256_movemask_pd(right);
                for l in 0..LANES {
                    *s.origin.get_unchecked_mut(at + l) = at + l + ((bits >> l) & 1) as usize;
                }
                let d0 = load_unchecked(&s.dk, at);
                let next = load_unchecked(&s.dk, at + 1);
                let org = _mm256_blendv_pd(d0, next, right);
                let lo_pole = _mm256_sub_pd(d0, org);
                let hi_pole = _mm256_sub_pd(next, org);
                store_unchecked(&mut s.org, at, org);
                store_unchecked(&mut s.lo_pole, at, lo_pole);
                store_unchecked(
                    &mut s.hi_pole,
                    at,
                    _mm256_blendv_pd(hi_pole, last_pole, last),
                );
                store_unchecked(&mut s.lo, at, _mm256_blendv_pd(lo_pole, zero, last));
                store_unchecked(&mut s.hi, at, _mm256_blendv_pd(hi_pole, last_hi, last));
                let tau = _mm256_blendv_pd(_mm256_add_pd(lo_pole, half), half, last);
                store_unchecked(&mut s.tau, at, tau);
                let padding = _mm256_cmp_pd::<_CMP_GE_OQ>(idx, padding_from);
                store_unchecked(&mut s.done, at, _mm256_and_pd(padding, one));
            }
        }
    }

    /// [`SecularRoots::sums`].
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sums(s: &mut SecularRoots, k: usize) {
        let kp = k.div_ceil(LANES) * LANES;
        // every load and store below is at `at < kp` (chunks) of these arrays
        assert!([&s.org, &s.tau, &s.psi, &s.dpsi, &s.phi, &s.dphi, &s.done]
            .iter()
            .all(|a| a.len() >= kp));
        assert!(s.dk.len() >= k && s.zz.len() >= k);
        let one = _mm256_set1_pd(1.0);
        let zero = _mm256_setzero_pd();
        for at in (0..kp).step_by(LANES) {
            unsafe {
                let pending = _mm256_cmp_pd::<_CMP_EQ_OQ>(load_unchecked(&s.done, at), zero);
                if _mm256_movemask_pd(pending) == 0 {
                    continue;
                }
                let (o, t, idx) = (
                    load_unchecked(&s.org, at),
                    load_unchecked(&s.tau, at),
                    indices(at),
                );
                let (mut ps, mut dps) = (_mm256_setzero_pd(), _mm256_setzero_pd());
                let (mut ph, mut dph) = (_mm256_setzero_pd(), _mm256_setzero_pd());
                let term_at = |jx: usize| {
                    let dj = _mm256_set1_pd(*s.dk.get_unchecked(jx));
                    let zj = _mm256_set1_pd(*s.zz.get_unchecked(jx));
                    let r = _mm256_div_pd(one, _mm256_sub_pd(_mm256_sub_pd(dj, o), t));
                    let term = _mm256_mul_pd(zj, r);
                    (term, _mm256_mul_pd(term, r))
                };
                // poles 0..at are left of every root of the chunk, at + 4..k right of every
                // one, and at..at + 4 split by lane (jx <= index: left)
                let mixed_end = (at + LANES).min(k);
                for jx in 0..at.min(k) {
                    let (term, dterm) = term_at(jx);
                    ps = _mm256_add_pd(ps, term);
                    dps = _mm256_add_pd(dps, dterm);
                }
                for jx in at..mixed_end {
                    let (term, dterm) = term_at(jx);
                    let left = _mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_set1_pd(jx as f64), idx);
                    ps = _mm256_add_pd(ps, _mm256_and_pd(left, term));
                    dps = _mm256_add_pd(dps, _mm256_and_pd(left, dterm));
                    ph = _mm256_add_pd(ph, _mm256_andnot_pd(left, term));
                    dph = _mm256_add_pd(dph, _mm256_andnot_pd(left, dterm));
                }
                for jx in mixed_end..k {
                    let (term, dterm) = term_at(jx);
                    ph = _mm256_add_pd(ph, term);
                    dph = _mm256_add_pd(dph, dterm);
                }
                store_unchecked(&mut s.psi, at, ps);
                store_unchecked(&mut s.dpsi, at, dps);
                store_unchecked(&mut s.phi, at, ph);
                store_unchecked(&mut s.dphi, at, dph);
            }
        }
    }

    /// [`SecularRoots::step`].
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn step(s: &mut SecularRoots, k: usize) {
        let kp = k.div_ceil(LANES) * LANES;
        // every load and store below is at `at < kp` (chunks) of these arrays
        assert!([
            &s.psi, &s.dpsi, &s.phi, &s.dphi, &s.tau, &s.lo, &s.hi, &s.lo_pole, &s.hi_pole, &s.done
        ]
        .iter()
        .all(|a| a.len() >= kp));
        let one = _mm256_set1_pd(1.0);
        let zero = _mm256_setzero_pd();
        let half = _mm256_set1_pd(0.5);
        let four = _mm256_set1_pd(4.0);
        let sign = _mm256_set1_pd(-0.0);
        let nan = _mm256_set1_pd(f64::NAN);
        let tol = _mm256_set1_pd(8.0 * (k as f64) * f64::EPSILON);
        let collapse = _mm256_set1_pd(4.0 * f64::EPSILON);
        let converged_step = _mm256_set1_pd(super::CONVERGED_STEP);
        let abs = |x: __m256d| _mm256_andnot_pd(sign, x);
        for at in (0..kp).step_by(LANES) {
            unsafe {
                let done = _mm256_cmp_pd::<_CMP_NEQ_OQ>(load_unchecked(&s.done, at), zero);
                // a chunk of finished roots is left as it is (as every lane of it would be)
                if _mm256_movemask_pd(done) == 0b1111 {
                    continue;
                }
                let (psi, dpsi) = (load_unchecked(&s.psi, at), load_unchecked(&s.dpsi, at));
                let (phi, dphi) = (load_unchecked(&s.phi, at), load_unchecked(&s.dphi, at));
                let tau = load_unchecked(&s.tau, at);
                let f = _mm256_add_pd(_mm256_add_pd(one, psi), phi);
                let bound =
                    _mm256_mul_pd(tol, _mm256_add_pd(_mm256_add_pd(one, abs(psi)), abs(phi)));
                let conv = _mm256_cmp_pd::<_CMP_LE_OQ>(abs(f), bound);
                let active = _mm256_andnot_pd(
                    _mm256_or_pd(done, conv),
                    _mm256_castsi256_pd(_mm256_set1_epi64x(-1)),
                );
                let neg = _mm256_cmp_pd::<_CMP_LT_OQ>(f, zero);
                let lo =
                    _mm256_blendv_pd(load_unchecked(&s.lo, at), tau, _mm256_and_pd(active, neg));
                let hi = _mm256_blendv_pd(
                    load_unchecked(&s.hi, at),
                    tau,
                    _mm256_andnot_pd(neg, active),
                );
                store_unchecked(&mut s.lo, at, lo);
                store_unchecked(&mut s.hi, at, hi);
                let pp = _mm256_sub_pd(load_unchecked(&s.lo_pole, at), tau);
                let qq = _mm256_sub_pd(load_unchecked(&s.hi_pole, at), tau);
                let b1 = _mm256_mul_pd(_mm256_mul_pd(dpsi, pp), pp);
                let a1 = _mm256_sub_pd(psi, _mm256_mul_pd(dpsi, pp));
                let b2 = _mm256_mul_pd(_mm256_mul_pd(dphi, qq), qq);
                let a2 = _mm256_sub_pd(phi, _mm256_mul_pd(dphi, qq));
                let c = _mm256_add_pd(_mm256_add_pd(one, a1), a2);
                let qb = _mm256_xor_pd(
                    sign,
                    _mm256_add_pd(
                        _mm256_add_pd(_mm256_mul_pd(c, _mm256_add_pd(pp, qq)), b1),
                        b2,
                    ),
                );
                let qc = _mm256_add_pd(
                    _mm256_add_pd(
                        _mm256_mul_pd(_mm256_mul_pd(c, pp), qq),
                        _mm256_mul_pd(b1, qq),
                    ),
                    _mm256_mul_pd(b2, pp),
                );
                let disc = _mm256_sub_pd(
                    _mm256_mul_pd(qb, qb),
                    _mm256_mul_pd(_mm256_mul_pd(four, c), qc),
                );
                let real = _mm256_cmp_pd::<_CMP_GE_OQ>(disc, zero);
                let root = _mm256_sqrt_pd(_mm256_max_pd(disc, zero));
                let signed = _mm256_or_pd(_mm256_and_pd(sign, qb), _mm256_andnot_pd(sign, root));
                let qv = _mm256_mul_pd(_mm256_xor_pd(sign, half), _mm256_add_pd(qb, signed));
                let r1 = _mm256_div_pd(qv, c);
                let r2 = _mm256_div_pd(qc, qv);
                let inside = |r: __m256d| {
                    _mm256_and_pd(
                        _mm256_cmp_pd::<_CMP_GT_OQ>(r, pp),
                        _mm256_cmp_pd::<_CMP_LT_OQ>(r, qq),
                    )
                };
                let (in1, in2) = (inside(r1), inside(r2));
                let h = _mm256_blendv_pd(_mm256_blendv_pd(nan, r1, in1), r2, in2);
                let h = _mm256_blendv_pd(nan, h, real);
                let next = _mm256_add_pd(tau, h);
                let ok = _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(next, lo),
                    _mm256_cmp_pd::<_CMP_LT_OQ>(next, hi),
                );
                let mid = _mm256_mul_pd(half, _mm256_add_pd(lo, hi));
                let tau_new = _mm256_blendv_pd(tau, _mm256_blendv_pd(mid, next, ok), active);
                store_unchecked(&mut s.tau, at, tau_new);
                let width = _mm256_sub_pd(hi, lo);
                let scale = _mm256_mul_pd(collapse, _mm256_max_pd(abs(lo), abs(hi)));
                let collapsed = _mm256_and_pd(active, _mm256_cmp_pd::<_CMP_LE_OQ>(width, scale));
                let small = _mm256_cmp_pd::<_CMP_LE_OQ>(
                    abs(_mm256_sub_pd(next, tau)),
                    _mm256_mul_pd(converged_step, abs(next)),
                );
                let collapsed =
                    _mm256_or_pd(collapsed, _mm256_and_pd(_mm256_and_pd(active, ok), small));
                let finished = _mm256_or_pd(_mm256_or_pd(done, conv), collapsed);
                store_unchecked(&mut s.done, at, _mm256_and_pd(finished, one));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f` at each computed root is zero to rounding, each root is in its interval, and
    /// every root is found in a handful of sweeps.
    #[test]
    fn roots_are_in_their_intervals_and_zero_f() {
        let mut rng = crate::random::SplitMix64::new(17);
        let mut next = || rng.uniform();
        let kernels: &[bool] = if crate::linalg::simd_available() {
            &[false, true]
        } else {
            &[false]
        };
        for k in 1..=15 {
            for (scale, &simd) in [1e-8, 1.0, 1e6]
                .into_iter()
                .flat_map(|s| kernels.iter().map(move |k| (s, k)))
            {
                let mut s = SecularRoots::new(k);
                let mut d = 0.0;
                for i in 0..k {
                    d += next() * scale + 1e-3 * scale;
                    s.dk[i] = d;
                    let z = (next() + 0.01) * scale.sqrt();
                    s.zz[i] = z * z;
                }
                let znorm2: f64 = s.zz[..k].iter().sum();
                let (_, sweeps) = s.solve(k, znorm2, simd);
                assert!(
                    sweeps <= 12,
                    "k = {k}, scale {scale}, simd {simd}: {sweeps} sweeps"
                );
                for i in 0..k {
                    let lambda = s.org[i] + s.tau[i];
                    // the last interval's closed end is the root itself for k = 1
                    // (`lambda = d + z^2`), met to rounding
                    let upper = if i + 1 < k {
                        s.dk[i + 1]
                    } else {
                        (s.dk[k - 1] + znorm2) * (1.0 + 2.0 * f64::EPSILON)
                    };
                    assert!(lambda > s.dk[i] && lambda <= upper, "root {i} outside");
                    let (mut f, mut size) = (1.0, 1.0);
                    for j in 0..k {
                        let t = s.zz[j] / ((s.dk[j] - s.org[i]) - s.tau[i]);
                        f += t;
                        size += t.abs();
                    }
                    assert!(f.abs() <= 1e-12 * size, "k = {k}, root {i}: f = {f:e}");
                }
            }
        }
    }

    /// The AVX2 kernels (the first sweep's midpoints and origins included) give the portable
    /// code's roots bit for bit, in the same number of sweeps, over pole counts that leave
    /// 0-3 padding lanes and spectra that send roots to either origin.
    #[test]
    fn avx2_kernels_give_the_portable_bits() {
        if !crate::linalg::simd_available() {
            return;
        }
        let mut rng = crate::random::SplitMix64::new(29);
        for k in 1..=17 {
            for scale in [1e-6, 1.0, 1e4] {
                let mut d = 0.0;
                let (mut dk, mut zz) = (vec![0.0; k], vec![0.0; k]);
                for i in 0..k {
                    d += (rng.uniform() + 1e-3) * scale;
                    dk[i] = d;
                    let z = (rng.uniform() + 0.01) * scale.sqrt();
                    zz[i] = z * z;
                }
                let znorm2: f64 = zz.iter().sum();
                let mut runs = Vec::new();
                for simd in [false, true] {
                    let mut s = SecularRoots::new(k);
                    s.dk[..k].copy_from_slice(&dk);
                    s.zz[..k].copy_from_slice(&zz);
                    let (_, sweeps) = s.solve(k, znorm2, simd);
                    runs.push((
                        s.org[..k].to_vec(),
                        s.tau[..k].to_vec(),
                        s.origin[..k].to_vec(),
                        sweeps,
                    ));
                }
                assert_eq!(runs[0], runs[1], "k = {k}, scale {scale}");
            }
        }
    }
}
