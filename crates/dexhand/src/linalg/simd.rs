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

/// The non-zero entries of `col` (at most 64) as a bit mask, four per compare (NaN counts,
/// `-0.0` does not); a partial last chunk is read as the four entries that end the column
/// (when there are four), its bits shifted into place.
///
/// # Safety
/// As [`load`].
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn nonzero_mask(col: &[f64]) -> u64 {
    debug_assert!(col.len() <= 64);
    let zero = _mm256_setzero_pd();
    let n = col.len();
    let (mut mask, mut r) = (0u64, 0);
    while r + LANES <= n {
        // SAFETY: AVX support is the caller's contract
        let nz = unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(load(col, r), zero) };
        mask |= (_mm256_movemask_pd(nz) as u64) << r;
        r += LANES;
    }
    if r < n && n >= LANES {
        // the last four entries: rows n - 4..n, of which the top n - r are new
        // SAFETY: AVX support is the caller's contract
        let nz = unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(load(col, n - LANES), zero) };
        mask |= ((_mm256_movemask_pd(nz) as u64) >> (LANES - (n - r))) << r;
    } else {
        for (t, &x) in col.iter().enumerate().skip(r) {
            mask |= u64::from(x != 0.0) << t;
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::nonzero_mask;

    /// Whole and partial last chunks give the scalar test's bits: NaN counts, `-0.0` not.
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
            }
        }
    }
}
