//! `<default>` classes, nested: each class's `joint` and `site` defaults merged over its
//! parent's, the top-level class being `main`.

use super::xml::Element;
use crate::error::ModelError;
use std::collections::HashMap;

/// The merged defaults of one class (its ancestors' values overridden by its own).
#[derive(Debug, Clone, Default)]
pub(super) struct ClassDefaults {
    pub(super) joint: Vec<(String, String)>,
    pub(super) site: Vec<(String, String)>,
}

pub(super) fn merge(into: &mut Vec<(String, String)>, from: &[(String, String)]) {
    for (k, v) in from {
        match into.iter_mut().find(|(key, _)| key == k) {
            Some(slot) => slot.1 = v.clone(),
            None => into.push((k.clone(), v.clone())),
        }
    }
}

pub(super) fn read_defaults(
    el: &Element,
    parent: &ClassDefaults,
    top: bool,
    classes: &mut HashMap<String, ClassDefaults>,
) -> Result<(), ModelError> {
    let name = match el.attr("class") {
        Some(n) => n.to_string(),
        None if top => "main".to_string(),
        None => return Err(el.missing("class", " (a nested default class needs a name)")),
    };
    let mut merged = parent.clone();
    for child in &el.children {
        match child.name.as_str() {
            "joint" => merge(&mut merged.joint, &child.attrs),
            "site" => merge(&mut merged.site, &child.attrs),
            _ => {}
        }
    }
    for child in el.children.iter().filter(|c| c.name == "default") {
        read_defaults(child, &merged, false, classes)?;
    }
    if classes.insert(name.clone(), merged).is_some() {
        return Err(ModelError::DuplicateName {
            what: "default class",
            name,
        });
    }
    Ok(())
}
