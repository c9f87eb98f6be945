//! `<default>` classes, nested: each class's `joint` and `site` defaults merged over its
//! parent's, the top-level class being `main`. Read with an explicit stack (any nesting depth),
//! keeping only the attributes dexhand reads through a class, so that each class stays small
//! however deep the nesting and however many attributes the file gives.

use super::orientation::ORIENTATIONS;
use super::xml::Element;
use crate::error::ModelError;
use std::collections::HashMap;

/// The `<joint>` attributes read through a class (`joint.rs`).
pub(super) const JOINT_KEYS: [&str; 6] = ["type", "axis", "pos", "ref", "range", "limited"];

/// The `<site>` attributes read through a class (`orientation::pose`): `pos` and the
/// orientations.
pub(super) const SITE_KEYS: [&str; 1 + ORIENTATIONS.len()] =
    ["pos", "quat", "axisangle", "euler", "xyaxes", "zaxis"];

/// The merged defaults of one class (its ancestors' values overridden by its own).
#[derive(Debug, Clone, Default)]
pub(super) struct ClassDefaults {
    pub(super) joint: Vec<(String, String)>,
    pub(super) site: Vec<(String, String)>,
}

/// Sets the attributes of `from` named in `keys` over those of `into`.
fn merge(into: &mut Vec<(String, String)>, from: &[(String, String)], keys: &[&str]) {
    for (k, v) in from.iter().filter(|(k, _)| keys.contains(&k.as_str())) {
        match into.iter_mut().find(|(key, _)| key == k) {
            Some(slot) => slot.1 = v.clone(),
            None => into.push((k.clone(), v.clone())),
        }
    }
}

/// Reads a top-level `<default>` and the classes nested in it into `classes`.
pub(super) fn read_defaults(
    top: &Element,
    classes: &mut HashMap<String, ClassDefaults>,
) -> Result<(), ModelError> {
    let mut pending = vec![(top, ClassDefaults::default())];
    while let Some((el, parent)) = pending.pop() {
        let name = match el.attr("class") {
            Some(n) => n.to_string(),
            None if std::ptr::eq(el, top) => "main".to_string(),
            None => return Err(el.missing("class", " (a nested default class needs a name)")),
        };
        let mut merged = parent;
        for child in &el.children {
            match child.name.as_str() {
                "joint" => merge(&mut merged.joint, &child.attrs, &JOINT_KEYS),
                "site" => merge(&mut merged.site, &child.attrs, &SITE_KEYS),
                _ => {}
            }
        }
        for child in el.children.iter().filter(|c| c.name == "default") {
            pending.push((child, merged.clone()));
        }
        if classes.insert(name.clone(), merged).is_some() {
            return Err(el.locate(ModelError::DuplicateName {
                what: "default class",
                name,
            }));
        }
    }
    Ok(())
}
