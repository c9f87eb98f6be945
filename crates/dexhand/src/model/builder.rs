//! The one builder every model source goes through; `build()` checks and compiles the tree.

use super::hand_model::{Coupling, HandModel, JointKind};
use crate::error::ModelError;
use nalgebra::{IsometryMatrix3, Unit, Vector3};
use std::collections::HashMap;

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

    /// Names of the joints added so far.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// Looks up a joint added so far.
    pub fn find_joint(&self, name: &str) -> Option<&JointSpec> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Checks everything and compiles the flat-array tree.
    ///
    /// # Errors
    /// [`ModelError`] for an empty model, duplicate or unknown names, a parent that does not
    /// precede its child, a zero or non-finite axis, non-finite placements, invalid limits, or
    /// an invalid coupling.
    pub fn build(self) -> Result<HandModel, ModelError> {
        if self.joints.is_empty() {
            return Err(ModelError::Empty("joint"));
        }
        if self.tips.is_empty() {
            return Err(ModelError::Empty("fingertip"));
        }
        check_isometry(&self.base, "base placement")?;
        let n = self.joints.len();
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
            check_isometry(&j.placement, &format!("joint '{}' placement", j.name))?;
            if !(j.lower.is_finite() && j.upper.is_finite() && j.lower <= j.upper) {
                return Err(ModelError::InvalidLimits {
                    joint: j.name.clone(),
                    lower: j.lower,
                    upper: j.upper,
                });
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

        // ancestor relation, from the parent array (parents precede children)
        let mut ancestor_mask = vec![false; n * n];
        for j in 0..n {
            let mut a = Some(j);
            while let Some(k) = a {
                ancestor_mask[k * n + j] = true;
                a = parents[k];
            }
        }

        let mut tip_names = Vec::with_capacity(self.tips.len());
        let mut tip_parents = Vec::with_capacity(self.tips.len());
        let mut tip_offsets = Vec::with_capacity(self.tips.len());
        let mut support = Vec::new();
        let mut support_ranges = Vec::with_capacity(self.tips.len());
        let mut support_mask = vec![false; self.tips.len() * n];
        for (t, tip) in self.tips.iter().enumerate() {
            if tip_names.contains(&tip.name) {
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
            check_isometry(&tip.offset, &format!("tip '{}' offset", tip.name))?;
            let start = support.len();
            if let Some(p) = parent {
                for j in 0..n {
                    if ancestor_mask[j * n + p] {
                        support.push(j);
                        support_mask[t * n + j] = true;
                    }
                }
            }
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

        Ok(HandModel {
            name: self.name,
            base: self.base,
            joint_names: self.joints.into_iter().map(|j| j.name).collect(),
            parents,
            placements,
            kinds,
            lower,
            upper,
            tip_names,
            tip_parents,
            tip_offsets,
            support,
            support_ranges,
            support_mask,
            ancestor_mask,
            couplings,
        })
    }
}

fn check_isometry(iso: &IsometryMatrix3<f64>, context: &str) -> Result<(), ModelError> {
    let bad = iso
        .rotation
        .matrix()
        .iter()
        .chain(iso.translation.vector.iter())
        .find(|v| !v.is_finite());
    match bad {
        Some(&value) => Err(ModelError::InvalidValue {
            context: context.to_string(),
            value,
        }),
        None => Ok(()),
    }
}
