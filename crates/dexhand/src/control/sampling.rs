//! Zero-order-hold controller sampling (the 20 ms sample time of the real-time set-up,
//! sec. 4.4.3).
//!
//! A sampler counts integration steps: with a period `T` and a step `dt` it fires every
//! `n = round(T / dt)` steps (at least 1), and the controller output is held in between.
//! A period of 0 means "every step" (the continuous-time controller, emulated at the step).

use super::ControlError;
use crate::error::{check_range, Range};

/// Step-counting ZOH sampler.
#[derive(Debug, Clone, PartialEq)]
pub struct ZohSampler {
    every: u64,
    count: u64,
    dt: f64,
}

impl ZohSampler {
    /// Sampler with `period` (s, 0 or in `[dt, 1e3]`) for the integration step `dt` (s, > 0).
    pub fn new(period: f64, dt: f64) -> Result<Self, ControlError> {
        check_range("dt", dt, Range::open_low(0.0, 1.0))?;
        if period != 0.0 {
            check_range(
                "sample period",
                period,
                Range::closed(dt * (1.0 - 1e-9), 1e3),
            )?;
        }
        let every = if period == 0.0 {
            1
        } else {
            ((period / dt).round() as u64).max(1)
        };
        Ok(Self {
            every,
            count: 0,
            dt,
        })
    }

    /// Call once per integration step: true when the controller must be evaluated.
    #[inline]
    pub fn due(&mut self) -> bool {
        let due = self.count == 0;
        self.count += 1;
        if self.count == self.every {
            self.count = 0;
        }
        due
    }

    /// Effective sampling period `n dt`, s.
    pub fn period(&self) -> f64 {
        self.every as f64 * self.dt
    }
}
