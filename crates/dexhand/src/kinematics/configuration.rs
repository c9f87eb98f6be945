//! Configuration operations: reading, checking and clamping `q`, and deriving the mimic
//! followers from the independent joints. These (and the IK's integrate step) are the only
//! places that change a configuration, so limits and couplings are applied in one place.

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

/// Largest difference (rad or m) between a follower given a value and the value its leader
/// gives it, `multiplier * q[leader] + offset`, for the value to count as consistent.
pub const MIMIC_TOLERANCE: f64 = 1e-9;

/// Sets every follower from its independent joint: `q[f] = multiplier * q[leader] + offset`
/// (chains composed, docs/DESIGN.md section 11). The followers' own entries are overwritten.
/// Allocation-free.
pub fn derive_followers(model: &HandModel, q: &mut [f64]) {
    if !model.has_followers() {
        return;
    }
    for j in 0..q.len() {
        if let Some(f) = model.follow(j) {
            q[j] = f.value(q[f.leader]);
        }
    }
}

/// Checks that every follower of `q` equals its leader's value to `tol`.
///
/// # Errors
/// [`InputError::MimicViolated`] naming the first follower that does not.
pub fn check_mimics(model: &HandModel, q: &[f64], tol: f64) -> Result<(), InputError> {
    for (j, &v) in q.iter().enumerate() {
        if let Some(f) = model.follow(j) {
            mimic_agrees(model, j, v, f.value(q[f.leader]), tol)?;
        }
    }
    Ok(())
}

/// `|value - expected| <= tol` for follower `j`, else [`InputError::MimicViolated`].
fn mimic_agrees(
    model: &HandModel,
    j: usize,
    value: f64,
    expected: f64,
    tol: f64,
) -> Result<(), InputError> {
    if (value - expected).abs() <= tol {
        return Ok(());
    }
    let leader = model.follow(j).map_or(j, |f| f.leader);
    Err(InputError::MimicViolated {
        follower: model.joint_names()[j].clone(),
        value,
        leader: model.joint_names()[leader].clone(),
        expected,
    })
}

/// Builds a configuration from `(joint name, value)` pairs: joints not named are 0, and
/// followers not named are derived from their leaders ([`derive_followers`]); a follower
/// named too must agree with its leader to [`MIMIC_TOLERANCE`].
///
/// # Errors
/// [`InputError::UnknownJoint`], [`InputError::AmbiguousName`], [`InputError::Repeated`],
/// [`InputError::NotFinite`], [`InputError::MimicViolated`].
pub fn configuration_from_pairs<S: AsRef<str>>(
    model: &HandModel,
    pairs: &[(S, f64)],
) -> Result<Vec<f64>, InputError> {
    let mut q = vec![0.0; model.dof()];
    let mut seen = vec![false; model.dof()];
    for (name, value) in pairs {
        let name = name.as_ref();
        let i = model.find_joint(name)?;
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
    // a follower named must agree with its leader; the others are derived
    for (j, &named) in seen.iter().enumerate() {
        if let (true, Some(f)) = (named, model.follow(j)) {
            mimic_agrees(model, j, q[j], f.value(q[f.leader]), MIMIC_TOLERANCE)?;
        }
    }
    derive_followers(model, &mut q);
    Ok(q)
}

/// Parses a configuration from text: either comma-separated values in model joint order
/// (`n` values, followers agreeing with their leaders, or one value per independent joint,
/// [`HandModel::independent_joints`], followers derived), or comma-separated `NAME=VALUE`
/// pairs ([`configuration_from_pairs`]). Values are in rad (m for prismatic joints). An
/// empty text and an empty entry (`1,,2`, a trailing comma) are errors: a configuration left
/// out is the caller's default, not a silent zero.
///
/// # Errors
/// [`InputError::Parse`] for an empty text or entry (naming its position, from 1) and a value
/// that is not a number, and the errors of [`configuration_from_pairs`],
/// [`check_configuration`] and [`check_mimics`].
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
        let values = entries
            .into_iter()
            .map(number)
            .collect::<Result<Vec<_>, _>>()?;
        let independent = model.independent_joints();
        if values.len() == independent.len() && values.len() != model.dof() {
            let mut q = vec![0.0; model.dof()];
            for (&j, v) in independent.iter().zip(&values) {
                if !v.is_finite() {
                    return Err(InputError::NotFinite {
                        name: model.joint_names()[j].clone(),
                        value: *v,
                    });
                }
                q[j] = *v;
            }
            derive_followers(model, &mut q);
            return Ok(q);
        }
        check_configuration(model, &values)?;
        check_mimics(model, &values, MIMIC_TOLERANCE)?;
        Ok(values)
    }
}

/// Wraps every unbounded continuous joint into `[-pi, pi)`. Allocation-free.
pub fn wrap_continuous(model: &HandModel, q: &mut [f64]) {
    use std::f64::consts::{PI, TAU};
    for (j, v) in q.iter_mut().enumerate() {
        if model.is_continuous(j) && model.coupled_lower()[j] == f64::NEG_INFINITY {
            *v = (*v + PI).rem_euclid(TAU) - PI;
        }
    }
}

/// Clamps each independent coordinate of `q` into its coupled range
/// ([`HandModel::coupled_lower`], `upper`), wraps unbounded continuous joints, and derives
/// the followers, so the result keeps every limit and every mimic relation.
/// Allocation-free.
pub fn clamp_to_limits(model: &HandModel, q: &mut [f64]) {
    for ((v, l), u) in q
        .iter_mut()
        .zip(model.coupled_lower())
        .zip(model.coupled_upper())
    {
        *v = v.clamp(*l, *u);
    }
    wrap_continuous(model, q);
    derive_followers(model, q);
}

/// True when every coordinate lies in its coupled range widened by `tol` (for a model
/// without mimics, `[lower - tol, upper + tol]`; an unbounded continuous joint always does).
pub fn within_limits(model: &HandModel, q: &[f64], tol: f64) -> bool {
    q.iter()
        .zip(model.coupled_lower())
        .zip(model.coupled_upper())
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
