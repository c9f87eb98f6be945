//! Retargeting the built-in Shadow Hand from a generated human hand (open -> fist -> open ->
//! pinch -> open, 30 fps): one causal frame of `Retargeter::step` (the live path, warm-started,
//! inside the velocity bounds) per mode, and the whole offline run of the trajectory
//! (`retarget_offline`, time per frame by the throughput). The model, map and frames are
//! built outside the timed closures.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dexhand::model::builtin::shadow_hand;
use dexhand::retarget::{
    builtin_map, retarget_offline, HumanHand, OfflineSettings, RetargetMode, RetargetSettings,
    Retargeter,
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = shadow_hand();
    let map = builtin_map(&model).expect("the built-in hand has a map");
    let frames = HumanHand::new().open_fist_pinch(30.0, 1.5);
    // the trajectory starts and ends open: played in laps, its time shifted by a lap each time
    let lap = frames.last().map_or(0.0, |f| f.t) + 1.0 / 30.0;
    let mut g = c.benchmark_group("retarget");
    for (name, mode) in [
        ("vector", RetargetMode::Vector),
        ("position", RetargetMode::Position),
    ] {
        let mut r = Retargeter::new(&model, &map, mode, RetargetSettings::default())
            .expect("default settings are valid");
        let (mut k, mut laps) = (0, 0.0);
        g.bench_function(format!("step/{name}"), |b| {
            b.iter(|| {
                let f = &frames[k];
                let step = r
                    .step(f.t + laps * lap, black_box(&f.keypoints))
                    .expect("generated frames are valid");
                black_box(&step.q);
                k += 1;
                if k == frames.len() {
                    (k, laps) = (0, laps + 1.0);
                }
            })
        });
    }
    g.throughput(Throughput::Elements(frames.len() as u64));
    g.sample_size(10);
    for (name, mode) in [
        ("vector", RetargetMode::Vector),
        ("position", RetargetMode::Position),
    ] {
        g.bench_function(format!("offline/{name}"), |b| {
            b.iter(|| {
                let run = retarget_offline(
                    &model,
                    &map,
                    mode,
                    RetargetSettings::default(),
                    OfflineSettings::default(),
                    black_box(&frames),
                )
                .expect("generated frames are valid");
                black_box(run.steps.len())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
