//! `hand-grasp-sphere` (thesis Fig. 3.11-3.13): the whole hand (24 joints, five fingertips,
//! a 15 x 24 task and a 24 x 24 extended system) closes its fingertips on contact points of
//! a sphere, from the open hand.
//!
//! The thesis gives neither the sphere nor the contact points. dexhand places them so that
//! they are reachable on each table: a plausible power-grasp configuration
//! ([`grasp_configuration_deg`], different for the official and the thesis tables, whose
//! lengths and thumb differ) gives five fingertip positions; the sphere centre is their
//! least-squares sphere fit; each contact point is the fingertip pushed radially onto the
//! sphere of radius [`SPHERE_RADIUS`] = 35 mm around that centre. Start: the open hand (all
//! joints 0, clamped into the limits). Methods: ESDLS with full SVD, with Alg. 3 for
//! k = 3, 5, 7, 10, and reduced ESDLS (the thesis's Alg. 4, k = 3; and the exact variant).

use super::index::{esdls_full_and_estimated, reduced_esdls};
use super::{run_traced, scenario_settings, Budget, ExperimentError, ModelSource, SolveTrace};
use dexhand::ik::{IkMethod, ReducedVariant, Targets};
use dexhand::kinematics::{clamp_to_limits, forward_kinematics};
use dexhand::model::HandModel;
use dexhand::HandData;
use nalgebra::{Matrix4, Vector3, Vector4};

/// Sphere radius (m).
pub const SPHERE_RADIUS: f64 = 0.035;

/// The grasp configuration (joint name, deg) whose fingertips define the contact points;
/// joints not listed are 0.
pub fn grasp_configuration_deg(source: ModelSource) -> Vec<(&'static str, f64)> {
    let (j3, j2, j1) = match source {
        ModelSource::Official => (30.0, 40.0, 20.0),
        ModelSource::Thesis => (40.0, 45.0, 25.0),
    };
    let mut v = vec![];
    for f in ["FF", "MF", "RF", "LF"] {
        v.push((joint(f, 3), j3));
        v.push((joint(f, 2), j2));
        v.push((joint(f, 1), j1));
    }
    v.push(("LFJ5", 10.0));
    match source {
        ModelSource::Official => v.extend([
            ("THJ5", 20.0),
            ("THJ4", 60.0),
            ("THJ3", 0.0),
            ("THJ2", 10.0),
            ("THJ1", 20.0),
        ]),
        ModelSource::Thesis => v.extend([
            ("THJ5", -10.0),
            ("THJ4", 70.0),
            ("THJ3", 5.0),
            ("THJ2", -25.0),
            ("THJ1", -40.0),
        ]),
    }
    v
}

fn joint(f: &str, k: u32) -> &'static str {
    const NAMES: [[&str; 3]; 4] = [
        ["FFJ1", "FFJ2", "FFJ3"],
        ["MFJ1", "MFJ2", "MFJ3"],
        ["RFJ1", "RFJ2", "RFJ3"],
        ["LFJ1", "LFJ2", "LFJ3"],
    ];
    let i = ["FF", "MF", "RF", "LF"]
        .iter()
        .position(|x| *x == f)
        .expect("finger");
    NAMES[i][(k - 1) as usize]
}

/// The sphere task on one table.
#[derive(Debug, Clone)]
pub struct SphereGrasp {
    /// Which table.
    pub source: ModelSource,
    /// The whole-hand model.
    pub model: HandModel,
    /// `(24)` rad: the grasp configuration.
    pub grasp_q: Vec<f64>,
    /// Sphere centre (m, world).
    pub centre: [f64; 3],
    /// Radius of the least-squares fit through the grasp fingertips (m).
    pub fitted_radius: f64,
    /// Contact points, in tip order (m, world).
    pub contacts: Vec<[f64; 3]>,
    /// `(24)` rad: the open hand.
    pub start: Vec<f64>,
    /// Distance of each tip at the start to its contact point (m).
    pub start_distances: Vec<f64>,
}

impl SphereGrasp {
    /// Builds the task.
    ///
    /// # Errors
    /// [`ExperimentError`] if the model does not build.
    pub fn new(source: ModelSource) -> Result<Self, ExperimentError> {
        let model = source.chains(&["FF", "MF", "RF", "LF", "TH"])?;
        let mut q = vec![0.0; model.dof()];
        for (name, deg) in grasp_configuration_deg(source) {
            if let Some(j) = model.joint_index(name) {
                q[j] = deg.to_radians();
            }
        }
        clamp_to_limits(&model, &mut q);
        let mut data = HandData::new(&model);
        forward_kinematics(&model, &mut data, &q)?;
        let tips: Vec<Vector3<f64>> = (0..model.n_tips()).map(|t| data.tip_position(t)).collect();
        let (c, r) = fit_sphere(&tips);
        let contacts: Vec<[f64; 3]> = tips
            .iter()
            .map(|p| {
                let x = c + (p - c).normalize() * SPHERE_RADIUS;
                [x.x, x.y, x.z]
            })
            .collect();
        let mut start = vec![0.0; model.dof()];
        clamp_to_limits(&model, &mut start);
        forward_kinematics(&model, &mut data, &start)?;
        let start_distances = (0..model.n_tips())
            .map(|t| (Vector3::from(contacts[t]) - data.tip_position(t)).norm())
            .collect();
        Ok(Self {
            source,
            model,
            grasp_q: q,
            centre: [c.x, c.y, c.z],
            fitted_radius: r,
            contacts,
            start,
            start_distances,
        })
    }

    /// The five targets.
    ///
    /// # Errors
    /// [`ExperimentError::Input`].
    pub fn targets(&self) -> Result<Targets, ExperimentError> {
        let mut t = Targets::new(&self.model);
        for (k, name) in self.model.tip_names().iter().enumerate() {
            t.set(&self.model, name, self.contacts[k])?;
        }
        Ok(t)
    }

    /// Key figures of the setup.
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "table": self.source.name(),
            "model": self.model.name(),
            "grasp_configuration_deg": grasp_configuration_deg(self.source).iter().map(|(n, d)| serde_json::json!([n, d])).collect::<Vec<_>>(),
            "sphere_centre_m": self.centre,
            "sphere_radius_m": SPHERE_RADIUS,
            "fitted_radius_m": self.fitted_radius,
            "contacts_m": self.contacts,
            "tips": self.model.tip_names(),
            "start": "open hand (all joints 0, clamped into the limits)",
            "start_distances_mm": self.start_distances.iter().map(|d| d * 1e3).collect::<Vec<_>>(),
        })
    }
}

/// Least-squares sphere through points: `|p|^2 = 2 p . c + (r^2 - |c|^2)`.
pub fn fit_sphere(points: &[Vector3<f64>]) -> (Vector3<f64>, f64) {
    let mut a = Matrix4::zeros();
    let mut b = Vector4::zeros();
    for x in points {
        let row = Vector4::new(2.0 * x.x, 2.0 * x.y, 2.0 * x.z, 1.0);
        a += row * row.transpose();
        b += row * x.norm_squared();
    }
    match a.lu().solve(&b) {
        Some(s) => {
            let c = Vector3::new(s[0], s[1], s[2]);
            (c, (s[3] + c.norm_squared()).max(0.0).sqrt())
        }
        None => {
            let c = points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64;
            let r = points.iter().map(|p| (p - c).norm()).sum::<f64>() / points.len().max(1) as f64;
            (c, r)
        }
    }
}

/// The methods of the grasp study.
pub fn grasp_methods() -> Vec<(String, IkMethod)> {
    let mut v = esdls_full_and_estimated(&[3, 5, 7, 10]);
    for (label, variant) in [
        ("reduced ESDLS (thesis Alg. 4)", ReducedVariant::Thesis),
        ("reduced ESDLS (exact)", ReducedVariant::Exact),
    ] {
        v.push((label.to_string(), reduced_esdls(variant)));
    }
    v
}

/// The result on one table.
#[derive(Debug, Clone)]
pub struct GraspResult {
    /// The setup.
    pub task: SphereGrasp,
    /// One trace per method.
    pub runs: Vec<SolveTrace>,
}

impl GraspResult {
    /// Key figures.
    pub fn summary(&self) -> serde_json::Value {
        let mut s = self.task.summary();
        s["runs"] = self.runs.iter().map(SolveTrace::summary).collect();
        s
    }
}

/// Runs every method of [`grasp_methods`] on each table of `sources`.
///
/// # Errors
/// [`ExperimentError`].
pub fn run_grasp_sphere(
    sources: &[ModelSource],
    budget: &Budget,
    progress: &mut dyn FnMut(f64),
) -> Result<Vec<GraspResult>, ExperimentError> {
    let methods = grasp_methods();
    let total = (sources.len() * methods.len()) as f64;
    let mut done = 0.0;
    let mut out = Vec::new();
    for &source in sources {
        let task = SphereGrasp::new(source)?;
        let targets = task.targets()?;
        let settings = scenario_settings(budget.max_iterations.max(60), false);
        let mut runs = Vec::new();
        for (label, m) in &methods {
            let (t, _) = run_traced(&task.model, label, *m, settings, &targets, &task.start)?;
            runs.push(t);
            done += 1.0;
            progress(done / total);
        }
        out.push(GraspResult { task, runs });
    }
    Ok(out)
}
