//! H-bridge PWM converter between the controller and the motor (thesis Eq. 4.49, 4.51).
//!
//! The controller's voltage `u` in `[-U0, U0]` becomes the duty `(u + U0) / (2 U0)` (Eq. 4.51)
//! of a bipolar switching bridge at `f_PWM` (40 kHz, U0 = 10 V): the motor sees `+U0` for
//! `duty T` and `-U0` for the rest of each period `T`. dexhand uses centre-aligned
//! (symmetric) PWM, the `+U0` pulse centred in the period, and latches the duty at the
//! period start, as a PWM peripheral does. The period start is then the middle of the `-U0`
//! phase, where the current ripple crosses its mean, which is where motor drivers sample the
//! current. (Latching at the ripple valley, as edge-aligned PWM would, biases the measured
//! current by half the ripple; the current SMC's `Ra i` term turns that bias into a
//! runaway.) [`PwmMode::Averaged`] applies `u` itself (the period average, the default);
//! [`PwmMode::Switched`] applies the exact mean of the switched waveform over each
//! integration step, so the step must be much shorter than the period to resolve the ripple.

use super::ActuatorError;
use crate::error::{check_range, Range};
use serde::Serialize;

/// Averaged or switched bridge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PwmMode {
    /// The motor sees the commanded voltage (period average).
    Averaged,
    /// The motor sees the switched `+-U0` waveform.
    Switched,
}

/// PWM parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pwm {
    /// Supply voltage `U0`, V. Default 10. Range (0, 1000].
    pub supply: f64,
    /// Switching frequency, Hz. Default 40e3. Range [1, 1e7].
    pub frequency: f64,
    /// Averaged (default) or switched.
    pub mode: PwmMode,
}

impl Default for Pwm {
    fn default() -> Self {
        Self {
            supply: 10.0,
            frequency: 40e3,
            mode: PwmMode::Averaged,
        }
    }
}

/// Mutable state of the switched bridge.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PwmState {
    /// Start time of the current period, s.
    pub period_start: f64,
    /// Duty latched for the current period, in [0, 1].
    pub duty: f64,
    /// Whether a duty has been latched yet.
    pub started: bool,
}

impl Pwm {
    /// Checks the supply and frequency.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range(
            "pwm_supply",
            self.supply,
            Range::open_low(0.0, 1000.0).unit("V"),
        )?;
        check_range(
            "pwm_freq",
            self.frequency,
            Range::closed(1.0, 1e7).unit("Hz"),
        )?;
        Ok(())
    }

    /// Duty cycle `(u + U0) / (2 U0)` of Eq. 4.51, with `u` clamped to `[-U0, U0]`.
    pub fn duty(&self, u: f64) -> f64 {
        let u = u.clamp(-self.supply, self.supply);
        (u + self.supply) / (2.0 * self.supply)
    }

    /// Mean motor voltage over the step `[t, t + h]` for the commanded voltage `u`, V.
    pub fn output(&self, state: &mut PwmState, t: f64, h: f64, u: f64) -> f64 {
        let u = u.clamp(-self.supply, self.supply);
        if self.mode == PwmMode::Averaged || h <= 0.0 {
            return u;
        }
        let period = 1.0 / self.frequency;
        if !state.started {
            state.started = true;
            state.period_start = t;
            state.duty = self.duty(u);
        }
        // latch a new duty at each period start reached by this step's start
        while t >= state.period_start + period - 1e-15 {
            state.period_start += period;
            state.duty = self.duty(u);
        }
        // high time of the waveform inside [t, t + h]; later periods reuse the latest duty
        let end = t + h;
        let mut high = 0.0;
        let mut start = state.period_start;
        while start < end {
            let on = start + 0.5 * (1.0 - state.duty) * period;
            let off = on + state.duty * period;
            high += (off.min(end) - on.max(t)).max(0.0);
            start += period;
        }
        self.supply * (2.0 * high / h - 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duty_matches_eq_4_51() {
        let p = Pwm::default();
        assert_eq!(p.duty(-10.0), 0.0);
        assert_eq!(p.duty(0.0), 0.5);
        assert_eq!(p.duty(10.0), 1.0);
        assert_eq!(p.duty(50.0), 1.0);
    }

    #[test]
    fn switched_mean_over_a_period_is_the_command() {
        let p = Pwm {
            mode: PwmMode::Switched,
            ..Pwm::default()
        };
        let mut s = PwmState::default();
        let h = 1e-6;
        let mut sum = 0.0;
        for k in 0..25 {
            let v = p.output(&mut s, k as f64 * h, h, 3.0);
            assert!(v.abs() <= 10.0 + 1e-12);
            sum += v * h;
        }
        assert!((sum / 25e-6 - 3.0).abs() < 1e-9);
    }
}
