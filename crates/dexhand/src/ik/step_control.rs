//! Step control of the IK driver: the thesis's fixed clamps, or a trust region on them.
//!
//! Every method solves for the clamped task error: each tip's position error shortened to a
//! length (`dx_max`), its orientation error to an angle, and (SDLS family) the joint change
//! to `gamma_max` (Buss & Kim 2005). The thesis fixes these clamps, so a target 80 mm away
//! needs at least 80 / 3.5 = 23 steps whatever the method.
//!
//! [`StepControl::Adaptive`] makes the position clamp a trust-region radius `r` (Nocedal &
//! Wright 2006, Alg. 4.1). Its merit is the Huber function of the task error,
//! `H_r = sum_t w_t^2 (rho_r(||e_p,t||) + rho_r(L theta_t))` ([`huber_merit`]), whose gradient
//! in the task rows is exactly the clamped error the methods solve for, so every method's
//! step decreases it for a small enough `r` (the largest tip error need not fall: a step
//! trades a blocked tip's error against the others'). A trial step whose `H_r` rises is
//! rejected and retried from the same iterate with a smaller `r`; an accepted one compares
//! the decrease it reached with the one its linear model `e - J dq` predicted, and `r` grows
//! while the prediction holds and the clamp was binding, and shrinks when it does not.
//! A step that clamped nothing is extended along `dq` to the minimum of its linear model
//! (at most [`TrustRegion::max_extension`] times, inside `r`, `gamma_max` and the limits),
//! which undoes most of a damped method's shortening of the step near the target. Far
//! targets take a few long steps; near ones converge as the methods do without clamps.

use super::pose_error::{direction_error, rotation_error};
use super::settings::check_condition;
use super::{OrientationTarget, Targets};
use crate::data::HandData;
use crate::error::InputError;
use nalgebra::{Unit, Vector3};

/// How the driver sizes each step's clamps ([`crate::ik::IkSettings::step_control`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepControl {
    /// The thesis's fixed clamps: every step clamps each tip's error to
    /// [`dx_max`](crate::ik::IkSettings::dx_max), each orientation error to
    /// [`orientation_clamp`](crate::ik::IkSettings::orientation_clamp) and the SDLS joint
    /// change to [`gamma_max`](crate::ik::IkSettings::gamma_max). Every step is taken.
    Thesis,
    /// A trust region on the per-tip clamp (the module documentation).
    Adaptive(TrustRegion),
}

impl StepControl {
    /// The CLI names: `thesis`, `adaptive`.
    pub const NAMES: [&'static str; 2] = ["thesis", "adaptive"];

    /// The adaptive control with its default parameters.
    pub fn adaptive() -> Self {
        Self::Adaptive(TrustRegion::default())
    }

    /// The CLI name (also the [`Display`](std::fmt::Display) form); parameters are not part
    /// of it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Thesis => "thesis",
            Self::Adaptive(_) => "adaptive",
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// As [`TrustRegion::validate`].
    pub fn validate(&self) -> Result<(), InputError> {
        match self {
            Self::Thesis => Ok(()),
            Self::Adaptive(t) => t.validate(),
        }
    }
}

/// The adaptive control: users get it by default.
impl Default for StepControl {
    fn default() -> Self {
        Self::adaptive()
    }
}

/// The CLI name ([`StepControl::name`]).
impl std::fmt::Display for StepControl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Parses a CLI name ([`StepControl::NAMES`]) into the control with its default parameters.
impl std::str::FromStr for StepControl {
    type Err = InputError;

    fn from_str(name: &str) -> Result<Self, InputError> {
        match name {
            "thesis" => Ok(Self::Thesis),
            "adaptive" => Ok(Self::adaptive()),
            _ => Err(InputError::Parse {
                what: "step control",
                text: name.to_string(),
                reason: format!("known step controls: {}", Self::NAMES.join(", ")),
            }),
        }
    }
}

/// Parameters of the trust region of [`StepControl::Adaptive`]. The radius `r` (m) is the
/// per-tip position clamp; the orientation clamp is scaled with it
/// (`orientation_clamp r / dx_max`), and `gamma_max` stays the cap of one step's joint change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrustRegion {
    /// m: the radius of a solve's first step (and of the first step after a restart).
    /// Default 0.04.
    pub initial_radius: f64,
    /// m: the largest radius. Default 0.2 (beyond the hand's reach: no clamp).
    pub max_radius: f64,
    /// m: the smallest radius. Default 1e-5.
    pub min_radius: f64,
    /// The radius grows by this factor after an accepted step that reached at least
    /// `good_ratio` of its predicted decrease while the clamp was binding. Default 2.
    pub grow: f64,
    /// After a rejected step, or one that reached less than `poor_ratio` of its predicted
    /// decrease, the radius becomes this fraction of the smaller of the radius and the
    /// step's largest predicted tip motion `max_t ||J_t dq||`. Default 0.5.
    pub shrink: f64,
    /// See `grow`. Default 0.75.
    pub good_ratio: f64,
    /// See `shrink`. Default 0.25.
    pub poor_ratio: f64,
    /// The most a step that clamped no error is lengthened along `dq` towards the minimum
    /// `<e, J dq> / ||J dq||^2` of its linear model (1: never). Default 4.
    pub max_extension: f64,
}

impl Default for TrustRegion {
    fn default() -> Self {
        Self {
            initial_radius: 0.04,
            max_radius: 0.2,
            min_radius: 1e-5,
            grow: 2.0,
            shrink: 0.5,
            good_ratio: 0.75,
            poor_ratio: 0.25,
            max_extension: 4.0,
        }
    }
}

/// What one step did, as the trust region judges it (merits in m, as the driver's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// The merit of the iterate the step left.
    pub before: f64,
    /// The merit the step's linear model predicted (`e - J dq` per tip).
    pub predicted: f64,
    /// The merit reached.
    pub after: f64,
    /// m: the largest predicted tip motion `max_t ||J_t dq||`.
    pub motion: f64,
    /// Whether the radius clamped some tip's error.
    pub clamped: bool,
}

impl TrustRegion {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`InputError::OutOfRange`] naming the parameter.
    pub fn validate(&self) -> Result<(), InputError> {
        let check = check_condition;
        check(
            "min_radius",
            self.min_radius,
            self.min_radius.is_finite() && self.min_radius > 0.0,
            "finite, > 0 (m)",
        )?;
        check(
            "max_radius",
            self.max_radius,
            self.max_radius.is_finite() && self.max_radius >= self.min_radius,
            "finite, >= min_radius (m)",
        )?;
        check(
            "initial_radius",
            self.initial_radius,
            (self.min_radius..=self.max_radius).contains(&self.initial_radius),
            "in [min_radius, max_radius] (m)",
        )?;
        check(
            "grow",
            self.grow,
            self.grow.is_finite() && self.grow >= 1.0,
            "finite, >= 1",
        )?;
        check(
            "shrink",
            self.shrink,
            self.shrink > 0.0 && self.shrink < 1.0,
            "in (0, 1)",
        )?;
        check(
            "poor_ratio",
            self.poor_ratio,
            (0.0..1.0).contains(&self.poor_ratio),
            "in [0, 1)",
        )?;
        check(
            "good_ratio",
            self.good_ratio,
            self.good_ratio > self.poor_ratio && self.good_ratio <= 1.0,
            "in (poor_ratio, 1]",
        )?;
        check(
            "max_extension",
            self.max_extension,
            self.max_extension.is_finite() && self.max_extension >= 1.0,
            "finite, >= 1",
        )?;
        Ok(())
    }

    /// Judges a step taken with radius `radius`: `(accepted, next radius)`. A step is
    /// accepted unless its merit rose; the ratio `(before - after) / (before - predicted)`
    /// (taken as 1 when the model predicted no decrease) then grows or shrinks the radius.
    pub fn judge(&self, radius: f64, step: &StepOutcome) -> (bool, f64) {
        let shrunk = (self.shrink * radius.min(step.motion)).max(self.min_radius);
        if !(step.after <= step.before) {
            return (false, shrunk.min(radius));
        }
        let predicted = step.before - step.predicted;
        let ratio = if predicted > 0.0 {
            (step.before - step.after) / predicted
        } else {
            1.0
        };
        let next = if ratio < self.poor_ratio {
            shrunk.min(radius)
        } else if ratio >= self.good_ratio && step.clamped {
            (self.grow * radius).min(self.max_radius)
        } else {
            radius
        };
        (true, next)
    }
}

/// The trust region during one solve: the radius and the trial step waiting for its merit.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TrustState {
    /// The parameters.
    pub(crate) region: TrustRegion,
    /// m: the current radius.
    pub(crate) radius: f64,
    /// The last step, until the merit it reached is known.
    pub(crate) trial: Option<StepOutcome>,
}

impl TrustState {
    /// At the start of a solve.
    pub(crate) fn new(region: TrustRegion) -> Self {
        Self {
            region,
            radius: region.initial_radius,
            trial: None,
        }
    }

    /// Judges the pending trial by the merit `after` it reached and moves the radius
    /// ([`TrustRegion::judge`]): `Some(accepted)`, or `None` with no trial pending.
    pub(crate) fn judge(&mut self, after: f64) -> Option<bool> {
        let step = self.trial.take()?;
        let (accepted, next) = self
            .region
            .judge(self.radius, &StepOutcome { after, ..step });
        self.radius = next;
        Some(accepted)
    }

    /// The factor `a >= 1` that lengthens a step that clamped nothing: the minimum of its
    /// linear model `cross / change2`, at most `max_extension`, with its tip motion inside
    /// the radius and its largest joint change `a largest` inside `gamma_max`.
    pub(crate) fn extension(&self, model: &LinearModel, largest: f64, gamma_max: f64) -> f64 {
        if !(model.change2 > 0.0 && model.motion > 0.0 && largest > 0.0) {
            return 1.0;
        }
        (model.cross / model.change2)
            .min(self.region.max_extension)
            .min(self.radius / model.motion)
            .min(gamma_max / largest)
            .max(1.0)
    }
}

/// The Huber function `x^2 / 2` for `x <= r`, `r x - r^2 / 2` beyond (`x >= 0`): its
/// derivative `min(x, r)` is the clamped length.
pub(crate) fn huber(x: f64, r: f64) -> f64 {
    if x <= r {
        0.5 * x * x
    } else {
        r * (x - 0.5 * r)
    }
}

/// The trust region's merit (m^2): `sum_t w_t^2 (rho_r(||e_p,t||) + rho_r(L theta_t))` over
/// the targeted tips, from each tip's distance `tip_err[t]` (m) and orientation error
/// `tip_orientation_err[t]` (rad), `L` the orientation scale (m/rad).
pub(crate) fn huber_merit(
    targets: &Targets,
    tip_err: &[f64],
    tip_orientation_err: &[f64],
    orientation_scale: f64,
    r: f64,
) -> f64 {
    targets
        .targeted()
        .map(|t| {
            let w = targets.weight(t);
            let turn = orientation_scale * tip_orientation_err[t];
            w * w * (huber(tip_err[t], r) + huber(turn, r))
        })
        .sum()
}

/// The linear model of a step `dq` from the iterate in `data`, in the task's weighting.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct LinearModel {
    /// m^2: the Huber merit ([`huber_merit`]) of the predicted errors `e - J dq`.
    pub huber: f64,
    /// m^2: `<e, J dq>` (unclamped errors).
    pub cross: f64,
    /// m^2: `||J dq||^2`.
    pub change2: f64,
    /// m: the largest predicted tip motion `max_t ||J_p,t dq||`.
    pub motion: f64,
}

/// The linear model of the step `dq` (`(n)` rad) from the iterate in `data` (FK and
/// Jacobians computed there): per targeted tip the predicted change `J_p dq` of the position
/// and `L J_w dq` of the orientation (for a direction target the part of `J_w dq` that turns
/// the direction), against the unclamped errors `e_p` and `L theta u`, weighted by `w_t`, with
/// the Huber merit for the radius `r`.
pub(crate) fn linear_model(
    data: &HandData,
    targets: &Targets,
    dq: &[f64],
    orientation_scale: f64,
    r: f64,
) -> LinearModel {
    let l = orientation_scale;
    let (jp, jw) = (&data.jacobian_position, &data.jacobian_orientation);
    let (rows_p, rows_w) = (jp.nrows(), jw.nrows());
    let (sp, sw) = (jp.as_slice(), jw.as_slice());
    let mut model = LinearModel::default();
    for t in targets.targeted() {
        let (mut dp, mut dw) = ([0.0; 3], [0.0; 3]);
        let orientation = targets.orientation(t);
        let rotates = !matches!(orientation, OrientationTarget::Free);
        for (j, &d) in dq.iter().enumerate() {
            if d == 0.0 {
                continue;
            }
            for k in 0..3 {
                dp[k] += sp[j * rows_p + 3 * t + k] * d;
            }
            if rotates {
                for k in 0..3 {
                    dw[k] += sw[j * rows_w + 3 * t + k] * d;
                }
            }
        }
        let dp = Vector3::from(dp);
        let e = targets.position(t).expect("targeted tip") - data.tip_position(t);
        model.motion = model.motion.max(dp.norm());
        let rotation = &data.tip_poses[t].rotation;
        let dw = Vector3::from(dw);
        let (ew, dw) = match orientation {
            OrientationTarget::Free => (Vector3::zeros(), dw),
            OrientationTarget::Full(q) => (rotation_error(q, rotation), dw),
            OrientationTarget::Direction { direction, axis } => {
                let d = Unit::new_normalize(rotation * axis.into_inner());
                (
                    direction_error(direction, &d),
                    dw - d.into_inner() * d.dot(&dw),
                )
            }
        };
        let (ew, dw) = (l * ew, l * dw);
        let w2 = targets.weight(t).powi(2);
        model.huber += w2 * (huber((e - dp).norm(), r) + huber((ew - dw).norm(), r));
        model.cross += w2 * (e.dot(&dp) + ew.dot(&dw));
        model.change2 += w2 * (dp.norm_squared() + dw.norm_squared());
    }
    model
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(before: f64, predicted: f64, after: f64) -> StepOutcome {
        StepOutcome {
            before,
            predicted,
            after,
            motion: 0.01,
            clamped: true,
        }
    }

    /// A rise is rejected and shrinks the radius below the step's motion; a decrease as
    /// predicted grows it only when the clamp was binding; a poor decrease is kept but
    /// shrinks it; the bounds hold.
    #[test]
    fn judge_rejects_rises_and_moves_the_radius_with_the_ratio() {
        let t = TrustRegion::default();
        let (ok, r) = t.judge(0.04, &outcome(0.05, 0.01, 0.051));
        assert!(!ok && r <= 0.5 * 0.01 + 1e-18);
        let (ok, r) = t.judge(0.04, &outcome(0.05, 0.01, 0.012));
        assert!(ok && r == 0.08);
        let unclamped = StepOutcome {
            clamped: false,
            ..outcome(0.05, 0.01, 0.012)
        };
        assert_eq!(t.judge(0.04, &unclamped), (true, 0.04));
        let (ok, r) = t.judge(0.04, &outcome(0.05, 0.01, 0.045));
        assert!(ok && r < 0.04);
        assert_eq!(t.judge(0.15, &outcome(0.05, 0.01, 0.01)).1, t.max_radius);
        assert_eq!(
            t.judge(1e-5, &outcome(0.05, 0.01, 0.06)).1,
            t.min_radius,
            "never below min_radius"
        );
        // a NaN merit is a rejection
        assert!(!t.judge(0.04, &outcome(0.05, 0.01, f64::NAN)).0);
    }

    #[test]
    fn names_round_trip_and_bad_parameters_are_refused() {
        for name in StepControl::NAMES {
            let c: StepControl = name.parse().unwrap();
            assert_eq!(c.to_string(), name);
            c.validate().unwrap();
        }
        assert!("fixed".parse::<StepControl>().is_err());
        let with = |change: fn(&mut TrustRegion)| {
            let mut t = TrustRegion::default();
            change(&mut t);
            t
        };
        let bad = [
            with(|t| t.shrink = 1.0),
            with(|t| t.grow = 0.5),
            with(|t| t.initial_radius = 1.0),
            with(|t| t.good_ratio = 0.1),
            with(|t| t.min_radius = 0.0),
            with(|t| t.max_extension = 0.5),
        ];
        for t in bad {
            assert!(StepControl::Adaptive(t).validate().is_err(), "{t:?}");
        }
    }
}
