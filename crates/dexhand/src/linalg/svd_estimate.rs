//! Algorithm 3 of the thesis: estimate the smallest `d` (or all) singular triples of a matrix
//! by repeated inverse iteration on its Gram matrix, each found value deflated to the top.
//!
//! Read as docs/DESIGN.md section 2 prescribes:
//! - `H_0 = J J^T + eps I` with a tiny `eps = 1e-13 tr(J J^T)` keeps the Cholesky factor
//!   defined when `J` is singular; `eps` is subtracted from each estimate.
//! - Each value `i` starts from a fixed dense vector with the earlier `u`'s projected out
//!   (`e_m` fails when it is an exact eigenvector, e.g. for zero rows); with `warm_start`, from
//!   the `u_i` of the previous call instead (along a trajectory).
//! - `k` inverse iterations per value (lines 4-8): `H u' = u` by Cholesky,
//!   `sigma^2 = 1 / ||u'||` (Eq. 3.77), `u = u' / ||u'||`.
//! - Deflation (line 9) `H += beta u u^T` with `beta >= ||J||_2^2` (here `beta = tr(J J^T)`),
//!   which moves the found value above `sigma_max^2`. The print's `beta >> ||J||` and
//!   `beta + sigma` mix units. Done as a rank-one update of the Cholesky factor, `O(m^2)`.
//! - `v = J^T u / sigma` (Eq. 3.78), which fixes the signs; `v` is never estimated apart.
//!
//! For a tall matrix (`m > n`) the same runs on `J^T J` and `u = J v / sigma` (Eq. 3.79).
//!
//! A matrix whose largest entry is far from 1 (beyond `2^±100`) runs scaled by the power of
//! two nearest that entry, and its values are scaled back: the inverse iterates have norms up
//! to `1 / eps`, whose squares leave the `f64` range otherwise (on `diag(1e100, 1)` they
//! square to 0, and the estimate was NaN). A power of two changes no bit of the arithmetic,
//! so the scaled run gives the values of an exact unscaled one. Either way the shift `eps`
//! bounds the resolution: a value below about `3e-7 sqrt(tr(J J^T))` comes out between 0
//! and that bound (the `1` of `diag(1e100, 1)` as 0).

use super::smallest_singular::ShiftedGram;
use super::LinalgError;
use crate::error::{check_range, InputError, Range};
use nalgebra::DMatrix;

/// Settings of [`SvdEstimate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SvdEstimateSettings {
    /// Inverse iterations per value (`k` of Alg. 3), `>= 1`. Default 3.
    pub iterations: usize,
    /// Start each value from the previous call's vector. Default `false`.
    pub warm_start: bool,
}

impl Default for SvdEstimateSettings {
    fn default() -> Self {
        Self {
            iterations: 3,
            warm_start: false,
        }
    }
}

impl SvdEstimateSettings {
    /// The largest `iterations` accepted: the inverse iteration converges linearly, so a few
    /// tens of iterations reach rounding level, and the cap bounds the work of a mistyped `k`.
    pub const MAX_ITERATIONS: usize = 1000;

    /// Checks that `iterations` is in `1..=MAX_ITERATIONS`.
    ///
    /// # Errors
    /// [`InputError::OutOfRange`] naming `iterations`.
    pub fn validate(&self) -> Result<(), InputError> {
        check_range(
            "iterations (k)",
            self.iterations as f64,
            Range::closed(1.0, Self::MAX_ITERATIONS as f64),
        )
        .map_err(InputError::from)
    }
}

/// Workspace and results of Alg. 3 for `m x n` matrices.
#[derive(Debug, Clone)]
pub struct SvdEstimate {
    /// Settings.
    pub settings: SvdEstimateSettings,
    /// `(count)`: estimated singular values, smallest first (`sigma[0]` estimates `sigma_min`).
    pub sigma: Vec<f64>,
    /// `(m x k)`: estimated left singular vectors (column `i` goes with `sigma[i]`).
    pub u: DMatrix<f64>,
    /// `(n x k)`: right singular vectors `J^T u_i / sigma_i`.
    pub v: DMatrix<f64>,
    count: usize,
    work: ShiftedGram,
    y: Vec<f64>,
    /// `(m x n)`: the matrix scaled into the range where the iterates stay finite.
    scaled: DMatrix<f64>,
}

impl SvdEstimate {
    /// A workspace for `m x n` matrices.
    pub fn new(m: usize, n: usize, settings: SvdEstimateSettings) -> Self {
        let k = m.min(n);
        Self {
            settings,
            sigma: vec![0.0; k],
            u: DMatrix::zeros(m, k),
            v: DMatrix::zeros(n, k),
            count: 0,
            work: ShiftedGram::new(k),
            y: vec![0.0; k],
            scaled: DMatrix::zeros(m, n),
        }
    }

    /// Number of values estimated by the last call.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Flops of the last call.
    pub fn flops(&self) -> u64 {
        self.work.flops
    }

    /// Estimates the `count` smallest singular triples of `j` (`count = None`: all
    /// `min(m, n)`). Allocation-free.
    ///
    /// # Errors
    /// [`LinalgError::Dimension`] for a wrong shape or count,
    /// [`LinalgError::NotPositiveDefinite`] only for non-finite input, and
    /// [`LinalgError::Overflow`] for a singular value beyond the `f64` range.
    pub fn compute(&mut self, j: &DMatrix<f64>, count: Option<usize>) -> Result<(), LinalgError> {
        let (m, n) = (self.u.nrows(), self.v.nrows());
        let k = m.min(n);
        if j.shape() != (m, n) {
            return Err(LinalgError::Dimension {
                expected: (m, n),
                got: j.shape(),
            });
        }
        let count = count.unwrap_or(k);
        if count > k {
            return Err(LinalgError::Dimension {
                expected: (k, 1),
                got: (count, 1),
            });
        }
        let wide = m <= n;
        let scale = range_scale(j);
        let mut flops = 0;
        let j = if scale == 1.0 {
            j
        } else {
            let inv = 1.0 / scale;
            self.scaled.zip_apply(j, |s, v| *s = v * inv);
            flops += (m * n) as u64;
            &self.scaled
        };
        let w = &mut self.work;
        flops += if wide {
            super::gram_rows(j, &mut w.gram)
        } else {
            super::gram_columns(j, &mut w.gram)
        };
        let trace = w.trace();
        let eps = 1e-13 * trace.max(f64::MIN_POSITIVE);
        let beta = trace.max(f64::MIN_POSITIVE);
        flops += w.factor_shifted(eps)?;
        let iterations = self.settings.iterations.max(1);
        let warm = self.settings.warm_start && w.warm;
        {
            let near = if wide { &mut self.u } else { &mut self.v };
            for i in 0..count {
                // start vector: previous u_i, or a fixed dense vector; earlier u's out
                for r in 0..k {
                    w.x[r] = if warm {
                        near[(r, i)]
                    } else {
                        1.0 + (r as f64 + 1.0) / (k as f64 + 1.0)
                    };
                }
                for p in 0..i {
                    let d: f64 = (0..k).map(|r| near[(r, p)] * w.x[r]).sum();
                    for r in 0..k {
                        w.x[r] -= d * near[(r, p)];
                    }
                }
                normalize_or_unit(&mut w.x, i);
                flops += (4 * k * i + 3 * k) as u64;
                let mut s2 = 0.0;
                for _ in 0..iterations {
                    flops += w.chol.solve_in_place(&mut w.x);
                    let norm = w.x.iter().map(|v| v * v).sum::<f64>().sqrt();
                    s2 = 1.0 / norm;
                    let inv = s2;
                    w.x.iter_mut().for_each(|v| *v *= inv);
                    flops += (3 * k + 2) as u64;
                }
                self.sigma[i] = (s2 - eps).max(0.0).sqrt();
                for r in 0..k {
                    near[(r, i)] = w.x[r];
                }
                if i + 1 < count {
                    self.y.copy_from_slice(&w.x);
                    flops += w.chol.rank_one_update(beta, &mut self.y);
                }
            }
        }
        // far side: v = J^T u / sigma (or u = J v / sigma), both of the scaled matrix
        let smax = beta.sqrt();
        for i in 0..count {
            let s = self.sigma[i];
            let ok = s > 1e-7 * smax;
            for c in 0..if wide { n } else { m } {
                let val = if !ok {
                    0.0
                } else if wide {
                    j.column(c).dot(&self.u.column(i)) / s
                } else {
                    j.row(c).transpose().dot(&self.v.column(i)) / s
                };
                if wide {
                    self.v[(c, i)] = val;
                } else {
                    self.u[(c, i)] = val;
                }
            }
            flops += (2 * m * n) as u64;
        }
        if scale != 1.0 {
            for (i, s) in self.sigma[..count].iter_mut().enumerate() {
                *s *= scale;
                if !s.is_finite() {
                    return Err(LinalgError::Overflow { index: i });
                }
            }
            flops += count as u64;
        }
        self.count = count;
        w.warm = true;
        w.flops = flops;
        Ok(())
    }
}

/// The power of two nearest the largest `|j_ik|`, or 1 when that entry is within `2^±100`
/// (where the iterates of Alg. 3 stay well inside the `f64` range for any size up to
/// 1000 x 1000), zero or not finite (which the factorisation reports).
fn range_scale(j: &DMatrix<f64>) -> f64 {
    let largest = j.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let near_one = 2f64.powi(-100)..=2f64.powi(100);
    if largest == 0.0 || !largest.is_finite() || near_one.contains(&largest) {
        return 1.0;
    }
    // 2^±1000 keeps the power itself finite and normal; the rest of the range is covered
    let e = (largest.log2().round() as i32).clamp(-1000, 1000);
    2f64.powi(e)
}

fn normalize_or_unit(x: &mut [f64], i: usize) {
    let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 1e-8 {
        x.iter_mut().for_each(|v| *v /= norm);
    } else {
        x.fill(0.0);
        let len = x.len();
        x[i % len] = 1.0;
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A matrix with a known spectrum: `U diag(s) V^T` from seeded orthogonal factors.
    pub(crate) fn with_spectrum(m: usize, n: usize, s: &[f64], seed: u64) -> DMatrix<f64> {
        let mut rng = crate::random::SplitMix64::new(seed);
        let mut rnd = |r: usize, c: usize| DMatrix::from_fn(r, c, |_, _| rng.uniform_in(-0.5, 0.5));
        let u = rnd(m, m).qr().q();
        let v = rnd(n, n).qr().q();
        let mut d = DMatrix::zeros(m, n);
        for (i, x) in s.iter().enumerate() {
            d[(i, i)] = *x;
        }
        u * d * v.transpose()
    }

    #[test]
    fn recovers_known_spectra_with_enough_iterations() {
        let s = [3.0, 1.5, 1.0, 0.4, 0.1, 0.01];
        let a = with_spectrum(6, 9, &s, 4);
        let mut e = SvdEstimate::new(
            6,
            9,
            SvdEstimateSettings {
                iterations: 60,
                warm_start: false,
            },
        );
        e.compute(&a, None).unwrap();
        for (i, want) in s.iter().rev().enumerate() {
            assert!(
                (e.sigma[i] - want).abs() < 1e-8 * s[0],
                "sigma {i}: {} vs {want}",
                e.sigma[i]
            );
            // J v = sigma u
            let r = &a * e.v.column(i) - e.u.column(i) * e.sigma[i];
            assert!(r.norm() < 1e-6);
        }
    }

    #[test]
    fn more_iterations_are_more_accurate() {
        let s = [2.0, 1.9, 1.0, 0.9, 0.5, 0.45];
        let a = with_spectrum(6, 6, &s, 9);
        let err = |k: usize| {
            let mut e = SvdEstimate::new(
                6,
                6,
                SvdEstimateSettings {
                    iterations: k,
                    warm_start: false,
                },
            );
            e.compute(&a, None).unwrap();
            s.iter()
                .rev()
                .zip(&e.sigma)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        assert!(err(10) < err(1));
        assert!(err(40) < err(10));
        assert!(err(80) < 1e-7);
    }

    #[test]
    fn smallest_only_and_singular_and_tall() {
        let s = [1.0, 0.5, 0.0];
        let a = with_spectrum(3, 5, &s, 2);
        let mut e = SvdEstimate::new(
            3,
            5,
            SvdEstimateSettings {
                iterations: 30,
                warm_start: false,
            },
        );
        e.compute(&a, Some(1)).unwrap();
        assert_eq!(e.count(), 1);
        assert!(e.sigma[0] < 1e-6, "{}", e.sigma[0]);
        assert!(e.sigma[0].is_finite());
        let t = with_spectrum(7, 4, &[2.0, 1.0, 0.5, 0.25], 3);
        let mut e = SvdEstimate::new(
            7,
            4,
            SvdEstimateSettings {
                iterations: 60,
                warm_start: false,
            },
        );
        e.compute(&t, None).unwrap();
        assert!((e.sigma[0] - 0.25).abs() < 1e-8 && (e.sigma[3] - 2.0).abs() < 1e-8);
        // a zero-row matrix: e_m would be an exact eigenvector; the dense start copes
        let mut z = with_spectrum(4, 6, &[1.0, 0.7, 0.3, 0.2], 5);
        z.row_mut(3).fill(0.0);
        let mut e = SvdEstimate::new(
            4,
            6,
            SvdEstimateSettings {
                iterations: 40,
                warm_start: false,
            },
        );
        e.compute(&z, None).unwrap();
        assert!(e.sigma[0] < 1e-6);
        let reference = z.clone().svd(false, false).singular_values;
        let mut sorted: Vec<f64> = reference.iter().copied().collect();
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for (x, y) in e.sigma.iter().zip(&sorted) {
            assert!((x - y).abs() < 1e-6, "{x} vs {y}");
        }
    }

    /// Alg. 3 on `j` with 40 iterations per value: `(sigma, u, v)`.
    fn estimate(j: &DMatrix<f64>) -> Result<SvdEstimate, LinalgError> {
        let (m, n) = j.shape();
        let settings = SvdEstimateSettings {
            iterations: 40,
            warm_start: false,
        };
        let mut e = SvdEstimate::new(m, n, settings);
        e.compute(j, None).map(|()| e)
    }

    #[test]
    fn matrices_far_from_unit_scale_give_their_values() {
        let s = [3.0, 1.5, 1.0, 0.4];
        let a = with_spectrum(4, 6, &s, 8);
        let unit = estimate(&a).unwrap();
        for scale in [1e150, 1e-150, 2f64.powi(300), 1e-300] {
            let e = estimate(&(&a * scale)).unwrap();
            for i in 0..4 {
                let want = unit.sigma[i] * scale;
                assert!(
                    (e.sigma[i] - want).abs() <= 1e-12 * want,
                    "scale {scale:e}, sigma {i}: {} vs {want}",
                    e.sigma[i]
                );
                assert!((e.u.column(i) - unit.u.column(i)).norm() < 1e-9);
                assert!((e.v.column(i) - unit.v.column(i)).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn a_wide_range_of_values_gives_finite_values() {
        // the largest value exact, the smallest below the shift's resolution: near 0
        for (a, b) in [(1e100, 1.0), (1.0, 1e-100), (1e300, 1e-300)] {
            let j = DMatrix::from_row_slice(2, 2, &[a, 0.0, 0.0, b]);
            let e = estimate(&j).unwrap();
            assert!(e.sigma.iter().all(|x| x.is_finite()), "{:?}", e.sigma);
            assert!((e.sigma[1] - a).abs() <= 1e-12 * a, "{:?}", e.sigma);
            assert!(e.sigma[0] <= 1e-6 * a, "{:?}", e.sigma);
            assert!(e.u.iter().chain(e.v.iter()).all(|x| x.is_finite()));
            assert!((e.u.column(1).norm() - 1.0).abs() < 1e-12);
        }
        // values beyond the f64 range are an error, not inf
        let huge = DMatrix::from_element(2, 2, 1.5e308);
        assert_eq!(
            estimate(&huge).err(),
            Some(LinalgError::Overflow { index: 1 })
        );
    }

    #[test]
    fn settings_bound_the_iterations() {
        let with = |iterations| SvdEstimateSettings {
            iterations,
            warm_start: false,
        };
        assert!(with(1).validate().is_ok());
        assert!(with(SvdEstimateSettings::MAX_ITERATIONS).validate().is_ok());
        for k in [0, SvdEstimateSettings::MAX_ITERATIONS + 1, usize::MAX] {
            let e = with(k).validate().unwrap_err();
            assert!(e.to_string().contains("iterations"), "{e}");
        }
    }
}
