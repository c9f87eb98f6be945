//! Outer torque loop of the hybrid position/speed/torque control (thesis Fig. 4.43-4.45).
//!
//! The torque reference becomes a current reference `tau* / (N eta Kt)` (the cascade does
//! this), and a PI on the current error `i_tau* - i` (Kp = 10 deg/A, Ki = 50 deg/(A s),
//! Fig. 4.44) outputs a position-reference offset in **degrees**, clamped to `+-10 deg` with
//! anti-windup (the integral stops growing while the output is saturated in its direction),
//! as the thesis notes for both torque tests. No derivative: the current is fast (sec. 4.4.5).

use super::{ControlError, Measurement};
use crate::error::{check_range, Range};
use serde::Serialize;

/// Torque-PI gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TorquePiParams {
    /// Proportional gain, deg/A. Default 10. Range [0, 1e5].
    pub kp: f64,
    /// Integral gain, deg/(A s). Default 50. Range [0, 1e5].
    pub ki: f64,
    /// Output clamp, deg. Default 10. Range (0, 180].
    pub limit_deg: f64,
}

impl Default for TorquePiParams {
    fn default() -> Self {
        Self {
            kp: 10.0,
            ki: 50.0,
            limit_deg: 10.0,
        }
    }
}

impl TorquePiParams {
    /// Checks the gains.
    pub fn validate(&self) -> Result<(), ControlError> {
        check_range("torque_kp", self.kp, Range::closed(0.0, 1e5))?;
        check_range("torque_ki", self.ki, Range::closed(0.0, 1e5))?;
        Ok(check_range(
            "torque_limit_deg",
            self.limit_deg,
            Range::open_low(0.0, 180.0),
        )?)
    }
}

/// The torque (current) PI. Reads `current` of the [`Measurement`].
#[derive(Debug, Clone, PartialEq)]
pub struct TorquePi {
    params: TorquePiParams,
    integral: f64,
}

impl TorquePi {
    /// Builds the controller.
    pub fn new(params: TorquePiParams) -> Result<Self, ControlError> {
        params.validate()?;
        Ok(Self {
            params,
            integral: 0.0,
        })
    }

    /// Position-reference offset, **rad**, for the current reference `i_ref` (A) after a
    /// sampling period `dt` (s).
    pub fn step(&mut self, i_ref: f64, m: &Measurement, dt: f64) -> f64 {
        let p = &self.params;
        let e = i_ref - m.current;
        let lim = p.limit_deg;
        let candidate = self.integral + p.ki * e * dt;
        let out = p.kp * e + candidate;
        // conditional integration: freeze the integral when it would push further into saturation
        if out.abs() <= lim || out * e < 0.0 {
            self.integral = candidate.clamp(-lim, lim);
        }
        (p.kp * e + self.integral).clamp(-lim, lim).to_radians()
    }
}
