//! Small dense linear algebra on preallocated buffers: every `compute`/`solve` here is
//! allocation-free once its workspace is built, so the IK hot loop allocates nothing.
//!
//! Operation counts follow one convention throughout dexhand: one `+`, `-`, `x`, `/` or
//! `sqrt` is one flop (comparisons, `abs` and copies are free).

pub mod cholesky;
pub mod gram_svd;
pub mod orthonormal_complement;
mod secular;
#[cfg(target_arch = "x86_64")]
pub(crate) mod simd;
pub mod smallest_singular;
pub mod svd_estimate;
pub mod symmetric_eigen;
pub mod tree_gram_eigen;

pub use cholesky::Cholesky;
pub use gram_svd::{GramSvd, WideRows};
pub use orthonormal_complement::OrthonormalComplement;
pub use smallest_singular::{GramSide, SmallestSingular};
pub use svd_estimate::{SvdEstimate, SvdEstimateSettings};
pub use symmetric_eigen::SymmetricEigen;
pub use tree_gram_eigen::TreeGramEigen;

/// Whether this CPU runs the AVX2 + FMA kernels (and the POPCNT/BMI1 bit counts beside
/// them; x86-64 only; detected at run time, so one binary runs everywhere).
pub(crate) fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
            && std::arch::is_x86_feature_detected!("popcnt")
            && std::arch::is_x86_feature_detected!("bmi1")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Lanes per chunk of the padded column loops (one AVX2 register of `f64`).
pub(crate) const LANES: usize = 4;

/// Whether every entry of `x` is finite, branch-free over whole [`LANES`]-chunks (so it
/// vectorizes, unlike an early-exit scan): `x * 0` is zero for a finite `x` and NaN for an
/// infinite or NaN one, and a NaN survives the sums.
#[inline(always)]
pub(crate) fn all_finite(x: &[f64]) -> bool {
    let mut acc = [0.0; LANES];
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for x4 in chunks {
        for t in 0..LANES {
            acc[t] += x4[t] * 0.0;
        }
    }
    acc.iter().all(|a| *a == 0.0) && rest.iter().all(|v| v.is_finite())
}

/// `dst.copy_from_slice(src)` for the short copies of the kernels (a few to a few dozen
/// values): fixed-size moves of whole [`LANES`]-chunks and of the rest, where
/// `copy_from_slice` of a length known only at run time calls `memcpy`.
#[inline(always)]
pub(crate) fn copy_short(dst: &mut [f64], src: &[f64]) {
    assert_eq!(dst.len(), src.len(), "copy_short: equal lengths");
    let mut d = dst.chunks_exact_mut(LANES);
    let mut s = src.chunks_exact(LANES);
    for (d4, s4) in (&mut d).zip(&mut s) {
        d4.copy_from_slice(&lanes(s4));
    }
    let (d, s) = (d.into_remainder(), s.remainder());
    match d.len() {
        1 => d.copy_from_slice(&[s[0]]),
        2 => d.copy_from_slice(&[s[0], s[1]]),
        3 => d.copy_from_slice(&[s[0], s[1], s[2]]),
        _ => {}
    }
}

/// A [`LANES`]-chunk as an array (loaded at once, so that the compiler may use one vector
/// load; the chunk iterators guarantee the length).
#[inline(always)]
pub(crate) fn lanes(x: &[f64]) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    out.copy_from_slice(&x[..LANES]);
    out
}

/// A numerical failure of a decomposition (only for invalid input: NaN/inf, or a matrix that
/// is not positive definite where one is required).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LinalgError {
    /// Cholesky met a non-positive pivot.
    #[error("matrix is not positive definite (pivot {pivot} = {value:e})")]
    NotPositiveDefinite {
        /// Pivot index.
        pivot: usize,
        /// Its value.
        value: f64,
    },
    /// The iteration did not converge (NaN or infinite entries).
    #[error("eigenvalue iteration did not converge (non-finite input?)")]
    NotConverged,
    /// A singular value exceeds the `f64` range (of a matrix with entries near it).
    #[error("singular value {index} (from the smallest) exceeds the f64 range")]
    Overflow {
        /// Its place among the estimated values, 0 for the smallest.
        index: usize,
    },
    /// Sizes do not match the workspace.
    #[error("dimension mismatch: expected {expected:?}, got {got:?}")]
    Dimension {
        /// Expected shape.
        expected: (usize, usize),
        /// Given shape.
        got: (usize, usize),
    },
}

/// `out = a a^T` (full symmetric `m x m`) for `a` (`m x n`). Returns the flops done (2 per
/// multiply-add actually performed).
///
/// When `m` is a multiple of 3 the rows are taken as 3-row blocks (one per fingertip, as in
/// every task Jacobian): each column adds `c_a c_b^T` only for the pairs of blocks where it is
/// non-zero, so the whole-hand Jacobian's finger columns (one block each) cost one 3 x 3
/// product and only the wrist columns couple blocks.
pub fn gram_rows(a: &nalgebra::DMatrix<f64>, out: &mut nalgebra::DMatrix<f64>) -> u64 {
    let (m, n) = a.shape();
    debug_assert_eq!(out.shape(), (m, m));
    let src = a.as_slice();
    let dst = out.as_mut_slice();
    dst.fill(0.0);
    let mut flops = 0u64;
    if m % 3 == 0 && m / 3 <= 64 {
        let mut blocks = [0usize; 64];
        for j in 0..n {
            let col = &src[j * m..(j + 1) * m];
            // the non-zero 3-row blocks of this column
            let mut count = 0;
            for (b, blk) in col.chunks_exact(3).enumerate() {
                // branch-free "any entry != 0.0" (the shift drops the sign: -0.0 is zero)
                let bits = blk[0].to_bits() | blk[1].to_bits() | blk[2].to_bits();
                if bits << 1 != 0 {
                    blocks[count] = b;
                    count += 1;
                }
            }
            for x in 0..count {
                let bx = blocks[x];
                let cx = [col[3 * bx], col[3 * bx + 1], col[3 * bx + 2]];
                for &by in &blocks[x..count] {
                    let cy = [col[3 * by], col[3 * by + 1], col[3 * by + 2]];
                    // lower block (by >= bx): rows of by, columns of bx
                    for (k, ck) in cx.iter().enumerate() {
                        let o = &mut dst[(3 * bx + k) * m + 3 * by..(3 * bx + k) * m + 3 * by + 3];
                        o[0] += cy[0] * ck;
                        o[1] += cy[1] * ck;
                        o[2] += cy[2] * ck;
                    }
                }
                flops += (18 * (count - x)) as u64;
            }
        }
    } else {
        for j in 0..n {
            let col = &src[j * m..(j + 1) * m];
            for k in 0..m {
                let akj = col[k];
                if akj == 0.0 {
                    continue;
                }
                let out_col = &mut dst[k * m + k..(k + 1) * m];
                for (o, c) in out_col.iter_mut().zip(&col[k..]) {
                    *o += c * akj;
                }
                flops += 2 * (m - k) as u64;
            }
        }
    }
    // mirror the lower triangle into the upper one
    for k in 0..m {
        for i in k + 1..m {
            dst[i * m + k] = dst[k * m + i];
        }
    }
    flops
}

/// `out = a^T a` (full symmetric `n x n`) for `a` (`m x n`). Returns the flops done (2 per
/// multiply-add actually performed).
///
/// Each column's non-zero 3-row chunks are found once (a bit mask; any `m`, the last chunk
/// may be short), and each pair of columns is summed over the chunks where both are
/// non-zero only: on a whole-hand Jacobian two columns of different fingers share no chunk
/// and cost nothing, and the product is a few hundred multiply-adds instead of `m n^2 / 2`.
pub fn gram_columns(a: &nalgebra::DMatrix<f64>, out: &mut nalgebra::DMatrix<f64>) -> u64 {
    let (m, n) = a.shape();
    debug_assert_eq!(out.shape(), (n, n));
    let src = a.as_slice();
    let dst = out.as_mut_slice();
    let chunks = m.div_ceil(3);
    let mut flops = 0u64;
    if chunks <= 64 && n <= 64 {
        let mut masks = [0u64; 64];
        for (j, mask) in masks.iter_mut().enumerate().take(n) {
            for (c, blk) in src[j * m..(j + 1) * m].chunks(3).enumerate() {
                // branch-free "any entry != 0.0" (the shift drops the sign: -0.0 is zero)
                let bits = blk.iter().fold(0u64, |b, x| b | x.to_bits());
                *mask |= u64::from(bits << 1 != 0) << c;
            }
        }
        for i in 0..n {
            let ci = &src[i * m..(i + 1) * m];
            for j in i..n {
                let cj = &src[j * m..(j + 1) * m];
                let mut common = masks[i] & masks[j];
                let mut sum = 0.0;
                while common != 0 {
                    let c = common.trailing_zeros() as usize;
                    common &= common - 1;
                    let (lo, hi) = (3 * c, (3 * c + 3).min(m));
                    for r in lo..hi {
                        sum += ci[r] * cj[r];
                    }
                    flops += 2 * (hi - lo) as u64;
                }
                dst[j * n + i] = sum;
                dst[i * n + j] = sum;
            }
        }
    } else {
        for i in 0..n {
            for j in i..n {
                let sum: f64 = src[i * m..(i + 1) * m]
                    .iter()
                    .zip(&src[j * m..(j + 1) * m])
                    .map(|(x, y)| x * y)
                    .sum();
                dst[j * n + i] = sum;
                dst[i * n + j] = sum;
            }
        }
        flops += (m * n * (n + 1)) as u64;
    }
    flops
}

/// `out = a^T x` for `a` (`m x n`), `x` (`m`), `out` (`n`). Returns flops.
pub fn mul_transpose(a: &nalgebra::DMatrix<f64>, x: &[f64], out: &mut [f64]) -> u64 {
    let (m, n) = a.shape();
    let src = a.as_slice();
    for j in 0..n {
        let col = &src[j * m..(j + 1) * m];
        out[j] = col.iter().zip(x).map(|(a, b)| a * b).sum();
    }
    (2 * m * n) as u64
}

/// `out = a x` for `a` (`m x n`), `x` (`n`), `out` (`m`). Returns flops.
pub fn mul(a: &nalgebra::DMatrix<f64>, x: &[f64], out: &mut [f64]) -> u64 {
    let (m, n) = a.shape();
    let src = a.as_slice();
    out[..m].fill(0.0);
    for j in 0..n {
        let xj = x[j];
        if xj == 0.0 {
            continue;
        }
        for (o, v) in out[..m].iter_mut().zip(&src[j * m..(j + 1) * m]) {
            *o += v * xj;
        }
    }
    (2 * m * n) as u64
}

/// `max_i |x_i|`.
pub fn norm_inf(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |a, v| a.max(v.abs()))
}

/// Scales `x` so that `max |x_i| <= limit` (Buss & Kim's `ClampMaxAbs`); returns the scale.
pub fn clamp_max_abs(x: &mut [f64], limit: f64) -> f64 {
    let m = norm_inf(x);
    if m > limit && m > 0.0 {
        let s = limit / m;
        x.iter_mut().for_each(|v| *v *= s);
        s
    } else {
        1.0
    }
}

/// Helpers shared by the unit tests.
#[cfg(test)]
pub(crate) mod testing {
    use crate::random::SplitMix64;

    /// A uniform number in `[-0.5, 0.5)` from the [`SplitMix64`] whose state is `*state`
    /// (advanced). Deprecated name, kept for callers not yet on
    /// `SplitMix64::uniform_in(-0.5, 0.5)`.
    pub(crate) fn lcg(state: &mut u64) -> f64 {
        let mut rng = SplitMix64(*state);
        let x = rng.uniform_in(-0.5, 0.5);
        *state = rng.0;
        x
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn all_finite_finds_every_non_finite_entry() {
        for len in 0..11 {
            let x: Vec<f64> = (0..len).map(|i| i as f64 * 1e300 - 3.0).collect();
            assert!(super::all_finite(&x));
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for at in 0..len {
                    let mut y = x.clone();
                    y[at] = bad;
                    assert!(!super::all_finite(&y), "len {len}, {bad} at {at}");
                }
            }
        }
    }

    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn gram_rows_equals_the_dense_product() {
        let mut rng = crate::random::SplitMix64::new(3);
        for (m, n) in [
            (15, 24),
            (6, 11),
            (7, 5),
            (3, 3),
            (24, 24),
            (200, 3),
            (4, 70),
        ] {
            let mut a = DMatrix::from_fn(m, n, |_, _| rng.uniform_in(-0.5, 0.5));
            // block sparsity like a hand Jacobian: zero some 3-row blocks of some columns
            for j in 0..n {
                for r in 0..m {
                    if (r / 3 + j) % 3 == 1 {
                        a[(r, j)] = 0.0;
                    }
                }
            }
            let mut out = DMatrix::zeros(m, m);
            gram_rows(&a, &mut out);
            assert!((out - &a * a.transpose()).norm() < 1e-14, "{m}x{n}");
            let mut out = DMatrix::from_element(n, n, f64::NAN);
            gram_columns(&a, &mut out);
            assert!((out - a.transpose() * &a).norm() < 1e-14, "columns {m}x{n}");
        }
    }
}
