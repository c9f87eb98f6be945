//! Settings as typed, serde-derived structs. A TOML file and `KEY=VALUE` overrides map onto
//! the same struct: a key is a field's name (dotted for a nested struct, `a.b`), a value is
//! the field's TOML value (`dt=1e-5`, `law=sign`, `feedforward=true`, `law="sign"`).
//!
//! Structs read here derive `Serialize` and `Deserialize` with `deny_unknown_fields`, so an
//! unknown key is an error that names it; ranges are the struct's own `validate()`.

use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;
use toml::{Table, Value};

/// A settings file or an override that does not map onto its struct.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SettingsError {
    /// An override is not of the form `KEY=VALUE`.
    #[error("override '{arg}' is not KEY=VALUE")]
    Syntax {
        /// The argument given.
        arg: String,
    },
    /// No setting has that name.
    #[error("unknown setting `{key}` (known: {known})")]
    UnknownKey {
        /// The key given.
        key: String,
        /// The keys that exist.
        known: String,
    },
    /// The value does not fit the setting's type.
    #[error("setting `{key}` = {value}: {message}")]
    Value {
        /// The key.
        key: String,
        /// The value given.
        value: String,
        /// Why it does not fit.
        message: String,
    },
    /// A settings file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// A settings file is not valid TOML for the struct (the message names the key).
    #[error("malformed settings file {path}: {message}")]
    File {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
}

/// The table of `settings` (every field, nested structs as tables).
fn table_of<T: Serialize>(settings: &T) -> Table {
    match Value::try_from(settings) {
        Ok(Value::Table(t)) => t,
        // the structs read here are TOML tables by construction
        _ => Table::new(),
    }
}

/// The dotted names of every setting of `settings` (fields that are `None` are not listed).
pub fn keys<T: Serialize>(settings: &T) -> Vec<String> {
    fn walk(prefix: &str, t: &Table, out: &mut Vec<String>) {
        for (k, v) in t {
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                Value::Table(inner) => walk(&name, inner, out),
                _ => out.push(name),
            }
        }
    }
    let mut out = Vec::new();
    walk("", &table_of(settings), &mut out);
    out
}

/// A value as TOML reads it (`1e-5`, `true`, `[1, 2]`, `"x"`); a bare word is a string.
fn parse_value(text: &str) -> Value {
    match format!("v = {text}").parse::<Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

/// `settings` with the one field `key` set to `value`.
pub fn set<T: Serialize + DeserializeOwned>(
    settings: &T,
    key: &str,
    value: &str,
) -> Result<T, SettingsError> {
    let mut root = table_of(settings);
    let unknown = || SettingsError::UnknownKey {
        key: key.to_string(),
        known: keys(settings).join(", "),
    };
    let mut path: Vec<&str> = key.split('.').collect();
    let leaf = path.pop().filter(|l| !l.is_empty()).ok_or_else(unknown)?;
    let mut table = &mut root;
    for part in path {
        table = match table.get_mut(part) {
            Some(Value::Table(t)) => t,
            _ => return Err(unknown()),
        };
    }
    let mut parsed = parse_value(value);
    match (table.get(leaf), &parsed) {
        // an integer written for a float field
        (Some(Value::Float(_)), Value::Integer(i)) => parsed = Value::Float(*i as f64),
        // a table is set as a whole only from a file
        (Some(Value::Table(_)), _) => return Err(unknown()),
        _ => {}
    }
    table.insert(leaf.to_string(), parsed);
    Value::Table(root).try_into::<T>().map_err(|e| {
        let message = e.to_string();
        if message.contains("unknown field") {
            unknown()
        } else {
            SettingsError::Value {
                key: key.to_string(),
                value: value.to_string(),
                message: message.trim().to_string(),
            }
        }
    })
}

/// `settings` with every `KEY=VALUE` of `args` applied in order.
pub fn apply_overrides<T, S>(settings: &T, args: &[S]) -> Result<T, SettingsError>
where
    T: Serialize + DeserializeOwned + Clone,
    S: AsRef<str>,
{
    let mut out = settings.clone();
    for arg in args {
        let arg = arg.as_ref();
        let (key, value) = arg.split_once('=').ok_or_else(|| SettingsError::Syntax {
            arg: arg.to_string(),
        })?;
        out = set(&out, key.trim(), value.trim())?;
    }
    Ok(out)
}

/// `defaults` with the keys of the TOML text `text` (from `path`, for messages) applied; keys
/// not in the text keep their defaults.
pub fn merge_toml<T: Serialize + DeserializeOwned>(
    defaults: &T,
    text: &str,
    path: &Path,
) -> Result<T, SettingsError> {
    let file_error = |message: String| SettingsError::File {
        path: path.to_path_buf(),
        message: message.trim().to_string(),
    };
    let given: Table = text
        .parse()
        .map_err(|e: toml::de::Error| file_error(e.to_string()))?;
    fn merge(into: &mut Table, from: Table) {
        for (k, v) in from {
            match (into.get_mut(&k), v) {
                (Some(Value::Table(a)), Value::Table(b)) => merge(a, b),
                (Some(Value::Float(_)), Value::Integer(i)) => {
                    into.insert(k, Value::Float(i as f64));
                }
                (_, v) => {
                    into.insert(k, v);
                }
            }
        }
    }
    let mut root = table_of(defaults);
    merge(&mut root, given);
    Value::Table(root)
        .try_into::<T>()
        .map_err(|e| file_error(e.to_string()))
}

/// `defaults` with the keys of the TOML file at `path` applied.
pub fn load_toml<T: Serialize + DeserializeOwned>(
    defaults: &T,
    path: &Path,
) -> Result<T, SettingsError> {
    let text = std::fs::read_to_string(path).map_err(|e| SettingsError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    merge_toml(defaults, &text, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, rename_all = "snake_case")]
    enum Law {
        Tanh,
        Sign,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        gain: f64,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        dt: f64,
        steps: u32,
        law: Law,
        on: bool,
        duration: Option<f64>,
        inner: Inner,
    }

    fn outer() -> Outer {
        Outer {
            dt: 1e-3,
            steps: 4,
            law: Law::Tanh,
            on: false,
            duration: None,
            inner: Inner { gain: 2.0 },
        }
    }

    #[test]
    fn overrides_set_fields_of_every_type() {
        let o = apply_overrides(
            &outer(),
            &[
                "dt=2",
                "steps=7",
                "law=sign",
                "on=true",
                "duration=1.5",
                "inner.gain=-3e-2",
            ],
        )
        .unwrap();
        assert_eq!(
            o,
            Outer {
                dt: 2.0,
                steps: 7,
                law: Law::Sign,
                on: true,
                duration: Some(1.5),
                inner: Inner { gain: -3e-2 },
            }
        );
        assert_eq!(set(&outer(), "law", "\"sign\"").unwrap().law, Law::Sign);
    }

    #[test]
    fn bad_overrides_name_the_key() {
        let e = set(&outer(), "nope", "1").unwrap_err();
        assert!(
            matches!(&e, SettingsError::UnknownKey { key, known } if key == "nope" && known.contains("inner.gain")),
            "{e}"
        );
        for (key, value) in [
            ("dt", "abc"),
            ("steps", "-1"),
            ("law", "square"),
            ("on", "2"),
        ] {
            let e = set(&outer(), key, value).unwrap_err();
            assert!(
                matches!(&e, SettingsError::Value { key: k, .. } if k == key),
                "{key}={value}: {e}"
            );
        }
        assert!(matches!(
            set(&outer(), "inner", "1"),
            Err(SettingsError::UnknownKey { .. })
        ));
        assert!(matches!(
            set(&outer(), "inner.nope", "1"),
            Err(SettingsError::UnknownKey { .. })
        ));
        assert!(matches!(
            apply_overrides(&outer(), &["dt"]),
            Err(SettingsError::Syntax { .. })
        ));
    }

    #[test]
    fn a_file_merges_onto_the_defaults() {
        let p = Path::new("settings.toml");
        let o = merge_toml(&outer(), "dt = 5\n[inner]\ngain = 1.0\n", p).unwrap();
        assert_eq!(o.dt, 5.0);
        assert_eq!(o.inner.gain, 1.0);
        assert_eq!(o.steps, 4);
        let e = merge_toml(&outer(), "[inner]\nnope = 1.0\n", p).unwrap_err();
        assert!(e.to_string().contains("nope") && e.to_string().contains("settings.toml"));
        assert!(merge_toml(&outer(), "dt = ", p).is_err());
        assert!(keys(&outer()).contains(&"inner.gain".to_string()));
    }
}
