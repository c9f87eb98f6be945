//! The closed loop of Fig. 5.1 as named, public stages (STYLE.md practice 5), each callable
//! on its own and timed by a [`StageTimer`].
//!
//! One IK tick (period `1 / ik_rate`, default 1 ms) is [`ClosedLoop::tick`]:
//! 1. [`ClosedLoop::set_targets`] (the *targets* stage, fed by a scenario planner):
//!    fingertip-centre targets and normal-force references `F*` (N) per tip;
//! 2. [`ClosedLoop::ik_stage`]: `ik_iterations` iterations of the whole-hand IK, warm-started
//!    from the joint references (or the measured joints, [`IkSeed`]); the result is projected
//!    onto the free split of each pair (`J1 = J2`), which is what the motors hold in free
//!    motion (see [`super::actuated_hand`]);
//! 3. [`ClosedLoop::reference_stage`]: joint references -> motor references (`J0* = J1* +
//!    J2*`); force references -> joint torques `tau* = J^T (F* d)` (Eq. 4.53, `d` the
//!    inward normal at the measured fingertip) -> motor torques, and the force-loop weights;
//! 4. [`ClosedLoop::plant_stage`]: `round(1 / (ik_rate plant_dt))` fine steps, each
//!    [`ClosedLoop::controller_step`] then [`ClosedLoop::actuator_step`], with
//!    [`ClosedLoop::contact_stage`] every `contact_every` fine steps;
//! 5. [`ClosedLoop::kinematics_stage`]: motors -> joints -> FK and Jacobians of the measured
//!    hand, which the next tick's reference stage (and a measured IK seed) reads.
//!
//! **Force loop on the whole hand (decision).** The chapter-4 force PID acts on one joint
//! with the lever `L` = 0.096 m: its output `theta_pid` (rad) moves the fingertip by
//! `L theta_pid` into the wall. On a finger, motor `m` receives the offset
//! `w_m theta_pid` with `w_m = L a_m / sum_k a_k^2`, `a_m` the motor-space row of
//! `d^T J_p` (how far motor `m` moves the tip along the inward normal per rad): the
//! minimum-norm motor motion that moves the tip by the same `L theta_pid` along the normal.
//! Because the PID is linear, this is done by feeding each motor's cascade the force
//! reference and measurement scaled by `w_m`. The wrist motors (on every finger's chain) get
//! no force offset; they stay on position control. Under the torque loop each motor gets
//! its `tau*` from `J^T F*` (the wrist included).
//!
//! **Fine step (decision).** The actuators use the exact zero-order-hold update, stable for
//! any step; 20 us (50 kHz) keeps the single-joint chapter-4 results (position step, force
//! hold) within a few per cent of the 5 us reference (`tests/sim_loop.rs` checks that halving
//! it changes the grasp force and knob angle by < 3 %).
//!
//! **Contacts (decision).** Contacts are updated every second fine step (25 kHz,
//! `contact_every` = 2), and between two updates each motor's load is linearised about the
//! joint-side angle where it was evaluated, with the contacts' stiffness seen by that motor
//! (`sum_t k a_{t,m}^2`, [`crate::actuation::LinearisedLoad`]). Both matter because the joint
//! side of the backlash is massless: under a load held constant, a joint that the tendon no
//! longer holds jumps across the whole play (+-0.03 rad, 3 mm at a fingertip) in one step,
//! and a wrist joint doing so moves every fingertip at once. Measured on
//! `grasp-sphere-closed` (hold from 1.4 s): contacts every 5 fine steps with held loads gave
//! a mean |F - F*| of 0.81 N with 10-13 N spikes; every step or every second step with the
//! linearised load, 0.1-0.25 N and no error above ~2 N. The contact stage (FK + Jacobians
//! of the hand, ~2.3 us) dominates the loop's cost: every second step halves it against
//! every step, with the same force band.

use super::actuated_hand::{ActuatedHand, Drive, HandActuation};
use super::fingertip_contact::{
    compute_contacts, joint_load_torques, object_wrench, ContactParams, TipContact,
};
use super::object::{Object, ObjectSpec};
use super::{check, SimError};
use crate::control::{
    Cascade, CascadeReference, CascadeSpec, CurrentSmcParams, ForcePidParams, Measurement,
    MotionMode, OuterMode, PositionSmcParams, TorquePiParams,
};
use crate::data::HandData;
use crate::error::OutOfRange;
use crate::ik::{IkMethod, IkReport, IkSettings, IkSolve, IkStatus, Targets};
use crate::kinematics::{compute_jacobians, forward_kinematics};
use crate::model::HandModel;
use nalgebra::Vector3;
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

/// Which outer loop the per-motor cascades run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum HybridMode {
    /// Position/speed/current SMC only.
    Position,
    /// Force PID on the fingertip normal force (Fig. 4.40), mapped per motor (module doc).
    Force(ForcePidParams),
    /// Torque PI on the motor current for `tau* = J^T F*` (Fig. 4.43).
    Torque(TorquePiParams),
}

/// Where each IK tick starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum IkSeed {
    /// The previous joint references (default): the IK converges on the references and the
    /// motor loops track them.
    Reference,
    /// The measured joint angles (resolved-rate style: the tip error seen by FK drives the
    /// next reference).
    Measured,
}

/// Which angle the position loop of each motor feeds back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PositionFeedback {
    /// The joint side of the backlash (the Shadow Hand's joint position sensors; for a pair,
    /// `J1 + J2`). Default: the backlash is inside the loop, so the joints, not the motors,
    /// reach the references.
    Joint,
    /// The gearbox (motor encoder) angle, as in chapter 4; the play (+-0.03 rad per joint)
    /// then stays as a joint error.
    Gearbox,
}

/// Settings of the closed loop.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSettings {
    /// IK method. Default the reduced ESDLS (Alg. 4 with the joint-limit rows of Eq.
    /// 3.84-3.86), as the issue asks; any method is selectable. The loop's IK reports its
    /// last iterate, not its best ([`IkSettings::report_last_iterate`]): ESDLS's joint-limit
    /// rows may raise the largest tip error for a step, and a one-iteration tick that handed
    /// back its best iterate would return the seed and never move.
    pub ik_method: IkMethod,
    /// IK rate, Hz. Default 1000. Range [1, 1e5].
    pub ik_rate: f64,
    /// IK iterations per tick. Default 1. Range [1, 100].
    pub ik_iterations: usize,
    /// IK warm start. Default [`IkSeed::Reference`].
    pub ik_seed: IkSeed,
    /// Largest fingertip error used per IK iteration (`dx_max`), m. Default 3.5e-3 (thesis).
    pub ik_dx_max: f64,
    /// Actuator/controller (fine) step, s. Default 2e-5. Range [1e-6, 1e-3]; the IK period must
    /// be an integer multiple of it.
    pub plant_dt: f64,
    /// Contact update every this many fine steps. Default 2 (module doc). Range [1, fine
    /// steps per tick].
    pub contact_every: usize,
    /// Position SMC of every motor (Eq. 4.45-4.48).
    pub position: PositionSmcParams,
    /// The angle the position loop feeds back. Default [`PositionFeedback::Gearbox`].
    pub position_feedback: PositionFeedback,
    /// Current SMC of every motor (Eq. 4.42-4.44).
    pub current: CurrentSmcParams,
    /// Gain of the joint-error integrator added to each motor reference, 1/s:
    /// `c += k (ref - joint) / ik_rate` at the IK rate, clamped to +-0.1 rad, frozen while the
    /// motor's fingertip is loaded (contact or `F* > 0`, where the force loop owns the
    /// error). It removes the backlash offset and the friction dead band of the gearbox-fed
    /// SMC. Default 20 (50 ms). Range [0, 1e3]; 0 disables it.
    pub joint_correction_gain: f64,
    /// Outer loop. Default force PID with the Fig. 4.41 gains except the integral gain, 12
    /// deg/(N s) instead of 1.5: here the loop samples at 1 kHz, not over the thesis's 20 ms
    /// link, and with 1.5 the integral takes seconds to cross the sheath-friction band
    /// (+-0.07 N m, about +-0.7 N at a 0.1 m lever), so a tip could rest at 0.5 N for the
    /// whole hold (measured on `grasp-sphere-closed`: MF at 0.53 N with 1.5, 0.85 N with 12).
    pub hybrid: HybridMode,
    /// ZOH period of the outer force/torque loop, s. Default 1e-3 (the IK rate: one machine,
    /// no 20 ms link). Range [plant_dt, 1].
    pub outer_sample: f64,
    /// Reference lever `L` of the force-loop mapping, m. Default 0.096 (the FFJ3 finger of
    /// chapter 4, for which the PID gains were tuned). Range (0, 1].
    pub force_lever: f64,
    /// Fingertip contact parameters.
    pub contact: ContactParams,
    /// Per-motor actuator parameters and the pair split.
    pub actuation: HandActuation,
}

impl Default for LoopSettings {
    fn default() -> Self {
        Self {
            ik_method: IkMethod::from_name("reduced-esdls").expect("built-in method"),
            ik_rate: 1000.0,
            ik_iterations: 1,
            ik_seed: IkSeed::Reference,
            ik_dx_max: 3.5e-3,
            plant_dt: 2e-5,
            contact_every: 2,
            position: PositionSmcParams::default(),
            position_feedback: PositionFeedback::Gearbox,
            joint_correction_gain: 20.0,
            current: CurrentSmcParams::default(),
            hybrid: HybridMode::Force(ForcePidParams {
                ki: 12.0,
                ..ForcePidParams::default()
            }),
            outer_sample: 1e-3,
            force_lever: 0.096,
            contact: ContactParams::default(),
            actuation: HandActuation::default(),
        }
    }
}

impl LoopSettings {
    /// Fine steps per IK tick.
    pub fn substeps(&self) -> usize {
        (1.0 / (self.ik_rate * self.plant_dt)).round().max(1.0) as usize
    }

    /// Checks every range and that the IK period is a whole number of fine steps.
    pub fn validate(&self) -> Result<(), SimError> {
        self.ik_method.validate()?;
        check("ik_rate", self.ik_rate, 1.0, 1e5, false, "[1, 1e5] Hz")?;
        check(
            "ik_iterations",
            self.ik_iterations as f64,
            1.0,
            100.0,
            false,
            "[1, 100]",
        )?;
        check("ik_dx_max", self.ik_dx_max, 0.0, 1.0, true, "(0, 1] m")?;
        check(
            "plant_dt",
            self.plant_dt,
            1e-6,
            1e-3,
            false,
            "[1e-6, 1e-3] s",
        )?;
        let n = self.substeps();
        let period = 1.0 / self.ik_rate;
        if ((n as f64) * self.plant_dt - period).abs() > 1e-6 * period || self.plant_dt > period {
            let divisor = "a divisor of the IK period 1 / ik_rate";
            return Err(OutOfRange::condition("plant_dt", self.plant_dt, divisor).into());
        }
        check(
            "contact_every",
            self.contact_every as f64,
            1.0,
            n as f64,
            false,
            "[1, fine steps per IK tick]",
        )?;
        check(
            "outer_sample",
            self.outer_sample,
            self.plant_dt * (1.0 - 1e-9),
            1.0,
            false,
            "[plant_dt, 1] s",
        )?;
        check(
            "joint_correction_gain",
            self.joint_correction_gain,
            0.0,
            1e3,
            false,
            "[0, 1e3] 1/s",
        )?;
        check("force_lever", self.force_lever, 0.0, 1.0, true, "(0, 1] m")?;
        self.contact.validate()?;
        self.actuation.validate()
    }

    fn cascade_spec(&self) -> CascadeSpec {
        CascadeSpec {
            motion: MotionMode::Position(self.position),
            current: self.current,
            outer: match self.hybrid {
                HybridMode::Position => OuterMode::None,
                HybridMode::Force(p) => OuterMode::Force(p),
                HybridMode::Torque(p) => OuterMode::Torque(p),
            },
            sample_motion: 0.0,
            sample_current: 0.0,
            sample_outer: self.outer_sample,
        }
    }
}

/// What the last IK tick did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkTick {
    /// Iterations taken.
    pub iterations: usize,
    /// Largest tip error of the IK's own iterate (references, not the measured hand), m.
    pub max_error: f64,
    /// How it ended.
    pub status: IkStatus,
}

/// The whole hand in one loop. Every buffer is sized in [`ClosedLoop::new`]; the fine-step
/// stages allocate nothing (the IK stage allocates its small report, from [`IkSolve::solve`]).
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// The hand model.
    pub model: HandModel,
    /// Settings (validated).
    pub settings: LoopSettings,
    /// FK and Jacobians of the measured configuration, written by `contact_stage` and
    /// `kinematics_stage`.
    pub data: HandData,
    ik: IkSolve,
    targets: Targets,
    /// The motors.
    pub hand: ActuatedHand,
    cascades: Vec<Cascade>,
    /// The object and its state.
    pub object: Object,
    /// `(n_tips)` contact states, written by `contact_stage`.
    pub contacts: Vec<TipContact>,
    /// External push on the object (sphere), N, world frame; set by the scenario.
    pub push: Vector3<f64>,
    /// `(n_tips)` m: fingertip-centre targets, set by `set_targets`.
    pub tip_targets: Vec<Vector3<f64>>,
    /// `(n_tips)` N: normal-force references, set by `set_targets`.
    pub force_ref: Vec<f64>,
    /// `(n)` rad: joint references, written by `ik_stage`.
    pub q_ref: Vec<f64>,
    /// `(n)` rad: measured joint angles, written by `contact_stage` / `kinematics_stage`.
    pub q: Vec<f64>,
    /// `(n)` rad/s: joint speeds from the actuators, written by `contact_stage`.
    pub qdot: Vec<f64>,
    /// `(20)` rad: motor references, written by `reference_stage`.
    pub motor_ref: Vec<f64>,
    /// `(20)` rad: joint-error integrator added to the motor references (reference stage).
    pub motor_correction: Vec<f64>,
    /// `(20)` N m: motor torque references `J^T F*`, written by `reference_stage`.
    pub motor_torque_ref: Vec<f64>,
    /// `(20)`: force-loop weights `w_m` (0 for the wrist), written by `reference_stage`.
    pub motor_force_weight: Vec<f64>,
    /// `(20)` V: voltage commands, written by `controller_step`.
    pub voltage: Vec<f64>,
    /// `(20)` rad: outer-loop offsets added to the position references.
    pub offset: Vec<f64>,
    /// `(20)` N m: motor load torques from the contacts, written by `contact_stage`.
    pub motor_load: Vec<f64>,
    /// `(20)` N m/rad: the contacts' stiffness seen by each motor, `sum_t k a_{t,m}^2` over
    /// the touching tips (`a_{t,m}` the motor-space row of `n_t^T J_t`), written by
    /// `contact_stage`: the motor's load is linearised with it between contact updates.
    pub motor_load_stiffness: Vec<f64>,
    /// `(20)` rad: joint-side angle of each motor where `motor_load` was evaluated.
    motor_load_angle: Vec<f64>,
    /// `(n)` N m: joint load torques from the contacts, written by `contact_stage`.
    pub joint_load: Vec<f64>,
    split_k: Vec<f64>,
    row: Vec<f64>,
    mrow: Vec<f64>,
    /// The last IK tick.
    pub ik_last: IkTick,
    /// The IK stage's report, reused every tick (allocation-free solves).
    ik_report: IkReport,
    /// The stage timer.
    pub timer: StageTimer,
    /// Simulated time, s.
    pub time: f64,
    substeps: usize,
    fine_count: u64,
    contact_dt: f64,
}

impl ClosedLoop {
    /// Builds the loop for `model` (the Shadow Hand's joints), the object, and the initial
    /// configuration `q0` (`(n)` rad; motors at rest there, references = `q0` projected onto
    /// the free split).
    pub fn new(
        model: HandModel,
        settings: LoopSettings,
        object: ObjectSpec,
        q0: &[f64],
    ) -> Result<Self, SimError> {
        settings.validate()?;
        crate::kinematics::check_configuration(&model, q0)?;
        let n = model.dof();
        let nt = model.n_tips();
        let mut hand = ActuatedHand::new(&model, &settings.actuation, settings.plant_dt)?;
        let spec = settings.cascade_spec();
        let cascades = settings
            .actuation
            .motors
            .iter()
            .map(|p| Cascade::new(&spec, p, settings.plant_dt))
            .collect::<Result<Vec<_>, _>>()?;
        let ik_settings = IkSettings {
            max_iterations: settings.ik_iterations,
            dx_max: settings.ik_dx_max,
            tolerance: 1e-5,
            report_last_iterate: true,
            ..IkSettings::default()
        };
        let ik = IkSolve::new(&model, settings.ik_method, ik_settings)?;
        let mut q_ref = q0.to_vec();
        crate::kinematics::clamp_to_limits(&model, &mut q_ref);
        hand.project_free_split(&mut q_ref);
        hand.reset(&q_ref);
        let m = hand.len();
        let mut data = HandData::new(&model);
        forward_kinematics(&model, &mut data, &q_ref)?;
        compute_jacobians(&model, &mut data);
        let tip_targets = (0..nt).map(|t| data.tip_position(t)).collect();
        let mut targets = Targets::new(&model);
        for t in 0..nt {
            let p = data.tip_position(t);
            targets.set(&model, &model.tip_names()[t], [p.x, p.y, p.z])?;
        }
        let substeps = settings.substeps();
        let contact_dt = settings.plant_dt * settings.contact_every as f64;
        let mut out = Self {
            object: Object::new(object)?,
            contacts: vec![TipContact::default(); nt],
            push: Vector3::zeros(),
            tip_targets,
            force_ref: vec![0.0; nt],
            q: q_ref.clone(),
            qdot: vec![0.0; n],
            q_ref,
            motor_ref: vec![0.0; m],
            motor_torque_ref: vec![0.0; m],
            motor_correction: vec![0.0; m],
            motor_force_weight: vec![0.0; m],
            voltage: vec![0.0; m],
            offset: vec![0.0; m],
            motor_load: vec![0.0; m],
            motor_load_stiffness: vec![0.0; m],
            motor_load_angle: vec![0.0; m],
            joint_load: vec![0.0; n],
            split_k: vec![0.0; m],
            row: vec![0.0; n],
            mrow: vec![0.0; m],
            ik_report: IkReport::empty(),
            ik_last: IkTick {
                iterations: 0,
                max_error: 0.0,
                status: IkStatus::Converged,
            },
            timer: StageTimer::default(),
            time: 0.0,
            substeps,
            fine_count: 0,
            contact_dt,
            model,
            settings,
            data,
            ik,
            targets,
            hand,
            cascades,
        };
        out.hand.motor_references(&out.q_ref, &mut out.motor_ref);
        Ok(out)
    }

    /// Fine steps per tick.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// The IK period, s.
    pub fn period(&self) -> f64 {
        self.substeps as f64 * self.settings.plant_dt
    }

    /// **Targets stage**: fingertip-centre targets (`(n_tips)` m) and normal-force
    /// references (`(n_tips)` N, >= 0).
    ///
    /// # Errors
    /// [`SimError::Input`] for a non-finite target; [`SimError::OutOfRange`] for a negative or
    /// non-finite force.
    pub fn set_targets(
        &mut self,
        targets: &[Vector3<f64>],
        forces: &[f64],
    ) -> Result<(), SimError> {
        let start = Instant::now();
        for t in 0..self.model.n_tips() {
            let p = targets[t];
            self.targets
                .set(&self.model, &self.model.tip_names()[t], [p.x, p.y, p.z])?;
            check("force reference", forces[t], 0.0, 1e3, false, "[0, 1e3] N")?;
            self.tip_targets[t] = p;
            self.force_ref[t] = forces[t];
        }
        self.timer.record(Stage::Targets, start);
        Ok(())
    }

    /// **IK stage**: `ik_iterations` iterations from the seed, then the free-split projection.
    pub fn ik_stage(&mut self) -> Result<IkTick, SimError> {
        let start = Instant::now();
        let seed = match self.settings.ik_seed {
            IkSeed::Reference => &self.q_ref,
            IkSeed::Measured => &self.q,
        };
        self.ik
            .solve_into(&self.model, &self.targets, Some(seed), &mut self.ik_report)?;
        self.q_ref.copy_from_slice(&self.ik_report.q);
        self.hand.project_free_split(&mut self.q_ref);
        self.ik_last = IkTick {
            iterations: self.ik_report.iterations,
            max_error: self.ik_report.max_error,
            status: self.ik_report.status,
        };
        self.timer.record(Stage::Ik, start);
        Ok(self.ik_last)
    }

    /// **Reference stage**: motor references, `tau* = J^T (F* d)` per motor and the force
    /// weights (module doc). Reads `data` (the measured hand).
    pub fn reference_stage(&mut self) {
        let start = Instant::now();
        self.hand.motor_references(&self.q_ref, &mut self.motor_ref);
        // slow joint-error integrator (backlash and friction dead band), frozen under load
        let k_c = self.settings.joint_correction_gain / self.settings.ik_rate;
        if k_c > 0.0 {
            for m in 0..self.hand.len() {
                let loaded = match self.hand.motors[m].tip {
                    Some(t) => self.contacts[t].active || self.force_ref[t] > 0.0,
                    None => false,
                };
                if !loaded {
                    let joint = self.hand.states[m].joint_angle;
                    let e = self.motor_ref[m] - joint;
                    self.motor_correction[m] =
                        (self.motor_correction[m] + k_c * e).clamp(-0.1, 0.1);
                }
                self.motor_ref[m] += self.motor_correction[m];
            }
        }
        self.motor_torque_ref.fill(0.0);
        self.motor_force_weight.fill(0.0);
        let n = self.model.dof();
        let lever = self.settings.force_lever;
        for t in 0..self.model.n_tips() {
            let p = self.data.tip_position(t);
            // inward direction: towards the object (the contact normal reversed)
            let d = match self.object.surface(&p) {
                Some(s) => -s.normal,
                None => continue,
            };
            for j in 0..n {
                let mut a = 0.0;
                for k in 0..3 {
                    a += self.data.jacobian_position[(3 * t + k, j)] * d[k];
                }
                self.row[j] = a;
            }
            self.hand.motor_row(&self.row, &mut self.mrow);
            let mut norm2 = 0.0;
            for (m, spec) in self.hand.motors.iter().enumerate() {
                if spec.tip == Some(t) {
                    norm2 += self.mrow[m] * self.mrow[m];
                }
            }
            for (m, spec) in self.hand.motors.iter().enumerate() {
                match spec.tip {
                    Some(tip) if tip == t => {
                        self.motor_torque_ref[m] += self.mrow[m] * self.force_ref[t];
                        if norm2 > 1e-12 {
                            self.motor_force_weight[m] = lever * self.mrow[m] / norm2;
                        }
                    }
                    None => self.motor_torque_ref[m] += self.mrow[m] * self.force_ref[t],
                    _ => {}
                }
            }
        }
        self.timer.record(Stage::Reference, start);
    }

    /// **Controller step** (one fine step, all motors): each motor's cascade from its
    /// reference and its measurement (gearbox angle and speed, current, weighted fingertip
    /// force).
    #[inline]
    pub fn controller_step(&mut self) {
        let start = Instant::now();
        for m in 0..self.hand.len() {
            let s = &self.hand.states[m];
            let w = self.motor_force_weight[m];
            let (f_meas, f_ref) = match self.hand.motors[m].tip {
                Some(t) => (self.contacts[t].normal_force, self.force_ref[t]),
                None => (0.0, 0.0),
            };
            let local = Measurement {
                theta: s.angle,
                omega: s.speed,
                current: s.current,
                force: w * f_meas,
            };
            let r = CascadeReference {
                theta: self.motor_ref[m],
                force: w * f_ref,
                torque: self.motor_torque_ref[m],
                ..CascadeReference::default()
            };
            let feedback = match self.settings.position_feedback {
                PositionFeedback::Joint => Measurement {
                    theta: s.joint_angle,
                    omega: s.joint_speed(),
                    ..local
                },
                PositionFeedback::Gearbox => local,
            };
            let out = self.cascades[m].step(&r, &local, &feedback);
            self.voltage[m] = out.voltage;
            self.offset[m] = out.offset;
        }
        self.timer.record(Stage::Controller, start);
    }

    /// **Actuator step** (one fine step, all motors) with the held contact loads.
    #[inline]
    pub fn actuator_step(&mut self) {
        let start = Instant::now();
        for m in 0..self.hand.len() {
            self.hand.step_motor(
                m,
                self.voltage[m],
                self.motor_load[m],
                self.motor_load_stiffness[m],
                self.motor_load_angle[m],
            );
        }
        self.fine_count += 1;
        self.time = self.fine_count as f64 * self.settings.plant_dt;
        self.timer.record(Stage::Actuator, start);
    }

    /// **Contact stage**: motors -> joints, FK + Jacobians, fingertip contacts, joint and
    /// motor load torques (`tau = -J^T F`), pair splits, object dynamics over one contact
    /// period.
    pub fn contact_stage(&mut self) -> Result<(), SimError> {
        let start = Instant::now();
        self.hand.joint_angles(&mut self.q);
        let h = self.contact_dt;
        self.hand.joint_speeds(&mut self.qdot);
        forward_kinematics(&self.model, &mut self.data, &self.q)?;
        compute_jacobians(&self.model, &mut self.data);
        compute_contacts(
            &self.settings.contact,
            &self.object,
            &self.data,
            &self.qdot,
            &mut self.contacts,
        );
        joint_load_torques(&self.data, &self.contacts, &mut self.joint_load);
        let k = self.settings.contact.stiffness;
        for (m, spec) in self.hand.motors.iter().enumerate() {
            self.split_k[m] = 0.0;
            if let (Drive::Coupled { distal, middle }, Some(t)) = (spec.drive, spec.tip) {
                let c = &self.contacts[t];
                if c.active {
                    let mut a = 0.0;
                    for r in 0..3 {
                        a += c.normal[r]
                            * (self.data.jacobian_position[(3 * t + r, distal)]
                                - self.data.jacobian_position[(3 * t + r, middle)]);
                    }
                    self.split_k[m] = k * a * a;
                }
            }
        }
        self.hand.update_splits(&self.joint_load, &self.split_k);
        self.hand
            .motor_loads(&self.joint_load, &mut self.motor_load);
        // the contacts' stiffness in motor space, for the load's linearisation
        self.motor_load_stiffness.fill(0.0);
        let n = self.model.dof();
        for t in 0..self.model.n_tips() {
            let c = &self.contacts[t];
            if !c.active {
                continue;
            }
            for j in 0..n {
                let mut a = 0.0;
                for r in 0..3 {
                    a += c.normal[r] * self.data.jacobian_position[(3 * t + r, j)];
                }
                self.row[j] = a;
            }
            self.hand.motor_row(&self.row, &mut self.mrow);
            for (ks, a) in self.motor_load_stiffness.iter_mut().zip(&self.mrow) {
                *ks += k * a * a;
            }
        }
        for (m, s) in self.hand.states.iter().enumerate() {
            self.motor_load_angle[m] = s.joint_angle;
        }
        let (force, torque) = object_wrench(&self.object, &self.contacts);
        self.object.step(h, &force, torque, &self.push);
        self.timer.record(Stage::Contact, start);
        Ok(())
    }

    /// **Plant stage**: the fine steps of one IK period (controllers, actuators, contacts).
    ///
    /// # Errors
    /// [`SimError::NonFinite`] if a motor state stops being finite.
    pub fn plant_stage(&mut self) -> Result<(), SimError> {
        let every = self.settings.contact_every as u64;
        for _ in 0..self.substeps {
            if self.fine_count % every == 0 {
                self.contact_stage()?;
            }
            self.controller_step();
            self.actuator_step();
        }
        if let Some(m) = self.hand.states.iter().position(|s| !s.is_finite()) {
            let _ = m;
            return Err(SimError::NonFinite {
                time: self.time,
                what: "actuator state",
            });
        }
        if !(self.object.angle.is_finite() && self.object.position.iter().all(|v| v.is_finite())) {
            return Err(SimError::NonFinite {
                time: self.time,
                what: "object state",
            });
        }
        Ok(())
    }

    /// **Kinematics stage**: joints from the motors, FK and Jacobians of the measured hand.
    pub fn kinematics_stage(&mut self) -> Result<(), SimError> {
        let start = Instant::now();
        self.hand.joint_angles(&mut self.q);
        forward_kinematics(&self.model, &mut self.data, &self.q)?;
        compute_jacobians(&self.model, &mut self.data);
        self.timer.record(Stage::Kinematics, start);
        Ok(())
    }

    /// One IK tick: IK, references, plant, kinematics (call [`Self::set_targets`] first).
    pub fn tick(&mut self) -> Result<(), SimError> {
        self.ik_stage()?;
        self.reference_stage();
        self.plant_stage()?;
        self.kinematics_stage()
    }

    /// Measured fingertip-centre position of tip `t`, m.
    pub fn tip_position(&self, t: usize) -> Vector3<f64> {
        self.data.tip_position(t)
    }

    /// Largest `J1 - J2` over the pairs of the measured hand, rad (<= 0 when the coupling
    /// holds).
    pub fn max_coupling_violation(&self) -> f64 {
        let mut worst = f64::NEG_INFINITY;
        for spec in &self.hand.motors {
            if let Drive::Coupled { distal, middle } = spec.drive {
                worst = worst.max(self.q[distal] - self.q[middle]);
            }
        }
        worst
    }
}
