//! The shared hand models' visuals on recorded models: the official URDF's and the
//! Menagerie MJCF's links put on the built-in Shadow Hand's DH frames move exactly as they
//! do on the file's own kinematic tree, for random configurations; a model that is not the
//! same hand (the thesis's table) gets none. Skips, saying so, without the shared models.

#[allow(unused_imports)] // its test generator
#[path = "../../dexhand/tests/common/mod.rs"]
mod common;

use dexhand::model::builtin::shadow_hand;
use dexhand::model::{load_model, HandModel};
use dexhand::record::{JointMotion, KinematicDescription, Recording};
use dexhand_view::visuals::{attach, ModelVisuals};
use dexhand_view::ModelGeometry;
use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Unit, Vector3};
use std::path::PathBuf;

/// The shared models folder, or `None` after a skip message (the library's test helper).
fn shared_models() -> Option<PathBuf> {
    common::shared_dir().map(|dir| dir.join("models"))
}

/// Forward kinematics of a recorded description, as the page computes it.
fn joint_frames(desc: &KinematicDescription, q: &[f64]) -> Vec<IsometryMatrix3<f64>> {
    let base = desc.base.to_isometry("base").unwrap();
    let mut frames: Vec<IsometryMatrix3<f64>> = Vec::new();
    for (i, j) in desc.joints.iter().enumerate() {
        let parent = j.parent.map_or(base, |p| frames[p]);
        let axis = Vector3::from(j.axis);
        let motion = match j.motion {
            JointMotion::Revolute => IsometryMatrix3::from_parts(
                Translation3::identity(),
                Rotation3::from_axis_angle(&Unit::new_normalize(axis), q[i]),
            ),
            JointMotion::Prismatic => {
                IsometryMatrix3::from_parts(Translation3::from(axis * q[i]), Rotation3::identity())
            }
        };
        frames.push(parent * j.placement.to_isometry(&j.name).unwrap() * motion);
    }
    frames
}

/// World pose of every part at `q`.
fn part_poses(
    desc: &KinematicDescription,
    visuals: &ModelVisuals,
    q: &[f64],
) -> Vec<IsometryMatrix3<f64>> {
    let frames = joint_frames(desc, q);
    let base = desc.base.to_isometry("base").unwrap();
    visuals
        .parts
        .iter()
        .map(|p| p.joint.map_or(base, |j| frames[j]) * p.offset.to_isometry("part").unwrap())
        .collect()
}

/// Random configurations inside the limits (a small LCG: reproducible).
fn configurations(model: &HandModel, n: usize) -> Vec<Vec<f64>> {
    let mut state: u64 = 12345;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            (0..model.dof())
                .map(|j| model.lower()[j] + next() * (model.upper()[j] - model.lower()[j]))
                .collect()
        })
        .collect()
}

/// The parts of `file` on the built-in hand and on the file's own model move alike: every
/// part relative to the first one (the forearm, rigid with the world) agrees at random `q`,
/// within `tolerance` (m, and rad).
fn same_motion_on_builtin_and_own_model(
    file: &str,
    own: &HandModel,
    tolerance: f64,
) -> ModelVisuals {
    let geometry = ModelGeometry::load(&PathBuf::from(file), &[], true).unwrap();
    assert!(geometry.notes.is_empty(), "{:?}", geometry.notes);
    let builtin = shadow_hand();
    let b = KinematicDescription::from_model(&builtin);
    let o = KinematicDescription::from_model(own);
    let on_builtin = attach(&b, &geometry.model, &geometry.meshes).unwrap();
    let on_own = attach(&o, &geometry.model, &geometry.meshes).unwrap();
    assert_eq!(on_builtin.matched_joints, 24);
    assert_eq!(on_own.alignment, [0.0, 0.0], "the file's own world");
    assert_eq!(on_builtin.parts.len(), on_own.parts.len());
    let map: Vec<usize> = builtin
        .joint_names()
        .iter()
        .map(|n| own.joint_index(n).unwrap())
        .collect();
    let (mut dp, mut dr) = (0.0f64, 0.0f64);
    for q in configurations(&builtin, 50) {
        let mut qo = vec![0.0; own.dof()];
        for (i, &k) in map.iter().enumerate() {
            qo[k] = q[i];
        }
        let pb = part_poses(&b, &on_builtin, &q);
        let po = part_poses(&o, &on_own, &qo);
        for k in 0..pb.len() {
            let rb = pb[0].inverse() * pb[k];
            let ro = po[0].inverse() * po[k];
            dp = dp.max((rb.translation.vector - ro.translation.vector).norm());
            dr = dr.max(rb.rotation.angle_to(&ro.rotation));
        }
    }
    assert!(
        dp < tolerance && dr < tolerance,
        "{file}: parts differ by {dp:e} m, {dr:e} rad"
    );
    on_builtin
}

#[test]
fn official_urdf_links_ride_on_the_builtin_frames() {
    let Some(models) = shared_models() else {
        return;
    };
    let file = models.join("sr_common/sr_hand_e3m5_right.urdf");
    let file = file.to_str().unwrap();
    let v = same_motion_on_builtin_and_own_model(file, &load_model(file).unwrap(), 1e-6);
    // the built-in hand is written in the URDF's root frame: no alignment needed
    assert_eq!(v.alignment, [0.0, 0.0]);
    assert_eq!(v.parts.len(), 25);
}

#[test]
fn menagerie_bodies_ride_on_the_builtin_frames_after_alignment() {
    let Some(models) = shared_models() else {
        return;
    };
    let file = models.join("mujoco_menagerie/shadow_hand/right_hand.xml");
    let file = file.to_str().unwrap();
    // the Menagerie's little finger is 0.1 mm off the URDF's (its LF knuckle sits 65.79 mm up
    // the metacarpal, the URDF's 65.889 mm; dexhand's MJCF tests measure it): parts of the
    // LF move up to 0.2 mm apart
    let v = same_motion_on_builtin_and_own_model(file, &load_model(file).unwrap(), 5e-4);
    // the forearm's quat="1 -1 1 -1" is a 120 deg turn
    assert!((v.alignment[0] - 120.0).abs() < 0.1, "{:?}", v.alignment);
    assert_eq!(v.parts.len(), 24);
}

#[test]
fn a_model_of_another_hand_gets_no_visuals() {
    let Some(models) = shared_models() else {
        return;
    };
    let geometry =
        ModelGeometry::load(&models.join("sr_common/sr_hand_e3m5_right.urdf"), &[], true).unwrap();
    let mut rec = Recording::new("t", "s");
    // the thesis's table: the Shadow Hand's joint names, lengths 21-33 mm off
    rec.add_model(&dexhand::model::builtin::by_name("thesis").unwrap().unwrap());
    rec.add_model(&shadow_hand());
    let (visuals, notes) = geometry.attach(&rec);
    assert!(visuals[0].is_none());
    assert!(visuals[1].is_some());
    assert!(
        notes
            .iter()
            .any(|n| n.contains("does not fit the recorded model")),
        "{notes:?}"
    );
    // the Allegro file matches no joint of the Shadow Hand
    let allegro = ModelGeometry::load(
        &models.join("dex-urdf/allegro_hand/allegro_hand_right.urdf"),
        &[],
        true,
    )
    .unwrap();
    let (visuals, notes) = allegro.attach(&rec);
    assert!(visuals.iter().all(Option::is_none));
    assert!(
        notes.iter().any(|n| n.contains("none of its joints")),
        "{notes:?}"
    );
}
