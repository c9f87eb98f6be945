//! Error enums at the library's boundaries.
//!
//! Two channels (STYLE.md practice 9): invalid *input* is one of these typed errors, carrying the
//! offending file, name or value; numerical *outcomes* (an IK that stalls, say) are reported in
//! the result structs of the algorithms, never as an error.

use std::path::PathBuf;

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
        /// Name of the entry (joint name, tip name, "q[3]").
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
    #[error("{name} = {value} is out of range: {range}")]
    OutOfRange {
        /// Setting name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// The allowed range, in words.
        range: &'static str,
    },
}
