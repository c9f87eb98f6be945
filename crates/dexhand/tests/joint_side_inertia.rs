//! The built-in Shadow Hand's joint-side inertias ([`SHADOW_JOINT_SIDE_INERTIA`]) are the
//! official URDF's `<inertial>` data reduced to each motor's coordinate.

mod common;

use common::shared_dir;
use dexhand::model::builtin::{SHADOW_JOINT_SIDE_INERTIA, SHADOW_SPLIT_INERTIA};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::HashMap;

/// Pose of a URDF `<origin>` as rotation and translation.
fn pose(p: &urdf_rs::Pose) -> (Rotation3<f64>, Vector3<f64>) {
    let r = Rotation3::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]);
    (r, Vector3::new(p.xyz[0], p.xyz[1], p.xyz[2]))
}

/// Inertia about the motion `u` (joint name -> joint speed per unit motor speed) of every
/// link at the zero configuration: `sum m |v_c|^2 + w^T I w` (kinetic energy times 2).
fn motion_inertia(robot: &urdf_rs::Robot, u: &[(String, f64)]) -> f64 {
    // world pose of every link and the world axis/point of every joint, walked from the root
    let children: HashMap<&str, Vec<&urdf_rs::Joint>> =
        robot.joints.iter().fold(HashMap::new(), |mut m, j| {
            m.entry(j.parent.link.as_str()).or_default().push(j);
            m
        });
    let child_links: Vec<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let root = robot
        .links
        .iter()
        .find(|l| !child_links.contains(&l.name.as_str()))
        .expect("a root link");
    // (link, rotation, origin, twists of its ancestors' moving joints: (axis, point, speed))
    type Twist = (Vector3<f64>, Vector3<f64>, f64);
    type Visit<'a> = (&'a str, Rotation3<f64>, Vector3<f64>, Vec<Twist>);
    let mut stack: Vec<Visit> = vec![(
        root.name.as_str(),
        Rotation3::identity(),
        Vector3::zeros(),
        vec![],
    )];
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut total = 0.0;
    while let Some((name, r, p, twists)) = stack.pop() {
        let link = links[name];
        let (rc, pc) = pose(&link.inertial.origin);
        let com = p + r * pc;
        let (mut w, mut v) = (Vector3::zeros(), Vector3::zeros());
        for (axis, point, speed) in &twists {
            w += axis * *speed;
            v += axis.cross(&(com - point)) * *speed;
        }
        let i = &link.inertial.inertia;
        let local = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let rw = (r * rc).into_inner();
        let world = rw * local * rw.transpose();
        total += link.inertial.mass.value * v.norm_squared() + w.dot(&(world * w));
        for j in children.get(name).into_iter().flatten() {
            let (rj, pj) = pose(&j.origin);
            let (r2, p2) = (r * rj, p + r * pj);
            let mut t = twists.clone();
            let short = j.name.rsplit('_').next().unwrap_or(&j.name);
            if let Some((_, speed)) = u.iter().find(|(n, _)| n == short) {
                let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
                t.push((r2 * a.normalize(), p2, *speed));
            }
            stack.push((j.child.link.as_str(), r2, p2, t));
        }
    }
    total
}

#[test]
fn builtin_joint_side_inertias_match_the_official_urdf() {
    let Some(shared) = shared_dir() else { return };
    let path = shared.join("models/sr_common/sr_hand_c6m2_right.urdf");
    let robot = urdf_rs::read_file(&path).unwrap();
    let mut wrong = Vec::new();
    for (motor, value) in SHADOW_JOINT_SIDE_INERTIA {
        // a pair's coordinate J0 = J1 + J2 moves each joint by half (the free split)
        let u: Vec<(String, f64)> = match motor.strip_suffix("J0") {
            Some(f) => vec![(format!("{f}J1"), 0.5), (format!("{f}J2"), 0.5)],
            None => vec![(motor.to_string(), 1.0)],
        };
        let urdf = motion_inertia(&robot, &u);
        if (urdf - value).abs() > 0.005 * urdf {
            wrong.push(format!(
                "{motor}: built-in {value:e}, URDF {urdf:.4e} kg m^2"
            ));
        }
    }
    for (motor, value) in SHADOW_SPLIT_INERTIA {
        let f = motor.strip_suffix("J0").unwrap();
        let u = vec![(format!("{f}J1"), 1.0), (format!("{f}J2"), -1.0)];
        let urdf = motion_inertia(&robot, &u);
        if (urdf - value).abs() > 0.005 * urdf {
            wrong.push(format!(
                "{motor} split: built-in {value:e}, URDF {urdf:.4e} kg m^2"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
