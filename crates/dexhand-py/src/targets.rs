//! Fingertip targets from Python, in the forms of the CLI's `dexhand ik --batch` lines, into
//! the library's [`Targets`].
//!
//! A dict tip name -> target, each target either `[x, y, z]` (a position, m, model root
//! frame) or a dict `{"position": [x, y, z], "orientation": [w, x, y, z] | "direction":
//! [x, y, z], "axis": [x, y, z], "weight": w}` (the whole tip frame as a unit quaternion, or
//! one tip-frame axis, default z, along a world direction; a weight for the tip's rows). Bad
//! input is a `ValueError` that names the argument, the tip and the key.

use crate::convert::{finite, key_name, named, type_name, vector};
use crate::errors::{input_error, value_error};
use dexhand::ik::Targets;
use dexhand::HandModel;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What a position is, for messages.
const POSITION: &str = "3 coordinates";

/// What a direction or an axis is, for messages.
const VECTOR: &str = "3 components";

/// The keys of a target dict.
pub const TARGET_KEYS: &[&str] = &["position", "orientation", "direction", "axis", "weight"];

/// Fingertip targets: a dict tip name -> target (see the module doc). `weights` (the `ik`
/// option, tip -> weight) is applied after, and a tip weighted by both is refused.
pub fn targets(
    model: &HandModel,
    obj: &Bound<'_, PyAny>,
    what: &str,
    weights: &[(String, f64)],
) -> PyResult<Targets> {
    let d = obj.cast::<PyDict>().map_err(|_| {
        value_error(format!(
            "{what}: expected a dict tip name -> [x, y, z] or target dict, got {}",
            type_name(obj)
        ))
    })?;
    let mut targets = Targets::new(model);
    let mut weighted = Vec::new();
    for (k, v) in d.iter() {
        let name = key_name(&k, what, "tip")?;
        if read_target(model, &mut targets, &v, what, &name)? {
            weighted.push(name);
        }
    }
    if targets.count() == 0 {
        return Err(value_error(format!("{what}: no tip is targeted")));
    }
    for (tip, w) in weights {
        if weighted.contains(tip) {
            return Err(value_error(format!(
                "{what}[{tip:?}][\"weight\"]: the tip is weighted by the weights option too; \
                 give one of the two"
            )));
        }
        targets.set_weight(model, tip, *w).map_err(input_error)?;
    }
    Ok(targets)
}

/// One tip's target into `targets`; whether it gave a weight.
fn read_target(
    model: &HandModel,
    targets: &mut Targets,
    value: &Bound<'_, PyAny>,
    what: &str,
    name: &str,
) -> PyResult<bool> {
    let here = format!("{what}[{name:?}]");
    let Ok(d) = value.cast::<PyDict>() else {
        let p = numbers::<3>(value, &here, POSITION).map_err(|e| {
            value_error(format!(
                "{} (a tip's target is [x, y, z] or a dict with the keys {})",
                e.value(value.py()),
                TARGET_KEYS.join(", ")
            ))
        })?;
        targets.set(model, name, p).map_err(|e| named(what, e))?;
        return Ok(false);
    };
    let mut position = None;
    let mut orientation = None;
    let mut direction = None;
    let mut axis = None;
    let mut weight = None;
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            value_error(format!(
                "{here}: keys must be str ({}), got {}",
                TARGET_KEYS.join(", "),
                type_name(&k)
            ))
        })?;
        let at = format!("{here}[{key:?}]");
        match key.as_str() {
            "position" => position = Some(numbers::<3>(&v, &at, POSITION)?),
            "orientation" => {
                orientation = Some(numbers::<4>(
                    &v,
                    &at,
                    "4 quaternion components [w, x, y, z]",
                )?)
            }
            "direction" => direction = Some(numbers::<3>(&v, &at, VECTOR)?),
            "axis" => axis = Some(numbers::<3>(&v, &at, VECTOR)?),
            "weight" => weight = Some(tip_weight(&v, &at)?),
            _ => {
                return Err(value_error(format!(
                    "{here}: unknown key {key:?} ({})",
                    TARGET_KEYS.join(", ")
                )))
            }
        }
    }
    let p = position.ok_or_else(|| value_error(format!("{here}: needs \"position\"")))?;
    let library = |e| named(what, e);
    match (orientation, direction) {
        (Some(_), Some(_)) => {
            return Err(value_error(format!(
                "{here}: give \"orientation\" or \"direction\", not both"
            )))
        }
        (Some(q), None) => {
            targets.set_pose(model, name, p, q).map_err(library)?;
        }
        (None, Some(n)) => {
            targets.set_direction(model, name, p, n).map_err(library)?;
        }
        (None, None) => {
            targets.set(model, name, p).map_err(library)?;
        }
    }
    if let Some(a) = axis {
        if direction.is_none() {
            return Err(value_error(format!(
                "{here}[\"axis\"]: an axis needs a \"direction\""
            )));
        }
        targets
            .set_direction_axis(model, name, a)
            .map_err(library)?;
    }
    if let Some(w) = weight {
        targets.set_weight(model, name, w).map_err(library)?;
    }
    Ok(weight.is_some())
}

/// `N` numbers (a sequence or 1-D array); `form` says what they are, for the message.
fn numbers<const N: usize>(obj: &Bound<'_, PyAny>, what: &str, form: &str) -> PyResult<[f64; N]> {
    let v = vector(obj, what)?;
    v.as_slice()
        .try_into()
        .map_err(|_| value_error(format!("{what}: expected {form}, got {}", v.len())))
}

/// A tip weight: a finite number `> 0` (its range is checked by [`Targets::set_weight`]).
pub fn tip_weight(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    let w = finite(obj, what)?;
    if w > 0.0 {
        Ok(w)
    } else {
        Err(value_error(format!("{what}: tip weight {w} is not > 0")))
    }
}
