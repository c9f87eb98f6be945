//! `jla-norms` (thesis Fig. 3.7, 3.8): ESDLS (full SVD) with the joint-limit objective of
//! norm order p = 2, 4, 6 (Eq. 3.85), on the index task of [`super::index`], toward the
//! reachable and the unreachable target.

use super::index::IndexTask;
use super::{
    mean, run_traced, scenario_settings, Budget, ExperimentError, ModelSource, SolveTrace,
};
use dexhand::ik::{ExtendedSvd, IkMethod, JlaSettings};

/// The norm orders studied.
pub const ORDERS: [f64; 3] = [2.0, 4.0, 6.0];

/// The result: for each target (reachable, unreachable), one trace per p.
#[derive(Debug, Clone)]
pub struct JlaNormsResult {
    /// The reachable task and its runs (p = 2, 4, 6).
    pub reachable: (IndexTask, Vec<SolveTrace>),
    /// The unreachable task and its runs.
    pub unreachable: (IndexTask, Vec<SolveTrace>),
}

impl JlaNormsResult {
    /// Key figures, including the smallest distance of any joint to its limits (rad).
    pub fn summary(&self) -> serde_json::Value {
        let part = |(task, runs): &(IndexTask, Vec<SolveTrace>)| {
            serde_json::json!({
                "target_m": task.target,
                "distance_mm": task.distance * 1e3,
                "runs": runs.iter().zip(ORDERS).map(|(r, p)| {
                    let mut s = r.summary();
                    s["p"] = serde_json::json!(p);
                    s["min_limit_margin_rad"] = serde_json::json!(min_margin(task, r));
                    s["mean_centre_error_rad"] = serde_json::json!(mean(&r.centre_error));
                    s
                }).collect::<Vec<_>>(),
            })
        };
        serde_json::json!({
            "model": self.reachable.0.model.name(),
            "tau_deg": 6.0, "k_max": 10.0, "gain": JlaSettings::default().gain,
            "reachable": part(&self.reachable),
            "unreachable": part(&self.unreachable),
        })
    }
}

/// Smallest distance (rad) of any joint to either limit over the run.
pub fn min_margin(task: &IndexTask, run: &SolveTrace) -> f64 {
    let (lo, up) = (task.model.lower(), task.model.upper());
    run.q
        .iter()
        .flat_map(|q| {
            q.iter()
                .enumerate()
                .map(|(j, v)| (v - lo[j]).min(up[j] - v))
        })
        .fold(f64::INFINITY, f64::min)
}

/// Runs ESDLS (full SVD) with p = 2, 4, 6 on both index targets.
///
/// # Errors
/// [`ExperimentError`] from the model or the driver.
pub fn run_jla_norms(
    source: ModelSource,
    budget: &Budget,
    progress: &mut dyn FnMut(f64),
) -> Result<JlaNormsResult, ExperimentError> {
    let mut parts = Vec::new();
    let mut done = 0;
    for reachable in [true, false] {
        let task = IndexTask::new(source, reachable)?;
        let targets = task.targets()?;
        let settings = scenario_settings(budget.max_iterations, !reachable);
        let mut runs = Vec::new();
        for p in ORDERS {
            let method = IkMethod::ExtendedSdls {
                jla: JlaSettings {
                    p,
                    ..JlaSettings::default()
                },
                svd: ExtendedSvd::Full,
            };
            let (t, _) = run_traced(
                &task.model,
                &format!("p = {p}"),
                method,
                settings,
                &targets,
                &task.start,
            )?;
            runs.push(t);
            done += 1;
            progress(done as f64 / 6.0);
        }
        parts.push((task, runs));
    }
    let unreachable = parts.pop().expect("two parts");
    let reachable = parts.pop().expect("two parts");
    Ok(JlaNormsResult {
        reachable,
        unreachable,
    })
}
