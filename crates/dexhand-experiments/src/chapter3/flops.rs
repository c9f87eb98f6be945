//! `flops` (thesis Tables 3.2, 3.3): operation counts (one `+ - x / sqrt` = 1 flop, as
//! reported by the solvers' [`StepInfo::flops`]) and measured times of one SDLS step with a
//! full SVD against the reduced method (Alg. 4: the thesis's variant and dexhand's exact one)
//! for a controlled number `d` of damped singular values.
//!
//! Tasks: a square, full-rank extended system `A = [J; s Ne^T]` (the task Jacobian stacked on
//! its null-space basis, row k scaled by `s (0.5 + k / r)` with `s` the mean singular value of `J`): 6 x 6 for the index
//! finger with the wrist at its start configuration, 24 x 24 for the whole hand at the sphere
//! grasp. The counts depend on the dimensions and on `d`, not on the entries, so a full-rank
//! stand-in for `[J; J_add]` (whose joint-limit rows vanish when no joint is near a limit)
//! is used. The error vector is built on the exact SVD of `A`: `e = sum_i c_i u_i` with
//! `c_i = 3 gamma_i sigma_i / ||v_i||_inf` for the `d` smallest values (clamped: their
//! `||phi_i||_inf = 3 gamma_i`) and `0.3 gamma_i sigma_i / ||v_i||_inf` for the others
//! (unclamped), with SDLS's `gamma_i = gamma_max min(1, N_i / M_i)` over 3-row blocks.
//! The solvers are called directly ([`IkSolver::step`] on a hand-built [`StepContext`]); the
//! damped count they report is recorded next to the requested `d`. Times are medians of
//! `budget.timing_repeats` calls (noisy: a shared machine).

use super::{Budget, ExperimentError, ModelSource};
use dexhand::ik::{IkMethod, IkSettings, IkSolver, ReducedVariant, StepContext, StepInfo};
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::HandModel;
use dexhand::HandData;
use nalgebra::DMatrix;
use std::time::Instant;

/// The thesis's Table 3.2 (6 x 6): `(d, gain %)`.
pub const THESIS_TABLE_3_2: [(usize, f64); 4] = [(0, 86.58), (1, 67.78), (2, 48.99), (3, 22.26)];
/// The thesis's Table 3.3 (24 x 24): `(d, gain %)`.
pub const THESIS_TABLE_3_3: [(usize, f64); 8] = [
    (0, 84.13),
    (1, 77.54),
    (3, 64.34),
    (5, 51.15),
    (7, 37.95),
    (9, 24.76),
    (10, 18.16),
    (11, 11.57),
];

/// One row: a task with `d` damped values.
#[derive(Debug, Clone, PartialEq)]
pub struct FlopsRow {
    /// Requested damped values.
    pub d: usize,
    /// Damped values SDLS reported.
    pub sdls_damped: usize,
    /// Damped values the reduced (thesis) method reported.
    pub reduced_damped: usize,
    /// Values the reduced (thesis) method estimated.
    pub reduced_estimated: usize,
    /// Values the exact reduced method estimated.
    pub exact_estimated: usize,
    /// Flops of SDLS (full SVD).
    pub sdls_flops: u64,
    /// Flops of the reduced method (thesis variant).
    pub reduced_flops: u64,
    /// Flops of the exact reduced variant.
    pub exact_flops: u64,
    /// `100 (sdls - reduced) / sdls` (Eq. 3.91).
    pub gain_percent: f64,
    /// Same for the exact variant.
    pub exact_gain_percent: f64,
    /// The thesis's gain for this `d`, if printed.
    pub thesis_gain_percent: Option<f64>,
    /// Median time of one step (s): SDLS, reduced, exact.
    pub times: [f64; 3],
    /// `max |dq_reduced - dq_sdls|` (rad) and the same for the exact variant.
    pub step_difference: [f64; 2],
}

/// One task size.
#[derive(Debug, Clone, PartialEq)]
pub struct FlopsTable {
    /// What the task is.
    pub label: String,
    /// `m = n`.
    pub size: usize,
    /// `k` of the reduced methods.
    pub k: usize,
    /// Rows by `d`.
    pub rows: Vec<FlopsRow>,
}

/// The result of `flops`.
#[derive(Debug, Clone, PartialEq)]
pub struct FlopsResult {
    /// 6 x 6 and 24 x 24.
    pub tables: Vec<FlopsTable>,
}

impl FlopsResult {
    /// Key figures.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "flop_convention": "one + - x / sqrt = 1 flop (StepInfo.flops); the SVD is the eigendecomposition of A A^T (Householder tridiagonalisation + implicit QL)",
            "timing": "median of repeated calls with std::time::Instant; noisy on a shared machine",
            "tables": self.tables.iter().map(|t| serde_json::json!({
                "label": t.label, "size": t.size, "k": t.k,
                "rows": t.rows.iter().map(|r| serde_json::json!({
                    "d": r.d, "sdls_damped": r.sdls_damped, "reduced_damped": r.reduced_damped,
                    "reduced_estimated": r.reduced_estimated, "exact_estimated": r.exact_estimated,
                    "sdls_flops": r.sdls_flops, "reduced_flops": r.reduced_flops, "exact_flops": r.exact_flops,
                    "gain_percent": r.gain_percent, "exact_gain_percent": r.exact_gain_percent,
                    "thesis_gain_percent": r.thesis_gain_percent,
                    "time_s": {"sdls": r.times[0], "reduced": r.times[1], "exact": r.times[2]},
                    "time_gain_percent": 100.0 * (r.times[0] - r.times[1]) / r.times[0],
                    "step_difference_rad": {"reduced": r.step_difference[0], "exact": r.step_difference[1]},
                })).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        })
    }
}

/// The square stand-in `[J; s Ne^T]` of the extended system at `q`, all tips targeted.
fn square_system(
    model: &HandModel,
    q: &[f64],
) -> Result<(DMatrix<f64>, HandData), ExperimentError> {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q)?;
    compute_jacobians(model, &mut data);
    let j = data.jacobian_position.clone();
    let (m, n) = j.shape();
    let svd = j.clone().svd(false, false);
    let s = svd.singular_values.iter().sum::<f64>() / svd.singular_values.len() as f64;
    // the null space: right singular vectors beyond the rank (full V from J^T J)
    let full = (j.transpose() * &j).symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|a, b| full.eigenvalues[*a].total_cmp(&full.eigenvalues[*b]));
    let mut a = DMatrix::zeros(n, n);
    a.rows_mut(0, m).copy_from(&j);
    // distinct scales s_k = s (0.5 + k / r): equal scales would make the extra singular values
    // exactly degenerate, where SDLS depends on the basis and the damped count is ill-defined
    let r = n - m;
    for (k, &c) in order.iter().take(r).enumerate() {
        let s_k = s * (0.5 + k as f64 / r as f64);
        for col in 0..n {
            a[(m + k, col)] = s_k * full.eigenvectors[(col, c)];
        }
    }
    Ok((a, data))
}

/// `e` with the `d` smallest components clamped (see the module doc).
pub fn error_with_damped(a: &DMatrix<f64>, d: usize, gamma_max: f64) -> Vec<f64> {
    let (m, n) = a.shape();
    let svd = a.clone().svd(true, true);
    let u = svd.u.expect("u");
    let vt = svd.v_t.expect("v_t");
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|x, y| svd.singular_values[*x].total_cmp(&svd.singular_values[*y]));
    let rho: Vec<f64> = (0..n)
        .map(|c| (0..m / 3).map(|b| a.view((3 * b, c), (3, 1)).norm()).sum())
        .collect();
    let mut e = vec![0.0; m];
    for (rank, &i) in order.iter().enumerate() {
        let s = svd.singular_values[i];
        let ui = u.column(i);
        let vi = vt.row(i);
        let big_n: f64 = (0..m / 3).map(|b| ui.rows(3 * b, 3).norm()).sum();
        let big_m: f64 = (0..n).map(|c| vi[c].abs() * rho[c]).sum::<f64>() / s;
        let gamma = gamma_max * (big_n / big_m).min(1.0);
        let vinf = vi.iter().fold(0.0f64, |x, v| x.max(v.abs()));
        let factor = if rank < d { 3.0 } else { 0.3 };
        let c = factor * gamma * s / vinf;
        for r in 0..m {
            e[r] += c * ui[r];
        }
    }
    e
}

fn timed(
    solver: &mut dexhand::ik::AnySolver,
    ctx: &StepContext,
    dq: &mut [f64],
    repeats: usize,
) -> Result<(StepInfo, f64), ExperimentError> {
    let info = solver.step(ctx, dq)?;
    let mut times = Vec::with_capacity(repeats);
    let mut scratch = vec![0.0; dq.len()];
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        solver.step(ctx, &mut scratch)?;
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok((info, times[times.len() / 2]))
}

/// One table: for each `d` in `ds`, the three methods on `a` with `e(d)`.
#[allow(clippy::too_many_arguments)]
fn table(
    label: &str,
    model: &HandModel,
    data: &HandData,
    q: &[f64],
    a: &DMatrix<f64>,
    ds: &[usize],
    k: usize,
    thesis: &[(usize, f64)],
    budget: &Budget,
) -> Result<FlopsTable, ExperimentError> {
    let n = a.ncols();
    let gamma_max = std::f64::consts::FRAC_PI_4;
    // SDLS's end-effector blocks: the rows of `a` in threes
    let m = a.nrows();
    let (blocks, row_blocks) =
        dexhand::ik::position_blocks(&(0..m / 3).collect::<Vec<_>>(), &vec![1.0; m / 3]);
    let active = vec![true; n];
    let mut rows = Vec::new();
    for &d in ds {
        let e = error_with_damped(a, d, gamma_max);
        let ctx = StepContext {
            model,
            data,
            q,
            jacobian: a,
            error: &e,
            blocks: &blocks,
            row_blocks: &row_blocks,
            active: &active,
            gamma_max,
            orientation_scale: IkSettings::default().orientation_scale,
        };
        let mut dq = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut infos = [StepInfo::default(); 3];
        let mut times = [0.0; 3];
        let methods = [
            IkMethod::Sdls,
            IkMethod::ReducedSdls {
                variant: ReducedVariant::Thesis,
                iterations: k,
            },
            IkMethod::ReducedSdls {
                variant: ReducedVariant::Exact,
                iterations: k,
            },
        ];
        for (i, m) in methods.iter().enumerate() {
            let mut solver = m.build()?;
            let (info, t) = timed(&mut solver, &ctx, &mut dq[i], budget.timing_repeats)?;
            infos[i] = info;
            times[i] = t;
        }
        let diff = |x: &[f64], y: &[f64]| {
            x.iter()
                .zip(y)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let gain = |f: u64| 100.0 * (infos[0].flops as f64 - f as f64) / infos[0].flops as f64;
        rows.push(FlopsRow {
            d,
            sdls_damped: infos[0].damped_values,
            reduced_damped: infos[1].damped_values,
            reduced_estimated: infos[1].estimated_values,
            exact_estimated: infos[2].estimated_values,
            sdls_flops: infos[0].flops,
            reduced_flops: infos[1].flops,
            exact_flops: infos[2].flops,
            gain_percent: gain(infos[1].flops),
            exact_gain_percent: gain(infos[2].flops),
            thesis_gain_percent: thesis.iter().find(|(x, _)| *x == d).map(|(_, g)| *g),
            times,
            step_difference: [diff(&dq[1], &dq[0]), diff(&dq[2], &dq[0])],
        });
    }
    Ok(FlopsTable {
        label: label.to_string(),
        size: n,
        k,
        rows,
    })
}

/// Runs Tables 3.2 (6 x 6, d = 0..3, k = 3) and 3.3 (24 x 24, d = 0..11, k = 7).
///
/// # Errors
/// [`ExperimentError`].
pub fn run_flops(
    source: ModelSource,
    budget: &Budget,
    progress: &mut dyn FnMut(f64),
) -> Result<FlopsResult, ExperimentError> {
    let index = super::index::IndexTask::new(source, true)?;
    let (a6, d6) = square_system(&index.model, &index.start)?;
    let t6 = table(
        "index + wrist, 6 x 6 (Table 3.2)",
        &index.model,
        &d6,
        &index.start,
        &a6,
        &[0, 1, 2, 3],
        3,
        &THESIS_TABLE_3_2,
        budget,
    )?;
    progress(0.3);
    let grasp = super::grasp_sphere::SphereGrasp::new(source)?;
    let (a24, d24) = square_system(&grasp.model, &grasp.grasp_q)?;
    let ds: Vec<usize> = (0..=11).collect();
    let t24 = table(
        "whole hand, 24 x 24 (Table 3.3)",
        &grasp.model,
        &d24,
        &grasp.grasp_q,
        &a24,
        &ds,
        7,
        &THESIS_TABLE_3_3,
        budget,
    )?;
    progress(1.0);
    Ok(FlopsResult {
        tables: vec![t6, t24],
    })
}
