//! Wall-clock timing of the closed loop's stages ([`super::stages`]): which stages there are
//! and a cheap accumulating timer.

use serde::Serialize;
use std::time::Instant;

/// The timed stages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Stage {
    /// Fingertip targets and force references (the planner).
    Targets,
    /// Whole-hand IK.
    Ik,
    /// Joint -> motor references, `J^T F` force mapping.
    Reference,
    /// Per-motor hybrid controllers (one call = all 20 motors, one fine step).
    Controller,
    /// Actuator models (one call = all 20 motors, one fine step).
    Actuator,
    /// Contacts, `tau = J^T F`, object dynamics (includes its FK).
    Contact,
    /// FK of the measured joints at the end of a tick.
    Kinematics,
}

impl Stage {
    /// Every stage, in loop order.
    pub const ALL: [Stage; 7] = [
        Stage::Targets,
        Stage::Ik,
        Stage::Reference,
        Stage::Controller,
        Stage::Actuator,
        Stage::Contact,
        Stage::Kinematics,
    ];

    /// Snake-case name.
    pub fn name(&self) -> &'static str {
        match self {
            Stage::Targets => "targets",
            Stage::Ik => "ik",
            Stage::Reference => "reference",
            Stage::Controller => "controller",
            Stage::Actuator => "actuator",
            Stage::Contact => "contact",
            Stage::Kinematics => "kinematics",
        }
    }
}

/// Accumulated wall-clock time of one stage.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StageStat {
    /// Number of calls.
    pub calls: u64,
    /// Total time, s.
    pub total_s: f64,
    /// Longest call, s.
    pub max_s: f64,
}

impl StageStat {
    /// Mean time per call, s (0 without calls).
    pub fn mean_s(&self) -> f64 {
        if self.calls == 0 {
            0.0
        } else {
            self.total_s / self.calls as f64
        }
    }
}

/// A cheap stage timer: one `Instant::now()` pair per stage call (~50 ns), no allocation.
#[derive(Debug, Clone, Default)]
pub struct StageTimer {
    stats: [StageStat; 7],
}

impl StageTimer {
    /// Adds the time since `start` to `stage`.
    #[inline]
    pub fn record(&mut self, stage: Stage, start: Instant) {
        let dt = start.elapsed().as_secs_f64();
        let s = &mut self.stats[stage as usize];
        s.calls += 1;
        s.total_s += dt;
        if dt > s.max_s {
            s.max_s = dt;
        }
    }

    /// The statistics of one stage.
    pub fn stat(&self, stage: Stage) -> StageStat {
        self.stats[stage as usize]
    }

    /// Clears every statistic.
    pub fn reset(&mut self) {
        self.stats = Default::default();
    }
}
