//! Contact and external loads on the joint (`T_object` of thesis Eq. 4.10; Eq. 4.52-4.53).
//!
//! The thesis could not simulate force (sec. 4.3.4). dexhand adds a spring-damper wall for the
//! fingertip (docs/DESIGN.md section 3): the fingertip of the straight finger sits at the lever
//! `L` from the FFJ3 axis, penetrates the wall by `x = L (th_joint - th_wall)` when the joint
//! passes the wall angle, and feels the normal force `F = max(0, k x + d L w_joint)` (a wall
//! never pulls). The joint torque is `tau = J^T F` (Eq. 4.53), which for the straight finger
//! is `L F`; [`joint_torques_from_force`] applies Eq. 4.53 for any fingertip Jacobian.

use super::ActuatorError;
use crate::error::{check_range, Range};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;

/// A spring-damper wall at a joint angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wall {
    /// Joint angle at which the fingertip touches the wall, rad. Default 0.5. Range [-3.2, 3.2].
    pub angle: f64,
    /// Normal stiffness `k`, N/m. Default 1000. Range [0, 1e7].
    pub stiffness: f64,
    /// Normal damping `d`, N s/m. Default 0.5. Range [0, 1e4].
    pub damping: f64,
    /// Lever `L` from the FFJ3 axis to the fingertip, m (straight finger). Default 0.096.
    /// Range (0, 1].
    pub lever: f64,
}

impl Default for Wall {
    fn default() -> Self {
        Self {
            angle: 0.5,
            stiffness: 1000.0,
            damping: 0.5,
            lever: 0.096,
        }
    }
}

impl Wall {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range(
            "wall_angle",
            self.angle,
            Range::closed(-3.2, 3.2).unit("rad"),
        )?;
        check_range(
            "wall_k",
            self.stiffness,
            Range::closed(0.0, 1e7).unit("N/m"),
        )?;
        check_range(
            "wall_d",
            self.damping,
            Range::closed(0.0, 1e4).unit("N s/m"),
        )?;
        check_range("lever", self.lever, Range::open_low(0.0, 1.0).unit("m"))?;
        Ok(())
    }

    /// Fingertip normal force, N (>= 0), for the joint angle and speed (rad, rad/s).
    pub fn force(&self, theta_joint: f64, omega_joint: f64) -> f64 {
        let x = self.lever * (theta_joint - self.angle);
        if x <= 0.0 {
            return 0.0;
        }
        (self.stiffness * x + self.damping * self.lever * omega_joint).max(0.0)
    }

    /// Joint torque of the wall, N m, positive (it opposes positive motion):
    /// `tau = L F` (Eq. 4.53 for the straight finger).
    pub fn torque(&self, theta_joint: f64, omega_joint: f64) -> f64 {
        self.lever * self.force(theta_joint, omega_joint)
    }

    /// Joint angle at which the static wall force equals `force` N.
    pub fn angle_for_force(&self, force: f64) -> f64 {
        if self.stiffness <= 0.0 {
            return self.angle;
        }
        self.angle + force / (self.stiffness * self.lever)
    }
}

/// A trapezoidal load torque: ramps from 0 to `amplitude` over `ramp` s from `t_on`, holds,
/// ramps back to 0 over `ramp` s from `t_off` (thesis Fig. 4.31).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrapezoidLoad {
    /// Load-side torque, N m, positive when it opposes positive motion.
    pub amplitude: f64,
    /// Start of the ramp-in, s.
    pub t_on: f64,
    /// Start of the ramp-out, s (>= `t_on + ramp`).
    pub t_off: f64,
    /// Ramp duration, s (>= 0).
    pub ramp: f64,
}

impl TrapezoidLoad {
    /// Checks the timing and amplitude.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range(
            "disturbance amplitude",
            self.amplitude,
            Range::closed(-100.0, 100.0).unit("N m"),
        )?;
        check_range("dist_ramp", self.ramp, Range::closed(0.0, 1e3).unit("s"))?;
        check_range("dist_t_on", self.t_on, Range::closed(0.0, 1e4).unit("s"))?;
        check_range(
            "dist_t_off",
            self.t_off,
            Range::closed(self.t_on + self.ramp, 1e4).unit("s (from dist_t_on + dist_ramp)"),
        )?;
        Ok(())
    }

    /// Load torque at time `t`, N m.
    pub fn torque(&self, t: f64) -> f64 {
        let ramp = |tau: f64| {
            if self.ramp <= 0.0 {
                if tau >= 0.0 {
                    1.0
                } else {
                    0.0
                }
            } else {
                (tau / self.ramp).clamp(0.0, 1.0)
            }
        };
        self.amplitude * (ramp(t - self.t_on) - ramp(t - self.t_off))
    }
}

/// A load torque linearised about the joint angle where it was evaluated:
/// `tau(theta) = torque + stiffness (theta - theta0)`, cut at zero where it would change sign
/// (a contact relieved by the joint's motion stops pushing; it never pulls). This is how a
/// whole-hand contact, evaluated once per contact update, loads a joint between updates: the
/// massless joint side of the backlash then moves only until the relieved contact torque
/// meets the friction ([`super::Actuator`]'s free-joint relaxation), instead of crossing
/// the whole play under a torque held constant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct LinearisedLoad {
    /// Torque at `theta0`, N m, positive opposing positive motion.
    pub torque: f64,
    /// Joint angle of the evaluation, rad.
    pub theta0: f64,
    /// `d tau / d theta` >= 0, N m/rad (a compliant contact stiffens as the joint presses in).
    pub stiffness: f64,
}

impl LinearisedLoad {
    /// Torque at the joint angle `theta`, N m.
    #[inline]
    pub fn torque(&self, theta: f64) -> f64 {
        let tau = self.torque + self.stiffness * (theta - self.theta0);
        if tau * self.torque < 0.0 {
            0.0
        } else {
            tau
        }
    }
}

/// Everything outside the actuator that loads the joint: `T_object` of Eq. 4.10.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ExternalLoad {
    /// Optional fingertip wall.
    pub wall: Option<Wall>,
    /// Optional load-torque disturbance.
    pub disturbance: Option<TrapezoidLoad>,
    /// Optional linearised load (the closed loop's contacts).
    pub linearised: Option<LinearisedLoad>,
}

impl ExternalLoad {
    /// Checks the parts.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        if let Some(w) = &self.wall {
            w.validate()?;
        }
        if let Some(d) = &self.disturbance {
            d.validate()?;
        }
        Ok(())
    }

    /// Total external load torque at time `t` for the joint angle and speed, N m, positive
    /// when it opposes positive motion.
    #[inline]
    pub fn torque(&self, t: f64, theta_joint: f64, omega_joint: f64) -> f64 {
        let mut tau = 0.0;
        if let Some(w) = &self.wall {
            tau += w.torque(theta_joint, omega_joint);
        }
        if let Some(d) = &self.disturbance {
            tau += d.torque(t);
        }
        if let Some(l) = &self.linearised {
            tau += l.torque(theta_joint);
        }
        tau
    }

    /// Fingertip force of the wall, N (0 without a wall).
    pub fn force(&self, theta_joint: f64, omega_joint: f64) -> f64 {
        self.wall
            .as_ref()
            .map_or(0.0, |w| w.force(theta_joint, omega_joint))
    }
}

/// Joint torques for a fingertip force, `tau = J^T F` (thesis Eq. 4.53).
///
/// `jacobian` is the fingertip Jacobian with at least 3 rows; its first 3 rows (linear
/// velocity, m/rad, same frame as `force`) are used, so a 6 x n geometric Jacobian works as is.
/// `force` in N, `out` (length n) receives N m.
pub fn joint_torques_from_force(
    jacobian: &DMatrix<f64>,
    force: &Vector3<f64>,
    out: &mut DVector<f64>,
) -> Result<(), ActuatorError> {
    if jacobian.nrows() < 3 {
        return Err(ActuatorError::Dimension {
            name: "jacobian rows",
            expected: 3,
            got: jacobian.nrows(),
        });
    }
    if out.len() != jacobian.ncols() {
        return Err(ActuatorError::Dimension {
            name: "out",
            expected: jacobian.ncols(),
            got: out.len(),
        });
    }
    for (j, o) in out.iter_mut().enumerate() {
        *o = (0..3).map(|r| jacobian[(r, j)] * force[r]).sum();
    }
    Ok(())
}
