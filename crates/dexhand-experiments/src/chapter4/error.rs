//! Errors of the chapter-4 scenario layer.

use crate::settings::SettingsError;
use dexhand::actuation::ActuatorError;
use dexhand::control::ControlError;
use thiserror::Error;

/// Errors of the scenario layer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum JointError {
    /// No scenario of that name.
    #[error("unknown scenario `{name}` (known: {known})")]
    UnknownScenario {
        /// The name asked for.
        name: String,
        /// The known names, comma separated.
        known: String,
    },
    /// No setting of that name.
    #[error("unknown setting `{key}` (known: {known})")]
    UnknownKey {
        /// The key asked for.
        key: String,
        /// The known keys, comma separated.
        known: String,
    },
    /// A `KEY=VALUE` argument without `=`.
    #[error("malformed override `{arg}`: expected KEY=VALUE")]
    Malformed {
        /// The argument.
        arg: String,
    },
    /// The value does not parse as the setting's type.
    #[error("bad value `{value}` for `{key}`: expected {expected}")]
    BadValue {
        /// The key.
        key: String,
        /// The value.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The value parses but is outside the setting's range.
    #[error("value {value} for `{key}` is out of range: expected {expected}")]
    OutOfRange {
        /// The key.
        key: String,
        /// The value.
        value: f64,
        /// The documented range.
        expected: String,
    },
    /// A settings file cannot be read or does not map onto [`JointSettings`](super::JointSettings)
    /// (the message names the file and the key).
    #[error(transparent)]
    File(SettingsError),
    /// The settings are individually valid but inconsistent, or the simulation failed.
    #[error(transparent)]
    Control(#[from] ControlError),
}

impl From<ActuatorError> for JointError {
    fn from(e: ActuatorError) -> Self {
        JointError::Control(ControlError::Actuator(e))
    }
}
