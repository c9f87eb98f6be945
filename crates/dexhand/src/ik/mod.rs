//! Whole-hand inverse kinematics: the SDLS family of the thesis's chapter 3, every method on
//! the whole tree (all targeted fingertips' rows at once; the wrist columns are shared).
//!
//! - [`IkMethod`] is the user-facing descriptor of a method and its parameters, named by its
//!   CLI name (`Display`; `FromStr` gives the method with its default parameters);
//! - each method is one file with one stateful solver implementing [`IkSolver`], owning its
//!   preallocated workspace;
//! - [`IkSolve`] is the driver: it iterates FK -> task -> step -> limits -> update, stops on
//!   convergence, stall or the iteration cap, and returns an [`IkReport`] with the best iterate;
//!   [`StepControl`] sizes each step's clamps: the thesis's fixed ones, or (the default) a
//!   trust region on them that takes a few long steps to far targets;
//! - [`Targets`] give each targeted tip a position and optionally an orientation
//!   ([`OrientationTarget`]: a whole frame, or one tip axis along a direction); [`Task`] turns
//!   them into row blocks of 3, 6 or 5 rows, which every method solves (the blocks are SDLS's
//!   end effectors); orientation errors are log maps ([`pose_error`]).

mod damping;
mod dls;
mod dls_per_value;
mod driver;
mod extended_sdls;
mod pinv;
pub mod pose_error;
pub mod problems;
mod reduced_sdls;
mod sdls;
mod settings;
mod step_control;
mod targets;
mod task;
mod transpose;

pub use damping::{manipulability_from_cholesky, DampingRule};
pub use dls::DlsSolver;
pub use dls_per_value::DlsPerValueSolver;
pub use driver::{IkReport, IkSolve, IkStatus, IterationRecord};
pub use extended_sdls::{ExtendedSdlsSolver, ExtendedSvd, JlaSettings};
pub use pinv::PseudoinverseSolver;
pub use reduced_sdls::{ReducedSdlsSolver, ReducedVariant};
pub use sdls::{sdls_combine, SdlsSolver, SdlsTriples};
pub use settings::{IkSettings, LimitHandling};
pub use step_control::{StepControl, StepOutcome, TrustRegion};
pub use targets::{OrientationTarget, Targets, DEFAULT_DIRECTION_AXIS, QUATERNION_NORM_TOLERANCE};
pub use task::{position_blocks, BlockKind, Task, TaskBlock};
pub use transpose::TransposeSolver;

use crate::data::HandData;
use crate::error::{check_range, InputError, OutOfRange, Range};
use crate::model::HandModel;
use nalgebra::DMatrix;

/// A method of chapter 3 and its parameters (the descriptor; [`IkMethod::build`] makes the
/// stateful solver).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkMethod {
    /// Jacobian transpose, `dq = alpha J^T e` with the step length
    /// `alpha = <e, J J^T e> / ||J J^T e||^2` (Buss 2004), clamped to `gamma_max`.
    Transpose,
    /// Pseudoinverse by SVD, components with `sigma_i < truncation * sigma_max` dropped.
    Pseudoinverse {
        /// Relative truncation threshold. Default 1e-3.
        truncation: f64,
    },
    /// Damped least squares (Eq. 3.18-3.24) by Cholesky of `J J^T + lambda^2 I`, with a
    /// damping rule.
    Dls {
        /// How `lambda` is chosen each step.
        rule: DampingRule,
        /// Inverse iterations of the smallest-singular-value estimate (Alg. 1), warm-started
        /// from the previous step's vector. Default 2.
        iterations: usize,
    },
    /// DLS with per-value damping of all small singular values (sec. 3.3.2, Eq. 3.56-3.64).
    DlsPerValue {
        /// Rule giving each estimated small value its damping `mu_i`.
        rule: DampingRule,
        /// The uniform base damping `lambda` (m). Default 1e-3.
        lambda: f64,
        /// At most this many values get their own damping. Default 6.
        max_values: usize,
        /// Inverse iterations per estimate. Default 3.
        iterations: usize,
    },
    /// Selectively damped least squares, exactly as Buss & Kim (2005).
    Sdls,
    /// Reduced SDLS (Alg. 4): estimates only the smallest values that need damping.
    ReducedSdls {
        /// Thesis (stop at the first undamped value) or exact (stop when certified).
        variant: ReducedVariant,
        /// Inverse iterations per value (`k`). Default 3 (the exact variant iterates to
        /// convergence and takes this as its minimum).
        iterations: usize,
    },
    /// Extended SDLS with joint-limit avoidance (Eq. 3.84-3.86).
    ExtendedSdls {
        /// The joint-limit task.
        jla: JlaSettings,
        /// How the extended system is decomposed.
        svd: ExtendedSvd,
    },
}

impl IkMethod {
    /// The CLI names: `transpose`, `pinv`, `dls`, `dls-values`, `sdls`, `reduced-sdls`,
    /// `reduced-sdls-exact`, `esdls`, `esdls-estimate`, `reduced-esdls`.
    // one line per family
    #[rustfmt::skip]
    pub const NAMES: [&'static str; 10] = [
        "transpose", "pinv",
        "dls", "dls-values",
        "sdls", "reduced-sdls", "reduced-sdls-exact",
        "esdls", "esdls-estimate", "reduced-esdls",
    ];

    /// The method of a CLI name, with default parameters (`None` for an unknown name; the
    /// [`FromStr`](std::str::FromStr) impl gives the error instead).
    pub fn from_name(name: &str) -> Option<Self> {
        name.parse().ok()
    }

    /// The CLI name of the method, one of [`IkMethod::NAMES`] (also its [`Display`]
    /// form and the name of its solver, [`IkSolver::name`]). The parameters are not part of
    /// it: parsing the name gives the method with its default parameters.
    ///
    /// [`Display`]: std::fmt::Display
    pub fn name(&self) -> &'static str {
        match self {
            Self::Transpose => "transpose",
            Self::Pseudoinverse { .. } => "pinv",
            Self::Dls { .. } => "dls",
            Self::DlsPerValue { .. } => "dls-values",
            Self::Sdls => "sdls",
            Self::ReducedSdls {
                variant: ReducedVariant::Thesis,
                ..
            } => "reduced-sdls",
            Self::ReducedSdls {
                variant: ReducedVariant::Exact,
                ..
            } => "reduced-sdls-exact",
            Self::ExtendedSdls { svd, .. } => match svd {
                ExtendedSvd::Full => "esdls",
                ExtendedSvd::Estimated { .. } => "esdls-estimate",
                ExtendedSvd::Reduced { .. } => "reduced-esdls",
            },
        }
    }

    /// Replaces the damping rule of `dls` and `dls-values` (the CLI's `--damping`, the
    /// Python option `damping`). The rule is validated.
    ///
    /// # Errors
    /// [`InputError::NotApplicable`] for the other methods, and the errors of
    /// [`DampingRule::validate`].
    pub fn set_damping(&mut self, rule: DampingRule) -> Result<(), InputError> {
        rule.validate()?;
        match self {
            Self::Dls { rule: r, .. } | Self::DlsPerValue { rule: r, .. } => {
                *r = rule;
                Ok(())
            }
            _ => Err(InputError::NotApplicable {
                option: "damping",
                applies_to: "dls, dls-values",
            }),
        }
    }

    /// Replaces the inverse-iteration count `k` of the estimating methods (`dls`,
    /// `dls-values`, `reduced-sdls`, `reduced-sdls-exact`, `esdls-estimate`, `reduced-esdls`;
    /// the CLI's `--k`, the Python option `k`).
    ///
    /// # Errors
    /// [`InputError::NotApplicable`] for the other methods, [`InputError::OutOfRange`] for
    /// `k = 0`.
    pub fn set_iterations(&mut self, k: usize) -> Result<(), InputError> {
        if k == 0 {
            let range = Range::at_least(1.0);
            return Err(OutOfRange::new("k (inverse iterations)", 0.0, range).into());
        }
        match self {
            Self::Dls { iterations, .. }
            | Self::DlsPerValue { iterations, .. }
            | Self::ReducedSdls { iterations, .. }
            | Self::ExtendedSdls {
                svd: ExtendedSvd::Estimated { iterations } | ExtendedSvd::Reduced { iterations, .. },
                ..
            } => {
                *iterations = k;
                Ok(())
            }
            _ => Err(InputError::NotApplicable {
                option: "k",
                applies_to: "dls, dls-values, reduced-sdls, reduced-sdls-exact, esdls-estimate, reduced-esdls",
            }),
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`InputError::OutOfRange`] naming the parameter.
    pub fn validate(&self) -> Result<(), InputError> {
        self.build().map(drop)
    }

    /// Builds the stateful solver (its workspace is sized on the first step), after checking
    /// the parameters.
    ///
    /// # Errors
    /// As [`IkMethod::validate`].
    pub fn build(&self) -> Result<AnySolver, InputError> {
        let positive = |name, v: f64| -> Result<(), InputError> {
            Ok(check_range(name, v, Range::above(0.0))?)
        };
        let at_least_one = |name, v: usize| -> Result<(), InputError> {
            Ok(check_range(name, v as f64, Range::at_least(1.0))?)
        };
        Ok(match *self {
            Self::Transpose => AnySolver::Transpose(TransposeSolver::default()),
            Self::Pseudoinverse { truncation } => {
                check_range("truncation", truncation, Range::open_high(0.0, 1.0))?;
                AnySolver::Pseudoinverse(PseudoinverseSolver::new(truncation))
            }
            Self::Dls { rule, iterations } => {
                rule.validate()?;
                at_least_one("iterations", iterations)?;
                AnySolver::Dls(DlsSolver::new(rule, iterations))
            }
            Self::DlsPerValue {
                rule,
                lambda,
                max_values,
                iterations,
            } => {
                rule.validate()?;
                positive("lambda", lambda)?;
                at_least_one("max_values", max_values)?;
                at_least_one("iterations", iterations)?;
                AnySolver::DlsPerValue(DlsPerValueSolver::new(rule, lambda, max_values, iterations))
            }
            Self::Sdls => AnySolver::Sdls(SdlsSolver::default()),
            Self::ReducedSdls {
                variant,
                iterations,
            } => {
                at_least_one("iterations", iterations)?;
                AnySolver::ReducedSdls(ReducedSdlsSolver::new(variant, iterations))
            }
            Self::ExtendedSdls { jla, svd } => {
                jla.validate()?;
                if let ExtendedSvd::Estimated { iterations }
                | ExtendedSvd::Reduced { iterations, .. } = svd
                {
                    at_least_one("iterations", iterations)?;
                }
                AnySolver::ExtendedSdls(Box::new(ExtendedSdlsSolver::new(jla, svd)))
            }
        })
    }
}

/// SDLS, the CLI's default method.
impl Default for IkMethod {
    fn default() -> Self {
        Self::Sdls
    }
}

/// The CLI name ([`IkMethod::name`]), without the parameters.
impl std::fmt::Display for IkMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Parses a CLI name ([`IkMethod::NAMES`]) into the method with its default parameters, as
/// the CLI's `--method` does before `--damping` and `--k` apply.
impl std::str::FromStr for IkMethod {
    type Err = UnknownMethod;

    fn from_str(name: &str) -> Result<Self, UnknownMethod> {
        Ok(match name {
            "transpose" => Self::Transpose,
            "pinv" => Self::Pseudoinverse { truncation: 1e-3 },
            "dls" => Self::Dls {
                rule: DampingRule::default(),
                iterations: 2,
            },
            "dls-values" => Self::DlsPerValue {
                rule: DampingRule::SmallestSingular {
                    max_joint_change: 0.2,
                },
                lambda: 1e-3,
                max_values: 6,
                iterations: 3,
            },
            "sdls" => Self::Sdls,
            "reduced-sdls" => Self::ReducedSdls {
                variant: ReducedVariant::Thesis,
                iterations: 3,
            },
            "reduced-sdls-exact" => Self::ReducedSdls {
                variant: ReducedVariant::Exact,
                iterations: 3,
            },
            "esdls" => Self::ExtendedSdls {
                jla: JlaSettings::default(),
                svd: ExtendedSvd::Full,
            },
            "esdls-estimate" => Self::ExtendedSdls {
                jla: JlaSettings::default(),
                svd: ExtendedSvd::Estimated { iterations: 3 },
            },
            "reduced-esdls" => Self::ExtendedSdls {
                jla: JlaSettings::default(),
                svd: ExtendedSvd::Reduced {
                    variant: ReducedVariant::Thesis,
                    iterations: 3,
                },
            },
            _ => {
                return Err(UnknownMethod {
                    name: name.to_string(),
                })
            }
        })
    }
}

/// A method name that is not one of [`IkMethod::NAMES`] (the error of parsing an
/// [`IkMethod`]); its message lists the known names.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown IK method '{name}' (methods: {known})", known = IkMethod::NAMES.join(", "))]
pub struct UnknownMethod {
    /// The name given.
    pub name: String,
}

impl UnknownMethod {
    /// The names that are known.
    pub fn known(&self) -> &'static [&'static str] {
        &IkMethod::NAMES
    }
}

/// As [`InputError::Parse`] of an "IK method", the reason listing the known names.
impl From<UnknownMethod> for InputError {
    fn from(e: UnknownMethod) -> Self {
        InputError::Parse {
            what: "IK method",
            text: e.name,
            reason: format!("known methods: {}", IkMethod::NAMES.join(", ")),
        }
    }
}

/// As [`IkError::Input`].
impl From<UnknownMethod> for IkError {
    fn from(e: UnknownMethod) -> Self {
        IkError::Input(e.into())
    }
}

/// What a solver sees of one iteration: the task built by the driver ([`Task`]).
pub struct StepContext<'a> {
    /// The model.
    pub model: &'a HandModel,
    /// FK and full Jacobians at `q`.
    pub data: &'a HandData,
    /// `(n)`: the current configuration.
    pub q: &'a [f64],
    /// `(m x n)`: task Jacobian: the rows of the targeted tips (a block of 3, 6 or 5 rows
    /// each, in tip order, see [`TaskBlock`]), scaled by their weights (and orientation rows
    /// by the orientation scale), with the columns of joints out of this step's solve zeroed.
    pub jacobian: &'a DMatrix<f64>,
    /// `(m)` m: the clamped, weighted tip errors (position `target - position`; orientation
    /// rows as [`Task`] documents).
    pub error: &'a [f64],
    /// One block per targeted tip: its tip, weight, first row and kind.
    pub blocks: &'a [TaskBlock],
    /// `(start, len)` of each block's rows (the end-effector blocks of SDLS).
    pub row_blocks: &'a [(usize, usize)],
    /// `(n)`: joints taking part in this step's solve.
    pub active: &'a [bool],
    /// `gamma_max` (rad).
    pub gamma_max: f64,
    /// `L` (m/rad): the scale of the orientation rows ([`IkSettings::orientation_scale`]).
    pub orientation_scale: f64,
}

/// What a solver reports about one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInfo {
    /// Flops of the method's solve (FK and Jacobian excluded), one `+ - x / sqrt` = 1.
    pub flops: u64,
    /// The damping factor `lambda` used (DLS family).
    pub damping: Option<f64>,
    /// Singular components that were damped or clamped (SDLS family, per-value DLS).
    pub damped_values: usize,
    /// Singular values estimated (reduced methods), including the one that certified the stop.
    pub estimated_values: usize,
    /// Smallest singular value, exact or estimated, when the method knows it.
    pub sigma_min: Option<f64>,
    /// Manipulability `sqrt(det(J J^T))` (Eq. 3.37), when the method has a factor to read it
    /// from.
    pub manipulability: Option<f64>,
}

/// A numerical failure inside a step (only possible for non-finite data; reported, never a
/// panic).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// Invalid targets, configuration or settings.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A decomposition failed.
    #[error("numerical failure in {method}")]
    Numerical {
        /// Method name.
        method: &'static str,
        /// The linear-algebra error.
        source: crate::linalg::LinalgError,
    },
}

impl IkError {
    /// The [`IkError::Numerical`] of `method`, for `map_err`.
    pub(crate) fn numerical(
        method: &'static str,
    ) -> impl Fn(crate::linalg::LinalgError) -> Self + Copy {
        move |source| Self::Numerical { method, source }
    }
}

/// One IK method's stateful solver: computes the joint step of one iteration.
pub trait IkSolver {
    /// Method name.
    fn name(&self) -> &'static str;
    /// Writes the step `dq` (`n`, rad) for the task in `ctx`. Allocation-free after the first
    /// call with a given task size.
    ///
    /// # Errors
    /// [`IkError::Numerical`] only for non-finite data.
    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError>;
}

/// The closed set of solvers, dispatched by `match`.
#[allow(missing_docs)]
#[derive(Debug, Clone)]
pub enum AnySolver {
    Transpose(TransposeSolver),
    Pseudoinverse(PseudoinverseSolver),
    Dls(DlsSolver),
    DlsPerValue(DlsPerValueSolver),
    Sdls(SdlsSolver),
    ReducedSdls(ReducedSdlsSolver),
    ExtendedSdls(Box<ExtendedSdlsSolver>),
}

impl IkSolver for AnySolver {
    fn name(&self) -> &'static str {
        match self {
            Self::Transpose(s) => s.name(),
            Self::Pseudoinverse(s) => s.name(),
            Self::Dls(s) => s.name(),
            Self::DlsPerValue(s) => s.name(),
            Self::Sdls(s) => s.name(),
            Self::ReducedSdls(s) => s.name(),
            Self::ExtendedSdls(s) => s.name(),
        }
    }
    fn step(&mut self, ctx: &StepContext, dq: &mut [f64]) -> Result<StepInfo, IkError> {
        match self {
            Self::Transpose(s) => s.step(ctx, dq),
            Self::Pseudoinverse(s) => s.step(ctx, dq),
            Self::Dls(s) => s.step(ctx, dq),
            Self::DlsPerValue(s) => s.step(ctx, dq),
            Self::Sdls(s) => s.step(ctx, dq),
            Self::ReducedSdls(s) => s.step(ctx, dq),
            Self::ExtendedSdls(s) => s.step(ctx, dq),
        }
    }
}
