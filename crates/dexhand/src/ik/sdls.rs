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
/// The SVD comes from the eigenpairs of `J J^T` ([`GramSvd`]).
#[derive(Debug, Clone)]
pub struct SdlsSolver {
    svd: GramSvd,
    rho: Vec<f64>,
    phi: Vec<f64>,
}

impl Default for SdlsSolver {
    fn default() -> Self {
        Self {
            svd: GramSvd::new(0, 0),
            rho: Vec::new(),
            phi: Vec::new(),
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
            self.phi = vec![0.0; n];
        }
        self.svd
            .compute(ctx.jacobian)
            .map_err(|source| IkError::Numerical {
                method: "sdls",
                source,
            })?;
        let k = self.svd.sigma.len();
        let (flops, damped) = sdls_combine(
            &self.svd.sigma,
            &self.svd.u,
            &self.svd.v,
            k,
            ctx.jacobian,
            ctx.error,
            ctx.row_blocks,
            ctx.gamma_max,
            &mut self.rho,
            &mut self.phi,
            dq,
        );
        Ok(StepInfo {
            flops: flops + self.svd.flops(),
            damped_values: damped,
            sigma_min: self.svd.sigma.last().copied(),
            ..Default::default()
        })
    }
}

/// The SDLS combination of singular triples (the formulas of [`SdlsSolver`]), shared by the
/// extended and estimated variants: `sigma[..count]` with `u` (`m x k`) and `v` (`n x k`)
/// columns in any order, rows grouped in `blocks` (`(start, len)`). `rho` and `phi` are
/// `(n)` scratch. Writes `dq`; returns `(flops, clamped components)`.
#[allow(clippy::too_many_arguments)]
pub fn sdls_combine(
    sigma: &[f64],
    u: &DMatrix<f64>,
    v: &DMatrix<f64>,
    count: usize,
    jacobian: &DMatrix<f64>,
    error: &[f64],
    blocks: &[(usize, usize)],
    gamma_max: f64,
    rho: &mut [f64],
    phi: &mut [f64],
    dq: &mut [f64],
) -> (u64, usize) {
    let (m, n) = jacobian.shape();
    let mut flops = 0u64;
    let js = jacobian.as_slice();
    let us = u.as_slice();
    let vs = v.as_slice();
    let (um, vn) = (u.nrows(), v.nrows());
    // rho_j = sum_l ||J_{l,j}||
    for j in 0..n {
        let col = &js[j * m..(j + 1) * m];
        let mut total = 0.0;
        for &(s, l) in blocks {
            let mut sq = 0.0;
            for x in &col[s..s + l] {
                sq += x * x;
            }
            total += sq.sqrt();
        }
        rho[j] = total;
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
        let mut alpha = 0.0;
        for r in 0..m {
            alpha += ui[r] * error[r];
        }
        let mut big_n = 0.0;
        for &(st, l) in blocks {
            let mut sq = 0.0;
            for x in &ui[st..st + l] {
                sq += x * x;
            }
            big_n += sq.sqrt();
        }
        let mut big_m = 0.0;
        for j in 0..n {
            big_m += vi[j].abs() * rho[j];
        }
        big_m /= s;
        let gamma_i = gamma_max * (big_n / big_m).min(1.0);
        let a = alpha / s;
        let mut phi_inf: f64 = 0.0;
        for j in 0..n {
            phi[j] = a * vi[j];
            phi_inf = phi_inf.max(phi[j].abs());
        }
        let scale = if phi_inf > gamma_i {
            clamped += 1;
            gamma_i / phi_inf
        } else {
            1.0
        };
        for j in 0..n {
            dq[j] += scale * phi[j];
        }
        flops += (2 * m + 2 * m + 2 * blocks.len() + 2 * n + 4 + n + 2 * n) as u64;
    }
    clamp_max_abs(dq, gamma_max);
    (flops, clamped)
}
