#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod actuation;
pub mod control;
pub mod data;
pub mod error;
pub mod ik;
pub mod kinematics;
pub mod linalg;
pub mod model;

pub use data::HandData;
pub use error::{InputError, ModelError};
pub use model::{HandBuilder, HandModel};
