//! Extended SDLS with joint-limit avoidance (thesis sec. 3.4.2, Eq. 3.84-3.86).

use super::dls::dense_start;
use super::reduced_sdls::{ReducedCore, ReducedVariant};
use super::{sdls_combine, BlockKind, IkError, IkSolver, SdlsTriples, StepContext, StepInfo};
use crate::error::{check_range, InputError, Range};
use crate::kinematics::jacobian_derivative_contraction;
use crate::linalg::{
    mul, GramSvd, LinalgError, OrthonormalComplement, SvdEstimate, SvdEstimateSettings,
};
use nalgebra::{DMatrix, Vector3};

/// The joint-limit-avoidance task (Eq. 3.85, 3.86).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JlaSettings {
    /// Norm order `p` of `psi` (thesis: 2; 4 and 6 in the norm study). `>= 2`.
    pub p: f64,
    /// Margin `tau` (rad) inside each limit where the weight ramps up. Default 6 deg.
    pub tau: f64,
    /// Largest weight `K_max`. Default 10.
    pub k_max: f64,
    /// Gain `c` of the extra rows' target `J_add dq = -c g` (the thesis never states the
    /// right-hand side). Default 0.3.
    pub gain: f64,
}

impl Default for JlaSettings {
    fn default() -> Self {
        Self {
            p: 2.0,
            tau: 6f64.to_radians(),
            k_max: 10.0,
            gain: 0.3,
        }
    }
}

impl JlaSettings {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`InputError::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), InputError> {
        check_range("p", self.p, Range::at_least(2.0))?;
        check_range("tau", self.tau, Range::above(0.0).unit("rad"))?;
        check_range("k_max", self.k_max, Range::at_least(0.0))?;
        check_range("gain", self.gain, Range::at_least(0.0))?;
        Ok(())
    }

    /// The weight `K_i` of Eq. 3.86 (its third case read `lower <= theta <= lower + tau`):
    /// 0 in the middle, a cosine ramp over the last `tau` before each limit, `K_max` beyond.
    pub fn weight(&self, theta: f64, lower: f64, upper: f64) -> f64 {
        let ramp = |d: f64| 0.5 * self.k_max * (1.0 + (std::f64::consts::PI * d / self.tau).cos());
        if theta > upper || theta < lower {
            self.k_max
        } else if theta >= upper - self.tau {
            ramp(upper - theta).max(if theta <= lower + self.tau {
                ramp(theta - lower)
            } else {
                0.0
            })
        } else if theta <= lower + self.tau {
            ramp(theta - lower)
        } else {
            0.0
        }
    }

    /// `psi = sum_i K_i |(theta_i - mid_i) / (upper_i - lower_i)|^p` (Eq. 3.85).
    pub fn objective(&self, q: &[f64], lower: &[f64], upper: &[f64]) -> f64 {
        (0..q.len())
            .map(|i| {
                let range = upper[i] - lower[i];
                if range <= 0.0 {
                    return 0.0;
                }
                let x = (q[i] - 0.5 * (lower[i] + upper[i])) / range;
                self.weight(q[i], lower[i], upper[i]) * x.abs().powf(self.p)
            })
            .sum()
    }
}

/// How the extended system is decomposed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExtendedSvd {
    /// Full SVD (eigenpairs of `J_e J_e^T`), then SDLS.
    Full,
    /// Alg. 3 estimates of every singular triple with `iterations` inverse iterations, then
    /// SDLS on the estimates (the thesis's "ESDLS with Alg. 3 for k = ...").
    Estimated {
        /// `k`.
        iterations: usize,
    },
    /// The reduced solve (Alg. 4) on the extended system.
    Reduced {
        /// Stopping rule.
        variant: ReducedVariant,
        /// `k`.
        iterations: usize,
    },
}

/// Extended SDLS (Eq. 3.84-3.86) as docs/DESIGN.md reads it. With `Ne` (`n x r`, `r = n - m`) an
/// orthonormal basis of the null space of `J` (the Householder complement of the right
/// singular vectors of `J` with `sigma > 1e-7 sigma_max`; any basis gives the same step),
/// `psi` of Eq. 3.85 with `K_i` treated as a weight (not differentiated), the optimality
/// condition `g = Ne^T grad psi` (`r` values) and the extra rows `J_add = dg/dq`, where the
/// basis moves by the minimal rotation `dNe/dq_j = -J^+ (dJ/dq_j) Ne`:
/// `J_add[:, j] = -Ne^T (dJ/dq_j)^T (J^+)^T grad psi + h_j Ne[j, :]^T`, `h = diag(hess psi)`.
/// The extended system `[J; J_add] dq = [e; -c g]` is solved by SDLS with the extra rows as
/// one more block. `g` and `J_add` come from the same `Ne` in the same iteration, so the step
/// does not depend on the choice of basis. JLA alone does not keep joints inside their
/// limits: the driver enforces them (see [`super::LimitHandling`]).
#[derive(Debug, Clone)]
pub struct ExtendedSdlsSolver {
    jla: JlaSettings,
    svd_mode: ExtendedSvd,
    dims: (usize, usize),
    range: GramSvd,
    complement: OrthonormalComplement,
    ne: DMatrix<f64>,
    grad: Vec<f64>,
    hess: Vec<f64>,
    g: Vec<f64>,
    y: Vec<f64>,
    w: Vec<f64>,
    c: Vec<f64>,
    lin: Vec<Vector3<f64>>,
    ang: Vec<Vector3<f64>>,
    sums: Vec<Vector3<f64>>,
    hess_w: DMatrix<f64>,
    je: DMatrix<f64>,
    ee: Vec<f64>,
    blocks: Vec<(usize, usize)>,
    svd: GramSvd,
    estimate: SvdEstimate,
    reduced: ReducedCore,
    rho: Vec<f64>,
    start: Vec<f64>,
    joint_start: Vec<f64>,
}

impl ExtendedSdlsSolver {
    /// See [`super::IkMethod::ExtendedSdls`].
    pub fn new(jla: JlaSettings, svd: ExtendedSvd) -> Self {
        Self {
            jla,
            svd_mode: svd,
            dims: (usize::MAX, 0),
            range: GramSvd::new(0, 0),
            complement: OrthonormalComplement::new(0, 0),
            ne: DMatrix::zeros(0, 0),
            grad: Vec::new(),
            hess: Vec::new(),
            g: Vec::new(),
            y: Vec::new(),
            w: Vec::new(),
            c: Vec::new(),
            lin: Vec::new(),
            ang: Vec::new(),
            sums: Vec::new(),
            hess_w: DMatrix::zeros(0, 0),
            je: DMatrix::zeros(0, 0),
            ee: Vec::new(),
            blocks: Vec::new(),
            svd: GramSvd::new(0, 0),
            estimate: SvdEstimate::new(0, 0, SvdEstimateSettings::default()),
            reduced: ReducedCore::new(0, 0),
            rho: Vec::new(),
            start: Vec::new(),
            joint_start: Vec::new(),
        }
    }

    fn ensure(&mut self, m: usize, n: usize, n_tips: usize, row_blocks: &[(usize, usize)]) {
        // the end-effector blocks, then the joint-limit rows as one more block
        let r = n.saturating_sub(m);
        self.blocks.clear();
        self.blocks.extend_from_slice(row_blocks);
        if r > 0 {
            self.blocks.push((m, r));
        }
        if self.dims == (m, n) {
            return;
        }
        self.dims = (m, n);
        let me = m + r;
        self.range = GramSvd::new(m, n);
        self.complement = OrthonormalComplement::new(n, m.min(n));
        self.ne = DMatrix::zeros(n, r);
        self.grad = vec![0.0; n];
        self.hess = vec![0.0; n];
        self.g = vec![0.0; r];
        self.y = vec![0.0; n];
        self.w = vec![0.0; m];
        self.c = vec![0.0; n];
        self.lin = vec![Vector3::zeros(); n_tips];
        self.ang = vec![Vector3::zeros(); n_tips];
        self.sums = vec![Vector3::zeros(); 2 * n];
        self.hess_w = DMatrix::zeros(n, n);
        self.je = DMatrix::zeros(me, n);
        self.ee = vec![0.0; me];
        self.svd = GramSvd::new(me, n);
        let iterations = match self.svd_mode {
            ExtendedSvd::Estimated { iterations } => iterations,
            _ => 3,
        };
        self.estimate = SvdEstimate::new(
            me,
            n,
            SvdEstimateSettings {
                iterations,
                warm_start: false,
            },
        );
        self.reduced = ReducedCore::new(me, n);
        self.rho = vec![0.0; n];
        self.start = vec![0.0; me];
        self.joint_start = vec![0.0; n];
        dense_start(&mut self.joint_start);
    }

    /// The extended system of the last step: `[J; J_add]` and `[e; -c g]`.
    pub fn extended_system(&self) -> (&DMatrix<f64>, &[f64]) {
        (&self.je, &self.ee)
    }

    /// The null-space basis `Ne` of the last step.
    pub fn null_space(&self) -> &DMatrix<f64> {
        &self.ne
    }

    /// Builds `[J; J_add]`, `[e; -c g]` for the step from `ctx`; `rotation` (if given, `r x r`
    /// orthogonal) replaces `Ne` by `Ne R` (to test basis independence).
    ///
    /// # Errors
    /// [`LinalgError`] only for non-finite data.
    pub fn build_extended(
        &mut self,
        ctx: &StepContext,
        rotation: Option<&DMatrix<f64>>,
    ) -> Result<u64, LinalgError> {
        let (m, n) = ctx.jacobian.shape();
        self.ensure(m, n, ctx.model.n_tips(), ctx.row_blocks);
        let r = n.saturating_sub(m);
        let j = ctx.jacobian;
        if r == 0 {
            // no redundancy: no extra rows, the task alone
            self.je.copy_from(j);
            self.ee.copy_from_slice(ctx.error);
            return Ok(0);
        }
        // the range of J^T: the right singular vectors of J with sigma > 1e-7 sigma_max (the
        // far side of the SVD from J J^T, from the tree's structure); the null space of J:
        // an orthonormal basis of their complement, by Householder reflections
        self.range.compute_blocked(j, ctx.row_blocks)?;
        let mut flops = self.range.flops();
        let rank = (0..m)
            .take_while(|&i| self.range.v.column(i).iter().any(|x| *x != 0.0))
            .count();
        self.complement.compute(&self.range.v, rank, &mut self.ne);
        flops += self.complement.flops();
        if let Some(rot) = rotation {
            let rotated = &self.ne * rot;
            self.ne.copy_from(&rotated);
        }
        // grad and diagonal Hessian of psi, K_i as a weight (coupled ranges; none for an
        // unbounded continuous joint)
        let (lower, upper) = (ctx.model.coupled_lower(), ctx.model.coupled_upper());
        let p = self.jla.p;
        for i in 0..n {
            let range = upper[i] - lower[i];
            if !(ctx.active[i] && range.is_finite() && range > 0.0) {
                self.grad[i] = 0.0;
                self.hess[i] = 0.0;
                continue;
            }
            let x = (ctx.q[i] - 0.5 * (lower[i] + upper[i])) / range;
            let k = self.jla.weight(ctx.q[i], lower[i], upper[i]);
            self.grad[i] = k * p * x.abs().powf(p - 1.0) * x.signum() / range;
            self.hess[i] = k * p * (p - 1.0) * x.abs().powf(p - 2.0) / (range * range);
        }
        flops += (12 * n) as u64;
        // g = Ne^T grad (slices: the same sums in the same order as column iterators)
        let ne = self.ne.as_slice();
        for k in 0..r {
            self.g[k] = ne[k * n..(k + 1) * n]
                .iter()
                .zip(&self.grad)
                .map(|(a, b)| a * b)
                .sum();
        }
        flops += (2 * n * r) as u64;
        // w = (J^+)^T grad = J y, y = sum_i (v_i . grad) / sigma_i^2 v_i over the range of J^T
        self.y.fill(0.0);
        for i in 0..rank {
            let vi = &self.range.v.as_slice()[i * n..(i + 1) * n];
            let l = self.range.sigma[i] * self.range.sigma[i];
            let a = vi.iter().zip(&self.grad).map(|(a, b)| a * b).sum::<f64>() / l;
            for (yj, v) in self.y.iter_mut().zip(vi) {
                *yj += a * v;
            }
            flops += (4 * n + 2) as u64;
        }
        flops += mul(j, &self.y, &mut self.w);
        // extended rows
        self.je.fill(0.0);
        let me = m + r;
        for (dst, src) in self
            .je
            .as_mut_slice()
            .chunks_exact_mut(me)
            .zip(j.as_slice().chunks_exact(m))
        {
            dst[..m].copy_from_slice(src);
        }
        // the task's covectors per tip: w over its rows, times the rows' weights
        self.lin.fill(Vector3::zeros());
        self.ang.fill(Vector3::zeros());
        for b in ctx.blocks {
            let (t, st, wb) = (b.tip, b.start, b.weight);
            let wl = wb * ctx.orientation_scale;
            self.lin[t] = wb * Vector3::new(self.w[st], self.w[st + 1], self.w[st + 2]);
            match b.kind {
                BlockKind::Position => {}
                BlockKind::Pose => {
                    self.ang[t] = wl * Vector3::new(self.w[st + 3], self.w[st + 4], self.w[st + 5]);
                }
                BlockKind::Direction { basis, .. } => {
                    self.ang[t] = wl * (basis[0] * self.w[st + 3] + basis[1] * self.w[st + 4]);
                }
            }
        }
        // hess_w[(col, j)] = w^T dJ_task[:, col]/dq_j, the rows' own turn left out (below)
        jacobian_derivative_contraction(
            ctx.model,
            ctx.data,
            &self.lin,
            &self.ang,
            &mut self.sums,
            &mut self.hess_w,
        );
        flops += (n * (n + 12 * ctx.model.n_tips())) as u64;
        for jj in 0..n {
            if !ctx.active[jj] {
                continue;
            }
            // c = (dJ_task/dq_j)^T w over the task rows (weighted, inactive columns zero)
            self.c
                .copy_from_slice(&self.hess_w.as_slice()[jj * n..(jj + 1) * n]);
            for b in ctx.blocks {
                // the rows b_k^T J_w of a direction block turn with d: d(b_k)/dq_j is
                // -(b_k . d') d (mod turns within the plane, which keep the row space and so
                // the null space), with d' = w_j x d: c gets -(ww . d') (d . J_w[:, col])
                if let BlockKind::Direction { direction, basis } = b.kind {
                    let (t, st) = (b.tip, b.start);
                    let wl = b.weight * ctx.orientation_scale;
                    let ww = basis[0] * self.w[st + 3] + basis[1] * self.w[st + 4];
                    let jw = &ctx.data.jacobian_orientation;
                    let col3 = |c: usize| {
                        Vector3::new(jw[(3 * t, c)], jw[(3 * t + 1, c)], jw[(3 * t + 2, c)])
                    };
                    let a = wl * ww.dot(&col3(jj).cross(&direction));
                    for col in 0..n {
                        self.c[col] -= a * direction.dot(&col3(col));
                    }
                    flops += (8 * n + 20) as u64;
                }
            }
            for col in 0..n {
                if !ctx.active[col] {
                    self.c[col] = 0.0;
                }
            }
            let ne = self.ne.as_slice();
            for k in 0..r {
                let nk = &ne[k * n..(k + 1) * n];
                let dot: f64 = nk.iter().zip(&self.c).map(|(a, b)| a * b).sum();
                self.je[(m + k, jj)] = -dot + self.hess[jj] * nk[jj];
            }
            flops += (r * (2 * n + 2)) as u64;
        }
        self.ee[..m].copy_from_slice(ctx.error);
        for k in 0..r {
            self.ee[m + k] = -self.jla.gain * self.g[k];
        }
        Ok(flops + r as u64)
    }

    /// The start vector of the reduced solve's inverse iterations on the extended system:
    /// the fixed dense start on the task rows and, on the joint-limit rows, `Ne^T s` for a
    /// fixed dense joint-space vector `s`, scaled to the norm the fixed start has there.
    ///
    /// **Why.** `Ne` is any orthonormal basis of the null space of `J` (an eigensolver of
    /// `J^T J` returns one of its `r`-fold zero eigenvalue, moving with rounding-level changes
    /// of its input; a Householder complement, one that depends on the range basis). The
    /// extended step is independent of the basis when its singular triples are exact (full
    /// SVD; test `extended_step_is_independent_of_the_null_space_basis`), but the reduced
    /// solve stops its inverse iterations after `k` of them (3 by default), from a start
    /// vector: a start fixed in the coordinates of `Ne` makes the estimates, and so the step,
    /// depend on the basis (by 14 % of a thesis step, Alg. 4 with `k = 3`: docs/BENCHMARKS.md
    /// section 8). `Ne^T s` turns with the basis (`(Ne R)^T s = R^T Ne^T s`), so every
    /// iterate does, and the estimates and the step do not depend on it. (The closed loop
    /// still takes other postures after other rounding-level changes of the step:
    /// docs/DESIGN.md section 4, "Sensitivity".)
    fn equivariant_start(&mut self) {
        let (m, n) = self.dims;
        let r = n.saturating_sub(m);
        dense_start(&mut self.start);
        if r == 0 {
            return;
        }
        let block = self.start[m..].iter().map(|v| v * v).sum::<f64>().sqrt();
        let ne = self.ne.as_slice();
        let mut norm2 = 0.0;
        for k in 0..r {
            let z: f64 = ne[k * n..(k + 1) * n]
                .iter()
                .zip(&self.joint_start)
                .map(|(a, b)| a * b)
                .sum();
            self.start[m + k] = z;
            norm2 += z * z;
        }
        // |s| = 1; a null space orthogonal to s (not met generically) keeps the fixed start
        if norm2 > 1e-16 {
            let scale = block / norm2.sqrt();
            self.start[m..].iter_mut().for_each(|v| *v *= scale);
        } else {
            dense_start(&mut self.start);
        }
    }

    fn solve_extended(&mut self, gamma_max: f64, dq: &mut [f64]) -> Result<StepInfo, LinalgError> {
        let mut info = StepInfo::default();
        // the SDLS combination of `count` singular triples of the extended system
        let (je, ee, blocks, rho) = (&self.je, &self.ee, &self.blocks, &mut self.rho);
        let mut combine =
            |sigma: &[f64], u: &DMatrix<f64>, v: &DMatrix<f64>, count, dq: &mut [f64]| {
                let triples = SdlsTriples {
                    sigma,
                    u,
                    v,
                    count,
                    jacobian: je,
                    error: ee,
                    blocks,
                    gamma_max,
                };
                sdls_combine(&triples, rho, dq)
            };
        match self.svd_mode {
            ExtendedSvd::Full => {
                self.svd.compute(je)?;
                let count = self.svd.sigma.len();
                let (f, d) = combine(&self.svd.sigma, &self.svd.u, &self.svd.v, count, dq);
                info.flops = f + self.svd.flops();
                info.damped_values = d;
                info.sigma_min = self.svd.sigma.last().copied();
            }
            ExtendedSvd::Estimated { .. } => {
                self.estimate.compute(je, None)?;
                let count = self.estimate.count();
                let (f, d) = combine(
                    &self.estimate.sigma,
                    &self.estimate.u,
                    &self.estimate.v,
                    count,
                    dq,
                );
                info.flops = f + self.estimate.flops();
                info.damped_values = d;
                info.estimated_values = count;
                info.sigma_min = self.estimate.sigma.first().copied();
            }
            ExtendedSvd::Reduced {
                variant,
                iterations,
            } => {
                self.equivariant_start();
                info = self.reduced.step(
                    variant,
                    iterations,
                    &self.je,
                    &self.ee,
                    &self.blocks,
                    gamma_max,
                    Some(&self.start),
                    dq,
                )?;
                info.flops += (2 * self.ne.len() + 4 * self.start.len()) as u64;
            }
        }
        Ok(info)
    }
}

impl IkSolver for ExtendedSdlsSolver {
    fn name(&self) -> &'static str {
        match self.svd_mode {
            ExtendedSvd::Full => "esdls",
            ExtendedSvd::Estimated { .. } => "esdls-estimate",
            ExtendedSvd::Reduced { .. } => "reduced-esdls",
        }
    }

    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        let numerical = IkError::numerical("esdls");
        let build = self.build_extended(ctx, None).map_err(numerical)?;
        let mut info = self.solve_extended(ctx.gamma_max, dq).map_err(numerical)?;
        info.flops += build;
        Ok(info)
    }
}

impl ExtendedSdlsSolver {
    /// One step with the null-space basis rotated by `rotation` (`r x r` orthogonal): for
    /// testing that the step does not depend on the basis.
    ///
    /// # Errors
    /// As [`IkSolver::step`].
    pub fn step_with_rotation(
        &mut self,
        ctx: &StepContext,
        rotation: &DMatrix<f64>,
        dq: &mut [f64],
    ) -> Result<StepInfo, IkError> {
        let numerical = IkError::numerical("esdls");
        self.build_extended(ctx, Some(rotation))
            .map_err(numerical)?;
        self.solve_extended(ctx.gamma_max, dq).map_err(numerical)
    }
}
