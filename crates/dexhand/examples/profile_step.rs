//! Runs 10 000 IK iterations of one method (default sdls) on seeded problems, for
//! `valgrind --tool=callgrind` (instruction counts are repeatable on a noisy machine):
//! `cargo build --release -p dexhand --example profile_step &&
//!  valgrind --tool=callgrind target/release/examples/profile_step sdls`
use dexhand::ik::problems::reachable_problems;
use dexhand::ik::*;
use dexhand::model::builtin::shadow_hand;
fn main() {
    let model = shadow_hand();
    let set = reachable_problems(&model, 50, 3);
    let name = std::env::args().nth(1).unwrap_or("sdls".into());
    let mut ik = IkSolve::new(
        &model,
        IkMethod::from_name(&name).unwrap(),
        IkSettings::default(),
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    let mut n = 0;
    for _ in 0..20 {
        for p in &set {
            let mut q = model.mid_range();
            for _ in 0..10 {
                ik.iterate(&model, &p.targets, &mut q).unwrap();
                n += 1;
            }
        }
    }
    println!(
        "{name}: {:.2} us/step",
        t0.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}
