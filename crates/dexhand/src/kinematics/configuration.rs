//! Configuration operations: reading, checking and clamping `q`. These (and the IK's
//! integrate step) are the only places that change a configuration, so limits are applied
//! in one place.

use crate::error::InputError;
use crate::model::HandModel;

/// Checks that `q` has one finite value per joint.
///
/// # Errors
/// [`InputError::WrongLength`] or [`InputError::NotFinite`] (naming the joint).
pub fn check_configuration(model: &HandModel, q: &[f64]) -> Result<(), InputError> {
    if q.len() != model.dof() {
        return Err(InputError::WrongLength {
            what: "joint configuration",
            expected: model.dof(),
            got: q.len(),
        });
    }
    if let Some(i) = q.iter().position(|v| !v.is_finite()) {
        return Err(InputError::NotFinite {
            name: model.joint_names()[i].clone(),
            value: q[i],
        });
    }
    Ok(())
}

/// Builds a configuration from `(joint name, value)` pairs; joints not named are 0.
///
/// # Errors
/// [`InputError::UnknownJoint`], [`InputError::Repeated`], [`InputError::NotFinite`].
pub fn configuration_from_pairs<S: AsRef<str>>(
    model: &HandModel,
    pairs: &[(S, f64)],
) -> Result<Vec<f64>, InputError> {
    let mut q = vec![0.0; model.dof()];
    let mut seen = vec![false; model.dof()];
    for (name, value) in pairs {
        let name = name.as_ref();
        let i = model
            .joint_index(name)
            .ok_or_else(|| InputError::UnknownJoint {
                name: name.to_string(),
                known: model.joint_names().join(", "),
            })?;
        if seen[i] {
            return Err(InputError::Repeated(name.to_string()));
        }
        if !value.is_finite() {
            return Err(InputError::NotFinite {
                name: name.to_string(),
                value: *value,
            });
        }
        seen[i] = true;
        q[i] = *value;
    }
    Ok(q)
}

/// Parses a configuration from text: either `n` comma-separated values in model joint order,
/// or comma-separated `NAME=VALUE` pairs (joints not named are 0). Values are in rad (m for
/// prismatic joints). An empty text and an empty entry (`1,,2`, a trailing comma) are errors:
/// a configuration left out is the caller's default, not a silent zero.
///
/// # Errors
/// [`InputError::Parse`] for an empty text or entry (naming its position, from 1) and a value
/// that is not a number, and the errors of [`configuration_from_pairs`] and
/// [`check_configuration`].
pub fn parse_configuration(model: &HandModel, text: &str) -> Result<Vec<f64>, InputError> {
    let text = text.trim();
    if text.is_empty() {
        return Err(InputError::Parse {
            what: "configuration",
            text: String::new(),
            reason: "empty (give one value per joint, or NAME=VALUE pairs)".into(),
        });
    }
    let entries: Vec<&str> = text.split(',').map(str::trim).collect();
    if let Some(k) = entries.iter().position(|s| s.is_empty()) {
        return Err(InputError::Parse {
            what: "configuration",
            text: text.to_string(),
            reason: format!("entry {} is empty", k + 1),
        });
    }
    let number = |s: &str| -> Result<f64, InputError> {
        s.trim().parse::<f64>().map_err(|e| InputError::Parse {
            what: "joint value",
            text: s.trim().to_string(),
            reason: e.to_string(),
        })
    };
    if text.contains('=') {
        let mut pairs = Vec::new();
        for item in entries {
            let (name, value) = item.split_once('=').ok_or_else(|| InputError::Parse {
                what: "NAME=VALUE pair",
                text: item.to_string(),
                reason: "expected NAME=VALUE (do not mix with plain values)".into(),
            })?;
            pairs.push((name.trim().to_string(), number(value)?));
        }
        configuration_from_pairs(model, &pairs)
    } else {
        let q = entries
            .into_iter()
            .map(number)
            .collect::<Result<Vec<_>, _>>()?;
        check_configuration(model, &q)?;
        Ok(q)
    }
}

/// Clamps each coordinate of `q` into `[lower, upper]`.
pub fn clamp_to_limits(model: &HandModel, q: &mut [f64]) {
    for ((v, l), u) in q.iter_mut().zip(model.lower()).zip(model.upper()) {
        *v = v.clamp(*l, *u);
    }
}

/// True when every coordinate lies in `[lower - tol, upper + tol]`.
pub fn within_limits(model: &HandModel, q: &[f64], tol: f64) -> bool {
    q.iter()
        .zip(model.lower())
        .zip(model.upper())
        .all(|((v, l), u)| *v >= l - tol && *v <= u + tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_texts_and_entries_are_errors_naming_the_position() {
        let m = crate::model::builtin::shadow_hand();
        for (text, needle) in [
            ("", "empty"),
            ("  ", "empty"),
            ("1,,2", "entry 2 is empty"),
            ("FFJ3=0.1,,FFJ4=0.2", "entry 2 is empty"),
            ("FFJ3=0.1,", "entry 2 is empty"),
        ] {
            let e = parse_configuration(&m, text).unwrap_err();
            assert!(e.to_string().contains(needle), "{text:?}: {e}");
        }
        let q = parse_configuration(&m, "FFJ3=0.5 , THJ1=-0.2").unwrap();
        assert_eq!((q[3], q[23]), (0.5, -0.2));
    }
}
