//! Fingertip targets: a position (and weight) for any subset of the model's tips.

use crate::error::InputError;
use crate::model::HandModel;
use nalgebra::Vector3;

/// Position targets for a subset of the fingertips, each with a weight.
#[derive(Debug, Clone, PartialEq)]
pub struct Targets {
    /// `(n_tips)`: target position in the world frame (m); `None` leaves the tip free.
    positions: Vec<Option<Vector3<f64>>>,
    /// `(n_tips)`: weight of each tip's rows (default 1).
    weights: Vec<f64>,
}

impl Targets {
    /// No tip targeted.
    pub fn new(model: &HandModel) -> Self {
        Self {
            positions: vec![None; model.n_tips()],
            weights: vec![1.0; model.n_tips()],
        }
    }

    /// Targets tip `name` at `position` (m, world frame).
    ///
    /// # Errors
    /// [`InputError::UnknownTip`] or [`InputError::NotFinite`].
    pub fn set(
        &mut self,
        model: &HandModel,
        name: &str,
        position: [f64; 3],
    ) -> Result<&mut Self, InputError> {
        let t = tip(model, name)?;
        if let Some(v) = position.iter().find(|v| !v.is_finite()) {
            return Err(InputError::NotFinite {
                name: format!("target of {name}"),
                value: *v,
            });
        }
        self.positions[t] = Some(Vector3::from(position));
        Ok(self)
    }

    /// Sets tip `name`'s weight (finite, `> 0`).
    ///
    /// # Errors
    /// [`InputError::UnknownTip`] or [`InputError::OutOfRange`].
    pub fn set_weight(
        &mut self,
        model: &HandModel,
        name: &str,
        weight: f64,
    ) -> Result<&mut Self, InputError> {
        let t = tip(model, name)?;
        if !(weight.is_finite() && weight > 0.0) {
            return Err(InputError::OutOfRange {
                name: "tip weight",
                value: weight,
                range: "finite and > 0",
            });
        }
        self.weights[t] = weight;
        Ok(self)
    }

    /// Parses `"fftip=x,y,z;thtip=x,y,z"` (metres; `;` between tips, optional spaces).
    ///
    /// # Errors
    /// [`InputError::Parse`] for a malformed entry or wrong arity, [`InputError::UnknownTip`],
    /// [`InputError::NotFinite`], [`InputError::Repeated`].
    pub fn parse(model: &HandModel, text: &str) -> Result<Self, InputError> {
        let mut targets = Self::new(model);
        let mut any = false;
        for item in text.split(';').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, xyz) = item.split_once('=').ok_or_else(|| InputError::Parse {
                what: "target",
                text: item.to_string(),
                reason: "expected TIP=x,y,z".into(),
            })?;
            let name = name.trim();
            let values: Vec<&str> = xyz.split(',').map(str::trim).collect();
            if values.len() != 3 {
                return Err(InputError::Parse {
                    what: "target",
                    text: item.to_string(),
                    reason: format!("expected 3 coordinates, got {}", values.len()),
                });
            }
            let mut p = [0.0; 3];
            for (k, v) in values.iter().enumerate() {
                p[k] = v.parse::<f64>().map_err(|e| InputError::Parse {
                    what: "target coordinate",
                    text: v.to_string(),
                    reason: e.to_string(),
                })?;
            }
            let t = tip(model, name)?;
            if targets.positions[t].is_some() {
                return Err(InputError::Repeated(name.to_string()));
            }
            targets.set(model, name, p)?;
            any = true;
        }
        if !any {
            return Err(InputError::Parse {
                what: "targets",
                text: text.to_string(),
                reason: "no TIP=x,y,z entry".into(),
            });
        }
        Ok(targets)
    }

    /// Target of tip `t`, if any.
    pub fn position(&self, t: usize) -> Option<&Vector3<f64>> {
        self.positions[t].as_ref()
    }

    /// Weight of tip `t`.
    pub fn weight(&self, t: usize) -> f64 {
        self.weights[t]
    }

    /// Indices of the targeted tips, ascending.
    pub fn targeted(&self) -> impl Iterator<Item = usize> + '_ {
        self.positions
            .iter()
            .enumerate()
            .filter_map(|(t, p)| p.map(|_| t))
    }

    /// Number of targeted tips.
    pub fn count(&self) -> usize {
        self.positions.iter().filter(|p| p.is_some()).count()
    }

    /// Number of tips of the model these targets were made for.
    pub fn n_tips(&self) -> usize {
        self.positions.len()
    }
}

fn tip(model: &HandModel, name: &str) -> Result<usize, InputError> {
    model.tip_index(name).ok_or_else(|| InputError::UnknownTip {
        name: name.to_string(),
        known: model.tip_names().join(", "),
    })
}
