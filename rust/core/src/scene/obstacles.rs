//! Obstacles and the scene that holds them, with a bounding-volume hierarchy (parry's `Bvh`).
//!
//! Points and spheres are handled analytically (the paper's obstacles are points: this is
//! the hot path); boxes and capsules in closed form too. Convex hulls (parry's hull
//! algorithm) and triangle meshes are parry3d-f64 `TriMesh`es, whose triangle hierarchy
//! selects the triangles a query measures exactly (see [`crate::scene::distance`]).
//! A point cloud is one obstacle whose points are leaves of the scene's hierarchy, so a
//! query near a few of its points never looks at the others.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Mat3, Rotation, Vector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use parry3d_f64::transformation::try_convex_hull;

use crate::error::{check_coordinates, check_finite, Error, Index, Location, Result, MAX_COORDINATE};
use crate::geom::{cross, dot, norm_robust, sub, V3};
use crate::scene::boxes::LeafLanes;
use crate::scene::bvh::FlatBvh;
use crate::scene::distance::{point_segment, segment_box, segment_segment, segment_triangle};
use crate::scene::rounding::{add_up, mul_up, sub_down};

/// One obstacle, in the units of the control points.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// A point (the paper's obstacles).
    Point(V3),
    /// A solid ball.
    Sphere { center: V3, radius: f64 },
    /// A solid box: `rotation` maps box axes to world axes (its columns are the box's axes
    /// in world coordinates), row-major; the identity gives an axis-aligned box.
    Box { center: V3, half_extents: V3, rotation: [[f64; 3]; 3] },
    /// A solid capsule: the points within `radius` of the segment a–b.
    Capsule { a: V3, b: V3, radius: f64 },
    /// The solid convex hull of the points (at least 4, not coplanar).
    ConvexHull { points: Vec<V3> },
    /// A triangle mesh. With `solid`, a closed consistently oriented mesh whose inside counts
    /// as obstacle; otherwise only its surface does.
    Mesh { vertices: Vec<V3>, faces: Vec<[u32; 3]>, solid: bool },
    /// Many points forming one obstacle.
    PointCloud { points: Vec<V3> },
}

/// What a leaf of the hierarchy is.
#[derive(Debug, Clone, Copy)]
pub(crate) enum LeafKind {
    /// A ball, radius 0 for a point.
    Ball { center: V3, radius: f64 },
    /// Index into `Scene::shapes`.
    Shape(u32),
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Leaf {
    pub kind: LeafKind,
    /// The index of the obstacle (in the order given to [`Scene::new`]).
    pub obstacle: u32,
    /// The leaf's box, rounded outward when built: it contains the obstacle exactly.
    pub lo: V3,
    pub hi: V3,
    /// How much a distance to this leaf can round above the truth beyond what the curve's
    /// slack and the threshold's ulps allow for (see [`leaf_rounding`]).
    pub err: f64,
}

/// A leaf's own rounding allowance: [`LEAF_ROUNDING`] ε × its box's largest side.
///
/// A distance from a curve point p to a leaf is computed from differences p − q (q the
/// obstacle's centre, axis end, face or vertex: each one rounding of the exact difference,
/// relative to |p − q|) and then a few products, sums and a root of numbers of that size.
/// For a leaf within the threshold of the curve, |p − q| ≤ the threshold + the leaf's size,
/// and the threshold's part is allowed for by the margin allowance; the size's part is
/// not, and it can be far larger than the curve (a sphere of radius 10¹² whose surface
/// passes a 10-unit curve: its distance rounds by ulps of 10¹², 10⁻⁴). So each leaf carries
/// its own: 0 for a point, a few ulps of the radius for a unit sphere, and nothing grows
/// with the rest of the scene.
fn leaf_rounding(lo: &V3, hi: &V3) -> f64 {
    let side = (0..3).map(|j| hi[j] - lo[j]).fold(0.0f64, f64::max);
    LEAF_ROUNDING * f64::EPSILON * side
}

/// The ulps of its size a leaf's distance may round by: about 2 for a ball (one rounded
/// difference, three squares summed, a root); a box's, capsule's or triangle's closed form
/// takes a few more operations of the same size (rotations, projections, clamped
/// parameters). 16 leaves a factor of 2 to 8 over them.
const LEAF_ROUNDING: f64 = 16.0;

/// A non-analytic-ball obstacle, measured in closed form (see [`crate::scene::distance`]).
pub(crate) enum ShapeEntry {
    /// local = Rᵀ (p − center), R row-major.
    Box {
        center: V3,
        rot: [[f64; 3]; 3],
        half: V3,
    },
    Capsule {
        a: V3,
        b: V3,
        radius: f64,
    },
    /// A triangle surface; parry's TriMesh gives the triangles' hierarchy. `planes`: the
    /// outward face planes (n, n·a) of a convex hull, for its inside test.
    Tris {
        mesh: Box<TriMesh>,
        planes: Option<Vec<(V3, f64)>>,
    },
}

/// Scenes with at most this many leaves are scanned linearly: cheaper than a hierarchy.
pub(crate) const LINEAR_MAX: usize = 48;

/// A fixed set of obstacles with a bounding-volume hierarchy over their leaves.
///
/// # Example
/// ```
/// use opah_core::scene::{Obstacle, Scene};
/// let s = Scene::new(vec![Obstacle::Point([1., 2., 3.]),
///                         Obstacle::Sphere { center: [0.; 3], radius: 1.0 }]).unwrap();
/// assert_eq!(s.len(), 2);
/// assert!(Scene::new(vec![Obstacle::Sphere { center: [0.; 3], radius: -1.0 }]).is_err());
/// ```
pub struct Scene {
    obstacles: Vec<Obstacle>,
    pub(crate) leaves: Vec<Leaf>,
    pub(crate) shapes: Vec<ShapeEntry>,
    pub(crate) bvh: Option<Bvh>,
    /// The same hierarchy, flat and wide, for the clearance's box queries (same leaves, same order).
    pub(crate) flat: Option<FlatBvh>,
    /// Without a hierarchy: the leaf boxes as coordinate arrays, for the clearance's filter.
    pub(crate) lanes: Option<LeafLanes>,
    /// Indices of the shapes that are solid meshes (checked for "curve starts inside").
    pub(crate) solid_meshes: Vec<u32>,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("obstacles", &self.obstacles.len())
            .field("leaves", &self.leaves.len())
            .finish()
    }
}

fn v(p: &V3) -> Vector {
    Vector::new(p[0], p[1], p[2])
}

fn arr(p: Vector) -> V3 {
    [p.x, p.y, p.z]
}

/// `x` (the field `at`) must be finite, > 0 and at most [`MAX_COORDINATE`].
fn positive(at: Location, x: f64) -> Result<()> {
    if !x.is_finite() {
        return Err(Error::non_finite(at, "is not finite").with_value(x));
    }
    if x <= 0.0 {
        return Err(Error::invalid(at, format!("must be > 0, got {x}")));
    }
    if x > MAX_COORDINATE {
        let detail =
            format!("{} = {x:e} exceeds {MAX_COORDINATE:e}: distances would overflow float64", at.arg);
        return Err(Error::invalid(at, detail));
    }
    Ok(())
}

/// Every coordinate of the rows of field `arg` is finite and in range; one point is named
/// by its component (`center[1]`), a list of points by row and column (`points[3, 0]`).
fn finite_rows(arg: &str, rows: &[V3]) -> Result<()> {
    check_coordinates(arg, rows.as_flattened(), if rows.len() == 1 { 1 } else { 3 })
}

fn rotation_of(m: &[[f64; 3]; 3]) -> Result<Rotation> {
    check_finite("rotation", m.as_flattened(), 3)?;
    // Orthonormal with det +1, to a tolerance that admits matrices printed to ~7 digits.
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| m[k][i] * m[k][j]).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            if (d - want).abs() > 1e-6 {
                return Err(Error::invalid("rotation", "must be an orthonormal 3x3 matrix (RᵀR = I)"));
            }
        }
    }
    // Columns of glam's Mat3 are the box axes: m[row][col].
    let mat = Mat3::from_cols(
        Vector::new(m[0][0], m[1][0], m[2][0]),
        Vector::new(m[0][1], m[1][1], m[2][1]),
        Vector::new(m[0][2], m[1][2], m[2][2]),
    );
    if mat.determinant() < 0.0 {
        return Err(Error::invalid("rotation", "must be a rotation (det = +1), not a reflection"));
    }
    Ok(Rotation::from_mat3(&mat).normalize())
}

impl Obstacle {
    fn validate(&self) -> Result<()> {
        match self {
            Obstacle::Point(p) => finite_rows("at", std::slice::from_ref(p)),
            Obstacle::Sphere { center, radius } => {
                finite_rows("center", std::slice::from_ref(center))?;
                positive(Location::new("radius"), *radius)
            }
            Obstacle::Box { center, half_extents, rotation } => {
                finite_rows("center", std::slice::from_ref(center))?;
                for (j, h) in half_extents.iter().enumerate() {
                    positive(Location::new("half_extents").at(Index::Item(j)), *h)?;
                }
                rotation_of(rotation).map(|_| ())
            }
            Obstacle::Capsule { a, b, radius } => {
                finite_rows("a", std::slice::from_ref(a))?;
                finite_rows("b", std::slice::from_ref(b))?;
                positive(Location::new("radius"), *radius)
            }
            Obstacle::ConvexHull { points } => {
                if points.len() < 4 {
                    return Err(Error::degenerate(
                        "points",
                        format!("a convex hull needs ≥ 4 points, got {}", points.len()),
                    ));
                }
                finite_rows("points", points)?;
                if is_flat(points) {
                    return Err(Error::degenerate(
                        "points",
                        "the hull points are coplanar or coincide: no solid",
                    ));
                }
                Ok(())
            }
            Obstacle::Mesh { vertices, faces, .. } => {
                if vertices.len() < 3 || faces.is_empty() {
                    return Err(Error::degenerate(
                        "faces",
                        "the mesh is empty: it needs ≥ 3 vertices and ≥ 1 face",
                    ));
                }
                finite_rows("vertices", vertices)?;
                for (i, f) in faces.iter().enumerate() {
                    if f.iter().any(|&k| k as usize >= vertices.len()) {
                        return Err(Error::invalid(
                            Location::new("faces").at(Index::Row(i)),
                            format!("{f:?} refers to a vertex ≥ {}", vertices.len()),
                        ));
                    }
                }
                Ok(())
            }
            Obstacle::PointCloud { points } => {
                if points.is_empty() {
                    return Err(Error::degenerate("points", "the point cloud is empty"));
                }
                finite_rows("points", points)
            }
        }
    }
}

/// True when the points span less than a solid (relative to their extent): O(n).
fn is_flat(points: &[V3]) -> bool {
    let p0 = points[0];
    let far = |from: &dyn Fn(&V3) -> f64| {
        points.iter().copied().fold((0.0, p0), |m, p| if from(&p) > m.0 { (from(&p), p) } else { m })
    };
    let (size, p1) = far(&|p| norm_robust(&sub(p, &p0)));
    if size == 0.0 {
        return true;
    }
    let e1 = sub(&p1, &p0);
    let (_, p2) = far(&|p| norm_robust(&cross(&e1, &sub(p, &p0))));
    let n = cross(&e1, &sub(&p2, &p0));
    let nn = norm_robust(&n);
    if nn <= 1e-12 * size * size {
        return true;
    }
    let (h, _) = far(&|p| (dot(&n, &sub(p, &p0)) / nn).abs());
    h <= 1e-12 * size
}

fn shape_leaf(shapes: &mut Vec<ShapeEntry>, entry: ShapeEntry, lo: V3, hi: V3, obstacle: u32) -> Leaf {
    shapes.push(entry);
    let err = leaf_rounding(&lo, &hi);
    Leaf { kind: LeafKind::Shape((shapes.len() - 1) as u32), obstacle, lo, hi, err }
}

/// The box [c − e, c + e] rounded outward (e ≥ 0 per axis): the same bits where exact.
fn around(c: &V3, e: &V3) -> (V3, V3) {
    (std::array::from_fn(|j| sub_down(c[j], e[j])), std::array::from_fn(|j| add_up(c[j], e[j])))
}

fn bounds(points: &[V3]) -> (V3, V3) {
    let mut lo = points[0];
    let mut hi = points[0];
    for p in points {
        for j in 0..3 {
            lo[j] = lo[j].min(p[j]);
            hi[j] = hi[j].max(p[j]);
        }
    }
    (lo, hi)
}

fn rot_rows(r: &Rotation) -> [[f64; 3]; 3] {
    let m = Mat3::from_quat(*r);
    let (c0, c1, c2) = (m.x_axis, m.y_axis, m.z_axis);
    [[c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z]]
}

fn ball_leaf(center: V3, radius: f64, obstacle: u32) -> Leaf {
    let (lo, hi) = around(&center, &[radius; 3]);
    let err = leaf_rounding(&lo, &hi);
    Leaf { kind: LeafKind::Ball { center, radius }, obstacle, lo, hi, err }
}

impl Scene {
    /// Validates the obstacles and builds the hierarchy.
    ///
    /// # Errors
    /// Non-positive or non-finite radii and half-extents, NaN coordinates, a non-rotation
    /// matrix, fewer than 4 or coplanar hull points, an empty or degenerate mesh, an empty
    /// cloud: each error names the field, located in its obstacle (`obstacles[i].radius`).
    pub fn new(obstacles: Vec<Obstacle>) -> Result<Scene> {
        let mut leaves = Vec::new();
        let mut shapes = Vec::new();
        let mut solid_meshes = Vec::new();
        for (i, ob) in obstacles.iter().enumerate() {
            let at = |e: Error| e.in_obstacle(i);
            ob.validate().map_err(at)?;
            let oi = i as u32;
            match ob {
                Obstacle::Point(p) => leaves.push(ball_leaf(*p, 0.0, oi)),
                Obstacle::Sphere { center, radius } => leaves.push(ball_leaf(*center, *radius, oi)),
                Obstacle::PointCloud { points } => {
                    leaves.extend(points.iter().map(|p| ball_leaf(*p, 0.0, oi)))
                }
                Obstacle::Box { center, half_extents, rotation } => {
                    let rot = rot_rows(&rotation_of(rotation).map_err(at)?);
                    // The box's AABB: |R| h around the center, every product and sum
                    // rounded up (a rotated box of size 10¹² is off by ulps of 10¹²).
                    let ext: V3 = std::array::from_fn(|j| {
                        (0..3).fold(0.0, |e, k| add_up(e, mul_up(rot[j][k].abs(), half_extents[k])))
                    });
                    let (lo, hi) = around(center, &ext);
                    let e = ShapeEntry::Box { center: *center, rot, half: *half_extents };
                    leaves.push(shape_leaf(&mut shapes, e, lo, hi, oi));
                }
                Obstacle::Capsule { a, b, radius } => {
                    let (lo, hi) = bounds(&[*a, *b]);
                    let lo = std::array::from_fn(|j| sub_down(lo[j], *radius));
                    let hi = std::array::from_fn(|j| add_up(hi[j], *radius));
                    let e = ShapeEntry::Capsule { a: *a, b: *b, radius: *radius };
                    leaves.push(shape_leaf(&mut shapes, e, lo, hi, oi));
                }
                Obstacle::ConvexHull { points } => {
                    let pts: Vec<Vector> = points.iter().map(v).collect();
                    let (hv, hf) = try_convex_hull(&pts)
                        .map_err(|e| at(Error::degenerate("points", format!("no convex hull: {e:?}"))))?;
                    let hv: Vec<V3> = hv.into_iter().map(arr).collect();
                    let centroid = {
                        let n = hv.len() as f64;
                        let s = hv.iter().fold([0.0; 3], |s, p| [s[0] + p[0], s[1] + p[1], s[2] + p[2]]);
                        [s[0] / n, s[1] / n, s[2] / n]
                    };
                    let mut planes = Vec::with_capacity(hf.len());
                    for f in &hf {
                        let (a, b, c) = (hv[f[0] as usize], hv[f[1] as usize], hv[f[2] as usize]);
                        let mut n = cross(&sub(&b, &a), &sub(&c, &a));
                        let l = norm_robust(&n);
                        if l == 0.0 {
                            continue;
                        }
                        n = [n[0] / l, n[1] / l, n[2] / l];
                        if dot(&n, &sub(&centroid, &a)) > 0.0 {
                            n = [-n[0], -n[1], -n[2]];
                        }
                        planes.push((n, dot(&n, &a)));
                    }
                    let (lo, hi) = bounds(&hv);
                    let mesh = TriMesh::new(hv.iter().map(v).collect(), hf).map_err(|e| {
                        at(Error::degenerate("points", format!("parry rejects the hull: {e}")))
                    })?;
                    let e = ShapeEntry::Tris { mesh: Box::new(mesh), planes: Some(planes) };
                    leaves.push(shape_leaf(&mut shapes, e, lo, hi, oi));
                    solid_meshes.push((shapes.len() - 1) as u32);
                }
                Obstacle::Mesh { vertices, faces, solid } => {
                    let pts: Vec<Vector> = vertices.iter().map(v).collect();
                    let degenerate = faces.iter().all(|f| {
                        let (a, b, c) = (pts[f[0] as usize], pts[f[1] as usize], pts[f[2] as usize]);
                        (b - a).cross(c - a).length() == 0.0
                    });
                    if degenerate {
                        return Err(at(Error::degenerate("faces", "every face of the mesh has zero area")));
                    }
                    let flags = if *solid {
                        TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES
                    } else {
                        TriMeshFlags::empty()
                    };
                    let (lo, hi) = bounds(vertices);
                    let mesh = TriMesh::with_flags(pts, faces.clone(), flags).map_err(|e| {
                        at(Error::degenerate("faces", format!("parry rejects the mesh: {e}")))
                    })?;
                    let e = ShapeEntry::Tris { mesh: Box::new(mesh), planes: None };
                    leaves.push(shape_leaf(&mut shapes, e, lo, hi, oi));
                    if *solid {
                        solid_meshes.push((shapes.len() - 1) as u32);
                    }
                }
            }
        }
        let bvh = (leaves.len() > LINEAR_MAX).then(|| {
            let aabbs: Vec<Aabb> = leaves.iter().map(|l| Aabb::new(v(&l.lo), v(&l.hi))).collect();
            Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs)
        });
        let flat = bvh.as_ref().map(|b| {
            let boxes: Vec<(V3, V3)> = leaves.iter().map(|l| (l.lo, l.hi)).collect();
            FlatBvh::new(b, &boxes)
        });
        let lanes = (bvh.is_none() && !leaves.is_empty()).then(|| {
            let boxes: Vec<(V3, V3)> = leaves.iter().map(|l| (l.lo, l.hi)).collect();
            LeafLanes::new(&boxes)
        });
        Ok(Scene { obstacles, leaves, shapes, bvh, flat, lanes, solid_meshes })
    }

    /// The number of obstacles.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// True when the scene has no obstacle.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// The obstacles, in the order given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The number of leaves of the hierarchy (one per point of a cloud, one per other obstacle).
    pub fn leaf_count(&self) -> usize {
        self.leaves.len()
    }

    /// The distance from `p` to obstacle leaf `k` (0 inside a solid; for a mesh or hull the
    /// distance to its surface, see [`Scene::inside_solid_mesh`]).
    #[inline]
    pub(crate) fn leaf_point_distance(&self, k: usize, p: &V3) -> f64 {
        match self.leaves[k].kind {
            LeafKind::Ball { center, radius } => (norm_robust(&sub(p, &center)) - radius).max(0.0),
            LeafKind::Shape(s) => match &self.shapes[s as usize] {
                ShapeEntry::Box { center, rot, half } => {
                    let l = to_local(rot, &sub(p, center));
                    let g = [
                        (l[0].abs() - half[0]).max(0.0),
                        (l[1].abs() - half[1]).max(0.0),
                        (l[2].abs() - half[2]).max(0.0),
                    ];
                    norm_robust(&g)
                }
                ShapeEntry::Capsule { a, b, radius } => (point_segment(p, a, b).0 - radius).max(0.0),
                // parry signs the distance of a point inside an oriented (solid) mesh; the
                // distance to a solid is 0 inside it, as documented.
                ShapeEntry::Tris { mesh, .. } => mesh.distance_to_local_point(v(p), false).max(0.0),
            },
        }
    }

    /// For leaf `k` and segment a–b: (distance from the segment to the leaf, the parameter
    /// u ∈ [0, 1] of the segment point nearest to it), in closed form. `cap` lets a mesh query
    /// skip triangles: a result ≥ `cap` may be reported as `cap` (u is then 0.5).
    #[inline]
    pub(crate) fn leaf_segment_distance(&self, k: usize, a: &V3, b: &V3, cap: f64) -> (f64, f64) {
        match self.leaves[k].kind {
            LeafKind::Ball { center, radius } => {
                let (d, u) = point_segment(&center, a, b);
                ((d - radius).max(0.0), u)
            }
            LeafKind::Shape(s) => match &self.shapes[s as usize] {
                ShapeEntry::Box { center, rot, half } => {
                    segment_box(&to_local(rot, &sub(a, center)), &to_local(rot, &sub(b, center)), half)
                }
                ShapeEntry::Capsule { a: c0, b: c1, radius } => {
                    let (d, u) = segment_segment(a, b, c0, c1);
                    ((d - radius).max(0.0), u)
                }
                ShapeEntry::Tris { mesh, .. } => {
                    let r = if cap.is_finite() { cap.max(0.0) } else { f64::MAX / 4.0 };
                    let (lo, hi) = bounds(&[*a, *b]);
                    let q = Aabb::new(
                        Vector::new(lo[0] - r, lo[1] - r, lo[2] - r),
                        Vector::new(hi[0] + r, hi[1] + r, hi[2] + r),
                    );
                    let (verts, idx) = (mesh.vertices(), mesh.indices());
                    let mut best = (cap, 0.5);
                    for t in mesh.bvh().intersect_aabb(&q) {
                        let f = idx[t as usize];
                        let (p0, p1, p2) =
                            (arr(verts[f[0] as usize]), arr(verts[f[1] as usize]), arr(verts[f[2] as usize]));
                        let d = segment_triangle(a, b, &p0, &p1, &p2);
                        if d.0 < best.0 {
                            best = d;
                        }
                    }
                    best
                }
            },
        }
    }

    /// The solid mesh or hull obstacle containing `p`, if any.
    pub(crate) fn inside_solid_mesh(&self, p: &V3) -> Option<u32> {
        for &s in &self.solid_meshes {
            let inside = match &self.shapes[s as usize] {
                ShapeEntry::Tris { planes: Some(planes), .. } => {
                    planes.iter().all(|(n, off)| dot(n, p) <= *off)
                }
                ShapeEntry::Tris { mesh, planes: None } => mesh.contains_local_point(v(p)),
                _ => false,
            };
            if inside {
                return self
                    .leaves
                    .iter()
                    .find(|l| matches!(l.kind, LeafKind::Shape(k) if k == s))
                    .map(|l| l.obstacle);
            }
        }
        None
    }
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
    use crate::scene::rounding::two_sum;

    #[test]
    fn rejects_bad_input() {
        let bad = [
            Obstacle::Sphere { center: [0.0; 3], radius: 0.0 },
            Obstacle::Sphere { center: [f64::NAN, 0.0, 0.0], radius: 1.0 },
            Obstacle::Box { center: [0.0; 3], half_extents: [1.0, -1.0, 1.0], rotation: IDENTITY },
            Obstacle::Box {
                center: [0.0; 3],
                half_extents: [1.0; 3],
                rotation: [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            },
            Obstacle::ConvexHull {
                points: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]],
            },
            Obstacle::Mesh { vertices: vec![[0.0; 3]; 3], faces: vec![[0, 1, 2]], solid: false },
            Obstacle::Mesh {
                vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                faces: vec![[0, 1, 3]],
                solid: false,
            },
            Obstacle::PointCloud { points: vec![] },
        ];
        for ob in bad {
            let Err(e) = Scene::new(vec![Obstacle::Point([0.0; 3]), ob.clone()]) else {
                panic!("accepted {ob:?}")
            };
            assert!(e.arg().starts_with("obstacles[1]."), "{ob:?}: {e}");
        }
    }

    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    /// The sign of the exact sum of `xs` (Shewchuk's grow-expansion: each step keeps the
    /// sum as non-overlapping parts, exactly; the sign is the largest nonzero part's).
    fn exact_sign(xs: &[f64]) -> f64 {
        let mut e: Vec<f64> = Vec::new();
        for &x in xs {
            let mut q = x;
            let mut next = Vec::with_capacity(e.len() + 1);
            for &p in &e {
                let (s, err) = two_sum(q, p);
                if err != 0.0 {
                    next.push(err);
                }
                q = s;
            }
            next.push(q);
            e = next;
        }
        e.iter().rev().find(|x| **x != 0.0).map_or(0.0, |x| x.signum())
    }

    /// Every leaf box contains its obstacle exactly, rounded outward at any size: a rotated
    /// box's corners c ± Σ_k |R_jk| h_k (each product split exactly by a fused multiply-add),
    /// a sphere's and a capsule's faces, checked with exact sums.
    #[test]
    fn leaf_boxes_contain_their_obstacles_exactly() {
        let mut seed = 41u64;
        let mut rnd = move || crate::scene::test_rng::lcg(&mut seed);
        let mut cut = 0;
        for size in [1.0, 1e8, 1e12, 1e15] {
            for _ in 0..50 {
                // A random rotation from a unit quaternion.
                let q: [f64; 4] = std::array::from_fn(|_| rnd() * 2.0 - 1.0);
                let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                let [w, x, y, z] = q.map(|v| v / n);
                let rotation = [
                    [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
                    [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
                    [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
                ];
                let center: V3 = std::array::from_fn(|_| size * (rnd() - 0.5));
                let half: V3 = std::array::from_fn(|_| size * (0.1 + rnd()));
                let r = size * (0.1 + rnd());
                let s = Scene::new(vec![
                    Obstacle::Box { center, half_extents: half, rotation },
                    Obstacle::Sphere { center, radius: r },
                    Obstacle::Capsule { a: center, b: half, radius: r },
                ])
                .unwrap();
                let ShapeEntry::Box { rot, .. } = &s.shapes[0] else { panic!("a box") };
                let (bx, ball, cap) = (&s.leaves[0], &s.leaves[1], &s.leaves[2]);
                for j in 0..3 {
                    // c_j − lo_j − Σ_k |R_jk| h_k ≥ 0 and hi_j − c_j − Σ_k |R_jk| h_k ≥ 0.
                    let parts = |side: f64, edge: f64| {
                        let mut xs = vec![side * edge, -side * center[j]];
                        for k in 0..3 {
                            let (a, b) = (rot[j][k].abs(), half[k]);
                            let p = a * b;
                            xs.extend([-p, -a.mul_add(b, -p)]);
                        }
                        xs
                    };
                    assert!(exact_sign(&parts(-1.0, bx.lo[j])) >= 0.0, "box lo {j} at {size}");
                    assert!(exact_sign(&parts(1.0, bx.hi[j])) >= 0.0, "box hi {j} at {size}");
                    let ends = [center[j].min(half[j]), center[j].max(half[j])];
                    for (leaf, lo, hi) in [(ball, center[j], center[j]), (cap, ends[0], ends[1])] {
                        assert!(exact_sign(&[lo, -r, -leaf.lo[j]]) >= 0.0, "lo {j} at {size}");
                        assert!(exact_sign(&[leaf.hi[j], -hi, -r]) >= 0.0, "hi {j} at {size}");
                    }
                    // A box face rounded to nearest would have cut the box this often.
                    let plain: f64 = (0..3).map(|k| rot[j][k].abs() * half[k]).sum();
                    cut += (exact_sign(&parts(-1.0, center[j] - plain)) < 0.0) as usize;
                }
            }
        }
        // Rounded to nearest, faces cut the box often: the check can fail.
        assert!(cut > 50, "{cut}");
    }

    #[test]
    fn errors_locate_the_obstacle_and_element() {
        let at = |ob: Obstacle| {
            let e = Scene::new(vec![Obstacle::Point([0.0; 3]), Obstacle::Point([1.0; 3]), ob]).unwrap_err();
            (e.location().cloned().unwrap(), e.to_string())
        };
        let (loc, msg) = at(Obstacle::PointCloud { points: vec![[0.0; 3], [1.0, f64::NAN, 0.0]] });
        assert_eq!((loc.obstacle, loc.arg.as_str(), loc.index), (Some(2), "points", Index::Cell(1, 1)));
        assert_eq!(msg, "obstacles[2].points[1, 1] = NaN is not finite");
        let (loc, msg) =
            at(Obstacle::Box { center: [0.0; 3], half_extents: [1.0, 0.0, 1.0], rotation: IDENTITY });
        assert_eq!((loc.obstacle, loc.index), (Some(2), Index::Item(1)));
        assert_eq!(msg, "obstacles[2].half_extents[1]: must be > 0, got 0");
        let (loc, msg) = at(Obstacle::Sphere { center: [0.0, f64::INFINITY, 0.0], radius: 1.0 });
        assert_eq!(loc.index, Index::Item(1));
        assert_eq!(msg, "obstacles[2].center[1] = inf is not finite");
        let faces = vec![[0, 1, 2], [0, 1, 3]];
        let (loc, msg) = at(Obstacle::Mesh {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            faces,
            solid: false,
        });
        assert_eq!(loc.index, Index::Row(1));
        assert_eq!(msg, "obstacles[2].faces row 1: [0, 1, 3] refers to a vertex ≥ 3");
    }

    #[test]
    fn segment_distances() {
        let s = Scene::new(vec![
            Obstacle::Point([0.0, 1.0, 0.0]),
            Obstacle::Box { center: [0.0, -3.0, 0.0], half_extents: [1.0, 1.0, 1.0], rotation: IDENTITY },
        ])
        .unwrap();
        let (d, u) = s.leaf_segment_distance(0, &[-1.0, 0.0, 0.0], &[1.0, 0.0, 0.0], f64::INFINITY);
        assert!((d - 1.0).abs() < 1e-15 && (u - 0.5).abs() < 1e-15);
        let (d, _) = s.leaf_segment_distance(1, &[-1.0, 0.0, 0.0], &[1.0, 0.0, 0.0], f64::INFINITY);
        assert!((d - 2.0).abs() < 1e-9, "{d}");
        assert!((s.leaf_point_distance(1, &[0.0, 0.0, 0.0]) - 2.0).abs() < 1e-12);
    }
}
