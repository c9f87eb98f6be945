//! The closed loop of Fig. 5.1 as named, public stages, each callable
//! on its own and timed by a [`super::StageTimer`].
//!
//! One IK tick (period `1 / ik_rate`, default 1 ms) is [`ClosedLoop::tick`]:
//! 1. [`ClosedLoop::set_targets`] (the *targets* stage, fed by a scenario planner):
//!    fingertip-centre targets and normal-force references `F*` (N) per tip;
//! 2. [`ClosedLoop::ik_stage`]: `ik_iterations` iterations of the whole-hand IK, warm-started
//!    from the joint references (or the measured joints, [`IkSeed`]), a tip in force control
//!    tracked in its contact's tangent plane only ([`tangential_target`]), optionally held
//!    there on the commanded or measured tip ([`super::TangentialHold`]); the step from the last
//!    references is scaled so that no joint reference moves faster than the model's velocity
//!    limit ([`speed_scale`], docs/DESIGN.md section 10); the result is projected onto the free
//!    split of each pair (`J1 = J2`), which is what the motors hold in free motion (see
//!    [`super::actuated_hand`]);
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
//! hold) within a few per cent of the 5 us reference, and halving it changes the grasp force
//! and the knob angle by < 3 % (docs/BENCHMARKS.md section 11).
//!
//! **Contacts (decision).** Contacts are updated every second fine step (25 kHz,
//! `contact_every` = 2), and between two updates each motor's load is linearised about the
//! joint-side angle where it was evaluated, with the contacts' stiffness seen by that motor
//! (`sum_t k a_{t,m}^2`, [`crate::actuation::LinearisedLoad`]). Both matter most for a
//! massless joint side of the backlash ([`super::JointSideModel::Massless`]): under a load
//! held constant, a joint that the tendon no longer holds jumps across the whole play
//! (+-0.03 rad, 3 mm at a fingertip) in one step, and a wrist joint doing so moves every
//! fingertip at once; held loads over several fine steps make the grasp force spike. With
//! the links' inertia (default, docs/DESIGN.md section 12) the linearised load is what the
//! free joint side is integrated against. The contact stage (FK + Jacobians of the hand)
//! dominates the loop's cost: every second step halves it against every step, with the same
//! force band (docs/BENCHMARKS.md sections 10-11).
//!
//! The loop's data (model, state, workspace) is in [`super::closed_loop`].

use super::actuated_hand::Drive;
use super::closed_loop::{ClosedLoop, IkTick};
use super::fingertip_contact::{compute_contacts, joint_load_torques, object_wrench};
use super::loop_settings::{IkSeed, PositionFeedback, TangentialHold};
use super::stage_timer::Stage;
use super::{check, SimError};
use crate::control::{CascadeReference, Measurement};
use crate::kinematics::{compute_jacobians, forward_kinematics};
use nalgebra::Vector3;
use std::time::Instant;

/// Largest joint-error correction of a motor, rad (the clamp of the integrator).
const CORRECTION_LIMIT: f64 = 0.1;

/// The factor in (0, 1] that keeps the step from `from` to `to` within the velocity limits
/// over one period: `min(1, min_j v_j T / |to_j - from_j|)`. The whole step is scaled, so its
/// direction (the IK's combination of the tips' motions) is kept; the averaging of the free
/// split afterwards cannot make a joint faster than the faster of its pair.
pub fn speed_scale(from: &[f64], to: &[f64], velocity: &[f64], period: f64) -> f64 {
    let mut scale: f64 = 1.0;
    for ((a, b), v) in from.iter().zip(to).zip(velocity) {
        let step = (b - a).abs();
        let allowed = v * period;
        if step > allowed {
            scale = scale.min(allowed / step);
        }
    }
    scale
}

/// The hybrid task's position target for a tip in force control (docs/DESIGN.md section 12):
/// the selection `S = I - n n^T` on the position error, `p* - n n^T (p* - p)`, for the
/// planner's target `p*`, the unit contact normal `n` and the point `p` whose normal
/// coordinate the reference keeps (the IK seed's fingertip, moved in by the change of the
/// force reference's feed-forward `F*/k`). Position is then tracked in the tangent plane
/// only; along the normal the force loop moves the tip.
pub fn tangential_target(
    target: &Vector3<f64>,
    held: &Vector3<f64>,
    normal: &Vector3<f64>,
) -> Vector3<f64> {
    target - normal * normal.dot(&(target - held))
}

/// The part of `v` in the tangent plane of the unit normal `n`, `(I - n n^T) v`: for the
/// tangential hold, the held tip's motion beyond the references' tip that the IK target
/// takes away ([`super::TangentialHold`], docs/DESIGN.md section 12).
pub fn tangential_part(v: &Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    v - n * n.dot(v)
}

impl ClosedLoop {
    /// **Targets stage**: fingertip-centre targets (`(n_tips)` m) and normal-force
    /// references (`(n_tips)` N, >= 0), into `state.tip_targets` and
    /// `state.force_ref`.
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
        let (hand, s, w) = (&self.model.hand, &mut self.state, &mut self.work);
        for t in 0..hand.n_tips() {
            let p = targets[t];
            w.ik_targets
                .set(hand, &hand.tip_names()[t], [p.x, p.y, p.z])?;
            check("force reference", forces[t], 0.0, 1e3, false, "[0, 1e3] N")?;
            s.tip_targets[t] = p;
            s.force_ref[t] = forces[t];
        }
        self.timer.record(Stage::Targets, start);
        Ok(())
    }

    /// **IK stage**: `ik_iterations` iterations from the seed, then the free-split projection;
    /// writes `state.q_ref` and `state.ik_last`.
    pub fn ik_stage(&mut self) -> Result<IkTick, SimError> {
        let start = Instant::now();
        let (model, s, w) = (&self.model, &mut self.state, &mut self.work);
        let seed = match model.settings.ik_seed {
            IkSeed::Reference => &s.q_ref,
            IkSeed::Measured => &s.q,
        };
        let settings = &model.settings;
        let hold = settings.tangential_hold;
        let nt = model.hand.n_tips();
        let loaded = |t: usize| s.force_ref[t] > 0.0 || s.contacts[t].active;
        let hybrid = settings.hybrid_selection && s.force_ref.iter().any(|&f| f > 0.0);
        let any_loaded = (0..nt).any(loaded);
        let commanded = hold == TangentialHold::Commanded && any_loaded;
        let measured = hold == TangentialHold::Measured;
        let free = settings.hold_free_offsets;
        if hybrid || commanded || measured || free {
            forward_kinematics(&model.hand, &mut w.seed_data, seed)?;
            if commanded || free {
                // each motor's motion beyond its reference where its joint rests (the play
                // off, the position loop's lag not in it)
                for (m, a) in s.actuated.states.iter().enumerate() {
                    let play = match settings.position_feedback {
                        PositionFeedback::Gearbox => a.angle - a.joint_angle,
                        PositionFeedback::Joint => 0.0,
                    };
                    let off = s.offset[m];
                    w.motor_motion[m] = match s.actuated.motors[m].tip {
                        Some(t) if loaded(t) && commanded => off + s.motor_correction[m] - play,
                        Some(t) if loaded(t) => 0.0,
                        // free: the offset the integrator's clamp leaves (its rest is
                        // `play - offset` within the clamp)
                        _ if free => {
                            off + (play - off).clamp(-CORRECTION_LIMIT, CORRECTION_LIMIT) - play
                        }
                        _ => 0.0,
                    };
                }
                w.q_held.copy_from_slice(seed);
                s.actuated.add_joint_motion(&w.motor_motion, &mut w.q_held);
                forward_kinematics(&model.hand, &mut w.held_data, &w.q_held)?;
            }
            let k = settings.contact.stiffness;
            let gain = settings.tangential_hold_gain;
            for t in 0..nt {
                let f = s.force_ref[t];
                let surface = if loaded(t) {
                    s.object.surface(&s.data.tip_position(t))
                } else {
                    None
                };
                let p = match surface {
                    Some(surface) => {
                        let n = surface.normal;
                        let mut p = s.tip_targets[t];
                        if hybrid && f > 0.0 {
                            // the seed's tip, pressed further in by this tick's change of F*/k
                            let kept =
                                w.seed_data.tip_position(t) - n * ((f - s.force_ref_last[t]) / k);
                            p = tangential_target(&p, &kept, &n);
                        }
                        if commanded {
                            let moved = w.held_data.tip_position(t) - w.seed_data.tip_position(t);
                            p -= tangential_part(&moved, &n);
                        }
                        if measured {
                            // the target leads by a share of the measured tip's lag
                            let lag = s.tip_targets[t] - s.data.tip_position(t);
                            p += tangential_part(&lag, &n) * gain;
                        }
                        p
                    }
                    None => {
                        if !free {
                            continue;
                        }
                        s.tip_targets[t]
                            - (w.held_data.tip_position(t) - w.seed_data.tip_position(t))
                    }
                };
                w.ik_targets
                    .set(&model.hand, &model.hand.tip_names()[t], [p.x, p.y, p.z])?;
            }
        }
        w.ik.solve_into(&model.hand, &w.ik_targets, Some(seed), &mut w.ik_report)?;
        let scale = if model.settings.limit_reference_speed {
            speed_scale(
                &s.q_ref,
                &w.ik_report.q,
                model.hand.velocity_limits(),
                model.period(),
            )
        } else {
            1.0
        };
        for (r, q) in s.q_ref.iter_mut().zip(&w.ik_report.q) {
            *r += scale * (q - *r);
        }
        s.actuated.project_free_split(&mut s.q_ref);
        s.force_ref_last.copy_from_slice(&s.force_ref);
        s.ik_last = IkTick {
            iterations: w.ik_report.iterations,
            max_error: w.ik_report.max_error,
            status: w.ik_report.status,
        };
        self.timer.record(Stage::Ik, start);
        Ok(s.ik_last)
    }

    /// **Reference stage**: motor references, `tau* = J^T (F* d)` per motor and the force
    /// weights (module doc). Reads `state.data` (the measured hand).
    pub fn reference_stage(&mut self) {
        let start = Instant::now();
        let (model, s, w) = (&self.model, &mut self.state, &mut self.work);
        s.actuated.motor_references(&s.q_ref, &mut s.motor_ref);
        s.motor_torque_ref.fill(0.0);
        s.motor_force_weight.fill(0.0);
        w.motor_force_share.fill(0.0);
        let n = model.hand.dof();
        let lever = model.settings.force_lever;
        for t in 0..model.hand.n_tips() {
            let p = s.data.tip_position(t);
            // inward direction: towards the object (the contact normal reversed)
            let d = match s.object.surface(&p) {
                Some(surface) => -surface.normal,
                None => continue,
            };
            for j in 0..n {
                let mut a = 0.0;
                for k in 0..3 {
                    a += s.data.jacobian_position[(3 * t + k, j)] * d[k];
                }
                w.joint_row[j] = a;
            }
            s.actuated.motor_row(&w.joint_row, &mut w.motor_row);
            let mut norm2 = 0.0;
            for (m, spec) in s.actuated.motors.iter().enumerate() {
                if spec.tip == Some(t) {
                    norm2 += w.motor_row[m] * w.motor_row[m];
                }
            }
            for (m, spec) in s.actuated.motors.iter().enumerate() {
                match spec.tip {
                    Some(tip) if tip == t => {
                        s.motor_torque_ref[m] += w.motor_row[m] * s.force_ref[t];
                        if norm2 > 1e-12 {
                            s.motor_force_weight[m] = lever * w.motor_row[m] / norm2;
                            w.motor_force_share[m] = w.motor_row[m] * w.motor_row[m] / norm2;
                        }
                    }
                    None => s.motor_torque_ref[m] += w.motor_row[m] * s.force_ref[t],
                    _ => {}
                }
            }
        }
        // slow joint-error integrator (backlash and friction dead band): frozen under load, or
        // with `correct_unheld_joints` acting on the part of a motor the contact does not hold,
        // or in full on a motor whose share is below `unheld_share_threshold`, or following
        // the play on a redundant chain (`compensate_play_on_redundant_chains`)
        let settings = &model.settings;
        let threshold = settings.unheld_share_threshold;
        let k_c = settings.joint_correction_gain / settings.ik_rate;
        if k_c > 0.0 {
            w.tip_error_row.fill(0.0);
            for m in 0..s.actuated.len() {
                let a = &s.actuated.states[m];
                // the play between the fed-back angle and the joint (none with joint feedback)
                let play_now = match settings.position_feedback {
                    PositionFeedback::Gearbox => a.angle - a.joint_angle,
                    PositionFeedback::Joint => 0.0,
                };
                w.play[m] = play_now;
                w.joint_error[m] = if settings.correction_excludes_lag {
                    // ref - joint less the position loop's lag (ref + c + offset - fed back):
                    // the play and the offset not yet corrected
                    play_now - s.motor_correction[m] - s.offset[m]
                } else {
                    s.motor_ref[m] - a.joint_angle
                };
                if let Some(t) = s.actuated.motors[m].tip {
                    // the error's component along the tip's unit inward motor row
                    let u = w.motor_force_share[m]
                        .sqrt()
                        .copysign(s.motor_force_weight[m]);
                    w.tip_error_row[t] += u * w.joint_error[m];
                }
            }
            for m in 0..s.actuated.len() {
                let (loaded, along) = match s.actuated.motors[m].tip {
                    Some(t) => (
                        s.contacts[t].active || s.force_ref[t] > 0.0,
                        w.motor_force_share[m]
                            .sqrt()
                            .copysign(s.motor_force_weight[m])
                            * w.tip_error_row[t],
                    ),
                    None => (false, 0.0),
                };
                let e = w.joint_error[m];
                let play_now = w.play[m];
                let play =
                    settings.compensate_play_on_redundant_chains && w.motor_on_redundant_chain[m];
                let tangential = settings.correct_tangential_under_load;
                let step = match (loaded, settings.correct_unheld_joints) {
                    (false, _) => k_c * e,
                    (true, true) => k_c * (1.0 - w.motor_force_share[m]) * e,
                    (true, false) if w.motor_force_share[m] < threshold => k_c * e,
                    (true, false) if play => k_c * (play_now - s.motor_correction[m]),
                    (true, false) if tangential => k_c * (e - along),
                    (true, false) => 0.0,
                };
                s.motor_correction[m] =
                    (s.motor_correction[m] + step).clamp(-CORRECTION_LIMIT, CORRECTION_LIMIT);
                s.motor_ref[m] += s.motor_correction[m];
            }
        }
        self.timer.record(Stage::Reference, start);
    }

    /// **Controller step** (one fine step, all motors): each motor's cascade from its
    /// reference and its measurement (gearbox angle and speed, current, weighted fingertip
    /// force); writes `state.voltage` and `state.offset`.
    #[inline]
    pub fn controller_step(&mut self) {
        let start = Instant::now();
        let (model, s, w) = (&self.model, &mut self.state, &mut self.work);
        for m in 0..s.actuated.len() {
            let a = &s.actuated.states[m];
            let weight = s.motor_force_weight[m];
            let (f_meas, f_ref) = match s.actuated.motors[m].tip {
                Some(t) => (s.contacts[t].normal_force, s.force_ref[t]),
                None => (0.0, 0.0),
            };
            let local = Measurement {
                theta: a.angle,
                omega: a.speed,
                current: a.current,
                force: weight * f_meas,
            };
            let r = CascadeReference {
                theta: s.motor_ref[m],
                force: weight * f_ref,
                torque: s.motor_torque_ref[m],
                ..CascadeReference::default()
            };
            let feedback = match model.settings.position_feedback {
                PositionFeedback::Joint => Measurement {
                    theta: a.joint_angle,
                    omega: a.joint_speed(),
                    ..local
                },
                PositionFeedback::Gearbox => local,
            };
            let out = w.cascades[m].step(&r, &local, &feedback);
            s.voltage[m] = out.voltage;
            s.offset[m] = out.offset;
        }
        self.timer.record(Stage::Controller, start);
    }

    /// **Actuator step** (one fine step, all motors) with the held contact loads; advances
    /// `state.time`.
    #[inline]
    pub fn actuator_step(&mut self) {
        let start = Instant::now();
        let s = &mut self.state;
        for m in 0..s.actuated.len() {
            s.actuated.step_motor(
                m,
                s.voltage[m],
                s.motor_load[m],
                s.motor_load_stiffness[m],
                s.motor_load_angle[m],
            );
        }
        s.advance_fine_step(self.model.settings.plant_dt);
        self.timer.record(Stage::Actuator, start);
    }

    /// **Contact stage**: motors -> joints, FK + Jacobians, fingertip contacts, joint and
    /// motor load torques (`tau = -J^T F`), pair splits, object dynamics over one contact
    /// period.
    pub fn contact_stage(&mut self) -> Result<(), SimError> {
        let start = Instant::now();
        let (model, s, w) = (&self.model, &mut self.state, &mut self.work);
        s.actuated.joint_angles(&mut s.q);
        let h = model.contact_dt;
        s.actuated.joint_speeds(&mut s.qdot);
        forward_kinematics(&model.hand, &mut s.data, &s.q)?;
        compute_jacobians(&model.hand, &mut s.data);
        compute_contacts(
            &model.settings.contact,
            &s.object,
            &s.data,
            &s.qdot,
            &mut s.contacts,
        );
        joint_load_torques(&s.data, &s.contacts, &mut s.joint_load);
        let k = model.settings.contact.stiffness;
        let d = model.settings.contact.damping;
        for (m, spec) in s.actuated.motors.iter().enumerate() {
            w.split_stiffness[m] = 0.0;
            w.split_damping[m] = 0.0;
            if let (Drive::Coupled { distal, middle }, Some(t)) = (spec.drive, spec.tip) {
                let c = &s.contacts[t];
                if c.active {
                    let mut a = 0.0;
                    for r in 0..3 {
                        a += c.normal[r]
                            * (s.data.jacobian_position[(3 * t + r, distal)]
                                - s.data.jacobian_position[(3 * t + r, middle)]);
                    }
                    w.split_stiffness[m] = k * a * a;
                    w.split_damping[m] = d * a * a;
                }
            }
        }
        s.actuated
            .update_splits(&s.joint_load, &w.split_stiffness, &w.split_damping, h);
        s.actuated.motor_loads(&s.joint_load, &mut s.motor_load);
        // the contacts' stiffness in motor space, for the load's linearisation
        s.motor_load_stiffness.fill(0.0);
        let n = model.hand.dof();
        for t in 0..model.hand.n_tips() {
            let c = &s.contacts[t];
            if !c.active {
                continue;
            }
            for j in 0..n {
                let mut a = 0.0;
                for r in 0..3 {
                    a += c.normal[r] * s.data.jacobian_position[(3 * t + r, j)];
                }
                w.joint_row[j] = a;
            }
            s.actuated.motor_row(&w.joint_row, &mut w.motor_row);
            for (ks, a) in s.motor_load_stiffness.iter_mut().zip(&w.motor_row) {
                *ks += k * a * a;
            }
        }
        for (m, a) in s.actuated.states.iter().enumerate() {
            s.motor_load_angle[m] = a.joint_angle;
        }
        let (force, torque) = object_wrench(&s.object, &s.contacts);
        s.object.step(h, &force, torque, &s.push);
        self.timer.record(Stage::Contact, start);
        Ok(())
    }

    /// **Plant stage**: the fine steps of one IK period (controllers, actuators, contacts).
    ///
    /// # Errors
    /// [`SimError::NonFinite`] if a motor or the object state stops being finite.
    pub fn plant_stage(&mut self) -> Result<(), SimError> {
        let every = self.model.settings.contact_every as u64;
        for _ in 0..self.model.substeps {
            if self.state.fine_steps() % every == 0 {
                self.contact_stage()?;
            }
            self.controller_step();
            self.actuator_step();
        }
        let s = &self.state;
        if s.actuated.states.iter().any(|a| !a.is_finite()) {
            return Err(SimError::NonFinite {
                time: s.time,
                what: "actuator state",
            });
        }
        if !(s.object.angle.is_finite() && s.object.position.iter().all(|v| v.is_finite())) {
            return Err(SimError::NonFinite {
                time: s.time,
                what: "object state",
            });
        }
        Ok(())
    }

    /// **Kinematics stage**: joints from the motors, FK and Jacobians of the measured hand.
    pub fn kinematics_stage(&mut self) -> Result<(), SimError> {
        let start = Instant::now();
        let (hand, s) = (&self.model.hand, &mut self.state);
        s.actuated.joint_angles(&mut s.q);
        forward_kinematics(hand, &mut s.data, &s.q)?;
        compute_jacobians(hand, &mut s.data);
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
}
