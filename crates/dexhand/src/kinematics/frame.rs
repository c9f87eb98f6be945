//! The frame a velocity or Jacobian is expressed in.

/// Where a fingertip Jacobian's rows are expressed (Pinocchio's convention).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// Velocity of the tip's origin, with world-aligned axes (what IK uses).
    LocalWorldAligned,
    /// Velocity of the tip's origin in the tip's own axes.
    Local,
}
