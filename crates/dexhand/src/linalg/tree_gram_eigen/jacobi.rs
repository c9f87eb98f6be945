//! Cyclic Jacobi eigensolvers of the small symmetric blocks: one block of any size up to
//! [`JACOBI_MAX`](super::blocks::JACOBI_MAX) on fixed-size arrays, and 3 x 3 blocks four per
//! AVX2 register.

#[cfg(target_arch = "x86_64")]
use crate::linalg::LANES;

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
pub(super) unsafe fn jacobi3_lanes<const G: usize>(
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
                // `0.5 / theta` only where a lane needs it (almost never: a division saved)
                let t = if _mm256_movemask_pd(big) == 0 {
                    t_normal
                } else {
                    _mm256_blendv_pd(t_normal, _mm256_div_pd(_mm256_set1_pd(0.5), theta), big)
                };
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
/// sec. 8.5), on fixed-size arrays (one instantiation per block size up to
/// [`JACOBI_MAX`](super::blocks::JACOBI_MAX)).
/// Sweeps until every off-diagonal entry is below `eps sqrt(|a_pp a_qq|)` or below the
/// rounding floor `eps ||a||_F` (the dense QR iteration's accuracy). Returns the flops.
#[inline(always)]
pub(super) fn jacobi_fixed<const L: usize>(a_flat: &mut [f64], v_flat: &mut [f64]) -> u64 {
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
