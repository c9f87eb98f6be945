//! The chapter-3 IK experiments of the thesis as named, reproducible scenarios: data and
//! runners that return results (their files, plots and report sections are written by
//! [`crate::report::chapter3`]).
//!
//! | name | thesis | runner |
//! |---|---|---|
//! | `index-reach`, `index-unreachable` | Fig. 3.6, 3.9, 3.10 | [`index::run_index`] |
//! | `jla-norms` | Fig. 3.7, 3.8 | [`jla_norms::run_jla_norms`] |
//! | `svd-k-study` | Table 3.1 | [`svd_k_study::run_svd_k_study`] |
//! | `hand-grasp-sphere` | Fig. 3.11-3.13 | [`grasp_sphere::run_grasp_sphere`] |
//! | `knob-turn` | Fig. 3.15-3.17 | [`knob_turn::run_knob_turn`] |
//! | `flops` | Tables 3.2, 3.3 | [`flops::run_flops`] |
//!
//! Every runner takes a [`Budget`] (so tests run small) and returns a typed result with a
//! `summary()` (the key figures as JSON); [`run_experiment`] runs any of them by name and
//! returns an [`ExperimentOutput`]. Underspecified thesis setups (targets, sphere, knob)
//! are chosen here and documented on each runner and in its summary.

pub mod flops;
pub mod grasp_sphere;
pub mod index;
pub mod jla_norms;
pub mod knob_turn;
mod output;
pub mod svd_k_study;

pub use output::{run_experiment, ExperimentOutput, ExperimentResult};

use dexhand::error::{InputError, ModelError};
use dexhand::ik::{IkError, IkMethod, IkSettings, IkSolve, Targets};
use dexhand::model::builtin::{shadow_table, thesis_table};
use dexhand::model::HandModel;

/// A failure of a scenario run (invalid input or setup; numerical outcomes are results).
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// Unknown scenario or model name.
    #[error("unknown {what} '{name}' (known: {known})")]
    Unknown {
        /// "scenario" or "model".
        what: &'static str,
        /// The name given.
        name: String,
        /// The names known.
        known: String,
    },
    /// A model could not be built.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Invalid input to a library call.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The IK failed on non-finite data.
    #[error(transparent)]
    Ik(#[from] IkError),
    /// A decomposition failed.
    #[error(transparent)]
    Linalg(#[from] dexhand::linalg::LinalgError),
}

/// The chapter-3 scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Experiment {
    /// Index finger (with wrist) to a reachable target (Fig. 3.6a, 3.9, 3.10).
    IndexReach,
    /// Index finger (with wrist) toward the unreachable (250, -33, 60) mm (Fig. 3.6b).
    IndexUnreachable,
    /// p = 2, 4, 6 of the joint-limit objective (Fig. 3.7, 3.8).
    JlaNorms,
    /// Alg. 3 accuracy against `k` (Table 3.1), 6 x 6 and 24 x 24.
    SvdKStudy,
    /// Whole hand closing on a sphere (Fig. 3.11-3.13).
    HandGraspSphere,
    /// Thumb and index turning a knob, with re-grasps (Fig. 3.15-3.17).
    KnobTurn,
    /// Operation counts of SDLS against the reduced method (Tables 3.2, 3.3).
    Flops,
}

impl Experiment {
    /// Every scenario, in report order.
    pub const ALL: [Experiment; 7] = [
        Self::IndexReach,
        Self::IndexUnreachable,
        Self::JlaNorms,
        Self::SvdKStudy,
        Self::HandGraspSphere,
        Self::KnobTurn,
        Self::Flops,
    ];

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Self::IndexReach => "index-reach",
            Self::IndexUnreachable => "index-unreachable",
            Self::JlaNorms => "jla-norms",
            Self::SvdKStudy => "svd-k-study",
            Self::HandGraspSphere => "hand-grasp-sphere",
            Self::KnobTurn => "knob-turn",
            Self::Flops => "flops",
        }
    }

    /// One line describing the scenario.
    pub fn description(self) -> &'static str {
        match self {
            Self::IndexReach => "index finger + wrist, reachable target, 8 methods (Fig. 3.6a, 3.9, 3.10)",
            Self::IndexUnreachable => "index finger + wrist toward (250,-33,60) mm, 8 methods, oscillation (Fig. 3.6b, 3.9, 3.10)",
            Self::JlaNorms => "ESDLS with p = 2, 4, 6, reachable and unreachable (Fig. 3.7, 3.8)",
            Self::SvdKStudy => "Alg. 3 singular values vs k on the extended Jacobian, 6x6 and 24x24 (Table 3.1)",
            Self::HandGraspSphere => "whole hand closes 5 tips on a 35 mm sphere, ESDLS full/Alg. 3 k=3,5,7,10/reduced (Fig. 3.11-3.13)",
            Self::KnobTurn => "thumb + index (with wrist) grasp and turn a knob, re-grasping (Fig. 3.15-3.17)",
            Self::Flops => "flops and time of SDLS (full SVD) vs reduced SDLS by number of damped values (Tables 3.2, 3.3)",
        }
    }

    /// The scenario of a CLI name.
    ///
    /// # Errors
    /// [`ExperimentError::Unknown`].
    pub fn from_name(name: &str) -> Result<Self, ExperimentError> {
        Self::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| ExperimentError::Unknown {
                what: "scenario",
                name: name.to_string(),
                known: Self::ALL.map(|s| s.name()).join(", "),
            })
    }
}

/// Which kinematic table a scenario runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelSource {
    /// The official Shadow Hand E3M5 (dexhand's built-in hand).
    Official,
    /// The thesis's Appendix A with the sign misprints repaired (`interpreted`).
    Thesis,
}

impl ModelSource {
    /// `shadow` (or `official`) and `thesis`.
    ///
    /// # Errors
    /// [`ExperimentError::Unknown`].
    pub fn from_name(name: &str) -> Result<Self, ExperimentError> {
        match name {
            "shadow" | "official" | "shadow-e3m5-right" => Ok(Self::Official),
            "thesis" | "thesis-interpreted" => Ok(Self::Thesis),
            _ => Err(ExperimentError::Unknown {
                what: "model (scenarios take shadow or thesis)",
                name: name.to_string(),
                known: "shadow, thesis".into(),
            }),
        }
    }

    /// `shadow` or `thesis`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Official => "shadow",
            Self::Thesis => "thesis",
        }
    }

    /// The model made of some chains (`FF`, `MF`, `RF`, `LF`, `TH`) of this table.
    ///
    /// # Errors
    /// [`ExperimentError::Model`] if the chains do not merge.
    pub fn chains(self, chains: &[&str]) -> Result<HandModel, ExperimentError> {
        let mut table = match self {
            Self::Official => shadow_table(),
            Self::Thesis => thesis_table(true, chains),
        };
        table.chains.retain(|c| chains.contains(&c.name.as_str()));
        Ok(table.build()?)
    }
}

/// How much work a run may do (tests use [`Budget::quick`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Iteration cap of each IK solve; runs toward unreachable targets take exactly this many.
    /// Default 120.
    pub max_iterations: usize,
    /// Turn/re-grasp cycles of `knob-turn`. Default 3.
    pub knob_cycles: usize,
    /// Waypoints per turn (and per re-grasp) of `knob-turn`. Default 15.
    pub knob_steps: usize,
    /// Timed repetitions of each step in `flops` (the median is reported). Default 201.
    pub timing_repeats: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            max_iterations: 120,
            knob_cycles: 3,
            knob_steps: 15,
            timing_repeats: 201,
        }
    }
}

impl Budget {
    /// A small budget for tests and `demo --quick`.
    pub fn quick() -> Self {
        Self {
            max_iterations: 40,
            knob_cycles: 1,
            knob_steps: 4,
            timing_repeats: 5,
        }
    }
}

/// One IK solve, recorded iteration by iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveTrace {
    /// Label in legends (e.g. `ESDLS Alg.3 k=3`).
    pub label: String,
    /// The method's CLI-style name.
    pub method: String,
    /// How the solve ended (`converged`, `stalled`, `max_iterations`).
    pub status: String,
    /// Steps taken.
    pub iterations: usize,
    /// `(records x n)` rad: the configuration at the start of each step, plus the final
    /// iterate when the solve converged.
    pub q: Vec<Vec<f64>>,
    /// `(records x n_targeted)` m: distance of each targeted tip to its target.
    pub tip_errors: Vec<Vec<f64>>,
    /// `(records)` m: the largest tip error.
    pub max_error: Vec<f64>,
    /// `(records)` rad: `||q - mid||_2`, the joint-to-centre error norm.
    pub centre_error: Vec<f64>,
    /// `(iterations)`: flops of each step (one `+ - x / sqrt` = 1).
    pub flops: Vec<u64>,
    /// `(iterations)`: damped/clamped singular components of each step.
    pub damped: Vec<usize>,
    /// First iterate within the tolerance (0.1 mm), if any.
    pub iterations_to_tolerance: Option<usize>,
    /// Every iterate inside the joint limits.
    pub limits_ok: bool,
    /// Largest `||q_{k+1} - q_k||_inf` (rad) over the last 30 steps (oscillation measure).
    pub oscillation: f64,
    /// Every recorded number is finite.
    pub finite: bool,
}

impl SolveTrace {
    /// The final largest tip error (m).
    pub fn final_error(&self) -> f64 {
        self.max_error.last().copied().unwrap_or(f64::NAN)
    }

    /// Mean flops per step.
    pub fn mean_flops(&self) -> f64 {
        if self.flops.is_empty() {
            0.0
        } else {
            self.flops.iter().sum::<u64>() as f64 / self.flops.len() as f64
        }
    }

    /// The key figures as JSON.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "label": self.label,
            "method": self.method,
            "status": self.status,
            "iterations": self.iterations,
            "iterations_to_0.1mm": self.iterations_to_tolerance,
            "final_error_mm": self.final_error() * 1e3,
            "final_centre_error_rad": self.centre_error.last(),
            "mean_centre_error_rad": mean(&self.centre_error),
            "oscillation_last30_rad": self.oscillation,
            "mean_step_flops": self.mean_flops(),
            "max_damped_values": self.damped.iter().max(),
            "limits_ok": self.limits_ok,
            "finite": self.finite,
        })
    }
}

pub(crate) fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Settings of the scenarios' solves: the thesis's parameters (its fixed clamps, dx_max
/// 3.5 mm and gamma_max 45 deg, [`IkSettings::thesis`]; tolerance 0.1 mm), limits enforced,
/// the trace recorded; with `fixed_length` the stall test is off so the solve runs
/// `max_iterations` steps unless it converges.
///
/// Thesis reproductions run the bare algorithms: no restarts (the thesis has none), and a
/// patient stall test (30 iterations, 0.1 %), since the extended methods' error is not
/// monotone and the driver's default (10 iterations, 0.5 %) would cut them short.
pub fn scenario_settings(max_iterations: usize, fixed_length: bool) -> IkSettings {
    IkSettings {
        max_iterations,
        record_trace: true,
        stall_window: if fixed_length { max_iterations + 1 } else { 30 },
        stall_ratio: 1e-3,
        restarts: 0,
        ..IkSettings::thesis()
    }
}

/// Runs one solve with `settings` (trace on) and records it. Returns the trace and the last
/// recorded configuration (the final iterate when converged).
///
/// # Errors
/// [`ExperimentError::Input`] / [`ExperimentError::Ik`] from the driver.
pub fn run_traced(
    model: &HandModel,
    label: &str,
    method: IkMethod,
    settings: IkSettings,
    targets: &Targets,
    q0: &[f64],
) -> Result<(SolveTrace, Vec<f64>), ExperimentError> {
    let mut solve = IkSolve::new(
        model,
        method,
        IkSettings {
            record_trace: true,
            ..settings
        },
    )?;
    let report = solve.solve(model, targets, Some(q0))?;
    let tips: Vec<usize> = targets.targeted().collect();
    let mid = model.mid_range();
    let centre = |q: &[f64]| {
        q.iter()
            .zip(&mid)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    };
    let mut t = SolveTrace {
        label: label.to_string(),
        method: method_name(&method),
        status: report.status.as_str().to_string(),
        iterations: report.iterations,
        q: Vec::new(),
        tip_errors: Vec::new(),
        max_error: Vec::new(),
        centre_error: Vec::new(),
        flops: Vec::new(),
        damped: Vec::new(),
        iterations_to_tolerance: None,
        limits_ok: true,
        oscillation: 0.0,
        finite: true,
    };
    for rec in &report.trace {
        t.q.push(rec.q.clone());
        t.tip_errors
            .push(tips.iter().map(|&k| rec.tip_errors[k]).collect());
        t.max_error.push(rec.max_error);
        t.centre_error.push(centre(&rec.q));
        t.flops.push(rec.step.flops);
        t.damped.push(rec.step.damped_values);
    }
    // a converged solve stops before recording its last iterate: append it
    if report.status == dexhand::ik::IkStatus::Converged || report.trace.is_empty() {
        let mut data = dexhand::HandData::new(model);
        dexhand::kinematics::forward_kinematics(model, &mut data, &report.q)?;
        let errs: Vec<f64> = tips
            .iter()
            .map(|&k| (targets.position(k).expect("targeted") - data.tip_position(k)).norm())
            .collect();
        t.max_error.push(errs.iter().cloned().fold(0.0, f64::max));
        t.tip_errors.push(errs);
        t.centre_error.push(centre(&report.q));
        t.q.push(report.q.clone());
    }
    let final_q = t.q.last().cloned().unwrap_or_else(|| q0.to_vec());
    t.iterations_to_tolerance = t.max_error.iter().position(|e| *e <= settings.tolerance);
    t.limits_ok =
        t.q.iter()
            .all(|q| dexhand::kinematics::within_limits(model, q, 1e-9));
    let start = t.q.len().saturating_sub(31);
    t.oscillation = t.q[start..]
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    t.finite = t.q.iter().flatten().all(|v| v.is_finite())
        && t.tip_errors.iter().flatten().all(|v| v.is_finite());
    Ok((t, final_q))
}

/// A readable name of a method and its parameters.
pub fn method_name(m: &IkMethod) -> String {
    use dexhand::ik::ExtendedSvd;
    match m {
        IkMethod::Transpose => "transpose".into(),
        IkMethod::Pseudoinverse { .. } => "pinv".into(),
        IkMethod::Dls { .. } => "dls".into(),
        IkMethod::DlsPerValue { .. } => "dls-values".into(),
        IkMethod::Sdls => "sdls".into(),
        IkMethod::ReducedSdls {
            variant,
            iterations,
        } => {
            format!("reduced-sdls ({variant:?}, k={iterations})")
        }
        IkMethod::ExtendedSdls { jla, svd } => match svd {
            ExtendedSvd::Full => format!("esdls (full SVD, p={})", jla.p),
            ExtendedSvd::Estimated { iterations } => {
                format!("esdls (Alg. 3, k={iterations}, p={})", jla.p)
            }
            ExtendedSvd::Reduced {
                variant,
                iterations,
            } => {
                format!("reduced-esdls ({variant:?}, k={iterations}, p={})", jla.p)
            }
        },
    }
}
