#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// numerical kernels index several arrays by one loop variable, and `!(x > 0.0)` is the
// NaN-rejecting test they mean
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod actuation;
pub mod control;
pub mod data;
pub mod error;
pub mod ik;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod prelude;
pub mod random;
pub mod record;
pub mod retarget;
pub mod sim;

pub use data::HandData;
pub use error::{InputError, ModelError};
pub use ik::{IkError, IkMethod, IkReport, IkSettings, IkSolve, IkStatus, Targets};
pub use model::{HandBuilder, HandModel};
pub use retarget::{RetargetMap, RetargetMode, RetargetSettings, Retargeter};
