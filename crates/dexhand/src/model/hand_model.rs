//! The immutable, checked kinematic tree.

use super::mimic::{Follow, MimicMap};
use crate::error::InputError;
use nalgebra::{IsometryMatrix3, Unit, Vector3};

/// The motion of one joint about or along its axis, expressed in the joint's own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// Rotation by `q` rad about `axis` (right-hand rule).
    Revolute {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
    /// Translation by `q` m along `axis`.
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Unit<Vector3<f64>>,
    },
}

impl JointKind {
    /// The unit axis in the joint frame.
    pub fn axis(&self) -> &Unit<Vector3<f64>> {
        match self {
            JointKind::Revolute { axis } | JointKind::Prismatic { axis } => axis,
        }
    }

    /// True for a revolute joint.
    pub fn is_revolute(&self) -> bool {
        matches!(self, JointKind::Revolute { .. })
    }
}

/// A relation between joint coordinates that the mechanism imposes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coupling {
    /// The Shadow Hand's distal pair: `q[distal] <= q[middle]`, both driven by one motor
    /// through `J0 = q[distal] + q[middle]` (docs/DESIGN.md section 1). The IK treats the pair as
    /// independent unless asked to honour the inequality.
    Underactuated {
        /// Index of J1 (the distal joint).
        distal: usize,
        /// Index of J2 (the middle joint) it is tied to.
        middle: usize,
    },
    /// `q[follower] = multiplier * q[leader] + offset` (a URDF `<mimic>` tag, an MJCF
    /// `<equality><joint>`): an equality the model keeps everywhere. The follower is no
    /// coordinate of its own; see [`HandModel::follow`].
    Mimic {
        /// Index of the mimicking joint.
        follower: usize,
        /// Index of the joint it follows.
        leader: usize,
        /// Ratio.
        multiplier: f64,
        /// Offset, in the follower's unit.
        offset: f64,
    },
}

/// An immutable, checked hand model: a tree of one-coordinate joints with fingertip frames.
///
/// Built only through [`crate::model::HandBuilder::build`], which guarantees: at least one joint
/// and one tip; `parent(i) < i`; unit axes; placements that are rigid motions translating by at
/// most [`crate::model::builder::MAX_LENGTH`]; finite `lower <= upper` within
/// [`crate::model::builder::MAX_COORDINATE`]; unique names; couplings between distinct,
/// existing joints; mimics without cycles, each joint following at most one, every leader
/// with a non-empty coupled range; storage linear in the joints and tips.
#[derive(Debug, Clone)]
pub struct HandModel {
    pub(crate) name: String,
    /// Placement of the tree's root frame in the model's world frame.
    pub(crate) base: IsometryMatrix3<f64>,
    pub(crate) joint_names: Vec<String>,
    /// `(n)`: parent joint index, `None` for joints attached to the base.
    pub(crate) parents: Vec<Option<usize>>,
    /// `(n)`: joint frame at `q = 0` in the parent joint's moving frame (or the base frame).
    pub(crate) placements: Vec<IsometryMatrix3<f64>>,
    /// `(n)`: motion type and axis.
    pub(crate) kinds: Vec<JointKind>,
    /// `(n)`: lower limit (rad or m).
    pub(crate) lower: Vec<f64>,
    /// `(n)`: upper limit (rad or m).
    pub(crate) upper: Vec<f64>,
    /// `(n)`: velocity limit (rad/s or m/s), > 0.
    pub(crate) velocity: Vec<f64>,
    /// `(n)`: whether the model's source gave the velocity limit (else a default).
    pub(crate) velocity_given: Vec<bool>,
    pub(crate) tip_names: Vec<String>,
    /// `(n_tips)`: the joint that carries the tip, `None` if attached to the base.
    pub(crate) tip_parents: Vec<Option<usize>>,
    /// `(n_tips)`: tip frame in its parent joint's moving frame.
    pub(crate) tip_offsets: Vec<IsometryMatrix3<f64>>,
    /// Flat list of the joints each tip depends on, ascending; `support_ranges[t]` indexes it.
    pub(crate) support: Vec<usize>,
    /// `(n_tips)`: `(start, len)` into `support`.
    pub(crate) support_ranges: Vec<(usize, usize)>,
    /// `(n)`: the joint's number in a depth-first preorder of the tree. Joint `a` is `j` or an
    /// ancestor of `j` exactly when `subtree_start[a] <= subtree_start[j] < subtree_end[a]`
    /// (linear storage, where an ancestor mask would be `n x n`).
    pub(crate) subtree_start: Vec<usize>,
    /// `(n)`: one past the last preorder number in the joint's subtree.
    pub(crate) subtree_end: Vec<usize>,
    pub(crate) couplings: Vec<Coupling>,
    /// `(n)`: the file declares the joint continuous (a revolute joint without limits).
    pub(crate) continuous: Vec<bool>,
    /// The mimic couplings compiled into independent coordinates and coupled ranges.
    pub(crate) mimic: MimicMap,
}

impl HandModel {
    /// Model name (e.g. `shadow-e3m5-right`).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of joint coordinates.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }
    /// Number of fingertips.
    pub fn n_tips(&self) -> usize {
        self.tip_names.len()
    }
    /// Placement of the root frame in the world frame.
    pub fn base(&self) -> &IsometryMatrix3<f64> {
        &self.base
    }
    /// Joint names, in coordinate order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }
    /// Fingertip names, in tip order.
    pub fn tip_names(&self) -> &[String] {
        &self.tip_names
    }
    /// Parent of joint `j` (`None`: attached to the base).
    pub fn parent(&self, j: usize) -> Option<usize> {
        self.parents[j]
    }
    /// Joint placements at `q = 0`, each in its parent's moving frame.
    pub fn placements(&self) -> &[IsometryMatrix3<f64>] {
        &self.placements
    }
    /// Joint kinds (motion and axis).
    pub fn kinds(&self) -> &[JointKind] {
        &self.kinds
    }
    /// Lower limits, `(n)`.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    /// Upper limits, `(n)`.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    /// Velocity limits, `(n)` rad/s or m/s: the source's, else
    /// [`crate::model::builder::DEFAULT_REVOLUTE_VELOCITY`] or
    /// [`crate::model::builder::DEFAULT_PRISMATIC_VELOCITY`].
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }
    /// Whether the model's source gave joint `j`'s velocity limit (`false`: the default).
    pub fn velocity_limit_given(&self, j: usize) -> bool {
        self.velocity_given[j]
    }
    /// The middle of each joint's range, `(lower + upper) / 2`.
    pub fn mid_range(&self) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| 0.5 * (l + u))
            .collect()
    }
    /// The joint that carries tip `t`.
    pub fn tip_parent(&self, t: usize) -> Option<usize> {
        self.tip_parents[t]
    }
    /// Tip `t`'s frame in its parent joint's moving frame.
    pub fn tip_offset(&self, t: usize) -> &IsometryMatrix3<f64> {
        &self.tip_offsets[t]
    }
    /// The joints tip `t` depends on (its path to the root), ascending.
    pub fn support(&self, t: usize) -> &[usize] {
        let (s, l) = self.support_ranges[t];
        &self.support[s..s + l]
    }
    /// Does tip `t` move with joint `j`?
    #[inline]
    pub fn tip_depends_on(&self, t: usize, j: usize) -> bool {
        match self.tip_parents[t] {
            Some(p) => self.is_ancestor_or_self(j, p),
            None => false,
        }
    }
    /// Is joint `a` equal to joint `j` or one of its ancestors?
    #[inline]
    pub fn is_ancestor_or_self(&self, a: usize, j: usize) -> bool {
        let sj = self.subtree_start[j];
        self.subtree_start[a] <= sj && sj < self.subtree_end[a]
    }
    /// The mechanism's couplings.
    pub fn couplings(&self) -> &[Coupling] {
        &self.couplings
    }

    /// Does the file declare joint `j` continuous (revolute, without limits)? Such a joint is
    /// unbounded unless a mimicking joint bounds it: its [`HandModel::lower`] and
    /// [`HandModel::upper`] are then one turn, `[-pi, pi]`, the range seeds and samples are
    /// drawn from, its coupled range is infinite and the IK wraps it instead of clamping it.
    pub fn is_continuous(&self, j: usize) -> bool {
        self.continuous[j]
    }

    /// How joint `j` follows an independent joint (`None`: `j` is independent). Chains of
    /// mimics are composed, so the leader is never a follower itself.
    pub fn follow(&self, j: usize) -> Option<Follow> {
        self.mimic.follow[j]
    }

    /// The independent joints (the IK's coordinates), ascending: every joint that follows no
    /// other.
    pub fn independent_joints(&self) -> &[usize] {
        &self.mimic.independent
    }

    /// The followers of independent joint `j` and their composed multipliers.
    pub fn followers(&self, j: usize) -> &[(usize, f64)] {
        let (s, l) = self.mimic.follower_ranges[j];
        &self.mimic.followers[s..s + l]
    }

    /// Does the model have mimic couplings?
    pub fn has_followers(&self) -> bool {
        !self.mimic.followers.is_empty()
    }

    /// Coupled lower limits, `(n)`: for an independent joint its own limit raised to where
    /// no follower leaves its range; for a follower its leader's coupled range mapped
    /// forward; `-inf` for an unbounded continuous joint (docs/DESIGN.md section 11).
    pub fn coupled_lower(&self) -> &[f64] {
        &self.mimic.lower
    }

    /// Coupled upper limits, `(n)`; see [`HandModel::coupled_lower`].
    pub fn coupled_upper(&self) -> &[f64] {
        &self.mimic.upper
    }

    /// Index of a joint by name: exact match first, then a unique match of the name after a
    /// prefix ending in `_` (so `FFJ3` finds `rh_FFJ3`). `None` for an unknown or ambiguous
    /// name; [`HandModel::find_joint`] tells which.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.find_joint(name).ok()
    }

    /// Index of a tip by name, with the same rule as [`HandModel::joint_index`].
    pub fn tip_index(&self, name: &str) -> Option<usize> {
        self.find_tip(name).ok()
    }

    /// Index of a joint by name, as [`HandModel::joint_index`].
    ///
    /// # Errors
    /// [`InputError::UnknownJoint`] (listing the joints), [`InputError::AmbiguousName`] for a
    /// short name that several joints end in (listing them, e.g. `rh_FFJ3, lh_FFJ3`).
    pub fn find_joint(&self, name: &str) -> Result<usize, InputError> {
        find_name(&self.joint_names, name, "joint").map_err(|e| {
            e.unwrap_or_else(|| InputError::UnknownJoint {
                name: name.to_string(),
                known: self.joint_names.join(", "),
            })
        })
    }

    /// Index of a tip by name, as [`HandModel::find_joint`].
    ///
    /// # Errors
    /// [`InputError::UnknownTip`], [`InputError::AmbiguousName`].
    pub fn find_tip(&self, name: &str) -> Result<usize, InputError> {
        find_name(&self.tip_names, name, "fingertip").map_err(|e| {
            e.unwrap_or_else(|| InputError::UnknownTip {
                name: name.to_string(),
                known: self.tip_names.join(", "),
            })
        })
    }
}

/// The exact name, else the one name ending in `_` + `name`; `Err(None)` when none matches,
/// `Err(Some(ambiguous))` when several do.
fn find_name(
    names: &[String],
    name: &str,
    what: &'static str,
) -> Result<usize, Option<InputError>> {
    if let Some(i) = names.iter().position(|n| n == name) {
        return Ok(i);
    }
    let matches = |n: &String| {
        n.strip_suffix(name)
            .is_some_and(|stripped| stripped.ends_with('_'))
    };
    let mut found = names.iter().enumerate().filter(|(_, n)| matches(n));
    match (found.next(), found.next()) {
        (Some((i, _)), None) => Ok(i),
        (None, _) => Err(None),
        (Some((_, a)), Some((_, b))) => {
            let mut candidates = vec![a.as_str(), b.as_str()];
            candidates.extend(found.map(|(_, n)| n.as_str()));
            Err(Some(InputError::AmbiguousName {
                what,
                name: name.to_string(),
                candidates: candidates.join(", "),
            }))
        }
    }
}
