//! IK benchmarks (STYLE.md practice 15): one step (FK + Jacobian + the method's solve, with
//! the driver's limit handling) of every method on the 24-joint hand, and whole solves of
//! seeded reachable problems. Fixtures are built outside the timed closures; the states a
//! step is timed at come from real solves (the first iterations from mid-range). Compare
//! methods by their ratio to the DLS step measured in the same run.

use criterion::{criterion_group, criterion_main, Criterion};
use dexhand::ik::problems::reachable_problems;
use dexhand::ik::{IkMethod, IkSettings, IkSolve, Targets};
use dexhand::model::builtin::shadow_hand;
use std::hint::black_box;

/// `(q, targets)` states along the first iterations of seeded solves.
fn states(model: &dexhand::HandModel) -> Vec<(Vec<f64>, Targets)> {
    let mut out = Vec::new();
    let mut ik = IkSolve::new(model, IkMethod::Sdls, IkSettings::default()).unwrap();
    for p in reachable_problems(model, 16, 11) {
        let mut q = model.mid_range();
        for _ in 0..8 {
            out.push((q.clone(), p.targets.clone()));
            ik.iterate(model, &p.targets, &mut q).unwrap();
        }
    }
    out
}

fn step(c: &mut Criterion) {
    let model = shadow_hand();
    let states = states(&model);
    let mut g = c.benchmark_group("ik_step");
    for name in [
        "dls",
        "sdls",
        "reduced-sdls",
        "reduced-sdls-exact",
        "pinv",
        "transpose",
        "dls-values",
        "esdls",
        "reduced-esdls",
    ] {
        let mut ik = IkSolve::new(
            &model,
            IkMethod::from_name(name).unwrap(),
            IkSettings::default(),
        )
        .unwrap();
        let mut q = vec![0.0; model.dof()];
        let mut k = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % states.len();
                q.copy_from_slice(&states[k].0);
                black_box(ik.iterate(&model, &states[k].1, &mut q).unwrap());
            })
        });
    }
    g.finish();
}

fn solve(c: &mut Criterion) {
    let model = shadow_hand();
    let problems = reachable_problems(&model, 32, 5);
    let mut g = c.benchmark_group("ik_solve_32_problems");
    g.sample_size(10);
    for name in ["dls", "sdls", "reduced-sdls"] {
        let mut ik = IkSolve::new(
            &model,
            IkMethod::from_name(name).unwrap(),
            IkSettings::default(),
        )
        .unwrap();
        g.bench_function(name, |b| {
            b.iter(|| {
                for p in &problems {
                    black_box(ik.solve(&model, &p.targets, None).unwrap());
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, step, solve);
criterion_main!(benches);
