use dexhand::ik::*;
use dexhand::kinematics::forward_kinematics;
use dexhand::model::builtin::shadow_hand;
use dexhand::HandData;
fn main() {
    let model = shadow_hand();
    let mut data = HandData::new(&model);
    let mut s: u64 = 1;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut problems = Vec::new();
    for _ in 0..200 {
        let q: Vec<f64> = (0..24)
            .map(|j| model.lower()[j] + (model.upper()[j] - model.lower()[j]) * rnd())
            .collect();
        forward_kinematics(&model, &mut data, &q).unwrap();
        let mut t = Targets::new(&model);
        for tip in 0..5 {
            let p = data.tip_position(tip);
            t.set(&model, &model.tip_names()[tip].clone(), [p.x, p.y, p.z])
                .unwrap();
        }
        problems.push(t);
    }
    for name in IkMethod::NAMES {
        let method = IkMethod::from_name(name).unwrap();
        let mut ik = IkSolve::new(&model, method, IkSettings::default()).unwrap();
        let t0 = std::time::Instant::now();
        let (mut ok, mut iters, mut lim) = (0, 0, 0);
        for p in &problems {
            let r = ik.solve(&model, p, None).unwrap();
            if r.status == IkStatus::Converged {
                ok += 1;
            }
            if r.limits_ok {
                lim += 1;
            }
            iters += r.iterations;
        }
        let dt = t0.elapsed().as_secs_f64() / problems.len() as f64;
        println!(
            "{name:20} converged {ok}/200 limits_ok {lim} mean iters {:.1} mean time {:.1} us",
            iters as f64 / 200.0,
            dt * 1e6
        );
    }
}
