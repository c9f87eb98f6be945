//! The visuals of the shared hand models (the official Shadow Hand URDF, the Menagerie MJCF,
//! the Allegro URDF): every file loads without notes, with its meshes, and its joints are the
//! kinematic loader's, in order, with the same origins and axes at q = 0. Skips, saying so,
//! without the shared models.

#[allow(unused_imports)] // its test generator
mod common;

use dexhand::kinematics::forward_kinematics;
use dexhand::model::visual::VisualShape;
use dexhand::model::{load_model, load_visuals, VisualModel, VisualOptions};
use dexhand::HandData;

#[test]
fn official_urdf_menagerie_mjcf_and_allegro_visuals() {
    let Some(models) = common::shared_dir().map(|d| d.join("models")) else {
        return;
    };
    let o = VisualOptions::default();
    let urdf = load_visuals(&models.join("sr_common/sr_hand_e3m5_right.urdf"), &o).unwrap();
    let mjcf = load_visuals(
        &models.join("mujoco_menagerie/shadow_hand/right_hand.xml"),
        &o,
    )
    .unwrap();
    let allegro = load_visuals(
        &models.join("dex-urdf/allegro_hand/allegro_hand_right.urdf"),
        &o,
    )
    .unwrap();
    for vm in [&urdf, &mjcf, &allegro] {
        eprintln!(
            "{}: {} joints, {} visuals, notes {:?}",
            vm.source.display(),
            vm.joints.len(),
            vm.visuals.len(),
            vm.notes
        );
        assert!(vm.notes.is_empty(), "{:?}", vm.notes);
    }
    assert_eq!(urdf.joints.len(), 24);
    assert_eq!(mjcf.joints.len(), 24);
    assert_eq!(allegro.joints.len(), 16);
    let meshes = |vm: &VisualModel| {
        vm.visuals
            .iter()
            .filter(|v| matches!(v.shape, VisualShape::Mesh { .. }))
            .count()
    };
    // forearm, wrist, palm, lf metacarpal, 4 x (knuckle, proximal, middle, distal), 3 thumb
    assert_eq!(meshes(&urdf), 23);
    // the Menagerie splits the forearm in two meshes
    assert_eq!(meshes(&mjcf), 24);
    assert!(meshes(&allegro) >= 16);
    // the joints of the kinematic loaders, in their order, with their origins and axes
    // at q = 0
    let check = |vm: &VisualModel, spec: &str| {
        let model = load_model(spec).unwrap();
        let mut data = HandData::new(&model);
        let q = vec![0.0; model.dof()];
        forward_kinematics(&model, &mut data, &q).unwrap();
        assert_eq!(model.joint_names().len(), vm.joints.len());
        for (i, j) in vm.joints.iter().enumerate() {
            assert_eq!(model.joint_names()[i], j.name);
            assert!(
                (data.joint_origins[i] - j.origin).norm() < 1e-9,
                "{}",
                j.name
            );
            assert!((data.joint_axes[i] - j.axis).norm() < 1e-9, "{}", j.name);
        }
    };
    check(
        &urdf,
        models
            .join("sr_common/sr_hand_e3m5_right.urdf")
            .to_str()
            .unwrap(),
    );
    check(
        &allegro,
        models
            .join("dex-urdf/allegro_hand/allegro_hand_right.urdf")
            .to_str()
            .unwrap(),
    );
    check(
        &mjcf,
        models
            .join("mujoco_menagerie/shadow_hand/right_hand.xml")
            .to_str()
            .unwrap(),
    );
}
