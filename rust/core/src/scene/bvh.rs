//! A flat, wide box hierarchy over the scene's leaves, for the clearance's box queries.
//!
//! parry's `Bvh` builds the tree (its binned build groups nearby leaves); this hierarchy is
//! that binary tree collapsed into nodes of up to [`LANES`] children (each node takes the
//! children of its biggest inner children until it has [`LANES`]), kept in the tree's
//! depth-first order and stored as coordinate arrays. A query tests a node's [`LANES`] child
//! boxes at once with plain compares (two 256-bit compares per axis and bound with AVX2)
//! and visits the children it meets in order. So it reports exactly the leaves whose box
//! meets the query box, in parry's depth-first order, which is what parry's `intersect_aabb`
//! reports, at a fraction of its cost: parry's tree is binary (three times as deep), tests one
//! node per step and iterates through a closure (it was 55 % of a point-cloud margin check).
//! The clearance's results depend on that order (the first leaf found closer than a margin
//! decides), so keeping it keeps them bit for bit.
//!
//! A child's box is the exact minimum and maximum of its leaves' boxes, so a leaf that meets
//! the query is never pruned with its subtree.
//!
//! A query is a chain of dependent steps (a node's boxes, the compares, the mask, the next
//! node), so its cost is latency more than instructions. A margin check's 4 root queries
//! therefore run together ([`FlatBvh::intersect_roots_into`]): one step of each in turn, each
//! on its own stack into its own list, so each list is the one its query gives alone.
//!
//! The node test is picked for the CPU when the hierarchy is built ([`NodeTest`]): AVX2 (two
//! compares per row, the met children packed by a table and a permute) or `wide`'s portable
//! vectors. Both make the same IEEE compares, so the leaves and their order do not depend on
//! the choice. The met children are pushed without a branch per child (valgrind on the
//! 10⁴-point cloud: 25 → 6 mispredicted branches per sample). An AVX-512 test (one compare per
//! row into a mask register, `vpcompressd`) measured slower here than the AVX2 one inlined
//! into the clearance's AVX2 chunk (single-thread CPU time on the cloud, 1.05 against 0.95 µs
//! per sample), like the AVX-512 build of the chunk itself (see `clearance_chunk`).

use parry3d_f64::partitioning::{Bvh, TraversalAction};

use crate::geom::V3;
use wide::f64x4;

use crate::scene::boxes::{LANES, ROOTS, W};

/// A child reference with this bit set is a leaf index; without it, a node index.
const LEAF: u32 = 1 << 31;

/// One node: the boxes of its children as coordinate arrays and their references, the last
/// child in lane 0 (so that pushing the met lanes in lane order pops the children in order).
/// Unused lanes hold the empty box lo = +inf, hi = −inf, which meets no query. Aligned to a
/// cache line, so that no coordinate row straddles two.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
struct Node {
    lo: [[f64; LANES]; 3],
    hi: [[f64; LANES]; 3],
    child: [u32; LANES],
}

/// A node test: bit l of `meets` is set when lane l's box meets the query box (closed
/// boxes). Every implementation makes the same IEEE compares (`lo ≤ qhi` and `hi ≥ qlo` per
/// axis), so they give the same bits; they differ only in the vector width. `push` writes the
/// met lanes' references, in lane order, to the first `m.count_ones()` slots of `dst`.
trait Lanes {
    /// The query box, prepared once per query (e.g. broadcast into registers).
    type Query;
    /// # Safety
    /// The CPU must have the implementation's instruction set.
    unsafe fn query(qlo: &V3, qhi: &V3) -> Self::Query;
    /// # Safety
    /// As [`Lanes::query`].
    unsafe fn meets(n: &Node, q: &Self::Query) -> u32;
    /// # Safety
    /// As [`Lanes::query`].
    unsafe fn push(n: &Node, m: u32, dst: &mut [u32; LANES]);
}

/// Any CPU: `wide`'s 4-lane vectors (SSE2 on x86_64).
struct Portable;

impl Lanes for Portable {
    type Query = [f64x4; 6];

    #[inline(always)]
    unsafe fn query(qlo: &V3, qhi: &V3) -> Self::Query {
        std::array::from_fn(|i| f64x4::splat(if i < 3 { qlo[i] } else { qhi[i - 3] }))
    }

    #[inline(always)]
    unsafe fn meets(n: &Node, q: &Self::Query) -> u32 {
        let mut m = 0;
        for h in 0..LANES / W {
            let mut hit = f64x4::splat(f64::from_bits(u64::MAX));
            for j in 0..3 {
                let row = |r: &[f64; LANES]| f64x4::new(std::array::from_fn(|l| r[h * W + l]));
                hit = hit & row(&n.lo[j]).simd_le(q[3 + j]) & row(&n.hi[j]).simd_ge(q[j]);
            }
            m |= hit.to_bitmask() << (h * W);
        }
        m
    }

    #[inline(always)]
    unsafe fn push(n: &Node, mut m: u32, dst: &mut [u32; LANES]) {
        let mut k = 0;
        while m != 0 {
            // k < m's bit count ≤ LANES, so the mask changes nothing.
            dst[k & (LANES - 1)] = n.child[m.trailing_zeros() as usize];
            m &= m - 1;
            k += 1;
        }
    }
}

/// The node test picked for this CPU when the hierarchy is built (see [`FlatBvh::intersect_into`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum NodeTest {
    Portable,
    /// Two 256-bit compares per row; the met references packed by a table and a permute.
    #[cfg(target_arch = "x86_64")]
    Avx2,
}

impl NodeTest {
    /// The widest test this CPU runs.
    fn detect() -> NodeTest {
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx2") {
                return NodeTest::Avx2;
            }
        }
        NodeTest::Portable
    }

    /// Every test this CPU runs (for the tests).
    #[cfg(test)]
    fn available() -> Vec<NodeTest> {
        let mut v = vec![NodeTest::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx2") {
                v.push(NodeTest::Avx2);
            }
        }
        v
    }
}

/// The x86_64 node test, in `std::arch` intrinsics: `wide` fixes its width when it is
/// compiled (SSE2 for a portable build), so inside the clearance's AVX2 chunk its
/// vectors stayed 128-bit (about 1 K instructions per sample on the 10⁴-point cloud).
#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    use super::{FlatBvh, Lanes, Node, LANES, ROOTS};
    use crate::geom::V3;

    /// For each 8-bit mask, the positions of its set bits in increasing order, one per byte
    /// (the permute indices that pack the met lanes to the front).
    const PACK: [u64; 256] = {
        let mut t = [0u64; 256];
        let mut m = 0;
        while m < 256 {
            let (mut k, mut l) = (0, 0);
            while l < 8 {
                if m & (1 << l) != 0 {
                    t[m] |= (l as u64) << (8 * k);
                    k += 1;
                }
                l += 1;
            }
            m += 1;
        }
        t
    };

    pub(super) struct Avx2;

    impl Lanes for Avx2 {
        type Query = [__m256d; 6];

        #[inline(always)]
        unsafe fn query(qlo: &V3, qhi: &V3) -> Self::Query {
            std::array::from_fn(|i| _mm256_set1_pd(if i < 3 { qlo[i] } else { qhi[i - 3] }))
        }

        #[inline(always)]
        unsafe fn meets(n: &Node, q: &Self::Query) -> u32 {
            let mut m = 0;
            for h in 0..LANES / 4 {
                // SAFETY: 4 of the row's LANES = 8 doubles, from lane 4h.
                let row = |r: &[f64; LANES]| _mm256_loadu_pd(r.as_ptr().add(4 * h));
                let axis = |j: usize| {
                    _mm256_and_pd(
                        _mm256_cmp_pd::<_CMP_LE_OQ>(row(&n.lo[j]), q[3 + j]),
                        _mm256_cmp_pd::<_CMP_GE_OQ>(row(&n.hi[j]), q[j]),
                    )
                };
                let hit = _mm256_and_pd(_mm256_and_pd(axis(0), axis(1)), axis(2));
                m |= (_mm256_movemask_pd(hit) as u32) << (4 * h);
            }
            m
        }

        #[inline(always)]
        unsafe fn push(n: &Node, m: u32, dst: &mut [u32; LANES]) {
            let idx = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(PACK[(m & 0xff) as usize] as i64));
            // SAFETY: 8 u32 read from `child` and written to `dst`, both [u32; 8].
            let kids = _mm256_loadu_si256(n.child.as_ptr().cast());
            _mm256_storeu_si256(dst.as_mut_ptr().cast(), _mm256_permutevar8x32_epi32(kids, idx));
        }
    }

    /// [`FlatBvh::walk`] compiled for AVX2 (the node test's helpers are inlined into it).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2,popcnt")]
    #[inline]
    pub(super) unsafe fn walk_avx2(
        bvh: &FlatBvh,
        qlo: &V3,
        qhi: &V3,
        stack: &mut Vec<u32>,
        out: &mut Vec<u32>,
    ) {
        bvh.walk::<Avx2>(qlo, qhi, stack, out)
    }

    /// [`FlatBvh::walk_roots`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2,popcnt")]
    #[inline]
    pub(super) unsafe fn walk_roots_avx2(
        bvh: &FlatBvh,
        boxes: &[(V3, V3); ROOTS],
        stack: &mut Vec<u32>,
        out: [&mut Vec<u32>; ROOTS],
    ) {
        bvh.walk_roots::<Avx2>(boxes, stack, out)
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
    /// The query stack's length: enough for the deepest path (see [`FlatBvh::walk`]).
    stack_len: usize,
    /// The number of leaves: the most a query reports.
    leaves: usize,
    /// The node test for this CPU.
    test: NodeTest,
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
        let mut flat = FlatBvh { nodes: vec![], stack_len: 0, leaves: boxes.len(), test: NodeTest::detect() };
        let depth = flat.collapse(&bin, &bb, 0);
        // A node at depth d is visited with at most LANES − 1 siblings left on the stack per
        // ancestor, and pushes at most LANES children.
        flat.stack_len = LANES * (depth + 1);
        flat
    }

    /// Appends the wide node of binary node `b` and its subtree; returns the subtree's depth
    /// in wide nodes below it (0 when its children are all leaves).
    fn collapse(&mut self, bin: &[Bin], bb: &[(V3, V3)], b: usize) -> usize {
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
        let mut depth = 0;
        for (i, &k) in kids.iter().enumerate() {
            let child = match bin[k] {
                Bin::Leaf(leaf) => LEAF | leaf,
                Bin::Inner(..) => {
                    let id = self.nodes.len() as u32;
                    depth = depth.max(1 + self.collapse(bin, bb, k));
                    id
                }
            };
            let l = LANES - 1 - i;
            let node = &mut self.nodes[me];
            for j in 0..3 {
                node.lo[j][l] = bb[k].0[j];
                node.hi[j][l] = bb[k].1[j];
            }
            node.child[l] = child;
        }
        depth
    }

    /// Appends to `out` the leaves whose box meets the closed box [qlo, qhi], in depth-first
    /// order (the order of parry's `Bvh::intersect_aabb` on the same tree). `stack` is scratch.
    #[inline(always)]
    pub(crate) fn intersect_into(&self, qlo: &V3, qhi: &V3, stack: &mut Vec<u32>, out: &mut Vec<u32>) {
        self.intersect_with(self.test, qlo, qhi, stack, out)
    }

    /// [`FlatBvh::intersect_into`] with the node test `test` (one this CPU runs).
    #[inline(always)]
    fn intersect_with(&self, test: NodeTest, qlo: &V3, qhi: &V3, stack: &mut Vec<u32>, out: &mut Vec<u32>) {
        match test {
            // SAFETY: `Portable` runs anywhere.
            NodeTest::Portable => unsafe { self.walk::<Portable>(qlo, qhi, stack, out) },
            // SAFETY: `NodeTest::detect` and `available` pick it only when the CPU has AVX2.
            #[cfg(target_arch = "x86_64")]
            NodeTest::Avx2 => unsafe { x86::walk_avx2(self, qlo, qhi, stack, out) },
        }
    }

    /// [`FlatBvh::intersect_into`] for [`ROOTS`] boxes `boxes[j] = (qlo, qhi)` at once, box
    /// j's leaves appended to `out[j]`: each list is the one its own query gives, in its
    /// order. The queries' steps are interleaved, so that one query's node loads and compares
    /// run while another's wait (a single query is a chain of dependent loads).
    #[inline(always)]
    pub(crate) fn intersect_roots_into(
        &self,
        boxes: &[(V3, V3); ROOTS],
        stack: &mut Vec<u32>,
        out: [&mut Vec<u32>; ROOTS],
    ) {
        self.intersect_roots_with(self.test, boxes, stack, out)
    }

    /// [`FlatBvh::intersect_roots_into`] with the node test `test` (one this CPU runs).
    #[inline(always)]
    fn intersect_roots_with(
        &self,
        test: NodeTest,
        boxes: &[(V3, V3); ROOTS],
        stack: &mut Vec<u32>,
        out: [&mut Vec<u32>; ROOTS],
    ) {
        match test {
            // SAFETY: `Portable` runs anywhere.
            NodeTest::Portable => unsafe { self.walk_roots::<Portable>(boxes, stack, out) },
            // SAFETY: `NodeTest::detect` and `available` pick it only when the CPU has AVX2.
            #[cfg(target_arch = "x86_64")]
            NodeTest::Avx2 => unsafe { x86::walk_roots_avx2(self, boxes, stack, out) },
        }
    }

    /// [`FlatBvh::intersect_with`] for the node test `T`.
    ///
    /// # Safety
    /// The CPU must have `T`'s instruction set.
    #[inline(always)]
    unsafe fn walk<T: Lanes>(&self, qlo: &V3, qhi: &V3, stack: &mut Vec<u32>, out: &mut Vec<u32>) {
        let q = T::query(qlo, qhi);
        let stacks = self.stacks(stack, 1);
        let mut c = self.cursor(stacks, 0, out);
        while self.step::<T>(&q, &mut c) {}
        c.finish(out);
    }

    /// [`FlatBvh::intersect_roots_with`] for the node test `T`: a step of each live query in
    /// turn.
    ///
    /// # Safety
    /// The CPU must have `T`'s instruction set.
    #[inline(always)]
    unsafe fn walk_roots<T: Lanes>(
        &self,
        boxes: &[(V3, V3); ROOTS],
        stack: &mut Vec<u32>,
        out: [&mut Vec<u32>; ROOTS],
    ) {
        let [q0, q1, q2, q3] = std::array::from_fn(|j| T::query(&boxes[j].0, &boxes[j].1));
        let [o0, o1, o2, o3] = out;
        let stacks = self.stacks(stack, ROOTS);
        let mut c0 = self.cursor(stacks, 0, o0);
        let mut c1 = self.cursor(stacks, 1, o1);
        let mut c2 = self.cursor(stacks, 2, o2);
        let mut c3 = self.cursor(stacks, 3, o3);
        let (mut l0, mut l1, mut l2, mut l3) = (true, true, true, true);
        while l0 | l1 | l2 | l3 {
            if l0 {
                l0 = self.step::<T>(&q0, &mut c0);
            }
            if l1 {
                l1 = self.step::<T>(&q1, &mut c1);
            }
            if l2 {
                l2 = self.step::<T>(&q2, &mut c2);
            }
            if l3 {
                l3 = self.step::<T>(&q3, &mut c3);
            }
        }
        c0.finish(o0);
        c1.finish(o1);
        c2.finish(o2);
        c3.finish(o3);
    }

    /// `n` query stacks of [`FlatBvh::stack_len`] in `stack`, grown if needed.
    #[inline(always)]
    fn stacks(&self, stack: &mut Vec<u32>, n: usize) -> *mut u32 {
        if stack.len() < n * self.stack_len {
            stack.resize(n * self.stack_len, 0);
        }
        stack.as_mut_ptr()
    }

    /// Query j's cursor: its stack is the j-th of `stacks` (from [`FlatBvh::stacks`]), its
    /// list the end of `out`, with room for every leaf (a query reports each leaf at most
    /// once), so that the walk makes no call: a call would spill the query registers.
    ///
    /// # Safety
    /// `stacks` holds more than j stacks and is not moved while the cursor is used.
    #[inline(always)]
    unsafe fn cursor(&self, stacks: *mut u32, j: usize, out: &mut Vec<u32>) -> Cursor {
        out.reserve(self.leaves);
        Cursor { node: 0, sp: 0, stack: stacks.add(j * self.stack_len), end: out.as_mut_ptr().add(out.len()) }
    }

    /// One step of a query: visits its node (pushes the met children, last to first, so
    /// that they pop in order, without a branch per child where the test packs them with
    /// vector instructions), then emits leaves until a node is on top. False once the
    /// query is finished.
    ///
    /// # Safety
    /// The CPU must have `T`'s instruction set; `c` is a cursor of this hierarchy whose
    /// `out` was not touched since.
    #[inline(always)]
    unsafe fn step<T: Lanes>(&self, q: &T::Query, c: &mut Cursor) -> bool {
        // SAFETY: node references are node indices by construction, and a stack holds at
        // most `stack_len` entries: sp + LANES ≤ stack_len (see `FlatBvh::new`).
        let n = self.nodes.get_unchecked(c.node as usize);
        let m = T::meets(n, q);
        T::push(n, m, &mut *c.stack.add(c.sp).cast::<[u32; LANES]>());
        if m != 0 {
            // Pop the top without waiting for the store just made: it is the highest met
            // lane's child, read from the node.
            c.sp += m.count_ones() as usize - 1;
            let top = *n.child.get_unchecked((31 - m.leading_zeros()) as usize);
            if top & LEAF == 0 {
                c.node = top;
                return true;
            }
            *c.end = top & !LEAF;
            c.end = c.end.add(1);
        }
        loop {
            if c.sp == 0 {
                return false;
            }
            c.sp -= 1;
            let r = *c.stack.add(c.sp);
            if r & LEAF != 0 {
                // SAFETY: fewer leaves than `self.leaves` written: the room reserved.
                *c.end = r & !LEAF;
                c.end = c.end.add(1);
            } else {
                c.node = r;
                return true;
            }
        }
    }
}

/// A query in progress (see [`FlatBvh::step`]): the node to visit next, the query's stack and
/// its depth, and the end of the leaves it reported.
struct Cursor {
    node: u32,
    sp: usize,
    stack: *mut u32,
    end: *mut u32,
}

impl Cursor {
    /// Sets the length of `out`, the list this cursor was made for, to the leaves reported.
    ///
    /// # Safety
    /// `out` is the list given to [`FlatBvh::cursor`], untouched since.
    #[inline(always)]
    unsafe fn finish(&self, out: &mut Vec<u32>) {
        let n = self.end.offset_from(out.as_ptr()) as usize;
        out.set_len(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::bounding_volume::Aabb;
    use parry3d_f64::math::Vector;
    use parry3d_f64::partitioning::BvhBuildStrategy;

    use crate::scene::test_rng::lcg;

    /// `n` seeded leaves in [0, 10]³, as a scene's: every `every`-th a point (a zero box), the
    /// others balls of radius up to `rmax`; with parry's hierarchy of them and its flat copy.
    fn leaves(seed: &mut u64, n: usize, every: usize, rmax: f64) -> (Vec<(V3, V3)>, Bvh, FlatBvh) {
        let boxes: Vec<(V3, V3)> = (0..n)
            .map(|i| {
                let c = [10.0 * lcg(seed), 10.0 * lcg(seed), 10.0 * lcg(seed)];
                let r = if i % every == 0 { 0.0 } else { rmax * lcg(seed) };
                ([c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + r, c[2] + r])
            })
            .collect();
        let aabbs: Vec<Aabb> = boxes
            .iter()
            .map(|(l, h)| Aabb::new(Vector::new(l[0], l[1], l[2]), Vector::new(h[0], h[1], h[2])))
            .collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        let flat = FlatBvh::new(&bvh, &boxes);
        (boxes, bvh, flat)
    }

    /// Same leaves in the same order as parry's own query, including boxes that only touch.
    #[test]
    fn reports_what_parry_reports_in_its_order() {
        let mut seed = 11u64;
        for n in [49usize, 64, 65, 500, 3000] {
            let (boxes, bvh, flat) = leaves(&mut seed, n, 3, 0.3);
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
                for test in NodeTest::available() {
                    let mut got = vec![];
                    flat.intersect_with(test, &qlo, &qhi, &mut vec![], &mut got);
                    assert_eq!(got, want, "n {n} query {q} {test:?}");
                }
            }
        }
    }

    /// The root pieces' queries run together give each box the list parry's own query gives.
    #[test]
    fn queries_together_report_what_parry_reports() {
        let mut seed = 23u64;
        for n in [49usize, 300, 3000] {
            let (boxes, bvh, flat) = leaves(&mut seed, n, 2, 0.2);
            let mut stack = vec![];
            for round in 0..100 {
                // Four boxes of mixed sizes (some meet nothing, some overlap), one of them
                // touching a leaf's box exactly.
                let queries: [(V3, V3); ROOTS] = std::array::from_fn(|j| {
                    if j == round % ROOTS {
                        let h = boxes[(7 * round) % n].1;
                        (h, [h[0] + 0.5, h[1] + 0.5, h[2] + 0.5])
                    } else {
                        let c = [10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed)];
                        let r = [0.01, 0.5, 2.0, 6.0][(round + j) % 4] * lcg(&mut seed);
                        ([c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + 0.5 * r, c[2] + r])
                    }
                });
                for test in NodeTest::available() {
                    // Lists that already hold leaves: the query appends.
                    let mut got: [Vec<u32>; ROOTS] = std::array::from_fn(|j| vec![u32::MAX; j]);
                    flat.intersect_roots_with(test, &queries, &mut stack, got.each_mut());
                    for (j, (qlo, qhi)) in queries.iter().enumerate() {
                        let mut want = vec![u32::MAX; j];
                        want.extend(bvh.intersect_aabb(&Aabb::new(
                            Vector::new(qlo[0], qlo[1], qlo[2]),
                            Vector::new(qhi[0], qhi[1], qhi[2]),
                        )));
                        assert_eq!(got[j], want, "n {n} round {round} box {j} {test:?}");
                    }
                }
            }
        }
    }
}
