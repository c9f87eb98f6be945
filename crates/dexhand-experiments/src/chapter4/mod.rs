//! Named, reproducible scenarios of thesis ch. 4 (Fig. 4.14, 4.25-4.31, 4.35-4.36, 4.41-4.45)
//! with typed settings, `KEY=VALUE` overrides, and per-scenario metrics.
//!
//! [`JointScenario::default_settings`] gives each scenario's defaults; [`JointSettings::set`]
//! applies one `KEY=VALUE` override (unknown key, unparsable value and out-of-range value are
//! [`JointError`]s naming the key); [`run_joint_scenario`] simulates and returns the trace and
//! the metrics. Angles are gearbox angles in rad unless a key says `deg`.

use dexhand::actuation::{
    ActuatorError, ActuatorParams, Backlash, DcMotor, ExternalLoad, Gearbox, Pwm, PwmMode,
    SheathFriction, TrapezoidLoad, Wall,
};
use dexhand::control::metrics::{self, StepMetrics};
use dexhand::control::simulation::{simulate_with_progress, SimOutput, SimulationSetup, Trace};
use dexhand::control::{
    CascadeSpec, ControlError, CurrentSmcParams, DelayModel, ForcePidParams, MotionMode, OuterMode,
    PositionSmcParams, SpeedSmcParams, SwitchLaw, TorquePiParams, Waveform,
};
use serde::Serialize;
use thiserror::Error;

/// Errors of the scenario layer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum JointError {
    /// No scenario of that name.
    #[error("unknown scenario `{name}` (known: {known})")]
    UnknownScenario {
        /// The name asked for.
        name: String,
        /// The known names, comma separated.
        known: String,
    },
    /// No setting of that name.
    #[error("unknown setting `{key}` (known: {known})")]
    UnknownKey {
        /// The key asked for.
        key: String,
        /// The known keys, comma separated.
        known: String,
    },
    /// A `KEY=VALUE` argument without `=`.
    #[error("malformed override `{arg}`: expected KEY=VALUE")]
    Malformed {
        /// The argument.
        arg: String,
    },
    /// The value does not parse as the setting's type.
    #[error("bad value `{value}` for `{key}`: expected {expected}")]
    BadValue {
        /// The key.
        key: String,
        /// The value.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The value parses but is outside the setting's range.
    #[error("value {value} for `{key}` is out of range: expected {expected}")]
    OutOfRange {
        /// The key.
        key: String,
        /// The value.
        value: f64,
        /// The documented range.
        expected: String,
    },
    /// The settings are individually valid but inconsistent, or the simulation failed.
    #[error(transparent)]
    Control(#[from] ControlError),
}

impl From<ActuatorError> for JointError {
    fn from(e: ActuatorError) -> Self {
        JointError::Control(ControlError::Actuator(e))
    }
}

/// The named scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum JointScenario {
    /// +-5 V square voltage in open loop (Fig. 4.14).
    OpenLoop,
    /// Speed/current SMC on a +-5 rad/s square (Fig. 4.25-4.27).
    Speed,
    /// Position/speed/current SMC on a 1 rad step (Fig. 4.28-4.30).
    Position,
    /// Position hold against a load torque of 5x the peak friction (Fig. 4.31).
    Disturbance,
    /// Sine position reference at 0.8 Hz (Fig. 4.36).
    Sine,
    /// The position step with 20 ms ZOH sampling of the outer (or both) loops.
    Sampled,
    /// The position step with a 0.4 s feedback delay (Eq. 4.50).
    Delay,
    /// The position step with 40 kHz switched PWM against the averaged model.
    Pwm,
    /// Hybrid position/speed/force control against a wall (Fig. 4.41, 4.42).
    HybridForce,
    /// Hybrid position/speed/torque control against a wall (Fig. 4.44, 4.45).
    HybridTorque,
}

impl JointScenario {
    /// Every scenario, in report order.
    pub const ALL: [JointScenario; 10] = [
        JointScenario::OpenLoop,
        JointScenario::Speed,
        JointScenario::Position,
        JointScenario::Disturbance,
        JointScenario::Sine,
        JointScenario::Sampled,
        JointScenario::Delay,
        JointScenario::Pwm,
        JointScenario::HybridForce,
        JointScenario::HybridTorque,
    ];

    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            JointScenario::OpenLoop => "open-loop",
            JointScenario::Speed => "speed",
            JointScenario::Position => "position",
            JointScenario::Disturbance => "disturbance",
            JointScenario::Sine => "sine",
            JointScenario::Sampled => "sampled",
            JointScenario::Delay => "delay",
            JointScenario::Pwm => "pwm",
            JointScenario::HybridForce => "hybrid-force",
            JointScenario::HybridTorque => "hybrid-torque",
        }
    }

    /// One-line description.
    pub fn description(self) -> &'static str {
        match self {
            JointScenario::OpenLoop => {
                "open loop, +-5 V square voltage, 0.2 s period, from 0.6 rad (Fig. 4.14)"
            }
            JointScenario::Speed => {
                "speed/current SMC, +-5 rad/s square, 0.5 s period (Fig. 4.25-4.27)"
            }
            JointScenario::Position => {
                "position/speed/current SMC, step 0.15 -> 1.15 rad at 0.1 s (Fig. 4.28-4.30)"
            }
            JointScenario::Disturbance => {
                "position hold at 0.5 rad against 5x the peak friction torque (Fig. 4.31)"
            }
            JointScenario::Sine => "position SMC on 0.65 + 0.5 sin(2 pi 0.8 t) rad (Fig. 4.36)",
            JointScenario::Sampled => {
                "position step with 20 ms zero-order-hold sampling of the outer loop"
            }
            JointScenario::Delay => {
                "position step with a 0.4 s feedback delay, exact or Pade (Eq. 4.50)"
            }
            JointScenario::Pwm => "position step, 40 kHz switched PWM against the averaged model",
            JointScenario::HybridForce => {
                "hybrid position/speed/force control, 1 N then 0.6 N on a wall (Fig. 4.41-4.42)"
            }
            JointScenario::HybridTorque => {
                "hybrid position/speed/torque control, 0.10/0.06 N m square (Fig. 4.44-4.45)"
            }
        }
    }

    /// Parses a CLI name.
    pub fn from_name(name: &str) -> Result<Self, JointError> {
        JointScenario::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| JointError::UnknownScenario {
                name: name.to_string(),
                known: JointScenario::ALL.map(|s| s.name()).join(", "),
            })
    }

    /// The scenario's default settings.
    pub fn default_settings(self) -> JointSettings {
        let base = JointSettings::default();
        match self {
            JointScenario::OpenLoop => JointSettings {
                duration: 0.8,
                theta0: 0.6,
                ..base
            },
            JointScenario::Speed => JointSettings {
                duration: 1.0,
                theta0: 0.15,
                ..base
            },
            JointScenario::Position => base,
            JointScenario::Disturbance => JointSettings {
                theta_to: 0.5,
                duration: 2.5,
                ..base
            },
            JointScenario::Sine => JointSettings {
                theta0: 0.65,
                duration: 4.0,
                ..base
            },
            JointScenario::Sampled => JointSettings {
                sample_outer: 0.02,
                duration: 4.0,
                ..base
            },
            JointScenario::Delay => JointSettings {
                delay: 0.4,
                delay_model: DelayModel::Exact,
                duration: 4.0,
                ..base
            },
            JointScenario::Pwm => JointSettings {
                dt: 1e-6,
                record_dt: 2e-5,
                duration: 0.6,
                ..base
            },
            JointScenario::HybridForce => JointSettings {
                theta0: base.wall_angle,
                duration: 14.0,
                ..base
            },
            JointScenario::HybridTorque => JointSettings {
                theta0: base.wall_angle,
                duration: 8.3,
                ..base
            },
        }
    }
}

/// Square or sine reference shape of the hybrid scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Wave {
    /// Piecewise-constant levels.
    Square,
    /// Sine wave.
    Sine,
}

/// Every setting of every scenario (one flat struct; each scenario reads the keys it needs).
/// Units are SI (rad, s, V, A, N, N m) unless the name ends in `_deg`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointSettings {
    /// Integration step, s.
    pub dt: f64,
    /// Recording period, s.
    pub record_dt: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Initial gearbox angle (at rest, play centred), rad.
    pub theta0: f64,
    /// Armature resistance, ohm.
    pub ra: f64,
    /// Armature inductance, H.
    pub la: f64,
    /// Speed constant, V s/rad.
    pub kv: f64,
    /// Torque constant, N m/A.
    pub kt: f64,
    /// Rotor inertia, kg m^2.
    pub jm: f64,
    /// Gear ratio.
    pub ratio: f64,
    /// Gearbox efficiency.
    pub eta: f64,
    /// Gearbox inertia, kg m^2.
    pub jg: f64,
    /// Backlash half-width, rad.
    pub backlash: f64,
    /// Friction multiplier (1 = Table 4.1).
    pub friction_scale: f64,
    /// Voltage saturation (and PWM supply U0), V.
    pub u_max: f64,
    /// Current SMC switching gain, A/s.
    pub xi: f64,
    /// Current SMC proportional gain, 1/s.
    pub gamma: f64,
    /// Position SMC surface slope, 1/s.
    pub lambda: f64,
    /// SMC gain on |s|, 1/s.
    pub c: f64,
    /// SMC switching function.
    pub law: SwitchLaw,
    /// Position feed-forward `w* = dth*/dt`.
    pub feedforward: bool,
    /// Open-loop voltage amplitude, V.
    pub voltage_amp: f64,
    /// Open-loop voltage period, s.
    pub voltage_period: f64,
    /// Speed reference amplitude, rad/s.
    pub omega_amp: f64,
    /// Speed reference period, s.
    pub omega_period: f64,
    /// Position step: initial reference, rad.
    pub theta_from: f64,
    /// Position step: final reference, rad.
    pub theta_to: f64,
    /// Position step time, s.
    pub t_step: f64,
    /// Sine reference offset, rad.
    pub sine_offset: f64,
    /// Sine reference amplitude, rad.
    pub sine_amp: f64,
    /// Sine reference frequency, Hz.
    pub sine_freq: f64,
    /// Disturbance amplitude as a multiple of the peak friction over `[theta_from, theta_to]`.
    pub disturbance_factor: f64,
    /// Disturbance ramp-in start, s.
    pub dist_t_on: f64,
    /// Disturbance ramp duration, s.
    pub dist_ramp: f64,
    /// Disturbance ramp-out start, s.
    pub dist_t_off: f64,
    /// ZOH period of the outer (position/speed SMC) loop, s (0 = continuous).
    pub sample_outer: f64,
    /// ZOH period of the inner (current SMC) loop, s (0 = continuous).
    pub sample_inner: f64,
    /// ZOH period of the hybrid force/torque loop, s.
    pub sample_hybrid: f64,
    /// Feedback delay of the position measurement, s.
    pub delay: f64,
    /// Delay model.
    pub delay_model: DelayModel,
    /// PWM bridge model.
    pub pwm: PwmMode,
    /// PWM frequency, Hz.
    pub pwm_freq: f64,
    /// Wall joint angle, rad.
    pub wall_angle: f64,
    /// Wall stiffness, N/m.
    pub wall_k: f64,
    /// Wall damping, N s/m.
    pub wall_d: f64,
    /// Lever from FFJ3 to the fingertip, m.
    pub lever: f64,
    /// Force PID proportional gain, deg/N.
    pub force_kp: f64,
    /// Force PID integral gain, deg/(N s).
    pub force_ki: f64,
    /// Force PID derivative gain, deg s/N.
    pub force_kd: f64,
    /// Force PID derivative filter, s.
    pub force_filter: f64,
    /// Force PID output limit, deg.
    pub force_limit_deg: f64,
    /// Force reference shape.
    pub force_wave: Wave,
    /// Force square: first level, N.
    pub force_high: f64,
    /// Force square: second level, N.
    pub force_low: f64,
    /// Force reference start, s.
    pub force_t_on: f64,
    /// Force square: switch to the second level, s.
    pub force_t_switch: f64,
    /// Force sine offset, N.
    pub force_sine_offset: f64,
    /// Force sine amplitude, N.
    pub force_sine_amp: f64,
    /// Force sine frequency, Hz.
    pub force_sine_freq: f64,
    /// Torque PI proportional gain, deg/A.
    pub torque_kp: f64,
    /// Torque PI integral gain, deg/(A s).
    pub torque_ki: f64,
    /// Torque PI output clamp, deg.
    pub torque_limit_deg: f64,
    /// Torque reference shape.
    pub torque_wave: Wave,
    /// Torque square: first level, N m.
    pub torque_high: f64,
    /// Torque square: second level, N m.
    pub torque_low: f64,
    /// Torque square: duration of each level, s.
    pub torque_half_period: f64,
    /// Torque reference start, s.
    pub torque_t_on: f64,
    /// Torque sine offset, N m.
    pub torque_sine_offset: f64,
    /// Torque sine amplitude, N m.
    pub torque_sine_amp: f64,
    /// Torque sine frequency, Hz.
    pub torque_sine_freq: f64,
}

impl Default for JointSettings {
    /// The `position` scenario's defaults.
    fn default() -> Self {
        let m = DcMotor::default();
        let g = Gearbox::default();
        let w = Wall::default();
        let c = CurrentSmcParams::default();
        let p = PositionSmcParams::default();
        let f = ForcePidParams::default();
        let q = TorquePiParams::default();
        Self {
            dt: 5e-6,
            record_dt: 1e-3,
            duration: 1.5,
            theta0: 0.15,
            ra: m.resistance,
            la: m.inductance,
            kv: m.speed_constant,
            kt: m.torque_constant,
            jm: m.rotor_inertia,
            ratio: g.ratio,
            eta: g.efficiency,
            jg: g.inertia,
            backlash: Backlash::default().half_width,
            friction_scale: 1.0,
            u_max: c.u_max,
            xi: c.xi,
            gamma: c.gamma,
            lambda: p.lambda,
            c: p.c,
            law: p.law,
            feedforward: false,
            voltage_amp: 5.0,
            voltage_period: 0.2,
            omega_amp: 5.0,
            omega_period: 0.5,
            theta_from: 0.15,
            theta_to: 1.15,
            t_step: 0.1,
            sine_offset: 0.65,
            sine_amp: 0.5,
            sine_freq: 0.8,
            disturbance_factor: 5.0,
            dist_t_on: 1.0,
            dist_ramp: 0.05,
            dist_t_off: 1.8,
            sample_outer: 0.0,
            sample_inner: 0.0,
            sample_hybrid: 0.02,
            delay: 0.0,
            delay_model: DelayModel::Exact,
            pwm: PwmMode::Averaged,
            pwm_freq: Pwm::default().frequency,
            wall_angle: w.angle,
            wall_k: w.stiffness,
            wall_d: w.damping,
            lever: w.lever,
            force_kp: f.kp,
            force_ki: f.ki,
            force_kd: f.kd,
            force_filter: f.derivative_filter,
            force_limit_deg: f.limit_deg,
            force_wave: Wave::Square,
            force_high: 1.0,
            force_low: 0.6,
            force_t_on: 0.5,
            force_t_switch: 8.0,
            force_sine_offset: 0.8,
            force_sine_amp: 0.3,
            force_sine_freq: 0.1,
            torque_kp: q.kp,
            torque_ki: q.ki,
            torque_limit_deg: q.limit_deg,
            torque_wave: Wave::Square,
            torque_high: 0.10,
            torque_low: 0.06,
            torque_half_period: 2.0,
            torque_t_on: 0.3,
            torque_sine_offset: 0.08,
            torque_sine_amp: 0.02,
            torque_sine_freq: 0.5,
        }
    }
}

/// `(key, range and meaning)` of every setting accepted by [`JointSettings::set`].
pub const KEYS: &[(&str, &str)] = &[
    ("dt", "integration step, s, [1e-8, 1e-3]"),
    ("record_dt", "recording period, s, [dt, 10]"),
    ("duration", "simulated time, s, (0, 1e4]"),
    ("theta0", "initial gearbox angle, rad, [-10, 10]"),
    ("ra", "armature resistance, ohm, (0, 1e4]"),
    ("la", "armature inductance, H, (0, 10]"),
    ("kv", "speed constant, V s/rad, (0, 10]"),
    ("kt", "torque constant, N m/A, (0, 10]"),
    ("jm", "rotor inertia, kg m^2, (0, 1]"),
    ("ratio", "gear ratio, [1, 1e4]"),
    ("eta", "gearbox efficiency, (0, 1]"),
    ("jg", "gearbox inertia, kg m^2, [0, 1]"),
    ("backlash", "backlash half-width, rad, [0, 0.5]"),
    ("friction_scale", "friction multiplier, [0, 100]"),
    ("u_max", "voltage saturation and PWM supply, V, (0, 1000]"),
    ("xi", "current SMC switching gain, A/s, [0, 1e6]"),
    ("gamma", "current SMC proportional gain, 1/s, [0, 1e6]"),
    ("lambda", "position SMC slope, 1/s, (0, 1e5]"),
    ("c", "SMC gain on |s|, 1/s, [0, 1e7]"),
    ("law", "switching function, tanh|sign"),
    (
        "feedforward",
        "position feed-forward w* = dth*/dt, true|false",
    ),
    ("voltage_amp", "open-loop voltage amplitude, V, [0, 1000]"),
    ("voltage_period", "open-loop voltage period, s, (0, 1e4]"),
    ("omega_amp", "speed square amplitude, rad/s, [0, 1e3]"),
    ("omega_period", "speed square period, s, (0, 1e4]"),
    ("theta_from", "position step start, rad, [-10, 10]"),
    ("theta_to", "position step end, rad, [-10, 10]"),
    ("t_step", "position step time, s, [0, 1e4]"),
    ("sine_offset", "sine reference offset, rad, [-10, 10]"),
    ("sine_amp", "sine reference amplitude, rad, [0, 10]"),
    ("sine_freq", "sine reference frequency, Hz, [0, 1e3]"),
    (
        "disturbance_factor",
        "load torque / peak friction, [-100, 100]",
    ),
    ("dist_t_on", "disturbance ramp-in start, s, [0, 1e4]"),
    ("dist_ramp", "disturbance ramp duration, s, [0, 1e3]"),
    ("dist_t_off", "disturbance ramp-out start, s, [0, 1e4]"),
    (
        "sample_outer",
        "ZOH period of the position/speed loop, s, 0 or [dt, 1e3]",
    ),
    (
        "sample_inner",
        "ZOH period of the current loop, s, 0 or [dt, 1e3]",
    ),
    (
        "sample_hybrid",
        "ZOH period of the force/torque loop, s, 0 or [dt, 1e3]",
    ),
    ("delay", "feedback delay, s, [0, 100]"),
    ("delay_model", "delay model, none|exact|pade"),
    ("pwm", "PWM bridge, averaged|switched"),
    ("pwm_freq", "PWM frequency, Hz, [1, 1e7]"),
    ("wall_angle", "wall joint angle, rad, [-3.2, 3.2]"),
    ("wall_k", "wall stiffness, N/m, [0, 1e7]"),
    ("wall_d", "wall damping, N s/m, [0, 1e4]"),
    ("lever", "FFJ3-to-fingertip lever, m, (0, 1]"),
    ("force_kp", "force PID Kp, deg/N, [0, 1e4]"),
    ("force_ki", "force PID Ki, deg/(N s), [0, 1e4]"),
    ("force_kd", "force PID Kd, deg s/N, [0, 1e4]"),
    ("force_filter", "force PID derivative filter, s, [0, 10]"),
    ("force_limit_deg", "force PID output limit, deg, (0, 180]"),
    ("force_wave", "force reference shape, square|sine"),
    ("force_high", "force square first level, N, [0, 100]"),
    ("force_low", "force square second level, N, [0, 100]"),
    ("force_t_on", "force reference start, s, [0, 1e4]"),
    ("force_t_switch", "force square switch time, s, [0, 1e4]"),
    ("force_sine_offset", "force sine offset, N, [0, 100]"),
    ("force_sine_amp", "force sine amplitude, N, [0, 100]"),
    ("force_sine_freq", "force sine frequency, Hz, [0, 1e3]"),
    ("torque_kp", "torque PI Kp, deg/A, [0, 1e5]"),
    ("torque_ki", "torque PI Ki, deg/(A s), [0, 1e5]"),
    ("torque_limit_deg", "torque PI clamp, deg, (0, 180]"),
    ("torque_wave", "torque reference shape, square|sine"),
    ("torque_high", "torque square first level, N m, [-10, 10]"),
    ("torque_low", "torque square second level, N m, [-10, 10]"),
    (
        "torque_half_period",
        "torque square level duration, s, (0, 1e4]",
    ),
    ("torque_t_on", "torque reference start, s, [0, 1e4]"),
    ("torque_sine_offset", "torque sine offset, N m, [-10, 10]"),
    ("torque_sine_amp", "torque sine amplitude, N m, [0, 10]"),
    ("torque_sine_freq", "torque sine frequency, Hz, [0, 1e3]"),
];

fn parse_f64(key: &str, value: &str, lo: f64, hi: f64, open_low: bool) -> Result<f64, JointError> {
    let v: f64 = value.trim().parse().map_err(|_| JointError::BadValue {
        key: key.to_string(),
        value: value.to_string(),
        expected: "a number".to_string(),
    })?;
    let low_ok = if open_low { v > lo } else { v >= lo };
    if v.is_finite() && low_ok && v <= hi {
        Ok(v)
    } else {
        Err(JointError::OutOfRange {
            key: key.to_string(),
            value: v,
            expected: format!("{}{lo}, {hi}]", if open_low { "(" } else { "[" }),
        })
    }
}

fn parse_choice<T: Copy>(key: &str, value: &str, choices: &[(&str, T)]) -> Result<T, JointError> {
    choices
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(value.trim()))
        .map(|(_, v)| *v)
        .ok_or_else(|| JointError::BadValue {
            key: key.to_string(),
            value: value.to_string(),
            expected: choices.iter().map(|c| c.0).collect::<Vec<_>>().join("|"),
        })
}

fn parse_period(key: &str, value: &str) -> Result<f64, JointError> {
    parse_f64(key, value, 0.0, 1e3, false)
}

impl JointSettings {
    /// Applies one override. Errors name the key.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), JointError> {
        let k = key;
        let v = value;
        macro_rules! num {
            ($field:ident, $lo:expr, $hi:expr) => {
                self.$field = parse_f64(k, v, $lo, $hi, false)?
            };
            ($field:ident, $lo:expr, $hi:expr, open) => {
                self.$field = parse_f64(k, v, $lo, $hi, true)?
            };
        }
        match key {
            "dt" => num!(dt, 1e-8, 1e-3),
            "record_dt" => num!(record_dt, 1e-8, 10.0),
            "duration" => num!(duration, 0.0, 1e4, open),
            "theta0" => num!(theta0, -10.0, 10.0),
            "ra" => num!(ra, 0.0, 1e4, open),
            "la" => num!(la, 0.0, 10.0, open),
            "kv" => num!(kv, 0.0, 10.0, open),
            "kt" => num!(kt, 0.0, 10.0, open),
            "jm" => num!(jm, 0.0, 1.0, open),
            "ratio" => num!(ratio, 1.0, 1e4),
            "eta" => num!(eta, 0.0, 1.0, open),
            "jg" => num!(jg, 0.0, 1.0),
            "backlash" => num!(backlash, 0.0, 0.5),
            "friction_scale" => num!(friction_scale, 0.0, 100.0),
            "u_max" => num!(u_max, 0.0, 1000.0, open),
            "xi" => num!(xi, 0.0, 1e6),
            "gamma" => num!(gamma, 0.0, 1e6),
            "lambda" => num!(lambda, 0.0, 1e5, open),
            "c" => num!(c, 0.0, 1e7),
            "law" => {
                self.law = parse_choice(
                    k,
                    v,
                    &[("tanh", SwitchLaw::Tanh), ("sign", SwitchLaw::Sign)],
                )?
            }
            "feedforward" => {
                self.feedforward = parse_choice(k, v, &[("true", true), ("false", false)])?
            }
            "voltage_amp" => num!(voltage_amp, 0.0, 1000.0),
            "voltage_period" => num!(voltage_period, 0.0, 1e4, open),
            "omega_amp" => num!(omega_amp, 0.0, 1e3),
            "omega_period" => num!(omega_period, 0.0, 1e4, open),
            "theta_from" => num!(theta_from, -10.0, 10.0),
            "theta_to" => num!(theta_to, -10.0, 10.0),
            "t_step" => num!(t_step, 0.0, 1e4),
            "sine_offset" => num!(sine_offset, -10.0, 10.0),
            "sine_amp" => num!(sine_amp, 0.0, 10.0),
            "sine_freq" => num!(sine_freq, 0.0, 1e3),
            "disturbance_factor" => num!(disturbance_factor, -100.0, 100.0),
            "dist_t_on" => num!(dist_t_on, 0.0, 1e4),
            "dist_ramp" => num!(dist_ramp, 0.0, 1e3),
            "dist_t_off" => num!(dist_t_off, 0.0, 1e4),
            "sample_outer" => self.sample_outer = parse_period(k, v)?,
            "sample_inner" => self.sample_inner = parse_period(k, v)?,
            "sample_hybrid" => self.sample_hybrid = parse_period(k, v)?,
            "delay" => num!(delay, 0.0, 100.0),
            "delay_model" => {
                self.delay_model = parse_choice(
                    k,
                    v,
                    &[
                        ("none", DelayModel::None),
                        ("exact", DelayModel::Exact),
                        ("pade", DelayModel::Pade),
                    ],
                )?
            }
            "pwm" => {
                self.pwm = parse_choice(
                    k,
                    v,
                    &[
                        ("averaged", PwmMode::Averaged),
                        ("switched", PwmMode::Switched),
                    ],
                )?
            }
            "pwm_freq" => num!(pwm_freq, 1.0, 1e7),
            "wall_angle" => num!(wall_angle, -3.2, 3.2),
            "wall_k" => num!(wall_k, 0.0, 1e7),
            "wall_d" => num!(wall_d, 0.0, 1e4),
            "lever" => num!(lever, 0.0, 1.0, open),
            "force_kp" => num!(force_kp, 0.0, 1e4),
            "force_ki" => num!(force_ki, 0.0, 1e4),
            "force_kd" => num!(force_kd, 0.0, 1e4),
            "force_filter" => num!(force_filter, 0.0, 10.0),
            "force_limit_deg" => num!(force_limit_deg, 0.0, 180.0, open),
            "force_wave" => {
                self.force_wave =
                    parse_choice(k, v, &[("square", Wave::Square), ("sine", Wave::Sine)])?
            }
            "force_high" => num!(force_high, 0.0, 100.0),
            "force_low" => num!(force_low, 0.0, 100.0),
            "force_t_on" => num!(force_t_on, 0.0, 1e4),
            "force_t_switch" => num!(force_t_switch, 0.0, 1e4),
            "force_sine_offset" => num!(force_sine_offset, 0.0, 100.0),
            "force_sine_amp" => num!(force_sine_amp, 0.0, 100.0),
            "force_sine_freq" => num!(force_sine_freq, 0.0, 1e3),
            "torque_kp" => num!(torque_kp, 0.0, 1e5),
            "torque_ki" => num!(torque_ki, 0.0, 1e5),
            "torque_limit_deg" => num!(torque_limit_deg, 0.0, 180.0, open),
            "torque_wave" => {
                self.torque_wave =
                    parse_choice(k, v, &[("square", Wave::Square), ("sine", Wave::Sine)])?
            }
            "torque_high" => num!(torque_high, -10.0, 10.0),
            "torque_low" => num!(torque_low, -10.0, 10.0),
            "torque_half_period" => num!(torque_half_period, 0.0, 1e4, open),
            "torque_t_on" => num!(torque_t_on, 0.0, 1e4),
            "torque_sine_offset" => num!(torque_sine_offset, -10.0, 10.0),
            "torque_sine_amp" => num!(torque_sine_amp, 0.0, 10.0),
            "torque_sine_freq" => num!(torque_sine_freq, 0.0, 1e3),
            _ => {
                return Err(JointError::UnknownKey {
                    key: key.to_string(),
                    known: KEYS.iter().map(|k| k.0).collect::<Vec<_>>().join(", "),
                })
            }
        }
        Ok(())
    }

    /// Applies `KEY=VALUE` overrides in order.
    pub fn apply_overrides<S: AsRef<str>>(&mut self, args: &[S]) -> Result<(), JointError> {
        for a in args {
            let a = a.as_ref();
            let (k, v) = a
                .split_once('=')
                .ok_or_else(|| JointError::Malformed { arg: a.to_string() })?;
            self.set(k.trim(), v.trim())?;
        }
        Ok(())
    }

    /// Actuator parameters (plant and the controllers' nominal model).
    pub fn actuator(&self) -> ActuatorParams {
        ActuatorParams {
            motor: DcMotor {
                resistance: self.ra,
                inductance: self.la,
                speed_constant: self.kv,
                torque_constant: self.kt,
                rotor_inertia: self.jm,
            },
            gearbox: Gearbox {
                ratio: self.ratio,
                efficiency: self.eta,
                inertia: self.jg,
            },
            friction: SheathFriction {
                scale: self.friction_scale,
                ..SheathFriction::default()
            },
            backlash: Backlash {
                half_width: self.backlash,
            },
        }
    }

    fn wall(&self) -> Wall {
        Wall {
            angle: self.wall_angle,
            stiffness: self.wall_k,
            damping: self.wall_d,
            lever: self.lever,
        }
    }

    /// Peak load-side friction over the position step `[theta_from, theta_to]`, N m.
    pub fn peak_friction(&self) -> f64 {
        let p = self.actuator();
        let (lo, hi) = (
            self.theta_from.min(self.theta_to),
            self.theta_from.max(self.theta_to),
        );
        p.friction.peak_load_side(lo, hi, p.n_eta())
    }

    /// The simulation this scenario runs with these settings.
    pub fn setup(&self, scenario: JointScenario) -> Result<SimulationSetup, JointError> {
        let actuator = self.actuator();
        actuator.validate()?;
        let motion = match scenario {
            JointScenario::OpenLoop => MotionMode::OpenLoop,
            JointScenario::Speed => MotionMode::Speed(SpeedSmcParams {
                c: self.c,
                law: self.law,
            }),
            _ => MotionMode::Position(PositionSmcParams {
                lambda: self.lambda,
                c: self.c,
                law: self.law,
            }),
        };
        let outer = match scenario {
            JointScenario::HybridForce => OuterMode::Force(ForcePidParams {
                kp: self.force_kp,
                ki: self.force_ki,
                kd: self.force_kd,
                derivative_filter: self.force_filter,
                limit_deg: self.force_limit_deg,
            }),
            JointScenario::HybridTorque => OuterMode::Torque(TorquePiParams {
                kp: self.torque_kp,
                ki: self.torque_ki,
                limit_deg: self.torque_limit_deg,
            }),
            _ => OuterMode::None,
        };
        let cascade = CascadeSpec {
            motion,
            current: CurrentSmcParams {
                xi: self.xi,
                gamma: self.gamma,
                u_max: self.u_max,
            },
            outer,
            sample_motion: self.sample_outer,
            sample_current: self.sample_inner,
            sample_outer: self.sample_hybrid,
        };
        let step = Waveform::Step {
            before: self.theta_from,
            after: self.theta_to,
            at: self.t_step,
        };
        let hybrid = matches!(
            scenario,
            JointScenario::HybridForce | JointScenario::HybridTorque
        );
        let theta_ref = match scenario {
            JointScenario::Sine => Waveform::Sine {
                before: self.sine_offset,
                start: 0.0,
                offset: self.sine_offset,
                amplitude: self.sine_amp,
                frequency: self.sine_freq,
            },
            // the touching angle (play centred at the start: gearbox = joint angle)
            _ if hybrid => Waveform::Constant(self.wall_angle),
            _ => step,
        };
        let voltage_ref = Waveform::Square {
            before: 0.0,
            start: 0.0,
            high: self.voltage_amp,
            low: -self.voltage_amp,
            period: self.voltage_period,
        };
        let omega_ref = Waveform::Square {
            before: 0.0,
            start: 0.0,
            high: self.omega_amp,
            low: -self.omega_amp,
            period: self.omega_period,
        };
        let force_ref = match (scenario, self.force_wave) {
            (JointScenario::HybridForce, Wave::Square) => Waveform::Piecewise {
                initial: 0.0,
                points: vec![
                    (self.force_t_on, self.force_high),
                    (self.force_t_switch, self.force_low),
                ],
            },
            (JointScenario::HybridForce, Wave::Sine) => Waveform::Sine {
                before: 0.0,
                start: self.force_t_on,
                offset: self.force_sine_offset,
                amplitude: self.force_sine_amp,
                frequency: self.force_sine_freq,
            },
            _ => Waveform::Constant(0.0),
        };
        let torque_ref = match (scenario, self.torque_wave) {
            (JointScenario::HybridTorque, Wave::Square) => Waveform::Square {
                before: 0.0,
                start: self.torque_t_on,
                high: self.torque_high,
                low: self.torque_low,
                period: 2.0 * self.torque_half_period,
            },
            (JointScenario::HybridTorque, Wave::Sine) => Waveform::Sine {
                before: 0.0,
                start: self.torque_t_on,
                offset: self.torque_sine_offset,
                amplitude: self.torque_sine_amp,
                frequency: self.torque_sine_freq,
            },
            _ => Waveform::Constant(0.0),
        };
        let load = ExternalLoad {
            wall: if hybrid { Some(self.wall()) } else { None },
            disturbance: if scenario == JointScenario::Disturbance {
                Some(TrapezoidLoad {
                    amplitude: self.disturbance_factor * self.peak_friction(),
                    t_on: self.dist_t_on,
                    t_off: self.dist_t_off,
                    ramp: self.dist_ramp,
                })
            } else {
                None
            },
            linearised: None,
        };
        let setup = SimulationSetup {
            actuator,
            dt: self.dt,
            duration: self.duration,
            record_dt: self.record_dt,
            initial_theta: self.theta0,
            load,
            pwm: Pwm {
                supply: self.u_max,
                frequency: self.pwm_freq,
                mode: self.pwm,
            },
            delay_model: self.delay_model,
            delay: self.delay,
            cascade,
            voltage_ref,
            theta_ref,
            omega_ref,
            force_ref,
            torque_ref,
            feedforward: self.feedforward,
            chatter_filter: 5e-3,
        };
        setup.validate()?;
        Ok(setup)
    }
}

/// One figure of merit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metric {
    /// Name (snake_case).
    pub name: String,
    /// Value, or `None` when it does not exist (e.g. never settles).
    pub value: Option<f64>,
    /// Unit.
    pub unit: String,
    /// What it is.
    pub description: String,
}

/// Result of [`run_joint_scenario`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointResult {
    /// JointScenario name.
    pub scenario: String,
    /// One-line description.
    pub description: String,
    /// Settings used.
    pub settings: JointSettings,
    /// Recorded columns (the scenario's subset of the trace columns).
    #[serde(skip)]
    pub trace: Trace,
    /// Figures of merit.
    pub metrics: Vec<Metric>,
    /// Integration steps simulated (all runs of the scenario).
    pub steps: u64,
    /// Simulated time (all runs of the scenario), s.
    pub simulated_time: f64,
}

impl JointResult {
    /// The value of the metric `name`.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.value)
    }
}

struct Metrics(Vec<Metric>);

impl Metrics {
    fn add(&mut self, name: &str, value: Option<f64>, unit: &str, description: &str) {
        self.0.push(Metric {
            name: name.to_string(),
            value: value.filter(|v| v.is_finite()),
            unit: unit.to_string(),
            description: description.to_string(),
        });
    }

    fn step(&mut self, prefix: &str, m: &StepMetrics, unit: &str, what: &str) {
        self.add(
            &format!("{prefix}rise_time"),
            m.rise_time,
            "s",
            &format!("{what}: 10-90 % rise time"),
        );
        self.add(
            &format!("{prefix}settling_time_5pct"),
            m.settling_time_5pct,
            "s",
            &format!("{what}: time from the step to stay within the 5 % band (none: never)"),
        );
        self.add(
            &format!("{prefix}overshoot"),
            m.overshoot_pct,
            "%",
            &format!("{what}: overshoot"),
        );
        self.add(
            &format!("{prefix}steady_state_error"),
            m.steady_state_error,
            unit,
            &format!("{what}: mean reference minus response over the last 10 % of the window"),
        );
    }
}

const POSITION_COLUMNS: &[&str] = &[
    "t",
    "theta_ref",
    "theta",
    "theta_joint",
    "omega",
    "current_ref",
    "current",
    "voltage",
    "alpha",
];

/// Runs a scenario with its settings. See [`run_joint_scenario_with_progress`].
pub fn run_joint_scenario(
    scenario: JointScenario,
    settings: &JointSettings,
) -> Result<JointResult, JointError> {
    run_joint_scenario_with_progress(scenario, settings, &mut |_| {})
}

/// Runs a scenario, reporting the fraction done (over all its simulations) to `progress`.
pub fn run_joint_scenario_with_progress(
    scenario: JointScenario,
    settings: &JointSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<JointResult, JointError> {
    let setup = settings.setup(scenario)?;
    // scenarios that compare against a baseline run twice
    let baseline = match scenario {
        JointScenario::Sampled => Some(SimulationSetup {
            cascade: CascadeSpec {
                sample_motion: 0.0,
                sample_current: 0.0,
                ..setup.cascade
            },
            ..setup.clone()
        }),
        JointScenario::Delay => Some(SimulationSetup {
            delay: 0.0,
            ..setup.clone()
        }),
        JointScenario::Pwm => Some(SimulationSetup {
            pwm: Pwm {
                mode: if setup.pwm.mode == PwmMode::Switched {
                    PwmMode::Averaged
                } else {
                    PwmMode::Switched
                },
                ..setup.pwm
            },
            ..setup.clone()
        }),
        _ => None,
    };
    let runs = if baseline.is_some() { 2.0 } else { 1.0 };
    let main = simulate_with_progress(&setup, &mut |f| progress(f / runs))?;
    let base = match &baseline {
        Some(b) => Some(simulate_with_progress(b, &mut |f| {
            progress((1.0 + f) / runs)
        })?),
        None => None,
    };
    let mut steps = main.steps;
    let mut simulated_time = setup.duration;
    if let Some(b) = &base {
        steps += b.steps;
        simulated_time += setup.duration;
    }
    let mut m = Metrics(vec![]);
    let trace = scenario_metrics(scenario, settings, &setup, &main, base.as_ref(), &mut m);
    Ok(JointResult {
        scenario: scenario.name().to_string(),
        description: scenario.description().to_string(),
        settings: settings.clone(),
        trace,
        metrics: m.0,
        steps,
        simulated_time,
    })
}

fn col<'a>(tr: &'a Trace, name: &str) -> &'a [f64] {
    tr.column(name).unwrap_or(&[])
}

fn position_step_metrics(
    m: &mut Metrics,
    s: &JointSettings,
    out: &SimOutput,
    prefix: &str,
    what: &str,
) {
    let tr = &out.trace;
    let t = col(tr, "t");
    let end = s.duration;
    let sm = metrics::step_metrics(t, col(tr, "theta"), s.t_step, end, s.theta_from, s.theta_to);
    m.step(prefix, &sm, "rad", what);
    let hold = end - 0.4 * (end - s.t_step);
    let ch = &out.chatter;
    let ct = col(ch, "t");
    m.add(
        &format!("{prefix}chatter_current_rms"),
        metrics::chatter_rms(ct, col(ch, "current"), hold, end),
        "A",
        &format!(
            "{what}: RMS of the high-passed (5 ms) current over the last 40 % of the step window"
        ),
    );
    m.add(
        &format!("{prefix}chatter_current_ref_rms"),
        metrics::chatter_rms(ct, col(ch, "current_ref"), hold, end),
        "A",
        &format!("{what}: RMS of the high-passed current reference over the same window"),
    );
    m.add(
        &format!("{prefix}chatter_current_rms_after_step"),
        metrics::chatter_rms(ct, col(ch, "current"), s.t_step, end),
        "A",
        &format!("{what}: RMS of the high-passed current from the step to the end"),
    );
    m.add(
        &format!("{prefix}theta_peak_to_peak_hold"),
        metrics::peak_to_peak(t, col(tr, "theta"), hold, end),
        "rad",
        &format!("{what}: peak-to-peak gearbox angle over the hold window (limit cycles)"),
    );
    m.add(
        &format!("{prefix}peak_current"),
        metrics::peak_abs(t, col(tr, "current"), 0.0, end),
        "A",
        "largest |current|",
    );
    m.add(
        &format!("{prefix}peak_voltage"),
        metrics::peak_abs(t, col(tr, "voltage"), 0.0, end),
        "V",
        "largest |voltage|",
    );
    m.add(
        &format!("{prefix}peak_speed"),
        metrics::peak_abs(t, col(tr, "omega"), 0.0, end),
        "rad/s",
        "largest |speed|",
    );
    m.add(
        &format!("{prefix}backlash_time"),
        Some(metrics::time_with_flag(t, col(tr, "alpha"), s.t_step, end)),
        "s",
        "time spent crossing the play (alpha = 1) after the step",
    );
}

fn scenario_metrics(
    scenario: JointScenario,
    s: &JointSettings,
    setup: &SimulationSetup,
    out: &SimOutput,
    base: Option<&SimOutput>,
    m: &mut Metrics,
) -> Trace {
    let tr = &out.trace;
    let t = col(tr, "t");
    let end = s.duration;
    let act = setup.actuator;
    match scenario {
        JointScenario::OpenLoop => {
            let half = s.voltage_period / 2.0;
            let omega = col(tr, "omega");
            let (mut pos, mut neg) = (vec![], vec![]);
            let mut k = 0;
            while (k as f64 + 1.0) * half <= end + 1e-9 {
                let a = k as f64 * half + 0.7 * half;
                let b = (k as f64 + 1.0) * half;
                if let Some(v) = metrics::mean_in(t, omega, a, b) {
                    if k % 2 == 0 {
                        pos.push(v)
                    } else {
                        neg.push(v)
                    }
                }
                k += 1;
            }
            let avg = |v: &[f64]| {
                if v.is_empty() {
                    None
                } else {
                    Some(v.iter().sum::<f64>() / v.len() as f64)
                }
            };
            m.add(
                "steady_speed_positive",
                avg(&pos),
                "rad/s",
                "mean speed over the last 30 % of the +U half periods",
            );
            m.add(
                "steady_speed_negative",
                avg(&neg),
                "rad/s",
                "mean speed over the last 30 % of the -U half periods",
            );
            m.add(
                "no_load_speed",
                Some(act.no_load_speed(s.voltage_amp)),
                "rad/s",
                "U/(Kv N), the speed without any load",
            );
            m.add(
                "peak_speed",
                metrics::peak_abs(t, omega, 0.0, end),
                "rad/s",
                "largest |speed| (crossing the play unloaded)",
            );
            m.add(
                "peak_current",
                metrics::peak_abs(t, col(tr, "current"), 0.0, end),
                "A",
                "largest |current|",
            );
            let n_rev = (end / half).floor().max(1.0);
            m.add(
                "backlash_time_per_half_period",
                Some(metrics::time_with_flag(t, col(tr, "alpha"), 0.0, end) / n_rev),
                "s",
                "mean time with alpha = 1 per half period",
            );
            tr.select(&[
                "t",
                "voltage",
                "current",
                "omega",
                "theta",
                "theta_joint",
                "alpha",
            ])
        }
        JointScenario::Speed => {
            let half = s.omega_period / 2.0;
            let omega = col(tr, "omega");
            let mut rise = vec![];
            let mut settle = vec![];
            let mut over = vec![];
            let mut sse = vec![];
            let mut never = 0.0;
            let mut k = 0;
            let mut prev = 0.0;
            while (k as f64) * half < end - 1e-9 {
                let a = k as f64 * half;
                let b = ((k as f64 + 1.0) * half).min(end);
                let target = if k % 2 == 0 {
                    s.omega_amp
                } else {
                    -s.omega_amp
                };
                let sm = metrics::step_metrics(t, omega, a, b - 1e-9, prev, target);
                if let Some(r) = sm.rise_time {
                    rise.push(r)
                }
                match sm.settling_time_5pct {
                    Some(v) => settle.push(v),
                    None => never += 1.0,
                }
                if let Some(o) = sm.overshoot_pct {
                    over.push(o)
                }
                if let Some(e) = sm.steady_state_error {
                    sse.push(e.abs())
                }
                prev = target;
                k += 1;
            }
            let avg = |v: &[f64]| {
                if v.is_empty() {
                    None
                } else {
                    Some(v.iter().sum::<f64>() / v.len() as f64)
                }
            };
            m.add(
                "rise_time",
                avg(&rise),
                "s",
                "mean 10-90 % rise time of the speed over the half periods",
            );
            m.add(
                "settling_time_5pct",
                avg(&settle),
                "s",
                "mean time to stay in the 5 % band (half periods that settle)",
            );
            m.add(
                "half_periods_not_settled",
                Some(never),
                "",
                "half periods that never enter their 5 % band for good",
            );
            m.add("overshoot", avg(&over), "%", "mean speed overshoot");
            m.add(
                "steady_state_error",
                avg(&sse),
                "rad/s",
                "mean |w* - w| over the last 10 % of each half period",
            );
            let ch = &out.chatter;
            m.add(
                "chatter_current_rms",
                metrics::chatter_rms(col(ch, "t"), col(ch, "current"), 0.0, end),
                "A",
                "RMS of the high-passed (5 ms) current",
            );
            m.add(
                "chatter_voltage_rms",
                metrics::chatter_rms(col(ch, "t"), col(ch, "voltage"), 0.0, end),
                "V",
                "RMS of the high-passed voltage",
            );
            m.add(
                "peak_current",
                metrics::peak_abs(t, col(tr, "current"), 0.0, end),
                "A",
                "largest |current|",
            );
            m.add(
                "peak_voltage",
                metrics::peak_abs(t, col(tr, "voltage"), 0.0, end),
                "V",
                "largest |voltage|",
            );
            tr.select(&[
                "t",
                "omega_ref",
                "omega",
                "current_ref",
                "current",
                "voltage",
                "theta",
                "alpha",
            ])
        }
        JointScenario::Position => {
            position_step_metrics(m, s, out, "", "position step");
            tr.select(POSITION_COLUMNS)
        }
        JointScenario::Disturbance => {
            let amp = s.disturbance_factor * s.peak_friction();
            m.add(
                "peak_friction",
                Some(s.peak_friction()),
                "N m",
                "largest load-side friction over the step range",
            );
            m.add(
                "disturbance_torque",
                Some(amp),
                "N m",
                "load torque amplitude",
            );
            m.add(
                "stall_torque",
                Some(act.n_eta() * act.motor.torque_constant * s.u_max / act.motor.resistance),
                "N m",
                "N eta Kt u_max / Ra",
            );
            let sm = metrics::step_metrics(
                t,
                col(tr, "theta"),
                s.t_step,
                s.dist_t_on,
                s.theta_from,
                s.theta_to,
            );
            m.step("", &sm, "rad", "step before the disturbance");
            let err: Vec<f64> = col(tr, "theta")
                .iter()
                .zip(col(tr, "theta_ref"))
                .map(|(y, r)| r - y)
                .collect();
            let tail = (s.dist_t_off + s.dist_ramp + 0.3).min(end);
            m.add(
                "max_deviation_disturbed",
                metrics::peak_abs(t, &err, s.dist_t_on, tail),
                "rad",
                "largest |th* - th| from the load onset to 0.3 s after its removal",
            );
            m.add(
                "mean_error_under_load",
                metrics::mean_in(t, &err, s.dist_t_on + s.dist_ramp + 0.3, s.dist_t_off),
                "rad",
                "mean th* - th while the load is held (after 0.3 s)",
            );
            m.add(
                "final_error",
                metrics::mean_in(t, &err, end - 0.2, end),
                "rad",
                "mean th* - th over the last 0.2 s",
            );
            m.add(
                "peak_current",
                metrics::peak_abs(t, col(tr, "current"), 0.0, end),
                "A",
                "largest |current|",
            );
            m.add(
                "peak_voltage",
                metrics::peak_abs(t, col(tr, "voltage"), 0.0, end),
                "V",
                "largest |voltage|",
            );
            tr.select(POSITION_COLUMNS)
        }
        JointScenario::Sine => {
            let th = col(tr, "theta");
            let r = col(tr, "theta_ref");
            let a = 1.0f64.min(end / 2.0);
            m.add(
                "rms_error",
                metrics::rms_error(t, th, r, a, end),
                "rad",
                "RMS of th* - th after 1 s",
            );
            let err: Vec<f64> = th.iter().zip(r).map(|(y, r)| r - y).collect();
            m.add(
                "max_error",
                metrics::peak_abs(t, &err, a, end),
                "rad",
                "largest |th* - th| after 1 s",
            );
            m.add(
                "lag",
                metrics::lag(t, th, r, a, end, 0.5),
                "s",
                "time shift of the reference that best matches the response",
            );
            m.add(
                "peak_voltage",
                metrics::peak_abs(t, col(tr, "voltage"), 0.0, end),
                "V",
                "largest |voltage|",
            );
            m.add(
                "peak_current",
                metrics::peak_abs(t, col(tr, "current"), 0.0, end),
                "A",
                "largest |current|",
            );
            let ch = &out.chatter;
            m.add(
                "chatter_current_rms",
                metrics::chatter_rms(col(ch, "t"), col(ch, "current"), a, end),
                "A",
                "RMS of the high-passed current after 1 s",
            );
            tr.select(POSITION_COLUMNS)
        }
        JointScenario::Sampled | JointScenario::Delay => {
            position_step_metrics(m, s, out, "", "this configuration");
            if let Some(b) = base {
                let what = if scenario == JointScenario::Sampled {
                    "continuous baseline"
                } else {
                    "baseline without delay"
                };
                position_step_metrics(m, s, b, "baseline_", what);
            }
            tr.select(POSITION_COLUMNS)
        }
        JointScenario::Pwm => {
            let (sw, avg) = match (setup.pwm.mode, base) {
                (PwmMode::Switched, Some(b)) => (out, b),
                (_, Some(b)) => (b, out),
                _ => (out, out),
            };
            position_step_metrics(m, s, sw, "switched_", "switched PWM");
            position_step_metrics(m, s, avg, "averaged_", "averaged PWM");
            let st = col(&sw.trace, "t");
            let d_th: Vec<f64> = col(&sw.trace, "theta")
                .iter()
                .zip(col(&avg.trace, "theta"))
                .map(|(a, b)| a - b)
                .collect();
            let d_i: Vec<f64> = col(&sw.trace, "current")
                .iter()
                .zip(col(&avg.trace, "current"))
                .map(|(a, b)| a - b)
                .collect();
            m.add(
                "max_theta_difference",
                metrics::peak_abs(st, &d_th, 0.0, end),
                "rad",
                "largest |th_switched - th_averaged|",
            );
            m.add(
                "current_difference_rms",
                metrics::rms(st, &d_i, s.t_step, end),
                "A",
                "RMS of i_switched - i_averaged after the step (ripple and drift)",
            );
            let mut trace = sw.trace.select(POSITION_COLUMNS);
            trace.set_column("theta_averaged", col(&avg.trace, "theta").to_vec());
            trace.set_column("current_averaged", col(&avg.trace, "current").to_vec());
            trace
        }
        JointScenario::HybridForce => {
            let f = col(tr, "force");
            let fr = col(tr, "force_ref");
            match s.force_wave {
                Wave::Square => {
                    let t1 = s.force_t_switch.min(end);
                    let sm = metrics::step_metrics(t, f, s.force_t_on, t1, 0.0, s.force_high);
                    m.step("high_", &sm, "N", "force step 0 -> high");
                    let sm = metrics::step_metrics(t, f, t1, end, s.force_high, s.force_low);
                    m.step("low_", &sm, "N", "force step high -> low");
                    let err: Vec<f64> = f.iter().zip(fr).map(|(y, r)| (r - y).abs()).collect();
                    m.add(
                        "high_mean_abs_error",
                        metrics::mean_in(t, &err, t1 - 2.0, t1),
                        "N",
                        "mean |F* - F| over the last 2 s at the high level",
                    );
                    m.add(
                        "low_mean_abs_error",
                        metrics::mean_in(t, &err, end - 2.0, end),
                        "N",
                        "mean |F* - F| over the last 2 s at the low level",
                    );
                }
                Wave::Sine => {
                    let a = (s.force_t_on + 2.0).min(end);
                    m.add(
                        "rms_error",
                        metrics::rms_error(t, f, fr, a, end),
                        "N",
                        "RMS of F* - F from 2 s after the start",
                    );
                    let err: Vec<f64> = f.iter().zip(fr).map(|(y, r)| r - y).collect();
                    m.add(
                        "max_error",
                        metrics::peak_abs(t, &err, a, end),
                        "N",
                        "largest |F* - F| from 2 s after the start",
                    );
                    m.add(
                        "lag",
                        metrics::lag(t, f, fr, a, end, 2.0),
                        "s",
                        "time shift of the reference that best matches the force",
                    );
                }
            }
            m.add(
                "peak_force",
                metrics::peak_abs(t, f, 0.0, end),
                "N",
                "largest fingertip force",
            );
            let off: Vec<f64> = col(tr, "theta_ref")
                .iter()
                .map(|r| r - s.wall_angle)
                .collect();
            m.add(
                "peak_reference_offset",
                metrics::peak_abs(t, &off, 0.0, end),
                "rad",
                "largest position-reference offset from the force PID",
            );
            m.add(
                "peak_current",
                metrics::peak_abs(t, col(tr, "current"), 0.0, end),
                "A",
                "largest |current|",
            );
            tr.select(&[
                "t",
                "force_ref",
                "force",
                "theta_ref",
                "theta",
                "theta_joint",
                "current_ref",
                "current",
                "voltage",
                "alpha",
            ])
        }
        JointScenario::HybridTorque => {
            let i = col(tr, "current");
            let ir = col(tr, "current_ref");
            let k = act.n_eta() * act.motor.torque_constant;
            m.add(
                "amps_per_newton_metre",
                Some(1.0 / k),
                "A/(N m)",
                "1/(N eta Kt): current per joint torque",
            );
            match s.torque_wave {
                Wave::Square => {
                    let sm = metrics::step_metrics(
                        t,
                        i,
                        s.torque_t_on,
                        (s.torque_t_on + s.torque_half_period).min(end),
                        0.0,
                        s.torque_high / k,
                    );
                    m.step("first_", &sm, "A", "current for the first torque level");
                    let err: Vec<f64> = i.iter().zip(ir).map(|(y, r)| r - y).collect();
                    let mut levels = vec![];
                    let mut a = s.torque_t_on;
                    while a + s.torque_half_period <= end + 1e-9 {
                        let b = a + s.torque_half_period;
                        if let Some(e) = metrics::mean_in(t, &err, b - 1.0, b) {
                            levels.push(e.abs());
                        }
                        a = b;
                    }
                    let avg = if levels.is_empty() {
                        None
                    } else {
                        Some(levels.iter().sum::<f64>() / levels.len() as f64)
                    };
                    m.add(
                        "mean_level_current_error",
                        avg,
                        "A",
                        "mean over the levels of |mean(i* - i)| over each level's last 1 s",
                    );
                    m.add(
                        "mean_level_torque_error",
                        avg.map(|e| e * k),
                        "N m",
                        "the same as a joint torque",
                    );
                }
                Wave::Sine => {
                    let a = (s.torque_t_on + 1.0).min(end);
                    m.add(
                        "rms_current_error",
                        metrics::rms_error(t, i, ir, a, end),
                        "A",
                        "RMS of i* - i from 1 s after the start",
                    );
                    m.add(
                        "lag",
                        metrics::lag(t, i, ir, a, end, 1.0),
                        "s",
                        "time shift of the reference that best matches the current",
                    );
                }
            }
            m.add(
                "rms_current_error_all",
                metrics::rms_error(t, i, ir, s.torque_t_on, end),
                "A",
                "RMS of i* - i after the start",
            );
            m.add(
                "peak_force",
                metrics::peak_abs(t, col(tr, "force"), 0.0, end),
                "N",
                "largest fingertip force",
            );
            m.add(
                "mean_force",
                metrics::mean_in(t, col(tr, "force"), s.torque_t_on + 1.0, end),
                "N",
                "mean fingertip force after the start + 1 s",
            );
            let off: Vec<f64> = col(tr, "theta_ref")
                .iter()
                .map(|r| r - s.wall_angle)
                .collect();
            m.add(
                "peak_reference_offset",
                metrics::peak_abs(t, &off, 0.0, end),
                "rad",
                "largest position-reference offset from the torque PI",
            );
            m.add(
                "peak_voltage",
                metrics::peak_abs(t, col(tr, "voltage"), 0.0, end),
                "V",
                "largest |voltage|",
            );
            tr.select(&[
                "t",
                "current_ref",
                "current",
                "voltage",
                "theta_ref",
                "theta",
                "theta_joint",
                "force",
                "alpha",
            ])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_round_trips_its_default() {
        let s = JointSettings::default();
        let json = serde_json::to_value(&s).unwrap();
        let obj = json.as_object().unwrap();
        assert_eq!(obj.len(), KEYS.len(), "KEYS and the struct fields differ");
        for (k, _) in KEYS {
            let v = &obj[*k];
            let text = match v {
                serde_json::Value::String(x) => x.clone(),
                other => other.to_string(),
            };
            let mut t = JointSettings::default();
            t.set(k, &text).unwrap_or_else(|e| panic!("{k}: {e}"));
            assert_eq!(t, s, "{k}");
        }
    }

    #[test]
    fn errors_name_the_key() {
        let mut s = JointSettings::default();
        match s.set("nope", "1") {
            Err(JointError::UnknownKey { key, .. }) => assert_eq!(key, "nope"),
            other => panic!("{other:?}"),
        }
        match s.set("la", "-1") {
            Err(JointError::OutOfRange { key, .. }) => assert_eq!(key, "la"),
            other => panic!("{other:?}"),
        }
        match s.set("law", "cos") {
            Err(JointError::BadValue { key, .. }) => assert_eq!(key, "law"),
            other => panic!("{other:?}"),
        }
    }
}
