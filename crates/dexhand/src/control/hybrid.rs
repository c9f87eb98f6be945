//! Cascades of the controllers (thesis Fig. 4.22, 4.40, 4.43): an optional outer force or
//! torque loop adds an offset to the position reference, a position/speed (or speed) SMC turns
//! the reference into a current reference, and the current SMC turns it into a saturated
//! voltage. Each stage is zero-order held at its own sampling period ([`ZohSampler`]).
//!
//! Stage order within one call of [`Cascade::step`]:
//! `outer (force PID | torque PI) -> motion (position | speed SMC) -> current SMC`.

use super::{
    ControlError, CurrentSmc, CurrentSmcParams, ForcePid, ForcePidParams, Measurement,
    PositionReference, PositionSmc, PositionSmcParams, SpeedReference, SpeedSmc, SpeedSmcParams,
    TorquePi, TorquePiParams, ZohSampler,
};
use crate::actuation::ActuatorParams;
use serde::Serialize;

/// Which motion loop drives the current loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum MotionMode {
    /// No feedback: the reference voltage is applied (still saturated).
    OpenLoop,
    /// Speed/current SMC (Fig. 4.22).
    Speed(SpeedSmcParams),
    /// Position/speed/current SMC (Sec. 4.3.4).
    Position(PositionSmcParams),
}

/// Which outer loop, if any, adds to the position reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum OuterMode {
    /// None.
    None,
    /// Force PID on the fingertip force (Fig. 4.40).
    Force(ForcePidParams),
    /// PI on the motor current for a joint torque reference (Fig. 4.43).
    Torque(TorquePiParams),
}

/// Everything needed to build a [`Cascade`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CascadeSpec {
    /// Motion loop.
    pub motion: MotionMode,
    /// Current loop gains and voltage saturation.
    pub current: CurrentSmcParams,
    /// Outer loop.
    pub outer: OuterMode,
    /// ZOH period of the motion loop (position/speed SMC), s; 0 = every step.
    pub sample_motion: f64,
    /// ZOH period of the current loop, s; 0 = every step.
    pub sample_current: f64,
    /// ZOH period of the outer force/torque loop, s; 0 = every step. Default 0.02.
    pub sample_outer: f64,
}

impl Default for CascadeSpec {
    fn default() -> Self {
        Self {
            motion: MotionMode::Position(PositionSmcParams::default()),
            current: CurrentSmcParams::default(),
            outer: OuterMode::None,
            sample_motion: 0.0,
            sample_current: 0.0,
            sample_outer: 0.02,
        }
    }
}

/// References fed to the cascade at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CascadeReference {
    /// Open-loop voltage, V.
    pub voltage: f64,
    /// Gearbox-angle reference before the outer-loop offset, rad.
    pub theta: f64,
    /// Speed reference (speed loop, or position feed-forward), rad/s.
    pub omega: f64,
    /// Acceleration reference (feed-forward), rad/s².
    pub accel: f64,
    /// Fingertip force reference, N.
    pub force: f64,
    /// Joint torque reference, N m.
    pub torque: f64,
}

/// What the cascade computed (held values between samples).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CascadeOutput {
    /// Saturated voltage command, V.
    pub voltage: f64,
    /// Current reference of the motion loop, A.
    pub current_ref: f64,
    /// Current reference of the torque loop, `tau* / (N eta Kt)`, A (0 without it).
    pub torque_current_ref: f64,
    /// Effective position reference (with the outer offset), rad.
    pub theta_ref: f64,
    /// Outer-loop offset, rad.
    pub offset: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum Motion {
    OpenLoop,
    Speed(SpeedSmc),
    Position(PositionSmc),
}

#[derive(Debug, Clone, PartialEq)]
enum Outer {
    None,
    Force(ForcePid),
    Torque { pi: TorquePi, amps_per_nm: f64 },
}

/// The controller cascade with its samplers and held outputs. Allocation-free per step.
#[derive(Debug, Clone, PartialEq)]
pub struct Cascade {
    motion: Motion,
    current: CurrentSmc,
    outer: Outer,
    motion_sampler: ZohSampler,
    current_sampler: ZohSampler,
    outer_sampler: ZohSampler,
    held: CascadeOutput,
}

impl Cascade {
    /// Builds the cascade for the nominal actuator parameters and the integration step `dt`.
    pub fn new(
        spec: &CascadeSpec,
        actuator: &ActuatorParams,
        dt: f64,
    ) -> Result<Self, ControlError> {
        let motion = match spec.motion {
            MotionMode::OpenLoop => Motion::OpenLoop,
            MotionMode::Speed(p) => Motion::Speed(SpeedSmc::new(p, actuator)?),
            MotionMode::Position(p) => Motion::Position(PositionSmc::new(p, actuator)?),
        };
        let outer = match spec.outer {
            OuterMode::None => Outer::None,
            OuterMode::Force(p) => Outer::Force(ForcePid::new(p)?),
            OuterMode::Torque(p) => Outer::Torque {
                pi: TorquePi::new(p)?,
                amps_per_nm: actuator.current_for_torque(1.0),
            },
        };
        Ok(Self {
            motion,
            current: CurrentSmc::new(spec.current, actuator)?,
            outer,
            motion_sampler: ZohSampler::new(spec.sample_motion, dt)?,
            current_sampler: ZohSampler::new(spec.sample_current, dt)?,
            outer_sampler: ZohSampler::new(spec.sample_outer, dt)?,
            held: CascadeOutput::default(),
        })
    }

    /// One integration step. `local` is what the motor driver measures without delay
    /// (current, motor speed for the back-emf term, the fingertip force); `feedback` is the
    /// position/speed measurement seen by the motion loop (possibly delayed).
    #[inline]
    pub fn step(
        &mut self,
        r: &CascadeReference,
        local: &Measurement,
        feedback: &Measurement,
    ) -> CascadeOutput {
        if self.outer_sampler.due() {
            let dt = self.outer_sampler.period();
            match &mut self.outer {
                Outer::None => {}
                Outer::Force(pid) => self.held.offset = pid.step(r.force, local, dt),
                Outer::Torque { pi, amps_per_nm } => {
                    let i_ref = r.torque * *amps_per_nm;
                    self.held.torque_current_ref = i_ref;
                    self.held.offset = pi.step(i_ref, local, dt);
                }
            }
        }
        self.held.theta_ref = r.theta + self.held.offset;
        if self.motion_sampler.due() {
            let dt = self.motion_sampler.period();
            self.held.current_ref = match &mut self.motion {
                Motion::OpenLoop => 0.0,
                Motion::Speed(smc) => smc.step(
                    SpeedReference {
                        omega: r.omega,
                        accel: r.accel,
                    },
                    feedback,
                    dt,
                ),
                Motion::Position(smc) => smc.step(
                    PositionReference {
                        theta: self.held.theta_ref,
                        omega: r.omega,
                        accel: r.accel,
                    },
                    feedback,
                    dt,
                ),
            };
        }
        if self.current_sampler.due() {
            let dt = self.current_sampler.period();
            let u_max = self.current.u_max();
            self.held.voltage = match self.motion {
                Motion::OpenLoop => r.voltage.clamp(-u_max, u_max),
                _ => self.current.step(self.held.current_ref, local, dt),
            };
        }
        self.held
    }
}
