//! `<include file>`: replaced by the children of the included file's `<mujoco>`, the path
//! relative to the directory of the main file.

use super::read;
use super::xml::{parse_xml, Element};
use crate::error::ModelError;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Replaces every `<include file>` by the children of the included `<mujoco>`.
pub(super) fn expand_includes(
    el: &mut Element,
    base_dir: &Path,
    stack: &mut Vec<PathBuf>,
) -> Result<(), ModelError> {
    let children = std::mem::take(&mut el.children);
    let mut out = Vec::with_capacity(children.len());
    for mut child in children {
        if child.name != "include" {
            expand_includes(&mut child, base_dir, stack)?;
            out.push(child);
            continue;
        }
        let name = child
            .attr("file")
            .ok_or_else(|| child.missing("file", ""))?;
        let path = base_dir.join(name);
        if stack.contains(&path) || stack.len() > 32 {
            return Err(child.bad("file", name, "the file includes itself"));
        }
        let text = read(&path)?;
        let file = Rc::new(path.clone());
        let mut included = parse_xml(&text, &file)?;
        if included.name != "mujoco" {
            return Err(ModelError::Malformed {
                path,
                message: format!(
                    "an included file's root must be <mujoco>, not <{}>",
                    included.name
                ),
            });
        }
        stack.push(path);
        expand_includes(&mut included, base_dir, stack)?;
        stack.pop();
        out.extend(included.children);
    }
    el.children = out;
    Ok(())
}
