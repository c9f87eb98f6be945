//! Unit tests of the tree eigensolver: eigenvalues and eigenvectors against nalgebra's dense
//! solver (SIMD and portable code), deflation, wide spectra, and the cases it declines.

use super::sort::{sort_indices, sort_indices_descending};
use super::*;
use crate::linalg::testing::lcg;

/// The descending sort by reversed runs is the stable descending insertion sort, ties
/// (in index order) included.
#[test]
fn descending_sort_equals_the_stable_descending_insertion_sort() {
    let mut seed = 5u64;
    for n in 0..20 {
        for _ in 0..20 {
            let key: Vec<f64> = (0..n)
                .map(|_| {
                    (lcg(&mut seed) * 6.0).round() + if n % 2 == 0 { 0.0 } else { lcg(&mut seed) }
                })
                .collect();
            let (mut a, mut b) = (vec![0; n], vec![0; n]);
            sort_indices(&mut a, &key, true);
            sort_indices_descending(&mut b, &key);
            assert_eq!(a, b, "{key:?}");
        }
    }
}

/// A tree-shaped `m x n` matrix: `shared` dense columns, then `per_block` private
/// columns per block of `rows` rows.
fn tree_matrix(
    n_blocks: usize,
    rows: usize,
    per_block: usize,
    shared: usize,
    seed: u64,
) -> (DMatrix<f64>, Vec<(usize, usize)>) {
    let m = n_blocks * rows;
    let n = shared + n_blocks * per_block;
    let mut s = seed;
    let mut j = DMatrix::zeros(m, n);
    for c in 0..shared {
        for r in 0..m {
            j[(r, c)] = lcg(&mut s);
        }
    }
    for b in 0..n_blocks {
        for c in 0..per_block {
            for r in 0..rows {
                j[(b * rows + r, shared + b * per_block + c)] = lcg(&mut s);
            }
        }
    }
    let blocks = (0..n_blocks).map(|b| (b * rows, rows)).collect();
    (j, blocks)
}

/// Eigenvalues against nalgebra's, orthonormality, and `A V = V diag(values)`, for the
/// SIMD kernels (where the CPU has them) and the portable code.
fn check(j: &DMatrix<f64>, blocks: &[(usize, usize)]) {
    check_with(j, blocks, false);
    if crate::linalg::simd_available() {
        check_with(j, blocks, true);
    }
}

fn check_with(j: &DMatrix<f64>, blocks: &[(usize, usize)], simd: bool) {
    let m = j.nrows();
    let a = j * j.transpose();
    let mut eig = TreeGramEigen::new(m);
    eig.simd = simd;
    assert!(eig.compute(j, blocks).unwrap(), "structure applies");
    let mut reference: Vec<f64> = a.clone().symmetric_eigenvalues().iter().copied().collect();
    reference.sort_by(|x, y| y.total_cmp(x));
    let scale = reference[0].max(1.0);
    for (x, y) in eig.values.iter().zip(&reference) {
        assert!((x - y).abs() < 1e-12 * scale, "eigenvalue {x} vs {y}");
    }
    for w in eig.values.windows(2) {
        assert!(w[0] >= w[1], "descending");
    }
    let v = &eig.vectors;
    let ortho = (v.transpose() * v - DMatrix::identity(m, m)).amax();
    assert!(ortho < 1e-13, "orthonormal: {ortho:e}");
    let residual = (&a * v
        - v * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(eig.values.clone())))
    .amax();
    assert!(residual < 1e-12 * scale, "residual {residual:e}");
}

#[test]
fn matches_dense_on_random_trees() {
    for seed in 0..40 {
        for shared in 0..=3 {
            let (j, blocks) = tree_matrix(5, 3, 4, shared, seed * 7 + shared as u64);
            check(&j, &blocks);
        }
    }
    // pose blocks (6 rows), direction blocks (5 rows), single-row blocks
    for (n_blocks, rows, per_block) in [(3, 6, 7), (4, 5, 6), (6, 1, 2)] {
        let (j, blocks) = tree_matrix(n_blocks, rows, per_block, 2, 11 + rows as u64);
        check(&j, &blocks);
    }
}

#[test]
fn identical_blocks_and_zero_weights_deflate_exactly() {
    // three identical finger blocks (FF, MF, RF in the same posture), a wrist column
    // that is zero on one block, and a rank-deficient block
    let (mut j, blocks) = tree_matrix(5, 3, 4, 2, 3);
    for b in 1..3 {
        for c in 0..4 {
            for r in 0..3 {
                j[(b * 3 + r, 2 + b * 4 + c)] = j[(r, 2 + c)];
            }
        }
    }
    for r in 0..3 {
        j[(3 + r, 0)] = j[(r, 0)];
        j[(6 + r, 0)] = j[(r, 0)];
        j[(r, 1)] = 0.0;
    }
    for c in 0..4 {
        j[(14, 2 + 4 * 4 + c)] = 0.0;
    }
    check(&j, &blocks);
    // no shared column at all: the block eigendecompositions alone
    let (j, blocks) = tree_matrix(4, 3, 3, 0, 5);
    check(&j, &blocks);
    // a zero matrix
    let j = DMatrix::zeros(6, 8);
    check(&j, &[(0, 3), (3, 3)]);
}

#[test]
fn widely_spread_spectrum() {
    // blocks scaled over 8 orders of magnitude, a strong shared column
    let (mut j, blocks) = tree_matrix(5, 3, 4, 2, 9);
    for b in 0..5 {
        let s = 10f64.powi(-2 * b as i32);
        for r in 0..3 {
            for c in 2..j.ncols() {
                j[(b * 3 + r, c)] *= s;
            }
        }
    }
    for r in 0..15 {
        j[(r, 0)] *= 100.0;
    }
    check(&j, &blocks);
}

#[test]
fn declines_what_it_cannot_structure() {
    let (j, blocks) = tree_matrix(5, 3, 4, 5, 1);
    let mut eig = TreeGramEigen::new(15);
    assert!(!eig.compute(&j, &blocks).unwrap(), "5 shared columns");
    let (j, _) = tree_matrix(5, 3, 4, 2, 1);
    assert!(!eig.compute(&j, &[(0, 15)]).unwrap(), "one block");
    assert!(!eig.compute(&j, &[(0, 3), (6, 9)]).unwrap(), "a gap");
    let mut bad = j.clone();
    bad[(4, 7)] = f64::NAN;
    assert_eq!(eig.compute(&bad, &blocks), Err(LinalgError::NotConverged));
    // finite entries whose squares overflow: an error, not NaN
    let huge = j.map(|x| x * 1e200);
    assert_eq!(eig.compute(&huge, &blocks), Err(LinalgError::NotConverged));
    // and the workspace still works afterwards
    assert!(eig.compute(&j, &blocks).unwrap());
    assert!(eig.values.iter().all(|x| x.is_finite()));
}
