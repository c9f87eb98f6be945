//! Outer position/speed loop: first-order sliding-mode control (thesis Eq. 4.45-4.48).
//!
//! `s = (w* - w) + lambda (th* - th)` (Eq. 4.45) and
//!
//! ```text
//! i* = (|dw*/dt + lambda w* - lambda w + b2 T_l_hat| + c |s|) / b1 * tanh(s)   (Eq. 4.48)
//! ```
//!
//! with `b1 = N eta Kt / J`, `b2 = 1/J` (with the gear ratio, docs/DESIGN.md), `T_l_hat` the
//! nominal friction only, `c` = 1000 1/s (not in the thesis), `lambda` = 30 1/s by default
//! (8, 30, 80 in Fig. 4.28-4.30). `w* = 0` unless feed-forward is asked for; `sign` may
//! replace `tanh`.

use super::{ControlError, Measurement, SmcPlant, SwitchLaw};
use crate::actuation::ActuatorParams;
use crate::error::{check_range, Range};
use serde::Serialize;

/// Position-SMC settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PositionSmcParams {
    /// Surface slope `lambda`, 1/s. Default 30. Range (0, 1e5].
    pub lambda: f64,
    /// Gain `c` on `|s|`, 1/s. Default 1000. Range [0, 1e7].
    pub c: f64,
    /// Switching function. Default `tanh`.
    pub law: SwitchLaw,
}

impl Default for PositionSmcParams {
    fn default() -> Self {
        Self {
            lambda: 30.0,
            c: 1000.0,
            law: SwitchLaw::Tanh,
        }
    }
}

/// Position reference: `th*` (rad), `w*` (rad/s), `dw*/dt` (rad/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PositionReference {
    /// Reference gearbox angle, rad.
    pub theta: f64,
    /// Reference speed (feed-forward), rad/s.
    pub omega: f64,
    /// Reference acceleration (feed-forward), rad/s².
    pub accel: f64,
}

/// The position/speed SMC. Reads `theta` and `omega`.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionSmc {
    plant: SmcPlant,
    params: PositionSmcParams,
}

impl PositionSmc {
    /// Builds the controller from its settings and the nominal actuator parameters.
    pub fn new(params: PositionSmcParams, actuator: &ActuatorParams) -> Result<Self, ControlError> {
        check_range("lambda", params.lambda, Range::open_low(0.0, 1e5))?;
        check_range("c", params.c, Range::closed(0.0, 1e7))?;
        Ok(Self {
            plant: SmcPlant::new(actuator)?,
            params,
        })
    }

    /// Sliding variable `s` of Eq. 4.45.
    #[inline]
    pub fn surface(&self, r: &PositionReference, m: &Measurement) -> f64 {
        (r.omega - m.omega) + self.params.lambda * (r.theta - m.theta)
    }

    /// Current reference `i*`, A.
    #[inline]
    pub fn step(&mut self, r: PositionReference, m: &Measurement, _dt: f64) -> f64 {
        let s = self.surface(&r, m);
        let l = self.params.lambda;
        let drive = r.accel + l * r.omega - l * m.omega;
        self.plant
            .current_reference(drive, s, m, self.params.c, self.params.law)
    }
}
