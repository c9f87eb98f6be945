//! Damped least squares by Cholesky, with the damping rules of sec. 3.2 and the smallest
//! singular value estimated by Alg. 1.

use super::damping::manipulability_from_cholesky;
use super::{DampingRule, IkError, IkSolver, StepContext, StepInfo};
use crate::linalg::{gram_rows, mul_transpose, Cholesky};
use nalgebra::DMatrix;

/// DLS (Eq. 3.18-3.24, with the `+ lambda^2 ||dq||^2` term 3.18 misses):
/// `(J J^T + lambda^2 I) z = e`, `dq = J^T z`, by Cholesky.
///
/// Rules that need `sigma_min` get it from Alg. 1 (Maciejewski & Klein): inverse iteration
/// `u' = (J J^T + eps I)^-1 u`, `sigma^2 = 1/||u'|| - eps`, `u = u'/||u'||`, repeated
/// `iterations` times per step and warm-started from the previous step's `u` (a single solve
/// from `e_m` is biased, docs/DESIGN.md section 2). `sigma_max` (Eq. 3.39 only) comes from power
/// iteration on `J J^T`, also warm-started. A tiny `eps = 1e-13 tr(J J^T)` is always added to
/// the diagonal so the factor exists at exact singularities. The manipulability (Eq. 3.37) is
/// reported from the same factor when it is computed.
#[derive(Debug, Clone)]
pub struct DlsSolver {
    rule: DampingRule,
    iterations: usize,
    gram: DMatrix<f64>,
    chol: Cholesky,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    x: Vec<f64>,
    z: Vec<f64>,
    warm: bool,
}

impl DlsSolver {
    /// With a damping rule and the inverse iterations of the `sigma_min` estimate.
    pub fn new(rule: DampingRule, iterations: usize) -> Self {
        Self {
            rule,
            iterations,
            gram: DMatrix::zeros(0, 0),
            chol: Cholesky::new(0),
            u_min: Vec::new(),
            u_max: Vec::new(),
            x: Vec::new(),
            z: Vec::new(),
            warm: false,
        }
    }

    fn ensure(&mut self, m: usize) {
        if self.gram.nrows() != m {
            self.gram = DMatrix::zeros(m, m);
            self.chol = Cholesky::new(m);
            self.u_min = vec![0.0; m];
            self.u_max = vec![0.0; m];
            self.x = vec![0.0; m];
            self.z = vec![0.0; m];
            self.warm = false;
        }
    }
}

/// A fixed dense unit start vector (not an eigenvector of a matrix with zero rows).
pub(crate) fn dense_start(x: &mut [f64]) {
    let k = x.len() as f64;
    let mut norm = 0.0;
    for (r, v) in x.iter_mut().enumerate() {
        *v = 1.0 + (r as f64 + 1.0) / (k + 1.0);
        norm += *v * *v;
    }
    let inv = 1.0 / norm.sqrt();
    x.iter_mut().for_each(|v| *v *= inv);
}

/// The Gram matrix `J J^T` of the step's Jacobian into `gram`: its flops and trace, or, when
/// the trace is not positive (no joint moves any row: nothing to solve), `dq` zeroed and the
/// step's report with damping `damping`.
pub(crate) fn gram_and_trace(
    ctx: &StepContext,
    gram: &mut DMatrix<f64>,
    dq: &mut [f64],
    damping: f64,
) -> Result<(u64, f64), StepInfo> {
    let flops = gram_rows(ctx.jacobian, gram);
    let trace: f64 = (0..gram.nrows()).map(|i| gram[(i, i)]).sum();
    if trace > 0.0 {
        return Ok((flops, trace));
    }
    dq.fill(0.0);
    Err(StepInfo {
        flops,
        damping: Some(damping),
        ..Default::default()
    })
}

/// Alg. 1's inverse iteration on the factor `h` of `J J^T + shift I`, `iterations` times:
/// `x = h^-1 u`, `sigma^2 = 1/||x|| - shift`, `u = x/||x||`. Returns the last `sigma^2` (0
/// with no iteration) and the flops.
pub(crate) fn inverse_iteration(
    h: &Cholesky,
    shift: f64,
    iterations: usize,
    u: &mut [f64],
    x: &mut [f64],
) -> (f64, u64) {
    let m = u.len();
    let (mut s2, mut flops) = (0.0, 0);
    for _ in 0..iterations {
        x.copy_from_slice(u);
        flops += h.solve_in_place(x);
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        s2 = 1.0 / norm - shift;
        for (u, x) in u.iter_mut().zip(x.iter()) {
            *u = x / norm;
        }
        flops += (3 * m + 3) as u64;
    }
    (s2, flops)
}

impl IkSolver for DlsSolver {
    fn name(&self) -> &'static str {
        "dls"
    }

    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        let m = ctx.jacobian.nrows();
        self.ensure(m);
        let numerical = IkError::numerical("dls");
        let (mut flops, trace) = match gram_and_trace(ctx, &mut self.gram, dq, 0.0) {
            Ok(gram) => gram,
            Err(nothing_to_solve) => return Ok(nothing_to_solve),
        };
        let eps = 1e-13 * trace;
        let dx_norm = ctx.error.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut info = StepInfo::default();
        let (mut sigma_min, mut sigma_max) = (0.0, 0.0);
        if !self.warm {
            dense_start(&mut self.u_min);
            dense_start(&mut self.u_max);
            self.warm = true;
        }
        if self.rule.needs_sigma_min() {
            self.chol
                .factor
                .as_mut_slice()
                .copy_from_slice(self.gram.as_slice());
            for i in 0..m {
                self.chol.factor[(i, i)] += eps;
            }
            self.chol.factor_in_place().map_err(numerical)?;
            flops += self.chol.flops();
            info.manipulability = Some(manipulability_from_cholesky(&self.chol));
            let (s2, f) = inverse_iteration(
                &self.chol,
                eps,
                self.iterations,
                &mut self.u_min,
                &mut self.x,
            );
            flops += f;
            sigma_min = s2.max(0.0).sqrt();
            info.sigma_min = Some(sigma_min);
        }
        if self.rule.needs_sigma_max() {
            let mut s2 = 0.0;
            for _ in 0..self.iterations.max(2) {
                crate::linalg::mul(&self.gram, &self.u_max, &mut self.x);
                let norm = self.x.iter().map(|v| v * v).sum::<f64>().sqrt();
                s2 = norm;
                if norm > 0.0 {
                    for (u, x) in self.u_max.iter_mut().zip(&self.x) {
                        *u = x / norm;
                    }
                }
                flops += (2 * m * m + 3 * m) as u64;
            }
            sigma_max = s2.sqrt();
        }
        let lambda = self.rule.lambda(dx_norm, sigma_min, sigma_max);
        info.damping = Some(lambda);
        self.chol
            .factor
            .as_mut_slice()
            .copy_from_slice(self.gram.as_slice());
        for i in 0..m {
            self.chol.factor[(i, i)] += lambda * lambda + eps;
        }
        self.chol.factor_in_place().map_err(numerical)?;
        flops += self.chol.flops();
        self.z.copy_from_slice(ctx.error);
        flops += self.chol.solve_in_place(&mut self.z);
        flops += mul_transpose(ctx.jacobian, &self.z, dq);
        info.flops = flops;
        Ok(info)
    }
}
