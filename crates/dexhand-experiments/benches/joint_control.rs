//! Benchmark: 1 s of the `position` scenario at the default step (5 us), and one actuator
//! step. Prints the real-time factor (simulated seconds per wall-clock second).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use dexhand::actuation::{Actuator, ActuatorState, ExternalLoad};
use dexhand::control::simulation::{simulate, SimulationSetup};
use dexhand_experiments::chapter4::{JointScenario, JointSettings};
use std::time::{Duration, Instant};

fn position_setup() -> SimulationSetup {
    let mut s: JointSettings = JointScenario::Position.default_settings();
    s.set("duration", "1.0").unwrap();
    s.setup(JointScenario::Position).unwrap()
}

fn bench(c: &mut Criterion) {
    let setup = position_setup();
    let mut g = c.benchmark_group("actuator");
    g.sample_size(20).measurement_time(Duration::from_secs(8));
    g.bench_function("position_scenario_1s_dt5us", |b| {
        b.iter(|| black_box(simulate(black_box(&setup)).unwrap().steps))
    });
    let act = Actuator::new(setup.actuator, setup.dt).unwrap();
    let load = ExternalLoad::default();
    g.bench_function("actuator_step", |b| {
        let mut s = ActuatorState::at_rest(0.3);
        let mut k = 0u64;
        b.iter(|| {
            k += 1;
            act.step(
                &mut s,
                black_box(if k % 40_000 < 20_000 { 6.0 } else { -6.0 }),
                &load,
                0.0,
            );
            black_box(s.speed)
        })
    });
    g.finish();
    // real-time factor from a median of plain timings (criterion prints its own estimates)
    let mut times: Vec<f64> = (0..15)
        .map(|_| {
            let t0 = Instant::now();
            black_box(simulate(&setup).unwrap());
            t0.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let median = times[times.len() / 2];
    println!(
        "position scenario, 1 s simulated at dt = {} s: median {:.2} ms wall => real-time factor {:.0}x",
        setup.dt,
        median * 1e3,
        setup.duration / median
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
