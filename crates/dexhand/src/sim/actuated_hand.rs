//! The actuated Shadow Hand: 20 motors on 24 joints, each a chapter-4 actuator
//! ([`crate::actuation::Actuator`]), and the `J0 = J1 + J2` tendon of the distal pairs.
//!
//! # Motor map
//! `WRJ2, WRJ1; FFJ4, FFJ3, FFJ0; MFJ4, MFJ3, MFJ0; RFJ4, RFJ3, RFJ0; LFJ5, LFJ4, LFJ3, LFJ0;
//! THJ5..THJ1` ([`MOTOR_NAMES`]). A single motor's gearbox angle is its joint angle (ratio 1
//! after the gearbox, as for FFJ3 in chapter 4). A `J0` motor drives the pair J1 (distal) +
//! J2 (middle) through one tendon over equal pulleys: its angle is `J0 = J1 + J2`.
//!
//! # How the pair splits (decision)
//! The tendon applies the same torque `T` to J1 and J2 (equal moment arms), and the massless
//! pair (chapter-4 actuators) is in quasi-static equilibrium; with the links' inertia on the
//! joint side the split is integrated instead ([`ActuatedHand::update_splits`],
//! docs/DESIGN.md section 12). Each joint has a weak return spring `k_r`
//! ([`CouplingParams`]) and carries the contact load `tau_i` (joint torque opposing flexion,
//! from `tau = -J^T F`). With `Q_i = k_r q_i + tau_i`, the split minimises the pair's
//! energy under `J1 + J2 = J0` and the mechanism's `J1 <= J2` (plus the joint limits):
//! - **free motion** (`tau = 0`): `Q1 = Q2` gives `J1 = J2 = J0 / 2`: the distal joint
//!   follows the middle one exactly, on the boundary `J1 = J2` of the coupling;
//! - **distal link blocked** (a fingertip contact loads J1): `Q1 = Q2` moves the split to
//!   `J1 < J0 / 2`; J1 stays where the contact holds it and J2 takes up the rest of the tendon
//!   travel, so `J1 <= J2` holds with margin;
//! - **middle link blocked** (a load on J2 only) would want `J1 > J2`; the constraint clamps
//!   the split at `J1 = J2`.
//!
//! The split is advanced once per contact update by one Newton step on `g = Q1 - Q2` along
//! `(dJ1, dJ2) = (+d, -d)`, with the contact stiffness along that direction in `g'`
//! ([`ActuatedHand::update_splits`]), limited to `max_split_step`, then projected onto
//! `[max(lo1, J0 - hi2), min(hi1, J0 - lo2, J0 / 2)]`. The motor's load torque is the virtual
//! work of the pair, `T = s Q1 + (1 - s) Q2` with `s = dJ1/dJ0`: 1/2 on the boundary and in
//! the interior (where `Q1 = Q2`), 0 while J1 rests on a limit, 1 while J2 rests on a limit.
//!
//! # Parameters
//! The thesis identified only FFJ3 (Tables 4.1-4.2); every motor uses those values by default
//! ([`crate::actuation::ActuatorParams::default`]). [`HandActuation::from_toml_str`] loads
//! overrides: a `[default]` table applied to every motor, then `[motor.NAME]` tables.

use super::SimError;
use crate::actuation::{
    Actuator, ActuatorParams, ActuatorState, ExternalLoad, JointSide, LinearisedLoad, TrapezoidLoad,
};
use crate::error::{check_range, OutOfRange, Range};
use crate::model::builtin::{SHADOW_JOINT_SIDE_INERTIA, SHADOW_SPLIT_INERTIA};
use crate::model::{Coupling, HandModel};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The Shadow Hand's 20 motors, in the order of [`ActuatedHand::motors`].
pub const MOTOR_NAMES: [&str; 20] = [
    "WRJ2", "WRJ1", "FFJ4", "FFJ3", "FFJ0", "MFJ4", "MFJ3", "MFJ0", "RFJ4", "RFJ3", "RFJ0", "LFJ5",
    "LFJ4", "LFJ3", "LFJ0", "THJ5", "THJ4", "THJ3", "THJ2", "THJ1",
];

/// What a motor drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Drive {
    /// One joint: motor angle = joint angle.
    Single {
        /// Joint index.
        joint: usize,
    },
    /// The coupled pair: motor angle `J0 = q[distal] + q[middle]`.
    Coupled {
        /// Index of J1.
        distal: usize,
        /// Index of J2.
        middle: usize,
    },
}

/// One motor of the hand.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotorSpec {
    /// Motor name (`FFJ0` for a pair).
    pub name: String,
    /// Joints driven.
    pub drive: Drive,
    /// The fingertip whose chain contains every driven joint (`None` for the wrist motors,
    /// which are on every chain). The force loop acts only on motors with a tip.
    pub tip: Option<usize>,
}

/// Parameters of the `J0` tendon split.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CouplingParams {
    /// Return-spring stiffness `k_r` of each distal-pair joint, N m/rad. Default 0.01 (a weak
    /// spring: it only fixes the free-motion split). Range (0, 100].
    pub return_stiffness: f64,
    /// Largest change of the split per contact update, rad. Default 0.05. Range (0, 1].
    pub max_split_step: f64,
}

impl Default for CouplingParams {
    fn default() -> Self {
        Self {
            return_stiffness: 0.01,
            max_split_step: 0.05,
        }
    }
}

impl CouplingParams {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), SimError> {
        check_range(
            "return_stiffness",
            self.return_stiffness,
            Range::open_low(0.0, 100.0).unit("N m/rad"),
        )?;
        Ok(check_range(
            "max_split_step",
            self.max_split_step,
            Range::open_low(0.0, 1.0).unit("rad"),
        )?)
    }
}

/// Flat per-motor overrides of [`ActuatorParams`] as written in the TOML file (SI units;
/// absent keys keep the value they override).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActuatorOverrides {
    /// Armature resistance, ohm.
    pub resistance: Option<f64>,
    /// Armature inductance, H.
    pub inductance: Option<f64>,
    /// Speed constant, V s/rad.
    pub speed_constant: Option<f64>,
    /// Torque constant, N m/A.
    pub torque_constant: Option<f64>,
    /// Rotor inertia, kg m^2.
    pub rotor_inertia: Option<f64>,
    /// Gear ratio.
    pub ratio: Option<f64>,
    /// Gearbox efficiency.
    pub efficiency: Option<f64>,
    /// Gearbox inertia, kg m^2.
    pub gearbox_inertia: Option<f64>,
    /// Friction multiplier on Table 4.1.
    pub friction_scale: Option<f64>,
    /// Backlash half-width, rad.
    pub backlash: Option<f64>,
}

impl ActuatorOverrides {
    /// Applies the present keys onto `p`.
    pub fn apply(&self, p: &mut ActuatorParams) {
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut p.motor.resistance, self.resistance);
        set(&mut p.motor.inductance, self.inductance);
        set(&mut p.motor.speed_constant, self.speed_constant);
        set(&mut p.motor.torque_constant, self.torque_constant);
        set(&mut p.motor.rotor_inertia, self.rotor_inertia);
        set(&mut p.gearbox.ratio, self.ratio);
        set(&mut p.gearbox.efficiency, self.efficiency);
        set(&mut p.gearbox.inertia, self.gearbox_inertia);
        set(&mut p.friction.scale, self.friction_scale);
        set(&mut p.backlash.half_width, self.backlash);
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ActuationFile {
    #[serde(default)]
    default: ActuatorOverrides,
    #[serde(default)]
    motor: BTreeMap<String, ActuatorOverrides>,
    #[serde(default)]
    coupling: Option<CouplingParams>,
}

/// Per-motor actuator parameters and the pair-split parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HandActuation {
    /// One entry per motor of [`MOTOR_NAMES`].
    pub motors: Vec<ActuatorParams>,
    /// The `J0` split.
    pub coupling: CouplingParams,
}

impl Default for HandActuation {
    /// The FFJ3 identification of the thesis for every motor.
    fn default() -> Self {
        Self {
            motors: vec![ActuatorParams::default(); MOTOR_NAMES.len()],
            coupling: CouplingParams::default(),
        }
    }
}

impl HandActuation {
    /// Parses a TOML parameter text, e.g.
    ///
    /// ```toml
    /// [default]            # every motor
    /// friction_scale = 1.0
    /// [motor.THJ5]         # one motor, after [default]
    /// ratio = 100.0
    /// [coupling]
    /// return_stiffness = 0.01
    /// ```
    ///
    /// # Errors
    /// [`SimError::Toml`] (naming the key) for syntax or unknown keys,
    /// [`SimError::UnknownName`] for a motor not in [`MOTOR_NAMES`], [`SimError::Motor`] for
    /// a value out of its range.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, SimError> {
        let file: ActuationFile = toml::from_str(text).map_err(|e| SimError::Toml {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut out = Self::default();
        for p in &mut out.motors {
            file.default.apply(p);
        }
        for (name, o) in &file.motor {
            let k = MOTOR_NAMES.iter().position(|m| m == name).ok_or_else(|| {
                SimError::UnknownName {
                    what: "motor",
                    name: name.clone(),
                    known: MOTOR_NAMES.join(", "),
                }
            })?;
            o.apply(&mut out.motors[k]);
        }
        if let Some(c) = file.coupling {
            out.coupling = c;
        }
        out.validate()?;
        Ok(out)
    }

    /// Reads [`HandActuation::from_toml_str`] from a file.
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// The same parameters with each motor's joint side given the links' inertia about its
    /// coordinate ([`crate::model::builtin::SHADOW_JOINT_SIDE_INERTIA`]) and the joint limits
    /// of `model` as its stops (a pair's `J0` between the sums of its joints' limits);
    /// docs/DESIGN.md section 12.
    pub fn with_link_inertia(&self, model: &HandModel) -> Result<Self, SimError> {
        let limits = |name: &str| {
            model
                .joint_index(name)
                .map(|j| (model.lower()[j], model.upper()[j]))
                .ok_or_else(|| SimError::MissingJoint(name.to_string()))
        };
        let mut out = self.clone();
        for (p, name) in out.motors.iter_mut().zip(MOTOR_NAMES) {
            let Some(&(_, inertia)) = SHADOW_JOINT_SIDE_INERTIA.iter().find(|(n, _)| *n == name)
            else {
                continue;
            };
            let (lower, upper) = match name.strip_suffix("J0") {
                Some(prefix) => {
                    let (lo1, hi1) = limits(&format!("{prefix}J1"))?;
                    let (lo2, hi2) = limits(&format!("{prefix}J2"))?;
                    (lo1 + lo2, hi1 + hi2)
                }
                None => limits(name)?,
            };
            p.joint_side = Some(JointSide {
                inertia,
                lower,
                upper,
            });
        }
        Ok(out)
    }

    /// Checks every motor and the coupling.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.motors.len() != MOTOR_NAMES.len() {
            let count = self.motors.len() as f64;
            return Err(OutOfRange::condition("motors", count, "20 motor parameter sets").into());
        }
        for (k, p) in self.motors.iter().enumerate() {
            p.validate().map_err(|source| SimError::Motor {
                motor: MOTOR_NAMES[k].to_string(),
                source,
            })?;
        }
        self.coupling.validate()
    }
}

/// A constant load torque held over an actuator step: the `T_object` input of Eq. 4.10
/// expressed with the actuation module's [`ExternalLoad`] (a disturbance that is on for all
/// time, so its value is `tau` at any `t`).
#[inline]
pub fn held_load(tau: f64) -> ExternalLoad {
    ExternalLoad {
        wall: None,
        disturbance: Some(TrapezoidLoad {
            amplitude: tau,
            t_on: f64::NEG_INFINITY,
            t_off: f64::INFINITY,
            ramp: 0.0,
        }),
        linearised: None,
    }
}

/// The contacts' load on a motor over an actuator step: `tau` (N m) evaluated at the motor's
/// joint-side angle `theta0` (rad), linearised with the contacts' stiffness `k` (N m/rad,
/// >= 0) so that the joint side relieves it by moving ([`LinearisedLoad`]).
#[inline]
pub fn contact_load(tau: f64, theta0: f64, k: f64) -> ExternalLoad {
    ExternalLoad {
        wall: None,
        disturbance: None,
        linearised: Some(LinearisedLoad {
            torque: tau,
            theta0,
            stiffness: k,
        }),
    }
}

/// The 20 actuators, their states and the pair splits. Allocation-free after [`Self::new`].
#[derive(Debug, Clone)]
pub struct ActuatedHand {
    /// The motors, in [`MOTOR_NAMES`] order.
    pub motors: Vec<MotorSpec>,
    /// `(20)` actuator states (gearbox angle = motor angle, joint side of the backlash, current).
    pub states: Vec<ActuatorState>,
    actuators: Vec<Actuator>,
    /// `(20)` rad: J1 of each coupled motor (unused for single motors).
    split: Vec<f64>,
    /// `(20)`: `dJ1/dJ0` of the current split regime (for the load and speed split).
    split_ratio: Vec<f64>,
    /// `(20)` rad/s: `dJ1/dt` at fixed `J0` of each dynamic split (0 when quasi-static).
    split_speed: Vec<f64>,
    /// `(20)` kg m²: inertia along the split direction `(dJ1, dJ2) = (+1, -1)`, 0 for the
    /// quasi-static split of a massless pair.
    split_inertia: Vec<f64>,
    coupling: CouplingParams,
    lower: Vec<f64>,
    upper: Vec<f64>,
    dof: usize,
}

impl ActuatedHand {
    /// Builds the motor map on `model` (which must have the Shadow Hand's joint names and the
    /// four underactuated pairs) and the actuators for the fine step `dt` (s).
    pub fn new(model: &HandModel, params: &HandActuation, dt: f64) -> Result<Self, SimError> {
        params.validate()?;
        let joint = |name: &str| {
            model
                .joint_index(name)
                .ok_or_else(|| SimError::MissingJoint(name.to_string()))
        };
        let mut motors = Vec::with_capacity(MOTOR_NAMES.len());
        for name in MOTOR_NAMES {
            let drive = if let Some(prefix) = name.strip_suffix("J0") {
                let distal = joint(&format!("{prefix}J1"))?;
                let middle = joint(&format!("{prefix}J2"))?;
                let declared = model.couplings().iter().any(|c| {
                    matches!(*c, Coupling::Underactuated { distal: d, middle: m } if d == distal && m == middle)
                });
                if !declared {
                    return Err(SimError::MissingJoint(format!(
                        "{prefix}J1 <= {prefix}J2 coupling"
                    )));
                }
                Drive::Coupled { distal, middle }
            } else {
                Drive::Single {
                    joint: joint(name)?,
                }
            };
            let any_joint = match drive {
                Drive::Single { joint } => joint,
                Drive::Coupled { distal, .. } => distal,
            };
            let tips: Vec<usize> = (0..model.n_tips())
                .filter(|&t| model.tip_depends_on(t, any_joint))
                .collect();
            let tip = if tips.len() == 1 { Some(tips[0]) } else { None };
            motors.push(MotorSpec {
                name: name.to_string(),
                drive,
                tip,
            });
        }
        let actuators = params
            .motors
            .iter()
            .zip(MOTOR_NAMES)
            .map(|(p, name)| {
                Actuator::new(*p, dt).map_err(|source| SimError::Motor {
                    motor: name.to_string(),
                    source,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = MOTOR_NAMES.len();
        // a pair with the links' inertia on its joint side splits dynamically too
        let split_inertia = MOTOR_NAMES
            .iter()
            .zip(&params.motors)
            .map(|(name, p)| {
                let pair = name.strip_suffix("J0")?;
                p.joint_side?;
                SHADOW_SPLIT_INERTIA
                    .iter()
                    .find(|(n, _)| n.strip_suffix("J0") == Some(pair))
                    .map(|(_, i)| *i)
            })
            .map(|i| i.unwrap_or(0.0))
            .collect();
        Ok(Self {
            motors,
            states: vec![ActuatorState::at_rest(0.0); n],
            actuators,
            split: vec![0.0; n],
            split_ratio: vec![0.5; n],
            split_speed: vec![0.0; n],
            split_inertia,
            coupling: params.coupling,
            lower: model.lower().to_vec(),
            upper: model.upper().to_vec(),
            dof: model.dof(),
        })
    }

    /// Number of motors.
    pub fn len(&self) -> usize {
        self.motors.len()
    }

    /// Always false (the hand has 20 motors).
    pub fn is_empty(&self) -> bool {
        self.motors.is_empty()
    }

    /// The actuator of motor `m`.
    pub fn actuator(&self, m: usize) -> &Actuator {
        &self.actuators[m]
    }

    /// Puts every motor at rest at the joint configuration `q` (`(24)` rad). A pair with
    /// `J1 > J2` starts on the boundary `J1 = J2` (the mechanism cannot hold it otherwise).
    pub fn reset(&mut self, q: &[f64]) {
        for m in 0..self.motors.len() {
            let theta = match self.motors[m].drive {
                Drive::Single { joint } => q[joint],
                Drive::Coupled { distal, middle } => {
                    let j0 = q[distal] + q[middle];
                    self.split[m] = q[distal].min(0.5 * j0);
                    j0
                }
            };
            self.states[m] = ActuatorState::at_rest(theta);
            self.split_ratio[m] = 0.5;
            self.split_speed[m] = 0.0;
        }
    }

    /// Motor references from joint references (`(24)` rad -> `(20)` rad): `J0* = J1* + J2*`.
    pub fn motor_references(&self, q_ref: &[f64], out: &mut [f64]) {
        for (m, spec) in self.motors.iter().enumerate() {
            out[m] = match spec.drive {
                Drive::Single { joint } => q_ref[joint],
                Drive::Coupled { distal, middle } => q_ref[distal] + q_ref[middle],
            };
        }
    }

    /// Projects a joint configuration onto what the motors can hold in free motion: each
    /// pair goes to its free split `J1 = J2 = (J1 + J2) / 2`.
    pub fn project_free_split(&self, q: &mut [f64]) {
        for spec in &self.motors {
            if let Drive::Coupled { distal, middle } = spec.drive {
                let mean = 0.5 * (q[distal] + q[middle]);
                q[distal] = mean;
                q[middle] = mean;
            }
        }
    }

    /// The joint angles the motors hold (`(24)` rad): the joint side of each backlash, and the
    /// current split for the pairs.
    pub fn joint_angles(&self, q: &mut [f64]) {
        debug_assert_eq!(q.len(), self.dof);
        for (m, spec) in self.motors.iter().enumerate() {
            let th = self.states[m].joint_angle;
            match spec.drive {
                Drive::Single { joint } => q[joint] = th,
                Drive::Coupled { distal, middle } => {
                    // J0 may have moved since the last split update: J1 <= J2 always
                    let j1 = self.split[m].min(0.5 * th);
                    q[distal] = j1;
                    q[middle] = th - j1;
                }
            }
        }
    }

    /// Joint speeds (`(24)` rad/s) from the motors: each actuator's joint-side speed (a
    /// massless free joint side rests; its quasi-static jumps carry no speed), split by
    /// `dJ1/dJ0` for the pairs plus the speed of a dynamic split.
    pub fn joint_speeds(&self, qdot: &mut [f64]) {
        for (m, spec) in self.motors.iter().enumerate() {
            let w = self.states[m].joint_speed();
            match spec.drive {
                Drive::Single { joint } => qdot[joint] = w,
                Drive::Coupled { distal, middle } => {
                    let s = self.split_ratio[m];
                    let v = self.split_speed[m];
                    qdot[distal] = s * w + v;
                    qdot[middle] = (1.0 - s) * w - v;
                }
            }
        }
    }

    /// Advances every pair's split over one contact update of `h` s (see the module doc) for
    /// the joint load torques `tau_load` (`(24)` N m, opposing flexion) and, per motor, the
    /// contact stiffness and damping along the split direction (`split_stiffness`, `(20)`
    /// N m/rad, and `split_damping`, `(20)` N m s/rad; 0 without contact): one Newton step of
    /// the quasi-static split, or with the links' inertia one semi-implicit step of the split's
    /// dynamics (the pair's inertia along the split, docs/DESIGN.md section 12).
    pub fn update_splits(
        &mut self,
        tau_load: &[f64],
        split_stiffness: &[f64],
        split_damping: &[f64],
        h: f64,
    ) {
        let kr = self.coupling.return_stiffness;
        let max_step = self.coupling.max_split_step;
        for m in 0..self.motors.len() {
            let Drive::Coupled { distal, middle } = self.motors[m].drive else {
                continue;
            };
            let j0 = self.states[m].joint_angle;
            let j1 = self.split[m];
            let q1 = kr * j1 + tau_load[distal];
            let q2 = kr * (j0 - j1) + tau_load[middle];
            let slope = 2.0 * kr + split_stiffness[m].max(0.0);
            let lo = self.lower[distal].max(j0 - self.upper[middle]);
            let hi = self.upper[distal]
                .min(j0 - self.lower[middle])
                .min(0.5 * j0);
            if lo > hi {
                // the pair is outside its range (J0 beyond [0, hi1 + hi2]): keep J1 = J2
                self.split[m] = 0.5 * j0;
                self.split_ratio[m] = 0.5;
                self.split_speed[m] = 0.0;
                continue;
            }
            let inertia = self.split_inertia[m];
            let on_boundary = hi == 0.5 * j0;
            let (v, speed) = if inertia > 0.0 {
                if on_boundary && j1 >= hi && q1 - q2 <= 0.0 {
                    // held on J1 = J2: the loads press the distal joint against the coupling
                    (hi, 0.0)
                } else {
                    let c = split_damping[m].max(0.0);
                    let w = self.split_speed[m];
                    let w =
                        ((inertia + c * h) * w - h * (q1 - q2)) / (inertia + c * h + slope * h * h);
                    (j1 + h * w, w)
                }
            } else {
                let step = (-(q1 - q2) / slope).clamp(-max_step, max_step);
                (j1 + step, 0.0)
            };
            // the bounds are inelastic stops
            let (v, speed) = if v >= hi {
                (hi, 0.0)
            } else if v <= lo {
                (lo, 0.0)
            } else {
                (v, speed)
            };
            let ratio = if v >= hi && on_boundary {
                0.5
            } else if v <= lo && lo == self.lower[distal] {
                0.0
            } else if v <= lo {
                1.0
            } else if inertia > 0.0 {
                // the dynamic split holds J1; the motor moves J2
                0.0
            } else {
                0.5
            };
            self.split[m] = v;
            self.split_ratio[m] = ratio;
            self.split_speed[m] = speed;
        }
    }

    /// Motor load torques (`(20)` N m, positive opposing positive motion) from the joint load
    /// torques (`(24)`), including the pairs' return springs (virtual work, module doc).
    pub fn motor_loads(&self, tau_load: &[f64], out: &mut [f64]) {
        let kr = self.coupling.return_stiffness;
        for (m, spec) in self.motors.iter().enumerate() {
            out[m] = match spec.drive {
                Drive::Single { joint } => tau_load[joint],
                Drive::Coupled { distal, middle } => {
                    let j0 = self.states[m].joint_angle;
                    let j1 = self.split[m];
                    let s = self.split_ratio[m];
                    s * (kr * j1 + tau_load[distal])
                        + (1.0 - s) * (kr * (j0 - j1) + tau_load[middle])
                }
            };
        }
    }

    /// Motor-space row of a joint-space row vector `a` (`(24)` -> `(20)`): `a_J0 = s a_J1 +
    /// (1 - s) a_J2` for a pair, the joint's entry otherwise.
    pub fn motor_row(&self, a: &[f64], out: &mut [f64]) {
        for (m, spec) in self.motors.iter().enumerate() {
            out[m] = match spec.drive {
                Drive::Single { joint } => a[joint],
                Drive::Coupled { distal, middle } => {
                    let s = self.split_ratio[m];
                    s * a[distal] + (1.0 - s) * a[middle]
                }
            };
        }
    }

    /// Adds to `q` (`(24)` rad) the joint motion of small motor motions `dm` (`(20)` rad): a
    /// pair's `dJ0` moves `J1` by `s dJ0` and `J2` by `(1 - s) dJ0` (the row map above).
    pub fn add_joint_motion(&self, dm: &[f64], q: &mut [f64]) {
        for (m, spec) in self.motors.iter().enumerate() {
            match spec.drive {
                Drive::Single { joint } => q[joint] += dm[m],
                Drive::Coupled { distal, middle } => {
                    let s = self.split_ratio[m];
                    q[distal] += s * dm[m];
                    q[middle] += (1.0 - s) * dm[m];
                }
            }
        }
    }

    /// Advances motor `m` by one fine step with the voltage `u` (V) and the load torque held
    /// over the step (N m, positive opposing positive motion).
    #[inline]
    /// `stiffness` (N m/rad) and `theta0` (rad) linearise the load about the joint-side angle
    /// where it was evaluated ([`contact_load`]); a zero stiffness holds it constant.
    pub fn step_motor(&mut self, m: usize, u: f64, load_torque: f64, stiffness: f64, theta0: f64) {
        let load = contact_load(load_torque, theta0, stiffness);
        self.actuators[m].step(&mut self.states[m], u, &load, 0.0);
    }

    /// The pair split `J1` of motor `m` (rad), `None` for a single motor.
    pub fn split(&self, m: usize) -> Option<f64> {
        matches!(self.motors[m].drive, Drive::Coupled { .. }).then(|| self.split[m])
    }
}
