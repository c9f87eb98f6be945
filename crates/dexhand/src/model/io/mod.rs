//! Model loaders. Each produces a [`crate::model::HandBuilder`]; `build()` checks the result.

pub mod dh;
pub mod mjcf;
pub mod urdf;
