//! The simulation a scenario runs: the library's [`SimulationSetup`] (actuator, cascade,
//! references, load, PWM, delay) built from [`JointSettings`].

use super::{JointError, JointScenario, JointSettings, Wave};
use dexhand::actuation::{
    ActuatorParams, Backlash, DcMotor, ExternalLoad, Gearbox, Pwm, SheathFriction, TrapezoidLoad,
    Wall,
};
use dexhand::control::simulation::SimulationSetup;
use dexhand::control::{
    CascadeSpec, CurrentSmcParams, ForcePidParams, MotionMode, OuterMode, PositionSmcParams,
    SpeedSmcParams, TorquePiParams, Waveform,
};

impl JointSettings {
    /// Actuator parameters (plant and the controllers' nominal model).
    pub fn actuator(&self) -> ActuatorParams {
        ActuatorParams {
            motor: DcMotor {
                resistance: self.ra,
                inductance: self.la,
                speed_constant: self.kv,
                torque_constant: self.kt,
                rotor_inertia: self.jm,
            },
            gearbox: Gearbox {
                ratio: self.ratio,
                efficiency: self.eta,
                inertia: self.jg,
            },
            friction: SheathFriction {
                scale: self.friction_scale,
                ..SheathFriction::default()
            },
            backlash: Backlash {
                half_width: self.backlash,
            },
            // chapter 4's joint side is massless by design (its identification lumps the
            // link in the reflected inertia; docs/DESIGN.md section 12)
            joint_side: None,
        }
    }

    fn wall(&self) -> Wall {
        Wall {
            angle: self.wall_angle,
            stiffness: self.wall_k,
            damping: self.wall_d,
            lever: self.lever,
        }
    }

    /// Peak load-side friction over the position step `[theta_from, theta_to]`, N m.
    pub fn peak_friction(&self) -> f64 {
        let p = self.actuator();
        let (lo, hi) = (
            self.theta_from.min(self.theta_to),
            self.theta_from.max(self.theta_to),
        );
        p.friction.peak_load_side(lo, hi, p.n_eta())
    }

    /// The simulation this scenario runs with these settings.
    pub fn setup(&self, scenario: JointScenario) -> Result<SimulationSetup, JointError> {
        let actuator = self.actuator();
        actuator.validate()?;
        let setup = SimulationSetup {
            actuator,
            dt: self.dt,
            duration: self.duration,
            record_dt: self.record_dt,
            initial_theta: self.theta0,
            load: self.load(scenario),
            pwm: Pwm {
                supply: self.u_max,
                frequency: self.pwm_freq,
                mode: self.pwm,
            },
            delay_model: self.delay_model,
            delay: self.delay,
            cascade: self.cascade(scenario),
            voltage_ref: self.voltage_ref(),
            theta_ref: self.theta_ref(scenario),
            omega_ref: self.omega_ref(),
            force_ref: self.force_ref(scenario),
            torque_ref: self.torque_ref(scenario),
            feedforward: self.feedforward,
            chatter_filter: 5e-3,
        };
        setup.validate()?;
        Ok(setup)
    }

    /// The control cascade: the motion loop of the scenario over the current SMC, and the
    /// hybrid force or torque loop.
    fn cascade(&self, scenario: JointScenario) -> CascadeSpec {
        let motion = match scenario {
            JointScenario::OpenLoop => MotionMode::OpenLoop,
            JointScenario::Speed => MotionMode::Speed(SpeedSmcParams {
                c: self.c,
                law: self.law,
            }),
            _ => MotionMode::Position(PositionSmcParams {
                lambda: self.lambda,
                c: self.c,
                law: self.law,
            }),
        };
        let outer = match scenario {
            JointScenario::HybridForce => OuterMode::Force(ForcePidParams {
                kp: self.force_kp,
                ki: self.force_ki,
                kd: self.force_kd,
                derivative_filter: self.force_filter,
                limit_deg: self.force_limit_deg,
            }),
            JointScenario::HybridTorque => OuterMode::Torque(TorquePiParams {
                kp: self.torque_kp,
                ki: self.torque_ki,
                limit_deg: self.torque_limit_deg,
            }),
            _ => OuterMode::None,
        };
        CascadeSpec {
            motion,
            current: CurrentSmcParams {
                xi: self.xi,
                gamma: self.gamma,
                u_max: self.u_max,
            },
            outer,
            sample_motion: self.sample_outer,
            sample_current: self.sample_inner,
            sample_outer: self.sample_hybrid,
        }
    }

    /// The position reference: the step, the sine, or the touching angle of the hybrid
    /// scenarios.
    fn theta_ref(&self, scenario: JointScenario) -> Waveform {
        match scenario {
            JointScenario::Sine => Waveform::Sine {
                before: self.sine_offset,
                start: 0.0,
                offset: self.sine_offset,
                amplitude: self.sine_amp,
                frequency: self.sine_freq,
            },
            // the touching angle (play centred at the start: gearbox = joint angle)
            _ if is_hybrid(scenario) => Waveform::Constant(self.wall_angle),
            _ => Waveform::Step {
                before: self.theta_from,
                after: self.theta_to,
                at: self.t_step,
            },
        }
    }

    /// The open-loop voltage square.
    fn voltage_ref(&self) -> Waveform {
        Waveform::Square {
            before: 0.0,
            start: 0.0,
            high: self.voltage_amp,
            low: -self.voltage_amp,
            period: self.voltage_period,
        }
    }

    /// The speed square.
    fn omega_ref(&self) -> Waveform {
        Waveform::Square {
            before: 0.0,
            start: 0.0,
            high: self.omega_amp,
            low: -self.omega_amp,
            period: self.omega_period,
        }
    }

    /// The force reference of `hybrid-force` (0 otherwise).
    fn force_ref(&self, scenario: JointScenario) -> Waveform {
        match (scenario, self.force_wave) {
            (JointScenario::HybridForce, Wave::Square) => Waveform::Piecewise {
                initial: 0.0,
                points: vec![
                    (self.force_t_on, self.force_high),
                    (self.force_t_switch, self.force_low),
                ],
            },
            (JointScenario::HybridForce, Wave::Sine) => Waveform::Sine {
                before: 0.0,
                start: self.force_t_on,
                offset: self.force_sine_offset,
                amplitude: self.force_sine_amp,
                frequency: self.force_sine_freq,
            },
            _ => Waveform::Constant(0.0),
        }
    }

    /// The joint-torque reference of `hybrid-torque` (0 otherwise).
    fn torque_ref(&self, scenario: JointScenario) -> Waveform {
        match (scenario, self.torque_wave) {
            (JointScenario::HybridTorque, Wave::Square) => Waveform::Square {
                before: 0.0,
                start: self.torque_t_on,
                high: self.torque_high,
                low: self.torque_low,
                period: 2.0 * self.torque_half_period,
            },
            (JointScenario::HybridTorque, Wave::Sine) => Waveform::Sine {
                before: 0.0,
                start: self.torque_t_on,
                offset: self.torque_sine_offset,
                amplitude: self.torque_sine_amp,
                frequency: self.torque_sine_freq,
            },
            _ => Waveform::Constant(0.0),
        }
    }

    /// The external load: the wall of the hybrid scenarios, the load torque of `disturbance`.
    fn load(&self, scenario: JointScenario) -> ExternalLoad {
        ExternalLoad {
            wall: if is_hybrid(scenario) {
                Some(self.wall())
            } else {
                None
            },
            disturbance: if scenario == JointScenario::Disturbance {
                Some(TrapezoidLoad {
                    amplitude: self.disturbance_factor * self.peak_friction(),
                    t_on: self.dist_t_on,
                    t_off: self.dist_t_off,
                    ramp: self.dist_ramp,
                })
            } else {
                None
            },
            linearised: None,
        }
    }
}

/// Whether the scenario pushes against the wall under a force or torque loop.
fn is_hybrid(scenario: JointScenario) -> bool {
    matches!(
        scenario,
        JointScenario::HybridForce | JointScenario::HybridTorque
    )
}
