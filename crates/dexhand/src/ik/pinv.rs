//! Pseudoinverse by SVD, truncated below a threshold.

use super::{IkError, IkSolver, StepContext, StepInfo};
use crate::linalg::GramSvd;

/// `dq = sum_{sigma_i >= t sigma_max} sigma_i^-1 (u_i . e) v_i`, the SVD from
/// [`GramSvd::compute_blocked`] (eigenpairs of `J J^T`, from the tree structure when the
/// rows are a tree's end-effector blocks). No step clamp: this is the plain method.
#[derive(Debug, Clone)]
pub struct PseudoinverseSolver {
    truncation: f64,
    svd: GramSvd,
}

impl PseudoinverseSolver {
    /// With the relative truncation threshold `t`.
    pub fn new(truncation: f64) -> Self {
        Self {
            truncation,
            svd: GramSvd::new(0, 0),
        }
    }
}

impl IkSolver for PseudoinverseSolver {
    fn name(&self) -> &'static str {
        "pinv"
    }

    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        if self.svd.shape() != ctx.jacobian.shape() {
            let (m, n) = ctx.jacobian.shape();
            self.svd = GramSvd::new(m, n);
        }
        self.svd
            .compute_blocked(ctx.jacobian, ctx.row_blocks)
            .map_err(IkError::numerical("pinv"))?;
        let mut flops = self.svd.flops();
        let (m, n) = ctx.jacobian.shape();
        dq.fill(0.0);
        let smax = self.svd.sigma.first().copied().unwrap_or(0.0);
        let mut smin = smax;
        for i in 0..self.svd.sigma.len() {
            let s = self.svd.sigma[i];
            if s <= self.truncation * smax || s == 0.0 {
                continue;
            }
            smin = smin.min(s);
            let a: f64 = (0..m)
                .map(|r| self.svd.u[(r, i)] * ctx.error[r])
                .sum::<f64>()
                / s;
            for j in 0..n {
                dq[j] += a * self.svd.v[(j, i)];
            }
            flops += (2 * m + 1 + 2 * n) as u64;
        }
        Ok(StepInfo {
            flops,
            sigma_min: self.svd.sigma.last().copied(),
            ..Default::default()
        })
    }
}
