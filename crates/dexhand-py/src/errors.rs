//! The two error channels of the bindings and the panic guard.
//!
//! - `ValueError`: the caller's input is invalid (a wrong shape or type, NaN, an unknown tip,
//!   joint, method, option or setting, a value out of its range). The library's
//!   [`InputError`] and the scenario layer's key/value errors land here.
//! - [`DexhandError`]: dexhand could not do what was asked with valid arguments: a model file
//!   that cannot be read or is malformed ([`ModelError`]), a numerical failure, a simulation
//!   that diverged, or an internal error (a Rust panic, caught by [`guard`]).
//!
//! Every entry point that computes runs inside [`guard`] (work done without the GIL catches
//! its panics itself, with [`internal_error_message`]), so no Rust panic reaches the
//! interpreter as anything but a `DexhandError`. The plain getters cannot panic.

use dexhand::control::ControlError;
use dexhand::ik::IkError;
use dexhand::linalg::LinalgError;
use dexhand::{InputError, ModelError};
use dexhand_experiments::chapter4::JointError;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::PyErr;
use pyo3::PyResult;
use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

pyo3::create_exception!(
    dexhand,
    DexhandError,
    PyException,
    "dexhand could not do what was asked with valid arguments: a model file that cannot be \
     read or is malformed, a numerical failure, a diverged simulation, or an internal error. \
     Invalid arguments raise ValueError instead."
);

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// A `DexhandError` with `message`.
pub fn dexhand_error(message: impl Into<String>) -> PyErr {
    DexhandError::new_err(message.into())
}

/// Invalid input: `ValueError` with the library's message.
pub fn input_error(e: InputError) -> PyErr {
    value_error(e.to_string())
}

/// A model that cannot be loaded: `DexhandError` with the library's message.
pub fn model_error(e: ModelError) -> PyErr {
    let mut message = e.to_string();
    // the I/O cause (e.g. "No such file or directory") is the part a user needs
    if let ModelError::Io { source, .. } = &e {
        message = format!("{message}: {source}");
    }
    dexhand_error(message)
}

/// An IK error: invalid input is a `ValueError`, a numerical failure a `DexhandError` that
/// says its cause (the error shows only the method; the decomposition's failure is its
/// source).
pub fn ik_error(e: IkError) -> PyErr {
    match e {
        IkError::Input(e) => input_error(e),
        IkError::Numerical { source, .. } => dexhand_error(format!("{e}: {source}")),
    }
}

/// A linear-algebra failure (only possible for non-finite data): `DexhandError`.
pub fn linalg_error(e: LinalgError) -> PyErr {
    dexhand_error(e.to_string())
}

/// A scenario error: unknown names, bad or out-of-range settings are `ValueError`s; a
/// simulation whose state stopped being finite is a `DexhandError`.
pub fn scenario_error(e: JointError) -> PyErr {
    match e {
        JointError::Control(ControlError::NonFinite { .. }) => dexhand_error(e.to_string()),
        _ => value_error(e.to_string()),
    }
}

/// The text of a panic payload.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// The message of a caught panic, as the `DexhandError` says it.
pub fn internal_error_message(payload: &(dyn Any + Send)) -> String {
    format!(
        "internal error in dexhand (a bug, please report it): {}",
        panic_message(payload)
    )
}

/// Runs `body`, turning a Rust panic into a `DexhandError` (the interpreter goes on).
pub fn guard<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(result) => result,
        Err(payload) => Err(dexhand_error(internal_error_message(payload.as_ref()))),
    }
}
