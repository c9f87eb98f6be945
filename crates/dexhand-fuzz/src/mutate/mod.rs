//! Edits and plans: a [`Plan`] is a base input (a seed file or a generated one) and a list of
//! [`Edit`]s; proptest generates plans (so a finding shrinks to fewer and smaller edits) and
//! [`crate::build::build_case`] turns a plan into a case.

pub mod json;
pub mod text;
pub mod xml;

use crate::case::Format;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::strategy::{BoxedStrategy, Union};

/// One edit of an input. Indices (`pick`, `a`, `b`, `line`, ...) are taken modulo the count of
/// what they pick, so every edit applies to every input; `value` and `name` index the tables
/// of replacement values; `size` maps log-uniformly onto `1..=big` (see [`size_of`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Edit {
    /// Replace a number by [`text::EXTREMES`]`[value]`.
    Number { pick: u32, value: u8 },
    /// Replace every `every`-th number by an extreme.
    Numbers { every: u8, offset: u8, value: u8 },
    /// Multiply every number by `10^exp`.
    Scale { exp: i16 },
    /// Delete a line.
    DeleteLine { pick: u32 },
    /// Repeat a line.
    DuplicateLine { pick: u32, times: u8 },
    /// Swap two lines.
    SwapLines { a: u32, b: u32 },
    /// Cut the text.
    Truncate { pick: u32 },
    /// Insert [`text::SNIPPETS`]`[snippet]`.
    Insert { pick: u32, snippet: u8 },
    /// Flip one bit.
    FlipBit { pick: u32, bit: u8 },
    /// Delete a byte range.
    DeleteBytes { pick: u32, len: u16 },
    /// Repeat a byte range.
    RepeatBytes { pick: u32, len: u16, times: u8 },
    /// XML: delete an element.
    DeleteElement { pick: u32 },
    /// XML: repeat an element.
    DuplicateElement { pick: u32, times: u8 },
    /// XML: swap two elements.
    SwapElements { a: u32, b: u32 },
    /// XML: move an element into another.
    MoveElement { pick: u32, into: u32 },
    /// XML: rename an element to [`ELEMENT_NAMES`]`[name]`.
    RenameElement { pick: u32, name: u8 },
    /// XML: delete an attribute.
    DeleteAttribute { pick: u32 },
    /// XML: repeat an attribute in its tag.
    DuplicateAttribute { pick: u32 },
    /// XML: set an attribute to [`ATTR_VALUES`]`[value]`.
    SetAttribute { pick: u32, value: u8 },
    /// XML: set an attribute to another attribute's value.
    CopyAttribute { pick: u32, from: u32 },
    /// XML: wrap an element in `size` nested elements of kind `tag`.
    Nest { pick: u32, size: u16, tag: u8 },
    /// A chain of `size` joints grafted on (URDF, MJCF, DH).
    Chain { size: u16 },
    /// MJCF: an include graph of kind `kind` (see [`crate::build`]).
    Include { kind: u8, size: u16, pick: u32 },
    /// TOML: set the value of a `key = value` line to [`TOML_VALUES`]`[value]`.
    TomlValue { pick: u32, value: u8 },
    /// JSON: set a node of a line to a value ([`json::VALUES`] then [`text::EXTREMES`]).
    JsonSet { line: u8, pick: u32, value: u8 },
    /// JSON: delete a node.
    JsonDelete { line: u8, pick: u32 },
    /// JSON: repeat a node (a member: its key twice).
    JsonDuplicate { line: u8, pick: u32 },
    /// JSON: rename a member to [`json::KEYS`]`[name]`.
    JsonRename { line: u8, pick: u32, name: u8 },
    /// JSON: wrap a node in `size` arrays.
    JsonNest { line: u8, pick: u32, size: u16 },
    /// JSONL: `size` more problems.
    JsonLines { size: u16 },
    /// CSV: set a cell to an extreme.
    CsvCell { pick: u32, value: u8 },
    /// CSV: delete a cell (a ragged row).
    CsvDeleteCell { pick: u32 },
    /// CSV: insert a cell.
    CsvInsertCell { pick: u32, value: u8 },
    /// CSV: delete a row.
    CsvDeleteRow { pick: u32 },
    /// CSV: repeat a row.
    CsvDuplicateRow { pick: u32, times: u8 },
    /// CSV: a square matrix of side `size`.
    CsvBig { size: u16 },
}

/// A base input and the edits applied to it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// Which base: 0 is a generated input (from `seed`), `k > 0` the seed file `k - 1`
    /// (modulo their count).
    pub base: u32,
    /// Seed of the generated base.
    pub seed: u64,
    /// How the case is run: the `load_model` selector, the CLI method or flag.
    pub variant: u8,
    /// The edits, in order (structured edits of JSON and CSV first, see `build_case`).
    pub edits: Vec<Edit>,
}

/// `size` (0..=1000) mapped log-uniformly onto `1..=big`.
pub fn size_of(size: u16, big: usize) -> usize {
    let t = f64::from(size.min(1000)) / 1000.0;
    ((big.max(1) as f64).powf(t).round() as usize).clamp(1, big.max(1))
}

/// Element names a rename gives.
pub const ELEMENT_NAMES: &[&str] = &[
    "body",
    "frame",
    "joint",
    "freejoint",
    "site",
    "include",
    "default",
    "worldbody",
    "link",
    "robot",
    "mimic",
    "limit",
    "origin",
    "axis",
    "parent",
    "child",
    "mujoco",
    "x",
    "geom",
    "tendon",
    "equality",
    "compiler",
];

/// Attribute values a set gives (beyond [`text::EXTREMES`], which follow them).
pub const ATTR_VALUES: &[&str] = &[
    "0 0 0",
    "0 0 1 0",
    "1 0 0 0 0",
    "0 0 0 0",
    "nan nan nan",
    "1e308 1e308 1e308",
    "1e-320 0 0",
    "1 2",
    "-1 -2",
    "2 1",
    "hinge",
    "slide",
    "ball",
    "free",
    "degree",
    "radian",
    "true",
    "false",
    "auto",
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "NOPE",
    "xyz",
    "XYZ",
    "zyx",
    "xyzw",
    "main",
    "fin",
    "fzcase.xml",
    "&amp;",
    "  ",
];

/// Values a TOML edit gives.
pub const TOML_VALUES: &[&str] = &[
    "\"NOPE\"",
    "1e308",
    "-1e308",
    "[]",
    "[[1, 2], [3]]",
    "{}",
    "true",
    "\"FFJ1\"",
    "\"FFJ2\"",
    "-1",
    "99999999999999999999",
    "nan",
    "inf",
    "-inf",
    "[nan, 0, 0, 0]",
    "[1e308, 1e308, 1e308, 1e308]",
    "[1e308, 1e308]",
    "[1, -1]",
    "[-inf, inf]",
    "\"\"",
    "[\"FFJ3\", \"FFJ3\"]",
    "[\"FFJ3\", \"MFJ3\"]",
    "[[0, 0, 0, 0]]",
    "[[1e308, 1e308, 1e308, 1e308]]",
    "[[0, 0, 0, 0, 0, 0, 0]]",
    "0",
    "\"rh_\"",
    "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]",
    "[[1e308, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
    "[[1, 0, 0, 1e308], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
    "1979-05-27T07:32:00Z",
];

fn weighted(items: Vec<(u32, BoxedStrategy<Edit>)>) -> BoxedStrategy<Edit> {
    Union::new_weighted(items).boxed()
}

/// Number and byte edits of any text.
fn byte_edits() -> Vec<(u32, BoxedStrategy<Edit>)> {
    let n_ext = text::EXTREMES.len() as u8;
    let n_snip = text::SNIPPETS.len() as u8;
    vec![
        (
            8,
            (any::<u32>(), 0..n_ext)
                .prop_map(|(pick, value)| Edit::Number { pick, value })
                .boxed(),
        ),
        (
            2,
            (1u8..6, any::<u8>(), 0..n_ext)
                .prop_map(|(every, offset, value)| Edit::Numbers {
                    every,
                    offset,
                    value,
                })
                .boxed(),
        ),
        (
            2,
            (-320i16..320).prop_map(|exp| Edit::Scale { exp }).boxed(),
        ),
        (
            2,
            any::<u32>()
                .prop_map(|pick| Edit::Truncate { pick })
                .boxed(),
        ),
        (
            3,
            (any::<u32>(), 0..n_snip)
                .prop_map(|(pick, snippet)| Edit::Insert { pick, snippet })
                .boxed(),
        ),
        (
            1,
            (any::<u32>(), 0u8..8)
                .prop_map(|(pick, bit)| Edit::FlipBit { pick, bit })
                .boxed(),
        ),
        (
            1,
            (any::<u32>(), 1u16..64)
                .prop_map(|(pick, len)| Edit::DeleteBytes { pick, len })
                .boxed(),
        ),
        (
            1,
            (any::<u32>(), 1u16..64, 1u8..4)
                .prop_map(|(pick, len, times)| Edit::RepeatBytes { pick, len, times })
                .boxed(),
        ),
    ]
}

/// Line edits of a text file.
fn line_edits() -> Vec<(u32, BoxedStrategy<Edit>)> {
    vec![
        (
            3,
            any::<u32>()
                .prop_map(|pick| Edit::DeleteLine { pick })
                .boxed(),
        ),
        (
            3,
            (any::<u32>(), 1u8..4)
                .prop_map(|(pick, times)| Edit::DuplicateLine { pick, times })
                .boxed(),
        ),
        (
            2,
            (any::<u32>(), any::<u32>())
                .prop_map(|(a, b)| Edit::SwapLines { a, b })
                .boxed(),
        ),
    ]
}

/// Element and attribute edits of XML.
fn xml_edits() -> Vec<(u32, BoxedStrategy<Edit>)> {
    let n_names = ELEMENT_NAMES.len() as u8;
    let n_values = (ATTR_VALUES.len() + text::EXTREMES.len()) as u8;
    vec![
        (
            4,
            any::<u32>()
                .prop_map(|pick| Edit::DeleteElement { pick })
                .boxed(),
        ),
        (
            4,
            (any::<u32>(), 1u8..4)
                .prop_map(|(pick, times)| Edit::DuplicateElement { pick, times })
                .boxed(),
        ),
        (
            2,
            (any::<u32>(), any::<u32>())
                .prop_map(|(a, b)| Edit::SwapElements { a, b })
                .boxed(),
        ),
        (
            2,
            (any::<u32>(), any::<u32>())
                .prop_map(|(pick, into)| Edit::MoveElement { pick, into })
                .boxed(),
        ),
        (
            2,
            (any::<u32>(), 0..n_names)
                .prop_map(|(pick, name)| Edit::RenameElement { pick, name })
                .boxed(),
        ),
        (
            4,
            any::<u32>()
                .prop_map(|pick| Edit::DeleteAttribute { pick })
                .boxed(),
        ),
        (
            1,
            any::<u32>()
                .prop_map(|pick| Edit::DuplicateAttribute { pick })
                .boxed(),
        ),
        (
            8,
            (any::<u32>(), 0..n_values)
                .prop_map(|(pick, value)| Edit::SetAttribute { pick, value })
                .boxed(),
        ),
        (
            3,
            (any::<u32>(), any::<u32>())
                .prop_map(|(pick, from)| Edit::CopyAttribute { pick, from })
                .boxed(),
        ),
        (
            1,
            (any::<u32>(), 0u16..=1000, any::<u8>())
                .prop_map(|(pick, size, tag)| Edit::Nest { pick, size, tag })
                .boxed(),
        ),
        (
            1,
            (0u16..=1000).prop_map(|size| Edit::Chain { size }).boxed(),
        ),
    ]
}

fn json_edits() -> Vec<(u32, BoxedStrategy<Edit>)> {
    let n_values = (json::VALUES.len() + text::EXTREMES.len()) as u8;
    let n_keys = json::KEYS.len() as u8;
    vec![
        (
            8,
            (any::<u8>(), any::<u32>(), 0..n_values)
                .prop_map(|(line, pick, value)| Edit::JsonSet { line, pick, value })
                .boxed(),
        ),
        (
            3,
            (any::<u8>(), any::<u32>())
                .prop_map(|(line, pick)| Edit::JsonDelete { line, pick })
                .boxed(),
        ),
        (
            3,
            (any::<u8>(), any::<u32>())
                .prop_map(|(line, pick)| Edit::JsonDuplicate { line, pick })
                .boxed(),
        ),
        (
            3,
            (any::<u8>(), any::<u32>(), 0..n_keys)
                .prop_map(|(line, pick, name)| Edit::JsonRename { line, pick, name })
                .boxed(),
        ),
        (
            1,
            (any::<u8>(), any::<u32>(), 0u16..=1000)
                .prop_map(|(line, pick, size)| Edit::JsonNest { line, pick, size })
                .boxed(),
        ),
        (
            1,
            (0u16..=1000)
                .prop_map(|size| Edit::JsonLines { size })
                .boxed(),
        ),
    ]
}

fn csv_edits() -> Vec<(u32, BoxedStrategy<Edit>)> {
    let n_ext = text::EXTREMES.len() as u8;
    vec![
        (
            8,
            (any::<u32>(), 0..n_ext)
                .prop_map(|(pick, value)| Edit::CsvCell { pick, value })
                .boxed(),
        ),
        (
            2,
            any::<u32>()
                .prop_map(|pick| Edit::CsvDeleteCell { pick })
                .boxed(),
        ),
        (
            2,
            (any::<u32>(), 0..n_ext)
                .prop_map(|(pick, value)| Edit::CsvInsertCell { pick, value })
                .boxed(),
        ),
        (
            2,
            any::<u32>()
                .prop_map(|pick| Edit::CsvDeleteRow { pick })
                .boxed(),
        ),
        (
            2,
            (any::<u32>(), 1u8..4)
                .prop_map(|(pick, times)| Edit::CsvDuplicateRow { pick, times })
                .boxed(),
        ),
        (
            1,
            (0u16..=1000).prop_map(|size| Edit::CsvBig { size }).boxed(),
        ),
    ]
}

/// The edits of `format`, with weights.
pub fn edit_strategy(format: Format) -> BoxedStrategy<Edit> {
    let mut items = byte_edits();
    if format != Format::Args {
        items.extend(line_edits());
    }
    match format {
        Format::Urdf => items.extend(xml_edits()),
        Format::Mjcf => {
            items.extend(xml_edits());
            items.push((
                3,
                (0u8..10, 0u16..=1000, any::<u32>())
                    .prop_map(|(kind, size, pick)| Edit::Include { kind, size, pick })
                    .boxed(),
            ));
        }
        Format::Dh => {
            let n = TOML_VALUES.len() as u8;
            items.push((
                10,
                (any::<u32>(), 0..n)
                    .prop_map(|(pick, value)| Edit::TomlValue { pick, value })
                    .boxed(),
            ));
            items.push((
                1,
                (0u16..=1000).prop_map(|size| Edit::Chain { size }).boxed(),
            ));
        }
        Format::Jsonl => items.extend(json_edits()),
        Format::Csv => items.extend(csv_edits()),
        Format::Args => {}
    }
    weighted(items)
}

/// Plans of `format`: a base, a seed, a variant and up to 4 edits (none in about one case
/// of six, to run the bases as they are).
pub fn plan_strategy(format: Format) -> BoxedStrategy<Plan> {
    let edits = prop_oneof![
        1 => Just(Vec::new()),
        5 => vec(edit_strategy(format), 1..=4),
    ];
    (any::<u32>(), any::<u64>(), any::<u8>(), edits)
        .prop_map(|(base, seed, variant, edits)| Plan {
            base,
            seed,
            variant,
            edits,
        })
        .boxed()
}
