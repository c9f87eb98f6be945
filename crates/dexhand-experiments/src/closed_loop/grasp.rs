//! `grasp-sphere-closed`: FF, MF, RF and TH approach a sphere, touch it and hold a normal
//! force each; LF holds its place.
//!
//! The sphere is placed from a grasp posture of the model: its centre is the midpoint of the
//! thumb tip and the mean of the three finger tips of that posture (FK), its radius their mean
//! distance minus the fingertip radius, so the contact points are reachable by construction.
//! Each tip moves along its direction from the centre: approach to `CLEARANCE` outside the
//! surface (turning from its start direction to its grasp direction), touch, then a force ramp
//! to the reference; the target aims inside the surface by the contact spring's static
//! penetration `F*/k`.

use super::planner::{Evaluation, Plan, Planner};
use super::posture::{
    joint_config, smooth, tip_indices, tip_positions, APPROACH, CLEARANCE, SQUEEZE, TOUCH,
};
use dexhand::model::HandModel;
use dexhand::sim::fingertip_contact::ContactParams;
use dexhand::sim::object::{Mount, ObjectSpec, Sphere};
use dexhand::sim::{LoopState, SimError};
use nalgebra::Vector3;

/// The hold is evaluated from this long after the force ramp ends, s.
const SETTLE: f64 = 0.3;

/// The sphere grasp: the object, the contact normals, the used tips and the force.
#[derive(Debug, Clone)]
pub struct SphereGrasp {
    /// Sphere centre at rest, m, world frame.
    center: Vector3<f64>,
    /// Fingertip-centre radius `R + tip_radius`, m.
    rho: f64,
    tips: Vec<usize>,
    /// Per used tip: its unit direction from the centre in the grasp posture.
    normals: Vec<Vector3<f64>>,
    /// `(n_tips)` m: fingertip centres of the open posture.
    start: Vec<Vector3<f64>>,
    sphere: Sphere,
    /// Contact stiffness, N/m (the feed-forward penetration).
    stiffness: f64,
    /// Normal force per grasping tip, N.
    force: f64,
}

impl SphereGrasp {
    /// The grasp on `model` from the open posture `q_open`, the sphere fixed (`mount: None`)
    /// or spring-mounted, holding `force` (N) per tip.
    pub fn new(
        model: &HandModel,
        contact: &ContactParams,
        q_open: &[f64],
        mount: Option<Mount>,
        force: f64,
    ) -> Result<Self, SimError> {
        let q_grasp = joint_config(
            model,
            &[
                ("FFJ3", 0.75),
                ("FFJ2", 0.55),
                ("FFJ1", 0.55),
                ("MFJ3", 0.75),
                ("MFJ2", 0.55),
                ("MFJ1", 0.55),
                ("RFJ3", 0.75),
                ("RFJ2", 0.55),
                ("RFJ1", 0.55),
                ("THJ5", 0.35),
                ("THJ4", 1.1),
                ("THJ2", 0.1),
                ("THJ1", 0.35),
            ],
        )?;
        let grasp = tip_positions(model, &q_grasp)?;
        let start = tip_positions(model, q_open)?;
        let tips = tip_indices(model, &["fftip", "mftip", "rftip", "thtip"])?;
        let th = grasp[tips[3]];
        let fingers = (grasp[tips[0]] + grasp[tips[1]] + grasp[tips[2]]) / 3.0;
        let center = 0.5 * (th + fingers);
        let rho = tips
            .iter()
            .map(|&t| (grasp[t] - center).norm())
            .sum::<f64>()
            / tips.len() as f64;
        let normals = tips
            .iter()
            .map(|&t| (grasp[t] - center).normalize())
            .collect();
        let radius = rho - contact.tip_radius;
        Ok(Self {
            center,
            rho,
            tips,
            normals,
            start,
            sphere: Sphere {
                center: center.into(),
                radius,
                mount,
            },
            stiffness: contact.stiffness,
            force,
        })
    }

    /// End of the force ramp, s.
    fn hold_start(&self) -> f64 {
        APPROACH + TOUCH + SQUEEZE
    }

    /// Targets and force references at `t` around the object centre `center`.
    fn targets_at(&self, t: f64, center: &Vector3<f64>, plan: &mut Plan) {
        for (k, &tip) in self.tips.iter().enumerate() {
            let n = self.normals[k];
            let p0 = self.start[tip];
            let r0 = (p0 - self.center).norm();
            let n0 = (p0 - self.center) / r0;
            let pre = self.rho + CLEARANCE;
            let (r, dir) = if t < APPROACH {
                let s = smooth(t / APPROACH);
                (r0 + (pre - r0) * s, (n0 + (n - n0) * s).normalize())
            } else {
                let s = smooth((t - APPROACH) / TOUCH);
                (pre + (self.rho - pre) * s, n)
            };
            let f = self.force * smooth((t - APPROACH - TOUCH) / SQUEEZE);
            // feed-forward: aim inside by the static penetration F*/k of the contact spring
            plan.targets[tip] = center + (r - f / self.stiffness) * dir;
            plan.forces[tip] = f;
        }
    }
}

impl Planner for SphereGrasp {
    fn object(&self) -> ObjectSpec {
        ObjectSpec::Sphere(self.sphere)
    }

    fn evaluation(&self) -> Evaluation {
        Evaluation {
            tips: self.tips.clone(),
            free_motion_end: APPROACH,
            force_window_start: Some(self.hold_start() + SETTLE),
        }
    }

    /// Tracks the sphere's measured centre (it moves when spring-mounted).
    fn plan(&mut self, state: &LoopState, plan: &mut Plan) {
        let center = state.object.position;
        self.targets_at(state.time, &center, plan);
    }
}
