//! Selectively damped least squares, exactly as Buss & Kim (2005).

use super::{IkError, IkSolver, StepContext, StepInfo};
use crate::linalg::{clamp_max_abs, GramSvd};
use nalgebra::DMatrix;

/// SDLS (Buss & Kim 2005; thesis sec. 3.4, Eq. 3.65-3.74 as DESIGN.md reads them). With the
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
/// dense QR iteration. The extended and estimated variants keep the dense path, so the closed
/// loop's default IK (reduced ESDLS) is unchanged bit for bit.
#[derive(Debug, Clone)]
pub struct SdlsSolver {
    svd: GramSvd,
    rho: Vec<f64>,
}

impl Default for SdlsSolver {
    fn default() -> Self {
        Self {
            svd: GramSvd::new(0, 0),
            rho: Vec::new(),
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
        }
        self.svd
            .compute_blocked(ctx.jacobian, ctx.row_blocks)
            .map_err(|source| IkError::Numerical {
                method: "sdls",
                source,
            })?;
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

/// Euclidean norm of each row block of `x`, summed.
#[inline(always)]
fn block_norm_sum(x: &[f64], blocks: &[(usize, usize)]) -> f64 {
    let mut total = 0.0;
    for &(s, l) in blocks {
        let mut sq = 0.0;
        for t in &x[s..s + l] {
            sq += t * t;
        }
        total += sq.sqrt();
    }
    total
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
        *r = block_norm_sum(col, blocks);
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
        let big_n = block_norm_sum(ui, blocks);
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
