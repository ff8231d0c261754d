//! A flat, wide box hierarchy over the scene's leaves, for the clearance's box queries.
//!
//! parry's `Bvh` builds the tree (its binned build groups nearby leaves); this hierarchy is
//! that binary tree collapsed into nodes of up to [`LANES`] children (each node takes the
//! children of its biggest inner children until it has [`LANES`]), kept in the tree's
//! depth-first order and stored as coordinate arrays. A query tests a node's [`LANES`] child
//! boxes at once with plain compares (one vector instruction per axis and bound on AVX-512)
//! and visits the children it meets in order. So it reports exactly the leaves whose box
//! meets the query box, in parry's depth-first order, which is what parry's `intersect_aabb`
//! reports, at a fraction of its cost: parry's tree is binary (three times as deep), tests one
//! node per step and iterates through a closure (it was 55 % of a point-cloud margin check).
//! The clearance's results depend on that order (the first leaf found closer than a margin
//! decides), so keeping it keeps them bit for bit.
//!
//! A child's box is the exact minimum and maximum of its leaves' boxes, so a leaf that meets
//! the query is never pruned with its subtree.

use parry3d_f64::partitioning::{Bvh, TraversalAction};

use crate::geom::V3;
use wide::f64x4;

use crate::scene::boxes::{LANES, W};

/// A child reference with this bit set is a leaf index; without it, a node index.
const LEAF: u32 = 1 << 31;

/// One node: the boxes of its children as coordinate arrays (unused lanes hold the empty box
/// lo = +inf, hi = −inf, which meets no query) and their references.
#[derive(Debug, Clone)]
struct Node {
    lo: [[f64; LANES]; 3],
    hi: [[f64; LANES]; 3],
    child: [u32; LANES],
}

impl Node {
    /// Bit l set when child l meets [qlo, qhi] (closed boxes): plain compares, [`W`] lanes at
    /// a time, reduced to bits once.
    #[inline(always)]
    fn meets(&self, qlo: &V3, qhi: &V3) -> u32 {
        let mut m = 0;
        for h in 0..LANES / W {
            let mut hit = f64x4::splat(f64::from_bits(u64::MAX));
            for j in 0..3 {
                let lo = f64x4::new(self.lo[j][h * W..(h + 1) * W].try_into().expect("W lanes"));
                let hi = f64x4::new(self.hi[j][h * W..(h + 1) * W].try_into().expect("W lanes"));
                hit = hit & lo.simd_le(f64x4::splat(qhi[j])) & hi.simd_ge(f64x4::splat(qlo[j]));
            }
            m |= hit.to_bitmask() << (h * W);
        }
        m
    }
}

/// The binary tree read back from parry: leaves and inner nodes with their boxes.
enum Bin {
    Leaf(u32),
    Inner(usize, usize),
}

/// The hierarchy; see the module docs.
#[derive(Debug, Clone)]
pub(crate) struct FlatBvh {
    /// nodes[0] is the root.
    nodes: Vec<Node>,
}

impl FlatBvh {
    /// The hierarchy over leaves with boxes `boxes[k] = (lo, hi)`, from parry's tree `bvh`
    /// over the same boxes (at least 2 leaves).
    pub(crate) fn new(bvh: &Bvh, boxes: &[(V3, V3)]) -> FlatBvh {
        // parry visits the two children of a node together, then goes on with the left one's
        // (the right one's are stacked): replay that to recover the tree.
        let mut visits: Vec<Option<u32>> = vec![];
        bvh.traverse(|node| {
            visits.push(node.leaf_data());
            TraversalAction::Continue
        });
        let mut bin: Vec<Bin> = vec![Bin::Inner(0, 0)];
        let (mut parent, mut stack) = (0usize, vec![]);
        assert!(visits.len() >= 2 && visits.len().is_multiple_of(2), "a tree of at least 2 leaves");
        for pair in visits.chunks(2) {
            let mut kid = |v: Option<u32>| {
                bin.push(v.map_or(Bin::Inner(0, 0), Bin::Leaf));
                bin.len() - 1
            };
            let (l, r) = (kid(pair[0]), kid(pair[1]));
            bin[parent] = Bin::Inner(l, r);
            parent = match (pair[0].is_none(), pair[1].is_none()) {
                (true, true) => {
                    stack.push(r);
                    l
                }
                (true, false) => l,
                (false, true) => r,
                (false, false) => match stack.pop() {
                    Some(p) => p,
                    None => usize::MAX,
                },
            };
        }
        // Boxes bottom-up (children come after their parent in `bin`).
        let mut bb = vec![([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]); bin.len()];
        for i in (0..bin.len()).rev() {
            bb[i] = match bin[i] {
                Bin::Leaf(k) => boxes[k as usize],
                Bin::Inner(l, r) => {
                    let (a, b) = (bb[l], bb[r]);
                    let mut lo = a.0;
                    let mut hi = a.1;
                    for j in 0..3 {
                        lo[j] = lo[j].min(b.0[j]);
                        hi[j] = hi[j].max(b.1[j]);
                    }
                    (lo, hi)
                }
            };
        }
        let mut flat = FlatBvh { nodes: vec![] };
        flat.collapse(&bin, &bb, 0);
        flat
    }

    /// Appends the wide node of binary node `b` and its subtree.
    fn collapse(&mut self, bin: &[Bin], bb: &[(V3, V3)], b: usize) {
        let area = |i: usize| {
            let (lo, hi) = bb[i];
            let e = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
            e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
        };
        let mut kids = vec![b];
        while kids.len() < LANES {
            // Open the inner child with the largest box surface (leaves stay), in place.
            let pick = (0..kids.len())
                .filter(|&i| matches!(bin[kids[i]], Bin::Inner(..)))
                .max_by(|&i, &j| area(kids[i]).total_cmp(&area(kids[j])).then(j.cmp(&i)));
            let Some(i) = pick else { break };
            let Bin::Inner(l, r) = bin[kids[i]] else { unreachable!() };
            kids.splice(i..=i, [l, r]);
        }
        let me = self.nodes.len();
        self.nodes.push(Node {
            lo: [[f64::INFINITY; LANES]; 3],
            hi: [[f64::NEG_INFINITY; LANES]; 3],
            child: [0; LANES],
        });
        for (l, &k) in kids.iter().enumerate() {
            let child = match bin[k] {
                Bin::Leaf(leaf) => LEAF | leaf,
                Bin::Inner(..) => {
                    let id = self.nodes.len() as u32;
                    self.collapse(bin, bb, k);
                    id
                }
            };
            let node = &mut self.nodes[me];
            for j in 0..3 {
                node.lo[j][l] = bb[k].0[j];
                node.hi[j][l] = bb[k].1[j];
            }
            node.child[l] = child;
        }
    }

    /// Appends to `out` the leaves whose box meets the closed box [qlo, qhi], in depth-first
    /// order (the order of parry's `Bvh::intersect_aabb` on the same tree). `stack` is scratch.
    #[inline(always)]
    pub(crate) fn intersect_into(&self, qlo: &V3, qhi: &V3, stack: &mut Vec<u32>, out: &mut Vec<u32>) {
        // Leaves and nodes still to visit; children are pushed last to first, so they pop in order.
        stack.clear();
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            let mut m = n.meets(qlo, qhi);
            while m != 0 {
                let l = 31 - m.leading_zeros() as usize;
                m &= !(1 << l);
                stack.push(n.child[l]);
            }
            // Emit leaves until a node is on top.
            loop {
                let Some(c) = stack.pop() else { return };
                if c & LEAF != 0 {
                    out.push(c & !LEAF);
                } else {
                    node = c as usize;
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::bounding_volume::Aabb;
    use parry3d_f64::math::Vector;
    use parry3d_f64::partitioning::BvhBuildStrategy;

    use crate::scene::test_rng::lcg;

    /// Same leaves in the same order as parry's own query, including boxes that only touch.
    #[test]
    fn reports_what_parry_reports_in_its_order() {
        let mut seed = 11u64;
        for n in [49usize, 64, 65, 500, 3000] {
            let boxes: Vec<(V3, V3)> = (0..n)
                .map(|i| {
                    let c = [10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed)];
                    // Points (zero boxes) and small balls, as the scene's leaves.
                    let r = if i % 3 == 0 { 0.0 } else { 0.3 * lcg(&mut seed) };
                    ([c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + r, c[2] + r])
                })
                .collect();
            let aabbs: Vec<Aabb> = boxes
                .iter()
                .map(|(l, h)| Aabb::new(Vector::new(l[0], l[1], l[2]), Vector::new(h[0], h[1], h[2])))
                .collect();
            let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
            let flat = FlatBvh::new(&bvh, &boxes);
            for q in 0..200 {
                let (qlo, qhi) = if q % 10 == 0 {
                    // A query box touching a leaf's box exactly.
                    let h = boxes[q % n].1;
                    (h, [h[0] + 1.0, h[1] + 1.0, h[2] + 1.0])
                } else {
                    let c = [10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed)];
                    let r = 3.0 * lcg(&mut seed);
                    ([c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + 0.5 * r, c[2] + r])
                };
                let want: Vec<u32> = bvh
                    .intersect_aabb(&Aabb::new(
                        Vector::new(qlo[0], qlo[1], qlo[2]),
                        Vector::new(qhi[0], qhi[1], qhi[2]),
                    ))
                    .collect();
                let mut got = vec![];
                flat.intersect_into(&qlo, &qhi, &mut vec![], &mut got);
                assert_eq!(got, want, "n {n} query {q}");
            }
        }
    }
}
