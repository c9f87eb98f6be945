//! Sliding-mode hybrid position/speed/force control of one tendon-driven joint
//! (thesis ch. 4, sec. 4.3-4.4), with the sampling, delay and PWM effects of the real set-up.
//!
//! Each controller is a small struct with `step(reference, &Measurement, dt) -> command`:
//! [`current_smc::CurrentSmc`] (voltage from a current reference, Eq. 4.42-4.44 as corrected
//! by docs/DESIGN.md), [`speed_smc::SpeedSmc`] (Eq. 4.38-4.41), [`position_smc::PositionSmc`]
//! (Eq. 4.45-4.48), [`force_pid::ForcePid`] (Fig. 4.40) and [`torque_pi::TorquePi`]
//! (Fig. 4.43). [`hybrid::Cascade`] chains them with the zero-order-hold samplers of
//! [`sampling`]; [`simulation::simulate`] closes the loop with the actuator model, the
//! feedback delay of [`delay`] and the PWM bridge; [`metrics`] measures step responses. The
//! named scenarios of the thesis figures are experiments (crate `dexhand-experiments`).
#![warn(missing_docs)]

pub mod current_smc;
pub mod delay;
pub mod force_pid;
pub mod hybrid;
pub mod metrics;

pub mod position_smc;
pub mod sampling;

pub mod simulation;
pub mod speed_smc;
pub mod torque_pi;
pub mod waveform;

pub use current_smc::{CurrentSmc, CurrentSmcParams};
pub use delay::{DelayModel, FeedbackDelay, PadeDelay, TransportDelay};
pub use force_pid::{ForcePid, ForcePidParams};
pub use hybrid::{Cascade, CascadeOutput, CascadeReference, CascadeSpec, MotionMode, OuterMode};
pub use position_smc::{PositionReference, PositionSmc, PositionSmcParams};
pub use sampling::ZohSampler;

pub use simulation::{simulate, SimOutput, SimulationSetup, Trace};
pub use speed_smc::{SpeedReference, SpeedSmc, SpeedSmcParams};
pub use torque_pi::{TorquePi, TorquePiParams};
pub use waveform::Waveform;

use crate::actuation::{ActuatorError, ActuatorParams, Direction, SheathFriction};
use crate::error::OutOfRange;
use serde::Serialize;
use thiserror::Error;

/// Invalid controller or simulation setting.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// An actuator parameter is invalid.
    #[error(transparent)]
    Actuator(#[from] ActuatorError),
    /// A controller or simulation parameter is NaN, infinite or out of its range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// The simulated state stopped being finite (a numerical failure, never expected for
    /// parameters in their documented ranges).
    #[error("the simulation state became non-finite at t = {time} s")]
    NonFinite {
        /// Simulated time, s.
        time: f64,
    },
}

/// What the controllers measure. Which loop reads which field is stated by each controller.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Measurement {
    /// Gearbox angle `th` (motor encoder), rad.
    pub theta: f64,
    /// Gearbox speed `w`, rad/s.
    pub omega: f64,
    /// Motor current `i`, A.
    pub current: f64,
    /// Fingertip normal force, N.
    pub force: f64,
}

/// Switching function of the first-order SMC laws (Eq. 4.39 `sign`, or `tanh` as the thesis
/// uses against chattering, Fig. 4.23).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SwitchLaw {
    /// `tanh(s)` (default).
    Tanh,
    /// `sign(s)` (0 at 0).
    Sign,
}

impl SwitchLaw {
    /// Applies the switching function.
    #[inline]
    pub fn apply(self, s: f64) -> f64 {
        match self {
            SwitchLaw::Tanh => s.tanh(),
            SwitchLaw::Sign => sign0(s),
        }
    }
}

/// `sign` with `sign(0) = 0` (Eq. 4.49).
#[inline]
pub fn sign0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The nominal load model the controllers know: friction of Table 4.1 only, evaluated at the
/// measured gearbox angle (the controllers do not know the backlash state, contact or
/// disturbance torques; docs/DESIGN.md: `T_l_hat` is the nominal friction model only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalFriction {
    friction: SheathFriction,
    n_eta: f64,
}

impl NominalFriction {
    /// From the actuator parameters.
    pub fn new(p: &ActuatorParams) -> Self {
        Self {
            friction: p.friction,
            n_eta: p.n_eta(),
        }
    }

    /// Signed nominal load torque `T_l_hat`, N m: friction opposing the measured speed, or,
    /// at rest, opposing the direction the controller wants to move (`sign(s)`).
    #[inline]
    pub fn torque(&self, theta: f64, omega: f64, s: f64) -> f64 {
        let dir = if omega != 0.0 {
            Direction::of(omega)
        } else {
            Direction::of(s)
        };
        dir.sign() * self.friction.load_side_magnitude(theta, dir, self.n_eta)
    }
}

/// What the first-order SMC laws of the outer loop know of the plant: `b1 = N eta Kt / J`,
/// `b2 = 1/J` (Eq. 4.37 with the gear ratio, docs/DESIGN.md) and the nominal friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SmcPlant {
    b1: f64,
    b2: f64,
    friction: NominalFriction,
}

impl SmcPlant {
    /// From the nominal actuator parameters, checked.
    pub(crate) fn new(actuator: &ActuatorParams) -> Result<Self, ControlError> {
        actuator.validate()?;
        Ok(Self {
            b1: actuator.b1(),
            b2: actuator.b2(),
            friction: NominalFriction::new(actuator),
        })
    }

    /// Current reference of a first-order SMC law on the sliding variable `s` (Eq. 4.41,
    /// 4.48): `i* = (|drive + b2 T_l_hat| + c |s|) / b1 * law(s)`, where `drive` is the part
    /// of `ds/dt` the law cancels besides the load (`dw*/dt`, plus `lambda (w* - w)` for the
    /// position law).
    #[inline]
    pub(crate) fn current_reference(
        &self,
        drive: f64,
        s: f64,
        m: &Measurement,
        c: f64,
        law: SwitchLaw,
    ) -> f64 {
        let tl = self.friction.torque(m.theta, m.omega, s);
        let i0 = ((drive + self.b2 * tl).abs() + c * s.abs()) / self.b1;
        i0 * law.apply(s)
    }
}
