//! Continuous whole-arm clearance: capsules on the links of a [`Chain`] against a [`Scene`],
//! over a sampled joint motion, certified between the samples.
//!
//! The motion between two samples q_i, q_{i+1} is their joint-space interpolation q(s),
//! s ∈ [0, 1]; the time law may leave it by at most ε_j = a_j Δt² / 8 per joint when its
//! accelerations are bounded by a_j (the interpolation error of a C¹ curve with bounded second
//! derivative), which is added to every bound below.
//!
//! Conservative advancement (Schwarzer, Saha & Latombe 2005): a point of link k moves by at
//! most Σ_j L_jk |Δq_j| when the joints move by Δq, where L_jk bounds the distance from joint
//! j's axis to any point of the capsule in any configuration — the sum of the joint offsets
//! from joint j to link k plus the capsule's farthest point from its frame origin (1 for a
//! prismatic joint). Distances are 1-Lipschitz in the moving point, so on a piece [s0, s1]
//! of an interval, with the distances d0, d1 measured at its ends,
//! d(s) ≥ max(d0 − B (s − s0), d1 − B (s1 − s)) ≥ (d0 + d1 − B (s1 − s0)) / 2, B = Σ_j L_jk |Δq_j|.
//! A piece whose bound clears the threshold needs no further look; otherwise it is split at its
//! midpoint, where the distance is measured (that configuration is an upper bound).
//!
//! Capsule–obstacle distances are the scene's closed-form segment distances (see
//! `crate::scene::distance`) minus the capsule radius, so the bounds hold up to rounding.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use crate::error::{check_finite, Error, Result};
use crate::geom::{box_distance, norm};
use crate::robot::{Chain, Frame, JointKind};
use crate::scene::obstacles::Scene;

/// A point or vector (the scene's coordinate rows).
pub use crate::geom::V3;

/// Pieces narrower than 2^-MAX_DEPTH of an interval are not split further.
const MAX_DEPTH: u32 = 40;

/// A capsule on a link: the points within `radius` of the segment a–b in the frame `frame`
/// (0 = base, i = after the i-th moving joint's motion). Metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    pub frame: usize,
    pub a: V3,
    pub b: V3,
    pub radius: f64,
}

/// An arm's chain and its collision capsules, with the lever bounds of conservative advancement.
#[derive(Debug, Clone)]
pub struct ArmModel {
    chain: Chain,
    capsules: Vec<LinkCapsule>,
    /// `lever[c][j]`: bound on the speed of capsule c's points per unit rate of joint j (m/rad;
    /// 1 for a prismatic joint; 0 for joints after the capsule's frame).
    lever: Vec<Vec<f64>>,
}

impl ArmModel {
    /// # Errors
    /// A capsule frame beyond the chain, non-finite or negative numbers, or a prismatic joint
    /// without finite limits before a capsule (its travel is needed for the lever bounds).
    pub fn new(chain: Chain, capsules: Vec<LinkCapsule>) -> Result<ArmModel> {
        let n = chain.dof();
        let mut lever = Vec::with_capacity(capsules.len());
        for (c, cap) in capsules.iter().enumerate() {
            let arg = format!("capsules[{c}]");
            if cap.frame > n {
                return Err(Error::invalid(arg, format!("frame {} is not in 0..={n}", cap.frame)));
            }
            check_finite(&arg, &[cap.a, cap.b].concat(), 3)?;
            if !(cap.radius.is_finite() && cap.radius >= 0.0) {
                return Err(Error::invalid(format!("{arg}.radius"), "must be finite and ≥ 0"));
            }
            let reach = norm(&cap.a).max(norm(&cap.b)) + cap.radius;
            let mut row = vec![0.0; n];
            // Distance bound from joint j's frame origin (on its axis) to the capsule: the
            // offsets of the moving joints j+1..=frame (and their prismatic travel) plus reach.
            for (j, (joint, lever_j)) in chain.joints.iter().zip(row.iter_mut()).enumerate().take(cap.frame) {
                if joint.kind == JointKind::Prismatic {
                    *lever_j = 1.0;
                    continue;
                }
                let mut r = reach;
                for later in &chain.joints[j + 1..cap.frame] {
                    r += later.origin.p.norm();
                    if later.kind == JointKind::Prismatic {
                        let travel = later.lower.abs().max(later.upper.abs());
                        if !travel.is_finite() {
                            return Err(Error::invalid(
                                "joints",
                                "a prismatic joint needs finite limits for the arm clearance bound",
                            ));
                        }
                        r += travel;
                    }
                }
                *lever_j = r;
            }
            lever.push(row);
        }
        Ok(ArmModel { chain, capsules, lever })
    }

    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    pub fn capsules(&self) -> &[LinkCapsule] {
        &self.capsules
    }

    /// The lever bounds (capsules × dof), for tests and reports.
    pub fn lever(&self) -> &[Vec<f64>] {
        &self.lever
    }

    /// Capsule `c`'s segment end points in the base frame at joint positions `q`.
    pub fn capsule_at(&self, c: usize, q: &[f64]) -> (V3, V3) {
        let cap = &self.capsules[c];
        let f = frame_of(&self.chain, q, cap.frame);
        (apply(&f, &cap.a), apply(&f, &cap.b))
    }
}

/// The frame after the k-th moving joint's motion (k = 0: the base), in the base frame.
pub fn frame_of(chain: &Chain, q: &[f64], k: usize) -> Frame {
    let mut f = Frame::identity();
    for (j, &qi) in chain.joints[..k].iter().zip(q) {
        f = f.compose(&j.origin).compose(&j.motion(qi));
    }
    f
}

#[inline]
fn apply(f: &Frame, p: &V3) -> V3 {
    let v = f.r * Vector3::from(*p) + f.p;
    [v[0], v[1], v[2]]
}

/// Base frame → scene coordinates: x_scene = (r x + p) / scale, with `scale` metres per scene
/// unit (a similarity, so distances scale by `scale`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneFrame {
    pub r: Matrix3<f64>,
    pub p: Vector3<f64>,
    pub scale: f64,
}

impl SceneFrame {
    pub fn identity() -> Self {
        SceneFrame { r: Matrix3::identity(), p: Vector3::zeros(), scale: 1.0 }
    }
    #[inline]
    fn map(&self, x: &V3) -> V3 {
        let v = (self.r * Vector3::from(*x) + self.p) / self.scale;
        [v[0], v[1], v[2]]
    }
}

/// A sampled joint motion: times (m,), positions (m × dof, row-major) and, optionally, a
/// bound on each joint's |acceleration| (dof,) for the deviation of the time law from the
/// interpolation between samples.
#[derive(Debug, Clone, Copy)]
pub struct Motion<'a> {
    pub t: &'a [f64],
    pub q: &'a [f64],
    pub qdd_bound: Option<&'a [f64]>,
}

/// What to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmMode {
    /// The certified minimum over the motion, to an absolute tolerance (m).
    Min { tolerance: f64 },
    /// Decide distance ≥ margin (m), stopping at the first configuration closer than it.
    Margin { margin: f64 },
}

/// The clearance of one capsule over the motion. Metres and seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapsuleClearance {
    /// The smallest distance measured (at the interpolated configuration at `time`); in min
    /// mode within tolerance + the time-law deviation of the true minimum. +inf for an empty
    /// scene. In margin mode: the first distance found below the margin, or, when the margin
    /// holds, the smallest distance measured.
    pub distance: f64,
    /// A certified lower bound over the whole motion (margin mode: over the part examined).
    pub lower_bound: f64,
    /// Time of `distance`.
    pub time: f64,
    /// The nearest obstacle (index in the scene) at `time`.
    pub obstacle: Option<usize>,
    /// Margin mode: whether the margin is certified; min mode: None.
    pub valid: Option<bool>,
    /// Distance evaluations made (samples plus subdivisions).
    pub evaluations: usize,
}

/// The distance (scene units) of segment a–b to the scene and the nearest obstacle; 0 when
/// a is inside a solid mesh or hull.
fn segment_scene_distance(scene: &Scene, a: &V3, b: &V3) -> (f64, Option<usize>) {
    if scene.leaves.is_empty() {
        return (f64::INFINITY, None);
    }
    if let Some(ob) = scene.inside_solid_mesh(a) {
        return (0.0, Some(ob as usize));
    }
    let (lo, hi) = seg_box(a, b);
    if let Some(bvh) = &scene.bvh {
        let found = bvh.find_best(
            f64::MAX,
            |node, _| {
                let (l, h) = (node.mins(), node.maxs());
                box_distance(&lo, &hi, &[l.x, l.y, l.z], &[h.x, h.y, h.z])
            },
            |leaf, best| Some(scene.leaf_segment_distance(leaf as usize, a, b, best).0),
        );
        if let Some((leaf, d)) = found {
            return (d, Some(scene.leaves[leaf as usize].obstacle as usize));
        }
    }
    let mut best = (f64::INFINITY, None);
    for (k, leaf) in scene.leaves.iter().enumerate() {
        if box_distance(&lo, &hi, &leaf.lo, &leaf.hi) >= best.0 {
            continue;
        }
        let d = scene.leaf_segment_distance(k, a, b, best.0).0;
        if d < best.0 {
            best = (d, Some(leaf.obstacle as usize));
        }
    }
    best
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

struct Ctx<'a> {
    model: &'a ArmModel,
    scene: &'a Scene,
    to_scene: &'a SceneFrame,
    q_buf: Vec<f64>,
    evaluations: usize,
}

impl Ctx<'_> {
    /// Distance (m) of capsule c at q, and its nearest obstacle.
    fn distance(&mut self, c: usize, q: &[f64]) -> (f64, Option<usize>) {
        self.evaluations += 1;
        let (a, b) = self.model.capsule_at(c, q);
        let (d, ob) = segment_scene_distance(self.scene, &self.to_scene.map(&a), &self.to_scene.map(&b));
        ((d * self.to_scene.scale - self.model.capsules[c].radius).max(0.0), ob)
    }

    fn distance_lerp(&mut self, c: usize, q0: &[f64], q1: &[f64], s: f64) -> (f64, Option<usize>) {
        let mut q = std::mem::take(&mut self.q_buf);
        q.clear();
        q.extend(q0.iter().zip(q1).map(|(a, b)| a + s * (b - a)));
        let out = self.distance(c, &q);
        self.q_buf = q;
        out
    }
}

struct Piece {
    s0: f64,
    s1: f64,
    d0: f64,
    d1: f64,
    depth: u32,
}

fn run_capsule(
    model: &ArmModel,
    motion: &Motion<'_>,
    scene: &Scene,
    to_scene: &SceneFrame,
    mode: ArmMode,
    c: usize,
) -> CapsuleClearance {
    let dof = model.chain.dof();
    let m = motion.t.len();
    let mut ctx = Ctx { model, scene, to_scene, q_buf: Vec::with_capacity(dof), evaluations: 0 };
    let row = |i: usize| &motion.q[i * dof..(i + 1) * dof];
    let lever = &model.lever[c];
    // Distances at the samples: the first upper bounds, and the ends of every interval.
    let mut ds = Vec::with_capacity(m);
    let mut best = (f64::INFINITY, 0.0, None);
    for i in 0..m {
        let (d, ob) = ctx.distance(c, row(i));
        if d < best.0 {
            best = (d, motion.t[i], ob);
        }
        if let ArmMode::Margin { margin } = mode {
            if d < margin {
                return CapsuleClearance {
                    distance: d,
                    lower_bound: d,
                    time: motion.t[i],
                    obstacle: ob,
                    valid: Some(false),
                    evaluations: ctx.evaluations,
                };
            }
        }
        ds.push(d);
    }
    if m == 1 || scene.leaves.is_empty() {
        let valid = matches!(mode, ArmMode::Margin { .. }).then_some(true);
        return CapsuleClearance {
            distance: best.0,
            lower_bound: best.0,
            time: best.1,
            obstacle: best.2,
            valid,
            evaluations: ctx.evaluations,
        };
    }
    let mut lower = f64::INFINITY;
    let mut stack: Vec<Piece> = Vec::new();
    for i in 0..m - 1 {
        let (q0, q1) = (row(i), row(i + 1));
        let dt = motion.t[i + 1] - motion.t[i];
        // Movement bound per unit s, and the time law's deviation from the interpolation.
        let speed: f64 = (0..dof).map(|j| lever[j] * (q1[j] - q0[j]).abs()).sum();
        let dev: f64 = match motion.qdd_bound {
            Some(acc) => (0..dof).map(|j| lever[j] * acc[j] * dt * dt / 8.0).sum(),
            None => 0.0,
        };
        stack.clear();
        stack.push(Piece { s0: 0.0, s1: 1.0, d0: ds[i], d1: ds[i + 1], depth: 0 });
        while let Some(p) = stack.pop() {
            let lo = (0.5 * (p.d0 + p.d1 - speed * (p.s1 - p.s0)) - dev).max(0.0);
            let threshold = match mode {
                ArmMode::Min { tolerance } => best.0 - tolerance,
                ArmMode::Margin { margin } => margin,
            };
            if lo >= threshold || p.depth >= MAX_DEPTH {
                if p.depth >= MAX_DEPTH {
                    if let ArmMode::Margin { .. } = mode {
                        // Undecided at the finest width: report it (conservative).
                        let time = motion.t[i] + 0.5 * (p.s0 + p.s1) * dt;
                        let (_, ob) = ctx.distance_lerp(c, q0, q1, 0.5 * (p.s0 + p.s1));
                        return CapsuleClearance {
                            distance: lo,
                            lower_bound: lo,
                            time,
                            obstacle: ob,
                            valid: Some(false),
                            evaluations: ctx.evaluations,
                        };
                    }
                }
                lower = lower.min(lo);
                continue;
            }
            let sm = 0.5 * (p.s0 + p.s1);
            let (dm, ob) = ctx.distance_lerp(c, q0, q1, sm);
            let time = motion.t[i] + sm * dt;
            if dm < best.0 {
                best = (dm, time, ob);
            }
            if let ArmMode::Margin { margin } = mode {
                if dm < margin {
                    return CapsuleClearance {
                        distance: dm,
                        lower_bound: lower.min(lo),
                        time,
                        obstacle: ob,
                        valid: Some(false),
                        evaluations: ctx.evaluations,
                    };
                }
            }
            let depth = p.depth + 1;
            stack.push(Piece { s0: sm, s1: p.s1, d0: dm, d1: p.d1, depth });
            stack.push(Piece { s0: p.s0, s1: sm, d0: p.d0, d1: dm, depth });
        }
    }
    let valid = matches!(mode, ArmMode::Margin { .. }).then_some(true);
    CapsuleClearance {
        distance: best.0,
        lower_bound: lower.min(best.0),
        time: best.1,
        obstacle: best.2,
        valid,
        evaluations: ctx.evaluations,
    }
}

/// The clearance of every capsule of `model` over `motion` (in parallel over capsules; each
/// result depends only on its capsule, so it is the same for any number of threads).
///
/// # Errors
/// Shapes that do not match (t (m,), q (m × dof), qdd_bound (dof,)), non-finite values, times
/// not strictly increasing, a tolerance ≤ 0 or a non-finite margin.
pub fn arm_clearance(
    model: &ArmModel,
    motion: &Motion<'_>,
    scene: &Scene,
    to_scene: &SceneFrame,
    mode: ArmMode,
) -> Result<Vec<CapsuleClearance>> {
    let dof = model.chain.dof();
    let m = motion.t.len();
    if m == 0 || motion.q.len() != m * dof {
        return Err(Error::shape("q", format!("({m}, {dof})"), format!("{} values", motion.q.len())));
    }
    check_finite("t", motion.t, 1)?;
    check_finite("q", motion.q, dof)?;
    if motion.t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::invalid("t", "times must be strictly increasing"));
    }
    if let Some(acc) = motion.qdd_bound {
        if acc.len() != dof {
            return Err(Error::shape("qdd_bound", format!("({dof},)"), format!("({},)", acc.len())));
        }
        if acc.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
            return Err(Error::invalid("qdd_bound", "every bound must be finite and ≥ 0"));
        }
    }
    match mode {
        ArmMode::Min { tolerance } if !(tolerance.is_finite() && tolerance > 0.0) => {
            return Err(Error::invalid("tolerance", format!("must be finite and > 0, got {tolerance}")));
        }
        ArmMode::Margin { margin } if !margin.is_finite() => {
            return Err(Error::non_finite("margin", format!("margin = {margin} is not finite")));
        }
        _ => {}
    }
    if !(to_scene.scale.is_finite() && to_scene.scale > 0.0) {
        return Err(Error::invalid("scale", "metres per scene unit must be finite and > 0"));
    }
    Ok((0..model.capsules.len())
        .into_par_iter()
        .map(|c| run_capsule(model, motion, scene, to_scene, mode, c))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::sub;
    use crate::robot::gen3;
    use crate::scene::obstacles::Obstacle;

    /// A capsule along the first half of the Gen3 forearm (frame 4) and one at the wrist.
    fn model() -> ArmModel {
        let caps = vec![
            LinkCapsule { frame: 4, a: [0.0, 0.0, -0.02], b: [0.0, -0.19, -0.006], radius: 0.048 },
            LinkCapsule { frame: 7, a: [0.0, 0.0, -0.036], b: [0.0, -0.054, -0.055], radius: 0.047 },
        ];
        ArmModel::new(gen3(), caps).unwrap()
    }

    fn sweep(m: usize) -> (Vec<f64>, Vec<f64>) {
        let q0 = [0.0, 0.26, 3.0, -2.27, 0.0, 0.96, 1.5];
        let q1 = [1.2, 0.6, 3.0, -1.5, 0.4, 0.5, 1.0];
        let t: Vec<f64> = (0..m).map(|i| i as f64 / (m - 1) as f64).collect();
        let q: Vec<f64> = t.iter().flat_map(|&s| (0..7).map(move |j| q0[j] + s * (q1[j] - q0[j]))).collect();
        (t, q)
    }

    /// Every point of a capsule moves no faster than the lever bound allows.
    #[test]
    fn lever_bounds_hold() {
        let m = model();
        let q = [0.3, -0.4, 1.1, 1.2, -0.7, 0.5, 0.2];
        let h = 1e-6;
        for c in 0..2 {
            let (a0, b0) = m.capsule_at(c, &q);
            for j in 0..7 {
                let mut qp = q;
                qp[j] += h;
                let (a1, b1) = m.capsule_at(c, &qp);
                let v = norm(&sub(&a1, &a0)).max(norm(&sub(&b1, &b0))) / h;
                assert!(v <= m.lever[c][j] * (1.0 + 1e-6), "capsule {c} joint {j}: {v} > {}", m.lever[c][j]);
            }
        }
    }

    /// Min mode against dense sampling of the interpolated motion.
    #[test]
    fn min_matches_dense_sampling() {
        let m = model();
        let (t, q) = sweep(11); // coarse samples: the continuous part does the work
        let scene = Scene::new(vec![
            Obstacle::Sphere { center: [0.2, 0.3, 0.5], radius: 0.05 },
            Obstacle::Point([0.45, 0.2, 0.3]),
        ])
        .unwrap();
        let motion = Motion { t: &t, q: &q, qdd_bound: None };
        let tol = 1e-6;
        let got =
            arm_clearance(&m, &motion, &scene, &SceneFrame::identity(), ArmMode::Min { tolerance: tol })
                .unwrap();
        let (td, qd) = sweep(20001);
        for (c, r) in got.iter().enumerate() {
            let mut want = f64::INFINITY;
            for i in 0..td.len() {
                let (a, b) = m.capsule_at(c, &qd[i * 7..(i + 1) * 7]);
                let (d, _) = segment_scene_distance(&scene, &a, &b);
                want = want.min((d - m.capsules[c].radius).max(0.0));
            }
            assert!(r.lower_bound <= want + 1e-12, "{c}: {} > {want}", r.lower_bound);
            assert!(r.distance - r.lower_bound <= tol + 1e-12);
            // Dense samples overestimate the minimum by at most half a step's motion (≈ 1e-4 m).
            assert!(r.distance <= want + tol && want - r.distance < 2e-4, "{c}: {} vs {want}", r.distance);
            assert!(r.distance < 0.3 && r.evaluations > 11, "{c}: not a near miss: {}", r.distance);
        }
    }
}
