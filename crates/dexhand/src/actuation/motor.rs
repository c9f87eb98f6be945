//! Armature-controlled DC motor (thesis Eq. 4.1-4.4, Table 4.2).
//!
//! Map: `(i, w_m; u) -> (T_M, di/dt)` with `La di/dt = u - Ra i - Kv w_m` (Eq. 4.3, the
//! back-emf `Vb = Kv w_m` of Eq. 4.2 uses the motor-shaft speed `w_m = N w`) and
//! `T_M = Kt i` (Eq. 4.4).

use super::ActuatorError;
use crate::error::{check_range, Range};
use serde::Serialize;

/// DC motor parameters (Maxon motor of the Shadow Hand, Table 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DcMotor {
    /// Armature resistance `Ra`, Ω. Default 14.1. Range (0, 1e4].
    pub resistance: f64,
    /// Armature inductance `La`, H. Default 0.485e-3. Range (0, 10].
    pub inductance: f64,
    /// Speed (back-emf) constant `Kv`, V s/rad. Default 10.4e-3. Range (0, 10].
    pub speed_constant: f64,
    /// Torque constant `Kt`, N m/A. Default 10.4e-3. Range (0, 10].
    pub torque_constant: f64,
    /// Rotor inertia `Jm`, kg m² (Table 4.2: 0.541 g cm² = 0.541e-7 kg m²). Range (0, 1].
    pub rotor_inertia: f64,
}

impl Default for DcMotor {
    fn default() -> Self {
        Self {
            resistance: 14.1,
            inductance: 0.485e-3,
            speed_constant: 10.4e-3,
            torque_constant: 10.4e-3,
            rotor_inertia: 0.541e-7,
        }
    }
}

impl DcMotor {
    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range(
            "resistance",
            self.resistance,
            Range::open_low(0.0, 1e4).unit("ohm"),
        )?;
        check_range(
            "inductance",
            self.inductance,
            Range::open_low(0.0, 10.0).unit("H"),
        )?;
        check_range(
            "speed_constant",
            self.speed_constant,
            Range::open_low(0.0, 10.0).unit("V s/rad"),
        )?;
        check_range(
            "torque_constant",
            self.torque_constant,
            Range::open_low(0.0, 10.0).unit("N m/A"),
        )?;
        check_range(
            "rotor_inertia",
            self.rotor_inertia,
            Range::open_low(0.0, 1.0).unit("kg m^2"),
        )?;
        Ok(())
    }

    /// Electrical time constant `La / Ra`, s (about 34 us for the default motor).
    pub fn electrical_time_constant(&self) -> f64 {
        self.inductance / self.resistance
    }

    /// Motor torque `T_M = Kt i`, N m (Eq. 4.4).
    pub fn torque(&self, current: f64) -> f64 {
        self.torque_constant * current
    }

    /// Back-emf `Vb = Kv w_m`, V, for a motor-shaft speed `w_m` in rad/s (Eq. 4.2).
    pub fn back_emf(&self, motor_speed: f64) -> f64 {
        self.speed_constant * motor_speed
    }

    /// Current derivative `di/dt = (u - Ra i - Kv w_m) / La`, A/s (Eq. 4.3).
    pub fn current_derivative(&self, voltage: f64, current: f64, motor_speed: f64) -> f64 {
        (voltage - self.resistance * current - self.back_emf(motor_speed)) / self.inductance
    }
}
