//! Pacing of the IK ticks: as fast as possible, or against the wall clock with real-time
//! scheduling ([`crate::realtime`]), and the timing each tick measures.
//!
//! Per tick the [`Pacer`] measures, with `Instant`, the release time (the tick's slot on the
//! wall clock when paced; its start otherwise) and the completion time; the latency is
//! `completion - release`, the compute time `completion - start`. A deadline miss is a paced
//! tick whose latency exceeds the IK period.

use crate::realtime::{involuntary_switches, RealtimeGrant, RealtimeScheduling};
use serde::Serialize;
use std::time::{Duration, Instant};

/// Distribution of a timing, s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TimingStats {
    /// Median, s.
    pub median_s: f64,
    /// 99th percentile, s.
    pub p99_s: f64,
    /// Largest, s.
    pub max_s: f64,
    /// Mean, s.
    pub mean_s: f64,
}

impl TimingStats {
    /// From samples (sorted in place).
    pub fn from_samples(samples: &mut [f64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        samples.sort_by(|a, b| a.total_cmp(b));
        let pick = |p: f64| {
            samples[((p * (samples.len() - 1) as f64).round() as usize).min(samples.len() - 1)]
        };
        Self {
            median_s: pick(0.5),
            p99_s: pick(0.99),
            max_s: samples[samples.len() - 1],
            mean_s: samples.iter().sum::<f64>() / samples.len() as f64,
        }
    }
}

/// How the ticks are released.
#[derive(Debug)]
enum Pacing {
    /// Each tick starts when the previous one ends.
    AsFastAsPossible,
    /// Tick `k` is released at `start + k period`, under real-time scheduling.
    WallClock {
        scheduling: Box<RealtimeScheduling>,
        /// Involuntary context switches of the loop thread when the last tick ended.
        switches: Option<u64>,
    },
}

/// A released tick: its slot and when it actually started.
#[derive(Debug, Clone, Copy)]
pub struct Release {
    /// The tick's release time.
    pub at: Instant,
    /// When the tick's work began.
    pub started: Instant,
}

/// The timing of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct PacingReport {
    /// Wall-clock time from the pacer's start to its finish, s.
    pub wall_s: f64,
    /// Tick latency (completion - release), s.
    pub latency: TimingStats,
    /// Tick compute time (completion - start), s.
    pub compute: TimingStats,
    /// Paced ticks whose latency exceeded the period.
    pub deadline_misses: u64,
    /// Of those, the ticks during which another task preempted the loop thread (an
    /// involuntary context switch since the previous tick ended).
    pub deadline_misses_preempted: u64,
    /// The scheduling a paced run was granted (`None` unless paced).
    pub realtime_scheduling: Option<RealtimeGrant>,
}

/// Releases the ticks of one run and records their timing. Built on the loop thread right
/// before the first tick (a paced run locks the memory mapped so far: allocate the run's
/// buffers first); its clock starts when it is built.
#[derive(Debug)]
pub struct Pacer {
    pacing: Pacing,
    period: Duration,
    period_s: f64,
    latencies: Vec<f64>,
    computes: Vec<f64>,
    misses: u64,
    misses_preempted: u64,
    start: Instant,
}

impl Pacer {
    /// A pacer for `ticks` ticks of `period` s, against the wall clock when `paced`.
    pub fn new(paced: bool, period: f64, ticks: u64) -> Self {
        let latencies = Vec::with_capacity(ticks as usize);
        let computes = Vec::with_capacity(ticks as usize);
        let pacing = if paced {
            let scheduling = Box::new(RealtimeScheduling::request());
            Pacing::WallClock {
                scheduling,
                switches: involuntary_switches(),
            }
        } else {
            Pacing::AsFastAsPossible
        };
        Self {
            pacing,
            period: Duration::from_secs_f64(period),
            period_s: period,
            latencies,
            computes,
            misses: 0,
            misses_preempted: 0,
            start: Instant::now(),
        }
    }

    /// Releases tick `k`: when paced, waits for its slot.
    pub fn release(&self, k: u64) -> Release {
        let at = match &self.pacing {
            Pacing::WallClock { scheduling, .. } => {
                let at = self.start + self.period * k as u32;
                scheduling.wait_until(at);
                at
            }
            Pacing::AsFastAsPossible => Instant::now(),
        };
        Release {
            at,
            started: Instant::now(),
        }
    }

    /// Records the completion of a released tick; returns its latency, s.
    pub fn complete(&mut self, tick: Release) -> f64 {
        let done = Instant::now();
        let latency = done.duration_since(tick.at).as_secs_f64();
        self.latencies.push(latency);
        self.computes
            .push(done.duration_since(tick.started).as_secs_f64());
        if let Pacing::WallClock { switches, .. } = &mut self.pacing {
            // was the loop thread preempted since the last tick ended (spin or compute)?
            let now = involuntary_switches();
            let preempted = matches!((*switches, now), (Some(a), Some(b)) if b > a);
            *switches = now;
            if latency > self.period_s {
                self.misses += 1;
                self.misses_preempted += u64::from(preempted);
            }
        }
        latency
    }

    /// Ends the run: the timing, with the previous scheduling restored.
    pub fn finish(mut self) -> PacingReport {
        let wall_s = self.start.elapsed().as_secs_f64();
        let realtime_scheduling = match self.pacing {
            Pacing::WallClock { scheduling, .. } => Some(scheduling.finish()),
            Pacing::AsFastAsPossible => None,
        };
        PacingReport {
            wall_s,
            latency: TimingStats::from_samples(&mut self.latencies),
            compute: TimingStats::from_samples(&mut self.computes),
            deadline_misses: self.misses,
            deadline_misses_preempted: self.misses_preempted,
            realtime_scheduling,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_stats_pick_the_order_statistics() {
        let mut v: Vec<f64> = (1..=101).rev().map(f64::from).collect();
        let s = TimingStats::from_samples(&mut v);
        assert_eq!(
            (s.median_s, s.p99_s, s.max_s, s.mean_s),
            (51.0, 100.0, 101.0, 51.0)
        );
        assert_eq!(TimingStats::from_samples(&mut []), TimingStats::default());
    }

    #[test]
    fn an_unpaced_run_counts_no_misses_and_measures_every_tick() {
        let mut p = Pacer::new(false, 1e-6, 3);
        for k in 0..3 {
            let r = p.release(k);
            std::thread::sleep(Duration::from_micros(20));
            assert!(p.complete(r) >= 20e-6);
        }
        let r = p.finish();
        assert_eq!(r.deadline_misses, 0);
        assert!(r.realtime_scheduling.is_none());
        assert!(r.latency.median_s >= 20e-6 && r.wall_s >= 60e-6);
    }
}
