//! Jacobian transpose: `dq = alpha J^T e`.

use super::{IkError, IkSolver, StepContext, StepInfo};
use crate::linalg::{clamp_max_abs, mul, mul_transpose};

/// Jacobian-transpose solver. The step length `alpha = <e, J J^T e> / ||J J^T e||^2` minimises
/// the linearised error along `J^T e` (Buss 2004); the step is then clamped to `gamma_max`.
#[derive(Debug, Clone, Default)]
pub struct TransposeSolver {
    jje: Vec<f64>,
}

impl IkSolver for TransposeSolver {
    fn name(&self) -> &'static str {
        "transpose"
    }

    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        let (m, n) = ctx.jacobian.shape();
        self.jje.resize(m, 0.0);
        let mut flops = mul_transpose(ctx.jacobian, ctx.error, dq);
        flops += mul(ctx.jacobian, dq, &mut self.jje);
        let num: f64 = ctx.error.iter().zip(&self.jje).map(|(a, b)| a * b).sum();
        let den: f64 = self.jje.iter().map(|v| v * v).sum();
        flops += (4 * m + 1 + n) as u64;
        let alpha = if den > 0.0 { num / den } else { 0.0 };
        dq.iter_mut().for_each(|v| *v *= alpha);
        clamp_max_abs(dq, ctx.gamma_max);
        Ok(StepInfo {
            flops,
            ..Default::default()
        })
    }
}
