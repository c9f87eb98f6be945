//! The closed loop's data, split as a simulator splits its model from its data:
//!
//! - [`LoopModel`]: what the loop *is*, fixed by [`ClosedLoop::new`] (the hand model, the
//!   validated [`LoopSettings`], the step counts derived from them); read through
//!   [`ClosedLoop::model`];
//! - [`LoopState`]: what the loop *does*, the quantities each stage writes and a user reads
//!   (joint angles and references, motor commands, contacts, the object, time), and the
//!   inputs a scenario writes (fingertip targets and force references through
//!   [`ClosedLoop::set_targets`], the push on the object); public as [`ClosedLoop::state`];
//! - a private workspace: the IK solver and the 20 motor cascades (with the internal state
//!   they carry from tick to tick: warm starts, integrators, samplers) and preallocated
//!   scratch rows.
//!
//! The stages themselves are in [`super::stages`].

use super::actuated_hand::{ActuatedHand, Drive};
use super::fingertip_contact::TipContact;
use super::loop_settings::{JointSideModel, LoopSettings};
use super::object::{Object, ObjectSpec};
use super::stage_timer::StageTimer;
use super::SimError;
use crate::control::Cascade;
use crate::data::HandData;
use crate::ik::{IkReport, IkSettings, IkSolve, IkStatus, Targets};
use crate::kinematics::{compute_jacobians, forward_kinematics};
use crate::model::HandModel;
use nalgebra::Vector3;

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

/// What the loop is: fixed by [`ClosedLoop::new`].
#[derive(Debug, Clone)]
pub struct LoopModel {
    /// The hand model (the Shadow Hand's joints).
    pub hand: HandModel,
    /// The settings, validated.
    pub settings: LoopSettings,
    /// Fine steps per IK tick, `round(1 / (ik_rate plant_dt))`.
    pub substeps: usize,
    /// Contact update period `plant_dt contact_every`, s: the step of the object dynamics.
    pub contact_dt: f64,
}

impl LoopModel {
    /// The IK period `substeps plant_dt`, s.
    pub fn period(&self) -> f64 {
        self.substeps as f64 * self.settings.plant_dt
    }
}

/// What the loop does: every quantity a stage writes, and the scenario's inputs. Vectors are
/// sized in [`ClosedLoop::new`]: `n` joints, `n_tips` fingertips, 20 motors.
#[derive(Debug, Clone)]
pub struct LoopState {
    /// Simulated time, s: fine steps taken times `plant_dt`, written by `actuator_step` (the
    /// fine-step count is the clock: a value written here lasts until the next fine step).
    pub time: f64,
    /// Fine steps taken, counted by `actuator_step` (the contact stage runs when it is a
    /// multiple of `contact_every`).
    fine_steps: u64,
    /// `(n_tips)` m, world frame: fingertip-centre targets, set by `set_targets`.
    pub tip_targets: Vec<Vector3<f64>>,
    /// `(n_tips)` N: normal-force references `F*`, set by `set_targets`.
    pub force_ref: Vec<f64>,
    /// `(n_tips)` N: the force references of the last IK tick (the hybrid task's feed-forward).
    pub force_ref_last: Vec<f64>,
    /// N, world frame: external push on the object (a sphere), set by the scenario; applied by
    /// `contact_stage`.
    pub push: Vector3<f64>,
    /// `(n)` rad: joint references, written by `ik_stage` (projected onto the free split).
    pub q_ref: Vec<f64>,
    /// The last IK tick, written by `ik_stage`.
    pub ik_last: IkTick,
    /// `(n)` rad: measured joint angles, written by `contact_stage` and `kinematics_stage`.
    pub q: Vec<f64>,
    /// `(n)` rad/s: joint speeds from the actuators, written by `contact_stage`.
    pub qdot: Vec<f64>,
    /// FK and Jacobians of the measured configuration `q`, written by `contact_stage` and
    /// `kinematics_stage`; read by `reference_stage`.
    pub data: HandData,
    /// The 20 motors: their map onto the joints and their actuators (fixed), and their states
    /// (`states`: gearbox angle and speed, joint side of the backlash, current; the pair
    /// splits), advanced by `actuator_step` and, for the splits, `contact_stage`.
    pub actuated: ActuatedHand,
    /// `(20)` rad: motor references, written by `reference_stage` (joint-error correction
    /// included).
    pub motor_ref: Vec<f64>,
    /// `(20)` rad: the joint-error integrator added to the motor references, written by
    /// `reference_stage`.
    pub motor_correction: Vec<f64>,
    /// `(20)` N m: motor torque references `J^T F*`, written by `reference_stage`.
    pub motor_torque_ref: Vec<f64>,
    /// `(20)`: force-loop weights `w_m` (0 for the wrist), written by `reference_stage`.
    pub motor_force_weight: Vec<f64>,
    /// `(20)` V: voltage commands, written by `controller_step`.
    pub voltage: Vec<f64>,
    /// `(20)` rad: outer-loop offsets added to the position references, written by
    /// `controller_step`.
    pub offset: Vec<f64>,
    /// `(n_tips)` contact states, written by `contact_stage`.
    pub contacts: Vec<TipContact>,
    /// `(n)` N m: joint load torques from the contacts (`tau = -J^T F`), written by
    /// `contact_stage`.
    pub joint_load: Vec<f64>,
    /// `(20)` N m: motor load torques from the contacts, written by `contact_stage`.
    pub motor_load: Vec<f64>,
    /// `(20)` N m/rad: the contacts' stiffness seen by each motor, `sum_t k a_{t,m}^2` over
    /// the touching tips (`a_{t,m}` the motor-space row of `n_t^T J_t`), written by
    /// `contact_stage`: the motor's load is linearised with it between contact updates.
    pub motor_load_stiffness: Vec<f64>,
    /// `(20)` rad: joint-side angle of each motor where `motor_load` was evaluated, written by
    /// `contact_stage`.
    pub motor_load_angle: Vec<f64>,
    /// The object and its state (position and velocity, or angle and speed), advanced by
    /// `contact_stage`.
    pub object: Object,
}

impl LoopState {
    /// Fine steps taken since the start.
    pub fn fine_steps(&self) -> u64 {
        self.fine_steps
    }

    /// Counts one fine step and sets [`Self::time`] from the count.
    #[inline]
    pub(super) fn advance_fine_step(&mut self, plant_dt: f64) {
        self.fine_steps += 1;
        self.time = self.fine_steps as f64 * plant_dt;
    }

    /// Measured fingertip-centre position of tip `t`, m, world frame.
    pub fn tip_position(&self, t: usize) -> Vector3<f64> {
        self.data.tip_position(t)
    }

    /// Largest `J1 - J2` over the pairs of the measured hand, rad (<= 0 when the coupling
    /// holds).
    pub fn max_coupling_violation(&self) -> f64 {
        let mut worst = f64::NEG_INFINITY;
        for spec in &self.actuated.motors {
            if let Drive::Coupled { distal, middle } = spec.drive {
                worst = worst.max(self.q[distal] - self.q[middle]);
            }
        }
        worst
    }
}

/// The loop's private parts: solvers and controllers with their internal state, and scratch.
#[derive(Debug, Clone)]
pub(super) struct LoopWorkspace {
    /// The whole-hand IK, `ik_iterations` per tick.
    pub(super) ik: IkSolve,
    /// The IK's targets, copied from [`LoopState::tip_targets`] by `set_targets`.
    pub(super) ik_targets: Targets,
    /// The IK stage's report, reused every tick (allocation-free solves).
    pub(super) ik_report: IkReport,
    /// FK of the IK's seed, for the hybrid task's tangential targets (`ik_stage`).
    pub(super) seed_data: HandData,
    /// FK of the held configuration, for the tangential hold (`ik_stage`).
    pub(super) held_data: HandData,
    /// `(n)` rad: the held configuration (`ik_stage`).
    pub(super) q_held: Vec<f64>,
    /// `(20)` rad: the motors' motion from their references to the held tip (`ik_stage`).
    pub(super) motor_motion: Vec<f64>,
    /// `(20)` per-motor cascades (their integrators and samplers), stepped by
    /// `controller_step`.
    pub(super) cascades: Vec<Cascade>,
    /// `(20)` N m/rad: contact stiffness along each pair's split direction (`contact_stage`).
    pub(super) split_stiffness: Vec<f64>,
    /// `(20)` N m s/rad: contact damping along each pair's split direction.
    pub(super) split_damping: Vec<f64>,
    /// `(n)`: one fingertip's `d^T J_p` row (`reference_stage`, `contact_stage`).
    pub(super) joint_row: Vec<f64>,
    /// `(20)`: the same row in motor space.
    pub(super) motor_row: Vec<f64>,
    /// `(n_motors)`: each motor's share `r_m^2 / |r|^2` of its tip's inward motor row (0 for a
    /// motor whose tip is not at the object), for the joint-error integrator.
    pub(super) motor_force_share: Vec<f64>,
    /// `(20)` rad: each motor's joint error for the integrator, and its play (`reference_stage`).
    pub(super) joint_error: Vec<f64>,
    pub(super) play: Vec<f64>,
    /// `(n_tips)` rad: the joint error's component along each tip's unit inward motor row.
    pub(super) tip_error_row: Vec<f64>,
    /// `(n_motors)`: the motor's tip has more motors than its contact point's 3 coordinates
    /// (the thumb), for the play compensation under load.
    pub(super) motor_on_redundant_chain: Vec<bool>,
}

/// The whole hand in one loop: the model, the state and the workspace, and the stages that
/// advance them ([`super::stages`]). Every buffer is sized in [`ClosedLoop::new`]; a tick
/// allocates nothing.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    pub(super) model: LoopModel,
    /// The state: what the stages write and a user reads; the scenario's inputs.
    pub state: LoopState,
    pub(super) work: LoopWorkspace,
    /// The stage timer.
    pub timer: StageTimer,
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
        let actuation = match settings.joint_side {
            JointSideModel::Massless => settings.actuation.clone(),
            JointSideModel::LinkInertia => settings.actuation.with_link_inertia(&model)?,
        };
        let mut actuated = ActuatedHand::new(&model, &actuation, settings.plant_dt)?;
        let spec = settings.cascade_spec();
        // the controllers' nominal model is the plant's, joint side included
        let cascades = actuation
            .motors
            .iter()
            .map(|p| Cascade::new(&spec, p, settings.plant_dt))
            .collect::<Result<Vec<_>, _>>()?;
        let ik_settings = IkSettings {
            max_iterations: settings.ik_iterations,
            dx_max: settings.ik_dx_max,
            tolerance: 1e-5,
            report_last_iterate: true,
            // the thesis's fixed clamps: the loop's reference moves as in the thesis
            ..IkSettings::thesis()
        };
        let ik = IkSolve::new(&model, settings.ik_method, ik_settings)?;
        let mut q_ref = q0.to_vec();
        crate::kinematics::clamp_to_limits(&model, &mut q_ref);
        actuated.project_free_split(&mut q_ref);
        actuated.reset(&q_ref);
        let m = actuated.len();
        let mut data = HandData::new(&model);
        forward_kinematics(&model, &mut data, &q_ref)?;
        compute_jacobians(&model, &mut data);
        let tip_targets = (0..nt).map(|t| data.tip_position(t)).collect();
        let mut ik_targets = Targets::new(&model);
        for t in 0..nt {
            let p = data.tip_position(t);
            ik_targets.set(&model, &model.tip_names()[t], [p.x, p.y, p.z])?;
        }
        let substeps = settings.substeps();
        let contact_dt = settings.plant_dt * settings.contact_every as f64;
        let motor_on_redundant_chain = (0..m)
            .map(|k| match actuated.motors[k].tip {
                Some(t) => actuated.motors.iter().filter(|x| x.tip == Some(t)).count() > 3,
                None => false,
            })
            .collect();
        let mut motor_ref = vec![0.0; m];
        actuated.motor_references(&q_ref, &mut motor_ref);
        Ok(Self {
            state: LoopState {
                time: 0.0,
                fine_steps: 0,
                tip_targets,
                force_ref: vec![0.0; nt],
                force_ref_last: vec![0.0; nt],
                push: Vector3::zeros(),
                q: q_ref.clone(),
                qdot: vec![0.0; n],
                q_ref,
                ik_last: IkTick {
                    iterations: 0,
                    max_error: 0.0,
                    status: IkStatus::Converged,
                },
                data,
                actuated,
                motor_ref,
                motor_correction: vec![0.0; m],
                motor_torque_ref: vec![0.0; m],
                motor_force_weight: vec![0.0; m],
                voltage: vec![0.0; m],
                offset: vec![0.0; m],
                contacts: vec![TipContact::default(); nt],
                joint_load: vec![0.0; n],
                motor_load: vec![0.0; m],
                motor_load_stiffness: vec![0.0; m],
                motor_load_angle: vec![0.0; m],
                object: Object::new(object)?,
            },
            work: LoopWorkspace {
                ik,
                ik_targets,
                ik_report: IkReport::empty(),
                seed_data: HandData::new(&model),
                held_data: HandData::new(&model),
                q_held: vec![0.0; n],
                motor_motion: vec![0.0; m],
                cascades,
                split_stiffness: vec![0.0; m],
                split_damping: vec![0.0; m],
                joint_row: vec![0.0; n],
                motor_row: vec![0.0; m],
                motor_force_share: vec![0.0; m],
                motor_on_redundant_chain,
                joint_error: vec![0.0; m],
                play: vec![0.0; m],
                tip_error_row: vec![0.0; nt],
            },
            model: LoopModel {
                hand: model,
                settings,
                substeps,
                contact_dt,
            },
            timer: StageTimer::default(),
        })
    }

    /// The model: the hand, the settings and the step counts.
    pub fn model(&self) -> &LoopModel {
        &self.model
    }
}
