//! DLS with its own damping for each small singular value (thesis sec. 3.3.2).

use super::dls::{dense_start, gram_and_trace, inverse_iteration};
use super::{DampingRule, IkError, IkSolver, StepContext, StepInfo};
use crate::linalg::{mul_transpose, Cholesky};
use nalgebra::DMatrix;

/// Per-value damping, Eq. 3.56-3.64 as docs/DESIGN.md reads them: with a small uniform `lambda`,
/// `H = J J^T + lambda^2 I` and `G = H`; for the smallest values in turn, Alg. 1 on `H`
/// estimates `sigma_i` and `u_i`, the rule gives `mu_i`; while `mu_i > lambda`,
/// `G += (mu_i^2 - lambda^2) u_i u_i^T` (the print's "u u'" is the unit outer product) and `H`
/// is deflated by `H += (sigma_max^2 + mu_i^2 - lambda^2) u_i u_i^T` (with
/// `sigma_max^2 = tr(J J^T) >= ||J||^2`), which moves that value above all others. Then
/// `G z = e`, `dq = J^T z` (Eq. 3.61 lacks its inverse). Each `u u^T` update is a rank-one
/// update of a Cholesky factor.
#[derive(Debug, Clone)]
pub struct DlsPerValueSolver {
    rule: DampingRule,
    lambda: f64,
    max_values: usize,
    iterations: usize,
    gram: DMatrix<f64>,
    h: Cholesky,
    g: Cholesky,
    u: Vec<f64>,
    x: Vec<f64>,
    z: Vec<f64>,
}

impl DlsPerValueSolver {
    /// See [`super::IkMethod::DlsPerValue`].
    pub fn new(rule: DampingRule, lambda: f64, max_values: usize, iterations: usize) -> Self {
        Self {
            rule,
            lambda,
            max_values,
            iterations,
            gram: DMatrix::zeros(0, 0),
            h: Cholesky::new(0),
            g: Cholesky::new(0),
            u: Vec::new(),
            x: Vec::new(),
            z: Vec::new(),
        }
    }
}

impl IkSolver for DlsPerValueSolver {
    fn name(&self) -> &'static str {
        "dls-values"
    }

    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        let m = ctx.jacobian.nrows();
        if self.gram.nrows() != m {
            self.gram = DMatrix::zeros(m, m);
            self.h = Cholesky::new(m);
            self.g = Cholesky::new(m);
            self.u = vec![0.0; m];
            self.x = vec![0.0; m];
            self.z = vec![0.0; m];
        }
        let numerical = IkError::numerical("dls-values");
        let (mut flops, trace) = match gram_and_trace(ctx, &mut self.gram, dq, self.lambda) {
            Ok(gram) => gram,
            Err(nothing_to_solve) => return Ok(nothing_to_solve),
        };
        let l2 = self.lambda * self.lambda;
        self.h
            .factor
            .as_mut_slice()
            .copy_from_slice(self.gram.as_slice());
        for i in 0..m {
            self.h.factor[(i, i)] += l2;
        }
        self.h.factor_in_place().map_err(numerical)?;
        flops += self.h.flops();
        self.g
            .factor
            .as_mut_slice()
            .copy_from_slice(self.h.factor.as_slice());
        let dx_norm = ctx.error.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut damped = 0;
        let mut sigma_min = None;
        for i in 0..self.max_values.min(m) {
            dense_start(&mut self.u);
            let (s2, f) = inverse_iteration(&self.h, l2, self.iterations, &mut self.u, &mut self.x);
            flops += f;
            let sigma = s2.max(0.0).sqrt();
            if i == 0 {
                sigma_min = Some(sigma);
            }
            let mu = self.rule.lambda(dx_norm, sigma, trace.sqrt());
            if mu <= self.lambda {
                break;
            }
            damped += 1;
            self.x.copy_from_slice(&self.u);
            flops += self.g.rank_one_update(mu * mu - l2, &mut self.x);
            self.x.copy_from_slice(&self.u);
            flops += self.h.rank_one_update(trace + mu * mu - l2, &mut self.x);
        }
        self.z.copy_from_slice(ctx.error);
        flops += self.g.solve_in_place(&mut self.z);
        flops += mul_transpose(ctx.jacobian, &self.z, dq);
        Ok(StepInfo {
            flops,
            damping: Some(self.lambda),
            damped_values: damped,
            sigma_min,
            ..Default::default()
        })
    }
}
