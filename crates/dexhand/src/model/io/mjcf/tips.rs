//! The fingertips: the caller's list of sites or bodies with offsets, or by default the sites
//! of every finger-end joint (else the frame of its deepest body).

use super::tree::Walker;
use super::MjcfOptions;
use crate::error::ModelError;
use nalgebra::{IsometryMatrix3, Translation3};
use std::collections::HashMap;

impl Walker {
    /// `(name, parent joint, offset)` of every fingertip. Linear in the joints, bodies, sites
    /// and tips.
    #[allow(clippy::type_complexity)]
    pub(super) fn tips(
        &self,
        options: &MjcfOptions,
    ) -> Result<Vec<(String, Option<usize>, IsometryMatrix3<f64>)>, ModelError> {
        if let Some(tips) = &options.tips {
            // the first site, else the first body, of each name
            let mut frames: HashMap<&str, (Option<usize>, IsometryMatrix3<f64>)> = HashMap::new();
            for s in &self.sites {
                frames.entry(s.name.as_str()).or_insert((s.joint, s.frame));
            }
            let mut bodies: HashMap<&str, (Option<usize>, IsometryMatrix3<f64>)> = HashMap::new();
            for b in &self.bodies {
                if let Some(name) = &b.name {
                    bodies.entry(name.as_str()).or_insert((b.joint, b.frame));
                }
            }
            return tips
                .iter()
                .map(|t| {
                    let name = t.frame.as_str();
                    let Some(&(joint, frame)) = frames.get(name).or_else(|| bodies.get(name))
                    else {
                        return Err(ModelError::UnknownName {
                            what: "tip site or body",
                            name: t.frame.clone(),
                        });
                    };
                    let offset = frame * Translation3::from(t.offset);
                    Ok((t.name.clone(), joint, offset))
                })
                .collect();
        }
        // per joint: the sites it carries (in file order) and its deepest (last) body
        let n = self.joints.len();
        let mut sites_of: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, s) in self.sites.iter().enumerate() {
            if let Some(j) = s.joint {
                sites_of[j].push(i);
            }
        }
        let mut last_body: Vec<Option<usize>> = vec![None; n];
        for (i, b) in self.bodies.iter().enumerate() {
            if let Some(j) = b.joint {
                last_body[j] = Some(i);
            }
        }
        let mut out = Vec::new();
        for j in (0..n).filter(|&j| !self.has_moving_child[j]) {
            for &s in &sites_of[j] {
                let s = &self.sites[s];
                out.push((s.name.clone(), Some(j), s.frame));
            }
            if sites_of[j].is_empty() {
                if let Some(b) = last_body[j].map(|b| &self.bodies[b]) {
                    let name = b
                        .name
                        .clone()
                        .unwrap_or_else(|| format!("{}_end", self.joints[j].name));
                    out.push((name, Some(j), b.frame));
                }
            }
        }
        Ok(out)
    }
}
