//! The block-diagonal part of `J J^T`: the per-block workspaces (rebuilt when the block
//! sizes change) and the eigendecomposition of every block's Gram matrix, by cyclic Jacobi
//! (3 x 3 blocks several at a time in SIMD lanes) or densely for large blocks.

#[cfg(target_arch = "x86_64")]
use super::jacobi::jacobi3_lanes;
use super::jacobi::jacobi_fixed;
use super::TreeGramEigen;
use crate::linalg::{LinalgError, SymmetricEigen, LANES};
use nalgebra::DMatrix;

/// Blocks up to this size are decomposed by cyclic Jacobi, larger ones by
/// [`SymmetricEigen`] (the `match` in `decompose_blocks` lists every size up to it).
pub(super) const JACOBI_MAX: usize = 8;

/// 3 x 3 blocks decomposed together by [`jacobi3_lanes`]: two groups of four lanes.
const JACOBI3_GROUP: usize = 2 * LANES;

/// One row block, rows `start..start + len`: its Gram matrix and eigendecomposition.
#[derive(Debug, Clone)]
pub(super) struct BlockWork {
    pub(super) start: usize,
    pub(super) len: usize,
    /// `(l x l)` column-major Gram matrix of the block's private columns (overwritten).
    pub(super) gram: Vec<f64>,
    /// `(l)` eigenvalues and `(l x l)` column-major eigenvectors.
    pub(super) values: Vec<f64>,
    pub(super) vectors: Vec<f64>,
    /// The dense path for blocks larger than [`JACOBI_MAX`].
    pub(super) dense: Option<(DMatrix<f64>, SymmetricEigen)>,
}

impl TreeGramEigen {
    /// Eigendecomposes every block's Gram matrix into its `values` and `vectors`: 3 x 3
    /// blocks four at a time in the lanes of one cyclic Jacobi ([`jacobi3_lanes`], AVX2),
    /// other sizes up to [`JACOBI_MAX`] by cyclic Jacobi each ([`jacobi_fixed`]), larger
    /// ones densely.
    /// Returns the flops.
    #[inline(always)]
    pub(super) fn decompose_blocks(&mut self) -> Result<u64, LinalgError> {
        let mut flops = 0u64;
        let lanes3 = self.simd;
        let mut group = [usize::MAX; JACOBI3_GROUP];
        let mut filled = 0;
        for bi in 0..self.blocks.len() {
            let blk = &mut self.blocks[bi];
            let l = blk.len;
            if let Some((g, eig)) = &mut blk.dense {
                g.as_mut_slice().copy_from_slice(&blk.gram);
                eig.compute(g)?;
                flops += eig.flops();
                blk.values.copy_from_slice(&eig.values);
                blk.vectors.copy_from_slice(eig.vectors.as_slice());
            } else if l == 3 && lanes3 {
                group[filled] = bi;
                filled += 1;
                if filled == JACOBI3_GROUP {
                    flops += self.jacobi3_group(&group, filled);
                    group = [usize::MAX; JACOBI3_GROUP];
                    filled = 0;
                }
            } else {
                let (g, v) = (&mut blk.gram, &mut blk.vectors);
                flops += match l {
                    1 => jacobi_fixed::<1>(g, v),
                    2 => jacobi_fixed::<2>(g, v),
                    3 => jacobi_fixed::<3>(g, v),
                    4 => jacobi_fixed::<4>(g, v),
                    5 => jacobi_fixed::<5>(g, v),
                    6 => jacobi_fixed::<6>(g, v),
                    7 => jacobi_fixed::<7>(g, v),
                    _ => jacobi_fixed::<JACOBI_MAX>(g, v),
                };
                for q in 0..l {
                    blk.values[q] = blk.gram[q * l + q];
                }
            }
        }
        if filled > 0 {
            flops += self.jacobi3_group(&group, filled);
        }
        Ok(flops)
    }

    /// Up to [`JACOBI3_GROUP`] 3 x 3 blocks (the first `filled` indices of `group`,
    /// `usize::MAX` for an empty lane) through [`jacobi3_lanes`]: one group of four lanes,
    /// or two. Returns the flops.
    #[inline(always)]
    fn jacobi3_group(&mut self, group: &[usize; JACOBI3_GROUP], filled: usize) -> u64 {
        // lanes: the six distinct entries a00 a11 a22 a01 a02 a12 (empty lanes: zero)
        let mut a = [[[0.0; LANES]; 6]; 2];
        for (at, &bi) in group.iter().enumerate() {
            if let Some(blk) = self.blocks.get(bi) {
                let g = &blk.gram;
                let entries = [g[0], g[4], g[8], g[3], g[6], g[7]];
                for (x, e) in a[at / LANES].iter_mut().zip(entries) {
                    x[at % LANES] = e;
                }
            }
        }
        let mut v = [[[0.0; LANES]; 9]; 2];
        #[cfg(target_arch = "x86_64")]
        // SAFETY: only called when `simd` is set, i.e. the CPU supports AVX2, FMA and POPCNT
        let rotations = unsafe {
            if filled <= LANES {
                let (a1, v1) = (
                    std::array::from_mut(&mut a[0]),
                    std::array::from_mut(&mut v[0]),
                );
                jacobi3_lanes::<1>(a1, v1)
            } else {
                jacobi3_lanes::<2>(&mut a, &mut v)
            }
        };
        #[cfg(not(target_arch = "x86_64"))]
        let rotations = {
            let _ = filled;
            0
        };
        for (at, &bi) in group.iter().enumerate() {
            if let Some(blk) = self.blocks.get_mut(bi) {
                let (ag, vg, lane) = (&a[at / LANES], &v[at / LANES], at % LANES);
                for q in 0..3 {
                    blk.values[q] = ag[q][lane];
                }
                for (x, vv) in blk.vectors.iter_mut().zip(vg) {
                    *x = vv[lane];
                }
            }
        }
        rotations * 40
    }

    /// Checks that `blocks` tile the rows and (re)builds the per-block workspaces when their
    /// sizes changed.
    pub(super) fn set_blocks(&mut self, blocks: &[(usize, usize)]) -> bool {
        let m = self.dim();
        if blocks.len() < 2 || blocks.len() > 64 {
            return false;
        }
        let mut next = 0;
        for &(s, l) in blocks {
            if s != next || l == 0 {
                return false;
            }
            next = s + l;
        }
        if next != m {
            return false;
        }
        let same = self.blocks.len() == blocks.len()
            && self
                .blocks
                .iter()
                .zip(blocks)
                .all(|(b, &(s, l))| b.start == s && b.len == l);
        if !same {
            for (b, &(s, l)) in blocks.iter().enumerate() {
                self.block_of_row[s..s + l].fill(b as u32);
            }
            self.blocks = blocks
                .iter()
                .map(|&(s, l)| BlockWork {
                    start: s,
                    len: l,
                    gram: vec![0.0; l * l],
                    values: vec![0.0; l],
                    vectors: vec![0.0; l * l],
                    dense: (l > JACOBI_MAX).then(|| (DMatrix::zeros(l, l), SymmetricEigen::new(l))),
                })
                .collect();
        }
        true
    }
}
