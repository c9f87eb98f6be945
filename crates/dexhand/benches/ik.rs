//! IK benchmarks: one step (FK + Jacobian + the method's solve, with
//! the driver's limit handling) of every method on the 24-joint hand, and whole solves of
//! seeded reachable problems, and one step with pose blocks (`ik_step_pose`). Fixtures are
//! built outside the timed closures; the states a step is timed at come from real solves (the
//! first iterations from mid-range). Compare methods by their ratio to the DLS step measured
//! in the same run.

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
        bench_steps(&mut g, &model, name, &states);
    }
    g.finish();
}

/// One iteration of method `name` per call, cycling through `states` (`(q, targets)`).
fn bench_steps(
    g: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>,
    model: &dexhand::HandModel,
    name: &str,
    states: &[(Vec<f64>, Targets)],
) {
    let mut ik = IkSolve::new(
        model,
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
            black_box(ik.iterate(model, &states[k].1, &mut q).unwrap());
        })
    });
}

/// Pose versions of [`states`]: the index and thumb tips aim their whole frame (the source
/// configuration's), the middle finger its z axis: 6 + 5 + 3 + 3 + 6 = 23 rows.
fn pose_states(model: &dexhand::HandModel) -> Vec<(Vec<f64>, Targets)> {
    let mut data = dexhand::HandData::new(model);
    let mut out = Vec::new();
    let mut ik = IkSolve::new(model, IkMethod::Sdls, IkSettings::default()).unwrap();
    for p in reachable_problems(model, 16, 11) {
        dexhand::kinematics::forward_kinematics(model, &mut data, &p.q_source).unwrap();
        let mut t = p.targets.clone();
        for (tip, full) in [(0, true), (1, false), (4, true)] {
            let name = &model.tip_names()[tip];
            let pos = data.tip_position(tip);
            let r = data.tip_poses[tip].rotation;
            if full {
                let q = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
                t.set_pose(model, name, [pos.x, pos.y, pos.z], [q.w, q.i, q.j, q.k])
                    .unwrap();
            } else {
                let d = r * nalgebra::Vector3::z();
                t.set_direction(model, name, [pos.x, pos.y, pos.z], [d.x, d.y, d.z])
                    .unwrap();
            }
        }
        let mut q = model.mid_range();
        for _ in 0..8 {
            out.push((q.clone(), t.clone()));
            ik.iterate(model, &t, &mut q).unwrap();
        }
    }
    out
}

/// One step with pose blocks (23 rows) of the main methods, to compare with `ik_step`.
fn step_pose(c: &mut Criterion) {
    let model = shadow_hand();
    let states = pose_states(&model);
    let mut g = c.benchmark_group("ik_step_pose");
    for name in ["dls", "sdls", "reduced-sdls"] {
        bench_steps(&mut g, &model, name, &states);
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

criterion_group!(benches, step, step_pose, solve);
criterion_main!(benches);
