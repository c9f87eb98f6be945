//! Couplings between joints: a `<tendon><fixed>` over a joint and its child with equal positive
//! coefficients (underactuated), and a linear `<equality><joint>` (mimic). Every other
//! active equality (`connect`, `weld`, a non-linear `polycoef`, a joint held at a constant)
//! is refused with an error naming it, never dropped.

use super::attrs::numbers;
use super::tree::Walker;
use super::xml::Element;
use crate::error::ModelError;
use crate::model::builder::HandBuilder;
use std::collections::HashMap;

pub(super) fn read_couplings(
    root: &Element,
    walker: &Walker,
    mut builder: HandBuilder,
) -> Result<HandBuilder, ModelError> {
    // the first joint of each name
    let mut by_name: HashMap<&str, usize> = HashMap::with_capacity(walker.joints.len());
    for (i, j) in walker.joints.iter().enumerate() {
        by_name.entry(j.name.as_str()).or_insert(i);
    }
    // the joint `name` that element `el` refers to
    let index = |el: &Element, name: &str, what: &'static str| -> Result<usize, ModelError> {
        by_name.get(name).copied().ok_or_else(|| {
            el.locate(ModelError::UnknownName {
                what,
                name: name.to_string(),
            })
        })
    };
    for section in root.children.iter().filter(|c| c.name == "tendon") {
        for fixed in section.children.iter().filter(|c| c.name == "fixed") {
            let mut terms = Vec::new();
            for j in fixed.children.iter().filter(|c| c.name == "joint") {
                let name = j.attr("joint").ok_or_else(|| j.missing("joint", ""))?;
                let coef = j.attr("coef").ok_or_else(|| j.missing("coef", ""))?;
                let coef = numbers::<1>(j, "coef", coef)?[0];
                terms.push((index(j, name, "tendon joint")?, coef));
            }
            if let [(a, ca), (b, cb)] = terms[..] {
                let is_child_of = |child: usize, parent: usize| {
                    walker.joints[child].parent.as_deref()
                        == Some(walker.joints[parent].name.as_str())
                };
                let (distal, middle) = if is_child_of(a, b) {
                    (a, b)
                } else if is_child_of(b, a) {
                    (b, a)
                } else {
                    continue;
                };
                if ca == cb && ca > 0.0 {
                    builder = builder
                        .underactuated(&walker.joints[distal].name, &walker.joints[middle].name);
                }
            }
        }
    }
    for section in root.children.iter().filter(|c| c.name == "equality") {
        for eq in &section.children {
            if eq.attr("active") == Some("false") {
                continue;
            }
            let refuse = |reason| unsupported(eq, reason);
            match eq.name.as_str() {
                "joint" => {}
                "connect" | "weld" => {
                    return Err(refuse(
                        "a loop closure; dexhand models open trees only, so the model is refused rather than loaded with its loop open",
                    ))
                }
                _ => return Err(refuse("an equality constraint dexhand does not model")),
            }
            let j1 = eq.attr("joint1").ok_or_else(|| eq.missing("joint1", ""))?;
            let Some(j2) = eq.attr("joint2") else {
                return Err(refuse(
                    "holds one joint at a constant (no joint2); dexhand does not model a locked joint",
                ));
            };
            let (i1, i2) = (
                index(eq, j1, "equality joint")?,
                index(eq, j2, "equality joint")?,
            );
            let poly = match eq.attr("polycoef") {
                Some(v) => numbers::<5>(eq, "polycoef", v)?,
                None => [0.0, 1.0, 0.0, 0.0, 0.0],
            };
            if poly[2..].iter().any(|c| *c != 0.0) {
                return Err(refuse(
                    "polycoef has a quadratic or higher term; only the linear relation joint1 = c0 + c1 joint2 is modelled",
                ));
            }
            builder = builder.mimic(
                &walker.joints[i1].name,
                &walker.joints[i2].name,
                poly[1],
                poly[0],
            );
        }
    }
    Ok(builder)
}

/// A [`ModelError::UnsupportedConstraint`] naming `<equality><KIND name="...">` and its line.
fn unsupported(eq: &Element, reason: &'static str) -> ModelError {
    let name = eq
        .attr("name")
        .map(|n| format!(" name=\"{n}\""))
        .unwrap_or_default();
    ModelError::UnsupportedConstraint {
        path: eq.file.to_path_buf(),
        line: eq.line,
        constraint: format!("<equality><{}{name}>", eq.name),
        reason,
    }
}
