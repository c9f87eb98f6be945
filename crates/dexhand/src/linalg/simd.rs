//! Four-lane loads and stores of `f64` slices for the AVX2 kernels (bounds-checked by the
//! slicing; the intrinsics themselves only see four valid elements).

use super::LANES;
use std::arch::x86_64::{__m256d, _mm256_loadu_pd, _mm256_storeu_pd};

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
