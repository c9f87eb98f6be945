//! Seeded, reproducible IK problems: fingertip targets from FK of random in-limit
//! configurations (so every problem is reachable), as the benchmarks, the `dexhand problems`
//! command and the KDL comparison use them.

use super::Targets;
use crate::data::HandData;
use crate::kinematics::forward_kinematics;
use crate::model::HandModel;

/// A small deterministic generator (SplitMix64): the same seed gives the same problems on
/// every machine.
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A configuration uniform inside the limits of `model`.
    pub fn configuration(&mut self, model: &HandModel) -> Vec<f64> {
        (0..model.dof())
            .map(|j| model.lower()[j] + (model.upper()[j] - model.lower()[j]) * self.uniform())
            .collect()
    }
}

/// One reachable problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The configuration the targets came from (one solution).
    pub q_source: Vec<f64>,
    /// Every tip targeted at its position in `q_source`.
    pub targets: Targets,
}

/// `count` reachable problems with every tip targeted, from seed `seed`.
pub fn reachable_problems(model: &HandModel, count: usize, seed: u64) -> Vec<Problem> {
    let mut rng = SplitMix64(seed);
    let mut data = HandData::new(model);
    (0..count)
        .map(|_| {
            let q = rng.configuration(model);
            forward_kinematics(model, &mut data, &q).expect("in-limit configuration is valid");
            let mut targets = Targets::new(model);
            for t in 0..model.n_tips() {
                let p = data.tip_position(t);
                targets
                    .set(model, &model.tip_names()[t], [p.x, p.y, p.z])
                    .expect("FK positions are finite");
            }
            Problem {
                q_source: q,
                targets,
            }
        })
        .collect()
}
