//! Retargeting: human hand keypoints (21 MediaPipe landmarks per frame, metres, the wrist
//! frame) to robot joint motion by whole-hand IK (docs/DESIGN.md section 13).
//!
//! - [`RetargetMap`] says which human keypoint each robot fingertip follows, where the human
//!   wrist sits on the robot, the rotation from the data's wrist frame into the model's base
//!   frame and the scales; it is read from TOML ([`RetargetMap::from_toml`]) or recognised
//!   from the model ([`builtin_map`]), and resolved against a model into a [`ResolvedMap`];
//! - [`RetargetMode`] turns a frame's keypoints into fingertip targets: `position` (one
//!   similarity transform for the whole run), `vector` (origin-to-tip vectors, scaled) and
//!   `pinch` (vectors, with thumb-finger pinches closed on the robot too);
//! - [`KeypointGate`] holds a keypoint for one frame when it jumps faster than a human hand
//!   moves (a detector glitch), without filtering normal motion;
//! - [`Retargeter`] runs the IK per frame, warm-started from the previous frame, inside the
//!   frame's reachable box (joint limits, velocity limits times `dt`, the jump bound), with a
//!   preallocated workspace: [`Retargeter::step`] allocates nothing;
//! - [`retarget_offline`] retargets a whole recording with look-ahead inside the velocity
//!   limits (and position mode's transform fitted on the whole run);
//! - [`parse_frame`] reads one JSON line `{"t": s, "keypoints": [[x, y, z] x 21]}` into a
//!   [`HandFrame`]; bad input is a [`FrameError`] naming the field, wrapped with its frame
//!   number in a [`BadFrame`];
//! - [`RunSummary`] accumulates a run's figures (time per frame, limits, steps, errors);
//! - [`HumanHand`] is a kinematic human hand (finger joint angles to 21 keypoints) that
//!   generates test trajectories (open, fist, pinch).

mod builtin_maps;
mod frame_input;
mod human_hand;
mod keypoint_gate;
mod map;
mod mode;
mod offline;
mod retargeter;
mod run_summary;

pub use builtin_maps::builtin_map;
pub use frame_input::{parse_frame, BadFrame, FrameError, HandFrame, MAX_KEYPOINT_COORDINATE};
pub use human_hand::{HandPose, HumanHand};
pub use keypoint_gate::KeypointGate;
pub use map::{
    OriginSpec, PinchSettings, ResolvedMap, RetargetMap, TipMap, KEYPOINTS, THUMB_TIP, WRIST,
};
pub use mode::{RetargetMode, UnknownMode};
pub use offline::{retarget_offline, OfflineRun, OfflineSettings};
pub use retargeter::{RetargetSettings, RetargetStep, Retargeter, MAX_JUMP};
pub use run_summary::{LargestSpeed, LargestStep, RunFigures, RunSummary, Spread};

use crate::error::{InputError, OutOfRange};
use crate::ik::IkError;

/// A retargeting map or its settings cannot be used with a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RetargetError {
    /// The map's TOML text is malformed, has an unknown key or a value of the wrong type
    /// (the parser's message names the key).
    #[error("retargeting map {source_name}: {message}")]
    MapSyntax {
        /// The file (or `<string>`).
        source_name: String,
        /// What is wrong, from the parser.
        message: String,
    },
    /// A map entry names a tip or joint the model does not have, or a keypoint that does not
    /// exist.
    #[error("retargeting map entry `{entry}`: {reason}")]
    BadEntry {
        /// The entry (`tips[2].tip`, `locked.WRJ1`, `origin.joint`).
        entry: String,
        /// What is wrong with it.
        reason: String,
    },
    /// No built-in map fits the model.
    #[error("no built-in retargeting map fits model '{model}' (its tips: {tips}); give one as a TOML map")]
    NoBuiltinMap {
        /// The model's name.
        model: String,
        /// The model's tip names.
        tips: String,
    },
    /// A setting is out of range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// The IK rejected its input (settings, or the model).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The IK failed numerically.
    #[error(transparent)]
    Ik(#[from] IkError),
}
