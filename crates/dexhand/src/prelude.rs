//! The types and functions most programs need, in one import: `use dexhand::prelude::*;`.
//!
//! The model and its workspace ([`HandModel`], [`HandData`], [`HandBuilder`] with its
//! [`JointSpec`] and [`TipSpec`], [`load_model`], [`shadow_hand`]), forward kinematics and the
//! Jacobians ([`forward_kinematics`], [`compute_jacobians`]), the IK driver with its method,
//! settings, targets and report ([`IkSolve`], [`IkMethod`], [`DampingRule`], [`IkSettings`],
//! [`LimitHandling`], [`Targets`], [`OrientationTarget`], [`IkReport`], [`IkStatus`]), and the
//! error types ([`ModelError`], [`InputError`], [`IkError`], [`UnknownMethod`]).
//!
//! Load the built-in hand, place its fingertips by FK at one configuration, and solve the whole
//! hand back to them from the middle of the joint ranges:
//!
//! ```
//! use dexhand::prelude::*;
//!
//! let hand = load_model("shadow")?; // the built-in Shadow Hand, as `shadow_hand()`
//! let mut data = HandData::new(&hand);
//!
//! // FK: every fingertip at a configuration away from the start
//! let mut goal = hand.mid_range();
//! for name in ["FFJ3", "MFJ3", "THJ4"] {
//!     goal[hand.joint_index(name).unwrap()] += 0.2;
//! }
//! forward_kinematics(&hand, &mut data, &goal)?;
//! let mut targets = Targets::new(&hand);
//! for (t, name) in hand.tip_names().iter().enumerate() {
//!     let p = data.tip_position(t);
//!     targets.set(&hand, name, [p.x, p.y, p.z])?;
//! }
//!
//! // IK: the default method (SDLS) by its CLI name, from the middle of the ranges
//! let method: IkMethod = "sdls".parse()?;
//! assert_eq!(method, IkMethod::default());
//! let mut ik = IkSolve::new(&hand, method, IkSettings::default())?;
//! let report: IkReport = ik.solve(&hand, &targets, None)?;
//! assert_eq!(report.status, IkStatus::Converged, "{report:?}");
//! assert!(report.max_error <= IkSettings::default().tolerance);
//! assert!(report.limits_ok);
//!
//! // the solution puts every fingertip on its target
//! forward_kinematics(&hand, &mut data, &report.q)?;
//! for t in 0..hand.n_tips() {
//!     let target = targets.position(t).unwrap();
//!     assert!((data.tip_position(t) - target).norm() <= 1e-4);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use crate::data::HandData;
pub use crate::error::{InputError, ModelError};
pub use crate::ik::{
    DampingRule, IkError, IkMethod, IkReport, IkSettings, IkSolve, IkStatus, LimitHandling,
    OrientationTarget, Targets, UnknownMethod,
};
pub use crate::kinematics::{compute_jacobians, forward_kinematics};
pub use crate::model::builtin::shadow_hand;
pub use crate::model::{load_model, HandBuilder, HandModel, JointSpec, TipSpec};
