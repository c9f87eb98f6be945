//! The kinematic hot path allocates nothing: a counting global allocator fails the test if
//! forward kinematics, the Jacobian or its derivative touch the heap.

use dexhand::kinematics::{compute_jacobians, forward_kinematics, jacobian_derivative};
use dexhand::model::builtin::shadow_hand;
use dexhand::HandData;
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Allocations made by this thread (tests run on parallel threads).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

fn count() {
    // try_with: the thread-local may be gone while a thread shuts down
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn fk_jacobian_and_derivative_allocate_nothing() {
    let model = shadow_hand();
    let mut data = HandData::new(&model);
    let q = model.mid_range();
    let mut dj = DMatrix::zeros(15, 24);
    let mut djr = DMatrix::zeros(15, 24);
    // warm up
    forward_kinematics(&model, &mut data, &q).unwrap();
    compute_jacobians(&model, &mut data);
    let before = allocations();
    for _ in 0..10 {
        forward_kinematics(&model, &mut data, &q).unwrap();
        compute_jacobians(&model, &mut data);
        for j in 0..24 {
            jacobian_derivative(&model, &data, j, &mut dj, Some(&mut djr));
        }
    }
    let after = allocations();
    assert_eq!(after - before, 0, "the kinematic hot path allocated");
}

/// Asserts that, for every IK method, five iterations from mid-range on each of `targets`
/// allocate nothing once a first iteration has sized the workspaces; `what` names the
/// iterations in the message.
fn assert_ik_iterations_allocate_nothing(
    model: &dexhand::HandModel,
    targets: &[dexhand::ik::Targets],
    what: &str,
) {
    use dexhand::ik::{IkMethod, IkSettings, IkSolve};
    for name in IkMethod::NAMES {
        let mut ik = IkSolve::new(
            model,
            IkMethod::from_name(name).unwrap(),
            IkSettings::default(),
        )
        .unwrap();
        let mut q = model.mid_range();
        // the first iteration sizes the workspaces
        ik.iterate(model, &targets[0], &mut q).unwrap();
        let mid = model.mid_range();
        let before = allocations();
        for t in targets {
            q.copy_from_slice(&mid);
            for _ in 0..5 {
                ik.iterate(model, t, &mut q).unwrap();
            }
        }
        let after = allocations();
        assert_eq!(after - before, 0, "{name}: {what} allocated");
    }
}

#[test]
fn ik_iterations_allocate_nothing() {
    use dexhand::ik::problems::reachable_problems;
    let model = shadow_hand();
    let targets: Vec<_> = reachable_problems(&model, 4, 3)
        .into_iter()
        .map(|p| p.targets)
        .collect();
    assert_ik_iterations_allocate_nothing(&model, &targets, "an IK iteration");
}

#[test]
fn ik_iterations_with_pose_blocks_allocate_nothing() {
    use dexhand::ik::problems::reachable_problems;
    use dexhand::ik::Targets;
    let model = shadow_hand();
    // the same problems with a frame on the index finger and a direction on the thumb
    let mut data = HandData::new(&model);
    let targets: Vec<Targets> = reachable_problems(&model, 4, 5)
        .into_iter()
        .map(|p| {
            forward_kinematics(&model, &mut data, &p.q_source).unwrap();
            let mut t = p.targets.clone();
            let pf = data.tip_position(0);
            let q = nalgebra::UnitQuaternion::from_rotation_matrix(&data.tip_poses[0].rotation);
            t.set_pose(&model, "fftip", [pf.x, pf.y, pf.z], [q.w, q.i, q.j, q.k])
                .unwrap();
            let pt = data.tip_position(4);
            let d = data.tip_poses[4].rotation * nalgebra::Vector3::z();
            t.set_direction(&model, "thtip", [pt.x, pt.y, pt.z], [d.x, d.y, d.z])
                .unwrap();
            t
        })
        .collect();
    assert_ik_iterations_allocate_nothing(&model, &targets, "an IK iteration with pose blocks");
}

#[test]
fn a_closed_loop_tick_allocates_nothing() {
    use dexhand::sim::object::{ObjectSpec, Sphere};
    use dexhand::sim::{ClosedLoop, LoopSettings};
    use nalgebra::Vector3;
    let model = shadow_hand();
    let q0 = model.mid_range();
    let mut data = HandData::new(&model);
    forward_kinematics(&model, &mut data, &q0).unwrap();
    // a sphere in front of the palm, out of reach of the tips' small motion
    let object = ObjectSpec::Sphere(Sphere {
        center: [0.0, -0.2, 0.35],
        radius: 0.02,
        mount: None,
    });
    let mut cl = ClosedLoop::new(model.clone(), LoopSettings::default(), object, &q0).unwrap();
    // targets 2 mm off the start: the IK works every tick
    let targets: Vec<Vector3<f64>> = (0..model.n_tips())
        .map(|t| data.tip_position(t) + Vector3::new(0.0, -0.002, 0.0))
        .collect();
    let forces = vec![0.0; model.n_tips()];
    cl.set_targets(&targets, &forces).unwrap();
    // warm up
    for _ in 0..3 {
        cl.tick().unwrap();
    }
    let before = allocations();
    for _ in 0..20 {
        cl.set_targets(&targets, &forces).unwrap();
        cl.tick().unwrap();
    }
    assert_eq!(allocations() - before, 0, "a closed-loop tick allocated");
    assert!(cl.state.ik_last.max_error.is_finite());
    assert!(cl.state.time > 0.0);
}

#[test]
fn ik_iterations_on_a_hand_with_mimic_joints_allocate_nothing() {
    use dexhand::ik::problems::reachable_problems;
    // two fingers of three z joints; each finger's last two joints mimic its first
    let finger = |p: &str, x: f64| {
        format!(
            r#"<link name="{p}1"/><link name="{p}2"/><link name="{p}3"/><link name="{p}tip"/>
            <joint name="{p}a" type="revolute"><parent link="base"/><child link="{p}1"/>
              <origin xyz="{x} 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            <joint name="{p}b" type="revolute"><parent link="{p}1"/><child link="{p}2"/>
              <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
            <joint name="{p}c" type="revolute"><parent link="{p}2"/><child link="{p}3"/>
              <origin xyz="0 0 0.04"/><axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/>
              <mimic joint="{p}b" multiplier="0.8" offset="0"/></joint>
            <joint name="{p}e" type="fixed"><parent link="{p}3"/><child link="{p}tip"/><origin xyz="0 0 0.03"/></joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="two"><link name="base"/>{}{}</robot>"#,
        finger("f", 0.02),
        finger("g", -0.02)
    );
    let model = dexhand::model::io::urdf::parse_urdf_str(&urdf, "two.urdf".as_ref(), None)
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(model.independent_joints().len(), 4);
    let targets: Vec<_> = reachable_problems(&model, 4, 3)
        .into_iter()
        .map(|p| p.targets)
        .collect();
    assert_ik_iterations_allocate_nothing(&model, &targets, "an IK iteration with mimics");
}

/// The retargeter's per-frame step (gate, targets, box, IK, FK) allocates nothing after the
/// first frame, in every mode.
#[test]
fn a_retargeting_step_allocates_nothing() {
    use dexhand::retarget::{builtin_map, HumanHand, RetargetMode, RetargetSettings, Retargeter};
    let model = shadow_hand();
    let map = builtin_map(&model).unwrap();
    let frames = HumanHand::new().open_fist_pinch(30.0, 0.5);
    for mode in [
        RetargetMode::Vector,
        RetargetMode::Position,
        RetargetMode::Pinch,
    ] {
        let mut r = Retargeter::new(&model, &map, mode, RetargetSettings::default()).unwrap();
        r.step(frames[0].t, &frames[0].keypoints).unwrap();
        r.step(frames[1].t, &frames[1].keypoints).unwrap();
        let before = allocations();
        for f in &frames[2..] {
            r.step(f.t, &f.keypoints).unwrap();
        }
        assert_eq!(
            allocations() - before,
            0,
            "a {mode} retargeting step allocated"
        );
    }
}
