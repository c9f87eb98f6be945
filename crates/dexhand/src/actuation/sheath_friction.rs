//! Tendon-sheath (plus motor-gearbox) friction, identified as a polynomial of the joint angle
//! (thesis Eq. 4.11, Table 4.1).
//!
//! How dexhand reads Table 4.1 (docs/DESIGN.md section 3): "1.4554 10e-8" means 1.4554e-8; the
//! polynomial variable is the **joint angle in degrees** (joint side of the backlash), clipped
//! to the identified range [-10, 90] deg; the polynomial value is a **motor-side torque in
//! mN m**, signed as a reaction (negative for positive motion). The load-side friction
//! magnitude is therefore `N eta |Fc| 1e-3` N m; it always opposes motion, and the branch
//! (row of Table 4.1) is chosen by the direction of motion, or of the net drive at rest.
//! Static friction equals kinetic friction (sec. 4.1.3); sticking is handled in
//! [`crate::actuation::backlash`].

use super::ActuatorError;
use crate::error::{check_range, Range};
use serde::Serialize;

/// Direction of motion (or of the net drive at rest), selecting a row of Table 4.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Direction {
    /// `dtheta/dt > 0` (flexion).
    Positive,
    /// `dtheta/dt < 0` (extension).
    Negative,
}

impl Direction {
    /// +1 or -1.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Positive => 1.0,
            Direction::Negative => -1.0,
        }
    }

    /// Direction of a signed quantity; zero counts as positive.
    pub fn of(x: f64) -> Self {
        if x < 0.0 {
            Direction::Negative
        } else {
            Direction::Positive
        }
    }
}

/// Friction polynomials of Table 4.1, coefficients `[a1, a2, a3, a4, a5]` of
/// `Fc = a1 th^4 + a2 th^3 + a3 th^2 + a4 th + a5` (th in degrees, Fc in mN m, motor side).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SheathFriction {
    /// Coefficients for positive motion (first row of Table 4.1).
    pub positive: [f64; 5],
    /// Coefficients for negative motion (second row of Table 4.1).
    pub negative: [f64; 5],
    /// Lower end of the identified range, deg. Default -10.
    pub min_angle_deg: f64,
    /// Upper end of the identified range, deg. Default 90.
    pub max_angle_deg: f64,
    /// Multiplier on the friction magnitude (1 = Table 4.1, 0 = frictionless). Range [0, 100].
    pub scale: f64,
}

impl Default for SheathFriction {
    fn default() -> Self {
        Self {
            positive: [
                1.4554e-8,
                -3.297202e-6,
                1.51229149e-5,
                6.930741273e-4,
                -1.376147477,
            ],
            negative: [
                -1.52716e-8,
                1.6828153e-6,
                -3.58629942e-5,
                -6.03088395e-4,
                0.9542918409,
            ],
            min_angle_deg: -10.0,
            max_angle_deg: 90.0,
            scale: 1.0,
        }
    }
}

impl SheathFriction {
    /// Checks the coefficients and ranges.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        for a in self.positive.iter().chain(self.negative.iter()) {
            check_range("friction coefficient", *a, Range::closed(-1e6, 1e6))?;
        }
        check_range(
            "min_angle_deg",
            self.min_angle_deg,
            Range::closed(-360.0, 360.0).unit("deg"),
        )?;
        check_range(
            "max_angle_deg",
            self.max_angle_deg,
            Range::open_low(self.min_angle_deg, 360.0).unit("deg (above min_angle_deg)"),
        )?;
        check_range("friction_scale", self.scale, Range::closed(0.0, 100.0))?;
        Ok(())
    }

    /// Polynomial value of Eq. 4.11 as printed: motor-side torque in mN m, signed as a reaction,
    /// for the joint angle `theta_joint` (rad, converted to degrees and clipped to the range).
    pub fn motor_side_mnm(&self, theta_joint: f64, dir: Direction) -> f64 {
        let deg = theta_joint
            .to_degrees()
            .clamp(self.min_angle_deg, self.max_angle_deg);
        let a = match dir {
            Direction::Positive => &self.positive,
            Direction::Negative => &self.negative,
        };
        (((a[0] * deg + a[1]) * deg + a[2]) * deg + a[3]) * deg + a[4]
    }

    /// Load-side friction magnitude `scale N eta |Fc| 1e-3`, N m, where `n_eta = N eta`.
    /// Always >= 0; the caller gives it the sign that opposes motion.
    pub fn load_side_magnitude(&self, theta_joint: f64, dir: Direction, n_eta: f64) -> f64 {
        self.scale * n_eta * self.motor_side_mnm(theta_joint, dir).abs() * 1e-3
    }

    /// Largest load-side magnitude over both directions for joint angles in `[lo, hi]` rad,
    /// sampled at 1001 points.
    pub fn peak_load_side(&self, lo: f64, hi: f64, n_eta: f64) -> f64 {
        let n = 1000;
        (0..=n)
            .map(|k| lo + (hi - lo) * k as f64 / n as f64)
            .flat_map(|th| {
                [
                    self.load_side_magnitude(th, Direction::Positive, n_eta),
                    self.load_side_magnitude(th, Direction::Negative, n_eta),
                ]
            })
            .fold(0.0, f64::max)
    }
}
