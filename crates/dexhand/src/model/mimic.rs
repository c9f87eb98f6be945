//! The mimic couplings compiled into independent coordinates (docs/DESIGN.md section 11).
//!
//! Every [`Coupling::Mimic`] `q[f] = m q[l] + c` makes `f` a follower. Chains (`f` follows
//! `g`, which follows `l`) are composed, so each follower refers to one independent joint:
//! `q[f] = m_f q[l] + c_f`. The followers' limits are carried back onto their leader: the
//! leader's coupled range is its own range intersected with `{x : lower_f <= m_f x + c_f <=
//! upper_f}` of every follower, and a follower's coupled range is its leader's mapped forward.
//! A configuration whose independent joints lie in their coupled ranges and whose followers
//! are derived then keeps every limit and every mimic relation.

use super::hand_model::Coupling;
use crate::error::ModelError;

/// How a follower depends on its independent joint: `q = multiplier * q[leader] + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Follow {
    /// The independent joint (never itself a follower).
    pub leader: usize,
    /// Composed ratio along the chain of mimics.
    pub multiplier: f64,
    /// Composed offset, in the follower's unit.
    pub offset: f64,
}

impl Follow {
    /// The follower's value for the leader's value `q_leader`.
    #[inline]
    pub fn value(&self, q_leader: f64) -> f64 {
        self.multiplier * q_leader + self.offset
    }
}

/// The compiled mimic structure of a model (immutable, built by `HandBuilder::build`).
#[derive(Debug, Clone, Default)]
pub(crate) struct MimicMap {
    /// `(n)`: how each joint follows its independent joint, `None` for independent joints.
    pub(crate) follow: Vec<Option<Follow>>,
    /// The independent joints, ascending.
    pub(crate) independent: Vec<usize>,
    /// The followers, in joint order: `(follower, composed multiplier)`, grouped by leader
    /// through `follower_ranges`.
    pub(crate) followers: Vec<(usize, f64)>,
    /// `(n)`: `(start, len)` into `followers` (empty for followers and uncoupled joints).
    pub(crate) follower_ranges: Vec<(usize, usize)>,
    /// `(n)` rad or m: the coupled lower limit (`-inf` for an unbounded continuous joint).
    pub(crate) lower: Vec<f64>,
    /// `(n)` rad or m: the coupled upper limit (`+inf` for an unbounded continuous joint).
    pub(crate) upper: Vec<f64>,
}

/// Relative slack of an empty intersection that is only rounding (a follower whose mapped
/// range ends exactly on its leader's limit).
const RANGE_SLACK: f64 = 1e-12;

/// Compiles the mimic couplings of a model with joint `names`, file limits `lower`/`upper`
/// and `continuous` flags (a continuous joint is unbounded unless a follower bounds it).
///
/// # Errors
/// [`ModelError::InvalidCoupling`] for a joint that mimics two joints, a cycle of mimics
/// (naming its joints), a composed ratio that is not finite, or limits of a leader and its
/// followers that leave no common range (naming them).
pub(crate) fn compile(
    names: &[String],
    couplings: &[Coupling],
    lower: &[f64],
    upper: &[f64],
    continuous: &[bool],
) -> Result<MimicMap, ModelError> {
    let n = names.len();
    let mut direct: Vec<Option<Follow>> = vec![None; n];
    for c in couplings {
        if let Coupling::Mimic {
            follower,
            leader,
            multiplier,
            offset,
        } = *c
        {
            if let Some(first) = direct[follower] {
                return Err(ModelError::InvalidCoupling(format!(
                    "joint '{}' mimics two joints ('{}' and '{}')",
                    names[follower], names[first.leader], names[leader]
                )));
            }
            direct[follower] = Some(Follow {
                leader,
                multiplier,
                offset,
            });
        }
    }
    // compose chains: walk up to a resolved or independent joint, then unwind
    let mut follow: Vec<Option<Follow>> = vec![None; n];
    let mut done: Vec<bool> = direct.iter().map(Option::is_none).collect();
    let mut on_path = vec![false; n];
    let mut path = Vec::new();
    for j in 0..n {
        let mut k = j;
        while !done[k] {
            if on_path[k] {
                let start = path.iter().position(|&p| p == k).unwrap_or(0);
                let cycle: Vec<&str> = path[start..]
                    .iter()
                    .chain(std::iter::once(&k))
                    .map(|&p: &usize| names[p].as_str())
                    .collect();
                return Err(ModelError::InvalidCoupling(format!(
                    "the mimic relations form a cycle ({})",
                    cycle.join(" -> ")
                )));
            }
            on_path[k] = true;
            path.push(k);
            k = direct[k].map_or(k, |d| d.leader);
        }
        while let Some(p) = path.pop() {
            on_path[p] = false;
            let d = direct[p].expect("only followers are on a path");
            let composed = match follow[d.leader] {
                None => d,
                Some(up) => Follow {
                    leader: up.leader,
                    multiplier: d.multiplier * up.multiplier,
                    offset: d.multiplier * up.offset + d.offset,
                },
            };
            if !(composed.multiplier.is_finite() && composed.offset.is_finite()) {
                return Err(ModelError::InvalidCoupling(format!(
                    "the chain of mimics of joint '{}' has a ratio or offset that is not finite",
                    names[p]
                )));
            }
            follow[p] = Some(composed);
            done[p] = true;
        }
    }
    // followers grouped by leader (counting sort, linear)
    let mut counts = vec![0usize; n];
    for f in follow.iter().flatten() {
        counts[f.leader] += 1;
    }
    let mut follower_ranges = Vec::with_capacity(n);
    let mut start = 0;
    for &c in &counts {
        follower_ranges.push((start, 0));
        start += c;
    }
    let mut followers = vec![(0usize, 0.0f64); start];
    for (j, f) in follow.iter().enumerate() {
        if let Some(f) = f {
            let (s, l) = &mut follower_ranges[f.leader];
            followers[*s + *l] = (j, f.multiplier);
            *l += 1;
        }
    }
    // coupled ranges: each leader's own range cut by its followers' ranges mapped back
    let own = |j: usize| {
        if continuous[j] {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (lower[j], upper[j])
        }
    };
    let mut lo = vec![0.0; n];
    let mut hi = vec![0.0; n];
    let independent: Vec<usize> = (0..n).filter(|&j| follow[j].is_none()).collect();
    for &l in &independent {
        let (mut a, mut b) = own(l);
        let (s, len) = follower_ranges[l];
        for &(f, _) in &followers[s..s + len] {
            let rel = follow[f].expect("a follower");
            let (fl, fu) = own(f);
            if rel.multiplier == 0.0 {
                if !(fl <= rel.offset && rel.offset <= fu) {
                    return Err(no_common_range(names, l, f));
                }
                continue;
            }
            let (x, y) = (
                (fl - rel.offset) / rel.multiplier,
                (fu - rel.offset) / rel.multiplier,
            );
            let (x, y) = if x <= y { (x, y) } else { (y, x) };
            a = a.max(x);
            b = b.min(y);
        }
        if a > b {
            if a - b > RANGE_SLACK * (1.0 + a.abs().max(b.abs())) {
                let f = followers[s].0;
                return Err(no_common_range(names, l, f));
            }
            let mid = 0.5 * (a + b);
            (a, b) = (mid, mid);
        }
        lo[l] = a;
        hi[l] = b;
    }
    for j in 0..n {
        if let Some(rel) = follow[j] {
            let (a, b) = if rel.multiplier == 0.0 {
                (rel.offset, rel.offset)
            } else {
                let (x, y) = (rel.value(lo[rel.leader]), rel.value(hi[rel.leader]));
                if x <= y {
                    (x, y)
                } else {
                    (y, x)
                }
            };
            // rounding of the mapping never leaves the follower's own range
            let (fl, fu) = own(j);
            lo[j] = a.clamp(fl, fu);
            hi[j] = b.clamp(fl, fu);
        }
    }
    Ok(MimicMap {
        follow,
        independent,
        followers,
        follower_ranges,
        lower: lo,
        upper: hi,
    })
}

fn no_common_range(names: &[String], leader: usize, follower: usize) -> ModelError {
    ModelError::InvalidCoupling(format!(
        "the limits of joint '{}' and of its mimicking joint '{}' leave no common range",
        names[leader], names[follower]
    ))
}
