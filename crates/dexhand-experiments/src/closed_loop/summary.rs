//! `summary.json` of a closed-loop run: the loop's settings, its timing, and the scenario's
//! figures (fingertip and force tracking for the grasps, the knob's angle and strokes for the
//! knob turn, the object's displacement for the push).

use super::metrics::{FastestReference, ForceStats, Tracking};
use super::pacer::{PacingReport, TimingStats};
use super::planner::KnobOutcome;
use super::{method_name, LoopScenario, LoopScenarioSettings};
use crate::realtime::RealtimeGrant;
use dexhand::sim::{ClosedLoop, HybridMode, Stage, StageTimer};
use serde::Serialize;

/// Per-stage timing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageTiming {
    /// Stage name.
    pub stage: &'static str,
    /// Calls.
    pub calls: u64,
    /// Mean per call, s.
    pub mean_s: f64,
    /// Longest call, s.
    pub max_s: f64,
    /// Total per simulated second, s/s.
    pub per_sim_second_s: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: &'static str,
    /// Description.
    pub description: &'static str,
    /// IK method name.
    pub ik_method: String,
    /// IK rate, Hz.
    pub ik_rate_hz: f64,
    /// IK iterations per tick.
    pub ik_iterations: usize,
    /// Fine step, s.
    pub plant_dt_s: f64,
    /// Contact update period, s.
    pub contact_dt_s: f64,
    /// Outer loop (`force`, `torque`, `position`).
    pub hybrid: &'static str,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// IK ticks run.
    pub ticks: u64,
    /// Wall-clock time of the loop, s.
    pub wall_s: f64,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
    /// Paced against the wall clock.
    pub realtime: bool,
    /// Tick latency (completion - release), s.
    pub latency: TimingStats,
    /// Tick compute time (completion - actual start), s.
    pub compute: TimingStats,
    /// Ticks whose latency exceeded the IK period (only meaningful with `realtime`).
    pub deadline_misses: u64,
    /// Of those, the ticks during which another task of this machine preempted the loop
    /// thread (an involuntary context switch since the previous tick ended). The others had
    /// the thread never switched out: the whole (virtual) machine stalled.
    pub deadline_misses_preempted: u64,
    /// The scheduling a paced run was granted (`None` unless `realtime`).
    pub realtime_scheduling: Option<RealtimeGrant>,
    /// Per-stage timing.
    pub stages: Vec<StageTiming>,
    /// RMS of the measured fingertip-centre error to the targets over the free-motion
    /// phase (before the first touch), m, over the used tips.
    pub tip_error_free_rms_m: f64,
    /// Largest of the same, m.
    pub tip_error_free_max_m: f64,
    /// RMS of the measured tip error over the whole run (in contact the force loop pushes
    /// the tips past the surface targets on purpose), m.
    pub tip_error_rms_m: f64,
    /// Force reference of the grasping tips, N.
    pub force_reference_n: f64,
    /// Start of the force-evaluation window, s (`None`: no force task).
    pub force_window_start_s: Option<f64>,
    /// Force tracking per grasping tip over the window.
    pub force: Vec<ForceStats>,
    /// Largest `|F - F*|` over the tips and the window, N.
    pub force_max_abs_error_n: Option<f64>,
    /// Mean `|F - F*|` over the tips and the window, N.
    pub force_mean_abs_error_n: Option<f64>,
    /// Knob angle asked, rad.
    pub knob_angle_asked_rad: Option<f64>,
    /// Knob angle at the end, rad.
    pub knob_angle_achieved_rad: Option<f64>,
    /// Achieved - asked, rad.
    pub knob_angle_error_rad: Option<f64>,
    /// Strokes (grasps) used.
    pub knob_strokes: Option<usize>,
    /// Time the goal angle was reached, s.
    pub knob_goal_time_s: Option<f64>,
    /// Largest object displacement from rest, m (sphere).
    pub object_max_displacement_m: f64,
    /// Largest `J1 - J2` of the measured pairs over the run, rad (<= 0: the coupling held).
    pub max_coupling_violation_rad: f64,
    /// Largest fingertip normal force over the run, N.
    pub peak_force_n: f64,
    /// The fastest joint reference over the run.
    pub fastest_reference: FastestReference,
}

/// Per-stage timing of `timer` over `simulated` s.
fn stage_timings(timer: &StageTimer, simulated: f64) -> Vec<StageTiming> {
    Stage::ALL
        .iter()
        .map(|&s| {
            let st = timer.stat(s);
            StageTiming {
                stage: s.name(),
                calls: st.calls,
                mean_s: st.mean_s(),
                max_s: st.max_s,
                per_sim_second_s: st.total_s / simulated,
            }
        })
        .collect()
}

/// What a finished run's summary is made of.
#[derive(Debug)]
pub struct FinishedRun<'a> {
    /// The scenario.
    pub kind: LoopScenario,
    /// Its settings.
    pub settings: &'a LoopScenarioSettings,
    /// The loop after the last tick.
    pub cl: &'a ClosedLoop,
    /// Ticks run.
    pub ticks: u64,
    /// The pacer's timing.
    pub timing: PacingReport,
    /// The accumulated figures.
    pub tracking: Tracking,
    /// The knob's figures (knob task only).
    pub knob: Option<KnobOutcome>,
    /// Start of the force window, s.
    pub force_window_start: Option<f64>,
}

impl Summary {
    /// The summary of a finished run.
    pub fn new(run: FinishedRun<'_>) -> Self {
        let ls = &run.settings.loop_settings;
        let simulated = run.cl.state.time;
        let wall = run.timing.wall_s;
        let achieved = run.knob.map(|_| run.cl.state.object.angle);
        let asked = run.knob.map(|k| k.asked);
        let t = run.tracking;
        Summary {
            scenario: run.kind.name(),
            description: run.kind.description(),
            ik_method: method_name(&ls.ik_method),
            ik_rate_hz: ls.ik_rate,
            ik_iterations: ls.ik_iterations,
            plant_dt_s: ls.plant_dt,
            contact_dt_s: ls.plant_dt * ls.contact_every as f64,
            hybrid: match ls.hybrid {
                HybridMode::Position => "position",
                HybridMode::Force(_) => "force",
                HybridMode::Torque(_) => "torque",
            },
            simulated_s: simulated,
            ticks: run.ticks,
            wall_s: wall,
            real_time_factor: if wall > 0.0 { simulated / wall } else { 0.0 },
            realtime: run.settings.realtime,
            latency: run.timing.latency,
            compute: run.timing.compute,
            deadline_misses: run.timing.deadline_misses,
            deadline_misses_preempted: run.timing.deadline_misses_preempted,
            realtime_scheduling: run.timing.realtime_scheduling,
            stages: stage_timings(&run.cl.timer, simulated),
            tip_error_free_rms_m: t.free_rms,
            tip_error_free_max_m: t.free_max,
            tip_error_rms_m: t.rms,
            force_reference_n: run.settings.grasp_force,
            force_window_start_s: run.force_window_start,
            force: t.force,
            force_max_abs_error_n: t.force_max_abs_error,
            force_mean_abs_error_n: t.force_mean_abs_error,
            knob_angle_asked_rad: asked,
            knob_angle_achieved_rad: achieved,
            knob_angle_error_rad: achieved.zip(asked).map(|(a, b)| a - b),
            knob_strokes: run.knob.map(|k| k.strokes),
            knob_goal_time_s: run.knob.and_then(|k| k.goal_time),
            object_max_displacement_m: t.object_max_displacement,
            max_coupling_violation_rad: t.max_coupling_violation,
            peak_force_n: t.peak_force,
            fastest_reference: t.fastest_reference,
        }
    }
}
