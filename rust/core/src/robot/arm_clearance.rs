//! Continuous whole-arm clearance: capsules on the links of a [`Chain`] against a [`Scene`],
//! over a sampled joint motion, certified between the samples.
//!
//! Distances are signed (see `crate::robot::capsule_distance`): a capsule that enters an
//! obstacle has a negative distance, minus its penetration depth, so "distance ≥ margin"
//! decides touching and entering too (a margin holds when the bound is ≥ margin and > 0).
//!
//! The motion between two samples q_i, q_{i+1} is their joint-space interpolation q(s),
//! s ∈ [0, 1]. When the time law's accelerations are bounded by a_j it may leave the
//! interpolation by at most a_j Δt² s (1 − s) / 2 per joint at s (the interpolation error of a
//! C¹ curve with bounded second derivative): a piece [s0, s1] carries the largest of that over
//! the piece (a_j Δt² / 8 only for pieces holding the middle of their interval). Without a
//! bound the interpolation is the path itself (the waypoint laws, with their waypoints).
//!
//! Conservative advancement (Schwarzer, Saha & Latombe 2005): a point of link k moves by at
//! most Σ_j L_jk |Δq_j| when the joints move by Δq, where L_jk bounds the distance from joint
//! j's axis to any point of the capsule in any configuration — the sum of the joint offsets
//! from joint j to link k plus the capsule's farthest point from its frame origin (1 for a
//! prismatic joint). Signed distances are 1-Lipschitz in the moving point, so on a piece
//! [s0, s1] of an interval, with the distances d0, d1 measured at its ends,
//! d(s) ≥ max(d0 − B (s − s0), d1 − B (s1 − s)) ≥ (d0 + d1 − B (s1 − s0)) / 2, B = Σ_j L_jk |Δq_j|.
//! A piece whose bound settles the question needs no further look; otherwise it is split at
//! its midpoint, where the distance is measured. In min mode a piece is split only while the
//! interpolation's part of its bound can still rise by more than the tolerance (the deviation
//! part does not shrink by splitting the interpolation), so the search ends. A cap on the
//! evaluations per capsule bounds the work in every case: pieces left when it is reached keep
//! their (certified, looser) bounds and the result is flagged `capped`.
//!
//! The samples themselves are searched the same way, before any interval: a run of samples
//! i..j is a piecewise path whose movement bound is the sum of its intervals' B, and whose
//! deviation is the largest of its intervals', so the run is settled by the distances at its
//! two end samples or split at its middle sample (measured there). Only the samples near a
//! close approach are measured, not all m × capsules of them; a run of one interval is
//! searched as above. In margin mode the earliest failure in time is the one reported.
//!
//! Capsule–obstacle distances are the scene's closed-form segment distances minus the capsule
//! radius, so the bounds hold up to rounding.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use crate::error::{check_finite, Error, Location, Result};
use crate::geom::norm;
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
    /// Decide whether the signed distance stays ≥ margin (m, ≥ 0) and > 0, stopping at the
    /// first configuration or piece that fails.
    Margin { margin: f64 },
}

/// The largest |joint value| accepted (rad or m): 10⁶ rad is 159 155 turns, beyond any
/// unwrapped joint; larger values lose the precision of sin/cos and of the lever bounds.
pub const MAX_JOINT_MAGNITUDE: f64 = 1e6;

/// The largest |time| accepted (s): 10⁹ s is 31 years; time steps stay far above rounding.
pub const MAX_TIME_MAGNITUDE: f64 = 1e9;

/// The default cap on distance evaluations per capsule for `m` samples: the samples, three
/// subdivisions per interval on average, and 4096 more for a few hard near misses.
pub fn default_max_evaluations(m: usize) -> usize {
    m.saturating_mul(4).saturating_add(4096)
}

/// The clearance of one capsule over the motion. Metres and seconds; distances are signed
/// (negative: the capsule enters an obstacle by that depth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapsuleClearance {
    /// The smallest signed distance measured at a configuration the motion visits (the
    /// samples, and the subdivision points when the path between samples is exact), at
    /// `time`; in margin mode, the first one below the margin (or ≤ 0) when one was found.
    /// +inf for an empty scene.
    pub distance: f64,
    /// Time of `distance`.
    pub time: f64,
    /// The nearest obstacle (index in the scene) at `time`.
    pub obstacle: Option<usize>,
    /// A certified lower bound of the signed distance over the motion — in margin mode,
    /// when `valid` is false, over the motion up to the first failure only.
    pub lower_bound: f64,
    /// Where the search's lowest piece bound lies (the middle of that piece).
    pub bound_time: f64,
    /// Margin mode: `lower_bound` ≥ margin and > 0 (proved clear); min mode: None.
    pub valid: Option<bool>,
    /// The evaluation cap stopped the subdivision: `lower_bound` is certified but may be
    /// further below the minimum than the tolerance (margin mode: `valid` is false).
    pub capped: bool,
    /// False when a depth inside a solid mesh or hull was bounded rather than measured (see
    /// `crate::robot::capsule_distance`).
    pub exact: bool,
    /// Distance evaluations made (samples plus subdivisions).
    pub evaluations: usize,
}

struct Ctx<'a> {
    model: &'a ArmModel,
    scene: &'a Scene,
    to_scene: &'a SceneFrame,
    q_buf: Vec<f64>,
    evaluations: usize,
    exact: bool,
    /// The nearest obstacle of the last distance measured.
    last_obstacle: Option<usize>,
}

impl Ctx<'_> {
    /// Signed distance (m) of capsule c at q, and its nearest obstacle.
    fn distance(&mut self, c: usize, q: &[f64]) -> (f64, Option<usize>) {
        self.evaluations += 1;
        let (a, b) = self.model.capsule_at(c, q);
        let sd = self.scene.segment_signed_distance(&self.to_scene.map(&a), &self.to_scene.map(&b));
        self.exact &= sd.exact;
        self.last_obstacle = sd.obstacle;
        (sd.value * self.to_scene.scale - self.model.capsules[c].radius, sd.obstacle)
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

/// The largest s (1 − s) over [s0, s1]: the deviation of the time law from the interpolation
/// at s is at most a Δt² s (1 − s) / 2 per joint, so a piece away from the middle of its
/// interval carries less of it.
fn deviation_weight(s0: f64, s1: f64) -> f64 {
    if s0 <= 0.5 && 0.5 <= s1 {
        0.25
    } else {
        (s0 * (1.0 - s0)).max(s1 * (1.0 - s1))
    }
}

/// What the search has found so far for one capsule.
struct Search {
    /// Smallest measured distance at a visited configuration: (d, time, obstacle).
    best: (f64, f64, Option<usize>),
    /// Smallest distance measured on the interpolation (samples included), for min mode.
    best_lerp: f64,
    /// Smallest settled piece bound, and the middle of its piece.
    lower: (f64, f64),
    capped: bool,
}

impl Search {
    fn settle(&mut self, lo: f64, time: f64) {
        if lo < self.lower.0 {
            self.lower = (lo, time);
        }
    }

    fn finish(self, ctx: &Ctx<'_>, valid: Option<bool>) -> CapsuleClearance {
        let (lower_bound, bound_time) =
            if self.best.0 < self.lower.0 { (self.best.0, self.best.1) } else { self.lower };
        CapsuleClearance {
            distance: self.best.0,
            time: self.best.1,
            obstacle: self.best.2,
            lower_bound,
            bound_time,
            valid,
            capped: self.capped,
            exact: ctx.exact,
            evaluations: ctx.evaluations,
        }
    }
}

/// Whether a margin is kept by a value: ≥ margin and > 0 (touching is a collision).
#[inline]
fn keeps(value: f64, margin: f64) -> bool {
    value >= margin && value > 0.0
}

/// Whether a piece (or run) with bound `lo` (`lo_lerp` without the deviation) must be split.
/// Min mode splits while the interpolation's bound can still rise by more than the tolerance
/// (its deviation term does not shrink by splitting the interpolation); margin mode while the
/// bound does not keep the margin.
fn needs_split(mode: ArmMode, lo_lerp: f64, lo: f64, search: &Search) -> bool {
    match mode {
        ArmMode::Min { tolerance } => {
            lo_lerp < search.best_lerp - tolerance && lo < search.best.0 - tolerance
        }
        ArmMode::Margin { margin } => !keeps(lo, margin),
    }
}

/// Subdivides one interval (q0 → q1 over [t0, t0 + dt]); in margin mode returns false at the
/// first failure (recorded in `search`).
#[allow(clippy::too_many_arguments)]
fn search_interval(
    ctx: &mut Ctx<'_>,
    c: usize,
    (q0, q1): (&[f64], &[f64]),
    (t0, dt): (f64, f64),
    (d0, d1): (f64, f64),
    qdd_bound: Option<&[f64]>,
    mode: ArmMode,
    max_evaluations: usize,
    search: &mut Search,
    stack: &mut Vec<Piece>,
) -> bool {
    let lever = &ctx.model.lever[c];
    // Movement bound per unit s, and the time law's deviation from the interpolation:
    // at most `dev_full` s (1 − s) (m) at s.
    let speed: f64 = lever.iter().zip(q0.iter().zip(q1)).map(|(l, (a, b))| l * (b - a).abs()).sum();
    let dev_full: f64 = match qdd_bound {
        Some(acc) => lever.iter().zip(acc).map(|(l, a)| l * a * dt * dt / 2.0).sum(),
        None => 0.0,
    };
    let exact_path = dev_full == 0.0;
    stack.clear();
    stack.push(Piece { s0: 0.0, s1: 1.0, d0, d1, depth: 0 });
    while let Some(p) = stack.pop() {
        let w = p.s1 - p.s0;
        let lo_lerp = (0.5 * (p.d0 + p.d1 - speed * w)).min(p.d0).min(p.d1);
        let lo = lo_lerp - dev_full * deviation_weight(p.s0, p.s1);
        let mid_time = t0 + 0.5 * (p.s0 + p.s1) * dt;
        if !needs_split(mode, lo_lerp, lo, search) {
            search.settle(lo, mid_time);
            continue;
        }
        if ctx.evaluations >= max_evaluations || p.depth >= MAX_DEPTH {
            search.capped = true;
            search.settle(lo, mid_time);
            if matches!(mode, ArmMode::Margin { .. }) {
                return false;
            }
            continue;
        }
        let sm = 0.5 * (p.s0 + p.s1);
        let (dm, ob) = ctx.distance_lerp(c, q0, q1, sm);
        let time = t0 + sm * dt;
        search.best_lerp = search.best_lerp.min(dm);
        if exact_path && dm < search.best.0 {
            search.best = (dm, time, ob);
        }
        if let ArmMode::Margin { margin } = mode {
            // The true configuration at sm is within dev_full sm (1 − sm) of the measured one.
            let low = dm - dev_full * sm * (1.0 - sm);
            if !keeps(low, margin) {
                search.settle(low, time);
                return false;
            }
        }
        let depth = p.depth + 1;
        stack.push(Piece { s0: sm, s1: p.s1, d0: dm, d1: p.d1, depth });
        stack.push(Piece { s0: p.s0, s1: sm, d0: p.d0, d1: dm, depth });
    }
    true
}

/// Range maxima of the squared time steps (a sparse table): the deviation of a run of
/// samples is its largest interval's.
struct StepTable {
    levels: Vec<Vec<f64>>,
}

impl StepTable {
    fn new(t: &[f64]) -> Self {
        let base: Vec<f64> = t.windows(2).map(|w| (w[1] - w[0]) * (w[1] - w[0])).collect();
        let mut levels = vec![base];
        let mut width = 1;
        while 2 * width <= levels[0].len() {
            let prev = &levels[levels.len() - 1];
            let next: Vec<f64> = (0..prev.len() - width).map(|i| prev[i].max(prev[i + width])).collect();
            levels.push(next);
            width *= 2;
        }
        StepTable { levels }
    }

    /// The largest Δt² over the intervals i..j (samples i to j, j > i).
    fn max(&self, i: usize, j: usize) -> f64 {
        let n = j - i;
        let k = (usize::BITS - 1 - n.leading_zeros()) as usize;
        let level = &self.levels[k];
        level[i].max(level[j - (1 << k)])
    }
}

/// A run of samples i..j (j > i + 1) with the distances measured at its ends.
struct Run {
    i: usize,
    j: usize,
    di: f64,
    dj: f64,
}

fn run_capsule(
    model: &ArmModel,
    motion: &Motion<'_>,
    (scene, to_scene): (&Scene, &SceneFrame),
    steps: &StepTable,
    mode: ArmMode,
    max_evaluations: usize,
    c: usize,
) -> CapsuleClearance {
    let dof = model.chain.dof();
    let m = motion.t.len();
    let mut ctx = Ctx {
        model,
        scene,
        to_scene,
        q_buf: Vec::with_capacity(dof),
        evaluations: 0,
        exact: true,
        last_obstacle: None,
    };
    let row = |i: usize| &motion.q[i * dof..(i + 1) * dof];
    let mut search = Search {
        best: (f64::INFINITY, motion.t[0], None),
        best_lerp: f64::INFINITY,
        lower: (f64::INFINITY, motion.t[0]),
        capped: false,
    };
    let margin_mode = matches!(mode, ArmMode::Margin { .. });
    if scene.leaves.is_empty() {
        return search.finish(&ctx, margin_mode.then_some(true));
    }
    // A sample is a configuration the motion visits: its distance is measured, not bounded.
    let measure = |ctx: &mut Ctx<'_>, search: &mut Search, i: usize| -> f64 {
        let (d, ob) = ctx.distance(c, row(i));
        if d < search.best.0 {
            search.best = (d, motion.t[i], ob);
        }
        search.best_lerp = search.best_lerp.min(d);
        d
    };
    let d_first = measure(&mut ctx, &mut search, 0);
    if let ArmMode::Margin { margin } = mode {
        if !keeps(d_first, margin) {
            return search.finish(&ctx, Some(false));
        }
    }
    if m == 1 {
        return search.finish(&ctx, margin_mode.then_some(true));
    }
    let d_last = measure(&mut ctx, &mut search, m - 1);
    // Movement bound of the capsule from sample 0 to sample i (prefix sums of B).
    let lever = &model.lever[c];
    let mut reach = Vec::with_capacity(m);
    reach.push(0.0);
    for i in 0..m - 1 {
        let b: f64 =
            lever.iter().zip(row(i).iter().zip(row(i + 1))).map(|(l, (a, b))| l * (b - a).abs()).sum();
        reach.push(reach[i] + b);
    }
    // Deviation per unit Δt²: an interval's a Δt² s (1 − s) / 2 is at most this × Δt² / 4.
    let dev_per_step: f64 = match motion.qdd_bound {
        Some(acc) => lever.iter().zip(acc).map(|(l, a)| l * a / 8.0).sum(),
        None => 0.0,
    };
    // Margin mode: whether a failure was found, and the failing sample's measurement when
    // it was a sample (a failing piece keeps the nearest measurement before it). Runs are
    // taken earliest first, so at a failure every run still waiting is later: they are
    // dropped, and only an earlier failure can replace this one.
    let mut failed = false;
    let mut failing_sample: Option<(f64, f64, Option<usize>)> = None;
    if let ArmMode::Margin { margin } = mode {
        if !keeps(d_last, margin) {
            (failed, failing_sample) = (true, Some((d_last, motion.t[m - 1], ctx.last_obstacle)));
        }
    }
    let mut pieces: Vec<Piece> = Vec::new();
    let mut runs = vec![Run { i: 0, j: m - 1, di: d_first, dj: d_last }];
    while let Some(r) = runs.pop() {
        if r.j == r.i + 1 {
            if let ArmMode::Margin { margin } = mode {
                if !keeps(r.dj, margin) {
                    continue; // ends at the failing sample, the failure already recorded
                }
            }
            let ok = search_interval(
                &mut ctx,
                c,
                (row(r.i), row(r.j)),
                (motion.t[r.i], motion.t[r.j] - motion.t[r.i]),
                (r.di, r.dj),
                motion.qdd_bound,
                mode,
                max_evaluations,
                &mut search,
                &mut pieces,
            );
            if !ok {
                (failed, failing_sample) = (true, None);
                runs.clear();
            }
            continue;
        }
        let lo_lerp = (0.5 * (r.di + r.dj - (reach[r.j] - reach[r.i]))).min(r.di).min(r.dj);
        let lo = lo_lerp - dev_per_step * steps.max(r.i, r.j);
        let mid_time = 0.5 * (motion.t[r.i] + motion.t[r.j]);
        if !needs_split(mode, lo_lerp, lo, &search) {
            search.settle(lo, mid_time);
            continue;
        }
        if ctx.evaluations >= max_evaluations {
            search.capped = true;
            search.settle(lo, mid_time);
            if margin_mode {
                (failed, failing_sample) = (true, None);
                runs.clear();
            }
            continue;
        }
        let k = r.i + (r.j - r.i) / 2;
        let dk = measure(&mut ctx, &mut search, k);
        if let ArmMode::Margin { margin } = mode {
            if !keeps(dk, margin) {
                (failed, failing_sample) = (true, Some((dk, motion.t[k], ctx.last_obstacle)));
                runs.clear();
                runs.push(Run { i: r.i, j: k, di: r.di, dj: dk });
                continue;
            }
        }
        runs.push(Run { i: k, j: r.j, di: dk, dj: r.dj });
        runs.push(Run { i: r.i, j: k, di: r.di, dj: dk });
    }
    if failed {
        if let Some(at) = failing_sample {
            search.best = at;
        }
        return search.finish(&ctx, Some(false));
    }
    let valid = match mode {
        ArmMode::Margin { margin } => Some(keeps(search.lower.0.min(search.best.0), margin)),
        ArmMode::Min { .. } => None,
    };
    search.finish(&ctx, valid)
}

/// The clearance of every capsule of `model` over `motion` (in parallel over capsules; each
/// result depends only on its capsule, so it is the same for any number of threads).
/// `max_evaluations` caps the distance evaluations per capsule (at least the samples are
/// measured; see [`default_max_evaluations`]), so the work is bounded whatever the motion.
///
/// # Errors
/// Shapes that do not match (t (m,), q (m × dof), qdd_bound (dof,)), non-finite values,
/// |q| > [`MAX_JOINT_MAGNITUDE`], |t| > [`MAX_TIME_MAGNITUDE`], times not strictly
/// increasing, a tolerance ≤ 0, a margin that is negative or not finite.
pub fn arm_clearance(
    model: &ArmModel,
    motion: &Motion<'_>,
    scene: &Scene,
    to_scene: &SceneFrame,
    mode: ArmMode,
    max_evaluations: usize,
) -> Result<Vec<CapsuleClearance>> {
    check_motion(model.chain.dof(), motion)?;
    match mode {
        ArmMode::Min { tolerance } if !(tolerance.is_finite() && tolerance > 0.0) => {
            return Err(Error::invalid("tolerance", format!("must be finite and > 0, got {tolerance}")));
        }
        ArmMode::Margin { margin } if !margin.is_finite() => {
            return Err(Error::non_finite("margin", format!("margin = {margin} is not finite")));
        }
        ArmMode::Margin { margin } if margin < 0.0 => {
            return Err(Error::invalid("margin", format!("must be ≥ 0 m, got {margin}")));
        }
        _ => {}
    }
    if !(to_scene.scale.is_finite() && to_scene.scale > 0.0) {
        return Err(Error::invalid("scale", "metres per scene unit must be finite and > 0"));
    }
    let steps = StepTable::new(motion.t);
    Ok((0..model.capsules.len())
        .into_par_iter()
        .map(|c| run_capsule(model, motion, (scene, to_scene), &steps, mode, max_evaluations, c))
        .collect())
}

fn check_motion(dof: usize, motion: &Motion<'_>) -> Result<()> {
    let m = motion.t.len();
    if m == 0 {
        return Err(Error::shape("t", "(m,) with m ≥ 1", "0 samples"));
    }
    if motion.q.len() != m * dof {
        return Err(Error::shape("q", format!("({m}, {dof})"), format!("{} values", motion.q.len())));
    }
    check_finite("t", motion.t, 1)?;
    check_finite("q", motion.q, dof)?;
    if let Some(i) = motion.q.iter().position(|v| v.abs() > MAX_JOINT_MAGNITUDE) {
        return Err(Error::invalid(
            Location::new("q").flat(i, dof),
            format!("exceeds {MAX_JOINT_MAGNITUDE:e} in magnitude (rad or m)"),
        )
        .with_value(motion.q[i]));
    }
    if let Some(i) = motion.t.iter().position(|v| v.abs() > MAX_TIME_MAGNITUDE) {
        return Err(Error::invalid(
            Location::new("t").flat(i, 1),
            format!("exceeds {MAX_TIME_MAGNITUDE:e} s in magnitude"),
        )
        .with_value(motion.t[i]));
    }
    if motion.t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::invalid("t", "times must be strictly increasing"));
    }
    if let Some(acc) = motion.qdd_bound {
        if acc.len() != dof {
            return Err(Error::shape("qdd_bound", format!("({dof},)"), format!("({},)", acc.len())));
        }
        if acc.iter().any(|a| !(a.is_finite() && *a >= 0.0 && *a <= MAX_JOINT_MAGNITUDE)) {
            return Err(Error::invalid(
                "qdd_bound",
                format!("every bound must be finite, ≥ 0 and ≤ {MAX_JOINT_MAGNITUDE:e}"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "arm_clearance_tests.rs"]
mod tests;
