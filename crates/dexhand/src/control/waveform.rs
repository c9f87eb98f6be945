//! Reference signals of the scenarios (steps, squares, sines, piecewise constants).

use serde::Serialize;

/// A reference signal of time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Waveform {
    /// A constant.
    Constant(f64),
    /// `before` until `at`, then `after`.
    Step {
        /// Value before the step.
        before: f64,
        /// Value from the step on.
        after: f64,
        /// Step time, s.
        at: f64,
    },
    /// Piecewise constant: `initial`, then value `v_k` from time `t_k` on (sorted by time).
    Piecewise {
        /// Value before the first breakpoint.
        initial: f64,
        /// `(t_k, v_k)` breakpoints.
        points: Vec<(f64, f64)>,
    },
    /// `before` until `start`, then `high` for half a period, `low` for the other half.
    Square {
        /// Value before `start`.
        before: f64,
        /// Start time, s.
        start: f64,
        /// First-half value.
        high: f64,
        /// Second-half value.
        low: f64,
        /// Period, s (> 0).
        period: f64,
    },
    /// `before` until `start`, then `offset + amplitude sin(2 pi f t)` (absolute time).
    Sine {
        /// Value before `start`.
        before: f64,
        /// Start time, s.
        start: f64,
        /// Offset.
        offset: f64,
        /// Amplitude.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
    },
}

impl Waveform {
    /// Value at `t`.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Waveform::Constant(v) => *v,
            Waveform::Step { before, after, at } => {
                if t < *at {
                    *before
                } else {
                    *after
                }
            }
            Waveform::Piecewise { initial, points } => points
                .iter()
                .take_while(|(tk, _)| t >= *tk)
                .last()
                .map_or(*initial, |(_, v)| *v),
            Waveform::Square {
                before,
                start,
                high,
                low,
                period,
            } => {
                if t < *start {
                    *before
                } else if ((t - start) / period).fract() < 0.5 {
                    *high
                } else {
                    *low
                }
            }
            Waveform::Sine {
                before,
                start,
                offset,
                amplitude,
                frequency,
            } => {
                if t < *start {
                    *before
                } else {
                    offset + amplitude * (std::f64::consts::TAU * frequency * t).sin()
                }
            }
        }
    }

    /// First time derivative at `t` (0 for the piecewise-constant shapes).
    #[inline]
    pub fn derivative(&self, t: f64) -> f64 {
        self.running_sine(t)
            .map_or(0.0, |(amplitude, w)| amplitude * w * (w * t).cos())
    }

    /// Second time derivative at `t` (0 for the piecewise-constant shapes).
    #[inline]
    pub fn second_derivative(&self, t: f64) -> f64 {
        self.running_sine(t)
            .map_or(0.0, |(amplitude, w)| -amplitude * w * w * (w * t).sin())
    }

    /// The amplitude and angular frequency (rad/s) of a sine that has started by `t`; `None`
    /// for the other shapes and before the start, where the derivatives are 0.
    #[inline]
    fn running_sine(&self, t: f64) -> Option<(f64, f64)> {
        match self {
            Waveform::Sine {
                start,
                amplitude,
                frequency,
                ..
            } if t >= *start => Some((*amplitude, std::f64::consts::TAU * frequency)),
            _ => None,
        }
    }

    /// Times at which the value jumps, inside `[0, end]` (for metrics).
    pub fn jumps(&self, end: f64) -> Vec<f64> {
        match self {
            Waveform::Constant(_) | Waveform::Sine { .. } => vec![],
            Waveform::Step { at, .. } => vec![*at],
            Waveform::Piecewise { points, .. } => points.iter().map(|p| p.0).collect(),
            Waveform::Square { start, period, .. } => {
                let mut v = vec![];
                let mut t = *start;
                while t < end {
                    v.push(t);
                    t += period / 2.0;
                }
                v
            }
        }
    }
}
