//! Closed-loop simulation of one joint: references -> [`Cascade`] -> PWM -> [`Actuator`]
//! (integrated with the exact ZOH step), with an optional feedback delay on the position
//! measurement, recorded into a [`Trace`] of named columns.
//!
//! Per integration step `k` (time `t = k dt`), in order:
//! 1. evaluate the references at `t` (with `w* = dth*/dt`, `dw* = d²th*/dt²` when
//!    feed-forward is on);
//! 2. measure: `local` = (th, w, i, F) without delay, `feedback` = (th, w) through the delay
//!    line; the force sensor is ideal (the wall's normal force); with the switched PWM the
//!    current sensor averages over the last PWM period (a boxcar, as drivers measure the
//!    mean current: the cancelled-resistance current law cannot tolerate a ripple-phase bias);
//! 3. [`Cascade::step`] -> saturated voltage; the PWM bridge -> motor voltage over the step;
//! 4. record every `record_dt` (state at `t`, before the step);
//! 5. [`Actuator::step`].
//!
//! The controllers are evaluated at every step unless sampled, i.e. the continuous-time
//! controllers of the thesis's Simulink model are emulated at the integration step.

use super::{
    Cascade, CascadeReference, CascadeSpec, ControlError, DelayModel, FeedbackDelay, Measurement,
    MotionMode, OuterMode, Waveform,
};
use crate::actuation::{
    Actuator, ActuatorParams, ActuatorState, ExternalLoad, Pwm, PwmMode, PwmState,
};
use crate::error::{check_range, OutOfRange, Range};
use serde::Serialize;

/// Names of the recorded columns, in order. SI units: s, rad, rad/s, A, V, N.
///
/// `theta` is the gearbox angle, `theta_joint` the joint side of the backlash, `alpha` is 1
/// while the play is crossed. `theta_ref` includes the outer-loop offset. `current_ref` is the
/// motion loop's `i*`, or, under the torque loop, its reference `tau*/(N eta Kt)`.
/// `voltage` is the controller's saturated command (the mean bridge voltage).
pub const TRACE_COLUMNS: [&str; 12] = [
    "t",
    "theta_ref",
    "theta",
    "omega_ref",
    "omega",
    "current_ref",
    "current",
    "voltage",
    "force_ref",
    "force",
    "theta_joint",
    "alpha",
];

/// Named columns of `f64`, all of the same length.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Trace {
    /// Column names.
    pub names: Vec<String>,
    /// Column data, parallel to `names`.
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    /// Empty trace with the given column names and row capacity.
    pub fn with_columns(names: &[&str], capacity: usize) -> Self {
        Self {
            names: names.iter().map(|s| s.to_string()).collect(),
            columns: names.iter().map(|_| Vec::with_capacity(capacity)).collect(),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| self.columns[k].as_slice())
    }

    /// Appends (or replaces) a column; it must have `len()` rows (any length if empty).
    pub fn set_column(&mut self, name: &str, data: Vec<f64>) {
        debug_assert!(self.is_empty() || data.len() == self.len());
        if let Some(k) = self.names.iter().position(|n| n == name) {
            self.columns[k] = data;
        } else {
            self.names.push(name.to_string());
            self.columns.push(data);
        }
    }

    /// A trace with only the named columns (in that order; missing names are skipped).
    pub fn select(&self, names: &[&str]) -> Trace {
        let mut out = Trace::default();
        for n in names {
            if let Some(c) = self.column(n) {
                out.names.push(n.to_string());
                out.columns.push(c.to_vec());
            }
        }
        out
    }

    #[inline]
    fn push_row(&mut self, row: &[f64]) {
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
    }
}

/// A complete closed-loop simulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulationSetup {
    /// Actuator parameters (plant and nominal controller model).
    pub actuator: ActuatorParams,
    /// Integration step, s. Range [1e-8, 1e-3].
    pub dt: f64,
    /// Simulated time, s. Range (0, 1e4].
    pub duration: f64,
    /// Recording period, s. Range [dt, 10].
    pub record_dt: f64,
    /// Initial gearbox (= joint) angle, at rest with the play centred, rad.
    pub initial_theta: f64,
    /// External load: wall, disturbance.
    pub load: ExternalLoad,
    /// PWM bridge.
    pub pwm: Pwm,
    /// Feedback delay model of the position measurement.
    pub delay_model: DelayModel,
    /// Feedback delay, s. Range [0, 100].
    pub delay: f64,
    /// Controller cascade.
    pub cascade: CascadeSpec,
    /// Open-loop voltage reference, V.
    pub voltage_ref: Waveform,
    /// Gearbox-angle reference, rad.
    pub theta_ref: Waveform,
    /// Speed reference of the speed loop, rad/s.
    pub omega_ref: Waveform,
    /// Fingertip force reference, N.
    pub force_ref: Waveform,
    /// Joint torque reference, N m.
    pub torque_ref: Waveform,
    /// Position feed-forward `w* = dth*/dt`, `dw* = d²th*/dt²`.
    pub feedforward: bool,
    /// Time constant of the high-pass filter that isolates chattering, s. Default 5 ms.
    pub chatter_filter: f64,
}

impl Default for SimulationSetup {
    fn default() -> Self {
        Self {
            actuator: ActuatorParams::default(),
            dt: 5e-6,
            duration: 1.0,
            record_dt: 1e-3,
            initial_theta: 0.0,
            load: ExternalLoad::default(),
            pwm: Pwm::default(),
            delay_model: DelayModel::None,
            delay: 0.0,
            cascade: CascadeSpec::default(),
            voltage_ref: Waveform::Constant(0.0),
            theta_ref: Waveform::Constant(0.0),
            omega_ref: Waveform::Constant(0.0),
            force_ref: Waveform::Constant(0.0),
            torque_ref: Waveform::Constant(0.0),
            feedforward: false,
            chatter_filter: 5e-3,
        }
    }
}

impl SimulationSetup {
    /// Checks the scalar settings (the parts are checked when built).
    pub fn validate(&self) -> Result<(), ControlError> {
        check_range("dt", self.dt, Range::closed(1e-8, 1e-3))?;
        check_range("duration", self.duration, Range::open_low(0.0, 1e4))?;
        check_range(
            "record_dt",
            self.record_dt,
            Range::closed(self.dt * (1.0 - 1e-9), 10.0),
        )?;
        check_range("theta0", self.initial_theta, Range::closed(-10.0, 10.0))?;
        check_range("delay", self.delay, Range::closed(0.0, 100.0))?;
        check_range(
            "chatter_filter",
            self.chatter_filter,
            Range::open_low(0.0, 10.0),
        )?;
        let steps = self.duration / self.dt;
        if steps > 4e9 {
            let range = Range::open_low(0.0, 4e9 * self.dt).unit("s (at most 4e9 steps of dt)");
            return Err(OutOfRange::new("duration", self.duration, range).into());
        }
        self.load.validate()?;
        self.pwm.validate()?;
        Ok(())
    }
}

/// Result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimOutput {
    /// Recorded columns [`TRACE_COLUMNS`].
    pub trace: Trace,
    /// Chattering diagnostics, one row per trace row: `t` and the RMS over the preceding
    /// record interval of the high-passed `current`, `current_ref` and `voltage`.
    pub chatter: Trace,
    /// State at the end.
    pub final_state: ActuatorState,
    /// Number of integration steps.
    pub steps: u64,
}

/// Runs the simulation. See [`simulate_with_progress`].
pub fn simulate(setup: &SimulationSetup) -> Result<SimOutput, ControlError> {
    simulate_with_progress(setup, &mut |_| {})
}

/// Runs the simulation, calling `progress(fraction)` about 100 times.
/// Returns an error for invalid settings, or if the state stops being finite.
pub fn simulate_with_progress(
    setup: &SimulationSetup,
    progress: &mut dyn FnMut(f64),
) -> Result<SimOutput, ControlError> {
    setup.validate()?;
    let dt = setup.dt;
    let act = Actuator::new(setup.actuator, dt)?;
    let mut cascade = Cascade::new(&setup.cascade, &setup.actuator, dt)?;
    let mut d_theta = FeedbackDelay::new(setup.delay_model, setup.delay, dt, setup.initial_theta)?;
    let mut d_omega = FeedbackDelay::new(setup.delay_model, setup.delay, dt, 0.0)?;
    let n_steps = (setup.duration / dt).round() as u64;
    let rec_every = ((setup.record_dt / dt).round() as u64).max(1);
    let rows = (n_steps / rec_every + 2) as usize;
    let mut trace = Trace::with_columns(&TRACE_COLUMNS, rows);
    let mut chatter = Trace::with_columns(&["t", "current", "current_ref", "voltage"], rows);
    let speed_mode = matches!(setup.cascade.motion, MotionMode::Speed(_));
    let torque_mode = matches!(setup.cascade.outer, OuterMode::Torque(_));
    let mut s = ActuatorState::at_rest(setup.initial_theta);
    let mut pwm_state = PwmState::default();
    let k_lp = 1.0 - (-dt / setup.chatter_filter).exp();
    let mut lp = [0.0f64; 3];
    let mut acc = [0.0f64; 3];
    let mut acc_n = 0u64;
    let mut lp_started = false;
    let progress_every = (n_steps / 100).max(1);
    // boxcar current sensor over one PWM period (switched bridge only)
    let box_len = if setup.pwm.mode == PwmMode::Switched {
        ((1.0 / (setup.pwm.frequency * dt)).round() as usize).max(1)
    } else {
        1
    };
    let mut boxcar = vec![0.0f64; box_len];
    let mut box_sum = 0.0f64;
    let mut box_idx = 0usize;
    for k in 0..=n_steps {
        let t = k as f64 * dt;
        // the speed reference and its derivative: the speed waveform, or the position
        // reference's derivatives as feed-forward, or none
        let (omega, accel) = if speed_mode {
            (setup.omega_ref.value(t), setup.omega_ref.derivative(t))
        } else if setup.feedforward {
            (
                setup.theta_ref.derivative(t),
                setup.theta_ref.second_derivative(t),
            )
        } else {
            (0.0, 0.0)
        };
        let r = CascadeReference {
            voltage: setup.voltage_ref.value(t),
            theta: setup.theta_ref.value(t),
            omega,
            accel,
            force: setup.force_ref.value(t),
            torque: setup.torque_ref.value(t),
        };
        let force = setup.load.force(s.joint_angle, s.joint_speed());
        let measured_current = if box_len > 1 {
            box_sum += s.current - boxcar[box_idx];
            boxcar[box_idx] = s.current;
            box_idx = (box_idx + 1) % box_len;
            box_sum / box_len as f64
        } else {
            s.current
        };
        let local = Measurement {
            theta: s.angle,
            omega: s.speed,
            current: measured_current,
            force,
        };
        let feedback = Measurement {
            theta: d_theta.push(s.angle),
            omega: d_omega.push(s.speed),
            ..local
        };
        let out = cascade.step(&r, &local, &feedback);
        let current_ref = if torque_mode {
            out.torque_current_ref
        } else {
            out.current_ref
        };
        // chattering: high-passed signals
        let x = [s.current, current_ref, out.voltage];
        if !lp_started {
            lp = x;
            lp_started = true;
        }
        for j in 0..3 {
            let hp = x[j] - lp[j];
            lp[j] += k_lp * hp;
            acc[j] += hp * hp;
        }
        acc_n += 1;
        if k % rec_every == 0 {
            trace.push_row(&[
                t,
                out.theta_ref,
                s.angle,
                r.omega,
                s.speed,
                current_ref,
                s.current,
                out.voltage,
                r.force,
                force,
                s.joint_angle,
                s.alpha(),
            ]);
            let n = acc_n as f64;
            chatter.push_row(&[
                t,
                (acc[0] / n).sqrt(),
                (acc[1] / n).sqrt(),
                (acc[2] / n).sqrt(),
            ]);
            acc = [0.0; 3];
            acc_n = 0;
        }
        if k == n_steps {
            break;
        }
        let u = setup.pwm.output(&mut pwm_state, t, dt, out.voltage);
        act.step(&mut s, u, &setup.load, t);
        if !s.is_finite() {
            return Err(ControlError::NonFinite { time: t });
        }
        if k % progress_every == 0 {
            progress(k as f64 / n_steps as f64);
        }
    }
    progress(1.0);
    Ok(SimOutput {
        trace,
        chatter,
        final_state: s,
        steps: n_steps,
    })
}
