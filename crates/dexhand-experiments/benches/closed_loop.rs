//! One simulated second of the default closed loop (reduced ESDLS at 1 kHz, 20 motors at
//! 50 kHz, contacts at 25 kHz) on the sphere grasp; real-time factor = 1 s / median.

use criterion::{criterion_group, criterion_main, Criterion};
use dexhand_experiments::closed_loop::{run_loop_scenario, LoopScenario, LoopScenarioSettings};

fn closed_loop(c: &mut Criterion) {
    let model = dexhand::model::builtin::shadow_hand();
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    for (name, method) in [("reduced-esdls", "reduced-esdls"), ("dls", "dls")] {
        let mut s = LoopScenarioSettings {
            duration: Some(1.0),
            record_every: 1000,
            ..LoopScenarioSettings::default()
        };
        s.loop_settings.ik_method = dexhand::ik::IkMethod::from_name(method).unwrap();
        g.bench_function(format!("grasp_1s_{name}"), |b| {
            b.iter(|| run_loop_scenario(&model, LoopScenario::GraspSphere, &s).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, closed_loop);
criterion_main!(benches);
