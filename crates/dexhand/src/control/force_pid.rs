//! Outer force loop of the hybrid position/speed/force control (thesis Fig. 4.40, 4.41).
//!
//! A PID on the fingertip force error `e = F* - F` whose output, in **degrees of joint
//! angle**, is added to the position reference (the cascade of Fig. 4.15.a): more force
//! asked, more displacement into the object. Gains of Fig. 4.41: `Kp = 1.5`, `Ki = 1.5`,
//! `Kd = 0.3` (deg/N, deg/(N s), deg s/N). The derivative acts on the error through a
//! first-order filter (time constant 50 ms, docs/DESIGN.md), which produces the position-reference
//! peaks the thesis notes at each new force reference. The integral is clamped so that the
//! output stays within `+-limit_deg` (anti-windup; the limit is a dexhand choice, 20 deg).
//! The loop is meant to be stepped at its sampling period (20 ms in the real-time set-up).

use super::{ControlError, Measurement};
use crate::error::{check_range, Range};
use serde::Serialize;

/// Force-PID gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForcePidParams {
    /// Proportional gain, deg/N. Default 1.5. Range [0, 1e4].
    pub kp: f64,
    /// Integral gain, deg/(N s). Default 1.5. Range [0, 1e4].
    pub ki: f64,
    /// Derivative gain, deg s/N. Default 0.3. Range [0, 1e4].
    pub kd: f64,
    /// Derivative filter time constant, s. Default 0.05. Range [0, 10].
    pub derivative_filter: f64,
    /// Output limit, deg. Default 20. Range (0, 180].
    pub limit_deg: f64,
}

impl Default for ForcePidParams {
    fn default() -> Self {
        Self {
            kp: 1.5,
            ki: 1.5,
            kd: 0.3,
            derivative_filter: 0.05,
            limit_deg: 20.0,
        }
    }
}

impl ForcePidParams {
    /// Checks the gains.
    pub fn validate(&self) -> Result<(), ControlError> {
        check_range("force_kp", self.kp, Range::closed(0.0, 1e4))?;
        check_range("force_ki", self.ki, Range::closed(0.0, 1e4))?;
        check_range("force_kd", self.kd, Range::closed(0.0, 1e4))?;
        check_range(
            "force_filter",
            self.derivative_filter,
            Range::closed(0.0, 10.0),
        )?;
        Ok(check_range(
            "force_limit_deg",
            self.limit_deg,
            Range::open_low(0.0, 180.0),
        )?)
    }
}

/// The force PID. Reads `force` of the [`Measurement`].
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePid {
    params: ForcePidParams,
    integral: f64,
    filtered: f64,
    started: bool,
}

impl ForcePid {
    /// Builds the controller.
    pub fn new(params: ForcePidParams) -> Result<Self, ControlError> {
        params.validate()?;
        Ok(Self {
            params,
            integral: 0.0,
            filtered: 0.0,
            started: false,
        })
    }

    /// Position-reference offset, **rad** (the PID works in degrees, converted on output),
    /// for the force reference `f_ref` (N) after a sampling period `dt` (s, > 0).
    pub fn step(&mut self, f_ref: f64, m: &Measurement, dt: f64) -> f64 {
        let p = &self.params;
        let e = f_ref - m.force;
        if !self.started {
            self.started = true;
            self.filtered = e;
        }
        let prev = self.filtered;
        let a = if p.derivative_filter > 0.0 {
            dt / (p.derivative_filter + dt)
        } else {
            1.0
        };
        self.filtered += a * (e - self.filtered);
        let d = if dt > 0.0 {
            (self.filtered - prev) / dt
        } else {
            0.0
        };
        let lim = p.limit_deg;
        self.integral = (self.integral + p.ki * e * dt).clamp(-lim, lim);
        let out = (p.kp * e + self.integral + p.kd * d).clamp(-lim, lim);
        out.to_radians()
    }
}
