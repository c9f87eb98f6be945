//! Settings of the IK driver, with documented defaults and validation.

use super::StepControl;
use crate::error::{InputError, OutOfRange};

/// How the driver treats joint limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LimitHandling {
    /// Every iterate stays inside the limits (default): a joint at a limit whose step points
    /// outward leaves the solve for that step (its column is zeroed and the step re-solved);
    /// a joint at a limit whose steepest-descent component `(J^T e)_j` points outward leaves
    /// it before the first solve (the binding set, which saves most re-solves); a joint that
    /// would cross its limit during the step stops on it.
    #[default]
    Enforce,
    /// Limits are ignored (the thesis's plain methods).
    Ignore,
}

/// Settings of [`crate::ik::IkSolve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Stop when every targeted tip is within this distance (m) and every orientation
    /// target within `orientation_tolerance`. Default 1e-4 (0.1 mm).
    pub tolerance: f64,
    /// Stop only when every orientation target is within this angle (rad): the log-map
    /// angle of `R_target R^T` for a full orientation, the angle between the two directions
    /// for a direction target. Default 0.1 deg.
    pub orientation_tolerance: f64,
    /// The length `L` (m/rad) that scales orientation rows and errors, so a task row of
    /// `L J_w` and an error of `L theta` are in metres like the position rows: one radian of
    /// tip rotation weighs like `L` of tip travel. Default 0.05 m, about a Shadow fingertip's
    /// distance to its J2 axis (51 mm for the index finger), so a rotation of the last two
    /// phalanges and the tip travel it causes weigh alike.
    pub orientation_scale: f64,
    /// Per-tip clamp of the orientation error (rad), the analogue of `dx_max`: the rotation
    /// vector is shortened to this angle before the solve. Default `dx_max / L` = 0.07 rad
    /// (4.0 deg): a clamped orientation error then has the same length in the scaled rows as
    /// a clamped position error, and a 4 deg turn of a joint 50 mm behind the tip moves the
    /// tip 3.5 mm, the step the position clamp allows. `f64::INFINITY` disables. The
    /// adaptive step control clamps at `r / L` instead, `r` its radius.
    pub orientation_clamp: f64,
    /// Iteration cap. Default 500.
    pub max_iterations: usize,
    /// Per-tip error clamp `dx_max` (m): each tip's error vector is shortened to this length
    /// before the solve (Buss & Kim; thesis: 3.5 mm). `f64::INFINITY` disables. Default 3.5e-3.
    /// With the adaptive step control the trust region's radius takes its place in a solve
    /// (it still clamps the steps of [`crate::ik::IkSolve::iterate`]).
    pub dx_max: f64,
    /// Largest joint change per step, `gamma_max` (rad), used by the SDLS family and as a
    /// safety clamp of the transpose method, and the bound of the adaptive step control's
    /// extension of a step for every method. Default 45 deg.
    pub gamma_max: f64,
    /// How each step's clamps are sized: the thesis's fixed `dx_max` / `orientation_clamp`
    /// / `gamma_max` ([`StepControl::Thesis`]), or a trust region on the per-tip clamp
    /// ([`StepControl::Adaptive`], the default; [`IkSettings::thesis`] gives the thesis's).
    /// [`crate::ik::IkSolve::iterate`] always takes one step with the fixed clamps.
    pub step_control: StepControl,
    /// Joint limit handling. Default [`LimitHandling::Enforce`].
    pub limits: LimitHandling,
    /// Keep `J1 <= J2` on the coupled distal pairs: after each step a pair that violates it is
    /// projected onto `J1 = J2` (both set to their mean). Default `false` (the thesis treats
    /// the 24 joints as independent).
    pub honour_couplings: bool,
    /// The solve has stalled when the best error has not dropped by `stall_ratio` (relative)
    /// for `stall_window` iterations (or every joint is blocked). Defaults 10 and 5e-3.
    pub stall_window: usize,
    /// See `stall_window`.
    pub stall_ratio: f64,
    /// Restarts after a stall whose residual is at most `restart_below` (m): a residual of
    /// the size of a finger on a target the tips can reach is typically a local minimum made
    /// by the joint limits (the LEAP Hand's thumb stalls 20-70 mm away), not unreachability.
    /// Each restart continues from the best iterate with the joints of the tips still off
    /// their targets moved by a deterministic pseudo-random fraction of their range (15 %,
    /// 30 %, 50 %, then drawn afresh over the whole range; clamped into the limits), the
    /// other joints kept, so the same input gives the same output. A stall with a larger
    /// residual ends the solve at once. Defaults 8 restarts, 100 mm (docs/BENCHMARKS.md
    /// section 16).
    pub restarts: usize,
    /// See `restarts`.
    pub restart_below: f64,
    /// Record every iterate (joint values, tip errors) in the report. Allocates; default off.
    pub record_trace: bool,
    /// Report the last iterate instead of the best one when the solve ends at
    /// `max_iterations` (a converged solve's last iterate is its best; a stalled one still
    /// reports its best). Default `false`. A tracking loop that runs a few iterations per tick
    /// and warm-starts the next tick from the result needs `true`: the SDLS family may raise
    /// the largest tip error for a step or two on the way (ESDLS's joint-limit rows do), and
    /// returning the best iterate would then hand back the seed every tick and never move.
    pub report_last_iterate: bool,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-4,
            orientation_tolerance: 0.1f64.to_radians(),
            orientation_scale: 0.05,
            orientation_clamp: 0.07,
            max_iterations: 500,
            dx_max: 3.5e-3,
            gamma_max: std::f64::consts::FRAC_PI_4,
            step_control: StepControl::default(),
            limits: LimitHandling::Enforce,
            honour_couplings: false,
            stall_window: 10,
            stall_ratio: 5e-3,
            restarts: 8,
            restart_below: 0.1,
            record_trace: false,
            report_last_iterate: false,
        }
    }
}

impl IkSettings {
    /// The defaults with the thesis's fixed clamps ([`StepControl::Thesis`]): the settings
    /// of the thesis's experiments and of the closed loop, whose iterates they fix.
    pub fn thesis() -> Self {
        Self {
            step_control: StepControl::Thesis,
            ..Self::default()
        }
    }

    /// Checks every field's range.
    ///
    /// # Errors
    /// [`InputError::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), InputError> {
        check_condition(
            "tolerance",
            self.tolerance,
            self.tolerance.is_finite() && self.tolerance > 0.0,
            "finite, > 0 (m)",
        )?;
        check_condition(
            "orientation_tolerance",
            self.orientation_tolerance,
            self.orientation_tolerance.is_finite() && self.orientation_tolerance > 0.0,
            "finite, > 0 (rad)",
        )?;
        check_condition(
            "orientation_scale",
            self.orientation_scale,
            self.orientation_scale.is_finite() && self.orientation_scale > 0.0,
            "finite, > 0 (m/rad)",
        )?;
        check_condition(
            "orientation_clamp",
            self.orientation_clamp,
            self.orientation_clamp > 0.0 && !self.orientation_clamp.is_nan(),
            "> 0 (rad), or infinity",
        )?;
        check_condition(
            "max_iterations",
            self.max_iterations as f64,
            self.max_iterations >= 1,
            ">= 1",
        )?;
        check_condition(
            "dx_max",
            self.dx_max,
            self.dx_max > 0.0 && !self.dx_max.is_nan(),
            "> 0 (m), or infinity",
        )?;
        check_condition(
            "gamma_max",
            self.gamma_max,
            self.gamma_max.is_finite() && self.gamma_max > 0.0,
            "finite, > 0 (rad)",
        )?;
        check_condition(
            "stall_window",
            self.stall_window as f64,
            self.stall_window >= 1,
            ">= 1",
        )?;
        check_condition(
            "restart_below",
            self.restart_below,
            self.restart_below.is_finite() && self.restart_below >= 0.0,
            "finite, >= 0 (m)",
        )?;
        check_condition(
            "stall_ratio",
            self.stall_ratio,
            self.stall_ratio.is_finite() && (0.0..1.0).contains(&self.stall_ratio),
            "in [0, 1)",
        )?;
        self.step_control.validate()
    }
}

/// `Ok` when `ok`, else an [`OutOfRange`] for `name = value` with the condition it breaks.
pub(crate) fn check_condition(
    name: &'static str,
    value: f64,
    ok: bool,
    condition: &'static str,
) -> Result<(), OutOfRange> {
    if ok {
        Ok(())
    } else {
        Err(OutOfRange::condition(name, value, condition))
    }
}
