//! `index-reach` and `index-unreachable` (thesis Fig. 3.6, 3.9, 3.10): the index finger with
//! the two wrist joints (6 joints, a 3 x 6 task) from `(0, 0, 0, 20, 20, 20)` deg.
//!
//! - Unreachable target: the thesis's `(250, -33, 60)` mm in its DH frame 0, converted to the
//!   world frame by the model's base placement (`world = base * p_frame0`).
//! - Reachable target: the thesis does not print it. dexhand takes the fingertip position of
//!   the configuration [`REACH_CONFIGURATION_DEG`] (inside the limits, so reachable by
//!   construction), about 50 mm from the start: with `dx_max` = 3.5 mm that needs at least
//!   15 iterations, close to the thesis's "convergence at the 16th iteration".
//! - Methods: SDLS, ESDLS (full SVD), ESDLS with Alg. 3 for k = 1, 2, 3, 10, reduced ESDLS
//!   (the thesis's Alg. 4, k = 3), DLS (default damping rule).

use super::{run_traced, scenario_settings, Budget, ExperimentError, ModelSource, SolveTrace};
use dexhand::ik::{DampingRule, ExtendedSvd, IkMethod, JlaSettings, ReducedVariant, Targets};
use dexhand::kinematics::forward_kinematics;
use dexhand::model::HandModel;
use dexhand::HandData;
use nalgebra::Point3;

/// Start configuration (deg): WRJ2, WRJ1, FFJ4, FFJ3, FFJ2, FFJ1.
pub const START_DEG: [f64; 6] = [0.0, 0.0, 0.0, 20.0, 20.0, 20.0];
/// The configuration whose fingertip is the reachable target (deg).
pub const REACH_CONFIGURATION_DEG: [f64; 6] = [-10.0, 10.0, 5.0, 45.0, 35.0, 25.0];
/// The thesis's unreachable target in its DH frame 0 (mm).
pub const UNREACHABLE_FRAME0_MM: [f64; 3] = [250.0, -33.0, 60.0];

/// The methods of the index study, with legend labels.
pub fn index_methods() -> Vec<(String, IkMethod)> {
    let mut v = vec![("SDLS".to_string(), IkMethod::Sdls)];
    v.extend(esdls_full_and_estimated(&[1, 2, 3, 10]));
    v.push((
        "reduced ESDLS".to_string(),
        reduced_esdls(ReducedVariant::Thesis),
    ));
    v.push((
        "DLS".to_string(),
        IkMethod::Dls {
            rule: DampingRule::default(),
            iterations: 2,
        },
    ));
    v
}

/// ESDLS with the default joint-limit objective and the SVD `svd`.
pub(crate) fn esdls(svd: ExtendedSvd) -> IkMethod {
    IkMethod::ExtendedSdls {
        jla: JlaSettings::default(),
        svd,
    }
}

/// Reduced ESDLS, `variant`, with k = 3.
pub(crate) fn reduced_esdls(variant: ReducedVariant) -> IkMethod {
    esdls(ExtendedSvd::Reduced {
        variant,
        iterations: 3,
    })
}

/// `ESDLS full SVD`, then `ESDLS Alg.3 k={k}` for each of `ks`: the ESDLS variants the index
/// and grasp studies compare.
pub(crate) fn esdls_full_and_estimated(ks: &[usize]) -> Vec<(String, IkMethod)> {
    let mut v = vec![("ESDLS full SVD".to_string(), esdls(ExtendedSvd::Full))];
    v.extend(ks.iter().map(|&k| {
        (
            format!("ESDLS Alg.3 k={k}"),
            esdls(ExtendedSvd::Estimated { iterations: k }),
        )
    }));
    v
}

/// The index task: model, start, target.
#[derive(Debug, Clone)]
pub struct IndexTask {
    /// The 6-joint model (FF chain with the wrist).
    pub model: HandModel,
    /// `(6)` rad.
    pub start: Vec<f64>,
    /// m, world frame.
    pub target: [f64; 3],
    /// m: distance from the start fingertip to the target.
    pub distance: f64,
    /// Is the target the reachable one.
    pub reachable: bool,
}

impl IndexTask {
    /// Builds the task on `source`'s FF chain.
    ///
    /// # Errors
    /// [`ExperimentError::Model`].
    pub fn new(source: ModelSource, reachable: bool) -> Result<Self, ExperimentError> {
        let model = source.chains(&["FF"])?;
        let start: Vec<f64> = START_DEG.iter().map(|d| d.to_radians()).collect();
        let mut data = HandData::new(&model);
        forward_kinematics(&model, &mut data, &start)?;
        let p0 = data.tip_position(0);
        let target = if reachable {
            let q: Vec<f64> = REACH_CONFIGURATION_DEG
                .iter()
                .map(|d| d.to_radians())
                .collect();
            forward_kinematics(&model, &mut data, &q)?;
            data.tip_position(0)
        } else {
            let p = UNREACHABLE_FRAME0_MM;
            (model.base() * Point3::new(p[0] * 1e-3, p[1] * 1e-3, p[2] * 1e-3)).coords
        };
        Ok(Self {
            distance: (target - p0).norm(),
            target: [target.x, target.y, target.z],
            model,
            start,
            reachable,
        })
    }

    /// The targets.
    ///
    /// # Errors
    /// [`ExperimentError::Input`].
    pub fn targets(&self) -> Result<Targets, ExperimentError> {
        let mut t = Targets::new(&self.model);
        t.set(&self.model, "fftip", self.target)?;
        Ok(t)
    }

    /// `ceil(distance / dx_max)`: the fewest iterations any method can need.
    pub fn min_iterations(&self) -> usize {
        (self.distance / 3.5e-3).ceil() as usize
    }
}

/// The result of an index run.
#[derive(Debug, Clone)]
pub struct IndexResult {
    /// The task.
    pub task: IndexTask,
    /// One trace per method.
    pub runs: Vec<SolveTrace>,
}

impl IndexResult {
    /// Key figures.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "model": self.task.model.name(),
            "joints": self.task.model.joint_names(),
            "start_deg": START_DEG,
            "target_m": self.task.target,
            "target_reachable": self.task.reachable,
            "reach_configuration_deg": if self.task.reachable { Some(REACH_CONFIGURATION_DEG) } else { None },
            "unreachable_frame0_mm": if self.task.reachable { None } else { Some(UNREACHABLE_FRAME0_MM) },
            "distance_mm": self.task.distance * 1e3,
            "min_iterations_ceil_d_over_dx": self.task.min_iterations(),
            "dx_max_mm": 3.5, "gamma_max_deg": 45.0, "tolerance_mm": 0.1,
            "runs": self.runs.iter().map(SolveTrace::summary).collect::<Vec<_>>(),
        })
    }
}

/// Runs every method of [`index_methods`] on the index task. Reachable runs stop at 0.1 mm;
/// unreachable runs take exactly `budget.max_iterations` steps (stall test off) so that the
/// oscillation over the last 30 iterations is measured.
///
/// # Errors
/// [`ExperimentError`] from the model or the driver.
pub fn run_index(
    source: ModelSource,
    reachable: bool,
    budget: &Budget,
    progress: &mut dyn FnMut(f64),
) -> Result<IndexResult, ExperimentError> {
    let task = IndexTask::new(source, reachable)?;
    let targets = task.targets()?;
    let settings = scenario_settings(budget.max_iterations, !reachable);
    let methods = index_methods();
    let mut runs = Vec::new();
    for (i, (label, m)) in methods.iter().enumerate() {
        let (t, _) = run_traced(&task.model, label, *m, settings, &targets, &task.start)?;
        runs.push(t);
        progress((i + 1) as f64 / methods.len() as f64);
    }
    Ok(IndexResult { task, runs })
}
