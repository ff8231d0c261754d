//! The leaves near a whole chunk of a batch's curves: a margin check's broad phase.
//!
//! A batch checks many curves on one polygon, and every curve with λ in a box lies in a box
//! the clearance computes from the polygon (the curves' Bernstein points are affine in λ).
//! Leaves farther than the margin from that box can never be near a piece of those curves.
//! When few leaves are left, a piece's query filters them one by one instead of walking the
//! hierarchy: a scanned room's far walls are then never visited again, and a walk (a chain
//! of dependent loads) costs more than a few dozen box tests.
//!
//! The leaves are kept in the order the hierarchy reports them, and a piece's query keeps
//! those whose box meets the query box with the hierarchy's own compares. A piece's query box
//! lies inside the chunk's (its curve is part of the family), so every leaf the hierarchy
//! would report is among them: a query gives the same list in the same order as
//! [`FlatBvh::intersect_into`], and the clearance the same bits.

use crate::geom::V3;
use crate::scene::boxes::ROOTS;
use crate::scene::bvh::FlatBvh;
use crate::scene::obstacles::Scene;

/// The most leaves filtered one by one; a chunk with more near it walks the hierarchy. On the
/// 10⁴-point cloud of benches/compare_clearance.py a walk cost about 400 instructions a query
/// (valgrind) and a leaf's box test about ten; the limit itself was not tuned.
pub(crate) const NEARBY_MAX: usize = 64;

/// The leaves near a chunk's curves, in the hierarchy's order, with their boxes as
/// coordinate arrays.
#[derive(Default)]
pub(crate) struct Nearby {
    leaves: Vec<u32>,
    lo: [Vec<f64>; 3],
    hi: [Vec<f64>; 3],
}

impl Nearby {
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Gathers the leaves whose box meets [qlo, qhi] (a box holding every query box the
    /// chunk's pieces will make). False, with nothing kept, when there are more than
    /// [`NEARBY_MAX`]: the chunk then walks the hierarchy. `stack` is the walk's scratch.
    pub(crate) fn gather(
        &mut self,
        flat: &FlatBvh,
        scene: &Scene,
        qlo: &V3,
        qhi: &V3,
        stack: &mut Vec<u32>,
    ) -> bool {
        self.leaves.clear();
        for j in 0..3 {
            self.lo[j].clear();
            self.hi[j].clear();
        }
        flat.intersect_into(qlo, qhi, stack, &mut self.leaves);
        if self.leaves.len() > NEARBY_MAX {
            self.leaves.clear();
            return false;
        }
        for &k in &self.leaves {
            let leaf = &scene.leaves[k as usize];
            for j in 0..3 {
                self.lo[j].push(leaf.lo[j]);
                self.hi[j].push(leaf.hi[j]);
            }
        }
        true
    }

    /// Whether leaf i's box meets the closed box [qlo, qhi]: the hierarchy's compares.
    #[inline(always)]
    fn meets(&self, i: usize, qlo: &V3, qhi: &V3) -> bool {
        let (lo, hi) = (&self.lo, &self.hi);
        (lo[0][i] <= qhi[0])
            & (hi[0][i] >= qlo[0])
            & (lo[1][i] <= qhi[1])
            & (hi[1][i] >= qlo[1])
            & (lo[2][i] <= qhi[2])
            & (hi[2][i] >= qlo[2])
    }

    /// Appends to `out` the leaves whose box meets [qlo, qhi], in the hierarchy's order: what
    /// [`FlatBvh::intersect_into`] appends for a query box inside the gathered one.
    #[inline(always)]
    pub(crate) fn intersect_into(&self, qlo: &V3, qhi: &V3, out: &mut Vec<u32>) {
        for (i, &k) in self.leaves.iter().enumerate() {
            if self.meets(i, qlo, qhi) {
                out.push(k);
            }
        }
    }

    /// [`Nearby::intersect_into`] for [`ROOTS`] boxes, box j's leaves appended to `out[j]`:
    /// what [`FlatBvh::intersect_roots_into`] appends.
    #[inline(always)]
    pub(crate) fn intersect_roots_into(&self, boxes: &[(V3, V3); ROOTS], mut out: [&mut Vec<u32>; ROOTS]) {
        for (i, &k) in self.leaves.iter().enumerate() {
            for (o, (qlo, qhi)) in out.iter_mut().zip(boxes) {
                if self.meets(i, qlo, qhi) {
                    o.push(k);
                }
            }
        }
    }
}
