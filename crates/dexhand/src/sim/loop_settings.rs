//! Settings of the closed loop ([`LoopSettings`]) and its choices ([`HybridMode`], [`IkSeed`],
//! [`PositionFeedback`], [`TangentialHold`]).
//!
//! The settings are plain data with documented defaults and a [`LoopSettings::validate`]; they
//! serialise to and from TOML-like tables (serde, unknown keys refused), so that settings files
//! and `KEY=VALUE` overrides map onto them. The IK method is written by its CLI name
//! ([`IkMethod::NAMES`]); the controller gains and the per-motor actuator parameters as
//! tables of their fields.

use super::actuated_hand::HandActuation;
use super::fingertip_contact::ContactParams;
use super::{check, SimError};
use crate::control::{
    CascadeSpec, CurrentSmcParams, ForcePidParams, MotionMode, OuterMode, PositionSmcParams,
    TorquePiParams,
};
use crate::error::OutOfRange;
use crate::ik::IkMethod;
use serde::{Deserialize, Serialize};

/// Which outer loop the per-motor cascades run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HybridMode {
    /// Position/speed/current SMC only.
    Position,
    /// Force PID on the fingertip normal force (Fig. 4.40), mapped per motor
    /// ([`super::stages`] module doc).
    Force(#[serde(with = "remote::ForcePid")] ForcePidParams),
    /// Torque PI on the motor current for `tau* = J^T F*` (Fig. 4.43).
    Torque(#[serde(with = "remote::TorquePi")] TorquePiParams),
}

/// Where each IK tick starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IkSeed {
    /// The previous joint references (default): the IK converges on the references and the
    /// motor loops track them.
    Reference,
    /// The measured joint angles (resolved-rate style: the tip error seen by FK drives the
    /// next reference).
    Measured,
}

/// Which angle the position loop of each motor feeds back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PositionFeedback {
    /// The joint side of the backlash (the Shadow Hand's joint position sensors; for a pair,
    /// `J1 + J2`): the backlash is inside the loop, so the joints, not the motors, reach the
    /// references.
    Joint,
    /// The gearbox (motor encoder) angle, as in chapter 4 (default); the play (+-0.03 rad per
    /// joint) then stays as a joint error, which the joint-error integrator
    /// ([`LoopSettings::joint_correction_gain`]) removes in free motion.
    Gearbox,
}

/// Which tip the IK holds on the planner's target in the tangent plane while the tip is
/// loaded (contact or `F* > 0`; docs/DESIGN.md section 12). The force loop's offsets are added
/// to the motors' position references after the IK, and they and the contact's load move the
/// tip along the surface as well as into it; the normal stays the force loop's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialHold {
    /// The references' tip (the IK's seed) is tracked; the offsets' motion is not seen.
    Off,
    /// Where the joints rest: the references plus the motors' offsets and joint-error
    /// corrections less the measured play. The IK target is moved by the opposite of that
    /// tip's tangential motion beyond the references'.
    Commanded,
    /// The measured tip: the target leads by its tangential lag behind the target times
    /// [`LoopSettings::tangential_hold_gain`] (a proportional correction: an integral of
    /// it slung the free knob; docs/BENCHMARKS.md section 15).
    Measured,
}

/// The joint side of each motor's backlash in the loop (docs/DESIGN.md section 12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointSideModel {
    /// Massless, as in chapter 4: a joint its tendon no longer holds moves quasi-statically
    /// to where the load meets the friction (under a contact, across the whole play at once).
    Massless,
    /// The links' inertia about the motor's coordinate (the official URDF's `<inertial>`),
    /// integrated under the contact load, the friction and the joint limits (default).
    LinkInertia,
}

/// Settings of the closed loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoopSettings {
    /// IK method, by its CLI name in files. Default the reduced ESDLS (Alg. 4 with the
    /// joint-limit rows of Eq. 3.84-3.86); any method is selectable. The loop's IK reports
    /// its last iterate, not its best ([`crate::ik::IkSettings::report_last_iterate`]):
    /// ESDLS's joint-limit rows may raise the largest tip error for a step, and a
    /// one-iteration tick that handed back its best iterate would return the seed and never
    /// move.
    #[serde(with = "remote::ik_method_by_name")]
    pub ik_method: IkMethod,
    /// IK rate, Hz. Default 1000. Range [1, 1e5].
    pub ik_rate: f64,
    /// IK iterations per tick. Default 1. Range [1, 100].
    pub ik_iterations: usize,
    /// IK warm start. Default [`IkSeed::Reference`].
    pub ik_seed: IkSeed,
    /// Largest fingertip error used per IK iteration (`dx_max`), m. Default 3.5e-3 (thesis).
    pub ik_dx_max: f64,
    /// Scale each tick's joint step so that no joint reference moves faster than the model's
    /// velocity limit ([`crate::model::HandModel::velocity_limits`]). Default true; false
    /// lets the IK's steps through as they are (up to `gamma_max` per iteration).
    pub limit_reference_speed: bool,
    /// The hybrid task: a tip in force control (`F* > 0`) is tracked by position only in its
    /// contact's tangent plane, the force loop owning the normal
    /// ([`super::stages::tangential_target`], docs/DESIGN.md section 12). Default false: the
    /// planner's target then carries the force reference along the normal as a feed-forward
    /// (`F*/k` inside the surface) that the force loop corrects, which holds the grasp and the
    /// push better than the selection (docs/BENCHMARKS.md section 11).
    pub hybrid_selection: bool,
    /// The tip held tangentially on the target while loaded (contact or `F* > 0`). Default
    /// [`TangentialHold::Off`]: neither hold kept the knob's press from dragging it back, and
    /// both cost the grasp and the push (docs/BENCHMARKS.md section 15). Needs
    /// [`IkSeed::Reference`].
    pub tangential_hold: TangentialHold,
    /// Gain of [`TangentialHold::Measured`] (m per m of lag). Default 0.5. Range [0, 10].
    pub tangential_hold_gain: f64,
    /// A free tip's IK target is moved by the opposite of the motion of the force loop's
    /// offsets that the joint-error integrator's clamp leaves (a held offset beyond it), so
    /// a knob's return is performed. Default false (docs/BENCHMARKS.md section 15). Needs
    /// [`IkSeed::Reference`].
    pub hold_free_offsets: bool,
    /// Actuator/controller (fine) step, s. Default 2e-5. Range [1e-6, 1e-3]; the IK period must
    /// be an integer multiple of it.
    pub plant_dt: f64,
    /// Contact update every this many fine steps. Default 2 ([`super::stages`] module doc).
    /// Range [1, fine steps per tick].
    pub contact_every: usize,
    /// Position SMC of every motor (Eq. 4.45-4.48).
    #[serde(with = "remote::PositionSmc")]
    pub position: PositionSmcParams,
    /// The angle the position loop feeds back. Default [`PositionFeedback::Gearbox`].
    pub position_feedback: PositionFeedback,
    /// The joint side of the backlash. Default [`JointSideModel::LinkInertia`].
    pub joint_side: JointSideModel,
    /// Current SMC of every motor (Eq. 4.42-4.44).
    #[serde(with = "remote::CurrentSmc")]
    pub current: CurrentSmcParams,
    /// Gain of the joint-error integrator added to each motor reference, 1/s:
    /// `c += k (ref - joint) / ik_rate` at the IK rate (less the position loop's lag, with
    /// [`Self::correction_excludes_lag`]), clamped to +-0.1 rad, frozen while the motor's
    /// fingertip is loaded (contact or `F* > 0`, where the force loop owns the error) but on
    /// a redundant chain ([`Self::compensate_play_on_redundant_chains`]). It removes the
    /// backlash offset and the friction dead band of the gearbox-fed SMC. Default 20 (50 ms).
    /// Range [0, 1e3]; 0 disables it.
    pub joint_correction_gain: f64,
    /// Under load, the joint-error integrator acts on the part of each motor its tip's contact
    /// does not hold, `1 - r_m^2 / |r|^2` of the tip's inward motor row `r` (a joint with no
    /// lever on the normal force otherwise floats in its backlash; docs/DESIGN.md section 12).
    /// Default false: it holds the grasp's thumb but costs the push contacts
    /// (docs/BENCHMARKS.md section 11, measured before the play compensation).
    pub correct_unheld_joints: bool,
    /// Under load, a motor whose share of its tip's normal stiffness `r_m^2 / |r|^2` is below
    /// this gets the whole joint-error integrator, the others stay frozen: only the joints
    /// the contact does not hold are corrected (docs/DESIGN.md section 12). Default 0 (off);
    /// 0.1 holds the grasp's thumb but costs the knob and the push (docs/BENCHMARKS.md
    /// section 11, measured before the play compensation). Range [0, 1];
    /// `correct_unheld_joints` takes precedence.
    pub unheld_share_threshold: f64,
    /// The joint-error integrator integrates `ref - joint` less the position loop's lag
    /// behind its commanded angle `ref + c + offset` (the outer loop's offset), which leaves
    /// `theta - joint - c - offset`, `theta` the fed-back angle ([`Self::position_feedback`]):
    /// it corrects the play and a held offset, not the lag `w*/lambda` behind a moving
    /// reference, which is gone once the reference stops and would otherwise stay in the
    /// correction, frozen under a contact (docs/DESIGN.md section 12). Default true.
    pub correction_excludes_lag: bool,
    /// Under load, on a redundant chain (more motors than the 3 coordinates of its contact
    /// point, the thumb), the correction keeps following the measured play, `c -> theta -
    /// joint`: the contact does not fix such a chain's joints, and a joint that crosses its
    /// play is carried back at once instead of by the force loop's integral. The force
    /// loop's offset is not in it, so it does not fight the force loop (docs/DESIGN.md
    /// section 12). Default true; the two settings above take precedence.
    pub compensate_play_on_redundant_chains: bool,
    /// Under load, where the joint-error integrator is otherwise frozen, it acts on the part
    /// of the joint error that moves the tip within its contact's tangent plane: the error
    /// less its component along the tip's inward motor row (the force loop's direction), so
    /// the play and friction of the loaded joints no longer carry the tip along the surface
    /// (docs/DESIGN.md section 12). Default false.
    pub correct_tangential_under_load: bool,
    /// Outer loop. Default force PID with the Fig. 4.41 gains except the integral gain, 12
    /// deg/(N s) instead of 1.5: here the loop samples at 1 kHz, not over the thesis's 20 ms
    /// link, and with 1.5 the integral takes seconds to cross the sheath-friction band
    /// (+-0.07 N m, about +-0.7 N at a 0.1 m lever), so a tip could rest below its reference
    /// for the whole hold (docs/BENCHMARKS.md section 11).
    pub hybrid: HybridMode,
    /// ZOH period of the outer force/torque loop, s. Default 1e-3 (the IK rate: one machine,
    /// no 20 ms link). Range [plant_dt, 1].
    pub outer_sample: f64,
    /// Reference lever `L` of the force-loop mapping, m. Default 0.096 (the FFJ3 finger of
    /// chapter 4, for which the PID gains were tuned). Range (0, 1].
    pub force_lever: f64,
    /// Fingertip contact parameters.
    pub contact: ContactParams,
    /// Per-motor actuator parameters and the pair split.
    #[serde(with = "remote::Actuation")]
    pub actuation: HandActuation,
}

impl Default for LoopSettings {
    fn default() -> Self {
        Self {
            ik_method: IkMethod::from_name("reduced-esdls").expect("built-in method"),
            ik_rate: 1000.0,
            ik_iterations: 1,
            ik_seed: IkSeed::Reference,
            ik_dx_max: 3.5e-3,
            limit_reference_speed: true,
            hybrid_selection: false,
            tangential_hold: TangentialHold::Off,
            tangential_hold_gain: 0.5,
            hold_free_offsets: false,
            plant_dt: 2e-5,
            contact_every: 2,
            position: PositionSmcParams::default(),
            position_feedback: PositionFeedback::Gearbox,
            joint_side: JointSideModel::LinkInertia,
            joint_correction_gain: 20.0,
            correct_unheld_joints: false,
            unheld_share_threshold: 0.0,
            correction_excludes_lag: true,
            compensate_play_on_redundant_chains: true,
            correct_tangential_under_load: false,
            current: CurrentSmcParams::default(),
            hybrid: HybridMode::Force(ForcePidParams {
                ki: 12.0,
                ..ForcePidParams::default()
            }),
            outer_sample: 1e-3,
            force_lever: 0.096,
            contact: ContactParams::default(),
            actuation: HandActuation::default(),
        }
    }
}

impl LoopSettings {
    /// Fine steps per IK tick.
    pub fn substeps(&self) -> usize {
        (1.0 / (self.ik_rate * self.plant_dt)).round().max(1.0) as usize
    }

    /// Checks every range and that the IK period is a whole number of fine steps.
    pub fn validate(&self) -> Result<(), SimError> {
        self.ik_method.validate()?;
        check("ik_rate", self.ik_rate, 1.0, 1e5, false, "[1, 1e5] Hz")?;
        check(
            "ik_iterations",
            self.ik_iterations as f64,
            1.0,
            100.0,
            false,
            "[1, 100]",
        )?;
        check("ik_dx_max", self.ik_dx_max, 0.0, 1.0, true, "(0, 1] m")?;
        check(
            "plant_dt",
            self.plant_dt,
            1e-6,
            1e-3,
            false,
            "[1e-6, 1e-3] s",
        )?;
        let n = self.substeps();
        let period = 1.0 / self.ik_rate;
        if ((n as f64) * self.plant_dt - period).abs() > 1e-6 * period || self.plant_dt > period {
            let divisor = "a divisor of the IK period 1 / ik_rate";
            return Err(OutOfRange::condition("plant_dt", self.plant_dt, divisor).into());
        }
        check(
            "contact_every",
            self.contact_every as f64,
            1.0,
            n as f64,
            false,
            "[1, fine steps per IK tick]",
        )?;
        check(
            "outer_sample",
            self.outer_sample,
            self.plant_dt * (1.0 - 1e-9),
            1.0,
            false,
            "[plant_dt, 1] s",
        )?;
        check(
            "joint_correction_gain",
            self.joint_correction_gain,
            0.0,
            1e3,
            false,
            "[0, 1e3] 1/s",
        )?;
        check(
            "unheld_share_threshold",
            self.unheld_share_threshold,
            0.0,
            1.0,
            false,
            "[0, 1]",
        )?;
        check("force_lever", self.force_lever, 0.0, 1.0, true, "(0, 1] m")?;
        check(
            "tangential_hold_gain",
            self.tangential_hold_gain,
            0.0,
            10.0,
            false,
            "[0, 10]",
        )?;
        if (self.tangential_hold != TangentialHold::Off || self.hold_free_offsets)
            && self.ik_seed != IkSeed::Reference
        {
            let cond = "off with a measured IK seed";
            return Err(OutOfRange::condition("tangential_hold", 1.0, cond).into());
        }
        self.contact.validate()?;
        self.actuation.validate()
    }

    /// The cascade every motor runs.
    pub(super) fn cascade_spec(&self) -> CascadeSpec {
        CascadeSpec {
            motion: MotionMode::Position(self.position),
            current: self.current,
            outer: match self.hybrid {
                HybridMode::Position => OuterMode::None,
                HybridMode::Force(p) => OuterMode::Force(p),
                HybridMode::Torque(p) => OuterMode::Torque(p),
            },
            sample_motion: 0.0,
            sample_current: 0.0,
            sample_outer: self.outer_sample,
        }
    }
}

/// Serde forms of the parameter types of other modules that [`LoopSettings`] holds: the same
/// fields, as tables (serde's remote derive checks them against the real types).
mod remote {
    use crate::actuation::{ActuatorParams, Backlash, DcMotor, Gearbox, JointSide, SheathFriction};
    use crate::control::{
        CurrentSmcParams, ForcePidParams, PositionSmcParams, SwitchLaw, TorquePiParams,
    };
    use crate::sim::actuated_hand::{CouplingParams, HandActuation};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "SwitchLaw", rename_all = "snake_case")]
    enum Law {
        Tanh,
        Sign,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "PositionSmcParams", deny_unknown_fields)]
    pub(super) struct PositionSmc {
        lambda: f64,
        c: f64,
        #[serde(with = "Law")]
        law: SwitchLaw,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "CurrentSmcParams", deny_unknown_fields)]
    pub(super) struct CurrentSmc {
        xi: f64,
        gamma: f64,
        u_max: f64,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "ForcePidParams", deny_unknown_fields)]
    pub(super) struct ForcePid {
        kp: f64,
        ki: f64,
        kd: f64,
        derivative_filter: f64,
        limit_deg: f64,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "TorquePiParams", deny_unknown_fields)]
    pub(super) struct TorquePi {
        kp: f64,
        ki: f64,
        limit_deg: f64,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "DcMotor", deny_unknown_fields)]
    struct Motor {
        resistance: f64,
        inductance: f64,
        speed_constant: f64,
        torque_constant: f64,
        rotor_inertia: f64,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "Gearbox", deny_unknown_fields)]
    struct Gears {
        ratio: f64,
        efficiency: f64,
        inertia: f64,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "SheathFriction", deny_unknown_fields)]
    struct Friction {
        positive: [f64; 5],
        negative: [f64; 5],
        min_angle_deg: f64,
        max_angle_deg: f64,
        scale: f64,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "Backlash", deny_unknown_fields)]
    struct Play {
        half_width: f64,
    }

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "ActuatorParams", deny_unknown_fields)]
    struct Actuator {
        #[serde(with = "Motor")]
        motor: DcMotor,
        #[serde(with = "Gears")]
        gearbox: Gearbox,
        #[serde(with = "Friction")]
        friction: SheathFriction,
        #[serde(with = "Play")]
        backlash: Backlash,
        /// Set by the loop from the model ([`super::JointSideModel`]), not from a file.
        #[serde(skip)]
        joint_side: Option<JointSide>,
    }

    /// One motor's parameters, for the list of [`Actuation`].
    #[derive(Serialize, Deserialize)]
    #[serde(transparent)]
    struct OneMotor(#[serde(with = "Actuator")] ActuatorParams);

    #[derive(Serialize, Deserialize)]
    #[serde(remote = "HandActuation", deny_unknown_fields)]
    pub(super) struct Actuation {
        #[serde(with = "motor_list")]
        motors: Vec<ActuatorParams>,
        coupling: CouplingParams,
    }

    mod motor_list {
        use super::*;

        pub(super) fn serialize<S: Serializer>(
            motors: &[ActuatorParams],
            s: S,
        ) -> Result<S::Ok, S::Error> {
            s.collect_seq(motors.iter().map(|p| OneMotor(*p)))
        }

        pub(super) fn deserialize<'de, D: Deserializer<'de>>(
            d: D,
        ) -> Result<Vec<ActuatorParams>, D::Error> {
            let motors = Vec::<OneMotor>::deserialize(d)?;
            Ok(motors.into_iter().map(|m| m.0).collect())
        }
    }

    /// An IK method by its CLI name. A method whose parameters are not a named default is
    /// written in its debug form, which names it but does not read back: settings holding one
    /// do not go through a file or an override unnoticed.
    pub(super) mod ik_method_by_name {
        use crate::ik::IkMethod;
        use serde::de::Error as _;
        use serde::{Deserialize, Deserializer, Serializer};

        pub(crate) fn serialize<S: Serializer>(m: &IkMethod, s: S) -> Result<S::Ok, S::Error> {
            match IkMethod::NAMES
                .iter()
                .find(|n| IkMethod::from_name(n).as_ref() == Some(m))
            {
                Some(name) => s.serialize_str(name),
                None => s.serialize_str(&format!("{m:?}")),
            }
        }

        pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<IkMethod, D::Error> {
            let name = String::deserialize(d)?;
            IkMethod::from_name(&name).ok_or_else(|| {
                D::Error::custom(format!(
                    "unknown IK method `{name}` (known: {})",
                    IkMethod::NAMES.join(", ")
                ))
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field survives a trip through a TOML table, and an unknown key is refused.
    #[test]
    fn settings_round_trip_through_toml() {
        let mut s = LoopSettings {
            ik_method: IkMethod::from_name("dls").unwrap(),
            ik_seed: IkSeed::Measured,
            hybrid: HybridMode::Torque(TorquePiParams::default()),
            position_feedback: PositionFeedback::Joint,
            ..LoopSettings::default()
        };
        s.actuation.motors[3].friction.positive[2] = 0.125;
        s.actuation.motors[19].gearbox.ratio = 100.0;
        s.position.law = crate::control::SwitchLaw::Sign;
        let text = toml::to_string(&s).unwrap();
        let back: LoopSettings = toml::from_str(&text).unwrap();
        assert_eq!(back, s);
        let default: LoopSettings =
            toml::from_str(&toml::to_string(&LoopSettings::default()).unwrap()).unwrap();
        assert_eq!(default, LoopSettings::default());
        assert!(text.contains("ik_method = \"dls\""), "{text}");
        let bad = text.replace("ik_rate", "ik_rat");
        let e = toml::from_str::<LoopSettings>(&bad).unwrap_err();
        assert!(e.to_string().contains("ik_rat"), "{e}");
        let mut custom = LoopSettings::default();
        custom.ik_method.set_iterations(7).unwrap();
        let e = toml::from_str::<LoopSettings>(&toml::to_string(&custom).unwrap()).unwrap_err();
        assert!(e.to_string().contains("unknown IK method"), "{e}");
        let bad = text.replace("\"dls\"", "\"nope\"");
        let e = toml::from_str::<LoopSettings>(&bad).unwrap_err();
        assert!(e.to_string().contains("nope"), "{e}");
    }

    /// The unheld-motor threshold is a share: outside [0, 1] it is refused, by name.
    #[test]
    fn unheld_share_threshold_is_a_share() {
        for (t, ok) in [
            (0.0, true),
            (0.1, true),
            (1.0, true),
            (-0.01, false),
            (1.5, false),
        ] {
            let s = LoopSettings {
                unheld_share_threshold: t,
                ..LoopSettings::default()
            };
            match s.validate() {
                Ok(()) => assert!(ok, "{t} accepted"),
                Err(e) => {
                    assert!(!ok, "{t}: {e}");
                    assert!(e.to_string().contains("unheld_share_threshold"), "{e}");
                }
            }
        }
    }

    /// A tangential hold moves the IK target from the references' tip, which a measured seed
    /// does not start from: the combination is refused, by name.
    #[test]
    fn a_tangential_hold_needs_the_reference_seed() {
        for (hold, free) in [
            (TangentialHold::Commanded, false),
            (TangentialHold::Off, true),
        ] {
            let s = LoopSettings {
                tangential_hold: hold,
                hold_free_offsets: free,
                ik_seed: IkSeed::Measured,
                ..LoopSettings::default()
            };
            let e = s.validate().unwrap_err();
            assert!(e.to_string().contains("tangential_hold"), "{e}");
            let s = LoopSettings {
                ik_seed: IkSeed::Reference,
                ..s
            };
            assert!(s.validate().is_ok());
        }
    }
}
