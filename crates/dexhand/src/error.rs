//! Error enums at the library's boundaries, and the one range check every module uses.
//!
//! Two channels: invalid *input* is one of these typed errors, carrying the offending file,
//! name or value; numerical *outcomes* (an IK that stalls, say) are reported in the result
//! structs of the algorithms, never as an error.
//!
//! A setting outside its documented range is an [`OutOfRange`], made by [`check_range`] from a
//! [`Range`] that also writes the "expected" text, so the message's words and the numbers
//! checked cannot disagree. Every module's error enum wraps it in one variant
//! (`OutOfRange(#[from] OutOfRange)`), so `check_range(..)?` works in each.

use std::fmt;
use std::ops::Bound;
use std::path::PathBuf;

/// The values a setting may take: an interval (closed, half-open, open or one-sided) of
/// finite numbers, and the unit it is in.
///
/// Its [`Display`](fmt::Display) is the "expected" text of an [`OutOfRange`]: `[1e-8, 0.01] s`,
/// `(0, 1]`, `>= 1`, `> 0 m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    low: Bound<f64>,
    high: Bound<f64>,
    unit: &'static str,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self::new(Bound::Included(lo), Bound::Included(hi))
    }

    /// `(lo, hi]`.
    pub const fn open_low(lo: f64, hi: f64) -> Self {
        Self::new(Bound::Excluded(lo), Bound::Included(hi))
    }

    /// `[lo, hi)`.
    pub const fn open_high(lo: f64, hi: f64) -> Self {
        Self::new(Bound::Included(lo), Bound::Excluded(hi))
    }

    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Self {
        Self::new(Bound::Excluded(lo), Bound::Excluded(hi))
    }

    /// `[lo, inf)`: every finite value `>= lo`.
    pub const fn at_least(lo: f64) -> Self {
        Self::new(Bound::Included(lo), Bound::Unbounded)
    }

    /// `(lo, inf)`: every finite value `> lo`.
    pub const fn above(lo: f64) -> Self {
        Self::new(Bound::Excluded(lo), Bound::Unbounded)
    }

    /// `(lo, hi]` when `open_low`, else `[lo, hi]`.
    pub const fn from_bounds(lo: f64, hi: f64, open_low: bool) -> Self {
        if open_low {
            Self::open_low(lo, hi)
        } else {
            Self::closed(lo, hi)
        }
    }

    const fn new(low: Bound<f64>, high: Bound<f64>) -> Self {
        Self {
            low,
            high,
            unit: "",
        }
    }

    /// The same range with a unit (or a few words) written after it: `"s"`, `"N/m"`.
    pub const fn unit(self, unit: &'static str) -> Self {
        Self { unit, ..self }
    }

    /// Whether `value` is finite and inside the range (NaN and infinities never are).
    pub fn contains(&self, value: f64) -> bool {
        let low_ok = match self.low {
            Bound::Included(lo) => value >= lo,
            Bound::Excluded(lo) => value > lo,
            Bound::Unbounded => true,
        };
        let high_ok = match self.high {
            Bound::Included(hi) => value <= hi,
            Bound::Excluded(hi) => value < hi,
            Bound::Unbounded => true,
        };
        value.is_finite() && low_ok && high_ok
    }
}

/// Writes a bound or a value short: plain decimals for moderate magnitudes, `1e-8` and `1e4`
/// style otherwise (the form a user types in a settings file).
struct Number(f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 || (1e-3..1e4).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.low, self.high) {
            (Bound::Unbounded, Bound::Unbounded) => write!(f, "a finite number")?,
            (Bound::Included(lo), Bound::Unbounded) => write!(f, ">= {}", Number(lo))?,
            (Bound::Excluded(lo), Bound::Unbounded) => write!(f, "> {}", Number(lo))?,
            (Bound::Unbounded, Bound::Included(hi)) => write!(f, "<= {}", Number(hi))?,
            (Bound::Unbounded, Bound::Excluded(hi)) => write!(f, "< {}", Number(hi))?,
            (low, high) => {
                let (open, lo) = match low {
                    Bound::Included(lo) => ('[', lo),
                    Bound::Excluded(lo) => ('(', lo),
                    Bound::Unbounded => unreachable!("matched above"),
                };
                let (close, hi) = match high {
                    Bound::Included(hi) => (']', hi),
                    Bound::Excluded(hi) => (')', hi),
                    Bound::Unbounded => unreachable!("matched above"),
                };
                write!(f, "{open}{}, {}{close}", Number(lo), Number(hi))?;
            }
        }
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// What an out-of-range setting should have been.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Expected {
    /// A value inside this range.
    Within(Range),
    /// A condition that is not an interval of the value alone (e.g. "a divisor of the IK
    /// period"), in words.
    Condition(&'static str),
}

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Within(range) => range.fmt(f),
            Self::Condition(words) => f.write_str(words),
        }
    }
}

/// A setting is NaN, infinite or outside its documented range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("`{name}` = {} is out of range: expected {expected}", Number(*.value))]
pub struct OutOfRange {
    /// Setting name, as in the struct field or settings key.
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// What it should have been.
    pub expected: Expected,
}

impl OutOfRange {
    /// `name = value` is not in `range`.
    pub fn new(name: &'static str, value: f64, range: Range) -> Self {
        Self {
            name,
            value,
            expected: Expected::Within(range),
        }
    }

    /// `name = value` breaks a condition stated in words.
    pub fn condition(name: &'static str, value: f64, condition: &'static str) -> Self {
        Self {
            name,
            value,
            expected: Expected::Condition(condition),
        }
    }
}

/// `Ok` when `value` is finite and inside `range`, else an [`OutOfRange`] naming the setting.
///
/// Each module's error converts from it, so `check_range("dt", dt, Range::closed(..))?` is
/// the one way to check a setting's range.
pub fn check_range(name: &'static str, value: f64, range: Range) -> Result<(), OutOfRange> {
    if range.contains(value) {
        Ok(())
    } else {
        Err(OutOfRange::new(name, value, range))
    }
}

/// A hand model could not be read or built.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The model file could not be read.
    #[error("cannot read model file {path}")]
    Io {
        /// File that was read.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// The model file is not well formed (XML/TOML syntax or schema).
    #[error("malformed model file {path}: {message}")]
    Malformed {
        /// File that was parsed (`<string>` for in-memory input).
        path: PathBuf,
        /// What is wrong, from the parser.
        message: String,
    },
    /// An element of a model file lacks an attribute dexhand needs (MJCF).
    #[error("{path}:{line}: <{element}> needs the attribute '{attribute}'{note}")]
    MissingAttribute {
        /// File that holds the element.
        path: PathBuf,
        /// Line of the element (1-based).
        line: usize,
        /// Element name (`joint`, `include`, ...).
        element: String,
        /// The missing attribute.
        attribute: &'static str,
        /// Why it is needed, or empty.
        note: &'static str,
    },
    /// An attribute's value cannot be used (MJCF): not a number, the wrong count of
    /// numbers, not finite, or not one of the allowed words. (The element is named in
    /// `reason`; the fields are kept small so that errors wrapping a `ModelError` stay small.)
    #[error("{path}:{line}: attribute {attribute}=\"{value}\": {reason}")]
    BadAttribute {
        /// File that holds the element.
        path: PathBuf,
        /// Line of the element (1-based).
        line: usize,
        /// Attribute name.
        attribute: &'static str,
        /// The value given.
        value: Box<str>,
        /// What is wrong with it, and the element (`... (in <joint>)`).
        reason: String,
    },
    /// The file's extension does not name a format dexhand reads.
    #[error("unknown model format for {path} (expected .urdf, .xml MJCF, .toml DH table, or a built-in name: {builtins})")]
    UnknownFormat {
        /// The path or name given.
        path: PathBuf,
        /// The built-in model names.
        builtins: String,
    },
    /// Two joints, links or tips share one name.
    #[error("duplicate {what} name '{name}'")]
    DuplicateName {
        /// "joint", "tip" or "link".
        what: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A name refers to nothing in the model.
    #[error("unknown {what} '{name}'")]
    UnknownName {
        /// "joint", "link", "tip", "parent" or "chain".
        what: &'static str,
        /// The missing name.
        name: String,
    },
    /// A joint's parent does not come before it (the tree must be in topological order).
    #[error("joint '{joint}' has parent index {parent}, which does not precede it")]
    NotTopological {
        /// Joint name.
        joint: String,
        /// Parent index given.
        parent: usize,
    },
    /// A joint limit pair is not `lower <= upper`, or not finite.
    #[error("joint '{joint}': invalid limits [{lower}, {upper}] (need finite lower <= upper)")]
    InvalidLimits {
        /// Joint name.
        joint: String,
        /// Lower limit given.
        lower: f64,
        /// Upper limit given.
        upper: f64,
    },
    /// A number in the model is NaN or infinite, or an axis has zero length.
    #[error("{context}: invalid value {value}")]
    InvalidValue {
        /// Where the value is (e.g. "joint 'FFJ3' axis").
        context: String,
        /// The value.
        value: f64,
    },
    /// A joint type dexhand does not model (floating, planar, spherical).
    #[error("joint '{joint}' has unsupported type '{kind}' (one-coordinate joints are supported: URDF revolute, continuous, prismatic, fixed; MJCF hinge, slide)")]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// The type read.
        kind: String,
    },
    /// The link graph is not one tree (several roots, a cycle, a link with two parents).
    #[error("the link graph is not a tree: {0}")]
    NotATree(String),
    /// A joint shared by several DH chains is placed differently in two of them.
    #[error("joint '{joint}' is shared by chains '{first}' and '{second}' but placed differently in them (max difference {difference:.3e}); a tree needs one placement per joint")]
    InconsistentSharedJoint {
        /// Joint name.
        joint: String,
        /// Chain that defined it first.
        first: String,
        /// Chain that disagrees.
        second: String,
        /// Largest entry-wise difference of the two placements.
        difference: f64,
    },
    /// A coupling refers to joints that cannot be coupled.
    #[error("invalid coupling: {0}")]
    InvalidCoupling(String),
    /// The model has no joint or no fingertip.
    #[error("the model has no {0}")]
    Empty(&'static str),
    /// A model file exceeds a cap of the loaders (file size, nesting depth, element or
    /// include count; the table in `dexhand::model::io`).
    #[error("{what} {value} exceeds the limit {limit} at {path}")]
    LimitExceeded {
        /// The file (an included file for the include caps).
        path: PathBuf,
        /// What is counted (e.g. "include depth").
        what: &'static str,
        /// The count reached.
        value: u64,
        /// The cap.
        limit: u64,
    },
    /// The model exceeds a size cap of the builder (joints, tips, tips x joints).
    #[error("the model's {what} ({value}) exceeds the limit {limit}")]
    ModelTooLarge {
        /// What is counted.
        what: &'static str,
        /// The count.
        value: u64,
        /// The cap.
        limit: u64,
    },
    /// A finite number is too large for the kinematics to stay finite and meaningful (a
    /// length, limit or angle beyond its documented bound).
    #[error("{context}: {value:e} exceeds the bound {bound:e} in magnitude")]
    ValueOutOfBounds {
        /// Where the value is (e.g. "joint 'j3' placement translation (m)").
        context: String,
        /// The value.
        value: f64,
        /// The bound on its magnitude.
        bound: f64,
    },
    /// A DH chain names one joint in two of its rows.
    #[error("joint '{joint}' appears twice in DH chain '{chain}' (rows {first_row} and {second_row}, counted from 0)")]
    RepeatedJointInChain {
        /// The chain.
        chain: String,
        /// The repeated joint.
        joint: String,
        /// The first row naming it.
        first_row: usize,
        /// The second row naming it.
        second_row: usize,
    },
    /// A joint shared by several DH chains has a different parent or different limits in two
    /// of them.
    #[error("joint '{joint}' is shared by DH chains that disagree on its {detail}; a tree needs one definition per joint")]
    SharedJointDisagrees {
        /// Joint name.
        joint: String,
        /// What differs, with the chains and values.
        detail: String,
    },
    /// A constraint of a model file that dexhand does not model (an MJCF `<equality>`
    /// `<connect>` or `<weld>` loop closure, a non-linear joint equality): refused rather than
    /// dropped, so no model loads with its loops open.
    #[error("{path}:{line}: {constraint}: {reason}")]
    UnsupportedConstraint {
        /// File that holds the constraint.
        path: PathBuf,
        /// Line of the constraint element (1-based).
        line: usize,
        /// The constraint, e.g. `<equality><connect name="loop1">`.
        constraint: String,
        /// What dexhand cannot do with it.
        reason: &'static str,
    },
    /// An element of a model file lacks a child element dexhand needs (a URDF `<limit>`).
    #[error("{path}:{line}: {owner} has no <{element}>{note}")]
    MissingElement {
        /// File that holds the element.
        path: PathBuf,
        /// Line of the owning element (1-based).
        line: usize,
        /// The missing child element.
        element: &'static str,
        /// The element that lacks it (e.g. "revolute joint 'j2'").
        owner: String,
        /// Why it is needed, or empty.
        note: &'static str,
    },
    /// An error of a model read from a file whose own message names no file (a duplicate or
    /// unknown name, a graph that is not a tree, an empty model ...), with the file and, when
    /// the parser knows it, the line. The inner error's message is this one's tail, so it is
    /// not also a `source()`.
    #[error("{}{}: {error}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The line (1-based), when known.
        line: Option<usize>,
        /// What is wrong.
        error: Box<ModelError>,
    },
    /// A model specification (`FILE.toml#TABLE:CHAINS`) cannot be read.
    #[error("model specification '{spec}': {reason}")]
    BadSpec {
        /// The specification given.
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// A joint configuration, target or option given by the user is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// Wrong number of values.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// What was given (e.g. "joint configuration").
        what: &'static str,
        /// Expected count.
        expected: usize,
        /// Given count.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("{name}: value {value} is not finite")]
    NotFinite {
        /// Name of the entry (joint name, tip name, `q[3]`).
        name: String,
        /// The value.
        value: f64,
    },
    /// A joint name that the model does not have.
    #[error("unknown joint '{name}' (joints: {known})")]
    UnknownJoint {
        /// The name given.
        name: String,
        /// The model's joint names.
        known: String,
    },
    /// A fingertip name that the model does not have.
    #[error("unknown fingertip '{name}' (tips: {known})")]
    UnknownTip {
        /// The name given.
        name: String,
        /// The model's tip names.
        known: String,
    },
    /// A short name that matches several joints or tips (after prefixes ending in `_`).
    #[error("ambiguous {what} '{name}': it matches {candidates}")]
    AmbiguousName {
        /// "joint" or "fingertip".
        what: &'static str,
        /// The name given.
        name: String,
        /// The full names it matches, comma-separated.
        candidates: String,
    },
    /// A mimicking joint given a value that its leader's value does not give.
    #[error("joint '{follower}' = {value} breaks its mimic relation (its leader '{leader}' gives {expected})")]
    MimicViolated {
        /// The follower.
        follower: String,
        /// The value given.
        value: f64,
        /// The independent joint it follows.
        leader: String,
        /// `multiplier * q[leader] + offset`.
        expected: f64,
    },
    /// A value given twice.
    #[error("'{0}' is given more than once")]
    Repeated(String),
    /// A rotation given as a quaternion is not of unit norm, or a direction is zero.
    #[error("{name}: norm {norm} (need {need})")]
    NotUnit {
        /// What was given (e.g. "orientation of fftip").
        name: String,
        /// Its norm.
        norm: f64,
        /// What is accepted, in words.
        need: &'static str,
    },
    /// A text could not be parsed.
    #[error("cannot parse {what} '{text}': {reason}")]
    Parse {
        /// What was being parsed.
        what: &'static str,
        /// The text.
        text: String,
        /// Why.
        reason: String,
    },
    /// An option was given to a method it does not apply to (e.g. a damping rule for SDLS).
    #[error("option '{option}' does not apply to this method (it applies to {applies_to})")]
    NotApplicable {
        /// The option.
        option: &'static str,
        /// The methods that take it, in words.
        applies_to: &'static str,
    },
    /// A setting lies outside its documented range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_write_their_bounds_and_unit() {
        let cases = [
            (Range::closed(1e-8, 1e-2).unit("s"), "[1e-8, 0.01] s"),
            (Range::open_low(0.0, 1e4), "(0, 1e4]"),
            (Range::open_high(0.0, 1.0), "[0, 1)"),
            (Range::open(-0.5, 2.5).unit("rad"), "(-0.5, 2.5) rad"),
            (Range::at_least(1.0), ">= 1"),
            (Range::above(0.0).unit("m"), "> 0 m"),
            (Range::from_bounds(1.0, 1000.0, true), "(1, 1000]"),
            (Range::from_bounds(-360.0, 360.0, false), "[-360, 360]"),
        ];
        for (range, text) in cases {
            assert_eq!(range.to_string(), text);
        }
    }

    #[test]
    fn ranges_hold_their_bounds_as_written_and_never_a_non_finite_value() {
        let closed = Range::closed(0.0, 1.0);
        assert!(closed.contains(0.0) && closed.contains(1.0) && closed.contains(0.5));
        assert!(!closed.contains(-1e-300) && !closed.contains(1.0 + 1e-15));
        let open = Range::open(0.0, 1.0);
        assert!(!open.contains(0.0) && !open.contains(1.0) && open.contains(0.5));
        assert!(!Range::open_low(0.0, 1.0).contains(0.0));
        assert!(Range::open_low(0.0, 1.0).contains(1.0));
        assert!(Range::open_high(0.0, 1.0).contains(0.0));
        assert!(!Range::open_high(0.0, 1.0).contains(1.0));
        assert!(Range::at_least(1.0).contains(1.0) && Range::at_least(1.0).contains(1e300));
        assert!(!Range::above(0.0).contains(0.0) && Range::above(0.0).contains(1e-300));
        for range in [closed, open, Range::at_least(0.0), Range::above(-1.0)] {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(!range.contains(bad), "{range} holds {bad}");
                assert!(check_range("x", bad, range).is_err());
            }
        }
    }

    #[test]
    fn the_message_names_the_setting_the_value_and_the_range_checked() {
        let e = check_range("dt", -1.0, Range::closed(1e-8, 1e-2).unit("s")).unwrap_err();
        assert_eq!(
            e,
            OutOfRange {
                name: "dt",
                value: -1.0,
                expected: Expected::Within(Range::closed(1e-8, 1e-2).unit("s")),
            }
        );
        assert_eq!(
            e.to_string(),
            "`dt` = -1 is out of range: expected [1e-8, 0.01] s"
        );
        let e = OutOfRange::condition("plant_dt", 3e-5, "a divisor of the IK period");
        assert_eq!(
            e.to_string(),
            "`plant_dt` = 3e-5 is out of range: expected a divisor of the IK period"
        );
        assert!(check_range("dt", 1e-5, Range::closed(1e-8, 1e-2)).is_ok());
    }

    /// Every module's error wraps the one error and says exactly its message.
    #[test]
    fn every_error_enum_says_the_same_message() {
        use crate::actuation::ActuatorError;
        use crate::control::ControlError;
        use crate::sim::SimError;
        let e = OutOfRange::new("lever", 2.0, Range::open_low(0.0, 1.0).unit("m"));
        let text = e.to_string();
        assert_eq!(text, "`lever` = 2 is out of range: expected (0, 1] m");
        assert_eq!(InputError::from(e).to_string(), text);
        assert_eq!(ActuatorError::from(e).to_string(), text);
        assert_eq!(ControlError::from(e).to_string(), text);
        assert_eq!(SimError::from(e).to_string(), text);
    }

    /// The kept thin wrapper checks the same range and keeps only the unit of the old text.
    #[test]
    fn the_module_wrappers_check_the_one_range() {
        let e = crate::sim::check("ik_dx_max", 0.0, 0.0, 1.0, true, "(0, 1] m").unwrap_err();
        assert_eq!(
            e.to_string(),
            "`ik_dx_max` = 0 is out of range: expected (0, 1] m"
        );
        assert!(crate::sim::check("ik_dx_max", 1.0, 0.0, 1.0, true, "(0, 1] m").is_ok());
    }
}
