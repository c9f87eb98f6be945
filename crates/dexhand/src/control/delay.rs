//! Feedback delay of the position measurement (thesis sec. 4.4.3, Eq. 4.50).
//!
//! The joint angle reached the controller PC through TCP/IP with about 400 ms delay. dexhand
//! models it exactly, as a transport delay `e^{-tau s}` (a ring buffer of `round(tau/dt)`
//! samples, allocated once), or by the first-order Pade approximation of Eq. 4.50,
//! `(1 - tau/2 s) / (1 + tau/2 s)`, realised as `y = 2 z - x` with the low-pass state
//! `dz/dt = (2/tau)(x - z)` discretised exactly at the step.

use super::ControlError;
use crate::error::{check_range, OutOfRange, Range};
use serde::Serialize;

/// Delay model choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum DelayModel {
    /// No delay.
    None,
    /// Exact transport delay.
    Exact,
    /// First-order Pade approximation (Eq. 4.50).
    Pade,
}

/// Exact transport delay on a scalar signal.
#[derive(Debug, Clone, PartialEq)]
pub struct TransportDelay {
    buffer: Vec<f64>,
    index: usize,
}

impl TransportDelay {
    /// Delay of `round(tau / dt)` steps, initially filled with `initial`.
    pub fn new(tau: f64, dt: f64, initial: f64) -> Result<Self, ControlError> {
        check_range("delay", tau, Range::closed(0.0, 100.0))?;
        check_range("dt", dt, Range::open_low(0.0, 1.0))?;
        let n = (tau / dt).round();
        if n > 5e7 {
            let range = Range::closed(0.0, 5e7 * dt).unit("s (at most 5e7 steps of dt)");
            return Err(OutOfRange::new("delay", tau, range).into());
        }
        Ok(Self {
            buffer: vec![initial; n as usize],
            index: 0,
        })
    }

    /// Pushes the current sample and returns the one from `n` steps ago.
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        if self.buffer.is_empty() {
            return x;
        }
        let y = std::mem::replace(&mut self.buffer[self.index], x);
        self.index += 1;
        if self.index == self.buffer.len() {
            self.index = 0;
        }
        y
    }
}

/// First-order Pade delay (Eq. 4.50) on a scalar signal.
#[derive(Debug, Clone, PartialEq)]
pub struct PadeDelay {
    z: f64,
    k: f64,
}

impl PadeDelay {
    /// Pade model of the delay `tau` (s) at the step `dt`, at rest at `initial`.
    pub fn new(tau: f64, dt: f64, initial: f64) -> Result<Self, ControlError> {
        check_range("delay", tau, Range::closed(0.0, 100.0))?;
        check_range("dt", dt, Range::open_low(0.0, 1.0))?;
        let k = if tau > 0.0 {
            1.0 - (-2.0 * dt / tau).exp()
        } else {
            1.0
        };
        Ok(Self { z: initial, k })
    }

    /// Pushes the current sample and returns the delayed estimate.
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        let y = 2.0 * self.z - x;
        self.z += self.k * (x - self.z);
        y
    }
}

/// A delay line of one of the models.
#[derive(Debug, Clone, PartialEq)]
pub enum FeedbackDelay {
    /// Pass-through.
    None,
    /// Exact transport delay.
    Exact(TransportDelay),
    /// Pade approximation.
    Pade(PadeDelay),
}

impl FeedbackDelay {
    /// Builds the delay line for `model`, `tau` (s), step `dt` (s), initial value.
    pub fn new(model: DelayModel, tau: f64, dt: f64, initial: f64) -> Result<Self, ControlError> {
        Ok(match model {
            DelayModel::None => FeedbackDelay::None,
            _ if tau == 0.0 => FeedbackDelay::None,
            DelayModel::Exact => FeedbackDelay::Exact(TransportDelay::new(tau, dt, initial)?),
            DelayModel::Pade => FeedbackDelay::Pade(PadeDelay::new(tau, dt, initial)?),
        })
    }

    /// Pushes a sample, returns the delayed one.
    #[inline]
    pub fn push(&mut self, x: f64) -> f64 {
        match self {
            FeedbackDelay::None => x,
            FeedbackDelay::Exact(d) => d.push(x),
            FeedbackDelay::Pade(d) => d.push(x),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transport_delay_shifts_by_n_steps() {
        let mut d = TransportDelay::new(0.003, 0.001, 0.0).unwrap();
        let out: Vec<f64> = (1..=6).map(|k| d.push(k as f64)).collect();
        assert_eq!(out, vec![0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn pade_settles_to_the_input_and_starts_inverted() {
        let mut d = PadeDelay::new(0.4, 1e-3, 0.0).unwrap();
        let first = d.push(1.0);
        assert!((first + 1.0).abs() < 1e-12);
        let mut y = 0.0;
        for _ in 0..5000 {
            y = d.push(1.0);
        }
        assert!((y - 1.0).abs() < 1e-6);
    }
}
