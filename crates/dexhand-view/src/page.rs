//! The page: one HTML document made of dexhand's own CSS and JavaScript and the vendored
//! three.js (embedded in the binary with `include_str!`), the run's data and, for an export,
//! the mesh files, with nothing loaded from anywhere else.

use crate::meshes::MeshTable;
use crate::run_folder::ViewerData;
use crate::ViewError;

const TEMPLATE: &str = include_str!("../assets/viewer.html");
const CSS: &str = include_str!("../assets/viewer.css");
/// The scripts, in load order: vector maths, forward kinematics, the orbit camera, mesh
/// loading, the three.js scene, the trace plot, the application (UI and
/// `window.dexhandViewer`).
const SCRIPTS: [(&str, &str); 7] = [
    ("math.js", include_str!("../assets/js/math.js")),
    ("fk.js", include_str!("../assets/js/fk.js")),
    ("camera.js", include_str!("../assets/js/camera.js")),
    ("meshes.js", include_str!("../assets/js/meshes.js")),
    ("scene.js", include_str!("../assets/js/scene.js")),
    ("plot.js", include_str!("../assets/js/plot.js")),
    ("app.js", include_str!("../assets/js/app.js")),
];

/// `Content-Security-Policy` of a served page: inline styles and scripts, connections to the
/// viewer's own server only (the mesh files), no image, font or frame from anywhere.
pub const SERVED_POLICY: &str = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:; connect-src 'self'; base-uri 'none'; form-action 'none'";
/// `Content-Security-Policy` of an exported page: as [`SERVED_POLICY`], with no connection
/// at all (the meshes are inside the file).
pub const EXPORTED_POLICY: &str = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:; connect-src 'none'; base-uri 'none'; form-action 'none'";

/// Which page to build.
#[derive(Debug, Clone, Copy)]
pub enum PageKind<'a> {
    /// For the server: the page fetches the mesh files from it.
    Served,
    /// One self-contained file: the meshes the visuals use, read from this table, are
    /// embedded.
    Exported(&'a MeshTable),
}

/// Escapes text for HTML element content and attribute values.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Fills the template's `{{NAME}}` markers in one pass over the template (inserted text is
/// never scanned for markers).
fn fill(template: &str, value: impl Fn(&str) -> Option<String>) -> String {
    let mut out = String::with_capacity(template.len());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let after = &rest[start + 2..];
        match after
            .find("}}")
            .and_then(|end| value(&after[..end]).map(|v| (end, v)))
        {
            Some((end, v)) => {
                out.push_str(&v);
                rest = &after[end + 2..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The page for `data`.
///
/// # Errors
/// [`ViewError::Io`] for a mesh file the export cannot read, [`ViewError::Json`] (not
/// expected).
pub fn render_page(data: &ViewerData, kind: PageKind) -> Result<String, ViewError> {
    let json = data.to_script_json()?;
    let (policy, meshes) = match kind {
        PageKind::Served => (SERVED_POLICY, "null".to_string()),
        PageKind::Exported(table) => {
            let embedded = table
                .embedded_json(&data.used_meshes())
                .map_err(|(name, source)| ViewError::Io {
                    path: name.into(),
                    source,
                })?;
            (EXPORTED_POLICY, embedded)
        }
    };
    let title = format!("{} - dexhand viewer", data.recording.title);
    let scripts: String = SCRIPTS
        .iter()
        .map(|(name, code)| format!("// ---- {name}\n{code}\n"))
        .collect();
    Ok(fill(TEMPLATE, |key| match key {
        "TITLE" => Some(escape_html(&title)),
        "POLICY" => Some(policy.to_string()),
        "CSS" => Some(CSS.to_string()),
        "DATA" => Some(json.clone()),
        "MESHES" => Some(meshes.clone()),
        "THREE" => Some(crate::vendor::three_script().to_string()),
        "SCRIPTS" => Some(scripts.clone()),
        _ => None,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_replaces_known_markers_once_and_keeps_others() {
        let s = fill("a{{X}}b{{Y}}c{{", |k| {
            (k == "X").then(|| "{{Y}}".to_string())
        });
        assert_eq!(s, "a{{Y}}b{{Y}}c{{");
    }

    #[test]
    fn html_escape() {
        assert_eq!(
            escape_html("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
    }
}
