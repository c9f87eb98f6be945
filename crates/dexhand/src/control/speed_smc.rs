//! Outer speed loop: first-order sliding-mode control (thesis Eq. 4.38-4.41).
//!
//! `s = w* - w` (Eq. 4.38) and
//!
//! ```text
//! i* = (|dw*/dt + b2 T_l_hat| + c |s|) / b1 * tanh(s)        (Eq. 4.41 with tanh for sign)
//! ```
//!
//! with `b1 = N eta Kt / J`, `b2 = 1/J` (Eq. 4.37 with the gear ratio, docs/DESIGN.md) and
//! `T_l_hat` the nominal friction ([`super::NominalFriction`]). `c` is not given in the
//! thesis: 1000 1/s by default.

use super::{ControlError, Measurement, SmcPlant, SwitchLaw};
use crate::actuation::ActuatorParams;
use crate::error::{check_range, Range};
use serde::Serialize;

/// Speed-SMC settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedSmcParams {
    /// Gain `c` on `|s|`, 1/s. Default 1000. Range [0, 1e7].
    pub c: f64,
    /// Switching function. Default `tanh`.
    pub law: SwitchLaw,
}

impl Default for SpeedSmcParams {
    fn default() -> Self {
        Self {
            c: 1000.0,
            law: SwitchLaw::Tanh,
        }
    }
}

/// Speed reference: `w*` (rad/s) and `dw*/dt` (rad/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpeedReference {
    /// Reference speed, rad/s.
    pub omega: f64,
    /// Reference acceleration, rad/s².
    pub accel: f64,
}

/// The speed SMC. Reads `theta` (for the nominal friction) and `omega`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedSmc {
    plant: SmcPlant,
    params: SpeedSmcParams,
}

impl SpeedSmc {
    /// Builds the controller from its settings and the nominal actuator parameters.
    pub fn new(params: SpeedSmcParams, actuator: &ActuatorParams) -> Result<Self, ControlError> {
        check_range("c", params.c, Range::closed(0.0, 1e7))?;
        Ok(Self {
            plant: SmcPlant::new(actuator)?,
            params,
        })
    }

    /// Current reference `i*`, A.
    #[inline]
    pub fn step(&mut self, r: SpeedReference, m: &Measurement, _dt: f64) -> f64 {
        let s = r.omega - m.omega;
        self.plant
            .current_reference(r.accel, s, m, self.params.c, self.params.law)
    }
}
