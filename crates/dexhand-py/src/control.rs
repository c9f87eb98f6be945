//! The chapter-4 joint-control scenarios (`dexhand.control` on the Python side wraps these),
//! as the CLI's `dexhand control list | keys | run NAME --set KEY=VALUE`.

use crate::convert::{array1, type_name};
use crate::errors::{guard, scenario_error, value_error};
use dexhand_experiments::chapter4::{run_joint_scenario, KEYS};
use dexhand_experiments::chapter4::{JointResult, JointScenario};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// `(name, description)` of every scenario, in report order.
#[pyfunction]
pub fn control_scenarios() -> Vec<(&'static str, &'static str)> {
    JointScenario::ALL
        .iter()
        .map(|s| (s.name(), s.description()))
        .collect()
}

/// `(key, meaning with unit and range)` of every setting `control_run` accepts.
#[pyfunction]
pub fn control_keys() -> Vec<(&'static str, &'static str)> {
    KEYS.to_vec()
}

/// A setting's value as the text `JointSettings::set` parses: bools as `true`/`false`,
/// ints and floats exactly (Rust's shortest round-trip form), strings as given.
fn setting_text(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if value.is_instance_of::<PyBool>() {
        Ok(if value.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .to_string())
    } else if value.is_instance_of::<PyInt>() {
        let v: i128 = value
            .extract()
            .map_err(|_| value_error(format!("setting `{key}`: the int is too large")))?;
        Ok(v.to_string())
    } else if value.is_instance_of::<PyFloat>() {
        Ok(format!("{}", value.extract::<f64>()?))
    } else if value.is_instance_of::<PyString>() {
        value.extract::<String>()
    } else if let Ok(v) = value.extract::<f64>() {
        // numpy scalars and other numbers
        Ok(format!("{v}"))
    } else {
        Err(value_error(format!(
            "setting `{key}`: expected a number, bool or str, got {}",
            type_name(value)
        )))
    }
}

/// Runs scenario `name` with `settings` (key -> value overrides) with the GIL released.
/// Returns `(trace columns, metrics)`: `[(column, values)]` and `[(metric, value or None,
/// unit, description)]`.
#[pyfunction]
#[pyo3(signature = (name, settings=None))]
#[allow(clippy::type_complexity)]
pub fn control_run<'py>(
    py: Python<'py>,
    name: &Bound<'py, PyAny>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<(
    Bound<'py, PyDict>,
    Vec<(String, Option<f64>, String, String)>,
)> {
    guard(|| {
        let name: String = name
            .extract()
            .map_err(|_| value_error(format!("name: expected a str, got {}", type_name(name))))?;
        let scenario = JointScenario::from_name(&name).map_err(scenario_error)?;
        let mut s = scenario.default_settings();
        if let Some(settings) = settings {
            for (k, v) in settings.iter() {
                let key: String = k.extract().map_err(|_| {
                    value_error(format!("setting names must be str, got {}", type_name(&k)))
                })?;
                s.set(&key, &setting_text(&key, &v)?)
                    .map_err(scenario_error)?;
            }
        }
        let result: JointResult = py
            .detach(|| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_joint_scenario(scenario, &s)
                }))
            })
            .map_err(|p| {
                crate::errors::dexhand_error(crate::errors::internal_error_message(p.as_ref()))
            })?
            .map_err(scenario_error)?;
        let trace = PyDict::new(py);
        for (column, values) in result.trace.names.iter().zip(&result.trace.columns) {
            trace.set_item(column, array1(py, values))?;
        }
        let metrics = result
            .metrics
            .iter()
            .map(|m| {
                (
                    m.name.clone(),
                    m.value,
                    m.unit.clone(),
                    m.description.clone(),
                )
            })
            .collect();
        Ok((trace, metrics))
    })
}
