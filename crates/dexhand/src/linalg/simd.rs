//! Four-lane loads and stores of `f64` slices for the AVX2 kernels (bounds-checked by the
//! slicing; the intrinsics themselves only see four valid elements).

use super::LANES;
use std::arch::x86_64::*;

/// Four lanes of `x` from `at`.
///
/// # Safety
/// The CPU must support AVX (callers run inside `#[target_feature(enable = "avx2")]`).
#[inline(always)]
pub(crate) unsafe fn load(x: &[f64], at: usize) -> __m256d {
    let c = &x[at..at + LANES];
    // SAFETY: `c` has exactly four elements; AVX support is the caller's contract
    unsafe { _mm256_loadu_pd(c.as_ptr()) }
}

/// Stores four lanes into `x` from `at`.
///
/// # Safety
/// As [`load`].
#[inline(always)]
pub(crate) unsafe fn store(x: &mut [f64], at: usize, v: __m256d) {
    let c = &mut x[at..at + LANES];
    // SAFETY: `c` has exactly four elements; AVX support is the caller's contract
    unsafe { _mm256_storeu_pd(c.as_mut_ptr(), v) }
}

/// [`load`] without the bounds check.
///
/// # Safety
/// `at + LANES <= x.len()` (the kernels assert their arrays' lengths once, on entry) and the
/// CPU supports AVX.
#[inline(always)]
pub(crate) unsafe fn load_unchecked(x: &[f64], at: usize) -> __m256d {
    debug_assert!(at + LANES <= x.len());
    // SAFETY: the caller's contract
    unsafe { _mm256_loadu_pd(x.as_ptr().add(at)) }
}

/// [`store`] without the bounds check.
///
/// # Safety
/// As [`load_unchecked`].
#[inline(always)]
pub(crate) unsafe fn store_unchecked(x: &mut [f64], at: usize, v: __m256d) {
    debug_assert!(at + LANES <= x.len());
    // SAFETY: the caller's contract
    unsafe { _mm256_storeu_pd(x.as_mut_ptr().add(at), v) }
}

/// The lane sums of four vectors at once: lane `i` of the result is `(a_i0 + a_i1) + (a_i2 +
/// a_i3)` of `a[i]`, the order of a horizontal sum per vector, with the four done together.
///
/// # Safety
/// As [`load`].
#[inline(always)]
pub(crate) unsafe fn lane_sums4(a: &[__m256d; LANES]) -> __m256d {
    // SAFETY: AVX support is the caller's contract
    unsafe {
        // (a0 + a1, b0 + b1, a2 + a3, b2 + b3) and the same of c and d, then the halves
        let s01 = _mm256_add_pd(
            _mm256_unpacklo_pd(a[0], a[1]),
            _mm256_unpackhi_pd(a[0], a[1]),
        );
        let s23 = _mm256_add_pd(
            _mm256_unpacklo_pd(a[2], a[3]),
            _mm256_unpackhi_pd(a[2], a[3]),
        );
        _mm256_add_pd(
            _mm256_permute2f128_pd::<0x20>(s01, s23),
            _mm256_permute2f128_pd::<0x31>(s01, s23),
        )
    }
}

/// The non-zero entries of `col` (at most 64) as a bit mask, four per compare (NaN counts,
/// `-0.0` does not); a partial last chunk is read as the four entries that end the column
/// (when there are four), its bits shifted into place.
///
/// # Safety
/// As [`load`].
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn nonzero_mask(col: &[f64]) -> u64 {
    // SAFETY: the caller's contract
    unsafe { masks::<false>(col).0 }
}

/// [`nonzero_mask`], and whether every entry of `col` is finite (from the same loads:
/// `x * 0` is zero for a finite `x` and NaN otherwise, and the NaNs survive an OR).
///
/// # Safety
/// As [`load`].
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn nonzero_mask_finite(col: &[f64]) -> (u64, bool) {
    // SAFETY: the caller's contract
    unsafe { masks::<true>(col) }
}

/// [`nonzero_mask`] and, if `FINITE`, the finiteness of `col` (else `true`).
///
/// # Safety
/// As [`load`].
#[inline(always)]
unsafe fn masks<const FINITE: bool>(col: &[f64]) -> (u64, bool) {
    debug_assert!(col.len() <= 64);
    let zero = _mm256_setzero_pd();
    let n = col.len();
    let (mut mask, mut r) = (0u64, 0);
    // SAFETY (every block): AVX support is the caller's contract
    let mut bad = zero;
    let mut check = |x: __m256d| {
        if FINITE {
            bad = unsafe { _mm256_or_pd(bad, _mm256_mul_pd(x, zero)) };
        }
        x
    };
    while r + LANES <= n {
        let x = check(unsafe { load(col, r) });
        let nz = unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(x, zero) };
        mask |= (unsafe { _mm256_movemask_pd(nz) } as u64) << r;
        r += LANES;
    }
    let mut finite = true;
    if r < n && n >= LANES {
        // the last four entries: rows n - 4..n, of which the top n - r are new
        let x = check(unsafe { load(col, n - LANES) });
        let nz = unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(x, zero) };
        mask |= ((unsafe { _mm256_movemask_pd(nz) } as u64) >> (LANES - (n - r))) << r;
    } else {
        for (t, &x) in col.iter().enumerate().skip(r) {
            mask |= u64::from(x != 0.0) << t;
            finite &= x.is_finite();
        }
    }
    if FINITE {
        finite &= unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_UNORD_Q>(bad, bad)) } == 0;
    }
    (mask, finite)
}

#[cfg(test)]
mod tests {
    use super::{nonzero_mask, nonzero_mask_finite};

    /// Whole and partial last chunks give the scalar test's bits: NaN counts, `-0.0` not; the
    /// finiteness flag sees NaN and infinities anywhere, the overlapping last chunk included.
    #[test]
    fn nonzero_mask_equals_the_scalar_test() {
        if !crate::linalg::simd_available() {
            return;
        }
        let values = [0.0, -0.0, 1.0, f64::NAN, -2.5, 1e-300];
        for len in 0..=23 {
            for shift in 0..values.len() {
                let col: Vec<f64> = (0..len)
                    .map(|i| values[(i * 7 + shift) % values.len()])
                    .collect();
                let want = col
                    .iter()
                    .enumerate()
                    .fold(0u64, |m, (r, &x)| m | u64::from(x != 0.0) << r);
                // SAFETY: AVX2 is available (checked above)
                assert_eq!(unsafe { nonzero_mask(&col) }, want, "{col:?}");
                let finite = col.iter().all(|x| x.is_finite());
                // SAFETY: as above
                assert_eq!(unsafe { nonzero_mask_finite(&col) }, (want, finite));
                for bad in [f64::INFINITY, f64::NEG_INFINITY] {
                    let mut with = col.clone();
                    if let Some(x) = with.last_mut() {
                        *x = bad;
                        // SAFETY: as above
                        assert!(!unsafe { nonzero_mask_finite(&with) }.1, "{with:?}");
                    }
                }
            }
        }
    }
}
