//! The one seeded random generator of the library, its tests and benchmarks.
//!
//! SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
//! OOPSLA 2014): a 64-bit counter stepped by the golden-ratio increment and mixed by two
//! multiply-xorshift rounds. It is not cryptographic; it is small, fast, passes BigCrush, and
//! the same seed gives the same sequence on every machine, which is what reproducible
//! problems (`dexhand problems --seed`), the IK's restart kicks and seeded tests need.

use crate::model::HandModel;

/// A SplitMix64 generator. The field is its state: a new generator's state is its seed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// A generator whose sequence is fixed by `seed`.
    pub const fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`: the top 53 bits of [`next_u64`](Self::next_u64), so every value
    /// is a multiple of `2^-53`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`: `lo + (hi - lo) u` with `u` from [`uniform`](Self::uniform).
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A joint configuration uniform inside the limits of `model` (one draw per joint, in
    /// joint order): each independent joint uniform in its coupled range (its own limits
    /// without mimics; one turn for an unbounded continuous joint), the followers derived
    /// from their leaders, so every limit and mimic relation holds.
    pub fn configuration(&mut self, model: &HandModel) -> Vec<f64> {
        let (lower, upper) = (model.coupled_lower(), model.coupled_upper());
        let mut q: Vec<f64> = (0..model.dof())
            .map(|j| {
                let (lo, hi) = if lower[j].is_finite() && upper[j].is_finite() {
                    (lower[j], upper[j])
                } else {
                    (model.lower()[j], model.upper()[j])
                };
                self.uniform_in(lo, hi)
            })
            .collect();
        crate::kinematics::derive_followers(model, &mut q);
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference outputs of SplitMix64 from seed 0 (those of Vigna's `splitmix64.c` and
    /// Java's `SplittableRandom`), so the sequence, and everything seeded from it, stays.
    #[test]
    fn the_sequence_is_the_reference_splitmix64() {
        let mut r = SplitMix64::new(0);
        for want in [
            0xE220_A839_7B1D_CDAF,
            0x6E78_9E6A_A1B9_65F4,
            0x06C4_5D18_8009_454F,
        ] {
            assert_eq!(r.next_u64(), want);
        }
    }

    #[test]
    fn uniform_draws_stay_in_their_interval_and_cover_it() {
        let mut r = SplitMix64::new(7);
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for _ in 0..10_000 {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            let x = r.uniform_in(-0.5, 2.0);
            assert!((-0.5..2.0).contains(&x));
            min = min.min(x);
            max = max.max(x);
        }
        assert!(min < -0.49 && max > 1.99, "{min} {max}");
    }

    #[test]
    fn configurations_are_inside_the_limits_and_fixed_by_the_seed() {
        let model = crate::model::builtin::shadow_hand();
        let a = SplitMix64::new(3).configuration(&model);
        assert_eq!(a, SplitMix64::new(3).configuration(&model));
        assert_ne!(a, SplitMix64::new(4).configuration(&model));
        for (j, q) in a.iter().enumerate() {
            assert!(model.lower()[j] <= *q && *q <= model.upper()[j]);
        }
    }
}
