//! FK + full whole-hand Jacobian of the 24-joint Shadow Hand: the
//! fixture builds the model, the data and seeded configurations outside the timed closure.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use dexhand::kinematics::{
    compute_jacobians, forward_kinematics, jacobian_derivative, jacobian_derivative_contraction,
};
use dexhand::model::builtin::shadow_hand;
use dexhand::random::SplitMix64;
use dexhand::HandData;
use nalgebra::DMatrix;
use std::hint::black_box;

fn configurations(model: &dexhand::HandModel, count: usize) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(42);
    (0..count).map(|_| rng.configuration(model)).collect()
}

fn bench(c: &mut Criterion) {
    let model = shadow_hand();
    let qs = configurations(&model, 64);
    let mut data = HandData::new(&model);
    let mut g = c.benchmark_group("kinematics");
    let mut k = 0;
    g.bench_function("fk", |b| {
        b.iter(|| {
            k = (k + 1) % qs.len();
            forward_kinematics(&model, &mut data, black_box(&qs[k])).unwrap();
        })
    });
    g.bench_function("fk+jacobian", |b| {
        b.iter(|| {
            k = (k + 1) % qs.len();
            forward_kinematics(&model, &mut data, black_box(&qs[k])).unwrap();
            compute_jacobians(&model, &mut data);
            black_box(&data.jacobian_position);
        })
    });
    // a fresh HandData with the FK and Jacobians of one configuration
    let kinematics_at_q3 = || {
        let mut d = HandData::new(&model);
        forward_kinematics(&model, &mut d, &qs[3]).unwrap();
        compute_jacobians(&model, &mut d);
        d
    };
    let mut dj = DMatrix::zeros(15, 24);
    g.bench_function("dJ/dq all 24 joints", |b| {
        b.iter_batched_ref(
            kinematics_at_q3,
            |d| {
                for j in 0..24 {
                    jacobian_derivative(&model, d, j, &mut dj, None);
                }
                black_box(&dj);
            },
            BatchSize::SmallInput,
        )
    });
    let lin: Vec<_> = (0..model.n_tips())
        .map(|t| nalgebra::Vector3::new(0.3, -0.2 + 0.1 * t as f64, 0.5))
        .collect();
    let ang = vec![nalgebra::Vector3::zeros(); model.n_tips()];
    let mut sums = vec![nalgebra::Vector3::zeros(); 2 * model.dof()];
    let mut contraction = DMatrix::zeros(model.dof(), model.dof());
    g.bench_function("w^T dJ/dq contraction", |b| {
        b.iter_batched_ref(
            kinematics_at_q3,
            |d| {
                jacobian_derivative_contraction(&model, d, &lin, &ang, &mut sums, &mut contraction);
                black_box(&contraction);
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
