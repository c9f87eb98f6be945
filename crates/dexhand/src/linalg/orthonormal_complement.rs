//! An orthonormal basis of the orthogonal complement of a few orthonormal vectors, by
//! Householder reflections (Golub & Van Loan, "Matrix Computations", 4th ed., sec. 5.1-5.2).

use nalgebra::DMatrix;

/// A workspace for the complement in `R^n` of `k <= n` orthonormal columns.
///
/// With the Householder QR `V = H_1 ... H_k R` of the `n x k` input, the last `n - k` columns
/// of `Q = H_1 ... H_k` are an orthonormal basis of the complement of `span(V)`, and the last
/// `r <= n - k` of them are `Q e_j`, `j >= n - r`: each is `r` reflections of a unit vector.
/// `O(n k^2 + r n k)` against the `O(n^3)` of the eigenvectors of an `n x n` projector.
/// Allocation-free once built.
#[derive(Debug, Clone)]
pub struct OrthonormalComplement {
    /// `(n x k)`: the reflectors' vectors `u_i` in the rows `i..n` of column `i` (unit norm).
    reflectors: DMatrix<f64>,
    flops: u64,
}

impl OrthonormalComplement {
    /// A workspace for up to `k` input columns in `R^n`.
    pub fn new(n: usize, k: usize) -> Self {
        Self {
            reflectors: DMatrix::zeros(n, k),
            flops: 0,
        }
    }

    /// Flops of the last [`OrthonormalComplement::compute`].
    pub fn flops(&self) -> u64 {
        self.flops
    }

    /// Fills `out` (`n x r`) with `r` orthonormal columns orthogonal to the first `k` columns
    /// of `v` (`n x >= k`; orthonormal, or at least of full rank: only their span counts),
    /// `r <= n - k`.
    ///
    /// # Panics
    /// If the shapes do not fit (a programming error).
    pub fn compute(&mut self, v: &DMatrix<f64>, k: usize, out: &mut DMatrix<f64>) {
        let n = v.nrows();
        let r = out.ncols();
        assert!(
            out.nrows() == n && k <= self.reflectors.ncols() && self.reflectors.nrows() == n,
            "orthonormal complement: shapes"
        );
        assert!(
            k <= v.ncols() && r + k <= n,
            "orthonormal complement: r + k <= n"
        );
        let mut flops = 0u64;
        let a = self.reflectors.as_mut_slice();
        a[..n * k].copy_from_slice(&v.as_slice()[..n * k]);
        for i in 0..k {
            let (done, rest) = a.split_at_mut((i + 1) * n);
            let col = &mut done[i * n..];
            // u = x - alpha e_1, alpha = -sign(x_0) |x|, normalised
            let norm = col[i..].iter().map(|x| x * x).sum::<f64>().sqrt();
            let alpha = if col[i] >= 0.0 { -norm } else { norm };
            col[i] -= alpha;
            let un = col[i..].iter().map(|x| x * x).sum::<f64>().sqrt();
            if un > 0.0 {
                col[i..].iter_mut().for_each(|x| *x /= un);
            }
            flops += (5 * (n - i) + 4) as u64;
            // the later columns: x -= 2 u (u . x)
            for c in rest.chunks_exact_mut(n).take(k - i - 1) {
                let d: f64 = col[i..].iter().zip(&c[i..]).map(|(u, x)| u * x).sum();
                for (x, u) in c[i..].iter_mut().zip(&col[i..]) {
                    *x -= 2.0 * d * u;
                }
                flops += (4 * (n - i)) as u64;
            }
        }
        // Q e_j = H_1 (H_2 (... H_k e_j)) for the last r unit vectors
        let a = self.reflectors.as_slice();
        for (c, x) in out.as_mut_slice().chunks_exact_mut(n).enumerate() {
            x.fill(0.0);
            x[n - r + c] = 1.0;
            for i in (0..k).rev() {
                let u = &a[i * n + i..(i + 1) * n];
                let d: f64 = u.iter().zip(&x[i..]).map(|(u, x)| u * x).sum();
                for (x, u) in x[i..].iter_mut().zip(u) {
                    *x -= 2.0 * d * u;
                }
                flops += (4 * (n - i)) as u64;
            }
        }
        self.flops = flops;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_complement_is_orthonormal_and_orthogonal_to_the_input() {
        let mut rng = crate::random::SplitMix64::new(11);
        let mut rnd = || rng.uniform_in(-0.5, 0.5);
        for (n, k, r) in [(24, 15, 9), (24, 12, 9), (5, 0, 5), (6, 6, 0), (7, 3, 2)] {
            let a = DMatrix::from_fn(n, k.max(1), |_, _| rnd());
            // an orthonormal input: the thin Q of a random matrix
            let v = a.clone().qr().q().columns(0, k).into_owned();
            let mut w = OrthonormalComplement::new(n, k);
            let mut out = DMatrix::from_element(n, r, f64::NAN);
            w.compute(&v, k, &mut out);
            let gram = out.transpose() * &out;
            assert!(
                (gram - DMatrix::identity(r, r)).amax() < 1e-14,
                "{n} {k} {r}"
            );
            if k > 0 && r > 0 {
                assert!((v.transpose() * &out).amax() < 1e-14, "{n} {k} {r}");
            }
        }
    }
}
