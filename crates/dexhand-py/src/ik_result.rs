//! `dexhand.IkResult`: the outcome of one IK solve, read-only.

use crate::convert::{array1, array2};
use dexhand::ik::IkReport;
use dexhand::HandModel;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The outcome of one IK solve (`Hand.ik`, `Hand.ik_batch`): the best iterate and how the
/// solve ended. A solve that does not converge is a result, not an exception: check `status`.
#[pyclass(frozen, module = "dexhand", name = "IkResult")]
pub struct IkResult {
    status: &'static str,
    iterations: usize,
    max_error: f64,
    limits_ok: bool,
    q: Vec<f64>,
    /// `(tip name, error)` of the targeted tips, in the model's tip order.
    tip_errors: Vec<(String, f64)>,
    max_orientation_error: f64,
    /// `(tip name, error)` of the tips with an orientation or direction target, rad.
    tip_orientation_errors: Vec<(String, f64)>,
    /// `(steps x dof)` row-major: the configuration before each step, when traced.
    trace_q: Option<Vec<f64>>,
    /// `(steps)`: the largest tip error before each step, when traced.
    trace_errors: Option<Vec<f64>>,
    dof: usize,
}

impl IkResult {
    /// From the library's report; `traced` says whether the trace was asked for.
    pub fn from_report(model: &HandModel, report: IkReport, traced: bool) -> Self {
        let named = |errors: &[Option<f64>]| -> Vec<(String, f64)> {
            errors
                .iter()
                .enumerate()
                .filter_map(|(t, e)| e.map(|e| (model.tip_names()[t].clone(), e)))
                .collect()
        };
        let tip_errors = named(&report.tip_errors);
        let tip_orientation_errors = named(&report.tip_orientation_errors);
        let (trace_q, trace_errors) = if traced {
            (
                Some(
                    report
                        .trace
                        .iter()
                        .flat_map(|r| r.q.iter().copied())
                        .collect(),
                ),
                Some(report.trace.iter().map(|r| r.max_error).collect()),
            )
        } else {
            (None, None)
        };
        Self {
            status: report.status.as_str(),
            iterations: report.iterations,
            max_error: report.max_error,
            limits_ok: report.limits_ok,
            q: report.q,
            tip_errors,
            max_orientation_error: report.max_orientation_error,
            tip_orientation_errors,
            trace_q,
            trace_errors,
            dof: model.dof(),
        }
    }
}

#[pymethods]
impl IkResult {
    /// The best iterate, rad (m for prismatic joints), shape `(dof,)`, in `Hand.joint_names`
    /// order. A new array on each access.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.q)
    }

    /// How the solve ended: `"converged"` (every targeted tip within `tol`), `"stalled"`
    /// (the error stopped improving: unreachable, or blocked by the limits) or
    /// `"max_iterations"`.
    #[getter]
    fn status(&self) -> &'static str {
        self.status
    }

    /// `status == "converged"`.
    #[getter]
    fn converged(&self) -> bool {
        self.status == "converged"
    }

    /// Steps taken (restarts included).
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }

    /// The best iterate's largest targeted-tip distance to its target, m.
    #[getter]
    fn max_error(&self) -> f64 {
        self.max_error
    }

    /// Distance to the target per targeted tip, m: a dict tip name -> float, in the model's
    /// tip order.
    #[getter]
    fn tip_errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        error_dict(py, &self.tip_errors)
    }

    /// The best iterate's largest orientation error, rad (0 without orientation or direction
    /// targets).
    #[getter]
    fn max_orientation_error(&self) -> f64 {
        self.max_orientation_error
    }

    /// Orientation error per tip with an orientation or direction target, rad: the angle of
    /// `R_target R^T`, or between the tip's direction axis and its target direction. A dict
    /// tip name -> float, in the model's tip order (empty without such targets).
    #[getter]
    fn tip_orientation_errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        error_dict(py, &self.tip_orientation_errors)
    }

    /// The best iterate is inside the joint limits (and `J1 <= J2` when `couplings=True`).
    #[getter]
    fn limits_ok(&self) -> bool {
        self.limits_ok
    }

    /// With `trace=True`: the configuration before each step, shape `(steps, dof)` (the
    /// returned `q` is the best of these and the last iterate); else `None`.
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        match &self.trace_q {
            None => Ok(None),
            Some(v) => Ok(Some(array2(
                py,
                v.len() / self.dof.max(1),
                self.dof,
                v.clone(),
            )?)),
        }
    }

    /// With `trace=True`: the largest tip error before each step, m, shape `(steps,)`; else
    /// `None`.
    #[getter]
    fn trace_errors<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.trace_errors.as_ref().map(|v| array1(py, v))
    }

    fn __repr__(&self) -> String {
        format!(
            "IkResult(status={:?}, iterations={}, max_error={:.3e}, limits_ok={})",
            self.status,
            self.iterations,
            self.max_error,
            if self.limits_ok { "True" } else { "False" }
        )
    }
}

/// A dict tip name -> error.
fn error_dict<'py>(py: Python<'py>, errors: &[(String, f64)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (tip, e) in errors {
        d.set_item(tip, *e)?;
    }
    Ok(d)
}
