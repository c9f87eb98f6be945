//! Python bindings of dexhand: the extension module `dexhand._dexhand`, re-exported by the
//! pure-Python package `dexhand` (`python/dexhand`), built by maturin (`pip install .` at the
//! repository root).
//!
//! One concern per file: [`hand`] (the `Hand` class: models, FK, Jacobians, IK and batches),
//! [`ik_options`] (method and keyword options, as the CLI maps its flags), [`ik_result`]
//! (`IkResult`), [`svd`] (`svd_estimate`), [`control`] (the chapter-4 scenarios),
//! [`targets`] (fingertip targets: positions, poses, directions, weights), [`retarget`]
//! (`Retargeter`: human hand keypoints to joint motion), [`convert`]
//! (Python <-> Rust values) and [`errors`] (`ValueError` / `DexhandError`, and
//! the panic guard every entry point runs in).
#![warn(missing_docs)]

pub mod control;
pub mod convert;
pub mod errors;
pub mod hand;
pub mod ik_options;
pub mod ik_result;
pub mod retarget;
pub mod svd;
pub mod targets;

use pyo3::prelude::*;

/// Raises a Rust panic inside the guard, for the test suite: proves that a panic becomes a
/// `DexhandError` and leaves the interpreter running.
#[pyfunction]
fn _raise_internal_panic() -> PyResult<()> {
    errors::guard(|| -> PyResult<()> { panic!("deliberate panic for the test suite") })
}

/// Raises the error of a numerical IK failure (a Cholesky factor that fails), for the test
/// suite: proves that the `DexhandError` says the cause, not only the method.
#[pyfunction]
fn _raise_ik_numerical_error() -> PyResult<()> {
    Err(errors::ik_error(dexhand::ik::IkError::Numerical {
        method: "sdls",
        source: dexhand::linalg::LinalgError::NotPositiveDefinite {
            pivot: 2,
            value: -1.0,
        },
    }))
}

/// Number of worker threads `Hand.ik_batch` uses by default (rayon's global pool: one per
/// core unless `RAYON_NUM_THREADS` says otherwise).
#[pyfunction]
fn default_threads() -> usize {
    rayon::current_num_threads()
}

/// dexhand's Rust core: whole-hand kinematics, SDLS-family IK and tendon-driven joint
/// control. Use it through the `dexhand` package.
#[pymodule]
fn _dexhand(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DexhandError", m.py().get_type::<errors::DexhandError>())?;
    m.add_class::<hand::Hand>()?;
    m.add_class::<ik_result::IkResult>()?;
    m.add_class::<retarget::PyRetargeter>()?;
    m.add(
        "IK_OPTIONS",
        ik_options::OPTIONS
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect::<std::collections::BTreeMap<_, _>>(),
    )?;
    m.add(
        "METHODS",
        dexhand::ik::IkMethod::NAMES
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>(),
    )?;
    m.add_function(wrap_pyfunction!(svd::svd_estimate, m)?)?;
    m.add_function(wrap_pyfunction!(control::control_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(control::control_keys, m)?)?;
    m.add_function(wrap_pyfunction!(control::control_run, m)?)?;
    m.add_function(wrap_pyfunction!(default_threads, m)?)?;
    m.add_function(wrap_pyfunction!(_raise_internal_panic, m)?)?;
    m.add_function(wrap_pyfunction!(_raise_ik_numerical_error, m)?)?;
    Ok(())
}
