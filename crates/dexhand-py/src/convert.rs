//! Conversions between Python objects and the library's inputs and outputs.
//!
//! Python to Rust: every conversion either succeeds or raises a `ValueError` that names the
//! argument (wrong types included, so one exception class covers all bad input). Rust to
//! Python: `float64` numpy arrays, dicts in the model's tip order.

use crate::errors::value_error;
use dexhand::kinematics::{check_configuration, configuration_from_pairs};
use dexhand::HandModel;
use numpy::ndarray::Array2;
use numpy::PyUntypedArrayMethods;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArray};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyString};

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// A 1-D sequence of numbers (a float64 array fast, any other array, list or tuple of
/// numbers), as `Vec<f64>`; `what` names the argument in errors. Values are not checked for
/// finiteness here.
pub fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.ndim() != 1 {
            return Err(value_error(format!(
                "{what}: expected a 1-D array, got {} dimensions (shape {:?})",
                a.ndim(),
                a.shape()
            )));
        }
        if let Ok(a) = obj.extract::<PyReadonlyArray1<f64>>() {
            return Ok(match a.as_slice() {
                Ok(s) => s.to_vec(),
                Err(_) => a.as_array().to_vec(),
            });
        }
    }
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyDict>() {
        return Err(value_error(format!(
            "{what}: expected a sequence of numbers, got {}",
            type_name(obj)
        )));
    }
    obj.extract::<Vec<f64>>().map_err(|_| {
        value_error(format!(
            "{what}: expected a sequence of numbers, got {}",
            type_name(obj)
        ))
    })
}

/// A joint configuration: a sequence of `dof` values in `joint_names` order, or a dict joint
/// name -> value (joints not named are 0, as the CLI's `NAME=VALUE` form). Checked: length,
/// names, finite values.
pub fn configuration(model: &HandModel, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut pairs: Vec<(String, f64)> = Vec::with_capacity(d.len());
        for (k, v) in d.iter() {
            let name = key_name(&k, what, "joint")?;
            let value = number(&v, &format!("{what}[{name:?}]"))?;
            pairs.push((name, value));
        }
        return configuration_from_pairs(model, &pairs).map_err(|e| named(what, e));
    }
    let q = vector(obj, what)?;
    check_configuration(model, &q).map_err(|e| named(what, e))?;
    Ok(q)
}

/// A key of the dict `what` that names a `kind` (`"joint"`, `"tip"`): a str.
pub fn key_name(key: &Bound<'_, PyAny>, what: &str, kind: &str) -> PyResult<String> {
    key.extract().map_err(|_| {
        value_error(format!(
            "{what}: {kind} names must be str, got {}",
            type_name(key)
        ))
    })
}

/// The library's input error, prefixed with the argument it is about.
pub fn named(what: &str, e: dexhand::InputError) -> PyErr {
    value_error(format!("{what}: {e}"))
}

/// A Python float or int (not a bool) as `f64`.
pub fn number(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() {
        return Err(value_error(format!("{what}: expected a number, got bool")));
    }
    obj.extract::<f64>()
        .map_err(|_| value_error(format!("{what}: expected a number, got {}", type_name(obj))))
}

/// A finite number.
pub fn finite(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    let v = number(obj, what)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(value_error(format!("{what}: value {v} is not finite")))
    }
}

/// A non-negative Python int (not a bool, not a float) as `usize`.
pub fn count(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<usize> {
    if obj.is_instance_of::<PyBool>() || !obj.is_instance_of::<PyInt>() {
        return Err(value_error(format!(
            "{what}: expected an int, got {}",
            type_name(obj)
        )));
    }
    let v: i128 = obj
        .extract()
        .map_err(|_| value_error(format!("{what}: the int is too large")))?;
    usize::try_from(v).map_err(|_| value_error(format!("{what} = {v}: expected an int >= 0")))
}

/// A Python bool.
pub fn flag(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<bool> {
    if !obj.is_instance_of::<PyBool>() {
        return Err(value_error(format!(
            "{what}: expected a bool, got {}",
            type_name(obj)
        )));
    }
    obj.extract::<bool>()
        .map_err(|_| value_error(format!("{what}: expected a bool")))
}

/// A Python str.
pub fn text(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<String> {
    obj.extract::<String>()
        .map_err(|_| value_error(format!("{what}: expected a str, got {}", type_name(obj))))
}

/// A sequence of str (a single str is refused: it would be read letter by letter).
pub fn names(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<String>> {
    if obj.is_instance_of::<PyString>() {
        return Err(value_error(format!(
            "{what}: expected a sequence of str, got a single str"
        )));
    }
    obj.extract::<Vec<String>>().map_err(|_| {
        value_error(format!(
            "{what}: expected a sequence of str, got {}",
            type_name(obj)
        ))
    })
}

/// A 2-D matrix of finite numbers (a float64 array fast, any 2-D array or a list of equal
/// rows), as a row-major `(rows, cols, values)`.
pub fn matrix(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(usize, usize, Vec<f64>)> {
    let (rows, cols, values) = if let Ok(a) = obj.extract::<PyReadonlyArray2<f64>>() {
        let view = a.as_array();
        let (r, c) = view.dim();
        (r, c, view.iter().copied().collect::<Vec<f64>>())
    } else if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.ndim() != 2 {
            return Err(value_error(format!(
                "{what}: expected a 2-D array, got {} dimensions (shape {:?})",
                a.ndim(),
                a.shape()
            )));
        }
        // another dtype: rows as sequences of numbers
        let rows: Vec<Vec<f64>> = obj.extract().map_err(|_| {
            value_error(format!("{what}: expected numbers, got dtype {}", a.dtype()))
        })?;
        let c = rows.first().map_or(0, Vec::len);
        (rows.len(), c, rows.concat())
    } else {
        if obj.is_instance_of::<PyString>() {
            return Err(value_error(format!(
                "{what}: expected a 2-D matrix, got str"
            )));
        }
        let rows: Vec<Bound<'_, PyAny>> = obj.extract().map_err(|_| {
            value_error(format!(
                "{what}: expected a 2-D matrix (array or list of rows), got {}",
                type_name(obj)
            ))
        })?;
        let mut values = Vec::new();
        let mut c = 0;
        for (i, row) in rows.iter().enumerate() {
            let row = vector(row, &format!("{what} row {i}"))?;
            if i == 0 {
                c = row.len();
            } else if row.len() != c {
                return Err(value_error(format!(
                    "{what}: row {i} has {} values, but row 0 has {c}",
                    row.len()
                )));
            }
            values.extend(row);
        }
        (rows.len(), c, values)
    };
    if rows == 0 || cols == 0 {
        return Err(value_error(format!(
            "{what}: the matrix is empty ({rows} x {cols})"
        )));
    }
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(value_error(format!(
            "{what}[{}, {}]: value {} is not finite",
            k / cols,
            k % cols,
            values[k]
        )));
    }
    Ok((rows, cols, values))
}

/// A float64 1-D array with a copy of `values`.
pub fn array1<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

/// A float64 `(rows x cols)` array from row-major `values`.
pub fn array2(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), values)
        .map_err(|e| crate::errors::dexhand_error(format!("array shape: {e}")))?;
    Ok(a.into_pyarray(py))
}
