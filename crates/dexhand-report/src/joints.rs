//! Joint trajectories: `q(t)` of every joint of a hand, one panel per group of joints (a
//! finger), each joint's limits drawn dashed in the joint's own colour, so that a joint at
//! or near its limit is seen at a glance. Readable for a 24-joint hand: at most 5 or 6 lines
//! per panel.
//!
//! Groups come from the joint names when every name is a finger prefix, `J` and a number
//! after an optional `PREFIX_` (the Shadow Hand's `FFJ3`, `rh_THJ5`); otherwise joints are
//! taken in order, [`CHUNK`] per panel (Allegro's and LEAP's 16 joints are 4 fingers of 4,
//! in order). [`JointTrajectories::figure`] takes explicit groups.

use crate::{Figure, LinePlot, ReportError, Series};
use std::path::{Path, PathBuf};

/// Joints per panel when the names give no finger.
pub const CHUNK: usize = 4;

/// One panel of the figure: a title and the joints drawn in it (indices into the names).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointGroup {
    /// Panel title.
    pub title: String,
    /// Joint indices, in drawing order.
    pub joints: Vec<usize>,
}

/// The finger prefix of a joint name: `FF` for `FFJ3` and `rh_FFJ3`.
fn finger_prefix(name: &str) -> Option<&str> {
    let short = name.rsplit('_').next().unwrap_or(name);
    let (prefix, number) = short.rsplit_once('J')?;
    let ok = !prefix.is_empty()
        && prefix.chars().all(|c| c.is_ascii_alphabetic())
        && !number.is_empty()
        && number.chars().all(|c| c.is_ascii_digit());
    ok.then_some(prefix)
}

/// What a finger prefix stands for (the Shadow Hand's names).
fn finger_title(prefix: &str) -> String {
    let long = match prefix.to_ascii_uppercase().as_str() {
        "FF" => "first finger",
        "MF" => "middle finger",
        "RF" => "ring finger",
        "LF" => "little finger",
        "TH" => "thumb",
        "WR" => "wrist",
        _ => return prefix.to_string(),
    };
    format!("{prefix} ({long})")
}

/// The panels for `names`: by finger prefix when every name has one (groups in order of
/// first appearance), else [`CHUNK`] consecutive joints per panel.
pub fn groups_by_name(names: &[String]) -> Vec<JointGroup> {
    let prefixes: Option<Vec<&str>> = names.iter().map(|n| finger_prefix(n)).collect();
    match prefixes {
        Some(prefixes) if !prefixes.is_empty() => {
            let mut groups: Vec<(String, JointGroup)> = Vec::new();
            for (j, p) in prefixes.iter().enumerate() {
                match groups.iter_mut().find(|(k, _)| k == p) {
                    Some((_, g)) => g.joints.push(j),
                    None => groups.push((
                        p.to_string(),
                        JointGroup {
                            title: finger_title(p),
                            joints: vec![j],
                        },
                    )),
                }
            }
            groups.into_iter().map(|(_, g)| g).collect()
        }
        _ => (0..names.len())
            .step_by(CHUNK)
            .map(|start| {
                let joints: Vec<usize> = (start..names.len().min(start + CHUNK)).collect();
                let title = match joints.as_slice() {
                    [one] => names[*one].clone(),
                    [first, .., last] => format!("{} .. {}", names[*first], names[*last]),
                    [] => String::new(),
                };
                JointGroup { title, joints }
            })
            .collect(),
    }
}

/// A hand's joint angles over time with the joints' names and limits: `q[frame][joint]`
/// against `times[frame]` (s; rad, a prismatic joint's m drawn as they are; a non-finite value
/// is a gap, e.g. a skipped frame), `names`, `lower` and `upper` by joint.
#[derive(Debug, Clone, Copy)]
pub struct JointTrajectories<'a> {
    /// `(frames)` s.
    pub times: &'a [f64],
    /// `(joints)` names.
    pub names: &'a [String],
    /// `(frames x joints)` rad.
    pub q: &'a [Vec<f64>],
    /// `(joints)` lower limits (non-finite: not drawn).
    pub lower: &'a [f64],
    /// `(joints)` upper limits (non-finite: not drawn).
    pub upper: &'a [f64],
}

impl JointTrajectories<'_> {
    /// Checks that the sizes agree and the groups name existing joints.
    fn check(&self, groups: &[JointGroup]) -> Result<(), ReportError> {
        let bad = |what: String| Err(ReportError::Table(what));
        let n = self.names.len();
        if self.q.len() != self.times.len() {
            return bad(format!(
                "{} rows of q for {} times",
                self.q.len(),
                self.times.len()
            ));
        }
        if let Some((i, row)) = self.q.iter().enumerate().find(|(_, r)| r.len() != n) {
            return bad(format!(
                "row {i} of q has {} values for {n} joints",
                row.len()
            ));
        }
        if self.lower.len() != n || self.upper.len() != n {
            return bad(format!(
                "{} lower and {} upper limits for {n} joints",
                self.lower.len(),
                self.upper.len()
            ));
        }
        if let Some(g) = groups.iter().find(|g| g.joints.iter().any(|&j| j >= n)) {
            return bad(format!(
                "group `{}` names a joint index beyond the {n} joints",
                g.title
            ));
        }
        Ok(())
    }

    /// The figure: per group a panel with one solid line per joint and its finite limits as
    /// dashed lines of the same colour (not in the legend); 900 px wide, 230 px per panel.
    ///
    /// # Errors
    /// [`ReportError::Table`] when the sizes disagree or a group names a joint that is not
    /// there.
    pub fn figure(&self, groups: &[JointGroup]) -> Result<Figure, ReportError> {
        self.check(groups)?;
        let span = match (self.times.first(), self.times.last()) {
            (Some(&a), Some(&b)) => vec![a, b],
            _ => Vec::new(),
        };
        let mut panels = Vec::with_capacity(groups.len());
        let mut colors = Vec::with_capacity(groups.len());
        for g in groups {
            let mut series: Vec<Series> = g
                .joints
                .iter()
                .map(|&j| {
                    let y = self.q.iter().map(|row| row[j]).collect();
                    Series::new(self.names[j].clone(), self.times.to_vec(), y)
                })
                .collect();
            let mut panel_colors: Vec<usize> = (0..g.joints.len()).collect();
            for (k, &j) in g.joints.iter().enumerate() {
                for limit in [self.lower[j], self.upper[j]] {
                    if limit.is_finite() && !span.is_empty() {
                        let line = vec![limit; span.len()];
                        series.push(Series::new("", span.clone(), line).dashed());
                        panel_colors.push(k);
                    }
                }
            }
            panels.push(LinePlot {
                title: g.title.clone(),
                x_label: "t (s)".into(),
                y_label: "q (rad)".into(),
                series,
            });
            colors.push(panel_colors);
        }
        let mut figure = Figure::new("joint trajectories (dashed: joint limits)", panels);
        figure.panel_height = 230;
        for (k, c) in colors.into_iter().enumerate() {
            figure = figure.with_series_colors(k, c);
        }
        Ok(figure)
    }
}

/// Writes `stem.png` and `stem.svg` (atomically) of the joint trajectories
/// ([`JointTrajectories::figure`]) with the groups of [`groups_by_name`]: 900 px wide,
/// 230 px per panel and 40 px of title. Returns both paths.
///
/// # Errors
/// As [`JointTrajectories::figure`], and the writers' errors.
pub fn joint_trajectories_plot(
    stem: &Path,
    times: &[f64],
    names: &[String],
    q: &[Vec<f64>],
    lower: &[f64],
    upper: &[f64],
) -> Result<(PathBuf, PathBuf), ReportError> {
    let trajectories = JointTrajectories {
        times,
        names,
        q,
        lower,
        upper,
    };
    trajectories
        .figure(&groups_by_name(names))?
        .write_png_svg(stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn shadow_names_group_by_finger_and_others_by_four() {
        let g = groups_by_name(&names(&["WRJ2", "WRJ1", "rh_FFJ4", "rh_FFJ3", "THJ5"]));
        assert_eq!(g.len(), 3);
        assert_eq!(g[0].title, "WR (wrist)");
        assert_eq!(g[1].joints, [2, 3]);
        assert_eq!(g[2].title, "TH (thumb)");
        let allegro: Vec<String> = (0..6).map(|k| format!("joint_{k}.0")).collect();
        let g = groups_by_name(&allegro);
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].joints, [0, 1, 2, 3]);
        assert_eq!(g[0].title, "joint_0.0 .. joint_3.0");
        assert_eq!(g[1].joints, [4, 5]);
        // one name without a finger prefix: chunks for all
        assert_eq!(groups_by_name(&names(&["FFJ3", "J"])).len(), 1);
    }

    #[test]
    fn sizes_that_disagree_are_errors() {
        let n = names(&["A", "B"]);
        let q = vec![vec![0.0, 1.0]; 3];
        let t = [0.0, 0.1, 0.2];
        let lim = [0.0, 0.0];
        let good = JointTrajectories {
            times: &t,
            names: &n,
            q: &q,
            lower: &lim,
            upper: &lim,
        };
        assert!(good.figure(&groups_by_name(&n)).is_ok());
        let e = JointTrajectories {
            times: &t[..2],
            ..good
        };
        let e = e.figure(&[]).unwrap_err();
        assert!(e.to_string().contains("3 rows of q for 2 times"), "{e}");
        let e = JointTrajectories {
            lower: &lim[..1],
            ..good
        };
        let e = e.figure(&[]).unwrap_err();
        assert!(e.to_string().contains("1 lower"), "{e}");
        let g = [JointGroup {
            title: "x".into(),
            joints: vec![2],
        }];
        let e = good.figure(&g).unwrap_err();
        assert!(e.to_string().contains("group `x`"), "{e}");
    }
}
