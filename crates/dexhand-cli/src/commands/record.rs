//! The recording writers of the commands that still call them here; they live in
//! `dexhand_experiments::report::recording`.

pub use dexhand_experiments::report::recording::{
    closed_loop_recording, control_recording, write_recording,
};
