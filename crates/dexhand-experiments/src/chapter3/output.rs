//! The result of one chapter-3 experiment, whichever it is, and the runner that dispatches on
//! [`Experiment`] (the CLI and the report writers work on this one type).

use super::flops::{run_flops, FlopsResult};
use super::grasp_sphere::{run_grasp_sphere, GraspResult};
use super::index::{run_index, IndexResult};
use super::jla_norms::{run_jla_norms, JlaNormsResult};
use super::knob_turn::{run_knob_turn, KnobResult};
use super::svd_k_study::{run_svd_k_study, SvdKStudyResult};
use super::{Budget, Experiment, ExperimentError, ModelSource};
use serde_json::{json, Value};
use std::time::Instant;

/// The typed result of one experiment (one variant per runner; built once per run, so the
/// variants' sizes do not matter).
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum ExperimentResult {
    /// `index-reach` / `index-unreachable`.
    Index(IndexResult),
    /// `jla-norms`.
    JlaNorms(JlaNormsResult),
    /// `svd-k-study`.
    SvdKStudy(SvdKStudyResult),
    /// `hand-grasp-sphere`: one result per kinematic table.
    GraspSphere(Vec<GraspResult>),
    /// `knob-turn`.
    KnobTurn(KnobResult),
    /// `flops`.
    Flops(FlopsResult),
}

/// One experiment's run: which experiment, its result and how long it took.
#[derive(Debug, Clone)]
pub struct ExperimentOutput {
    /// The experiment that ran.
    pub experiment: Experiment,
    /// Its result.
    pub result: ExperimentResult,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

impl ExperimentOutput {
    /// The experiment's CLI name (also the name of its output folder).
    pub fn name(&self) -> &'static str {
        self.experiment.name()
    }

    /// The key figures as JSON (`summary.json`): the result's summary with the scenario's
    /// name and the wall time.
    pub fn summary(&self) -> Value {
        let mut s = match &self.result {
            ExperimentResult::Index(r) => r.summary(),
            ExperimentResult::JlaNorms(r) => r.summary(),
            ExperimentResult::SvdKStudy(r) => r.summary(),
            ExperimentResult::GraspSphere(r) => {
                json!({"tables": r.iter().map(|g| g.summary()).collect::<Vec<_>>()})
            }
            ExperimentResult::KnobTurn(r) => r.summary(),
            ExperimentResult::Flops(r) => r.summary(),
        };
        s["scenario"] = json!(self.name());
        s["wall_time_s"] = json!(self.wall_time_s);
        s
    }
}

/// Runs one experiment on the table `source`, or on each experiment's default table when
/// `None`: the thesis's table (Appendix A) for the index studies, both tables for the sphere
/// grasp, the official one otherwise. `progress` receives the done fraction in `[0, 1]`.
///
/// # Errors
/// [`ExperimentError`] from the runner.
pub fn run_experiment(
    experiment: Experiment,
    source: Option<ModelSource>,
    budget: &Budget,
    progress: &mut dyn FnMut(f64),
) -> Result<ExperimentOutput, ExperimentError> {
    let start = Instant::now();
    let thesis = source.unwrap_or(ModelSource::Thesis);
    let official = source.unwrap_or(ModelSource::Official);
    let result = match experiment {
        Experiment::IndexReach | Experiment::IndexUnreachable => {
            ExperimentResult::Index(run_index(
                thesis,
                experiment == Experiment::IndexReach,
                budget,
                progress,
            )?)
        }
        Experiment::JlaNorms => {
            ExperimentResult::JlaNorms(run_jla_norms(thesis, budget, progress)?)
        }
        Experiment::SvdKStudy => {
            ExperimentResult::SvdKStudy(run_svd_k_study(thesis, budget, progress)?)
        }
        Experiment::HandGraspSphere => {
            let sources = match source {
                Some(x) => vec![x],
                None => vec![ModelSource::Official, ModelSource::Thesis],
            };
            ExperimentResult::GraspSphere(run_grasp_sphere(&sources, budget, progress)?)
        }
        Experiment::KnobTurn => {
            ExperimentResult::KnobTurn(run_knob_turn(official, budget, progress)?)
        }
        Experiment::Flops => ExperimentResult::Flops(run_flops(official, budget, progress)?),
    };
    Ok(ExperimentOutput {
        experiment,
        result,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}
