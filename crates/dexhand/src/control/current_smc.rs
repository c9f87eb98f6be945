//! Inner current loop: sliding-mode control with the reaching law of Eq. 4.35-4.36
//! (thesis Eq. 4.42-4.44).
//!
//! Sliding variable `s_i = i* - i` (Eq. 4.42). Imposing the reaching law
//! `ds_i/dt = -xi sgn(s_i) - gamma s_i` on the electrical equation of Eq. 4.37 (with
//! `di*/dt` neglected, as the reference comes from a switching outer loop) gives
//!
//! ```text
//! u = La (xi sgn(s_i) + gamma s_i) + Ra i + Kv N w,   saturated to [-u_max, u_max]
//! ```
//!
//! **Departure from print (docs/DESIGN.md):** the printed Eq. 4.44,
//! `u = (1/a1)(-xi sgn - gamma s) + a2 i + a3 w`, has the sign of the switching term reversed
//! (unstable: it drives `s_i` away from 0) and its `a2 i + a3 w` lacks the factor `1/a1`
//! (it would add `Ra/La i` volts instead of `Ra i`).

use super::{sign0, ControlError, Measurement};
use crate::actuation::ActuatorParams;
use crate::error::{check_range, Range};
use serde::Serialize;

/// Current-SMC gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurrentSmcParams {
    /// Reaching-law switching gain `xi`, A/s. Default 5. Range [0, 1e6].
    pub xi: f64,
    /// Reaching-law proportional gain `gamma`, 1/s. Default 20. Range [0, 1e6].
    pub gamma: f64,
    /// Voltage saturation `u_max`, V. Default 10 (the Q4 board). Range (0, 1000].
    pub u_max: f64,
}

impl Default for CurrentSmcParams {
    fn default() -> Self {
        Self {
            xi: 5.0,
            gamma: 20.0,
            u_max: 10.0,
        }
    }
}

impl CurrentSmcParams {
    /// Checks the gains.
    pub fn validate(&self) -> Result<(), ControlError> {
        check_range("xi", self.xi, Range::closed(0.0, 1e6))?;
        check_range("gamma", self.gamma, Range::closed(0.0, 1e6))?;
        Ok(check_range(
            "u_max",
            self.u_max,
            Range::open_low(0.0, 1000.0),
        )?)
    }
}

/// The current SMC. Reads `current` and `omega` of the [`Measurement`].
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentSmc {
    la: f64,
    ra: f64,
    kv_n: f64,
    params: CurrentSmcParams,
}

impl CurrentSmc {
    /// Builds the controller from its gains and the (nominal) actuator parameters.
    pub fn new(params: CurrentSmcParams, actuator: &ActuatorParams) -> Result<Self, ControlError> {
        params.validate()?;
        actuator.validate()?;
        Ok(Self {
            la: actuator.motor.inductance,
            ra: actuator.motor.resistance,
            kv_n: actuator.motor.speed_constant * actuator.gearbox.ratio,
            params,
        })
    }

    /// Unsaturated voltage of the corrected Eq. 4.44, V.
    #[inline]
    pub fn raw_voltage(&self, i_ref: f64, i: f64, w: f64) -> f64 {
        let s = i_ref - i;
        self.la * (self.params.xi * sign0(s) + self.params.gamma * s) + self.ra * i + self.kv_n * w
    }

    /// Voltage command for the current reference `i_ref` (A), saturated to `+-u_max`.
    /// `dt` is unused (the law is static) and kept for a uniform controller interface.
    #[inline]
    pub fn step(&mut self, i_ref: f64, m: &Measurement, _dt: f64) -> f64 {
        self.raw_voltage(i_ref, m.current, m.omega)
            .clamp(-self.params.u_max, self.params.u_max)
    }

    /// The saturation limit, V.
    pub fn u_max(&self) -> f64 {
        self.params.u_max
    }
}
