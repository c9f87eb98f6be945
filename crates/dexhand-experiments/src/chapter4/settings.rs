//! [`JointSettings`]: every setting of every scenario as one typed serde struct, the
//! scenarios' defaults, and the two ways to change them: `KEY=VALUE` overrides
//! ([`JointSettings::set`]) and TOML files ([`JointSettings::load_file`]), both through the
//! generic mechanism of [`crate::settings`]. Ranges are [`SETTING_KEYS`], checked by
//! [`JointSettings::validate`].

use super::keys::{deserialize_choice, Range, SettingKey, SETTING_KEYS};
use super::{JointError, JointScenario};
use crate::settings::{self, SettingsError};
use dexhand::actuation::{Backlash, DcMotor, Gearbox, Pwm, PwmMode, Wall};
use dexhand::control::{
    CurrentSmcParams, DelayModel, ForcePidParams, PositionSmcParams, SwitchLaw, TorquePiParams,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

impl JointScenario {
    /// The scenario's simulated time, s.
    fn default_duration(self) -> f64 {
        match self {
            JointScenario::OpenLoop => 0.8,
            JointScenario::Speed => 1.0,
            JointScenario::Position => JointSettings::default().duration,
            JointScenario::Disturbance => 2.5,
            JointScenario::Sine | JointScenario::Sampled | JointScenario::Delay => 4.0,
            JointScenario::Pwm => 0.6,
            JointScenario::HybridForce => 14.0,
            JointScenario::HybridTorque => 8.3,
        }
    }

    /// The scenario's default settings: the [`JointSettings::default`] (those of `position`)
    /// with the scenario's simulated time and the settings it is about.
    pub fn default_settings(self) -> JointSettings {
        let mut s = JointSettings {
            duration: self.default_duration(),
            ..JointSettings::default()
        };
        match self {
            JointScenario::OpenLoop => s.theta0 = 0.6,
            JointScenario::Speed => s.theta0 = 0.15,
            JointScenario::Position => {}
            JointScenario::Disturbance => s.theta_to = 0.5,
            JointScenario::Sine => s.theta0 = 0.65,
            JointScenario::Sampled => s.sample_outer = 0.02,
            JointScenario::Delay => {
                s.delay = 0.4;
                s.delay_model = DelayModel::Exact;
            }
            JointScenario::Pwm => {
                s.dt = 1e-6;
                s.record_dt = 2e-5;
            }
            JointScenario::HybridForce | JointScenario::HybridTorque => s.theta0 = s.wall_angle,
        }
        s
    }
}

/// Square or sine reference shape of the hybrid scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Wave {
    /// Piecewise-constant levels.
    Square,
    /// Sine wave.
    Sine,
}

/// Every setting of every scenario (one flat struct; each scenario reads the keys it needs).
/// Units are SI (rad, s, V, A, N, N m) unless the name ends in `_deg`.
///
/// A field's name is its key (`KEY=VALUE`, TOML); [`SETTING_KEYS`] lists them in field order
/// with their ranges. The choices are read in any case (`law = "sign"`); the library's enums
/// serialize as their variant names (`"Tanh"`), as `summary.json` shows them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
    #[serde(deserialize_with = "deserialize_choice")]
    pub law: SwitchLaw,
    /// Position feed-forward `w* = dth*/dt`.
    #[serde(deserialize_with = "deserialize_choice")]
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
    #[serde(deserialize_with = "deserialize_choice")]
    pub delay_model: DelayModel,
    /// PWM bridge model.
    #[serde(deserialize_with = "deserialize_choice")]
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
    #[serde(deserialize_with = "deserialize_choice")]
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
    #[serde(deserialize_with = "deserialize_choice")]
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

impl JointSettings {
    /// Applies one override `KEY=VALUE` (see [`crate::settings::set`]). A number is read as
    /// Rust reads an `f64` (`1e-5`, `2.`, `.5`) and must be in the key's range; a choice is
    /// one of its spellings in any case. Errors name the key; on error `self` is unchanged.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), JointError> {
        let spec = SettingKey::find(key).ok_or_else(|| unknown_key(key))?;
        let text = match spec.range {
            Range::Choice(_) => value.trim().to_string(),
            range => {
                let v: f64 = value.trim().parse().map_err(|_| bad_value(key, value))?;
                // TOML's spelling of the same number (`1.0`, `1e-8`)
                format!("{:?}", range.check(key, v)?)
            }
        };
        *self = settings::set(self, key, &text).map_err(|e| match e {
            SettingsError::Value { .. } => bad_value(key, value),
            SettingsError::UnknownKey { .. } => unknown_key(key),
            other => JointError::File(other),
        })?;
        Ok(())
    }

    /// Applies `KEY=VALUE` overrides in order (see [`JointSettings::set`]).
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

    /// Applies the keys of the TOML file at `path` (see [`crate::settings::load_toml`]; keys
    /// not in the file keep their values), then checks every range.
    pub fn load_file(&mut self, path: &Path) -> Result<(), JointError> {
        let next = settings::load_toml(self, path).map_err(JointError::File)?;
        next.validate()?;
        *self = next;
        Ok(())
    }

    /// Checks every field against its range in [`SETTING_KEYS`]; the error names the first
    /// key out of range.
    pub fn validate(&self) -> Result<(), JointError> {
        let fields = match toml::Value::try_from(self) {
            Ok(toml::Value::Table(t)) => t,
            _ => toml::Table::new(),
        };
        for spec in SETTING_KEYS {
            if let Some(v) = fields.get(spec.key).and_then(toml::Value::as_float) {
                spec.range.check(spec.key, v)?;
            }
        }
        Ok(())
    }
}

fn unknown_key(key: &str) -> JointError {
    JointError::UnknownKey {
        key: key.to_string(),
        known: SETTING_KEYS
            .iter()
            .map(|k| k.key)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

fn bad_value(key: &str, value: &str) -> JointError {
    JointError::BadValue {
        key: key.to_string(),
        value: value.to_string(),
        expected: SettingKey::find(key).map_or_else(String::new, |k| k.range.expected()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chapter4::KEYS;

    fn fields() -> toml::Table {
        match toml::Value::try_from(JointSettings::default()).unwrap() {
            toml::Value::Table(t) => t,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn keys_name_exactly_the_serialized_fields() {
        let fields = fields();
        let mut names: Vec<&str> = KEYS.iter().map(|k| k.0).collect();
        assert_eq!(
            names.len(),
            fields.len(),
            "KEYS and the struct fields differ"
        );
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), KEYS.len(), "a key is listed twice");
        for spec in SETTING_KEYS {
            let v = fields
                .get(spec.key)
                .unwrap_or_else(|| panic!("`{}` is not a field", spec.key));
            match spec.range {
                Range::Choice(_) => assert!(v.is_str() || v.is_bool(), "{}: {v:?}", spec.key),
                _ => assert!(v.is_float(), "{}: {v:?}", spec.key),
            }
        }
        // the serialized order is the table's order
        let json = serde_json::to_string(&JointSettings::default()).unwrap();
        let at = |k: &str| json.find(&format!("\"{k}\":")).unwrap();
        assert!(KEYS.windows(2).all(|w| at(w[0].0) < at(w[1].0)));
    }

    /// The range a key's meaning ends with: `[lo, hi]`, `(lo, hi]`, or `0 or [dt, hi]` (a
    /// sample period: 0 or at least dt, which the setup checks). A bound `dt` stands for dt's
    /// own lower bound.
    fn documented_range(meaning: &str) -> Range {
        let at = meaning.rfind('[').max(meaning.rfind('(')).unwrap();
        let (before, text) = meaning.split_at(at);
        let (lo, hi) = text[1..]
            .strip_suffix(']')
            .unwrap()
            .split_once(", ")
            .unwrap();
        let bound = |b: &str| {
            if b == "dt" {
                1e-8
            } else {
                b.parse::<f64>().unwrap()
            }
        };
        if before.ends_with("0 or ") {
            Range::Closed(0.0, bound(hi))
        } else if text.starts_with('(') {
            Range::Above(bound(lo), bound(hi))
        } else {
            Range::Closed(bound(lo), bound(hi))
        }
    }

    #[test]
    fn documented_ranges_are_the_checked_ranges() {
        for spec in SETTING_KEYS {
            match spec.range {
                Range::Choice(names) => {
                    assert!(spec.meaning.ends_with(names), "{}", spec.key);
                    for name in names.split('|') {
                        let mut s = JointSettings::default();
                        s.set(spec.key, name).unwrap();
                        s.set(spec.key, &name.to_uppercase()).unwrap();
                    }
                }
                range => {
                    let documented = documented_range(spec.meaning);
                    assert_eq!(range, documented, "{}: {}", spec.key, spec.meaning);
                }
            }
        }
    }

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
            Err(JointError::UnknownKey { key, known }) => {
                assert_eq!(key, "nope");
                assert!(known.starts_with("dt, record_dt, duration"), "{known}");
            }
            other => panic!("{other:?}"),
        }
        match s.set("la", "-1") {
            Err(JointError::OutOfRange { key, .. }) => assert_eq!(key, "la"),
            other => panic!("{other:?}"),
        }
        match s.set("law", "cos") {
            Err(JointError::BadValue { key, expected, .. }) => {
                assert_eq!(key, "law");
                assert_eq!(expected, "tanh|sign");
            }
            other => panic!("{other:?}"),
        }
        match s.set("lambda", "fast") {
            Err(JointError::BadValue { key, expected, .. }) => {
                assert_eq!(key, "lambda");
                assert_eq!(expected, "a number");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(
            s,
            JointSettings::default(),
            "a failed override changes nothing"
        );
    }

    #[test]
    fn an_override_sets_its_field() {
        let mut s = JointSettings::default();
        s.apply_overrides(&[
            "lambda=8",
            "dt=1e-5",
            "record_dt=.002",
            "duration=2.",
            "law=Sign",
            "feedforward=TRUE",
            "delay_model=pade",
            "pwm=switched",
            "torque_wave=sine",
            "force_limit_deg=+45",
        ])
        .unwrap();
        let expected = JointSettings {
            lambda: 8.0,
            dt: 1e-5,
            record_dt: 0.002,
            duration: 2.0,
            law: SwitchLaw::Sign,
            feedforward: true,
            delay_model: DelayModel::Pade,
            pwm: PwmMode::Switched,
            torque_wave: Wave::Sine,
            force_limit_deg: 45.0,
            ..JointSettings::default()
        };
        assert_eq!(s, expected);
        // numbers are read as Rust reads an f64
        for bad in ["1_0", "0x10", "1e", "", "true", "\"8\""] {
            assert!(
                matches!(s.set("lambda", bad), Err(JointError::BadValue { .. })),
                "lambda={bad}"
            );
        }
        for out in ["inf", "NaN", "0", "1e6", "-1"] {
            assert!(
                matches!(s.set("lambda", out), Err(JointError::OutOfRange { .. })),
                "lambda={out}"
            );
        }
        assert!(matches!(
            s.apply_overrides(&["lambda"]),
            Err(JointError::Malformed { .. })
        ));
        assert_eq!(s, expected, "failed overrides change nothing");
    }

    #[test]
    fn a_settings_file_maps_onto_the_struct() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("joint.toml");
        std::fs::write(
            &path,
            "lambda = 8\nlaw = \"sign\"\nfeedforward = true\ndelay_model = \"pade\"\n",
        )
        .unwrap();
        let mut s = JointScenario::Delay.default_settings();
        s.load_file(&path).unwrap();
        assert_eq!(
            s,
            JointSettings {
                lambda: 8.0,
                law: SwitchLaw::Sign,
                feedforward: true,
                delay_model: DelayModel::Pade,
                ..JointScenario::Delay.default_settings()
            }
        );
        std::fs::write(&path, "lambda = 0.0\n").unwrap();
        match s.load_file(&path) {
            Err(JointError::OutOfRange { key, .. }) => assert_eq!(key, "lambda"),
            other => panic!("{other:?}"),
        }
        std::fs::write(&path, "lambda_typo = 1.0\n").unwrap();
        let e = s.load_file(&path).unwrap_err();
        assert!(
            matches!(&e, JointError::File(_)) && e.to_string().contains("lambda_typo"),
            "{e}"
        );
        std::fs::write(&path, "law = \"cubic\"\n").unwrap();
        let e = s.load_file(&path).unwrap_err();
        assert!(e.to_string().contains("tanh|sign"), "{e}");
        assert_eq!(s.lambda, 8.0, "a failed file changes nothing");
    }

    #[test]
    fn validate_names_a_field_out_of_range() {
        assert!(JointSettings::default().validate().is_ok());
        for sc in JointScenario::ALL {
            sc.default_settings().validate().unwrap();
        }
        let s = JointSettings {
            eta: 1.5,
            ..JointSettings::default()
        };
        match s.validate() {
            Err(JointError::OutOfRange { key, value, .. }) => {
                assert_eq!((key.as_str(), value), ("eta", 1.5))
            }
            other => panic!("{other:?}"),
        }
    }
}
