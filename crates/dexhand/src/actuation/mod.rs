//! Actuator model of one tendon-driven joint of the Shadow Hand (thesis ch. 4, sec. 4.1).
//!
//! The joint (FFJ3) is driven by a DC motor ([`motor`]) through a gearbox ([`gearbox`]) and a
//! tendon-sheath transmission with friction ([`sheath_friction`]) and backlash ([`backlash`]);
//! the fingertip may press on a wall ([`joint_load`]). [`actuator`] composes the parts and
//! integrates them; [`pwm`] models the H-bridge that applies the voltage.
//!
//! Units are SI everywhere (V, A, Ω, H, rad, rad/s, N m, kg m², s). The state is
//! `(i, w, th, backlash state)`: motor current, gearbox-output (load-side) speed and angle,
//! and the engaged/free state of the backlash together with the joint-side angle.
//!
//! Departures from the printed thesis follow `docs/DESIGN.md` section 3 and are stated in
//! the doc comment of the item that makes them.
#![warn(missing_docs)]

pub mod actuator;
pub mod backlash;
pub mod gearbox;
pub mod joint_load;
pub mod motor;
pub mod pwm;
pub mod sheath_friction;

pub use actuator::{Actuator, ActuatorParams, ActuatorState, JointSide, StepMode};
pub use backlash::{Backlash, BacklashState, Side, TransmissionMode};
pub use gearbox::Gearbox;
pub use joint_load::{joint_torques_from_force, ExternalLoad, LinearisedLoad, TrapezoidLoad, Wall};
pub use motor::DcMotor;
pub use pwm::{Pwm, PwmMode, PwmState};
pub use sheath_friction::{Direction, SheathFriction};

use crate::error::OutOfRange;
use thiserror::Error;

/// Invalid actuator or contact parameter, returned by the `validate()` methods and constructors.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ActuatorError {
    /// A parameter is NaN, infinite or outside its documented range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// Two arrays that must agree in size do not.
    #[error("dimension mismatch for `{name}`: expected {expected}, got {got}")]
    Dimension {
        /// Argument name.
        name: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
}
