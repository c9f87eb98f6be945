use dexhand::ik::*;
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::model::builtin::shadow_hand;
use dexhand::HandData;
fn main() {
    let model = shadow_hand();
    let mut data = HandData::new(&model);
    for (j, n) in model.joint_names().iter().enumerate() {
        println!("{j} {n} [{:.3},{:.3}]", model.lower()[j], model.upper()[j]);
    }
    println!("{:?}", model.couplings());
    let mut q = vec![0.0; 24];
    forward_kinematics(&model, &mut data, &q).unwrap();
    for t in 0..5 {
        println!("q0 tip {} {:?}", model.tip_names()[t], data.tip_position(t));
    }
    for j in 0..24 {
        println!(
            "axis {} {:?} at {:?}",
            model.joint_names()[j],
            data.joint_axes[j],
            data.joint_origins[j]
        );
    }
    // flexed
    for j in [3, 4, 5, 7, 8, 9, 11, 12, 13, 16, 17, 18] {
        q[j] = 0.5;
    }
    forward_kinematics(&model, &mut data, &q).unwrap();
    for t in 0..5 {
        println!(
            "flex tip {} {:?}",
            model.tip_names()[t],
            data.tip_position(t)
        );
    }
    compute_jacobians(&model, &mut data);
    // IK timing: small moves from a config
    for name in IkMethod::NAMES {
        let method = IkMethod::from_name(name).unwrap();
        for it in [1usize, 2, 3] {
            let mut s = IkSettings::default();
            s.max_iterations = it;
            let mut ik = IkSolve::new(&model, method, s).unwrap();
            let mut tg = Targets::new(&model);
            let mut qq = q.clone();
            let t0 = std::time::Instant::now();
            let n = 2000;
            for k in 0..n {
                forward_kinematics(&model, &mut data, &q).unwrap();
                for t in 0..5 {
                    let p = data.tip_position(t)
                        + nalgebra::Vector3::new(0.002 * ((k as f64) * 0.01).sin(), 0.001, 0.0);
                    tg.set(&model, &model.tip_names()[t].clone(), [p.x, p.y, p.z])
                        .unwrap();
                }
                let r = ik.solve(&model, &tg, Some(&qq)).unwrap();
                qq.copy_from_slice(&r.q);
            }
            println!(
                "{name:20} iters {it}: {:.1} us/solve",
                t0.elapsed().as_secs_f64() / n as f64 * 1e6
            );
        }
    }
}
