//! The IK arguments of `Hand.ik` and `Hand.ik_batch`: the method name and `**options`, mapped
//! onto the library's [`IkMethod`] and [`IkSettings`] exactly as the CLI's `dexhand ik` maps
//! its flags (`--method`, `--damping`, `--k`, `--max-iter`, `--tol`, `--couplings`,
//! `--step-control`), plus the driver settings the CLI leaves at their defaults.

use crate::convert::{count, flag, key_name, number, text, type_name};
use crate::errors::{input_error, value_error};
use crate::targets::tip_weight;
use dexhand::ik::{DampingRule, IkMethod, IkSettings, LimitHandling, StepControl, Targets};
use dexhand::HandModel;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `(name, meaning)` of every keyword option of `Hand.ik` / `Hand.ik_batch`.
pub const OPTIONS: &[(&str, &str)] = &[
    (
        "damping",
        "dls / dls-values damping rule, as the CLI's --damping: fixed:LAMBDA, condition:KAPPA_MAX, \
         joint-change:DTHETA, smallest:DTHETA, relative-error:DR, nakamura:EPS,LAMBDA_MAX",
    ),
    (
        "k",
        "inverse iterations of the estimating methods (dls, dls-values, reduced-*, \
         esdls-estimate, reduced-esdls), as --k",
    ),
    ("couplings", "keep J1 <= J2 on the coupled distal pairs (bool), as --couplings"),
    (
        "weights",
        "dict tip -> weight (in [1e-6, 1e6]) of that tip's rows (default 1; or the target's \
         \"weight\")",
    ),
    (
        "orientation_tol",
        "tolerance on every orientation or direction target, rad (default 0.1 deg; the \
         CLI's --orientation-tol is in deg)",
    ),
    ("trace", "record every iterate: IkResult.trace and trace_errors (bool)"),
    ("dx_max", "per-tip error clamp, m (> 0, inf disables; default 3.5e-3)"),
    ("gamma_max", "largest joint change per step, rad (default pi/4)"),
    ("limits", "'enforce' (default) or 'ignore' the joint limits"),
    ("stall_window", "iterations without progress that end a solve (default 10)"),
    ("stall_ratio", "relative progress that counts (default 5e-3)"),
    ("restarts", "restarts after a stall near the target (default 8)"),
    ("restart_below", "largest residual that earns a restart, m (default 0.1)"),
    (
        "step_control",
        "'adaptive' (default: a trust region on the per-tip clamp) or 'thesis' (the fixed \
         dx_max and gamma_max clamps), as --step-control",
    ),
];

/// A validated IK request: method, driver settings and the `weights` option.
#[derive(Debug, Clone)]
pub struct IkRequest {
    /// The method descriptor, with `damping` and `k` applied.
    pub method: IkMethod,
    /// Driver settings.
    pub settings: IkSettings,
    /// `(tip, weight)` pairs, checked against the model; applied by [`crate::targets::targets`].
    pub weights: Vec<(String, f64)>,
}

impl IkRequest {
    /// Reads the method name, `max_iter`, `tol` and the keyword options.
    ///
    /// # Errors
    /// `ValueError` naming the unknown method or option, or the invalid value.
    pub fn parse(
        model: &HandModel,
        method: &str,
        max_iter: &Bound<'_, PyAny>,
        tol: &Bound<'_, PyAny>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut m = IkMethod::from_name(method).ok_or_else(|| {
            value_error(format!(
                "unknown method '{method}' (methods: {})",
                IkMethod::NAMES.join(", ")
            ))
        })?;
        let mut settings = IkSettings {
            max_iterations: count(max_iter, "max_iter")?,
            tolerance: number(tol, "tol")?,
            ..IkSettings::default()
        };
        let mut weights = Vec::new();
        if let Some(options) = options {
            for (key, value) in options.iter() {
                let key: String = key.extract()?;
                let v = &value;
                let k = key.as_str();
                match k {
                    "damping" => {
                        let rule = DampingRule::parse(&text(v, k)?).map_err(input_error)?;
                        m.set_damping(rule)
                            .map_err(|e| value_error(format!("{e}; the method is '{method}'")))?;
                    }
                    "k" => m
                        .set_iterations(count(v, k)?)
                        .map_err(|e| value_error(format!("{e}; the method is '{method}'")))?,
                    "couplings" => settings.honour_couplings = flag(v, k)?,
                    "trace" => settings.record_trace = flag(v, k)?,
                    "weights" => weights = read_weights(model, v)?,
                    "orientation_tol" => settings.orientation_tolerance = number(v, k)?,
                    "dx_max" => settings.dx_max = number(v, k)?,
                    "gamma_max" => settings.gamma_max = number(v, k)?,
                    "limits" => {
                        settings.limits = match text(v, k)?.as_str() {
                            "enforce" => LimitHandling::Enforce,
                            "ignore" => LimitHandling::Ignore,
                            other => {
                                return Err(value_error(format!(
                                    "limits: '{other}' is neither 'enforce' nor 'ignore'"
                                )))
                            }
                        }
                    }
                    "stall_window" => settings.stall_window = count(v, k)?,
                    "stall_ratio" => settings.stall_ratio = number(v, k)?,
                    "restarts" => settings.restarts = count(v, k)?,
                    "restart_below" => settings.restart_below = number(v, k)?,
                    "step_control" => {
                        settings.step_control =
                            text(v, k)?.parse::<StepControl>().map_err(input_error)?
                    }
                    _ => {
                        return Err(value_error(format!(
                            "unknown option '{k}' (options: {})",
                            OPTIONS.iter().map(|o| o.0).collect::<Vec<_>>().join(", ")
                        )))
                    }
                }
            }
        }
        m.validate().map_err(input_error)?;
        settings.validate().map_err(input_error)?;
        Ok(Self {
            method: m,
            settings,
            weights,
        })
    }
}

/// `weights`: a dict tip -> weight.
fn read_weights(model: &HandModel, obj: &Bound<'_, PyAny>) -> PyResult<Vec<(String, f64)>> {
    let d = obj.cast::<PyDict>().map_err(|_| {
        value_error(format!(
            "weights: expected a dict tip -> weight, got {}",
            type_name(obj)
        ))
    })?;
    let mut out = Vec::with_capacity(d.len());
    // checked once here, so a batch fails before any solve
    let mut probe = Targets::new(model);
    for (k, v) in d.iter() {
        let tip = key_name(&k, "weights", "tip")?;
        let w = tip_weight(&v, &format!("weights[{tip:?}]"))?;
        probe.set_weight(model, &tip, w).map_err(input_error)?;
        out.push((tip, w));
    }
    Ok(out)
}
