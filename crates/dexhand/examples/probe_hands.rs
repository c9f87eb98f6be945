use dexhand::ik::problems::ReachableProblems;
use dexhand::ik::{IkMethod, IkSettings, IkSolve, IkStatus};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = dexhand::model::load_model(&args[1]).unwrap();
    let n: usize = args[2].parse().unwrap();
    let restart_below: f64 = args[3].parse().unwrap();
    let restarts: usize = args[4].parse().unwrap();
    let mut s = IkSettings::default();
    s.restart_below = restart_below;
    s.restarts = restarts;
    if args.len() > 5 {
        s.max_iterations = args[5].parse().unwrap();
    }
    let mut ik = IkSolve::new(&model, IkMethod::Sdls, s).unwrap();
    let (mut ok, mut it) = (0, 0);
    let mut fails = vec![];
    for (k, p) in ReachableProblems::new(
        &model,
        std::env::var("SEED")
            .map(|s| s.parse().unwrap())
            .unwrap_or(7),
    )
    .take(n)
    .enumerate()
    {
        let r = ik.solve(&model, &p.targets, None).unwrap();
        it += r.iterations;
        if r.status == IkStatus::Converged && r.limits_ok {
            ok += 1
        } else {
            fails.push((k, r.status, r.max_error * 1e3, r.iterations));
        }
    }
    println!("{} / {} mean it {:.1}", ok, n, it as f64 / n as f64);
    for f in fails.iter().take(12) {
        println!("{:?}", f);
    }
}
