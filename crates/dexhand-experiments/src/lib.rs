//! The thesis's experiments, built on the `dexhand` library: what the thesis measured, run as
//! named, reproducible scenarios that return typed results.
//!
//! - [`chapter3`]: the inverse-kinematics experiments of chapter 3 (index finger, joint-limit
//!   avoidance norms, the SVD estimate's `k`, the sphere grasp, the knob turn, flop counts);
//! - [`chapter4`]: the single-joint, tendon-driven control scenarios of chapter 4;
//! - [`closed_loop`]: the whole hand in one loop (thesis sec. 5.2): scenario planners that feed
//!   the library's [`dexhand::sim::ClosedLoop`], the run loop, traces and summaries;
//! - [`realtime`]: pacing a run against the wall clock (Linux scheduling);
//! - [`report`]: the files, plots and report sections of each kind of run;
//! - [`settings`]: TOML files and `KEY=VALUE` overrides onto typed settings structs.
//!
//! The library (`dexhand`) holds the toolkit; this crate holds what a thesis reader or a
//! benchmark runs with it.
#![warn(missing_docs)]
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod chapter3;
pub mod chapter4;
pub mod closed_loop;
pub mod realtime;
pub mod report;
pub mod settings;
