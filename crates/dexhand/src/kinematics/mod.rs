//! Forward kinematics, Jacobians and configuration operations on the whole hand tree.

pub mod configuration;
pub mod forward;
pub mod frame;
pub mod jacobian;

pub use configuration::{
    check_configuration, check_mimics, clamp_to_limits, configuration_from_pairs, derive_followers,
    parse_configuration, within_limits, wrap_continuous, MIMIC_TOLERANCE,
};
pub use forward::forward_kinematics;
pub use frame::Frame;
pub use jacobian::{
    compute_jacobians, fold_followers, jacobian_derivative, jacobian_derivative_contraction,
    tip_jacobian,
};
