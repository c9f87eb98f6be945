//! Forward kinematics, Jacobians and configuration operations on the whole hand tree.

pub mod configuration;
pub mod forward;
pub mod frame;
pub mod jacobian;

pub use configuration::{
    check_configuration, clamp_to_limits, configuration_from_pairs, parse_configuration,
    within_limits,
};
pub use forward::forward_kinematics;
pub use frame::Frame;
pub use jacobian::{
    compute_jacobians, jacobian_derivative, jacobian_derivative_contraction, tip_jacobian,
};
