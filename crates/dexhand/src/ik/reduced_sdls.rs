//! Reduced SDLS (thesis Alg. 4): estimate only the smallest singular values, the ones that
//! need damping, and solve the rest by Cholesky.

use super::dls::dense_start;
use super::{IkError, IkSolver, StepContext, StepInfo};
use crate::linalg::{clamp_max_abs, gram_rows, mul_transpose, Cholesky, LinalgError};
use nalgebra::DMatrix;

/// Which stopping rule the reduced method uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReducedVariant {
    /// The thesis's Alg. 4: stop at the first value whose SDLS component is not clamped.
    /// This assumes the clamped components are the smallest ones; on the whole hand they often
    /// are not, and then the step differs from SDLS's (docs/DESIGN.md, "known limitation").
    Thesis,
    /// Continue past undamped values until no remaining component *can* be clamped, then stop:
    /// the step equals SDLS's (up to the estimates' accuracy, iterated to convergence). The
    /// certificate: for every remaining component, `|u_i . e| <= r` (the part of `e` outside
    /// the estimated `u`'s), `||v_i||_inf <= 1`, `N_i >= 1` and `M_i <= ||rho||_2 / sigma_i`,
    /// so none is clamped when `r <= gamma_max min(sigma, sigma^2 / ||rho||_2)` for the last
    /// estimated `sigma` (a lower bound of the remaining ones).
    Exact,
}

/// Reduced SDLS, Alg. 4 / Eq. 3.80-3.83 read as docs/DESIGN.md prescribes: on
/// `H = J J^T + eps I` (`eps = 1e-13 tr`), estimate the smallest value by inverse iteration,
/// `v = J^T u / sigma`, and SDLS's `N, M, gamma, phi`; a clamped component adds
/// `(sigma^2 / s - sigma^2) u u^T` to `G` (`s = gamma_i / ||phi_i||_inf`), so that the
/// component of `J^T G^-1 e` along `v_i` is exactly `s phi_i` (the print's `alpha_i u u^T`
/// has the wrong units); a null direction (`sigma ~ 0`) adds `beta u u^T`; `H += beta u u^T`
/// deflates (`beta = tr(J J^T) >= ||J||^2`) and "go to 4" continues with the next value. At the
/// stop, `G z = e` by Cholesky and `dq = ClampMaxAbs(J^T z, gamma_max)` (the final clamp Alg. 4
/// omits). Every update of `G` and `H` is an `O(m^2)` rank-one update of its Cholesky factor.
#[derive(Debug, Clone)]
pub struct ReducedSdlsSolver {
    variant: ReducedVariant,
    iterations: usize,
    core: ReducedCore,
}

impl ReducedSdlsSolver {
    /// See [`super::IkMethod::ReducedSdls`].
    pub fn new(variant: ReducedVariant, iterations: usize) -> Self {
        Self {
            variant,
            iterations,
            core: ReducedCore::new(0, 0),
        }
    }
}

impl IkSolver for ReducedSdlsSolver {
    fn name(&self) -> &'static str {
        match self.variant {
            ReducedVariant::Thesis => "reduced-sdls",
            ReducedVariant::Exact => "reduced-sdls-exact",
        }
    }

    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        let (m, n) = ctx.jacobian.shape();
        if self.core.shape() != (m, n) {
            self.core = ReducedCore::new(m, n);
        }
        self.core
            .step(
                self.variant,
                self.iterations,
                ctx.jacobian,
                ctx.error,
                ctx.row_blocks,
                ctx.gamma_max,
                None,
                dq,
            )
            .map_err(IkError::numerical("reduced-sdls"))
    }
}

/// The reduced SDLS step on any matrix with row blocks (shared with the extended method).
#[derive(Debug, Clone)]
pub(crate) struct ReducedCore {
    gram: DMatrix<f64>,
    h: Cholesky,
    g: Cholesky,
    u_est: DMatrix<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    v: Vec<f64>,
    rho: Vec<f64>,
}

impl ReducedCore {
    pub(crate) fn new(m: usize, n: usize) -> Self {
        Self {
            gram: DMatrix::zeros(m, m),
            h: Cholesky::new(m),
            g: Cholesky::new(m),
            u_est: DMatrix::zeros(m, m),
            x: vec![0.0; m],
            y: vec![0.0; m],
            z: vec![0.0; m],
            v: vec![0.0; n],
            rho: vec![0.0; n],
        }
    }

    pub(crate) fn shape(&self) -> (usize, usize) {
        (self.gram.nrows(), self.v.len())
    }

    /// One step; `start` (`(m)`, unit norm) replaces the fixed dense start vector of the
    /// inverse iterations (each value's start is it with the earlier estimates projected
    /// out), for a caller whose rows have a basis of their own (the extended method).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step(
        &mut self,
        variant: ReducedVariant,
        iterations: usize,
        jacobian: &DMatrix<f64>,
        error: &[f64],
        blocks: &[(usize, usize)],
        gamma_max: f64,
        start: Option<&[f64]>,
        dq: &mut [f64],
    ) -> Result<StepInfo, LinalgError> {
        let (m, n) = jacobian.shape();
        let mut flops = gram_rows(jacobian, &mut self.gram);
        let trace: f64 = (0..m).map(|i| self.gram[(i, i)]).sum();
        if !(trace > 0.0) {
            // no joint moves any row: nothing to solve
            dq.fill(0.0);
            return Ok(StepInfo {
                flops,
                ..Default::default()
            });
        }
        let eps = 1e-13 * trace;
        let beta = trace;
        self.h
            .factor
            .as_mut_slice()
            .copy_from_slice(self.gram.as_slice());
        for i in 0..m {
            self.h.factor[(i, i)] += eps;
        }
        self.h.factor_in_place()?;
        flops += self.h.flops();
        self.g
            .factor
            .as_mut_slice()
            .copy_from_slice(self.h.factor.as_slice());
        // rho_j = sum_l ||J_{l,j}||
        for j in 0..n {
            let col = jacobian.column(j);
            self.rho[j] = blocks
                .iter()
                .map(|&(s, l)| (s..s + l).map(|r| col[r] * col[r]).sum::<f64>().sqrt())
                .sum();
        }
        let rho_norm = self.rho.iter().map(|r| r * r).sum::<f64>().sqrt();
        flops += (n * (2 * m + 2 * blocks.len()) + 2 * n) as u64;
        let mut residual2: f64 = error.iter().map(|e| e * e).sum();
        // a null direction: below 1e-10 of the whole scale (SDLS's skip level), or below the
        // ~1e-8 relative precision that squaring leaves for the smallest block's scale (the
        // extended system's joint-limit rows can be orders of magnitude larger than J's)
        let min_block = blocks
            .iter()
            .map(|&(st, l)| (st..st + l).map(|r| self.gram[(r, r)]).sum::<f64>())
            .fold(f64::INFINITY, f64::min);
        let null_level = (1e-10 * trace.sqrt()).max(1e-8 * min_block.max(0.0).sqrt());
        let (mut estimated, mut damped) = (0usize, 0usize);
        let mut sigma_min = None;
        for i in 0..m {
            // start: a fixed dense vector (or the caller's) with the earlier u's projected out
            match start {
                Some(s) => self.x.copy_from_slice(s),
                None => dense_start(&mut self.x),
            }
            for p in 0..i {
                let d: f64 = (0..m).map(|r| self.u_est[(r, p)] * self.x[r]).sum();
                for r in 0..m {
                    self.x[r] -= d * self.u_est[(r, p)];
                }
            }
            let norm = self.x.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > 1e-8 {
                self.x.iter_mut().for_each(|v| *v /= norm);
            } else {
                self.x.fill(0.0);
                self.x[i] = 1.0;
            }
            flops += (4 * m * i + 3 * m) as u64;
            // inverse iteration on the deflated H
            let max_iter = match variant {
                ReducedVariant::Thesis => iterations,
                ReducedVariant::Exact => iterations.max(400),
            };
            let mut s2 = 0.0;
            for it in 0..max_iter {
                self.y.copy_from_slice(&self.x);
                flops += self.h.solve_in_place(&mut self.x);
                let norm = self.x.iter().map(|v| v * v).sum::<f64>().sqrt();
                s2 = 1.0 / norm;
                self.x.iter_mut().for_each(|v| *v *= s2);
                flops += (3 * m + 2) as u64;
                if variant == ReducedVariant::Exact && it + 1 >= iterations {
                    let dot: f64 = self.x.iter().zip(&self.y).map(|(a, b)| a * b).sum();
                    let change: f64 = self
                        .x
                        .iter()
                        .zip(&self.y)
                        .map(|(a, b)| (a - dot.signum() * b).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    flops += (5 * m) as u64;
                    if change < 1e-12 {
                        break;
                    }
                }
            }
            let sigma = (s2 - eps).max(0.0).sqrt();
            estimated += 1;
            if i == 0 {
                sigma_min = Some(sigma);
            }
            for r in 0..m {
                self.u_est[(r, i)] = self.x[r];
            }
            let alpha: f64 = self.x.iter().zip(error).map(|(a, b)| a * b).sum();
            residual2 -= alpha * alpha;
            flops += (2 * m + 2) as u64;
            let last = i + 1 == m;
            if sigma <= null_level {
                // a null direction: keep it out of the solve
                self.y.copy_from_slice(&self.x);
                flops += self.g.rank_one_update(beta, &mut self.y);
                if !last {
                    self.y.copy_from_slice(&self.x);
                    flops += self.h.rank_one_update(beta, &mut self.y);
                }
                continue;
            }
            // v = J^T u / sigma and the SDLS quantities of this component
            flops += mul_transpose(jacobian, &self.x, &mut self.v);
            let inv = 1.0 / sigma;
            self.v.iter_mut().for_each(|v| *v *= inv);
            let big_n: f64 = blocks
                .iter()
                .map(|&(st, l)| {
                    (st..st + l)
                        .map(|r| self.x[r] * self.x[r])
                        .sum::<f64>()
                        .sqrt()
                })
                .sum();
            let big_m: f64 = self
                .v
                .iter()
                .zip(&self.rho)
                .map(|(v, r)| v.abs() * r)
                .sum::<f64>()
                * inv;
            let gamma_i = gamma_max * (big_n / big_m).min(1.0);
            let phi_inf = (alpha * inv).abs() * crate::linalg::norm_inf(&self.v);
            flops += (n + 2 * m + 2 * blocks.len() + 2 * n + 6) as u64;
            if phi_inf > gamma_i {
                // clamped: G gets sigma^2 / s on u, so J^T G^-1 e has s phi_i along v_i
                damped += 1;
                let s = gamma_i / phi_inf;
                let add = sigma * sigma * (1.0 / s - 1.0);
                self.y.copy_from_slice(&self.x);
                flops += self.g.rank_one_update(add, &mut self.y) + 4;
                if !last {
                    self.y.copy_from_slice(&self.x);
                    flops += self.h.rank_one_update(beta, &mut self.y);
                }
                continue;
            }
            // undamped
            let stop = match variant {
                ReducedVariant::Thesis => true,
                ReducedVariant::Exact => {
                    let r = residual2.max(0.0).sqrt();
                    r <= gamma_max * sigma.min(sigma * sigma / rho_norm.max(f64::MIN_POSITIVE))
                }
            };
            if stop || last {
                break;
            }
            self.y.copy_from_slice(&self.x);
            flops += self.h.rank_one_update(beta, &mut self.y);
        }
        self.z.copy_from_slice(error);
        flops += self.g.solve_in_place(&mut self.z);
        flops += mul_transpose(jacobian, &self.z, dq);
        clamp_max_abs(dq, gamma_max);
        Ok(StepInfo {
            flops,
            damped_values: damped,
            estimated_values: estimated,
            sigma_min,
            ..Default::default()
        })
    }
}
