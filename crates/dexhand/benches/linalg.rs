//! The eigendecomposition of the whole hand's `J J^T` (15 x 15) behind the SDLS step: the
//! dense Householder + QR iteration ([`SymmetricEigen`], after forming `J J^T`) against the
//! tree-structured one ([`TreeGramEigen`]: 3 x 3 blocks plus one rank-one update per wrist
//! joint), and the whole thin SVD both ways ([`GramSvd`]). The fixture builds seeded in-limit
//! configurations' Jacobians outside the timed closures.

use criterion::{criterion_group, criterion_main, Criterion};
use dexhand::kinematics::{compute_jacobians, forward_kinematics};
use dexhand::linalg::{gram_rows, GramSvd, SymmetricEigen, TreeGramEigen};
use dexhand::model::builtin::shadow_hand;
use dexhand::random::SplitMix64;
use dexhand::HandData;
use nalgebra::DMatrix;
use std::hint::black_box;

/// Position Jacobians (15 x 24) of `count` seeded in-limit configurations.
fn jacobians(count: usize) -> Vec<DMatrix<f64>> {
    let model = shadow_hand();
    let mut data = HandData::new(&model);
    let mut rng = SplitMix64::new(7);
    (0..count)
        .map(|_| {
            let q = rng.configuration(&model);
            forward_kinematics(&model, &mut data, &q).unwrap();
            compute_jacobians(&model, &mut data);
            data.jacobian_position.clone()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let js = jacobians(64);
    let (m, n) = js[0].shape();
    let blocks: Vec<(usize, usize)> = (0..m / 3).map(|b| (3 * b, 3)).collect();
    let mut g = c.benchmark_group("gram_eigen");
    let mut k = 0;
    let mut gram = DMatrix::zeros(m, m);
    let mut dense = SymmetricEigen::new(m);
    g.bench_function("dense", |b| {
        b.iter(|| {
            k = (k + 1) % js.len();
            gram_rows(black_box(&js[k]), &mut gram);
            dense.compute(&gram).unwrap();
            black_box(&dense.values);
        })
    });
    let mut tree = TreeGramEigen::new(m);
    g.bench_function("tree", |b| {
        b.iter(|| {
            k = (k + 1) % js.len();
            assert!(tree.compute(black_box(&js[k]), &blocks).unwrap());
            black_box(&tree.values);
        })
    });
    g.finish();
    let mut g = c.benchmark_group("gram_svd");
    let mut svd = GramSvd::new(m, n);
    g.bench_function("dense", |b| {
        b.iter(|| {
            k = (k + 1) % js.len();
            svd.compute(black_box(&js[k])).unwrap();
            black_box(&svd.sigma);
        })
    });
    g.bench_function("tree", |b| {
        b.iter(|| {
            k = (k + 1) % js.len();
            svd.compute_blocked(black_box(&js[k]), &blocks).unwrap();
            black_box(&svd.sigma);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
