//! Signed distance from a segment (a capsule's axis) to a [`Scene`]: negative when the
//! segment enters an obstacle, so a capsule's signed distance is this minus its radius and a
//! penetration keeps its depth instead of reading as 0.
//!
//! Per obstacle, in closed form:
//! - point, ball: |segment − centre| − radius (the exact signed distance of two convex sets:
//!   a capsule and a ball are apart by their axis–centre distance minus both radii);
//! - capsule: segment–segment distance minus its radius (exact, as for balls);
//! - box: outside, the closed-form segment–box distance; inside, minus the penetration depth,
//!   the smallest support of box ⊖ segment over its face normals (the box's 3 axes and the
//!   crosses of each axis with the segment: every face of a box swept by a segment is
//!   parallel to one of them), which is exact for two convex polytopes;
//! - surface mesh (not solid): the distance to its surface (a surface has no inside, so a
//!   segment crossing it is at 0);
//! - solid mesh, convex hull: outside, the distance to the surface; touching or inside, the
//!   depth is not computed and −(half the obstacle's smallest bounding-box extent) is
//!   reported — a lower bound of the signed distance (a point of a solid is no deeper than
//!   that inside its box), flagged as not exact.
//!
//! Every value returned is ≤ the true signed distance and is the true one when `exact`, so the
//! conservative-advancement bounds built on them stay lower bounds.

use crate::geom::{box_distance, cross, dot, norm, sub, V3};
use crate::scene::distance::{point_segment, segment_box, segment_segment};
use crate::scene::obstacles::{LeafKind, Scene, ShapeEntry};

/// The signed distance (scene units) of a segment to the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedDistance {
    /// Negative inside an obstacle; +inf for an empty scene.
    pub value: f64,
    /// The obstacle (index in the scene) that attains it.
    pub obstacle: Option<usize>,
    /// False when `value` is the depth bound of a solid mesh or hull, not its depth.
    pub exact: bool,
}

/// Minus the penetration depth of segment p–q into the box |x_j| ≤ h_j (box frame), or 0 when
/// they do not overlap: −min over the face normals n of box ⊖ segment of its support h(n).
pub(crate) fn segment_box_depth(p: &V3, q: &V3, h: &V3) -> f64 {
    let d = sub(q, p);
    let axes: [V3; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut normals: [V3; 6] = [[0.0; 3]; 6];
    let mut k = 0;
    for e in &axes {
        normals[k] = *e;
        k += 1;
        let c = cross(e, &d);
        let l = norm(&c);
        // A cross of (nearly) parallel vectors is not a face normal (its faces are the axes').
        if l > 1e-12 * norm(&d) && l > 0.0 {
            normals[k] = [c[0] / l, c[1] / l, c[2] / l];
            k += 1;
        }
    }
    let mut depth = f64::INFINITY;
    for n in &normals[..k] {
        let box_support = h[0] * n[0].abs() + h[1] * n[1].abs() + h[2] * n[2].abs();
        let (np, nq) = (dot(n, p), dot(n, q));
        // Overlap of the projections along n and −n: the shorter way out.
        let out_pos = box_support - np.min(nq);
        let out_neg = box_support + np.max(nq);
        depth = depth.min(out_pos).min(out_neg);
    }
    -depth.max(0.0)
}

impl Scene {
    /// The signed distance of leaf `k` to segment a–b (see the module doc): (value, exact).
    fn leaf_signed(&self, k: usize, a: &V3, b: &V3) -> (f64, bool) {
        let leaf = &self.leaves[k];
        match leaf.kind {
            LeafKind::Ball { center, radius } => (point_segment(&center, a, b).0 - radius, true),
            LeafKind::Shape(s) => match &self.shapes[s as usize] {
                ShapeEntry::Capsule { a: c0, b: c1, radius } => {
                    (segment_segment(a, b, c0, c1).0 - radius, true)
                }
                ShapeEntry::Box { center, rot, half } => {
                    let (la, lb) = (to_local(rot, &sub(a, center)), to_local(rot, &sub(b, center)));
                    let d = segment_box(&la, &lb, half).0;
                    if d > 0.0 {
                        (d, true)
                    } else {
                        (segment_box_depth(&la, &lb, half), true)
                    }
                }
                ShapeEntry::Tris { .. } => {
                    let d = self.leaf_segment_distance(k, a, b, f64::INFINITY).0;
                    let solid = self.solid_meshes.contains(&s);
                    if !solid {
                        return (d, true);
                    }
                    if d > 0.0 && self.inside_solid_mesh(a).is_none() {
                        return (d, true);
                    }
                    let half = (0..3).map(|j| 0.5 * (leaf.hi[j] - leaf.lo[j])).fold(f64::INFINITY, f64::min);
                    (-half, false)
                }
            },
        }
    }

    /// The signed distance of segment a–b to the nearest obstacle (see the module doc).
    pub(crate) fn segment_signed_distance(&self, a: &V3, b: &V3) -> SignedDistance {
        let mut best = SignedDistance { value: f64::INFINITY, obstacle: None, exact: true };
        if self.leaves.is_empty() {
            return best;
        }
        let (lo, hi) = seg_box(a, b);
        // A box apart from the segment's box bounds its leaves' (unsigned = signed) distance;
        // a box that meets it bounds nothing (a leaf inside may be entered to any depth).
        let node_bound = |l: &V3, h: &V3| {
            let g = box_distance(&lo, &hi, l, h);
            if g > 0.0 {
                g
            } else {
                f64::NEG_INFINITY
            }
        };
        if let Some(bvh) = &self.bvh {
            let found = bvh.find_best(
                f64::MAX,
                |node, _| {
                    let (l, h) = (node.mins(), node.maxs());
                    node_bound(&[l.x, l.y, l.z], &[h.x, h.y, h.z])
                },
                |leaf, _| Some(self.leaf_signed(leaf as usize, a, b).0),
            );
            if let Some((leaf, _)) = found {
                let (value, exact) = self.leaf_signed(leaf as usize, a, b);
                best = SignedDistance {
                    value,
                    obstacle: Some(self.leaves[leaf as usize].obstacle as usize),
                    exact,
                };
            }
            return best;
        }
        for (k, leaf) in self.leaves.iter().enumerate() {
            if node_bound(&leaf.lo, &leaf.hi) >= best.value {
                continue;
            }
            let (value, exact) = self.leaf_signed(k, a, b);
            if value < best.value {
                best = SignedDistance { value, obstacle: Some(leaf.obstacle as usize), exact };
            }
        }
        best
    }
}

fn seg_box(a: &V3, b: &V3) -> (V3, V3) {
    let mut lo = *a;
    let mut hi = *a;
    for j in 0..3 {
        lo[j] = lo[j].min(b[j]);
        hi[j] = hi[j].max(b[j]);
    }
    (lo, hi)
}

#[inline(always)]
fn to_local(rot: &[[f64; 3]; 3], d: &V3) -> V3 {
    // Rᵀ d: the columns of R are the box axes.
    [
        rot[0][0] * d[0] + rot[1][0] * d[1] + rot[2][0] * d[2],
        rot[0][1] * d[0] + rot[1][1] * d[1] + rot[2][1] * d[2],
        rot[0][2] * d[0] + rot[1][2] * d[1] + rot[2][2] * d[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::obstacles::Obstacle;

    /// Box depth against a brute-force search over separating translations: the smallest
    /// |t| (over a dense set of directions) that moves the segment out of the box.
    #[test]
    fn box_depth_matches_a_direction_search() {
        let h = [0.3, 0.2, 0.5];
        let cases: [(V3, V3); 4] = [
            ([-0.1, 0.0, 0.0], [0.1, 0.05, 0.1]),
            ([0.0, 0.0, -0.4], [0.0, 0.0, 0.4]),
            ([-0.5, 0.1, 0.2], [0.5, -0.1, 0.2]),
            ([0.25, 0.15, 0.0], [0.35, 0.25, 0.0]),
        ];
        for (p, q) in cases {
            let got = -segment_box_depth(&p, &q, &h);
            // Depth along n: how far the segment must move along n to leave the box.
            let mut want = f64::INFINITY;
            let n_dir = 400;
            for i in 0..n_dir {
                for j in 0..n_dir {
                    let th = std::f64::consts::PI * (i as f64 + 0.5) / n_dir as f64;
                    let ph = 2.0 * std::f64::consts::PI * j as f64 / n_dir as f64;
                    let n = [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()];
                    let s = h[0] * n[0].abs() + h[1] * n[1].abs() + h[2] * n[2].abs();
                    want = want.min(s - dot(&n, &p).min(dot(&n, &q)));
                }
            }
            let want = want.max(0.0);
            // The candidate normals are exact; the grid only approaches them from above.
            assert!(got <= want + 1e-12 && want - got < 5e-3, "{p:?}-{q:?}: {got} vs {want}");
        }
        assert_eq!(segment_box_depth(&[1.0, 0.0, 0.0], &[2.0, 0.0, 0.0], &h), 0.0);
    }

    #[test]
    fn penetration_keeps_its_sign() {
        let scene = Scene::new(vec![
            Obstacle::Sphere { center: [0.0, 0.0, 0.0], radius: 0.1 },
            Obstacle::Point([5.0, 0.0, 0.0]),
        ])
        .unwrap();
        let d = scene.segment_signed_distance(&[-1.0, 0.04, 0.0], &[1.0, 0.04, 0.0]);
        assert!((d.value - (0.04 - 0.1)).abs() < 1e-15 && d.obstacle == Some(0) && d.exact);
        let far = scene.segment_signed_distance(&[5.0, 0.5, 0.0], &[5.0, 1.0, 0.0]);
        assert!((far.value - 0.5).abs() < 1e-15 && far.obstacle == Some(1));
    }
}
