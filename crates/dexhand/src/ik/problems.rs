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

/// An endless stream of reachable problems (every tip targeted) from seed `seed`: its first
/// `count` items are [`reachable_problems`]`(model, count, seed)`, so a caller can write any
/// number of problems in constant memory.
#[derive(Debug, Clone)]
pub struct ReachableProblems<'a> {
    model: &'a HandModel,
    rng: SplitMix64,
    data: HandData,
}

impl<'a> ReachableProblems<'a> {
    /// The stream of seed `seed` for `model`.
    pub fn new(model: &'a HandModel, seed: u64) -> Self {
        Self {
            model,
            rng: SplitMix64(seed),
            data: HandData::new(model),
        }
    }
}

impl Iterator for ReachableProblems<'_> {
    type Item = Problem;

    fn next(&mut self) -> Option<Problem> {
        let model = self.model;
        let q = self.rng.configuration(model);
        forward_kinematics(model, &mut self.data, &q).expect("in-limit configuration is valid");
        let mut targets = Targets::new(model);
        for t in 0..model.n_tips() {
            let p = self.data.tip_position(t);
            targets
                .set(model, &model.tip_names()[t], [p.x, p.y, p.z])
                .expect("FK positions of an in-limit configuration are valid targets");
        }
        Some(Problem {
            q_source: q,
            targets,
        })
    }
}

/// `count` reachable problems with every tip targeted, from seed `seed`.
pub fn reachable_problems(model: &HandModel, count: usize, seed: u64) -> Vec<Problem> {
    ReachableProblems::new(model, seed).take(count).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stream_is_the_seeded_sequence_of_fk_targets() {
        let model = crate::model::builtin::shadow_hand();
        let mut rng = SplitMix64(3);
        let mut data = HandData::new(&model);
        let streamed: Vec<Problem> = ReachableProblems::new(&model, 3).take(6).collect();
        for p in &streamed {
            assert_eq!(p.q_source, rng.configuration(&model));
            forward_kinematics(&model, &mut data, &p.q_source).unwrap();
            for t in 0..model.n_tips() {
                assert_eq!(p.targets.position(t), Some(&data.tip_position(t)));
            }
        }
        let listed = reachable_problems(&model, 4, 3);
        assert_eq!(listed.len(), 4);
        assert_eq!(listed[3].q_source, streamed[3].q_source);
    }
}
