//! Subcommands of the `dexhand` tool.
pub mod control;
