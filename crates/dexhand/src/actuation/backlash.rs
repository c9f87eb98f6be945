//! Backlash (dead zone) of the tendon transmission with Karnopp sticking
//! (thesis Eq. 4.10, 4.13-4.16, sec. 4.1.3).
//!
//! The gap `d = th - th_joint` between the gearbox angle and the joint angle lives in
//! `[-b, b]`, `b` the play half-width. While `|d| < b` the gearbox is **free** (`alpha = 1`
//! in Eq. 4.10): it crosses the play with no load, `T_l = 0` (the dead-zone torque of
//! Eq. 4.14-4.15 is zero inside the zone, and docs/DESIGN.md reads `alpha` as a state, not a
//! constant). At `d = +b` (side [`Side::Positive`]) the flexor tendon is taut and the gearbox
//! drives the joint forward; at `d = -b` the extensor drives it back (`alpha = 0`), and the
//! load is `T_l = Fc(th_joint, dir) + T_object` (Eq. 4.10).
//!
//! A tendon can only pull: the transmitted torque must keep the sign of the engaged side,
//! otherwise the gearbox leaves the contact and the joint stays where friction holds it (the
//! massless joint side of chapter 4, its inertia lumped in `J`) or moves on with its own
//! inertia ([`super::JointSide`], docs/DESIGN.md section 12). Static friction equals kinetic
//! friction (sec. 4.1.3); at rest the joint sticks while the net drive is inside the friction
//! band (Karnopp). The play half-width is not given in the thesis: 0.03 rad by default.

use super::ActuatorError;
use crate::error::{check_range, Range};
use serde::Serialize;

/// Backlash parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Backlash {
    /// Play half-width `b`, rad of gearbox angle. Default 0.03 (docs/DESIGN.md). Range [0, 0.5].
    pub half_width: f64,
}

impl Default for Backlash {
    fn default() -> Self {
        Self { half_width: 0.03 }
    }
}

impl Backlash {
    /// Checks the half-width.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        Ok(check_range(
            "backlash",
            self.half_width,
            Range::closed(0.0, 0.5).unit("rad"),
        )?)
    }
}

/// Which side of the play is in contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Side {
    /// `d = +b`: the gearbox leads and pulls the joint towards positive angles.
    Positive,
    /// `d = -b`: the gearbox pulls the joint towards negative angles.
    Negative,
}

impl Side {
    /// +1 or -1.
    pub fn sign(self) -> f64 {
        match self {
            Side::Positive => 1.0,
            Side::Negative => -1.0,
        }
    }
}

/// Engaged/free state of the backlash.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum BacklashState {
    /// Inside the play: `alpha = 1`, no load on the gearbox.
    Free,
    /// In contact on one side: `alpha = 0`.
    Engaged(Side),
}

/// Outcome of [`resolve_mode`] for one integration step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TransmissionMode {
    /// The gearbox moves in the play with `T_l = 0`.
    Free,
    /// Gearbox and joint are stuck by friction: `w = 0` over the step.
    Stuck,
    /// Gearbox and joint move together against the load torque `T_l` (N m, positive when
    /// it opposes positive motion) in the direction `dir` (+1 or -1).
    Sliding {
        /// Load-side torque `T_l` of Eq. 4.10 with `alpha = 0`.
        load_torque: f64,
        /// Direction of motion over the step, +1 or -1.
        dir: f64,
    },
}

/// Decides the transmission mode for the next step (Karnopp sticking with a dead zone).
///
/// * `state`: current backlash state; `stuck`: whether the joint was stuck at the end of the
///   previous step (then `w = 0`).
/// * `w`: gearbox speed, rad/s; `drive`: gearbox-output motor torque `N eta Kt i`, N m.
/// * `t_ext`: external load on the joint (contact, disturbance), N m, positive when it opposes
///   positive motion; `f_pos`, `f_neg`: friction magnitudes (>= 0) for positive and negative
///   motion at the current joint angle, N m.
///
/// Rules, for an engaged side `s` (+1/-1):
/// * moving (`w != 0`, not stuck): `T_l = t_ext + sgn(w) F`; if `s T_l < 0` the tendon would
///   have to push, so the gearbox goes free.
/// * at rest: stuck while `drive - t_ext` is in `[-f_neg, f_pos]` and `s drive >= 0`;
///   free if the drive pulls away (`s drive < 0`) and the joint can rest without tendon
///   (`-t_ext` in `[-f_neg, f_pos]`); otherwise it breaks away in the direction of
///   `drive - t_ext` (going free if that would need a pushing tendon).
pub fn resolve_mode(
    state: BacklashState,
    stuck: bool,
    w: f64,
    drive: f64,
    t_ext: f64,
    f_pos: f64,
    f_neg: f64,
) -> TransmissionMode {
    let side = match state {
        BacklashState::Free => return TransmissionMode::Free,
        BacklashState::Engaged(side) => side.sign(),
    };
    let sliding = |dir: f64| {
        let f = if dir > 0.0 { f_pos } else { f_neg };
        let load_torque = t_ext + dir * f;
        if side * load_torque < 0.0 {
            TransmissionMode::Free
        } else {
            TransmissionMode::Sliding { load_torque, dir }
        }
    };
    if !stuck && w != 0.0 {
        return sliding(w.signum());
    }
    let net = drive - t_ext;
    if net >= -f_neg && net <= f_pos && side * drive >= 0.0 {
        return TransmissionMode::Stuck;
    }
    if side * drive < 0.0 && -t_ext >= -f_neg && -t_ext <= f_pos {
        return TransmissionMode::Free;
    }
    sliding(if net > 0.0 { 1.0 } else { -1.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: f64 = 0.07;

    #[test]
    fn sticks_below_friction_and_breaks_away_above() {
        let e = BacklashState::Engaged(Side::Positive);
        assert_eq!(
            resolve_mode(e, true, 0.0, 0.05, 0.0, F, F),
            TransmissionMode::Stuck
        );
        assert_eq!(
            resolve_mode(e, true, 0.0, 0.08, 0.0, F, F),
            TransmissionMode::Sliding {
                load_torque: F,
                dir: 1.0
            }
        );
    }

    #[test]
    fn pulling_away_frees_the_gearbox() {
        let e = BacklashState::Engaged(Side::Positive);
        assert_eq!(
            resolve_mode(e, true, 0.0, -0.01, 0.0, F, F),
            TransmissionMode::Free
        );
        // moving backwards on the positive side without a pushing load: free
        assert_eq!(
            resolve_mode(e, false, -1.0, 0.0, 0.0, F, F),
            TransmissionMode::Free
        );
    }

    #[test]
    fn a_strong_wall_back_drives_the_gearbox() {
        let e = BacklashState::Engaged(Side::Positive);
        let m = resolve_mode(e, true, 0.0, 0.1, 0.3, F, F);
        assert_eq!(
            m,
            TransmissionMode::Sliding {
                load_torque: 0.3 - F,
                dir: -1.0
            }
        );
    }
}
