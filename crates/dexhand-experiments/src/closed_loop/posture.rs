//! What the planners share: the open start posture, the postures' fingertip positions, the
//! minimum-jerk ramp and the phase times of the approach-touch sequence.

use dexhand::kinematics::forward_kinematics;
use dexhand::model::HandModel;
use dexhand::sim::SimError;
use dexhand::HandData;
use nalgebra::Vector3;

/// Approach phase (open posture to the pre-contact points), s.
pub(crate) const APPROACH: f64 = 0.6;
/// Touch phase (pre-contact points to the surface), s.
pub(crate) const TOUCH: f64 = 0.3;
/// Squeeze phase (force reference ramp of the sphere grasp), s.
pub(crate) const SQUEEZE: f64 = 0.2;
/// Clearance of the pre-contact points outside the surface, m.
pub(crate) const CLEARANCE: f64 = 0.012;

/// Smooth 0 -> 1 ramp (quintic minimum-jerk) over `tau` in [0, 1].
pub(crate) fn smooth(tau: f64) -> f64 {
    let s = tau.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// `(n)` rad: zero but for the named joints.
pub(crate) fn joint_config(model: &HandModel, pairs: &[(&str, f64)]) -> Result<Vec<f64>, SimError> {
    let mut q = vec![0.0; model.dof()];
    for (name, v) in pairs {
        let j = model
            .joint_index(name)
            .ok_or_else(|| SimError::MissingJoint(name.to_string()))?;
        q[j] = *v;
    }
    Ok(q)
}

/// `(n_tips)` m, world frame: the fingertip centres at `q` (FK).
pub(crate) fn tip_positions(model: &HandModel, q: &[f64]) -> Result<Vec<Vector3<f64>>, SimError> {
    let mut data = HandData::new(model);
    forward_kinematics(model, &mut data, q)?;
    Ok((0..model.n_tips()).map(|t| data.tip_position(t)).collect())
}

/// The indices of the named fingertips.
pub(crate) fn tip_indices(model: &HandModel, names: &[&str]) -> Result<Vec<usize>, SimError> {
    names
        .iter()
        .map(|name| {
            model.tip_index(name).ok_or_else(|| SimError::UnknownName {
                what: "fingertip",
                name: name.to_string(),
                known: model.tip_names().join(", "),
            })
        })
        .collect()
}

/// Initial (open) posture shared by the scenarios: fingers slightly flexed, thumb open.
pub(crate) fn open_posture(model: &HandModel) -> Result<Vec<f64>, SimError> {
    joint_config(
        model,
        &[
            ("FFJ3", 0.2),
            ("FFJ2", 0.15),
            ("FFJ1", 0.15),
            ("MFJ3", 0.2),
            ("MFJ2", 0.15),
            ("MFJ1", 0.15),
            ("RFJ3", 0.2),
            ("RFJ2", 0.15),
            ("RFJ1", 0.15),
            ("LFJ3", 0.2),
            ("LFJ2", 0.15),
            ("LFJ1", 0.15),
            ("THJ4", 0.6),
            ("THJ5", 0.2),
            ("THJ1", 0.1),
        ],
    )
}
