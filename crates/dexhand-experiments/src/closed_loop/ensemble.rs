//! Ensembles: one scenario run N times under rounding-level perturbations, and the spread of
//! its figures. A closed loop with contacts, stick-slip friction and backlash turns
//! differences in the last bit into different trajectories, so one run's figure is one sample
//! of a distribution; an ensemble shows the distribution (docs/DESIGN.md section 10).
//!
//! Run `i` multiplies the slow joint-error integrator's gain by `1 + i 1e-12` ([`PERTURBATION`]):
//! run 0 is the default run, and every run changes the loop's arithmetic at the rounding level
//! from the first tick on and nothing else.

use super::{run_loop_scenario, LoopScenario, LoopScenarioSettings, Summary};
use dexhand::model::HandModel;
use dexhand::sim::SimError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// How run `i` of an ensemble is perturbed.
pub const PERTURBATION: &str =
    "run i: loop_settings.joint_correction_gain x (1 + i 1e-12); run 0 is the default run";

/// Most runs of an ensemble.
pub const MAX_RUNS: usize = 10_000;

/// The figures of one run of an ensemble (from its summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleRun {
    /// Run index `i`.
    pub run: usize,
    /// Mean `|F - F*|` over the grasping tips and the hold, N.
    pub force_mean_abs_error_n: Option<f64>,
    /// Largest `|F - F*|` over the grasping tips and the hold, N.
    pub force_max_abs_error_n: Option<f64>,
    /// Largest per-tip mean `|F - F*|`, N.
    pub worst_tip_mean_abs_error_n: Option<f64>,
    /// Contact losses over the hold, summed over the tips.
    pub contact_losses: Option<f64>,
    /// Knob angle achieved - asked, rad.
    pub knob_angle_error_rad: Option<f64>,
    /// RMS fingertip error over the free motion, m.
    pub tip_error_free_rms_m: Option<f64>,
    /// The fastest joint reference, rad/s.
    pub fastest_reference_rad_s: Option<f64>,
    /// The fastest joint reference over its velocity limit.
    pub fastest_reference_to_limit: Option<f64>,
}

impl EnsembleRun {
    fn new(run: usize, s: &Summary) -> Self {
        let has_force = !s.force.is_empty();
        let fastest = &s.fastest_reference;
        Self {
            run,
            force_mean_abs_error_n: s.force_mean_abs_error_n,
            force_max_abs_error_n: s.force_max_abs_error_n,
            worst_tip_mean_abs_error_n: has_force.then(|| {
                s.force
                    .iter()
                    .map(|f| f.mean_abs_error_n)
                    .fold(0.0, f64::max)
            }),
            contact_losses: has_force
                .then(|| s.force.iter().map(|f| f.contact_losses as f64).sum()),
            knob_angle_error_rad: s.knob_angle_error_rad,
            tip_error_free_rms_m: Some(s.tip_error_free_rms_m),
            fastest_reference_rad_s: Some(fastest.speed_rad_s),
            fastest_reference_to_limit: Some(fastest.speed_rad_s / fastest.limit_rad_s),
        }
    }

    /// The figures as `(name, value)`, in field order.
    fn figures(&self) -> [(&'static str, Option<f64>); 8] {
        [
            ("force_mean_abs_error_n", self.force_mean_abs_error_n),
            ("force_max_abs_error_n", self.force_max_abs_error_n),
            (
                "worst_tip_mean_abs_error_n",
                self.worst_tip_mean_abs_error_n,
            ),
            ("contact_losses", self.contact_losses),
            ("knob_angle_error_rad", self.knob_angle_error_rad),
            ("tip_error_free_rms_m", self.tip_error_free_rms_m),
            ("fastest_reference_rad_s", self.fastest_reference_rad_s),
            (
                "fastest_reference_to_limit",
                self.fastest_reference_to_limit,
            ),
        ]
    }
}

/// `ensemble.json`: the perturbation, every run's figures, and per figure the median, the
/// smallest and the largest over the runs (a figure no run has is left out).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ensemble {
    /// Scenario name.
    pub scenario: &'static str,
    /// How the runs differ ([`PERTURBATION`]).
    pub perturbation: &'static str,
    /// The runs, by index.
    pub runs: Vec<EnsembleRun>,
    /// Per figure, the median over the runs (the mean of the two middle runs for an even count).
    pub median: BTreeMap<&'static str, f64>,
    /// Per figure, the smallest value.
    pub min: BTreeMap<&'static str, f64>,
    /// Per figure, the largest value.
    pub max: BTreeMap<&'static str, f64>,
}

impl Ensemble {
    /// The statistics of `runs` (sorted by index).
    fn new(scenario: &'static str, mut runs: Vec<EnsembleRun>) -> Self {
        runs.sort_by_key(|r| r.run);
        let (mut median, mut min, mut max) = (BTreeMap::new(), BTreeMap::new(), BTreeMap::new());
        let names = runs.first().map(|r| r.figures().map(|f| f.0));
        for (k, name) in names.into_iter().flatten().enumerate() {
            let mut v: Vec<f64> = runs.iter().filter_map(|r| r.figures()[k].1).collect();
            if v.is_empty() {
                continue;
            }
            v.sort_by(f64::total_cmp);
            let m = v.len();
            let mid = if m % 2 == 1 {
                v[m / 2]
            } else {
                0.5 * (v[m / 2 - 1] + v[m / 2])
            };
            median.insert(name, mid);
            min.insert(name, v[0]);
            max.insert(name, v[m - 1]);
        }
        Self {
            scenario,
            perturbation: PERTURBATION,
            runs,
            median,
            min,
            max,
        }
    }
}

/// The settings of run `i` ([`PERTURBATION`]).
pub fn perturbed(settings: &LoopScenarioSettings, i: usize) -> LoopScenarioSettings {
    let mut s = settings.clone();
    s.loop_settings.joint_correction_gain *= 1.0 + i as f64 * 1e-12;
    s
}

/// Runs `runs` perturbed copies of `kind` on `threads` threads (at least 1), calling
/// `progress(done, runs)` after each run.
///
/// # Errors
/// The first run's error ([`SimError`]); [`SimError::OutOfRange`] for `runs` outside
/// `[1, MAX_RUNS]`.
pub fn run_ensemble(
    model: &HandModel,
    kind: LoopScenario,
    settings: &LoopScenarioSettings,
    runs: usize,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Ensemble, SimError> {
    dexhand::error::check_range(
        "ensemble runs",
        runs as f64,
        dexhand::error::Range::closed(1.0, MAX_RUNS as f64),
    )?;
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Result<EnsembleRun, SimError>>> = Mutex::new(Vec::with_capacity(runs));
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, runs) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= runs {
                    break;
                }
                let result = run_loop_scenario(model, kind, &perturbed(settings, i))
                    .map(|out| EnsembleRun::new(i, &out.summary));
                let failed = result.is_err();
                results
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push(result);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, runs);
                if failed {
                    // no new runs: the error is the answer
                    next.store(runs, Ordering::Relaxed);
                }
            });
        }
    });
    let results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    let runs = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(Ensemble::new(kind.name(), runs))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(i: usize, mean: Option<f64>) -> EnsembleRun {
        EnsembleRun {
            run: i,
            force_mean_abs_error_n: mean,
            force_max_abs_error_n: None,
            worst_tip_mean_abs_error_n: None,
            contact_losses: None,
            knob_angle_error_rad: Some(i as f64),
            tip_error_free_rms_m: None,
            fastest_reference_rad_s: None,
            fastest_reference_to_limit: None,
        }
    }

    /// Runs come back in index order whatever order the threads finished in; the median of
    /// an even count is the mean of the two middle values; a figure no run has is left out.
    #[test]
    fn statistics_over_the_runs() {
        let e = Ensemble::new(
            "x",
            vec![
                run(3, Some(4.0)),
                run(0, Some(1.0)),
                run(2, Some(3.0)),
                run(1, Some(10.0)),
            ],
        );
        assert_eq!(
            e.runs.iter().map(|r| r.run).collect::<Vec<_>>(),
            [0, 1, 2, 3]
        );
        assert_eq!(e.median["force_mean_abs_error_n"], 3.5);
        assert_eq!(e.min["force_mean_abs_error_n"], 1.0);
        assert_eq!(e.max["force_mean_abs_error_n"], 10.0);
        assert_eq!(e.median["knob_angle_error_rad"], 1.5);
        assert!(!e.median.contains_key("force_max_abs_error_n"));
        let odd = Ensemble::new(
            "x",
            vec![run(0, Some(2.0)), run(1, None), run(2, Some(1.0))],
        );
        assert_eq!(odd.median["force_mean_abs_error_n"], 1.5);
        assert_eq!(odd.median["knob_angle_error_rad"], 1.0);
    }

    #[test]
    fn run_zero_is_the_default_run() {
        let s = LoopScenarioSettings::default();
        assert_eq!(perturbed(&s, 0), s);
        assert_ne!(perturbed(&s, 1), s);
    }
}
