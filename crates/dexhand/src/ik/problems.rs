//! Seeded, reproducible IK problems: fingertip targets from FK of random in-limit
//! configurations (so every problem is reachable), as the benchmarks, the `dexhand problems`
//! command and the KDL comparison use them. The configurations come from
//! [`SplitMix64::configuration`], so a seed gives the same problems on every machine.

use super::Targets;
use crate::data::HandData;
use crate::kinematics::forward_kinematics;
use crate::model::HandModel;
use crate::random::SplitMix64;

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
    let mut rng = SplitMix64::new(seed);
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
