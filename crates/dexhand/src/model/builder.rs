//! The one builder every model source goes through; `build()` checks and compiles the tree.

use super::hand_model::{Coupling, HandModel, JointKind};
use crate::error::ModelError;
use nalgebra::{IsometryMatrix3, Matrix3, Unit, Vector3};
use std::collections::{HashMap, HashSet};

/// Most moving joints of a model. Every part of the build is linear in the joint count; the
/// cap bounds the work of a hostile file and keeps FK bounded (see [`MAX_LENGTH`]).
pub const MAX_JOINTS: usize = 100_000;

/// Most fingertips of a model.
pub const MAX_TIPS: usize = 10_000;

/// Most fingertip x joint pairs: the stacked Jacobian of `HandData` has `3 * n_tips * n`
/// entries per block and the support lists up to `n_tips * n`, so this product (not the joint
/// count) is what can grow quadratically.
pub const MAX_TIP_JOINT_PAIRS: usize = 4_000_000;

/// Largest magnitude of a coordinate of a placement's translation (joint, tip, base), in m.
pub const MAX_LENGTH: f64 = 1e3;

/// Largest magnitude of a joint limit (rad or m) and of a mimic multiplier or offset.
pub const MAX_COORDINATE: f64 = 1e3;

/// Velocity limit of a revolute joint whose source gives none, rad/s: the rating of most
/// Shadow Hand joints in the official URDF (docs/DESIGN.md section 10).
pub const DEFAULT_REVOLUTE_VELOCITY: f64 = 2.0;

/// Velocity limit of a prismatic joint whose source gives none, m/s (docs/DESIGN.md section 10).
pub const DEFAULT_PRISMATIC_VELOCITY: f64 = 0.1;

/// Largest velocity limit a source may give (rad/s or m/s).
pub const MAX_VELOCITY: f64 = 1e4;

/// Largest worst-case distance of a fingertip from the world origin, in m: the bound of an IK
/// target's coordinates (`ik::Targets::MAX_COORDINATE`), so every tip position of an accepted
/// model is a valid target. The worst case sums, along the tip's chain, the lengths of the
/// base, joint and tip translations and the largest travel of each prismatic joint.
pub const MAX_REACH: f64 = 1e3;

/// Tolerance of the orthonormality of a placement's rotation, `max |R^T R - I|`.
const ROTATION_TOLERANCE: f64 = 1e-6;

/// One joint as a model source describes it.
#[derive(Debug, Clone)]
pub struct JointSpec {
    /// Unique joint name.
    pub name: String,
    /// Parent joint name (`None`: attached to the base). Must be added before this joint.
    pub parent: Option<String>,
    /// Joint frame at `q = 0` in the parent's moving frame (or the base frame).
    pub placement: IsometryMatrix3<f64>,
    /// `true` for a revolute joint, `false` for a prismatic one.
    pub revolute: bool,
    /// Axis in the joint frame (normalised by `build`; must not be zero).
    pub axis: Vector3<f64>,
    /// Lower limit (rad or m).
    pub lower: f64,
    /// Upper limit (rad or m).
    pub upper: f64,
}

/// One fingertip frame.
#[derive(Debug, Clone)]
pub struct TipSpec {
    /// Unique tip name.
    pub name: String,
    /// The joint that carries it (`None`: the base).
    pub parent: Option<String>,
    /// Tip frame in the parent joint's moving frame.
    pub offset: IsometryMatrix3<f64>,
}

#[derive(Debug, Clone)]
enum CouplingSpec {
    Underactuated {
        distal: String,
        middle: String,
    },
    Mimic {
        follower: String,
        leader: String,
        multiplier: f64,
        offset: f64,
    },
}

/// Collects joints, tips and couplings by name; [`HandBuilder::build`] validates them and
/// returns the immutable [`HandModel`].
#[must_use]
#[derive(Debug, Clone, Default)]
pub struct HandBuilder {
    name: String,
    base: IsometryMatrix3<f64>,
    joints: Vec<JointSpec>,
    tips: Vec<TipSpec>,
    couplings: Vec<CouplingSpec>,
    continuous: Vec<String>,
    /// `(joint name, velocity limit)` as the source gives them.
    velocities: Vec<(String, f64)>,
}

impl HandBuilder {
    /// A builder for a model called `name`, with its base at the world origin.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            base: IsometryMatrix3::identity(),
            ..Self::default()
        }
    }

    /// Places the tree's root frame in the world frame.
    pub fn base(mut self, base: IsometryMatrix3<f64>) -> Self {
        self.base = base;
        self
    }

    /// Adds a joint (its parent must already be added).
    pub fn joint(mut self, spec: JointSpec) -> Self {
        self.joints.push(spec);
        self
    }

    /// Adds a fingertip.
    pub fn tip(mut self, spec: TipSpec) -> Self {
        self.tips.push(spec);
        self
    }

    /// Declares the Shadow-style pair `q[distal] <= q[middle]` driven by one motor.
    pub fn underactuated(mut self, distal: &str, middle: &str) -> Self {
        self.couplings.push(CouplingSpec::Underactuated {
            distal: distal.into(),
            middle: middle.into(),
        });
        self
    }

    /// Gives a joint's velocity limit (rad/s or m/s); joints without one get
    /// [`DEFAULT_REVOLUTE_VELOCITY`] or [`DEFAULT_PRISMATIC_VELOCITY`].
    pub fn velocity_limit(mut self, joint: &str, limit: f64) -> Self {
        self.velocities.push((joint.into(), limit));
        self
    }

    /// Declares `q[follower] = multiplier * q[leader] + offset`.
    pub fn mimic(mut self, follower: &str, leader: &str, multiplier: f64, offset: f64) -> Self {
        self.couplings.push(CouplingSpec::Mimic {
            follower: follower.into(),
            leader: leader.into(),
            multiplier,
            offset,
        });
        self
    }

    /// Declares revolute joint `joint` continuous: unbounded, its `lower`/`upper` being the
    /// one turn seeds and samples are drawn from (see [`HandModel::is_continuous`]).
    pub fn continuous(mut self, joint: &str) -> Self {
        self.continuous.push(joint.into());
        self
    }

    /// Names of the joints added so far.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// Looks up a joint added so far (a linear search: loaders keep their own index).
    pub fn find_joint(&self, name: &str) -> Option<&JointSpec> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Checks everything and compiles the flat-array tree.
    ///
    /// # Errors
    /// [`ModelError`] for an empty model, duplicate or unknown names, a parent that does not
    /// precede its child, a zero or non-finite axis, placements that are not finite rigid
    /// motions or that translate by more than [`MAX_LENGTH`], invalid limits or limits beyond
    /// [`MAX_COORDINATE`], an invalid coupling (the mimic checks of the `mimic` module), or a
    /// model beyond [`MAX_JOINTS`], [`MAX_TIPS`] or [`MAX_TIP_JOINT_PAIRS`]. The work is
    /// linear in the number of joints and tips.
    pub fn build(self) -> Result<HandModel, ModelError> {
        if self.joints.is_empty() {
            return Err(ModelError::Empty("joint"));
        }
        if self.tips.is_empty() {
            return Err(ModelError::Empty("fingertip"));
        }
        let n = self.joints.len();
        let too_large = |what, value: usize, limit: usize| ModelError::ModelTooLarge {
            what,
            value: value as u64,
            limit: limit as u64,
        };
        if n > MAX_JOINTS {
            return Err(too_large("joint count", n, MAX_JOINTS));
        }
        if self.tips.len() > MAX_TIPS {
            return Err(too_large("fingertip count", self.tips.len(), MAX_TIPS));
        }
        if n * self.tips.len() > MAX_TIP_JOINT_PAIRS {
            return Err(too_large(
                "fingertip x joint count",
                n * self.tips.len(),
                MAX_TIP_JOINT_PAIRS,
            ));
        }
        check_placement(&self.base, || "base placement".into())?;
        let mut index: HashMap<&str, usize> = HashMap::with_capacity(n);
        let mut parents = Vec::with_capacity(n);
        let mut kinds = Vec::with_capacity(n);
        let mut placements = Vec::with_capacity(n);
        let mut lower = Vec::with_capacity(n);
        let mut upper = Vec::with_capacity(n);
        for (i, j) in self.joints.iter().enumerate() {
            if index.insert(j.name.as_str(), i).is_some() {
                return Err(ModelError::DuplicateName {
                    what: "joint",
                    name: j.name.clone(),
                });
            }
            let parent = match &j.parent {
                None => None,
                Some(p) => match index.get(p.as_str()) {
                    Some(&pi) if pi < i => Some(pi),
                    _ => {
                        return Err(ModelError::UnknownName {
                            what: "parent joint (it must be added before its children)",
                            name: p.clone(),
                        })
                    }
                },
            };
            let norm = j.axis.norm();
            if !norm.is_finite() || norm < 1e-12 {
                return Err(ModelError::InvalidValue {
                    context: format!("joint '{}' axis norm", j.name),
                    value: norm,
                });
            }
            let axis = Unit::new_normalize(j.axis);
            check_placement(&j.placement, || format!("joint '{}' placement", j.name))?;
            if !(j.lower.is_finite() && j.upper.is_finite() && j.lower <= j.upper) {
                return Err(ModelError::InvalidLimits {
                    joint: j.name.clone(),
                    lower: j.lower,
                    upper: j.upper,
                });
            }
            for (value, which) in [(j.lower, "lower"), (j.upper, "upper")] {
                check_bound(value, MAX_COORDINATE, || {
                    format!("joint '{}' {which} limit", j.name)
                })?;
            }
            parents.push(parent);
            kinds.push(if j.revolute {
                JointKind::Revolute { axis }
            } else {
                JointKind::Prismatic { axis }
            });
            placements.push(j.placement);
            lower.push(j.lower);
            upper.push(j.upper);
        }

        let (velocity, velocity_given) = velocity_limits(&kinds, &index, &self.velocities)?;
        let (subtree_start, subtree_end) = preorder_ranges(&parents);
        // worst-case distance of each joint's moving frame from the world origin (parents first)
        let mut reach = Vec::with_capacity(n);
        for (i, j) in self.joints.iter().enumerate() {
            let from = parents[i].map_or(self.base.translation.vector.norm(), |p| reach[p]);
            let travel = if j.revolute {
                0.0
            } else {
                j.lower.abs().max(j.upper.abs())
            };
            reach.push(from + j.placement.translation.vector.norm() + travel);
        }

        let mut tip_names = Vec::with_capacity(self.tips.len());
        let mut seen_tips = HashSet::with_capacity(self.tips.len());
        let mut tip_parents = Vec::with_capacity(self.tips.len());
        let mut tip_offsets = Vec::with_capacity(self.tips.len());
        let mut support = Vec::new();
        let mut support_ranges = Vec::with_capacity(self.tips.len());
        for tip in &self.tips {
            if !seen_tips.insert(tip.name.as_str()) {
                return Err(ModelError::DuplicateName {
                    what: "tip",
                    name: tip.name.clone(),
                });
            }
            let parent = match &tip.parent {
                None => None,
                Some(p) => Some(
                    *index
                        .get(p.as_str())
                        .ok_or_else(|| ModelError::UnknownName {
                            what: "tip parent joint",
                            name: p.clone(),
                        })?,
                ),
            };
            check_placement(&tip.offset, || format!("tip '{}' offset", tip.name))?;
            let from = parent.map_or(self.base.translation.vector.norm(), |p| reach[p]);
            check_bound(
                from + tip.offset.translation.vector.norm(),
                MAX_REACH,
                || format!("tip '{}' worst-case distance from the origin (m)", tip.name),
            )?;
            // the path to the root, ascending (parents precede children)
            let start = support.len();
            let mut a = parent;
            while let Some(k) = a {
                support.push(k);
                a = parents[k];
            }
            support[start..].reverse();
            support_ranges.push((start, support.len() - start));
            tip_names.push(tip.name.clone());
            tip_parents.push(parent);
            tip_offsets.push(tip.offset);
        }

        let lookup = |name: &str| -> Result<usize, ModelError> {
            index
                .get(name)
                .copied()
                .ok_or_else(|| ModelError::UnknownName {
                    what: "coupled joint",
                    name: name.to_string(),
                })
        };
        let mut couplings = Vec::with_capacity(self.couplings.len());
        for c in &self.couplings {
            let coupling = match c {
                CouplingSpec::Underactuated { distal, middle } => Coupling::Underactuated {
                    distal: lookup(distal)?,
                    middle: lookup(middle)?,
                },
                CouplingSpec::Mimic {
                    follower,
                    leader,
                    multiplier,
                    offset,
                } => {
                    if !(multiplier.is_finite() && offset.is_finite()) {
                        return Err(ModelError::InvalidCoupling(format!(
                            "mimic of '{follower}' has non-finite multiplier/offset"
                        )));
                    }
                    check_bound(*multiplier, MAX_COORDINATE, || {
                        format!("mimic of '{follower}' multiplier")
                    })?;
                    check_bound(*offset, MAX_COORDINATE, || {
                        format!("mimic of '{follower}' offset")
                    })?;
                    Coupling::Mimic {
                        follower: lookup(follower)?,
                        leader: lookup(leader)?,
                        multiplier: *multiplier,
                        offset: *offset,
                    }
                }
            };
            let (a, b) = match coupling {
                Coupling::Underactuated { distal, middle } => (distal, middle),
                Coupling::Mimic {
                    follower, leader, ..
                } => (follower, leader),
            };
            if a == b {
                return Err(ModelError::InvalidCoupling(format!(
                    "joint '{}' is coupled to itself",
                    self.joints[a].name
                )));
            }
            couplings.push(coupling);
        }

        let mut continuous = vec![false; n];
        for name in &self.continuous {
            let j = lookup(name)?;
            if !kinds[j].is_revolute() {
                return Err(ModelError::InvalidValue {
                    context: format!("joint '{name}' is declared continuous but prismatic"),
                    value: 0.0,
                });
            }
            continuous[j] = true;
        }
        let joint_names: Vec<String> = self.joints.into_iter().map(|j| j.name).collect();
        let mimic = super::mimic::compile(&joint_names, &couplings, &lower, &upper, &continuous)?;
        Ok(HandModel {
            name: self.name,
            base: self.base,
            joint_names,
            parents,
            placements,
            kinds,
            lower,
            upper,
            velocity,
            velocity_given,
            tip_names,
            tip_parents,
            tip_offsets,
            support,
            support_ranges,
            subtree_start,
            subtree_end,
            couplings,
            continuous,
            mimic,
        })
    }
}

/// Numbers the joints in depth-first preorder (children in index order) and returns, per
/// joint, its preorder number and one past the last number of its subtree: `a` is `j` or an
/// ancestor of `j` exactly when `start[a] <= start[j] < end[a]`. Linear, no recursion.
fn preorder_ranges(parents: &[Option<usize>]) -> (Vec<usize>, Vec<usize>) {
    let n = parents.len();
    let mut size = vec![1usize; n];
    for i in (0..n).rev() {
        if let Some(p) = parents[i] {
            size[p] += size[i];
        }
    }
    // next free number inside each subtree, after the subtrees of the children seen so far
    let mut next = vec![0usize; n];
    let mut next_root = 0usize;
    let mut start = vec![0usize; n];
    let mut end = vec![0usize; n];
    for i in 0..n {
        let slot = match parents[i] {
            None => &mut next_root,
            Some(p) => &mut next[p],
        };
        start[i] = *slot;
        *slot += size[i];
        next[i] = start[i] + 1;
        end[i] = start[i] + size[i];
    }
    (start, end)
}

/// A placement is a finite rigid motion (orthonormal rotation, within
/// [`ROTATION_TOLERANCE`]) that translates by at most [`MAX_LENGTH`] per coordinate.
fn check_placement(
    iso: &IsometryMatrix3<f64>,
    context: impl Fn() -> String,
) -> Result<(), ModelError> {
    let r = iso.rotation.matrix();
    let t = &iso.translation.vector;
    if let Some(&value) = r.iter().chain(t.iter()).find(|v| !v.is_finite()) {
        return Err(ModelError::InvalidValue {
            context: context(),
            value,
        });
    }
    // a rotation's entries lie in [-1, 1]; checked first so that R^T R stays finite
    if let Some(&value) = r.iter().find(|v| v.abs() > 1.0 + ROTATION_TOLERANCE) {
        return Err(ModelError::InvalidValue {
            context: format!("{} rotation: not a rotation (an entry beyond 1)", context()),
            value,
        });
    }
    let orthogonality = (r.transpose() * r - Matrix3::identity()).abs().max();
    if !(orthogonality <= ROTATION_TOLERANCE) || r.determinant() < 0.0 {
        return Err(ModelError::InvalidValue {
            context: format!("{} rotation: not a rotation (max |R^T R - I|)", context()),
            value: orthogonality,
        });
    }
    for &value in t.iter() {
        check_bound(value, MAX_LENGTH, || {
            format!("{} translation (m)", context())
        })?;
    }
    Ok(())
}

/// `|value| <= bound`, else [`ModelError::ValueOutOfBounds`].
pub(crate) fn check_bound(
    value: f64,
    bound: f64,
    context: impl FnOnce() -> String,
) -> Result<(), ModelError> {
    if value.abs() <= bound {
        Ok(())
    } else {
        Err(ModelError::ValueOutOfBounds {
            context: context(),
            value,
            bound,
        })
    }
}

/// `(n)` velocity limits and whether the source gave each: the given ones (checked, by joint
/// name), else the default of the joint's kind.
fn velocity_limits(
    kinds: &[JointKind],
    index: &HashMap<&str, usize>,
    given: &[(String, f64)],
) -> Result<(Vec<f64>, Vec<bool>), ModelError> {
    let mut velocity: Vec<f64> = kinds
        .iter()
        .map(|k| match k {
            JointKind::Revolute { .. } => DEFAULT_REVOLUTE_VELOCITY,
            JointKind::Prismatic { .. } => DEFAULT_PRISMATIC_VELOCITY,
        })
        .collect();
    let mut from_source = vec![false; kinds.len()];
    for (name, limit) in given {
        let j = *index
            .get(name.as_str())
            .ok_or_else(|| ModelError::UnknownName {
                what: "velocity-limited joint",
                name: name.clone(),
            })?;
        if !(limit.is_finite() && *limit > 0.0 && *limit <= MAX_VELOCITY) {
            return Err(ModelError::InvalidValue {
                context: format!("joint '{name}' velocity limit (must be in (0, {MAX_VELOCITY}])"),
                value: *limit,
            });
        }
        velocity[j] = *limit;
        from_source[j] = true;
    }
    Ok((velocity, from_source))
}
