//! The composed joint actuator and its integrator (thesis Eq. 4.1-4.16, 4.37).
//!
//! State `(i, w, th)` plus the backlash state and the joint-side angle ([`ActuatorState`]).
//! Between mode changes the model is linear (Eq. 4.37 with the gear ratio, docs/DESIGN.md):
//!
//! ```text
//! di/dt  = a1 u - a2 i - a3 w,   a1 = 1/La, a2 = Ra/La, a3 = Kv N/La
//! dw/dt  = b1 i - b2 T_l,        b1 = N eta Kt/J, b2 = 1/J,  J = Jm N^2 eta + JG
//! dth/dt = w
//! ```
//!
//! (the printed Eq. 4.37 has `a3 = Kv/La` and `b1 = Kt/J`, which drop the gear ratio and the
//! efficiency). The electrical mode is stiff (`La/Ra` ~ 34 us against `tau_m` ~ 7 ms), so
//! [`Actuator::step`] uses the **exact zero-order-hold discretisation** of this linear part:
//! over a step `h` the voltage `u` and the load torque `T_l` are held, and
//! `x+ = Phi x + Gamma (u, T_l)` with `Phi = exp(A h)`, computed once in [`Actuator::new`].
//! The update is stable for any `h`; its accuracy is limited by holding `T_l` (friction,
//! contact) and the controller output over the step. The nonlinear parts (the friction branch,
//! sticking, the backlash) are resolved once per step by
//! [`crate::actuation::backlash::resolve_mode`]: a sign change of `w` inside a sliding step
//! means the joint stopped (Karnopp), and a gap that reaches `+-b` inside a free step
//! engages the other side. While stuck, `w = 0` and only the current evolves (exact too).
//!
//! **The joint side** ([`JointSide`], docs/DESIGN.md section 12). Without it (chapter 4) the
//! joint side of the backlash is massless: a free joint moves quasi-statically until the load
//! meets the friction or the gearbox. With the links' inertia `Jj` about the joint axis, a
//! free joint keeps the speed it left the gearbox with and is integrated semi-implicitly
//! under the external load (the slack tendon carries no friction), its limits as inelastic
//! stops:
//!
//! ```text
//! (Jj + c h + k h^2) w_j+ = (Jj + c h) w_j - h T_ext,   th_j+ = th_j + h w_j+
//! ```
//!
//! (`k`, `c` the load's stiffness and damping, implicit so the step is stable for any
//! contact); while engaged the two sides move together with `J + Jj`, and a gap that closes
//! is an inelastic impact that keeps the momentum `J w + Jj w_j`.

use super::backlash::{resolve_mode, Backlash, BacklashState, Side, TransmissionMode};
use super::gearbox::Gearbox;
use super::joint_load::ExternalLoad;
use super::motor::DcMotor;
use super::sheath_friction::{Direction, SheathFriction};
use super::ActuatorError;
use crate::error::{check_range, OutOfRange, Range};
use nalgebra::{Matrix3, Matrix3x2, SMatrix, Vector2, Vector3};
use serde::Serialize;

/// Parameters of the composed actuator.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ActuatorParams {
    /// DC motor (Table 4.2).
    pub motor: DcMotor,
    /// Gearbox (Table 4.2).
    pub gearbox: Gearbox,
    /// Tendon-sheath friction (Table 4.1).
    pub friction: SheathFriction,
    /// Backlash play.
    pub backlash: Backlash,
    /// The joint side of the backlash: `None` (default) is the massless joint of chapter 4.
    pub joint_side: Option<JointSide>,
}

/// The joint side of the backlash with the links' inertia (docs/DESIGN.md section 12).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointSide {
    /// Inertia of the links about the joint axis, kg m². Range (0, 1].
    pub inertia: f64,
    /// Lower stop of the joint-side angle, rad (the joint limit).
    pub lower: f64,
    /// Upper stop of the joint-side angle, rad (>= `lower`).
    pub upper: f64,
}

impl JointSide {
    /// Checks the inertia and that the stops are ordered.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        check_range(
            "joint inertia",
            self.inertia,
            Range::open_low(0.0, 1.0).unit("kg m^2"),
        )?;
        if self.lower.is_nan() || self.upper.is_nan() || self.lower > self.upper {
            let lower = "a lower stop at or below the upper stop";
            return Err(OutOfRange::condition("joint lower stop", self.lower, lower).into());
        }
        Ok(())
    }
}

impl ActuatorParams {
    /// Checks every part.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        self.motor.validate()?;
        self.gearbox.validate()?;
        self.friction.validate()?;
        self.backlash.validate()?;
        match &self.joint_side {
            Some(j) => j.validate(),
            None => Ok(()),
        }
    }

    /// Load-side inertia `J = Jm N^2 eta + JG`, kg m².
    pub fn inertia(&self) -> f64 {
        self.gearbox.reflected_inertia(&self.motor)
    }

    /// `N eta`, the torque factor from the motor shaft to the gearbox output.
    pub fn n_eta(&self) -> f64 {
        self.gearbox.ratio * self.gearbox.efficiency
    }

    /// Inertia the drive moves while engaged, `J + Jj` (`J` for the massless joint side), kg m².
    pub fn engaged_inertia(&self) -> f64 {
        self.inertia() + self.joint_side.map_or(0.0, |j| j.inertia)
    }

    /// Coefficient `b1 = N eta Kt / J` of Eq. 4.37 (with the gear ratio; `J` the engaged
    /// inertia), rad/(s² A): the controllers' nominal model.
    pub fn b1(&self) -> f64 {
        self.n_eta() * self.motor.torque_constant / self.engaged_inertia()
    }

    /// Coefficient `b2 = 1/J` of Eq. 4.37 (`J` the engaged inertia), 1/(kg m²).
    pub fn b2(&self) -> f64 {
        1.0 / self.engaged_inertia()
    }

    /// Current that produces a load-side torque `tau`: `tau / (N eta Kt)`, A.
    pub fn current_for_torque(&self, tau: f64) -> f64 {
        tau / (self.n_eta() * self.motor.torque_constant)
    }

    /// Steady no-load gearbox speed for a voltage `u`: `u / (Kv N)`, rad/s.
    pub fn no_load_speed(&self, u: f64) -> f64 {
        u / (self.motor.speed_constant * self.gearbox.ratio)
    }

    /// Load-side friction magnitude at the joint angle, N m (Table 4.1, docs/DESIGN.md units).
    #[inline]
    pub fn friction_torque(&self, theta_joint: f64, dir: Direction) -> f64 {
        self.friction
            .load_side_magnitude(theta_joint, dir, self.n_eta())
    }
}

/// Mutable state of the actuator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ActuatorState {
    /// Motor current `i`, A.
    pub current: f64,
    /// Gearbox-output speed `w`, rad/s.
    pub speed: f64,
    /// Gearbox-output angle `th`, rad (what the motor encoder measures).
    pub angle: f64,
    /// Joint angle (joint side of the backlash), rad.
    pub joint_angle: f64,
    /// Joint speed while the gearbox is free in the play, rad/s (always 0 for the massless
    /// joint side, which rests or jumps quasi-statically).
    pub free_joint_speed: f64,
    /// Backlash state.
    pub backlash: BacklashState,
    /// Stuck by friction (then `speed == 0`).
    pub stuck: bool,
}

impl ActuatorState {
    /// At rest at the angle `theta` with the play centred (joint angle = gearbox angle).
    pub fn at_rest(theta: f64) -> Self {
        Self {
            current: 0.0,
            speed: 0.0,
            angle: theta,
            joint_angle: theta,
            free_joint_speed: 0.0,
            backlash: BacklashState::Free,
            stuck: false,
        }
    }

    /// Selection variable `alpha` of Eq. 4.10: 1 while the play is crossed, else 0.
    pub fn alpha(&self) -> f64 {
        match self.backlash {
            BacklashState::Free => 1.0,
            BacklashState::Engaged(_) => 0.0,
        }
    }

    /// Joint speed, rad/s (while free, [`Self::free_joint_speed`]).
    pub fn joint_speed(&self) -> f64 {
        match self.backlash {
            BacklashState::Free => self.free_joint_speed,
            BacklashState::Engaged(_) => self.speed,
        }
    }

    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.current.is_finite()
            && self.speed.is_finite()
            && self.angle.is_finite()
            && self.joint_angle.is_finite()
            && self.free_joint_speed.is_finite()
    }
}

/// What one [`Actuator::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMode {
    /// The mode used over the step.
    pub mode: TransmissionMode,
    /// The load torque `T_l` held over the step, N m.
    pub load_torque: f64,
}

/// The compiled actuator: parameters plus the exact-ZOH matrices for the step `dt`.
#[derive(Debug, Clone)]
pub struct Actuator {
    params: ActuatorParams,
    dt: f64,
    /// ZOH of the gearbox alone (free in the play).
    phi: Matrix3<f64>,
    gamma: Matrix3x2<f64>,
    /// ZOH of the gearbox with the joint side riding on it (engaged): `J + Jj`.
    phi_engaged: Matrix3<f64>,
    gamma_engaged: Matrix3x2<f64>,
    stuck_decay: f64,
    n_eta_kt: f64,
}

/// Exact ZOH `(Phi, Gamma)` of `x = (i, w, th)`, `v = (u, T_l)` with the inertia `j` over `dt`.
fn discretise(
    params: &ActuatorParams,
    j: f64,
    dt: f64,
) -> Result<(Matrix3<f64>, Matrix3x2<f64>), ActuatorError> {
    let m = &params.motor;
    let (ra, la) = (m.resistance, m.inductance);
    let mut aug = SMatrix::<f64, 5, 5>::zeros();
    aug[(0, 0)] = -ra / la;
    aug[(0, 1)] = -m.speed_constant * params.gearbox.ratio / la;
    aug[(1, 0)] = params.n_eta() * m.torque_constant / j;
    aug[(2, 1)] = 1.0;
    aug[(0, 3)] = 1.0 / la;
    aug[(1, 4)] = -1.0 / j;
    let e = (aug * dt).exp();
    let phi = e.fixed_view::<3, 3>(0, 0).into_owned();
    let gamma = e.fixed_view::<3, 2>(0, 3).into_owned();
    if phi.iter().chain(gamma.iter()).any(|x| !x.is_finite()) {
        return Err(
            OutOfRange::condition("dt", dt, "a step whose discretisation is finite").into(),
        );
    }
    Ok((phi, gamma))
}

impl Actuator {
    /// Validates the parameters and discretises the linear part for the step `dt` (s,
    /// range [1e-8, 1e-2]).
    pub fn new(params: ActuatorParams, dt: f64) -> Result<Self, ActuatorError> {
        params.validate()?;
        check_range("dt", dt, Range::closed(1e-8, 1e-2).unit("s"))?;
        let j = params.inertia();
        let (phi, gamma) = discretise(&params, j, dt)?;
        let (phi_engaged, gamma_engaged) = match &params.joint_side {
            Some(_) => discretise(&params, params.engaged_inertia(), dt)?,
            None => (phi, gamma),
        };
        let m = &params.motor;
        Ok(Self {
            params,
            dt,
            phi,
            gamma,
            phi_engaged,
            gamma_engaged,
            stuck_decay: (-dt * m.resistance / m.inductance).exp(),
            n_eta_kt: params.n_eta() * m.torque_constant,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ActuatorParams {
        &self.params
    }

    /// The integration step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Gearbox-output drive torque `N eta Kt i`, N m.
    #[inline]
    pub fn drive_torque(&self, current: f64) -> f64 {
        self.n_eta_kt * current
    }

    /// Advances the state by one step `dt` with the motor voltage `u` (V) held, the external
    /// load `load` evaluated at time `t` (s, start of the step). Allocation-free.
    pub fn step(&self, s: &mut ActuatorState, u: f64, load: &ExternalLoad, t: f64) -> StepMode {
        let b = self.params.backlash.half_width;
        let joint_side = self.params.joint_side;
        let was_free = s.backlash == BacklashState::Free;
        // a massless free joint pushed harder than friction moves until it rests or meets
        // the gearbox
        if was_free && joint_side.is_none() {
            self.relax_joint(s, load, t);
        }
        let t_ext = load.torque(t, s.joint_angle, s.joint_speed());
        let f_pos = self
            .params
            .friction_torque(s.joint_angle, Direction::Positive);
        let f_neg = self
            .params
            .friction_torque(s.joint_angle, Direction::Negative);
        let mode = resolve_mode(
            s.backlash,
            s.stuck,
            s.speed,
            self.drive_torque(s.current),
            t_ext,
            f_pos,
            f_neg,
        );
        let load_torque = match mode {
            TransmissionMode::Free => {
                if !was_free {
                    // the joint leaves the gearbox with its speed (0 if massless)
                    s.free_joint_speed = if joint_side.is_some() { s.speed } else { 0.0 };
                }
                s.backlash = BacklashState::Free;
                s.stuck = false;
                0.0
            }
            TransmissionMode::Stuck => {
                s.stuck = true;
                s.speed = 0.0;
                // the drive is balanced by the transmission
                self.drive_torque(s.current)
            }
            TransmissionMode::Sliding { load_torque, .. } => {
                s.stuck = false;
                load_torque
            }
        };
        // exact ZOH update of the linear part
        if s.stuck {
            s.current = s.current * self.stuck_decay
                + (1.0 - self.stuck_decay) * u / self.params.motor.resistance;
        } else {
            let (phi, gamma) = if s.backlash == BacklashState::Free {
                (&self.phi, &self.gamma)
            } else {
                (&self.phi_engaged, &self.gamma_engaged)
            };
            let x = Vector3::new(s.current, s.speed, s.angle);
            let x = phi * x + gamma * Vector2::new(u, load_torque);
            s.current = x[0];
            s.speed = x[1];
            s.angle = x[2];
        }
        // events inside the step
        match (mode, s.backlash) {
            (TransmissionMode::Sliding { dir, .. }, _) if s.speed * dir <= 0.0 => {
                // the speed changed sign: the joint stopped (Karnopp)
                s.speed = 0.0;
                s.stuck = true;
            }
            _ => {}
        }
        if let (Some(side), BacklashState::Free) = (joint_side, s.backlash) {
            self.integrate_free_joint(s, &side, load, t);
        }
        match s.backlash {
            BacklashState::Engaged(side) => s.joint_angle = s.angle - side.sign() * b,
            BacklashState::Free => {
                let gap = s.angle - s.joint_angle;
                if gap >= b {
                    self.engage(s, Side::Positive);
                } else if gap <= -b {
                    self.engage(s, Side::Negative);
                }
            }
        }
        if s.backlash == BacklashState::Free && b == 0.0 {
            // no play: engage on the side of motion at once
            self.engage(
                s,
                if s.speed < 0.0 {
                    Side::Negative
                } else {
                    Side::Positive
                },
            );
        }
        StepMode { mode, load_torque }
    }

    /// The gap closed on `side`: the joint sits at the edge of the play and, with the links'
    /// inertia, the two sides leave the impact with the common speed
    /// `(J w + Jj w_j) / (J + Jj)` (inelastic, momentum kept).
    fn engage(&self, s: &mut ActuatorState, side: Side) {
        s.backlash = BacklashState::Engaged(side);
        s.joint_angle = s.angle - side.sign() * self.params.backlash.half_width;
        if let Some(joint) = &self.params.joint_side {
            let j = self.params.inertia();
            s.speed = (j * s.speed + joint.inertia * s.free_joint_speed) / (j + joint.inertia);
            s.stuck = false;
        }
        s.free_joint_speed = 0.0;
    }

    /// One semi-implicit step of the free joint side (module doc): the load's stiffness and
    /// damping implicit, the stops inelastic. The slack tendon carries no sheath friction
    /// (the thesis's friction is the tendon's, Table 4.1, and acts through a taut tendon).
    fn integrate_free_joint(
        &self,
        s: &mut ActuatorState,
        joint: &JointSide,
        load: &ExternalLoad,
        t: f64,
    ) {
        let h = self.dt;
        let (th, w) = (s.joint_angle, s.free_joint_speed);
        let tau = load.torque(t, th, w);
        // local stiffness and damping of the load (finite differences; 0 for a held torque)
        let dth = 1e-7;
        let k = ((load.torque(t, th + dth, w) - tau) / dth).max(0.0);
        let dw = 1e-4;
        let c = ((load.torque(t, th, w + dw) - tau) / dw).max(0.0);
        let jj = joint.inertia;
        let mut w_new = ((jj + c * h) * w - h * tau) / (jj + c * h + k * h * h);
        let mut th_new = th + h * w_new;
        if th_new <= joint.lower {
            th_new = joint.lower;
            w_new = w_new.max(0.0);
        } else if th_new >= joint.upper {
            th_new = joint.upper;
            w_new = w_new.min(0.0);
        }
        s.joint_angle = th_new;
        s.free_joint_speed = w_new;
    }

    /// Quasi-static motion of the massless free joint: if the external load overcomes the
    /// friction, the joint moves (towards the gearbox) until the load drops to the friction
    /// level (a relaxing wall, found by bisection) or it meets the gearbox and engages.
    fn relax_joint(&self, s: &mut ActuatorState, load: &ExternalLoad, t: f64) {
        let b = self.params.backlash.half_width;
        let p = &self.params;
        let excess = |th: f64| {
            let tau = load.torque(t, th, 0.0);
            if tau > 0.0 {
                tau - p.friction_torque(th, Direction::Negative)
            } else {
                -tau - p.friction_torque(th, Direction::Positive)
            }
        };
        let tau0 = load.torque(t, s.joint_angle, 0.0);
        if tau0 == 0.0 || excess(s.joint_angle) <= 0.0 {
            return;
        }
        // pushed backwards (tau > 0) the joint meets the gearbox at th - (-b)... i.e. the gap +b
        let (edge, side) = if tau0 > 0.0 {
            (s.angle - b, Side::Positive)
        } else {
            (s.angle + b, Side::Negative)
        };
        let pushes_same_way = |th: f64| load.torque(t, th, 0.0) * tau0 > 0.0;
        if pushes_same_way(edge) && excess(edge) > 0.0 {
            s.joint_angle = edge;
            s.backlash = BacklashState::Engaged(side);
            return;
        }
        // bisection between the edge (load at or below friction) and the current angle
        let (mut lo, mut hi) = (edge, s.joint_angle);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if pushes_same_way(mid) && excess(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        s.joint_angle = hi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_matches_a_fine_euler_reference_without_friction() {
        let mut p = ActuatorParams::default();
        p.friction.scale = 0.0;
        p.backlash.half_width = 0.0;
        let act = Actuator::new(p, 1e-4).unwrap();
        let mut s = ActuatorState::at_rest(0.0);
        let load = ExternalLoad::default();
        for k in 0..100 {
            act.step(&mut s, 5.0, &load, k as f64 * 1e-4);
        }
        // reference: explicit Euler at 1e-8
        let (mut i, mut w, mut th) = (0.0f64, 0.0f64, 0.0f64);
        let m = p.motor;
        let h = 1e-8;
        for _ in 0..1_000_000 {
            let di = (5.0 - m.resistance * i - m.speed_constant * 67.0 * w) / m.inductance;
            let dw = p.b1() * i;
            i += h * di;
            th += h * w;
            w += h * dw;
        }
        assert!(
            (s.current - i).abs() < 1e-4 * i.abs().max(1e-3),
            "{} {}",
            s.current,
            i
        );
        assert!((s.speed - w).abs() < 1e-4 * w.abs(), "{} {}", s.speed, w);
        assert!((s.angle - th).abs() < 1e-4 * th.abs());
    }
}
