//! Settings of a closed-loop scenario run: the loop's own settings and the scenarios' task
//! parameters.

use dexhand::sim::{check, LoopSettings, SimError};
use serde::{Deserialize, Serialize};

/// Settings of a scenario run. A TOML file or `KEY=VALUE` overrides map onto it through
/// [`crate::settings`] (`duration=1.5`, `push_force=3`, `loop_settings.contact_every=1`,
/// `loop_settings.ik_method=dls`); unknown keys are refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopScenarioSettings {
    /// The loop.
    pub loop_settings: LoopSettings,
    /// Simulated time, s (`None`: the scenario's default). Range (0, 1e4].
    pub duration: Option<f64>,
    /// Pace the IK ticks against the wall clock ([`super::pacer::Pacer`]). Default false: as
    /// fast as possible.
    pub realtime: bool,
    /// Record one trace row every this many IK ticks. Default 2. Range [1, 1e6].
    pub record_every: usize,
    /// Normal force per grasping fingertip, N. Default 1. Range [0, 20].
    pub grasp_force: f64,
    /// Knob angle to reach, rad. Default 40 deg. Range (0, 2 pi].
    pub knob_angle: f64,
    /// Knob turn per stroke, rad: a stroke ends when the knob has turned by this much (or the
    /// fingertips have swept their 30 deg, or the goal is reached), then the fingers re-grasp.
    /// Default 25 deg. Range (0, 1.2].
    pub stroke_angle: f64,
    /// Sweep rate of a stroke, rad/s. Default 1.2. Range (0, 20].
    pub stroke_rate: f64,
    /// Push on the sphere, N (along world x). Default 1.5. Range [-50, 50].
    pub push_force: f64,
    /// Push start, s. Default 2.0.
    pub push_start: f64,
    /// Push duration, s. Default 0.4.
    pub push_duration: f64,
}

impl Default for LoopScenarioSettings {
    fn default() -> Self {
        Self {
            loop_settings: LoopSettings::default(),
            duration: None,
            realtime: false,
            record_every: 2,
            grasp_force: 1.0,
            knob_angle: 40f64.to_radians(),
            stroke_angle: 25f64.to_radians(),
            stroke_rate: 1.2,
            push_force: 1.5,
            push_start: 2.0,
            push_duration: 0.4,
        }
    }
}

impl LoopScenarioSettings {
    /// Checks the ranges (the loop settings are checked when the loop is built).
    pub fn validate(&self) -> Result<(), SimError> {
        if let Some(d) = self.duration {
            check("duration", d, 0.0, 1e4, true, "(0, 1e4] s")?;
        }
        check(
            "record_every",
            self.record_every as f64,
            1.0,
            1e6,
            false,
            "[1, 1e6]",
        )?;
        check(
            "grasp_force",
            self.grasp_force,
            0.0,
            20.0,
            false,
            "[0, 20] N",
        )?;
        check(
            "knob_angle",
            self.knob_angle,
            0.0,
            std::f64::consts::TAU,
            true,
            "(0, 2 pi] rad",
        )?;
        check(
            "stroke_angle",
            self.stroke_angle,
            0.0,
            1.2,
            true,
            "(0, 1.2] rad",
        )?;
        check(
            "stroke_rate",
            self.stroke_rate,
            0.0,
            20.0,
            true,
            "(0, 20] rad/s",
        )?;
        check(
            "push_force",
            self.push_force,
            -50.0,
            50.0,
            false,
            "[-50, 50] N",
        )?;
        check("push_start", self.push_start, 0.0, 1e4, false, "[0, 1e4] s")?;
        check(
            "push_duration",
            self.push_duration,
            0.0,
            1e4,
            false,
            "[0, 1e4] s",
        )
    }
}
