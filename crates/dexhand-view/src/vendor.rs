//! three.js as the page runs it: the pinned ES modules of `assets/vendor/three` (version and
//! checksums in its README), rewritten into one classic script that defines `THREE` (the
//! library and the STL, COLLADA and OBJ loaders).
//!
//! Why rewrite: the page is one self-contained file whose content security policy allows
//! inline scripts only, and ES modules cannot import each other from inline scripts. The
//! rewrite is mechanical and checked: each module becomes a function returning its exports;
//! its leading `import {a as b} from "m";` and `export {a} from "m";` statements become reads
//! of the modules before it, its final `export {a as b};` the returned object. A module
//! with any other `import`/`export` form is refused ([`bundle`] fails, and the unit tests
//! run it over every vendored file).

use std::sync::OnceLock;

/// The vendored modules, dependencies first: (path in the npm package, code).
const MODULES: [(&str, &str); 8] = [
    (
        "build/three.core.min.js",
        include_str!("../assets/vendor/three/build/three.core.min.js"),
    ),
    (
        "build/three.module.min.js",
        include_str!("../assets/vendor/three/build/three.module.min.js"),
    ),
    (
        "examples/jsm/loaders/TGALoader.js",
        include_str!("../assets/vendor/three/examples/jsm/loaders/TGALoader.js"),
    ),
    (
        "examples/jsm/loaders/collada/ColladaParser.js",
        include_str!("../assets/vendor/three/examples/jsm/loaders/collada/ColladaParser.js"),
    ),
    (
        "examples/jsm/loaders/collada/ColladaComposer.js",
        include_str!("../assets/vendor/three/examples/jsm/loaders/collada/ColladaComposer.js"),
    ),
    (
        "examples/jsm/loaders/ColladaLoader.js",
        include_str!("../assets/vendor/three/examples/jsm/loaders/ColladaLoader.js"),
    ),
    (
        "examples/jsm/loaders/STLLoader.js",
        include_str!("../assets/vendor/three/examples/jsm/loaders/STLLoader.js"),
    ),
    (
        "examples/jsm/loaders/OBJLoader.js",
        include_str!("../assets/vendor/three/examples/jsm/loaders/OBJLoader.js"),
    ),
];

/// The module `three` names.
const THREE: &str = "build/three.module.min.js";

/// What `THREE` holds besides the library: (name, module).
const LOADERS: [(&str, &str); 3] = [
    ("STLLoader", "examples/jsm/loaders/STLLoader.js"),
    ("ColladaLoader", "examples/jsm/loaders/ColladaLoader.js"),
    ("OBJLoader", "examples/jsm/loaders/OBJLoader.js"),
];

/// The script defining `THREE` (built once).
pub fn three_script() -> &'static str {
    static SCRIPT: OnceLock<String> = OnceLock::new();
    SCRIPT.get_or_init(|| bundle(&MODULES).expect("the vendored three.js modules bundle"))
}

/// Bundles `modules` (dependencies first) into a classic script defining `THREE`.
///
/// # Errors
/// The module and what cannot be rewritten.
pub fn bundle(modules: &[(&str, &str)]) -> Result<String, String> {
    let total: usize = modules.iter().map(|m| m.1.len()).sum();
    let mut out = String::with_capacity(total + 4096);
    out.push_str("\"use strict\";\nconst THREE = (function () {\nconst __dexhand_modules = {};\n");
    for (k, (key, code)) in modules.iter().enumerate() {
        let m = split_module(code).map_err(|e| format!("{key}: {e}"))?;
        let resolve = |spec: &str| -> Result<String, String> {
            let target = resolve(key, spec);
            if modules[..k].iter().any(|(p, _)| *p == target) {
                Ok(format!("__dexhand_modules[\"{target}\"]"))
            } else {
                Err(format!("{key}: `{spec}` is not a module bundled before it"))
            }
        };
        out.push_str(&format!(
            "// ---- three.js {key}\n__dexhand_modules[\"{key}\"] = (function () {{\n\"use strict\";\n"
        ));
        let mut returned: Vec<String> = Vec::new();
        for s in &m.head {
            let source = resolve(&s.from)?;
            if s.import {
                let names: Vec<String> = s
                    .names
                    .iter()
                    .map(|(a, b)| {
                        if a == b {
                            a.clone()
                        } else {
                            format!("{a}: {b}")
                        }
                    })
                    .collect();
                out.push_str(&format!("const {{ {} }} = {source};\n", names.join(", ")));
            } else {
                returned.extend(s.names.iter().map(|(a, b)| format!("{b}: {source}.{a}")));
            }
        }
        out.push_str(m.body);
        returned.extend(m.exports.iter().map(|(a, b)| format!("{b}: {a}")));
        out.push_str(&format!(
            "\nreturn {{ {} }};\n}})();\n",
            returned.join(", ")
        ));
    }
    let loaders: Vec<String> = LOADERS
        .iter()
        .map(|(name, key)| format!("{name}: __dexhand_modules[\"{key}\"].{name}"))
        .collect();
    out.push_str(&format!(
        "return Object.assign({{}}, __dexhand_modules[\"{THREE}\"], {{ {} }});\n}})();\n",
        loaders.join(", ")
    ));
    Ok(out)
}

/// `spec` as imported by module `from` (`three`, or a path relative to `from`'s folder).
fn resolve(from: &str, spec: &str) -> String {
    if spec == "three" {
        return THREE.to_string();
    }
    let mut parts: Vec<&str> = from.split('/').collect();
    parts.pop();
    for p in spec.split('/') {
        match p {
            "." | "" => {}
            ".." => {
                parts.pop();
            }
            other => parts.push(other),
        }
    }
    parts.join("/")
}

/// A leading `import {..} from ".."` (`import`) or `export {..} from ".."` statement.
struct HeadStatement {
    import: bool,
    names: Names,
    from: String,
}

struct Module<'a> {
    head: Vec<HeadStatement>,
    body: &'a str,
    /// `(local name, exported name)` of the final `export {..};`.
    exports: Names,
}

/// Skips whitespace and comments.
fn skip_blank(s: &str) -> &str {
    let mut s = s.trim_start();
    loop {
        if let Some(rest) = s.strip_prefix("//") {
            s = rest.split_once('\n').map_or("", |x| x.1).trim_start();
        } else if let Some(rest) = s.strip_prefix("/*") {
            s = rest.split_once("*/").map_or("", |x| x.1).trim_start();
        } else {
            return s;
        }
    }
}

fn identifier(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '$')
        && !s.starts_with(|c: char| c.is_ascii_digit())
}

/// `(name in the source module, local or exported name)` pairs of a `{ a, b as c }` list.
type Names = Vec<(String, String)>;

/// `{ a, b as c }` at the start of `s` (blanks skipped): the pairs and the rest.
fn name_list(s: &str) -> Result<(Names, &str), String> {
    let s = skip_blank(s);
    let inner = s.strip_prefix('{').ok_or("expected `{`")?;
    let (list, rest) = inner.split_once('}').ok_or("no `}`")?;
    let mut names = Vec::new();
    for item in list.split(',').map(str::trim).filter(|i| !i.is_empty()) {
        let words: Vec<&str> = item.split_whitespace().collect();
        let pair = match words[..] {
            [a] => (a, a),
            [a, "as", b] => (a, b),
            _ => return Err(format!("cannot read `{item}`")),
        };
        if !identifier(pair.0) || !identifier(pair.1) {
            return Err(format!("cannot read `{item}`"));
        }
        names.push((pair.0.to_string(), pair.1.to_string()));
    }
    Ok((names, rest))
}

/// `from "spec";` at the start of `s`: the spec and the rest.
fn from_clause(s: &str) -> Result<(String, &str), String> {
    let s = skip_blank(s)
        .strip_prefix("from")
        .ok_or("expected `from`")?
        .trim_start();
    let quote = s.chars().next().filter(|c| *c == '"' || *c == '\'');
    let quote = quote.ok_or("expected a quoted module name")?;
    let (spec, rest) = s[1..].split_once(quote).ok_or("unterminated module name")?;
    let rest = rest.trim_start();
    Ok((spec.to_string(), rest.strip_prefix(';').unwrap_or(rest)))
}

fn split_module(code: &str) -> Result<Module<'_>, String> {
    let mut head = Vec::new();
    let mut s = skip_blank(code);
    loop {
        let import = if let Some(rest) = s.strip_prefix("import") {
            s = rest;
            true
        } else if let Some(rest) = s.strip_prefix("export") {
            // a re-export at the head has a `from`; the final export does not
            match name_list(rest).and_then(|(_, r)| from_clause(r)) {
                Ok(_) => {
                    s = rest;
                    false
                }
                Err(_) => break,
            }
        } else {
            break;
        };
        let (names, rest) = name_list(s)?;
        let (from, rest) = from_clause(rest)?;
        head.push(HeadStatement {
            import,
            names,
            from,
        });
        s = skip_blank(rest);
    }
    let at = code.rfind("export").ok_or("no final `export {..};`")?;
    if at < code.len() - s.len() {
        return Err("no final `export {..};`".into());
    }
    let (exports, rest) = name_list(&code[at + "export".len()..])?;
    let rest = rest.trim_start();
    let rest = rest.strip_prefix(';').unwrap_or(rest);
    if !skip_blank(rest).is_empty() {
        return Err("code after the final `export {..};`".into());
    }
    let body = &code[code.len() - s.len()..at];
    if body.contains("import.meta")
        || has_statement(body, "import")
        || has_statement(body, "export")
    {
        return Err("an `import` or `export` other than the leading and final ones".into());
    }
    Ok(Module {
        head,
        body,
        exports,
    })
}

/// `word` at the start of a line followed by a blank, `{` or `*` (a statement, in
/// unminified code; a minified body is one line and the leading/final ones are cut off).
fn has_statement(body: &str, word: &str) -> bool {
    body.lines().any(|l| {
        l.trim_start()
            .strip_prefix(word)
            .is_some_and(|r| r.starts_with([' ', '{', '*']))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_vendored_module_bundles() {
        let s = three_script();
        for (key, _) in MODULES {
            assert!(s.contains(&format!("__dexhand_modules[\"{key}\"] = (function")));
        }
        assert!(s.starts_with("\"use strict\";\nconst THREE = (function () {"));
        assert!(s.contains(
            "STLLoader: __dexhand_modules[\"examples/jsm/loaders/STLLoader.js\"].STLLoader"
        ));
        // nothing that would end the page's script element
        assert!(!s.to_ascii_lowercase().contains("</script"));
        assert!(!s.contains("<!--"));
    }

    #[test]
    fn imports_exports_and_reexports_are_rewritten() {
        let a = (
            "lib/a.js",
            "/* a */\nconst x = 1, y = 2;\nexport { x, y as why };\n",
        );
        let b = (
            "lib/sub/b.js",
            "import { x as z, why } from '../a.js';\nexport{x}from\"../a.js\";\nconst c = z + why;\nexport { c };",
        );
        let s = bundle(&[a, b]).unwrap();
        assert!(s.contains("return { x: x, why: y };"), "{s}");
        assert!(
            s.contains("const { x: z, why } = __dexhand_modules[\"lib/a.js\"];"),
            "{s}"
        );
        assert!(
            s.contains("return { x: __dexhand_modules[\"lib/a.js\"].x, c: c };"),
            "{s}"
        );
    }

    #[test]
    fn other_module_forms_are_refused() {
        let c = ("c.js", "import { q } from './missing.js';\nexport { q };");
        assert!(bundle(&[c])
            .unwrap_err()
            .contains("not a module bundled before it"));
        for code in [
            "export default 1;",
            "import x from 'three';\nexport { x };",
            "const a = 1;\nexport const b = 2;\nexport { a };",
            "const a = import.meta.url;\nexport { a };",
            "export { a };\nconst a = 1;",
        ] {
            assert!(split_module(code).is_err(), "{code}");
        }
        assert_eq!(
            resolve(
                "examples/jsm/loaders/ColladaLoader.js",
                "./collada/ColladaParser.js"
            ),
            "examples/jsm/loaders/collada/ColladaParser.js"
        );
        assert_eq!(
            resolve(
                "examples/jsm/loaders/ColladaLoader.js",
                "../loaders/TGALoader.js"
            ),
            "examples/jsm/loaders/TGALoader.js"
        );
        assert_eq!(resolve("x/y.js", "three"), THREE);
    }
}
