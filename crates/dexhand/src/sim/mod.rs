//! The whole hand in one loop (thesis sec. 5.2, Fig. 5.1): whole-hand inverse kinematics, the
//! 20 tendon-driven actuators of chapter 4 with their hybrid controllers, and compliant
//! fingertip contacts with an object, run together in one process.
//!
//! The thesis ran the IK, the low-level control and the hand on three machines ~400 ms apart
//! and names "all on one machine" as future work. Here one [`ClosedLoop`] owns every stage:
//!
//! ```text
//! targets (scenario planner) -> ik_stage (whole-hand IK, 1 kHz)
//!   -> reference_stage (joint refs -> motor refs; F* per tip -> J^T F per motor)
//!   -> plant_stage, at the fine step (default 20 us):
//!        controller_step (per-motor position/speed/current SMC + force or torque loop)
//!        actuator_step   (chapter-4 actuator model, exact ZOH)
//!        contact_stage   (every `contact_every` fine steps: motors -> joints (J0 split),
//!                         FK + Jacobians, fingertip contacts, tau = J^T F, object dynamics)
//!   -> kinematics_stage (FK of the measured joints) -> back to the IK
//! ```
//!
//! - [`actuated_hand`]: the motor map (20 motors on 24 joints), the `J0 = J1 + J2` tendon and
//!   its split, per-motor parameters loadable from TOML;
//! - [`object`]: a (optionally spring-mounted) sphere and a knob turning about its axis;
//! - [`fingertip_contact`]: spring-damper normal force, regularised Coulomb friction, `tau = J^T F`
//!   (Eq. 4.53);
//! - [`loop_settings`]: [`LoopSettings`], the loop's settings (serde tables with documented
//!   defaults and a `validate`);
//! - [`closed_loop`]: [`ClosedLoop`] and its data: the fixed [`LoopModel`], the [`LoopState`]
//!   that the stages write and a scenario sets, a private workspace;
//! - [`stages`]: the named stages of [`ClosedLoop`]; [`stage_timer`]: their [`StageTimer`].
//!
//! The scenarios that drive the loop (planners, pacing, traces, summaries) are experiments and
//! live in the `dexhand-experiments` crate.
#![warn(missing_docs)]

pub mod actuated_hand;
pub mod closed_loop;
pub mod fingertip_contact;
pub mod loop_settings;
pub mod object;
pub mod stage_timer;
pub mod stages;

pub use actuated_hand::{
    ActuatedHand, CouplingParams, Drive, HandActuation, MotorSpec, MOTOR_NAMES,
};
pub use closed_loop::{ClosedLoop, IkTick, LoopModel, LoopState};
pub use fingertip_contact::{ContactParams, TipContact};
pub use loop_settings::{
    HybridMode, IkSeed, JointSideModel, LoopSettings, PositionFeedback, TangentialHold,
};
pub use object::{Knob, Mount, Object, ObjectSpec, Sphere};
pub use stage_timer::{Stage, StageStat, StageTimer};

use crate::actuation::ActuatorError;
use crate::control::ControlError;
use crate::error::{InputError, OutOfRange, Range};
use crate::ik::IkError;
use std::path::PathBuf;
use thiserror::Error;

/// Invalid input to the closed-loop simulation, or a numerical failure of it.
#[derive(Debug, Error)]
pub enum SimError {
    /// A setting is NaN, infinite or outside its documented range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// A name (motor, joint, tip, scenario, IK method) refers to nothing.
    #[error("unknown {what} `{name}` (known: {known})")]
    UnknownName {
        /// What kind of name.
        what: &'static str,
        /// The name given.
        name: String,
        /// The names that exist.
        known: String,
    },
    /// A parameter file could not be read.
    #[error("cannot read {path}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A parameter file is malformed (TOML syntax, unknown key, wrong type).
    #[error("malformed parameter file {path}: {message}")]
    Toml {
        /// File (`<string>` for in-memory input).
        path: PathBuf,
        /// The parser's message (names the key).
        message: String,
    },
    /// A motor parameter is invalid.
    #[error("motor `{motor}`")]
    Motor {
        /// Motor name.
        motor: String,
        /// Cause.
        source: ActuatorError,
    },
    /// A controller setting is invalid.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// Invalid kinematic input (targets, configuration).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The IK failed.
    #[error(transparent)]
    Ik(#[from] IkError),
    /// The model lacks a joint or tip the Shadow Hand motor map needs.
    #[error("the model has no joint `{0}` (the actuated hand needs the Shadow Hand's joints)")]
    MissingJoint(String),
    /// The simulated state stopped being finite.
    #[error("the simulation state became non-finite at t = {time} s ({what})")]
    NonFinite {
        /// Simulated time, s.
        time: f64,
        /// Which quantity.
        what: &'static str,
    },
}

/// `Ok` when `value` is finite and in `[lo, hi]` (`(lo, hi]` with `open_low`).
///
/// Deprecated: a thin wrapper kept for callers outside the library; use
/// [`check_range`](crate::error::check_range) with a [`Range`], which writes the expected
/// text from the numbers. Of `expected` only the unit after the interval (`"(0, 1] m"` gives
/// `m`) is kept, so the message's numbers are the ones checked.
pub fn check(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    open_low: bool,
    expected: &'static str,
) -> Result<(), SimError> {
    let unit = match expected.rfind([']', ')']) {
        Some(end) => expected[end + 1..].trim(),
        None => expected,
    };
    let range = Range::from_bounds(lo, hi, open_low).unit(unit);
    Ok(crate::error::check_range(name, value, range)?)
}
