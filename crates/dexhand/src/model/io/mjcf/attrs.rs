//! Attribute values: finite numbers, booleans, the `<compiler>` settings that change how
//! angles are read, and the lookup of an attribute through the element's default class.

use super::defaults::{JOINT_KEYS, SITE_KEYS};
use super::xml::Element;
use crate::error::ModelError;

/// The `n` whitespace-separated finite numbers of attribute `key`.
pub(super) fn numbers<const N: usize>(
    el: &Element,
    key: &'static str,
    value: &str,
) -> Result<[f64; N], ModelError> {
    let mut out = [0.0; N];
    let mut count = 0;
    for word in value.split_whitespace() {
        let x: f64 = word
            .parse()
            .map_err(|_| el.bad(key, value, format!("'{word}' is not a number")))?;
        if !x.is_finite() {
            return Err(el.bad(key, value, format!("{word} is not finite")));
        }
        if count < N {
            out[count] = x;
        }
        count += 1;
    }
    if count != N {
        return Err(el.bad(key, value, format!("expected {N} numbers, got {count}")));
    }
    Ok(out)
}

/// The compiler settings that change how numbers are read.
#[derive(Debug, Clone, Copy)]
pub(super) struct Compiler {
    /// Angles in degrees (MuJoCo's default) or radians.
    pub(super) degrees: bool,
    /// The Euler sequence (`xyz` by default).
    pub(super) eulerseq: [u8; 3],
    /// A joint with a `range` and `limited="auto"` is limited.
    pub(super) autolimits: bool,
}

impl Compiler {
    pub(super) fn read(root: &Element) -> Result<Self, ModelError> {
        let mut c = Self {
            degrees: true,
            eulerseq: *b"xyz",
            autolimits: true,
        };
        for el in root.children.iter().filter(|e| e.name == "compiler") {
            if let Some(v) = el.attr("angle") {
                c.degrees = match v {
                    "degree" => true,
                    "radian" => false,
                    _ => return Err(el.bad("angle", v, "expected 'degree' or 'radian'")),
                };
            }
            if let Some(v) = el.attr("eulerseq") {
                let b = v.as_bytes();
                if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
                    return Err(el.bad("eulerseq", v, "expected 3 letters of x, y, z, X, Y, Z"));
                }
                c.eulerseq = [b[0], b[1], b[2]];
            }
            if let Some(v) = el.attr("autolimits") {
                c.autolimits = boolean(el, "autolimits", v)?;
            }
        }
        Ok(c)
    }

    pub(super) fn angle(&self, x: f64) -> f64 {
        if self.degrees {
            x.to_radians()
        } else {
            x
        }
    }
}

pub(super) fn boolean(el: &Element, key: &'static str, v: &str) -> Result<bool, ModelError> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(el.bad(key, v, "expected 'true' or 'false'")),
    }
}

/// Attribute lookup: the element's own value, else its default class's.
pub(super) struct Attrs<'a> {
    pub(super) el: &'a Element,
    pub(super) class: &'a [(String, String)],
}

impl<'a> Attrs<'a> {
    pub(super) fn get(&self, key: &str) -> Option<&'a str> {
        debug_assert!(
            JOINT_KEYS.contains(&key) || SITE_KEYS.contains(&key),
            "'{key}' is read through a class: add it to the keys of defaults.rs"
        );
        self.el.attr(key).or_else(|| {
            self.class
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.as_str())
        })
    }
}
