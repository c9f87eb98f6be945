//! Damping rules of the DLS family (thesis sec. 3.2, Eq. 3.37-3.46), as docs/DESIGN.md reads them.

use crate::error::{check_range, InputError, Range};
use crate::linalg::Cholesky;

/// How the DLS damping factor `lambda` (m, the unit of a singular value) is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DampingRule {
    /// A constant `lambda`.
    Fixed {
        /// `lambda` (m). Default 0.01.
        lambda: f64,
    },
    /// Eq. 3.39: bound the condition number of the damped system,
    /// `(sigma_1^2 + lambda^2) / (sigma_n^2 + lambda^2) <= kappa_max`, so
    /// `lambda^2 = max(0, (sigma_1^2 - kappa_max sigma_n^2) / (kappa_max - 1))`.
    MaxCondition {
        /// `kappa_max > 1`.
        kappa_max: f64,
    },
    /// Eq. 3.40 with the factor 2 the print drops: `lambda = ||dx|| / (2 dtheta_max)` (the
    /// largest DLS joint change `||dx|| / (2 lambda)` equals `dtheta_max`).
    MaxJointChange {
        /// `dtheta_max` (rad).
        max_joint_change: f64,
    },
    /// Eq. 3.42: `lambda^2 = ||dx|| sigma_min / dtheta_max - sigma_min^2`, zero when
    /// `sigma_min >= ||dx|| / dtheta_max`.
    SmallestSingular {
        /// `dtheta_max` (rad).
        max_joint_change: f64,
    },
    /// Eq. 3.45 with `DeltaR = ||r|| / ||dx||`: `lambda^2 = sigma_min^2 DeltaR / (1 - DeltaR)`.
    MaxRelativeError {
        /// `DeltaR_max` in (0, 1).
        max_relative_error: f64,
    },
    /// Eq. 3.46 (Nakamura-Chiaverini) with the `lambda_max^2` factor the print drops:
    /// `lambda^2 = (1 - (sigma_min / eps)^2) lambda_max^2` below `eps`, else 0.
    NakamuraChiaverini {
        /// `eps` (m): the size of the singular region.
        epsilon: f64,
        /// `lambda_max` (m): the damping at a singularity.
        lambda_max: f64,
    },
}

impl Default for DampingRule {
    fn default() -> Self {
        Self::Fixed { lambda: 0.01 }
    }
}

impl DampingRule {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`InputError::OutOfRange`] naming the parameter.
    pub fn validate(&self) -> Result<(), InputError> {
        let positive = |name, v: f64| check_range(name, v, Range::above(0.0));
        match *self {
            Self::Fixed { lambda } => check_range("lambda", lambda, Range::at_least(0.0)),
            Self::MaxCondition { kappa_max } => {
                check_range("kappa_max", kappa_max, Range::above(1.0))
            }
            Self::MaxJointChange { max_joint_change }
            | Self::SmallestSingular { max_joint_change } => {
                positive("max_joint_change", max_joint_change)
            }
            Self::MaxRelativeError { max_relative_error } => check_range(
                "max_relative_error",
                max_relative_error,
                Range::open(0.0, 1.0),
            ),
            Self::NakamuraChiaverini {
                epsilon,
                lambda_max,
            } => positive("epsilon", epsilon).and_then(|()| positive("lambda_max", lambda_max)),
        }?;
        Ok(())
    }

    /// Parses the text form the CLI's `--damping` and the Python option `damping` take:
    /// `fixed:LAMBDA`, `condition:KAPPA_MAX` (Eq. 3.39), `joint-change:DTHETA` (3.40),
    /// `smallest:DTHETA` (3.42), `relative-error:DR` (3.45), `nakamura:EPS,LAMBDA_MAX` (3.46).
    /// The rule is validated.
    ///
    /// # Errors
    /// [`InputError::Parse`] for an unknown rule name, a missing or non-numeric value, and
    /// [`InputError::OutOfRange`] from [`DampingRule::validate`].
    pub fn parse(text: &str) -> Result<Self, InputError> {
        let (name, value) = text.split_once(':').unwrap_or((text, ""));
        let bad = |reason: String| InputError::Parse {
            what: "damping rule",
            text: text.to_string(),
            reason,
        };
        let num = |s: &str| -> Result<f64, InputError> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("'{}' is not a number", s.trim())))
        };
        let rule = match name.trim() {
            "fixed" => Self::Fixed {
                lambda: num(value)?,
            },
            "condition" => Self::MaxCondition {
                kappa_max: num(value)?,
            },
            "joint-change" => Self::MaxJointChange {
                max_joint_change: num(value)?,
            },
            "smallest" => Self::SmallestSingular {
                max_joint_change: num(value)?,
            },
            "relative-error" => Self::MaxRelativeError {
                max_relative_error: num(value)?,
            },
            "nakamura" => {
                let (e, l) = value
                    .split_once(',')
                    .ok_or_else(|| bad("nakamura takes EPS,LAMBDA_MAX".into()))?;
                Self::NakamuraChiaverini {
                    epsilon: num(e)?,
                    lambda_max: num(l)?,
                }
            }
            other => {
                return Err(bad(format!(
                    "unknown rule '{other}' (rules: {})",
                    Self::NAMES.join(", ")
                )))
            }
        };
        rule.validate()?;
        Ok(rule)
    }

    /// The rule names [`DampingRule::parse`] knows.
    pub const NAMES: [&'static str; 6] = [
        "fixed",
        "condition",
        "joint-change",
        "smallest",
        "relative-error",
        "nakamura",
    ];

    /// Does the rule need the smallest singular value?
    pub fn needs_sigma_min(&self) -> bool {
        !matches!(self, Self::Fixed { .. } | Self::MaxJointChange { .. })
    }

    /// Does the rule need the largest singular value?
    pub fn needs_sigma_max(&self) -> bool {
        matches!(self, Self::MaxCondition { .. })
    }

    /// `lambda` (m) for an error of norm `dx_norm` (m) and the (estimated) extreme singular
    /// values. Always finite and `>= 0`.
    pub fn lambda(&self, dx_norm: f64, sigma_min: f64, sigma_max: f64) -> f64 {
        let l2 = match *self {
            Self::Fixed { lambda } => lambda * lambda,
            Self::MaxCondition { kappa_max } => {
                (sigma_max * sigma_max - kappa_max * sigma_min * sigma_min) / (kappa_max - 1.0)
            }
            Self::MaxJointChange { max_joint_change } => {
                let l = dx_norm / (2.0 * max_joint_change);
                l * l
            }
            Self::SmallestSingular { max_joint_change } => {
                if sigma_min >= dx_norm / max_joint_change {
                    0.0
                } else {
                    dx_norm * sigma_min / max_joint_change - sigma_min * sigma_min
                }
            }
            Self::MaxRelativeError { max_relative_error } => {
                sigma_min * sigma_min * max_relative_error / (1.0 - max_relative_error)
            }
            Self::NakamuraChiaverini {
                epsilon,
                lambda_max,
            } => {
                if sigma_min >= epsilon {
                    0.0
                } else {
                    let r = sigma_min / epsilon;
                    (1.0 - r * r) * lambda_max * lambda_max
                }
            }
        };
        if l2.is_finite() && l2 > 0.0 {
            l2.sqrt()
        } else {
            0.0
        }
    }
}

/// Manipulability `sqrt(det(J J^T))` (Eq. 3.37) from a Cholesky factor of `J J^T`:
/// `det = prod(diag L)^2`, so the measure is `prod(diag L)`.
pub fn manipulability_from_cholesky(chol: &Cholesky) -> f64 {
    (0..chol.dim()).map(|i| chol.factor[(i, i)]).product()
}
