//! Forward kinematics of every joint and fingertip frame in one pass.

use crate::data::HandData;
use crate::error::InputError;
use crate::model::{HandModel, JointKind};
use nalgebra::{IsometryMatrix3, Rotation3, Translation3};

/// Computes every joint frame and fingertip frame for configuration `q` (`(n)`, rad or m,
/// model joint order) and stores them, and `q`, in `data`.
///
/// For joint `i` with parent `p`: `X_i = X_p * placement_i * motion_i(q_i)`, with
/// `motion = Rot(axis, q)` (revolute) or `Trans(q axis)` (prismatic); tip `t` on joint `j`:
/// `X_t = X_j * offset_t`. For a DH model this is the product of the textbook DH matrices
/// (docs/DESIGN.md section 0). Allocation-free.
///
/// # Errors
/// [`InputError::WrongLength`] if `q.len() != model.dof()`, [`InputError::NotFinite`] for a NaN
/// or infinite entry (named by joint), or a `data` made for a model with other joint or tip
/// counts. `data` is unchanged on error.
pub fn forward_kinematics(
    model: &HandModel,
    data: &mut HandData,
    q: &[f64],
) -> Result<(), InputError> {
    super::configuration::check_configuration(model, q)?;
    // a workspace made for another model is refused, not indexed out of bounds
    for (what, expected, got) in [
        (
            "kinematic workspace's joints",
            model.dof(),
            data.joint_poses.len(),
        ),
        (
            "kinematic workspace's fingertips",
            model.n_tips(),
            data.tip_poses.len(),
        ),
    ] {
        if got != expected {
            return Err(InputError::WrongLength {
                what,
                expected,
                got,
            });
        }
    }
    #[cfg(target_arch = "x86_64")]
    {
        if q.len() <= SINCOS_AHEAD
            && model.kinds.iter().all(is_z_revolute)
            && std::arch::is_x86_feature_detected!("avx2")
        {
            // SAFETY: the CPU supports AVX2 (checked just above)
            unsafe { avx2::frames(model, data, q) };
            return Ok(());
        }
    }
    frames(model, data, q);
    Ok(())
}

/// The frames of [`forward_kinematics`] for a checked `q`.
#[inline(always)]
fn frames(model: &HandModel, data: &mut HandData, q: &[f64]) {
    // every angle's sine and cosine first (up to SINCOS_AHEAD joints): the library calls run
    // back to back, and the products below have no call in their midst to spill around
    let ahead = q.len() <= SINCOS_AHEAD;
    let mut sin_cos = [(0.0, 1.0); SINCOS_AHEAD];
    if ahead {
        for ((sc, &qi), kind) in sin_cos.iter_mut().zip(q).zip(&model.kinds) {
            if is_z_revolute(kind) {
                *sc = qi.sin_cos();
            }
        }
    }
    // the previous joint's pose, kept at hand: it is the parent of most joints (a finger's
    // chain), and reading it back from `joint_poses` right after storing it stalls the load
    let mut previous = model.base;
    for (i, &qi) in q.iter().enumerate() {
        let parent = match model.parents[i] {
            Some(p) if p + 1 == i => previous,
            Some(p) => data.joint_poses[p],
            None => model.base,
        };
        let fixed = parent * model.placements[i];
        let pose = match model.kinds[i] {
            ref kind if is_z_revolute(kind) => {
                // z axis (every DH joint): R Rz(q) mixes the first two columns only
                let (s, c) = if ahead { sin_cos[i] } else { qi.sin_cos() };
                let r = fixed.rotation.matrix();
                let (c0, c1) = (r.column(0).into_owned(), r.column(1).into_owned());
                let mut m = *r;
                m.set_column(0, &(c0 * c + c1 * s));
                m.set_column(1, &(c1 * c - c0 * s));
                IsometryMatrix3::from_parts(fixed.translation, Rotation3::from_matrix_unchecked(m))
            }
            JointKind::Revolute { axis } => fixed * Rotation3::from_axis_angle(&axis, qi),
            JointKind::Prismatic { axis } => fixed * Translation3::from(axis.into_inner() * qi),
        };
        data.joint_axes[i] = pose.rotation * model.kinds[i].axis().into_inner();
        data.joint_origins[i] = pose.translation.vector;
        data.joint_poses[i] = pose;
        previous = pose;
        data.q[i] = qi;
    }
    for t in 0..model.n_tips() {
        let parent = match model.tip_parents[t] {
            Some(p) => data.joint_poses[p],
            None => model.base,
        };
        data.tip_poses[t] = parent * model.tip_offsets[t];
    }
}

/// The most joints whose `sin_cos` [`forward_kinematics`] takes ahead, on the stack.
const SINCOS_AHEAD: usize = 32;

/// A revolute joint about its frame's z axis (every DH joint).
#[inline(always)]
fn is_z_revolute(kind: &JointKind) -> bool {
    matches!(kind, JointKind::Revolute { axis } if axis.x == 0.0 && axis.y == 0.0 && axis.z == 1.0)
}

/// [`frames`] for a DH model (every joint revolute about its frame's z axis) in AVX2
/// registers: a frame's three rotation columns and its translation one register each (the
/// fourth lane unused), with nalgebra's operations in nalgebra's order (`A b =
/// (a_0 b_0 + a_1 b_1) + a_2 b_2` column by column, no fused multiply-adds), so the same bits.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{HandData, HandModel, SINCOS_AHEAD};
    use nalgebra::IsometryMatrix3;
    use std::arch::x86_64::*;

    /// A frame in registers: rotation columns and translation.
    #[derive(Clone, Copy)]
    struct Frame {
        c: [__m256d; 3],
        t: __m256d,
    }

    /// Loads `p` (the rotation's columns from its column-major storage).
    #[inline(always)]
    unsafe fn load(p: &IsometryMatrix3<f64>) -> Frame {
        let r = p.rotation.matrix().as_slice();
        let t = &p.translation.vector;
        // SAFETY (the block): AVX2 is the caller's contract; each load reads four entries
        // of the nine
        unsafe {
            Frame {
                c: [
                    _mm256_loadu_pd(r[0..4].as_ptr()),
                    _mm256_loadu_pd(r[3..7].as_ptr()),
                    // entries 5..9, shifted down one lane
                    _mm256_permute4x64_pd::<0xF9>(_mm256_loadu_pd(r[5..9].as_ptr())),
                ],
                t: _mm256_set_pd(0.0, t[2], t[1], t[0]),
            }
        }
    }

    /// `R (x0, x1, x2)` as nalgebra's matrix-vector product orders it.
    #[inline(always)]
    unsafe fn apply(c: &[__m256d; 3], x0: f64, x1: f64, x2: f64) -> __m256d {
        // SAFETY: AVX2 is the caller's contract
        unsafe {
            _mm256_add_pd(
                _mm256_add_pd(
                    _mm256_mul_pd(c[0], _mm256_set1_pd(x0)),
                    _mm256_mul_pd(c[1], _mm256_set1_pd(x1)),
                ),
                _mm256_mul_pd(c[2], _mm256_set1_pd(x2)),
            )
        }
    }

    /// `a * b` as nalgebra's isometry product: `(t_a + R_a t_b, R_a R_b)`.
    #[inline(always)]
    unsafe fn mul(a: &Frame, b: &IsometryMatrix3<f64>) -> Frame {
        let r = b.rotation.matrix().as_slice();
        let t = &b.translation.vector;
        // SAFETY: AVX2 is the caller's contract
        unsafe {
            Frame {
                c: [
                    apply(&a.c, r[0], r[1], r[2]),
                    apply(&a.c, r[3], r[4], r[5]),
                    apply(&a.c, r[6], r[7], r[8]),
                ],
                t: _mm256_add_pd(a.t, apply(&a.c, t[0], t[1], t[2])),
            }
        }
    }

    /// The first three lanes of `x` into `out`.
    #[inline(always)]
    unsafe fn store3(out: &mut [f64], x: __m256d) {
        let out = &mut out[..3];
        // SAFETY: AVX2 is the caller's contract; two and one entries of the three
        unsafe {
            _mm_storeu_pd(out.as_mut_ptr(), _mm256_castpd256_pd128(x));
            _mm_store_sd(out.as_mut_ptr().add(2), _mm256_extractf128_pd::<1>(x));
        }
    }

    /// Writes `f` into `out`.
    #[inline(always)]
    unsafe fn store(out: &mut IsometryMatrix3<f64>, f: &Frame) {
        // SAFETY (the block): AVX2 is the caller's contract
        unsafe {
            // a rotation's columns are written as they are (the product of rotations)
            let r = out.rotation.matrix_mut_unchecked().as_mut_slice();
            _mm256_storeu_pd(r[0..4].as_mut_ptr(), f.c[0]);
            _mm256_storeu_pd(r[3..7].as_mut_ptr(), f.c[1]);
            store3(&mut r[6..9], f.c[2]);
            store3(out.translation.vector.as_mut_slice(), f.t);
        }
    }

    /// [`super::frames`] for a model whose joints are all revolute about z, `q.len() <=
    /// SINCOS_AHEAD`.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn frames(model: &HandModel, data: &mut HandData, q: &[f64]) {
        // one check of every length, for none in the loops
        let (n, tips) = (q.len(), model.n_tips());
        assert!(
            n <= SINCOS_AHEAD
                && [model.parents.len(), model.placements.len()]
                    .iter()
                    .all(|&l| l == n)
        );
        assert!(model.kinds.len() == n && data.q.len() == n && data.joint_poses.len() == n);
        assert!(data.joint_axes.len() == n && data.joint_origins.len() == n);
        assert!(model.tip_parents.len() == tips && model.tip_offsets.len() == tips);
        assert!(data.tip_poses.len() == tips);
        let mut sin_cos = [(0.0, 1.0); SINCOS_AHEAD];
        for (sc, &qi) in sin_cos.iter_mut().zip(q) {
            *sc = qi.sin_cos();
        }
        // SAFETY (the block): AVX2 is the caller's contract
        unsafe {
            let base = load(&model.base);
            let mut previous = base;
            for (i, &qi) in q.iter().enumerate() {
                let parent = match model.parents[i] {
                    Some(p) if p + 1 == i => previous,
                    Some(p) => load(&data.joint_poses[p]),
                    None => base,
                };
                let fixed = mul(&parent, &model.placements[i]);
                // R Rz(q): the first two columns mixed
                let (s, c) = sin_cos[i];
                let (s, c) = (_mm256_set1_pd(s), _mm256_set1_pd(c));
                let [c0, c1, c2] = fixed.c;
                let pose = Frame {
                    c: [
                        _mm256_add_pd(_mm256_mul_pd(c0, c), _mm256_mul_pd(c1, s)),
                        _mm256_sub_pd(_mm256_mul_pd(c1, c), _mm256_mul_pd(c0, s)),
                        c2,
                    ],
                    t: fixed.t,
                };
                let axis = model.kinds[i].axis();
                let z = apply(&pose.c, axis.x, axis.y, axis.z);
                store3(data.joint_axes[i].as_mut_slice(), z);
                store3(data.joint_origins[i].as_mut_slice(), pose.t);
                store(&mut data.joint_poses[i], &pose);
                previous = pose;
                data.q[i] = qi;
            }
            for t in 0..model.n_tips() {
                let parent = match model.tip_parents[t] {
                    Some(p) => load(&data.joint_poses[p]),
                    None => base,
                };
                store(&mut data.tip_poses[t], &mul(&parent, &model.tip_offsets[t]));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 frames are the portable ones bit for bit (every joint pose, axis, origin and
    /// tip pose), at random in-limit configurations of the built-in hand, and at angles far
    /// outside them.
    #[test]
    fn avx2_frames_equal_the_portable_ones_bit_for_bit() {
        let model = crate::model::builtin::shadow_hand();
        assert!(model.kinds.iter().all(is_z_revolute) && model.dof() <= SINCOS_AHEAD);
        if !crate::linalg::simd_available() {
            eprintln!("skipped: no AVX2");
            return;
        }
        let mut rng = crate::random::SplitMix64::new(5);
        let (mut a, mut b) = (HandData::new(&model), HandData::new(&model));
        for case in 0..200 {
            let q: Vec<f64> = (0..model.dof())
                .map(|j| {
                    let (lo, hi) = (model.lower()[j], model.upper()[j]);
                    let scale = if case % 10 == 0 { 40.0 } else { 1.0 };
                    scale * rng.uniform_in(lo, hi)
                })
                .collect();
            frames(&model, &mut a, &q);
            // SAFETY: AVX2 is checked above
            unsafe { avx2::frames(&model, &mut b, &q) };
            let bits = |d: &HandData| {
                let mut v: Vec<u64> = Vec::new();
                for p in d.joint_poses.iter().chain(&d.tip_poses) {
                    v.extend(p.rotation.matrix().iter().map(|x| x.to_bits()));
                    v.extend(p.translation.vector.iter().map(|x| x.to_bits()));
                }
                for x in d.joint_axes.iter().chain(&d.joint_origins) {
                    v.extend(x.iter().map(|x| x.to_bits()));
                }
                v.extend(d.q.iter().map(|x| x.to_bits()));
                v
            };
            assert_eq!(bits(&a), bits(&b), "case {case}");
        }
    }

    /// A workspace made for another model is a typed error, and the workspace is untouched.
    #[test]
    fn a_workspace_of_another_model_is_refused() {
        let hand = crate::model::builtin::shadow_hand();
        let finger = crate::model::builtin::by_name("thesis-ff")
            .unwrap()
            .unwrap();
        let mut data = HandData::new(&finger);
        let before = data.q.clone();
        let err = forward_kinematics(&hand, &mut data, &vec![0.0; hand.dof()]).unwrap_err();
        assert!(
            matches!(err, InputError::WrongLength { expected, got, .. } if expected == hand.dof() && got == finger.dof()),
            "{err}"
        );
        assert_eq!(data.q, before);
    }
}
