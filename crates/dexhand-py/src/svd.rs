//! `dexhand.svd_estimate`: the thesis's Algorithm 3, as the CLI's `dexhand svd --method
//! estimate`.

use crate::convert::{array1, array2};
use crate::errors::{guard, linalg_error, value_error};
use dexhand::linalg::{SvdEstimate, SvdEstimateSettings};
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// `(s, U, V)` as numpy arrays.
type Triples<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// Estimates the `count` smallest singular triples of `matrix` (2-D, finite; default all
/// `min(m, n)`) by the thesis's Algorithm 3: inverse iteration on the Gram matrix with `k`
/// iterations per value, each found value deflated. The same computation as the CLI's
/// `dexhand svd --method estimate --k K --count D`.
///
/// Returns `(s, U, V)`: `s` of shape `(count,)` in descending order (as numpy's `svd`),
/// `U` of shape `(m, count)` and `V` of shape `(n, count)` with `matrix @ V[:, i] ~= s[i] *
/// U[:, i]`. Raises `ValueError` for an empty or non-finite matrix, `k < 1`, or `count`
/// outside `1..=min(m, n)`.
#[pyfunction]
#[pyo3(signature = (matrix, k=None, count=None), text_signature = "(matrix, k=3, count=None)")]
pub fn svd_estimate<'py>(
    py: Python<'py>,
    matrix: &Bound<'py, PyAny>,
    k: Option<&Bound<'py, PyAny>>,
    count: Option<&Bound<'py, PyAny>>,
) -> PyResult<Triples<'py>> {
    guard(|| {
        let (m, n, values) = crate::convert::matrix(matrix, "matrix")?;
        let iterations = match k.filter(|k| !k.is_none()) {
            None => SvdEstimateSettings::default().iterations,
            Some(k) => crate::convert::count(k, "k")?,
        };
        if iterations == 0 {
            return Err(value_error("k: expected an int >= 1"));
        }
        let size = m.min(n);
        let wanted = match count.filter(|c| !c.is_none()) {
            None => None,
            Some(c) => {
                let d = crate::convert::count(c, "count")?;
                if d == 0 || d > size {
                    return Err(value_error(format!(
                        "count = {d}: expected 1..={size} for a {m} x {n} matrix"
                    )));
                }
                Some(d)
            }
        };
        let a = DMatrix::from_fn(m, n, |r, c| values[r * n + c]);
        let mut est = SvdEstimate::new(
            m,
            n,
            SvdEstimateSettings {
                iterations,
                warm_start: false,
            },
        );
        est.compute(&a, wanted).map_err(linalg_error)?;
        // descending, as numpy and the CLI
        let d = est.count();
        let mut order: Vec<usize> = (0..d).collect();
        order.sort_by(|&x, &y| {
            est.sigma[y]
                .partial_cmp(&est.sigma[x])
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let s: Vec<f64> = order.iter().map(|&i| est.sigma[i]).collect();
        let mut u = Vec::with_capacity(m * d);
        for r in 0..m {
            u.extend(order.iter().map(|&i| est.u[(r, i)]));
        }
        let mut v = Vec::with_capacity(n * d);
        for r in 0..n {
            v.extend(order.iter().map(|&i| est.v[(r, i)]));
        }
        Ok((array1(py, &s), array2(py, m, d, u)?, array2(py, n, d, v)?))
    })
}
