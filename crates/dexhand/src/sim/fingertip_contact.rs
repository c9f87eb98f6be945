//! Compliant fingertip contacts and their joint torques (`tau = J^T F`, thesis Eq. 4.53).
//!
//! **Fingertip geometry (decision).** Each fingertip is a sphere of radius `tip_radius`
//! centred on the model's tip frame origin. The gap to an object is the distance from that
//! centre to the object's surface minus `tip_radius` (the object inflated by the fingertip
//! radius, exact for sphere-sphere and sphere-cylinder contacts), so the IK targets the
//! fingertip centres at `surface + tip_radius` along the normal. The contact point is
//! `p_c = p_tip - tip_radius n`.
//!
//! **Normal force.** Penetration `delta = -gap`; `F_n = max(0, k delta + d delta')` while
//! `delta > 0`, else 0 (k = 1000 N/m as docs/DESIGN.md sec. 3; d = 5 N s/m, see
//! [`ContactParams::damping`]). So there is no
//! force without touching and a contact never pulls (the damper is cut at zero).
//!
//! **Friction.** Coulomb on the tangent, regularised below the slip speed `v_s`:
//! `F_t = -mu F_n v_t / max(|v_t|, v_s)`, with `v_t` the tangential velocity of the fingertip
//! material at `p_c` relative to the object's surface. `F_t . v_t <= 0` always (dissipative);
//! a static tangential load creeps at `|v_t| = v_s |F_t| / (mu F_n)`.
//!
//! **Joint torques.** The force on the finger `F = F_n n + F_t` acts at `p_c`, i.e. a force
//! `F` at the tip centre and a moment `(p_c - p_tip) x F`; the generalised joint force is
//! `Q = J_p^T F + J_w^T ((p_c - p_tip) x F)` (Eq. 4.53 with the orientation rows for the
//! moment), and the actuators see the load torque `tau_load = -Q` (positive opposing motion).

use super::object::Object;
use super::SimError;
use crate::data::HandData;
use crate::error::{check_range, Range};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Contact parameters, shared by every fingertip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContactParams {
    /// Normal stiffness `k`, N/m. Default 1000 (docs/DESIGN.md sec. 3). Range (0, 1e6].
    pub stiffness: f64,
    /// Normal damping `d`, N s/m. Default 5 (not docs/DESIGN.md's single-joint 0.5: through the
    /// reflected motor inertia, ~0.018 kg at the fingertip, 0.5 gives a damping ratio of
    /// ~0.06 and the closed-loop grasp bounces; 5 gives ~0.6). Range [0, 1e3].
    pub damping: f64,
    /// Coulomb friction coefficient `mu`. Default 0.8. Range [0, 5].
    pub friction: f64,
    /// Slip speed `v_s` of the regularised friction, m/s. Default 1e-3. Range (0, 1].
    pub slip_speed: f64,
    /// Fingertip sphere radius, m. Default 0.008. Range [0, 0.05].
    pub tip_radius: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            stiffness: 1000.0,
            damping: 5.0,
            friction: 0.8,
            slip_speed: 1e-3,
            tip_radius: 0.008,
        }
    }
}

impl ContactParams {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), SimError> {
        check_range(
            "contact stiffness",
            self.stiffness,
            Range::open_low(0.0, 1e6).unit("N/m"),
        )?;
        check_range(
            "contact damping",
            self.damping,
            Range::closed(0.0, 1e3).unit("N s/m"),
        )?;
        check_range("friction", self.friction, Range::closed(0.0, 5.0))?;
        check_range(
            "slip_speed",
            self.slip_speed,
            Range::open_low(0.0, 1.0).unit("m/s"),
        )?;
        Ok(check_range(
            "tip_radius",
            self.tip_radius,
            Range::closed(0.0, 0.05).unit("m"),
        )?)
    }
}

/// The contact state of one fingertip.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TipContact {
    /// The fingertip touches the object.
    pub active: bool,
    /// Gap between the fingertip sphere and the surface, m (negative = penetration;
    /// `+inf` without an object).
    pub gap: f64,
    /// Outward object normal at the closest point (towards the fingertip).
    pub normal: Vector3<f64>,
    /// Normal force magnitude on the finger, N (>= 0).
    pub normal_force: f64,
    /// Tangential (friction) force on the finger, N.
    pub tangential_force: Vector3<f64>,
    /// Tangential slip velocity of the fingertip relative to the surface, m/s.
    pub slip_velocity: Vector3<f64>,
    /// Contact point, m.
    pub point: Vector3<f64>,
}

impl TipContact {
    /// Total force on the finger, N.
    pub fn force(&self) -> Vector3<f64> {
        self.normal_force * self.normal + self.tangential_force
    }

    /// Power the contact force delivers to the fingertip's relative motion, W (the friction
    /// part is always <= 0).
    pub fn friction_power(&self) -> f64 {
        self.tangential_force.dot(&self.slip_velocity)
    }
}

/// Evaluates every fingertip's contact. `data` holds the FK and Jacobians of the measured
/// configuration, `qdot` (`(n)` rad/s) the joint speeds; writes `out` (`(n_tips)`).
pub fn compute_contacts(
    params: &ContactParams,
    object: &Object,
    data: &HandData,
    qdot: &[f64],
    out: &mut [TipContact],
) {
    let r = params.tip_radius;
    let n = qdot.len();
    for (t, c) in out.iter_mut().enumerate() {
        let p = data.tip_position(t);
        let Some(s) = object.surface(&p) else {
            *c = TipContact {
                gap: f64::INFINITY,
                ..TipContact::default()
            };
            continue;
        };
        let gap = s.distance - r;
        c.gap = gap;
        c.normal = s.normal;
        c.point = p - r * s.normal;
        if gap >= 0.0 {
            c.active = false;
            c.normal_force = 0.0;
            c.tangential_force = Vector3::zeros();
            c.slip_velocity = Vector3::zeros();
            continue;
        }
        // velocity of the fingertip material at the contact point
        let mut v = Vector3::zeros();
        let mut w = Vector3::zeros();
        for j in 0..n {
            let qd = qdot[j];
            if qd != 0.0 {
                for k in 0..3 {
                    v[k] += data.jacobian_position[(3 * t + k, j)] * qd;
                    w[k] += data.jacobian_orientation[(3 * t + k, j)] * qd;
                }
            }
        }
        let v_c = v + w.cross(&(c.point - p)) - s.velocity;
        let vn = v_c.dot(&s.normal);
        let vt = v_c - vn * s.normal;
        let delta = -gap;
        let fn_ = (params.stiffness * delta - params.damping * vn).max(0.0);
        let vt_norm = vt.norm();
        let ft = -params.friction * fn_ / vt_norm.max(params.slip_speed) * vt;
        c.active = true;
        c.normal_force = fn_;
        c.tangential_force = ft;
        c.slip_velocity = vt;
    }
}

/// Joint load torques of the contacts (`(n)` N m, positive opposing positive motion):
/// `tau_load = -(J_p^T F + J_w^T ((p_c - p_tip) x F))` summed over the tips (module doc).
pub fn joint_load_torques(data: &HandData, contacts: &[TipContact], out: &mut [f64]) {
    out.fill(0.0);
    for (t, c) in contacts.iter().enumerate() {
        if !c.active {
            continue;
        }
        let f = c.force();
        let moment = (c.point - data.tip_position(t)).cross(&f);
        for (j, o) in out.iter_mut().enumerate() {
            let mut q = 0.0;
            for k in 0..3 {
                q += data.jacobian_position[(3 * t + k, j)] * f[k]
                    + data.jacobian_orientation[(3 * t + k, j)] * moment[k];
            }
            *o -= q;
        }
    }
}

/// Total force on the object (N) and the torque about the knob's axis through its centre
/// (N m): the reactions `-F` of the fingertip forces at the contact points.
pub fn object_wrench(object: &Object, contacts: &[TipContact]) -> (Vector3<f64>, f64) {
    let mut force = Vector3::zeros();
    let mut torque = 0.0;
    let a = object.axis();
    for c in contacts.iter().filter(|c| c.active) {
        let f = -c.force();
        force += f;
        torque += a.dot(&(c.point - object.position).cross(&f));
    }
    (force, torque)
}
