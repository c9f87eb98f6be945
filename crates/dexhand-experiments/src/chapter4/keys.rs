//! The settings' keys: name, meaning and range of every field of [`JointSettings`], in one
//! table ([`SETTING_KEYS`]) from which [`KEYS`] (what `dexhand control keys` and Python list)
//! and the range checks of [`JointSettings::validate`] and [`JointSettings::set`] derive.
//!
//! [`JointSettings`]: super::JointSettings
//! [`JointSettings::validate`]: super::JointSettings::validate
//! [`JointSettings::set`]: super::JointSettings::set

use super::{JointError, Wave};
use dexhand::actuation::PwmMode;
use dexhand::control::{DelayModel, SwitchLaw};
use serde::de::Error as _;
use serde::{Deserialize, Deserializer};

/// The values a setting may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// A finite number in `[lo, hi]`.
    Closed(f64, f64),
    /// A finite number in `(lo, hi]`.
    Above(f64, f64),
    /// One of the `|`-separated spellings, case-insensitive (`tanh|sign`).
    Choice(&'static str),
}

impl Range {
    /// `value` if it is in the range (a number range), else the error naming `key`.
    pub fn check(self, key: &str, value: f64) -> Result<f64, JointError> {
        let (lo, hi, open) = match self {
            Range::Closed(lo, hi) => (lo, hi, false),
            Range::Above(lo, hi) => (lo, hi, true),
            Range::Choice(_) => return Ok(value),
        };
        let low_ok = if open { value > lo } else { value >= lo };
        if value.is_finite() && low_ok && value <= hi {
            Ok(value)
        } else {
            Err(JointError::OutOfRange {
                key: key.to_string(),
                value,
                expected: format!("{}{lo}, {hi}]", if open { "(" } else { "[" }),
            })
        }
    }

    /// What a value must look like: `a number` or the choices.
    pub fn expected(self) -> String {
        match self {
            Range::Choice(names) => names.to_string(),
            _ => "a number".to_string(),
        }
    }
}

/// One setting: its key (the field's name), meaning with unit and range, and range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettingKey {
    /// The key (`KEY=VALUE`, a TOML key, a serialized field name).
    pub key: &'static str,
    /// Meaning, unit and range, as `dexhand control keys` prints it.
    pub meaning: &'static str,
    /// The values it may take.
    pub range: Range,
}

impl SettingKey {
    /// The setting named `key`.
    pub fn find(key: &str) -> Option<&'static SettingKey> {
        SETTING_KEYS.iter().find(|k| k.key == key)
    }
}

const fn closed(key: &'static str, meaning: &'static str, lo: f64, hi: f64) -> SettingKey {
    SettingKey {
        key,
        meaning,
        range: Range::Closed(lo, hi),
    }
}

const fn above(key: &'static str, meaning: &'static str, lo: f64, hi: f64) -> SettingKey {
    SettingKey {
        key,
        meaning,
        range: Range::Above(lo, hi),
    }
}

const fn choice<T: Choice>(key: &'static str, meaning: &'static str) -> SettingKey {
    SettingKey {
        key,
        meaning,
        range: Range::Choice(T::NAMES),
    }
}

/// Every setting of [`JointSettings`](super::JointSettings), in field order. A sample period
/// of 0 means continuous; one shorter than `dt` (and `record_dt < dt`) is refused by the
/// simulation setup, not here.
#[rustfmt::skip]
pub const SETTING_KEYS: &[SettingKey] = &[
    closed("dt", "integration step, s, [1e-8, 1e-3]", 1e-8, 1e-3),
    closed("record_dt", "recording period, s, [dt, 10]", 1e-8, 10.0),
    above("duration", "simulated time, s, (0, 1e4]", 0.0, 1e4),
    closed("theta0", "initial gearbox angle, rad, [-10, 10]", -10.0, 10.0),
    above("ra", "armature resistance, ohm, (0, 1e4]", 0.0, 1e4),
    above("la", "armature inductance, H, (0, 10]", 0.0, 10.0),
    above("kv", "speed constant, V s/rad, (0, 10]", 0.0, 10.0),
    above("kt", "torque constant, N m/A, (0, 10]", 0.0, 10.0),
    above("jm", "rotor inertia, kg m^2, (0, 1]", 0.0, 1.0),
    closed("ratio", "gear ratio, [1, 1e4]", 1.0, 1e4),
    above("eta", "gearbox efficiency, (0, 1]", 0.0, 1.0),
    closed("jg", "gearbox inertia, kg m^2, [0, 1]", 0.0, 1.0),
    closed("backlash", "backlash half-width, rad, [0, 0.5]", 0.0, 0.5),
    closed("friction_scale", "friction multiplier, [0, 100]", 0.0, 100.0),
    above("u_max", "voltage saturation and PWM supply, V, (0, 1000]", 0.0, 1000.0),
    closed("xi", "current SMC switching gain, A/s, [0, 1e6]", 0.0, 1e6),
    closed("gamma", "current SMC proportional gain, 1/s, [0, 1e6]", 0.0, 1e6),
    above("lambda", "position SMC slope, 1/s, (0, 1e5]", 0.0, 1e5),
    closed("c", "SMC gain on |s|, 1/s, [0, 1e7]", 0.0, 1e7),
    choice::<SwitchLaw>("law", "switching function, tanh|sign"),
    choice::<bool>("feedforward", "position feed-forward w* = dth*/dt, true|false"),
    closed("voltage_amp", "open-loop voltage amplitude, V, [0, 1000]", 0.0, 1000.0),
    above("voltage_period", "open-loop voltage period, s, (0, 1e4]", 0.0, 1e4),
    closed("omega_amp", "speed square amplitude, rad/s, [0, 1e3]", 0.0, 1e3),
    above("omega_period", "speed square period, s, (0, 1e4]", 0.0, 1e4),
    closed("theta_from", "position step start, rad, [-10, 10]", -10.0, 10.0),
    closed("theta_to", "position step end, rad, [-10, 10]", -10.0, 10.0),
    closed("t_step", "position step time, s, [0, 1e4]", 0.0, 1e4),
    closed("sine_offset", "sine reference offset, rad, [-10, 10]", -10.0, 10.0),
    closed("sine_amp", "sine reference amplitude, rad, [0, 10]", 0.0, 10.0),
    closed("sine_freq", "sine reference frequency, Hz, [0, 1e3]", 0.0, 1e3),
    closed("disturbance_factor", "load torque / peak friction, [-100, 100]", -100.0, 100.0),
    closed("dist_t_on", "disturbance ramp-in start, s, [0, 1e4]", 0.0, 1e4),
    closed("dist_ramp", "disturbance ramp duration, s, [0, 1e3]", 0.0, 1e3),
    closed("dist_t_off", "disturbance ramp-out start, s, [0, 1e4]", 0.0, 1e4),
    closed("sample_outer", "ZOH period of the position/speed loop, s, 0 or [dt, 1e3]", 0.0, 1e3),
    closed("sample_inner", "ZOH period of the current loop, s, 0 or [dt, 1e3]", 0.0, 1e3),
    closed("sample_hybrid", "ZOH period of the force/torque loop, s, 0 or [dt, 1e3]", 0.0, 1e3),
    closed("delay", "feedback delay, s, [0, 100]", 0.0, 100.0),
    choice::<DelayModel>("delay_model", "delay model, none|exact|pade"),
    choice::<PwmMode>("pwm", "PWM bridge, averaged|switched"),
    closed("pwm_freq", "PWM frequency, Hz, [1, 1e7]", 1.0, 1e7),
    closed("wall_angle", "wall joint angle, rad, [-3.2, 3.2]", -3.2, 3.2),
    closed("wall_k", "wall stiffness, N/m, [0, 1e7]", 0.0, 1e7),
    closed("wall_d", "wall damping, N s/m, [0, 1e4]", 0.0, 1e4),
    above("lever", "FFJ3-to-fingertip lever, m, (0, 1]", 0.0, 1.0),
    closed("force_kp", "force PID Kp, deg/N, [0, 1e4]", 0.0, 1e4),
    closed("force_ki", "force PID Ki, deg/(N s), [0, 1e4]", 0.0, 1e4),
    closed("force_kd", "force PID Kd, deg s/N, [0, 1e4]", 0.0, 1e4),
    closed("force_filter", "force PID derivative filter, s, [0, 10]", 0.0, 10.0),
    above("force_limit_deg", "force PID output limit, deg, (0, 180]", 0.0, 180.0),
    choice::<Wave>("force_wave", "force reference shape, square|sine"),
    closed("force_high", "force square first level, N, [0, 100]", 0.0, 100.0),
    closed("force_low", "force square second level, N, [0, 100]", 0.0, 100.0),
    closed("force_t_on", "force reference start, s, [0, 1e4]", 0.0, 1e4),
    closed("force_t_switch", "force square switch time, s, [0, 1e4]", 0.0, 1e4),
    closed("force_sine_offset", "force sine offset, N, [0, 100]", 0.0, 100.0),
    closed("force_sine_amp", "force sine amplitude, N, [0, 100]", 0.0, 100.0),
    closed("force_sine_freq", "force sine frequency, Hz, [0, 1e3]", 0.0, 1e3),
    closed("torque_kp", "torque PI Kp, deg/A, [0, 1e5]", 0.0, 1e5),
    closed("torque_ki", "torque PI Ki, deg/(A s), [0, 1e5]", 0.0, 1e5),
    above("torque_limit_deg", "torque PI clamp, deg, (0, 180]", 0.0, 180.0),
    choice::<Wave>("torque_wave", "torque reference shape, square|sine"),
    closed("torque_high", "torque square first level, N m, [-10, 10]", -10.0, 10.0),
    closed("torque_low", "torque square second level, N m, [-10, 10]", -10.0, 10.0),
    above("torque_half_period", "torque square level duration, s, (0, 1e4]", 0.0, 1e4),
    closed("torque_t_on", "torque reference start, s, [0, 1e4]", 0.0, 1e4),
    closed("torque_sine_offset", "torque sine offset, N m, [-10, 10]", -10.0, 10.0),
    closed("torque_sine_amp", "torque sine amplitude, N m, [0, 10]", 0.0, 10.0),
    closed("torque_sine_freq", "torque sine frequency, Hz, [0, 1e3]", 0.0, 1e3),
];

const KEY_COUNT: usize = SETTING_KEYS.len();

const fn key_pairs() -> [(&'static str, &'static str); KEY_COUNT] {
    let mut out = [("", ""); KEY_COUNT];
    let mut i = 0;
    while i < KEY_COUNT {
        out[i] = (SETTING_KEYS[i].key, SETTING_KEYS[i].meaning);
        i += 1;
    }
    out
}

const KEY_PAIRS: [(&str, &str); KEY_COUNT] = key_pairs();

/// `(key, range and meaning)` of every setting accepted by
/// [`JointSettings::set`](super::JointSettings::set) (from [`SETTING_KEYS`]).
pub const KEYS: &[(&str, &str)] = &KEY_PAIRS;

/// A setting with a fixed set of spellings, read case-insensitively.
pub(crate) trait Choice: Copy + 'static {
    /// The spellings, `|`-separated, in the order of [`Choice::VALUES`].
    const NAMES: &'static str;
    /// The values.
    const VALUES: &'static [Self];
}

impl Choice for SwitchLaw {
    const NAMES: &'static str = "tanh|sign";
    const VALUES: &'static [Self] = &[SwitchLaw::Tanh, SwitchLaw::Sign];
}

impl Choice for bool {
    const NAMES: &'static str = "true|false";
    const VALUES: &'static [Self] = &[true, false];
}

impl Choice for DelayModel {
    const NAMES: &'static str = "none|exact|pade";
    const VALUES: &'static [Self] = &[DelayModel::None, DelayModel::Exact, DelayModel::Pade];
}

impl Choice for PwmMode {
    const NAMES: &'static str = "averaged|switched";
    const VALUES: &'static [Self] = &[PwmMode::Averaged, PwmMode::Switched];
}

impl Choice for Wave {
    const NAMES: &'static str = "square|sine";
    const VALUES: &'static [Self] = &[Wave::Square, Wave::Sine];
}

/// Reads a [`Choice`] from a string in any case (`tanh`, `Tanh`, `SIGN`) or, for a bool, a
/// TOML bool. The library's enums serialize as their variant names (`Tanh`), which this reads
/// back, so a settings struct round-trips.
pub(crate) fn deserialize_choice<'de, D, T>(deserializer: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Choice,
{
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Word {
        Bool(bool),
        Text(String),
    }
    let word = match Word::deserialize(deserializer)? {
        Word::Bool(b) => b.to_string(),
        Word::Text(t) => t,
    };
    T::NAMES
        .split('|')
        .zip(T::VALUES)
        .find(|(name, _)| name.eq_ignore_ascii_case(word.trim()))
        .map(|(_, v)| *v)
        .ok_or_else(|| D::Error::custom(format!("expected {}", T::NAMES)))
}
