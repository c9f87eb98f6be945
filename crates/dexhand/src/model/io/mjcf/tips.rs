//! The fingertips: the caller's list of sites or bodies with offsets, or by default the sites
//! of every finger-end joint (else the frame of its deepest body).

use super::tree::Walker;
use super::MjcfOptions;
use crate::error::ModelError;
use nalgebra::{IsometryMatrix3, Translation3};

impl Walker {
    /// `(name, parent joint, offset)` of every fingertip.
    #[allow(clippy::type_complexity)]
    pub(super) fn tips(
        &self,
        options: &MjcfOptions,
    ) -> Result<Vec<(String, Option<usize>, IsometryMatrix3<f64>)>, ModelError> {
        if let Some(tips) = &options.tips {
            return tips
                .iter()
                .map(|t| {
                    let (joint, frame) =
                        if let Some(s) = self.sites.iter().find(|s| s.name == t.frame) {
                            (s.joint, s.frame)
                        } else if let Some(b) = self
                            .bodies
                            .iter()
                            .find(|b| b.name.as_deref() == Some(t.frame.as_str()))
                        {
                            (b.joint, b.frame)
                        } else {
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
        let mut out = Vec::new();
        for j in 0..self.joints.len() {
            if self.has_moving_child[j] {
                continue;
            }
            let before = out.len();
            for s in self.sites.iter().filter(|s| s.joint == Some(j)) {
                out.push((s.name.clone(), Some(j), s.frame));
            }
            if out.len() == before {
                if let Some(b) = self.bodies.iter().rev().find(|b| b.joint == Some(j)) {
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
