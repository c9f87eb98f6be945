//! Named, reproducible scenarios of thesis ch. 4 (Fig. 4.14, 4.25-4.31, 4.35-4.36, 4.41-4.45)
//! with typed settings, `KEY=VALUE` overrides, and per-scenario metrics.
//!
//! - [`JointScenario`]: the scenarios, their names and descriptions (this file);
//! - [`JointSettings`] (`settings.rs`): every setting as one serde struct, the scenarios'
//!   defaults ([`JointScenario::default_settings`]), `KEY=VALUE` overrides and TOML files;
//! - [`SETTING_KEYS`] (`keys.rs`): each setting's key, meaning and range, from which [`KEYS`]
//!   and the range checks derive;
//! - `setup.rs`: the [`SimulationSetup`] a scenario runs, built from the settings;
//! - `metrics/`: the figures of merit of each scenario, one file per scenario;
//! - `run.rs`: [`run_joint_scenario`], which simulates and returns the trace and the metrics;
//! - [`JointError`] (`error.rs`): unknown names, bad or out-of-range values (each naming the
//!   key), inconsistent settings and failed simulations.
//!
//! Angles are gearbox angles in rad unless a key says `deg`.
//!
//! [`SimulationSetup`]: dexhand::control::simulation::SimulationSetup

mod error;
mod keys;
mod metrics;
mod run;
mod settings;
mod setup;

pub use error::JointError;
pub use keys::{Range, SettingKey, KEYS, SETTING_KEYS};
pub use metrics::Metric;
pub use run::{run_joint_scenario, run_joint_scenario_with_progress, JointResult};
pub use settings::{JointSettings, Wave};

use serde::Serialize;

/// The named scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum JointScenario {
    /// +-5 V square voltage in open loop (Fig. 4.14).
    OpenLoop,
    /// Speed/current SMC on a +-5 rad/s square (Fig. 4.25-4.27).
    Speed,
    /// Position/speed/current SMC on a 1 rad step (Fig. 4.28-4.30).
    Position,
    /// Position hold against a load torque of 5x the peak friction (Fig. 4.31).
    Disturbance,
    /// Sine position reference at 0.8 Hz (Fig. 4.36).
    Sine,
    /// The position step with 20 ms ZOH sampling of the outer (or both) loops.
    Sampled,
    /// The position step with a 0.4 s feedback delay (Eq. 4.50).
    Delay,
    /// The position step with 40 kHz switched PWM against the averaged model.
    Pwm,
    /// Hybrid position/speed/force control against a wall (Fig. 4.41, 4.42).
    HybridForce,
    /// Hybrid position/speed/torque control against a wall (Fig. 4.44, 4.45).
    HybridTorque,
}

impl JointScenario {
    /// Every scenario, in report order.
    pub const ALL: [JointScenario; 10] = [
        JointScenario::OpenLoop,
        JointScenario::Speed,
        JointScenario::Position,
        JointScenario::Disturbance,
        JointScenario::Sine,
        JointScenario::Sampled,
        JointScenario::Delay,
        JointScenario::Pwm,
        JointScenario::HybridForce,
        JointScenario::HybridTorque,
    ];

    /// CLI name.
    pub fn name(self) -> &'static str {
        match self {
            JointScenario::OpenLoop => "open-loop",
            JointScenario::Speed => "speed",
            JointScenario::Position => "position",
            JointScenario::Disturbance => "disturbance",
            JointScenario::Sine => "sine",
            JointScenario::Sampled => "sampled",
            JointScenario::Delay => "delay",
            JointScenario::Pwm => "pwm",
            JointScenario::HybridForce => "hybrid-force",
            JointScenario::HybridTorque => "hybrid-torque",
        }
    }

    /// One-line description.
    pub fn description(self) -> &'static str {
        match self {
            JointScenario::OpenLoop => {
                "open loop, +-5 V square voltage, 0.2 s period, from 0.6 rad (Fig. 4.14)"
            }
            JointScenario::Speed => {
                "speed/current SMC, +-5 rad/s square, 0.5 s period (Fig. 4.25-4.27)"
            }
            JointScenario::Position => {
                "position/speed/current SMC, step 0.15 -> 1.15 rad at 0.1 s (Fig. 4.28-4.30)"
            }
            JointScenario::Disturbance => {
                "position hold at 0.5 rad against 5x the peak friction torque (Fig. 4.31)"
            }
            JointScenario::Sine => "position SMC on 0.65 + 0.5 sin(2 pi 0.8 t) rad (Fig. 4.36)",
            JointScenario::Sampled => {
                "position step with 20 ms zero-order-hold sampling of the outer loop"
            }
            JointScenario::Delay => {
                "position step with a 0.4 s feedback delay, exact or Pade (Eq. 4.50)"
            }
            JointScenario::Pwm => "position step, 40 kHz switched PWM against the averaged model",
            JointScenario::HybridForce => {
                "hybrid position/speed/force control, 1 N then 0.6 N on a wall (Fig. 4.41-4.42)"
            }
            JointScenario::HybridTorque => {
                "hybrid position/speed/torque control, 0.10/0.06 N m square (Fig. 4.44-4.45)"
            }
        }
    }

    /// Parses a CLI name.
    pub fn from_name(name: &str) -> Result<Self, JointError> {
        JointScenario::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| JointError::UnknownScenario {
                name: name.to_string(),
                known: JointScenario::ALL.map(|s| s.name()).join(", "),
            })
    }
}
