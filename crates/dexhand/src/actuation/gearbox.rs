//! Gearbox between the motor and the tendon spool (thesis Eq. 4.5-4.9, Table 4.2).
//!
//! Map: `(T_M, w; T_l) -> dw/dt` with `J dw/dt = N eta T_M - T_l` on the load side (Eq. 4.9,
//! viscous terms `Fv`, `FG` neglected as in Table 4.2), where
//! `J = Jm N^2 eta + JG` is the inertia reflected to the gearbox output.

use super::{ActuatorError, DcMotor};
use crate::error::{check_range, Range};
use serde::Serialize;

/// Gearbox parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gearbox {
    /// Reduction ratio `N = w_m / w`. Default 67. Range [1, 1e4].
    pub ratio: f64,
    /// Efficiency `eta` (Eq. 4.5), applied in both directions of power flow as Eq. 4.9 does.
    /// Default 0.75. Range (0, 1].
    pub efficiency: f64,
    /// Internal inertia `JG`, kg m² (0.015 g cm²). Range [0, 1].
    pub inertia: f64,
}

impl Default for Gearbox {
    fn default() -> Self {
        Self {
            ratio: 67.0,
            efficiency: 0.75,
            inertia: 0.015e-7,
        }
    }
}

impl Gearbox {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range("ratio", self.ratio, Range::closed(1.0, 1e4))?;
        check_range("efficiency", self.efficiency, Range::open_low(0.0, 1.0))?;
        check_range(
            "inertia",
            self.inertia,
            Range::closed(0.0, 1.0).unit("kg m^2"),
        )?;
        Ok(())
    }

    /// Load-side inertia `J = Jm N^2 eta + JG`, kg m² (Eq. 4.9).
    pub fn reflected_inertia(&self, motor: &DcMotor) -> f64 {
        motor.rotor_inertia * self.ratio * self.ratio * self.efficiency + self.inertia
    }

    /// Torque at the gearbox output for a motor torque, `N eta T_M`, N m (Eq. 4.9).
    pub fn output_torque(&self, motor_torque: f64) -> f64 {
        self.ratio * self.efficiency * motor_torque
    }

    /// Motor-shaft speed `N w` for a gearbox-output speed `w`, rad/s.
    pub fn motor_speed(&self, load_speed: f64) -> f64 {
        self.ratio * load_speed
    }

    /// Mechanical time constant `tau_m = Ra J / (eta N^2 Kt Kv)`, s (Table 4.2: 6.91 ms).
    pub fn mechanical_time_constant(&self, motor: &DcMotor) -> f64 {
        motor.resistance * self.reflected_inertia(motor)
            / (self.efficiency
                * self.ratio
                * self.ratio
                * motor.torque_constant
                * motor.speed_constant)
    }
}
