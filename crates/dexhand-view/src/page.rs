//! The page: one HTML document made of dexhand's own CSS and JavaScript (embedded in the
//! binary with `include_str!`) and the run's data, with nothing loaded from anywhere else.

use crate::run_folder::ViewerData;
use crate::ViewError;

const TEMPLATE: &str = include_str!("../assets/viewer.html");
const CSS: &str = include_str!("../assets/viewer.css");
/// The scripts, in load order: vector maths, forward kinematics, the 3D scene, the trace
/// plot, the application (UI and `window.dexhandViewer`).
const SCRIPTS: [(&str, &str); 5] = [
    ("math.js", include_str!("../assets/js/math.js")),
    ("fk.js", include_str!("../assets/js/fk.js")),
    ("scene.js", include_str!("../assets/js/scene.js")),
    ("plot.js", include_str!("../assets/js/plot.js")),
    ("app.js", include_str!("../assets/js/app.js")),
];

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

/// The self-contained page for `data`.
///
/// # Errors
/// [`ViewError::Json`] (not expected).
pub fn render_page(data: &ViewerData) -> Result<String, ViewError> {
    let json = data.to_script_json()?;
    let title = format!("{} - dexhand viewer", data.recording.title);
    let scripts: String = SCRIPTS
        .iter()
        .map(|(name, code)| format!("// ---- {name}\n{code}\n"))
        .collect();
    Ok(fill(TEMPLATE, |key| match key {
        "TITLE" => Some(escape_html(&title)),
        "CSS" => Some(CSS.to_string()),
        "DATA" => Some(json.clone()),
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
