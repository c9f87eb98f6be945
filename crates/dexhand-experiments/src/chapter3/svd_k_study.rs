//! `svd-k-study` (thesis Table 3.1): the accuracy of Alg. 3 (inverse iteration with
//! deflation, `k` iterations per value) on the extended Jacobian `[J; J_add]` of ESDLS.
//!
//! - 6 x 6: the index finger (with wrist) at the configuration ESDLS (full SVD) reaches after
//!   `budget.max_iterations` steps toward the unreachable target (the thesis's "singularity
//!   configuration", Fig. 3.6b).
//! - 24 x 24: the whole hand at the open hand (all joints 0, clamped into the limits), five
//!   tips targeted; there many joints sit on a limit, so the joint-limit rows are active.
//!
//! The reference is nalgebra's SVD (an independent code path). Two reconstruction errors
//! are reported: the thesis's `||J||_F - ||J_hat||_F` (a difference of Frobenius norms, which
//! can be small while the matrices differ), and the Frobenius norm of the difference
//! `||J - J_hat||_F`, with `J_hat = sum sigma_i u_i v_i^T` (Eq. 3.90).

use super::grasp_sphere::SphereGrasp;
use super::index::IndexTask;
use super::{run_traced, scenario_settings, Budget, ExperimentError, ModelSource};
use dexhand::ik::{ExtendedSdlsSolver, ExtendedSvd, IkMethod, JlaSettings, StepContext, Targets};
use dexhand::kinematics::{clamp_to_limits, compute_jacobians, forward_kinematics};
use dexhand::linalg::{SvdEstimate, SvdEstimateSettings};
use dexhand::model::HandModel;
use dexhand::HandData;
use nalgebra::DMatrix;

/// The values of `k` studied.
pub const KS: [usize; 8] = [1, 2, 3, 4, 5, 7, 10, 20];

/// The accuracy of one `k`.
#[derive(Debug, Clone, PartialEq)]
pub struct KRow {
    /// Inverse iterations per value.
    pub k: usize,
    /// Estimated singular values, descending.
    pub sigma: Vec<f64>,
    /// `max_i |sigma_hat_i - sigma_i|`.
    pub max_abs_error: f64,
    /// `max_i |sigma_hat_i - sigma_i| / sigma_i` over `sigma_i > 1e-9 sigma_max`.
    pub max_rel_error: f64,
    /// `| ||J||_F - ||J_hat||_F |` (the thesis's measure).
    pub frobenius_norm_difference: f64,
    /// `||J - J_hat||_F`.
    pub frobenius_of_difference: f64,
    /// Flops of the estimate.
    pub flops: u64,
}

/// The study on one matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixStudy {
    /// What the matrix is.
    pub label: String,
    /// The extended Jacobian.
    pub matrix: DMatrix<f64>,
    /// Reference singular values (nalgebra SVD), descending.
    pub sigma: Vec<f64>,
    /// One row per `k` of [`KS`].
    pub rows: Vec<KRow>,
}

/// The result of `svd-k-study`.
#[derive(Debug, Clone, PartialEq)]
pub struct SvdKStudyResult {
    /// 6 x 6 (index) and 24 x 24 (hand).
    pub studies: Vec<MatrixStudy>,
}

impl SvdKStudyResult {
    /// Key figures.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "reference": "nalgebra SVD",
            "norm_note": "frobenius_norm_difference = | ||J||_F - ||J_hat||_F | (the thesis's Table 3.1); frobenius_of_difference = ||J - J_hat||_F",
            "studies": self.studies.iter().map(|s| serde_json::json!({
                "label": s.label,
                "shape": [s.matrix.nrows(), s.matrix.ncols()],
                "sigma_reference": s.sigma,
                "rows": s.rows.iter().map(|r| serde_json::json!({
                    "k": r.k,
                    "sigma": r.sigma,
                    "max_abs_sigma_error": r.max_abs_error,
                    "max_rel_sigma_error": r.max_rel_error,
                    "frobenius_norm_difference": r.frobenius_norm_difference,
                    "frobenius_of_difference": r.frobenius_of_difference,
                    "flops": r.flops,
                })).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        })
    }
}

/// The extended system `[J; J_add]`, `[e; -c g]` ESDLS builds at `q` for `targets`
/// (weights 1, all joints active, errors clamped to `dx_max` = 3.5 mm as the driver does).
///
/// # Errors
/// [`ExperimentError`] for an invalid `q` or a failed decomposition.
pub fn extended_system(
    model: &HandModel,
    targets: &Targets,
    q: &[f64],
    jla: JlaSettings,
) -> Result<(DMatrix<f64>, Vec<f64>), ExperimentError> {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q)?;
    compute_jacobians(model, &mut data);
    let tips: Vec<usize> = targets.targeted().collect();
    let n = model.dof();
    let mut j = DMatrix::zeros(3 * tips.len(), n);
    let mut e = vec![0.0; 3 * tips.len()];
    for (b, &t) in tips.iter().enumerate() {
        let mut d = targets.position(t).expect("targeted") - data.tip_position(t);
        let len = d.norm();
        if len > 3.5e-3 {
            d *= 3.5e-3 / len;
        }
        for r in 0..3 {
            e[3 * b + r] = d[r];
            for c in 0..n {
                j[(3 * b + r, c)] = data.jacobian_position[(3 * t + r, c)];
            }
        }
    }
    let (blocks, row_blocks) = dexhand::ik::position_blocks(&tips, &vec![1.0; tips.len()]);
    let active = vec![true; n];
    let ctx = StepContext {
        model,
        data: &data,
        q,
        jacobian: &j,
        error: &e,
        blocks: &blocks,
        row_blocks: &row_blocks,
        active: &active,
        gamma_max: std::f64::consts::FRAC_PI_4,
        orientation_scale: dexhand::ik::IkSettings::default().orientation_scale,
    };
    let mut solver = ExtendedSdlsSolver::new(jla, ExtendedSvd::Full);
    solver.build_extended(&ctx, None)?;
    let (je, ee) = solver.extended_system();
    Ok((je.clone(), ee.to_vec()))
}

/// Singular values of `a`, descending (nalgebra).
pub fn reference_sigma(a: &DMatrix<f64>) -> Vec<f64> {
    let mut s: Vec<f64> = a
        .clone()
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    s.sort_by(|x, y| y.total_cmp(x));
    s
}

/// Alg. 3 on `a` for each `k` of `ks`, against `sigma_ref`.
///
/// # Errors
/// [`ExperimentError::Linalg`].
pub fn study_matrix(
    label: &str,
    a: &DMatrix<f64>,
    ks: &[usize],
) -> Result<MatrixStudy, ExperimentError> {
    let sigma = reference_sigma(a);
    let (m, n) = a.shape();
    let mut rows = Vec::new();
    for &k in ks {
        let mut est = SvdEstimate::new(
            m,
            n,
            SvdEstimateSettings {
                iterations: k,
                warm_start: false,
            },
        );
        est.compute(a, None)?;
        let c = est.count();
        let mut hat = DMatrix::zeros(m, n);
        for i in 0..c {
            hat += est.sigma[i] * est.u.column(i) * est.v.column(i).transpose();
        }
        let mut s: Vec<f64> = est.sigma[..c].to_vec();
        s.sort_by(|x, y| y.total_cmp(x));
        let smax = sigma.first().copied().unwrap_or(0.0);
        let mut max_abs: f64 = 0.0;
        let mut max_rel: f64 = 0.0;
        for (x, y) in s.iter().zip(&sigma) {
            max_abs = max_abs.max((x - y).abs());
            if *y > 1e-9 * smax {
                max_rel = max_rel.max((x - y).abs() / y);
            }
        }
        rows.push(KRow {
            k,
            sigma: s,
            max_abs_error: max_abs,
            max_rel_error: max_rel,
            frobenius_norm_difference: (a.norm() - hat.norm()).abs(),
            frobenius_of_difference: (a - &hat).norm(),
            flops: est.flops(),
        });
    }
    Ok(MatrixStudy {
        label: label.to_string(),
        matrix: a.clone(),
        sigma,
        rows,
    })
}

/// Runs the study on the 6 x 6 and the 24 x 24 extended Jacobians.
///
/// # Errors
/// [`ExperimentError`].
pub fn run_svd_k_study(
    source: ModelSource,
    budget: &Budget,
    progress: &mut dyn FnMut(f64),
) -> Result<SvdKStudyResult, ExperimentError> {
    let jla = JlaSettings::default();
    // 6 x 6 at the unreachable configuration reached by ESDLS
    let task = IndexTask::new(source, false)?;
    let targets = task.targets()?;
    let (_, q) = run_traced(
        &task.model,
        "ESDLS full SVD",
        IkMethod::ExtendedSdls {
            jla,
            svd: ExtendedSvd::Full,
        },
        scenario_settings(budget.max_iterations, true),
        &targets,
        &task.start,
    )?;
    let (a6, _) = extended_system(&task.model, &targets, &q, jla)?;
    let s6 = study_matrix(
        &format!(
            "index + wrist, 6 x 6, at the unreachable configuration ({} ESDLS steps)",
            budget.max_iterations
        ),
        &a6,
        &KS,
    )?;
    progress(0.5);
    // 24 x 24 at the open hand
    let grasp = SphereGrasp::new(source)?;
    let mut q0 = vec![0.0; grasp.model.dof()];
    clamp_to_limits(&grasp.model, &mut q0);
    let (a24, _) = extended_system(&grasp.model, &grasp.targets()?, &q0, jla)?;
    let s24 = study_matrix("whole hand, 24 x 24, at the open hand", &a24, &KS)?;
    progress(1.0);
    Ok(SvdKStudyResult {
        studies: vec![s6, s24],
    })
}
