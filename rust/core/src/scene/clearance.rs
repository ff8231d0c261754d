//! Certified clearance: the minimum over t ∈ [0, 1] of the distance from a curve to a scene.
//!
//! Branch and bound on pieces [a, b] of the parameter range (docs/design.md §4). On a piece the
//! curve (a polynomial of degree 4) is rewritten in the Bernstein basis of [a, b]; it lies in
//! the hull of those 5 control points, hence within δ of its chord r(a)–r(b), where δ is the
//! smaller of
//! - the largest distance of the inner Bernstein points to the chord (the chord is convex, so
//!   the hull lies within that distance of it), and
//! - (h²/8)·max||r''|| on the piece, with max||r''|| bounded by the Bernstein coefficients
//!   of the quadratic r'' (interpolation error of a C² curve by its chord),
//!
//! plus a rounding slack of 64 ε Σ_k max_j |c_kj| (c the power-form coefficients). So on the
//! piece dist(curve, O) ≥ dist(chord, O) − δ (the lower bound), and the distance of an actual
//! curve point — the one at the parameter of the chord point nearest to O — is an upper
//! bound. Pieces are refined only while their lower bound is below the running minimum minus
//! the tolerance (or, in margin mode, while they straddle the margin). The Bernstein box of
//! a piece skips every obstacle leaf farther than the bound without a query (with the
//! scene's hierarchy when it has many leaves). A margin check's bound is fixed, so its root
//! pieces are set up together: their Bernstein points as lanes of one Taylor shift and,
//! without a hierarchy, their box filters as lanes of one pass over the leaves; each piece
//! gets the same bits and leaves, in the same order, as set up alone.
//! In a batch, a chunk's margin checks with a hierarchy filter the few leaves near all of the
//! chunk's curves instead of walking the hierarchy (`nearby`), with the same lists again.
//!
//! Guarantee (every segment distance is closed-form, see `distance.rs`; rounding is covered
//! by the slack above): the returned `distance` is attained by the curve point `point = r(t)`, so
//! it is ≥ the true minimum, and it exceeds the true minimum by at most `tolerance`
//! (`lower_bound` is a certified lower bound with `distance − lower_bound ≤ tolerance`, less
//! an allowance for the search's own rounding: the box filter's distances are rounded to
//! nearest, and a leaf's distance by ulps of the leaf's own size, `Leaf::err`; the leaf boxes
//! are rounded outward, so they contain their obstacles exactly). A margin check allows for
//! that rounding as well (`certified_margin`): its "valid" holds exactly.
//! The default tolerance is [`DEFAULT_RELATIVE_TOLERANCE`] × the polygon's size.

use multiversion::multiversion;
use rayon::prelude::*;

use crate::cancel::Cancel;
use crate::curve::metrics::check_shapes;
use crate::curve::polygon::{Coefficients, Polygon};
use crate::curve::shape::Domain;
use crate::curve::Curve;
use crate::error::{check_magnitude, Error, Result};
use crate::geom::{box_distance, horner, norm_robust, V3};
use crate::scene::boxes::{BoxFilter, RootFilter, ROOTS};
use crate::scene::bvh::FlatBvh;
use crate::scene::distance::point_segment;
use crate::scene::nearby::Nearby;
use crate::scene::obstacles::{Scene, LINEAR_MAX};
use crate::scene::rounding::{add_up, sub_down};

/// Default absolute tolerance, relative to the polygon's size (largest control-point distance).
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1e-9;

/// Pieces narrower than 2^-MAX_DEPTH are not split further: below that width t itself no
/// longer resolves the piece (float64 has 52 fraction bits).
const MAX_DEPTH: u32 = 52;

/// The most pieces one curve may examine. A certified answer normally takes hundreds; the cap
/// bounds the time of an adversarial one, which then gets a still-certified lower bound and a
/// reported tolerance equal to the gap it reached (see [`Clearance::capped`]).
pub const MAX_PIECES: usize = 1 << 16;

/// The tolerance is raised to at least this many times the rounding slack of the curve's
/// coefficients: below it the upper and lower bounds cannot be brought closer in float64
/// (the slack grows with the coordinates' magnitude, e.g. a plant 10^6 from the origin).
pub const TOLERANCE_FLOOR: f64 = 4.0;

/// `Piece::len` of a piece whose candidate leaves are not yet known (its `start` is then the
/// buffer length to cut back to).
const UNQUERIED: u32 = u32::MAX;
/// `Piece::len` of a root piece of a margin check, whose candidate leaves were found with the
/// other root pieces' (its `start` is then its index among them).
const ROOT: u32 = u32::MAX - 1;

/// In a margin check, a root piece with more candidate leaves than this is split before they
/// are measured (down to 2^-MAX_QUERY_DEPTH of its width).
const CROWDED: usize = 24;
const MAX_QUERY_DEPTH: u32 = 8;

/// Below this many leaves (and without a hierarchy) the whole curve's box filter tests one
/// leaf at a time instead of [`crate::scene::boxes::W`] lanes: measured (instruction counts) on
/// 10 far wall points, the lanes' fixed cost exceeds the tests they save.
const SMALL_SCENE: usize = 16;

/// The most root leaves of a scene without a hierarchy (at most [`LINEAR_MAX`] leaves), rounded
/// up to a power of two: `root_lists` indexes its per-piece lists with a mask.
const ROOT_LIST: usize = LINEAR_MAX.next_power_of_two();

/// The certified minimum distance of one curve to a scene ([`min_distance`]: not minus any
/// tool radius; [`min_clearance`]: less it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// min over t of dist(r(t), scene), attained at `t`; within `tolerance` above the truth.
    pub distance: f64,
    /// A certified lower bound of the true minimum.
    pub lower_bound: f64,
    /// The parameter of the reported nearest curve point.
    pub t: f64,
    /// r(t).
    pub point: V3,
    /// The index of the nearest obstacle; None for an empty scene (distance = +inf).
    pub obstacle: Option<usize>,
    /// What was certified: `distance − lower_bound ≤ tolerance`. The requested tolerance,
    /// raised to what float64 can certify at the coefficients' magnitude
    /// ([`TOLERANCE_FLOOR`] × their rounding slack), or to the gap reached when capped.
    pub tolerance: f64,
    /// True when the work cap [`MAX_PIECES`] stopped the subdivision before the tolerance was
    /// reached: `lower_bound` is still certified, `tolerance` says how far it is.
    pub capped: bool,
}

/// The verdict of a margin check (paper Algorithm 3) on the raw distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginCheck {
    /// True iff the curve is certified to keep distance ≥ threshold from every obstacle.
    pub valid: bool,
    /// Valid: a certified lower bound of the distance, ≥ threshold. Invalid (< threshold):
    /// the distance of the curve point r(t) (the truth is ≤ value); or, when the bracket
    /// closed within the tolerance around the threshold, its lower end (the truth is at most
    /// the tolerance above it); or, when the work cap or the depth limit stopped first, a
    /// certified lower bound only. Treated as invalid: conservative, never a false "clear".
    /// The search allows for its own rounding (a few ulps of the threshold, the curve and the
    /// scene's coordinates), so a distance that close above the threshold is invalid too.
    pub value: f64,
    /// Invalid: the parameter of the offending point; valid: NaN.
    pub t: f64,
    /// Invalid: the obstacle that blocks; valid: None.
    pub obstacle: Option<usize>,
}

#[derive(Clone, Copy)]
struct Piece {
    a: f64,
    b: f64,
    depth: u32,
    start: u32,
    len: u32,
}

/// Scratch space reused across the samples of one thread.
pub struct Workspace {
    stack: Vec<Piece>,
    buf: Vec<u32>,
    /// The hierarchy query's stack.
    query: Vec<u32>,
    /// The work cap; [`MAX_PIECES`] (a smaller one lets the tests reach it).
    max_pieces: usize,
    /// A margin check's root pieces: their Bernstein data and candidate lists in `buf`.
    roots: RootGeos,
    lists: [(u32, u32); ROOTS],
    /// `root_lists`' per-piece lists before they are appended to `buf`.
    root_scratch: [[u32; ROOT_LIST]; ROOTS],
    /// With a hierarchy, the root pieces' leaves (`root_queries`), copied to `buf` when the
    /// piece is reached; `roots_found` says whether this sample's are there.
    root_found: [Vec<u32>; ROOTS],
    roots_found: bool,
    /// Whether the last margin check with a hierarchy reached its last root piece: then the
    /// next one queries its root pieces together (see `root_queries`).
    reached_last_root: bool,
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace {
            stack: Vec::new(),
            buf: Vec::new(),
            query: Vec::new(),
            max_pieces: MAX_PIECES,
            roots: RootGeos::default(),
            lists: [(0, 0); ROOTS],
            root_scratch: [[0; ROOT_LIST]; ROOTS],
            root_found: Default::default(),
            roots_found: false,
            reached_last_root: true,
        }
    }
}

impl Workspace {
    pub fn new() -> Self {
        Self::default()
    }

    /// A workspace whose work cap is `max_pieces` instead of [`MAX_PIECES`].
    pub fn with_max_pieces(max_pieces: usize) -> Self {
        Workspace { max_pieces: max_pieces.max(1), ..Self::default() }
    }

    /// The largest number of leaf indices held at once so far (memory is O(depth × leaves)).
    pub fn buffer_capacity(&self) -> usize {
        self.buf.capacity()
    }
}

/// A piece [a, b] of the curve in the Bernstein basis of the piece: its 5 control points,
/// the 3 Bernstein coefficients of its second derivative, and the box of the control points.
/// The chord deviation bound [`Geo::delta`] (3 point–segment distances and 3 norms) is computed
/// only for pieces that have a leaf left to measure: most pieces are decided by their box.
#[derive(Clone, Copy, Default)]
struct Geo {
    bz: [V3; 5],
    dd: [V3; 3],
    lo: V3,
    hi: V3,
}

impl Geo {
    /// The chord's ends r(a), r(b).
    #[inline(always)]
    fn chord(&self) -> (&V3, &V3) {
        (&self.bz[0], &self.bz[4])
    }

    /// δ: the curve on the piece lies within δ of its chord (see the module docs).
    #[inline(always)]
    fn delta(&self, slack: f64) -> f64 {
        let (pa, pb) = self.chord();
        let mut hull_dev: f64 = 0.0;
        for bi in &self.bz[1..4] {
            hull_dev = hull_dev.max(point_segment(bi, pa, pb).0);
        }
        let dd = &self.dd;
        let rss = norm_robust(&dd[0]).max(norm_robust(&dd[1])).max(norm_robust(&dd[2]));
        hull_dev.min(0.125 * rss) + slack
    }
}

/// The Bernstein points of r on [a, b], its second derivative's and the piece's box.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index arithmetic across rows k and k + 1
fn geo(c: &Coefficients, a: f64, b: f64) -> Geo {
    let h = b - a;
    // Taylor shift to a (synthetic division), then scale: d_k = h^k r^(k)(a)/k!.
    let mut q = *c;
    for i in 0..4 {
        for k in (i..4).rev() {
            for j in 0..3 {
                q[k][j] += a * q[k + 1][j];
            }
        }
    }
    let mut hk = 1.0;
    for qk in q.iter_mut() {
        for x in qk.iter_mut() {
            *x *= hk;
        }
        hk *= h;
    }
    let mut g = Geo::default();
    geo_from_shifted(&q, &mut g);
    g
}

/// A piece's Bernstein points, its second derivative's Bernstein coefficients and its box,
/// from the Taylor-shifted and scaled coefficients `d` (d_k = h^k r^(k)(a)/k!).
#[inline(always)]
fn geo_from_shifted(d: &[[f64; 3]; 5], geo: &mut Geo) {
    let Geo { bz, dd, lo, hi } = geo;
    for j in 0..3 {
        let (b, e) = bernstein_of([d[0][j], d[1][j], d[2][j], d[3][j], d[4][j]]);
        for i in 0..5 {
            bz[i][j] = b[i];
        }
        for i in 0..3 {
            dd[i][j] = e[i];
        }
    }
    *lo = bz[0];
    *hi = bz[0];
    for bi in &bz[1..] {
        for j in 0..3 {
            (lo[j], hi[j]) = widen(lo[j], hi[j], bi[j]);
        }
    }
}

/// One coordinate's Bernstein points and second-derivative Bernstein coefficients on the
/// piece, from its shifted and scaled coefficients d_0..d_4.
#[inline(always)]
fn bernstein_of(d: [f64; 5]) -> ([f64; 5], [f64; 3]) {
    let [d0, d1, d2, d3, d4] = d;
    let b = [
        d0,
        d0 + 0.25 * d1,
        d0 + 0.5 * d1 + d2 / 6.0,
        d0 + 0.75 * d1 + 0.5 * d2 + 0.25 * d3,
        d0 + d1 + d2 + d3 + d4,
    ];
    // d²r/ds² = 2d2 + 6d3 s + 12d4 s², in the quadratic Bernstein basis of [0, 1].
    let (p0, p1, p2) = (2.0 * d2, 6.0 * d3, 12.0 * d4);
    (b, [p0, p0 + 0.5 * p1, p0 + p1 + p2])
}

/// The bounds (lo, hi) widened to x. Plain compares, not the NaN-aware min and max (the
/// points are finite): they can differ only in the sign of a zero bound, and every use of
/// the box is insensitive to it (compares, and gaps that are squared or compared).
#[inline(always)]
fn widen(lo: f64, hi: f64, x: f64) -> (f64, f64) {
    (if x < lo { x } else { lo }, if x > hi { x } else { hi })
}

/// A margin check's [`ROOTS`] root pieces in the layout of [`geo_roots`]'s lanes
/// (`bz[i][j][l]` is coordinate j of Bernstein point i of piece l): [`RootFilter`] reads the
/// boxes as they are, and a piece's [`Geo`] is gathered only when it has leaves to measure.
#[derive(Clone, Copy, Default)]
struct RootGeos {
    bz: [[[f64; ROOTS]; 3]; 5],
    dd: [[[f64; ROOTS]; 3]; 3],
    lo: [[f64; ROOTS]; 3],
    hi: [[f64; ROOTS]; 3],
}

impl RootGeos {
    /// Piece l's [`Geo`].
    #[inline(always)]
    fn geo(&self, l: usize) -> Geo {
        let mut g = Geo::default();
        for j in 0..3 {
            for i in 0..5 {
                g.bz[i][j] = self.bz[i][j][l];
            }
            for i in 0..3 {
                g.dd[i][j] = self.dd[i][j][l];
            }
            g.lo[j] = self.lo[j][l];
            g.hi[j] = self.hi[j][l];
        }
        g
    }

    /// Piece l's box (lo, hi): [`RootGeos::geo`]'s, without gathering the rest.
    #[inline(always)]
    fn bounds(&self, l: usize) -> (V3, V3) {
        (std::array::from_fn(|j| self.lo[j][l]), std::array::from_fn(|j| self.hi[j][l]))
    }
}

/// [`geo`] of the [`ROOTS`] root pieces [i/ROOTS, (i+1)/ROOTS], side by side: the same
/// operations in the same order per piece (so the same bits), with the pieces as lanes.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index arithmetic across rows k and k + 1, lanes l
fn geo_roots(c: &Coefficients, out: &mut RootGeos) {
    let n = ROOTS as f64;
    let a: [f64; ROOTS] = std::array::from_fn(|i| i as f64 / n);
    let b: [f64; ROOTS] = std::array::from_fn(|i| (i + 1) as f64 / n);
    let mut q = [[[0.0; ROOTS]; 3]; 5];
    for k in 0..5 {
        for j in 0..3 {
            q[k][j] = [c[k][j]; ROOTS];
        }
    }
    for i in 0..4 {
        for k in (i..4).rev() {
            for j in 0..3 {
                for l in 0..ROOTS {
                    q[k][j][l] += a[l] * q[k + 1][j][l];
                }
            }
        }
    }
    let mut hk = [1.0; ROOTS];
    for qk in q.iter_mut() {
        for x in qk.iter_mut() {
            for l in 0..ROOTS {
                x[l] *= hk[l];
            }
        }
        for l in 0..ROOTS {
            hk[l] *= b[l] - a[l];
        }
    }
    // `geo_from_shifted`'s tail, lane by lane.
    let RootGeos { bz, dd, lo, hi } = out;
    for j in 0..3 {
        for l in 0..ROOTS {
            let (b, e) = bernstein_of([q[0][j][l], q[1][j][l], q[2][j][l], q[3][j][l], q[4][j][l]]);
            for i in 0..5 {
                bz[i][j][l] = b[i];
            }
            for i in 0..3 {
                dd[i][j][l] = e[i];
            }
        }
        lo[j] = bz[0][j];
        hi[j] = bz[0][j];
        for bi in &bz[1..] {
            for l in 0..ROOTS {
                (lo[j][l], hi[j][l]) = widen(lo[j][l], hi[j][l], bi[j][l]);
            }
        }
    }
}

/// A box holding every curve of `polygon` with λ in the smallest box holding `shapes`' rows,
/// and every box a margin check makes of a piece of one (a piece's Bernstein points lie in the
/// hull of the curve's, and the curve's are affine in λ); None if not finite.
///
/// The bounds are those of each Bernstein point over the λ box (interval arithmetic on the
/// affine parts), widened by 1e-9 × the coefficients' magnitude: far more than the rounding
/// of either computation (a few ε of it), so that a piece's computed box stays inside.
fn family_box(polygon: &Polygon, shapes: &[[f64; 3]]) -> Option<(V3, V3)> {
    let mut lam = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for s in shapes {
        for (r, &v) in lam.iter_mut().zip(s) {
            *r = widen(r.0, r.1, v);
        }
    }
    let (base, terms) = polygon.affine_parts();
    let column = |c: &Coefficients, j: usize| std::array::from_fn(|k| c[k][j]);
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    let mut mag = [0.0f64; 5];
    for j in 0..3 {
        let (b, _) = bernstein_of(column(base, j));
        let t: [[f64; 5]; 3] = std::array::from_fn(|s| bernstein_of(column(&terms[s], j)).0);
        for i in 0..5 {
            let (mut l, mut h) = (b[i], b[i]);
            for s in 0..3 {
                let (x, y) = (lam[s].0 * t[s][i], lam[s].1 * t[s][i]);
                l += x.min(y);
                h += x.max(y);
            }
            (lo[j], hi[j]) = (lo[j].min(l), hi[j].max(h));
        }
        for (k, m) in mag.iter_mut().enumerate() {
            let reach =
                (0..3).map(|s| lam[s].0.abs().max(lam[s].1.abs()) * terms[s][k][j].abs()).sum::<f64>();
            *m = m.max(base[k][j].abs() + reach);
        }
    }
    let pad = 1e-9 * mag.iter().sum::<f64>();
    let lo = lo.map(|x| x - pad);
    let hi = hi.map(|x| x + pad);
    (lo.iter().chain(&hi).all(|x| x.is_finite())).then_some((lo, hi))
}

fn slack_of(c: &Coefficients) -> f64 {
    let mag: f64 = c.iter().map(|ck| ck.iter().fold(0.0f64, |m, x| m.max(x.abs()))).sum();
    64.0 * f64::EPSILON * mag
}

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Min,
    Margin(f64),
}

struct Best {
    upper: f64,
    t: f64,
    point: V3,
    obstacle: Option<usize>,
}

enum Outcome {
    Done { best: Best, lower: f64, tol: f64, capped: bool },
    Invalid { value: f64, t: f64, obstacle: Option<usize> },
}

/// The initial pieces. Measured (benches/compare_clearance.py): a margin check is fastest
/// from 4, splitting a crowded root piece before measuring its leaves; the exact minimum
/// with a hierarchy from 16 (smaller boxes inflated by the running minimum select fewer
/// leaves), without that splitting (the running minimum keeps every piece crowded).
fn initial_pieces(scene: &Scene, mode: Mode) -> usize {
    match (mode, scene.bvh.is_some()) {
        (Mode::Min, true) => 16,
        // A margin check's root pieces are set up together (`geo_roots`, `root_lists`).
        (Mode::Margin(_), _) => ROOTS,
        (Mode::Min, false) => 4,
    }
}

/// Nearest leaf to `p` (distance, leaf), through the hierarchy or linearly.
fn nearest_leaf(scene: &Scene, p: &V3) -> (f64, usize) {
    if let Some(bvh) = &scene.bvh {
        let found = bvh.find_best(
            f64::MAX,
            |node, _| {
                let (lo, hi) = (node.mins(), node.maxs());
                box_distance(&[lo.x, lo.y, lo.z], &[hi.x, hi.y, hi.z], p, p)
            },
            |leaf, _| Some(scene.leaf_point_distance(leaf as usize, p)),
        );
        if let Some((leaf, d)) = found {
            return (d, leaf as usize);
        }
    }
    let mut best = (f64::INFINITY, 0);
    for k in 0..scene.leaves.len() {
        let d = scene.leaf_point_distance(k, p);
        if d < best.0 {
            best = (d, k);
        }
    }
    best
}

/// The distance a leaf must come within to matter: the running minimum less the tolerance (the
/// exact minimum, falling as pieces are measured) or the fixed margin (a margin check).
#[inline(always)]
fn threshold(mode: Mode, best: &Best, tol: f64) -> f64 {
    match mode {
        Mode::Min => best.upper - tol,
        Mode::Margin(thr) => thr,
    }
}

/// What is decided before any piece is measured (`Err`): an empty scene, a curve starting
/// inside a solid mesh. Else the first bound (`Ok`): for the exact minimum the nearest leaves
/// of r(0), r(½) and r(1), so that the box filter drops far leaves at once.
#[inline(always)]
fn first_bound(c: &Coefficients, scene: &Scene, mode: Mode, tol: f64) -> std::result::Result<Best, Outcome> {
    let mut best = Best { upper: f64::INFINITY, t: 0.0, point: c[0], obstacle: None };
    if scene.leaves.is_empty() {
        return Err(Outcome::Done { best, lower: f64::INFINITY, tol, capped: false });
    }
    // A curve starting inside a solid mesh is at distance 0 (elsewhere the surface distance
    // is the solid distance: entering the mesh means crossing its surface).
    if let Some(ob) = scene.inside_solid_mesh(&c[0]) {
        if let Mode::Margin(thr) = mode {
            if thr > 0.0 {
                return Err(Outcome::Invalid { value: 0.0, t: 0.0, obstacle: Some(ob as usize) });
            }
        }
        best = Best { upper: 0.0, t: 0.0, point: c[0], obstacle: Some(ob as usize) };
        return Err(Outcome::Done { best, lower: 0.0, tol, capped: false });
    }
    if mode == Mode::Min {
        for t in [0.0, 0.5, 1.0] {
            let p = horner(c, t);
            let (d, k) = nearest_leaf(scene, &p);
            if d < best.upper {
                best = Best { upper: d, t, point: p, obstacle: Some(scene.leaves[k].obstacle as usize) };
            }
        }
    }
    Ok(best)
}

/// Without a hierarchy: the leaves near the whole curve's Bernstein box, kept once at the start
/// of the (cleared) `ws.buf`, so that the root pieces scan only those. Returns their number.
#[inline(always)]
fn near_curve(c: &Coefficients, scene: &Scene, thr: f64, ws: &mut Workspace, lower: &mut f64) -> usize {
    // Only its box is used. On [0, 1] the Taylor shift (by 0) and the scaling (by 1) can
    // change only the sign of a zero, which no use of a box sees: they are skipped.
    let mut g = Geo::default();
    geo_from_shifted(c, &mut g);
    let mut filter = BoxFilter::new(thr);
    if scene.leaves.len() < SMALL_SCENE {
        // A few leaves, mostly far: one well-predicted test each costs less than the
        // lanes' fixed overhead (the same verdicts, see `BoxFilter::near_into`).
        for (k, leaf) in scene.leaves.iter().enumerate() {
            if !filter.far(&g.lo, &g.hi, &leaf.lo, &leaf.hi) {
                ws.buf.push(k as u32);
            }
        }
    } else if let Some(lanes) = &scene.lanes {
        filter.near_into(&g.lo, &g.hi, lanes, &mut ws.buf);
    }
    *lower = lower.min(filter.nearest_far());
    ws.buf.len()
}

/// The initial pieces, pushed on `ws.stack`. A margin check's threshold is fixed, so the root
/// pieces' candidates are found all at once, before any piece is measured (see `root_lists`);
/// the exact minimum's bound falls as pieces are measured, so each root piece is queried only
/// when it is reached.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn root_pieces(
    c: &Coefficients,
    scene: &Scene,
    mode: Mode,
    ws: &mut Workspace,
    near: Option<&Nearby>,
    base: usize,
    root_len: usize,
    lower: &mut f64,
) {
    let eager = match mode {
        Mode::Margin(thr) => {
            geo_roots(c, &mut ws.roots);
            match &scene.flat {
                Some(flat) => {
                    // Together only when the last sample needed all of them: a sample decided
                    // on an early piece (a cluttered scene) would pay for the later ones.
                    // Either way each piece gets the same leaves in the same order.
                    ws.roots_found = ws.reached_last_root;
                    ws.reached_last_root = false;
                    if ws.roots_found {
                        root_queries(flat, near, thr, ws);
                    }
                }
                None => *lower = lower.min(root_lists(scene, thr, ws, root_len)),
            }
            true
        }
        Mode::Min => false,
    };
    let n0 = initial_pieces(scene, mode);
    for i in (0..n0).rev() {
        let (a, b) = (i as f64 / n0 as f64, (i + 1) as f64 / n0 as f64);
        let len = if eager { ROOT } else { UNQUERIED };
        // An unqueried piece's `start` is where the buffer is cut back to; a root piece's, its
        // index.
        let start = if eager { i as u32 } else { base as u32 };
        ws.stack.push(Piece { a, b, depth: 0, start, len });
    }
}

/// A queried piece's candidate leaves: found (their range in `ws.buf`), or, for a crowded
/// piece of a margin check with a hierarchy, its halves pushed to be queried instead.
enum Query {
    Found(u32, u32),
    Split,
}

/// The candidate leaves of a root piece or of a half of a crowded one (box `blo`–`bhi`), found
/// only now so that a sample decided on an earlier piece never pays for the later ones, and
/// with the latest threshold `thr` (or, for a margin check's root pieces, found together
/// beforehand with the same box: see `root_queries`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn query_piece(
    scene: &Scene,
    mode: Mode,
    p: &Piece,
    (blo, bhi): (&V3, &V3),
    thr: f64,
    (base, root_len): (usize, usize),
    ws: &mut Workspace,
    near: Option<&Nearby>,
    lower: &mut f64,
) -> Query {
    let root = p.len == ROOT;
    let root_index = p.start as usize;
    let cut = if root { base as u32 } else { p.start };
    let start = ws.buf.len();
    if let Some(flat) = &scene.flat {
        ws.reached_last_root |= root && root_index == ROOTS - 1;
        if root && ws.roots_found {
            ws.buf.extend_from_slice(&ws.root_found[root_index]);
        } else {
            let (qlo, qhi) = inflate(blo, bhi, thr);
            match near {
                Some(near) => near.intersect_into(&qlo, &qhi, &mut ws.buf),
                None => flat.intersect_into(&qlo, &qhi, &mut ws.query, &mut ws.buf),
            }
        }
        // Leaves outside the inflated box are at least `thr` away (L∞ ≤ Euclidean).
        *lower = lower.min(thr);
    } else {
        let mut filter = BoxFilter::new(thr);
        ws.buf.resize(start + root_len, 0);
        let mut found = start;
        for idx in 0..root_len {
            let k = ws.buf[idx];
            let leaf = &scene.leaves[k as usize];
            ws.buf[found] = k;
            found += !filter.far(blo, bhi, &leaf.lo, &leaf.hi) as usize;
        }
        ws.buf.truncate(found);
        *lower = lower.min(filter.nearest_far());
    }
    let found = ws.buf.len() - start;
    let margin_mode = matches!(mode, Mode::Margin(_));
    if margin_mode && scene.bvh.is_some() && found > CROWDED && p.depth < MAX_QUERY_DEPTH {
        // Too many leaves near this piece's box: query its halves instead, whose
        // boxes are smaller, rather than measure every leaf at this width.
        ws.buf.truncate(start);
        let m = 0.5 * (p.a + p.b);
        let depth = p.depth + 1;
        ws.stack.push(Piece { a: m, b: p.b, depth, start: cut, len: UNQUERIED });
        ws.stack.push(Piece { a: p.a, b: m, depth, start: cut, len: UNQUERIED });
        return Query::Split;
    }
    Query::Found(start as u32, found as u32)
}

/// Measures piece `p` (Bernstein data `g`) against its candidate leaves: the exact minimum
/// lowers `best`, a margin check stops on a leaf within the margin (`Some`); the leaves still
/// undecided go with its halves, pushed on `ws.stack`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn measure_piece(
    c: &Coefficients,
    scene: &Scene,
    mode: Mode,
    p: &Piece,
    g: &Geo,
    (slack, tol): (f64, f64),
    ws: &mut Workspace,
    best: &mut Best,
    lower: &mut f64,
) -> Option<Outcome> {
    let h = p.b - p.a;
    let delta = g.delta(slack);
    let (pa, pb) = g.chord();
    let start = ws.buf.len();
    for idx in p.start..p.start + p.len {
        let k = ws.buf[idx as usize] as usize;
        let thr = threshold(mode, best, tol);
        // The chord's distance less δ and less the leaf's own rounding (0 for a point),
        // below which no bracket on this leaf can close: the stopping rules allow for it.
        let err = scene.leaves[k].err;
        let reach = delta + err;
        let cap = thr + reach;
        let (dc, u) = scene.leaf_segment_distance(k, pa, pb, cap);
        let lo_k = (dc - reach).max(0.0);
        if lo_k >= thr {
            *lower = lower.min(lo_k);
            continue;
        }
        let t = p.a + u * h;
        let pt = horner(c, t);
        let up_k = scene.leaf_point_distance(k, &pt);
        match mode {
            Mode::Min => {
                if up_k < best.upper {
                    *best =
                        Best { upper: up_k, t, point: pt, obstacle: Some(scene.leaves[k].obstacle as usize) };
                }
                if lo_k + err >= best.upper - tol || p.depth >= MAX_DEPTH {
                    *lower = lower.min(lo_k);
                    continue;
                }
            }
            Mode::Margin(thr) => {
                let ob = Some(scene.leaves[k].obstacle as usize);
                if up_k < thr {
                    return Some(Outcome::Invalid { value: up_k, t, obstacle: ob });
                }
                if up_k - lo_k <= tol + err || p.depth >= MAX_DEPTH {
                    return Some(Outcome::Invalid { value: lo_k, t, obstacle: ob });
                }
            }
        }
        ws.buf.push(k as u32);
    }
    let len = (ws.buf.len() - start) as u32;
    if len > 0 {
        let m = 0.5 * (p.a + p.b);
        let (start, depth) = (start as u32, p.depth + 1);
        ws.stack.push(Piece { a: m, b: p.b, depth, start, len });
        ws.stack.push(Piece { a: p.a, b: m, depth, start, len });
    }
    None
}

/// One curve's branch and bound, in either mode: the pieces of [0, 1], depth first, each
/// queried for its candidate leaves ([`query_piece`]) and measured ([`measure_piece`]).
/// `near`: the leaves near every curve of this sample's chunk (a margin check with a
/// hierarchy), filtered instead of walking the hierarchy, with the same lists.
#[inline(always)]
fn run(
    c: &Coefficients,
    scene: &Scene,
    mode: Mode,
    tol: f64,
    ws: &mut Workspace,
    near: Option<&Nearby>,
) -> Outcome {
    let slack = slack_of(c);
    // float64 cannot certify a gap below a few roundings of the coefficients' size.
    let tol = tol.max(TOLERANCE_FLOOR * slack);
    let mut best = match first_bound(c, scene, mode, tol) {
        Ok(best) => best,
        Err(decided) => return decided,
    };
    let mut lower = f64::INFINITY;
    ws.stack.clear();
    ws.buf.clear();
    let mut root_len = 0;
    if scene.bvh.is_none() {
        root_len = near_curve(c, scene, threshold(mode, &best, tol), ws, &mut lower);
        if root_len == 0 {
            return Outcome::Done { best, lower, tol, capped: false };
        }
    }
    let base = if scene.bvh.is_some() { 0 } else { root_len };
    root_pieces(c, scene, mode, ws, near, base, root_len, &mut lower);
    // Depth first: when a piece is popped, the leaves listed after its own range belong to
    // finished subtrees, so the buffer is cut back to it and stays O(depth × leaves).
    let mut pieces = 0usize;
    while let Some(mut p) = ws.stack.pop() {
        // A root piece of a margin check: its Bernstein data, and without a hierarchy its
        // leaves, are known.
        let root = p.len == ROOT;
        let known = (root && scene.bvh.is_none()).then(|| ws.lists[p.start as usize]);
        ws.buf.truncate(match (p.len, known) {
            (_, Some((start, len))) => (start + len) as usize,
            (ROOT, None) => base,
            (UNQUERIED, _) => p.start as usize,
            _ => (p.start + p.len) as usize,
        });
        pieces += 1;
        if pieces > ws.max_pieces {
            ws.stack.push(p);
            lower = lower.min(remaining_lower(c, scene, slack, ws, root_len));
            return match mode {
                Mode::Min => Outcome::Done { best, lower, tol, capped: true },
                Mode::Margin(thr) if lower >= thr => Outcome::Done { best, lower, tol, capped: true },
                Mode::Margin(_) => Outcome::Invalid { value: lower, t: f64::NAN, obstacle: None },
            };
        }
        if known.is_some_and(|(_, len)| len == 0) {
            // Every leaf is far from it (most root pieces): nothing to measure.
            continue;
        }
        // A root piece's data stay in their lanes until a leaf is left near it (with a
        // hierarchy, most root pieces' queries find none).
        let root_index = p.start as usize;
        let own = if root { None } else { Some(geo(c, p.a, p.b)) };
        let (blo, bhi) = own.as_ref().map_or_else(|| ws.roots.bounds(root_index), |g| (g.lo, g.hi));
        if let Some((start, found)) = known {
            p.start = start;
            p.len = found;
        } else if p.len == UNQUERIED || p.len == ROOT {
            let thr = threshold(mode, &best, tol);
            match query_piece(scene, mode, &p, (&blo, &bhi), thr, (base, root_len), ws, near, &mut lower) {
                Query::Split => continue,
                Query::Found(start, found) => {
                    p.start = start;
                    p.len = found;
                }
            }
        }
        if p.len == 0 {
            continue;
        }
        let g = own.unwrap_or_else(|| ws.roots.geo(root_index));
        if let Some(decided) = measure_piece(c, scene, mode, &p, &g, (slack, tol), ws, &mut best, &mut lower)
        {
            return decided;
        }
    }
    Outcome::Done { best, lower, tol, capped: false }
}

/// The box [lo, hi] grown by `thr` (by 0 if negative) on every side: a hierarchy query's box.
#[inline(always)]
fn inflate(lo: &V3, hi: &V3, thr: f64) -> (V3, V3) {
    let r = thr.max(0.0);
    ([lo[0] - r, lo[1] - r, lo[2] - r], [hi[0] + r, hi[1] + r, hi[2] + r])
}

/// The root pieces of a margin check with a hierarchy, all at once: each one's leaves near
/// it (the query its own piece would make, with the same box) into `ws.root_found`. The
/// margin is fixed, so nothing a piece learns changes a later one's query; the queries run
/// interleaved ([`FlatBvh::intersect_roots_into`]), which hides most of each one's load
/// latency. `ws.roots` holds the pieces' boxes.
#[inline(always)]
fn root_queries(flat: &FlatBvh, near: Option<&Nearby>, thr: f64, ws: &mut Workspace) {
    let boxes: [(V3, V3); ROOTS] = std::array::from_fn(|l| {
        let (lo, hi) = ws.roots.bounds(l);
        inflate(&lo, &hi, thr)
    });
    for f in &mut ws.root_found {
        f.clear();
    }
    match near {
        Some(near) => near.intersect_roots_into(&boxes, ws.root_found.each_mut()),
        None => flat.intersect_roots_into(&boxes, &mut ws.query, ws.root_found.each_mut()),
    }
}

/// The root pieces of a margin check without a hierarchy, all at once: each one's candidate
/// leaves (from the root leaves `ws.buf[..root_len]`, through [`RootFilter`]: the same lists
/// in the same order as each piece's own [`BoxFilter`]) as (start, len) in `ws.buf`, into
/// `ws.lists`; returns the smallest distance of the leaves they drop. `ws.roots` holds the
/// pieces' Bernstein data.
///
/// The lists are laid out last piece first after the root leaves, so that cutting the buffer
/// back to the end of piece i's list keeps the lists of the pieces after it. Each is first
/// written to `ws.root_scratch` (a leaf's index at every piece, kept by advancing), whose
/// fixed size needs no bounds check per write.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // pieces l across `at` and the scratch lists
fn root_lists(scene: &Scene, thr: f64, ws: &mut Workspace, root_len: usize) -> f64 {
    let n = root_len;
    // Without a hierarchy a scene has at most LINEAR_MAX ≤ ROOT_LIST leaves.
    assert!(n <= ROOT_LIST, "root leaves of a scene without a hierarchy");
    let mut filter = RootFilter::new(thr, &ws.roots.lo, &ws.roots.hi);
    let lists = &mut ws.root_scratch;
    let mut at = [0usize; ROOTS];
    for &k in &ws.buf[..n] {
        let leaf = &scene.leaves[k as usize];
        let near = filter.near(&leaf.lo, &leaf.hi);
        for l in 0..ROOTS {
            // at[l] ≤ the leaves so far < n ≤ ROOT_LIST: the mask changes nothing.
            lists[l][at[l] & (ROOT_LIST - 1)] = k;
            at[l] += ((near >> l) & 1) as usize;
        }
    }
    ws.buf.truncate(n);
    for l in (0..ROOTS).rev() {
        ws.lists[l] = (ws.buf.len() as u32, at[l] as u32);
        ws.buf.extend_from_slice(&lists[l][..at[l]]);
    }
    (0..ROOTS).map(|l| filter.nearest_far(l)).fold(f64::INFINITY, f64::min)
}

/// A certified lower bound of the distance over every piece still on the stack (drained):
/// the chord distance minus δ for pieces whose leaves are known, the box distance to every
/// leaf for the others. Bounded work: the stack holds at most a few pieces per depth.
fn remaining_lower(c: &Coefficients, scene: &Scene, slack: f64, ws: &mut Workspace, root_len: usize) -> f64 {
    let mut lower = f64::INFINITY;
    while let Some(p) = ws.stack.pop() {
        let g = geo(c, p.a, p.b);
        if p.len == UNQUERIED || p.len == ROOT {
            let leaves: Box<dyn Iterator<Item = usize>> = if scene.bvh.is_some() {
                Box::new(0..scene.leaves.len())
            } else {
                Box::new(ws.buf[..root_len].iter().map(|&k| k as usize))
            };
            for k in leaves {
                let leaf = &scene.leaves[k];
                lower = lower.min(box_distance(&g.lo, &g.hi, &leaf.lo, &leaf.hi));
            }
        } else {
            let delta = g.delta(slack);
            let (pa, pb) = g.chord();
            for idx in p.start..p.start + p.len {
                let k = ws.buf[idx as usize] as usize;
                let (dc, _) = scene.leaf_segment_distance(k, pa, pb, f64::INFINITY);
                lower = lower.min((dc - delta - scene.leaves[k].err).max(0.0));
            }
        }
    }
    lower
}

fn check_tol(tol: f64) -> Result<()> {
    if !(tol.is_finite() && tol > 0.0) {
        return Err(Error::invalid("tolerance", format!("must be a finite number > 0, got {tol}")));
    }
    Ok(())
}

/// The certified minimum distance of the curve with power-form coefficients `c`.
///
/// # Arguments
/// * `c` - power-form coefficients (from [`Polygon::coefficients`]).
/// * `scene` - the obstacles.
/// * `tolerance` - absolute, > 0 (e.g. [`DEFAULT_RELATIVE_TOLERANCE`] × polygon size).
///
/// # Example
/// ```
/// use opah_core::curve::Polygon;
/// use opah_core::scene::{min_distance, Obstacle, Scene, Workspace};
/// let p = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let scene = Scene::new(vec![Obstacle::Point([1.5, 2.0, 0.0])]).unwrap();
/// let c = min_distance(&p.coefficients(&[0.0; 3]), &scene, 1e-12, &mut Workspace::new()).unwrap();
/// // The CBC's apex is r(0.5) = (1.5, 0.75, 0): 1.25 below the point.
/// assert!((c.distance - 1.25).abs() < 1e-12 && (c.t - 0.5).abs() < 1e-6);
/// ```
pub fn min_distance(
    c: &Coefficients,
    scene: &Scene,
    tolerance: f64,
    ws: &mut Workspace,
) -> Result<Clearance> {
    check_tol(tolerance)?;
    match run(c, scene, Mode::Min, tolerance, ws, None) {
        Outcome::Done { best, lower, tol, capped } => {
            // Less the search's own rounding (see `margin_allowance`): the leaf boxes and the
            // box filter's distances are rounded to nearest.
            let s = margin_allowance(c, best.upper);
            let lower_bound = sub_down(lower.min(best.upper), s).max(0.0);
            let tolerance = tol.max(best.upper - lower_bound);
            Ok(Clearance {
                distance: best.upper,
                lower_bound,
                t: best.t,
                point: best.point,
                obstacle: best.obstacle,
                tolerance,
                capped,
            })
        }
        Outcome::Invalid { .. } => unreachable!("min mode never stops on a margin"),
    }
}

/// [`min_distance`] less the tool radius ρ ≥ 0 (the clearance, as [`batch_clearance`] gives
/// it): `distance` − ρ, and `lower_bound` − ρ rounded down, so that it stays a certified
/// lower bound of the clearance (to nearest it can be half an ulp above).
///
/// # Example
/// ```
/// use opah_core::curve::Polygon;
/// use opah_core::scene::{min_clearance, Obstacle, Scene, Workspace};
/// let p = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let scene = Scene::new(vec![Obstacle::Point([1.5, 2.0, 0.0])]).unwrap();
/// let c = min_clearance(&p.coefficients(&[0.0; 3]), &scene, 0.25, 1e-12, &mut Workspace::new());
/// let c = c.unwrap();
/// assert!((c.distance - 1.0).abs() < 1e-12 && c.lower_bound <= 1.0);
/// ```
pub fn min_clearance(
    c: &Coefficients,
    scene: &Scene,
    tool_radius: f64,
    tolerance: f64,
    ws: &mut Workspace,
) -> Result<Clearance> {
    check_tool_radius(tool_radius)?;
    let d = min_distance(c, scene, tolerance, ws)?;
    Ok(Clearance {
        distance: d.distance - tool_radius,
        lower_bound: sub_down(d.lower_bound, tool_radius),
        ..d
    })
}

/// A certified lower bound of the distance from the point `p` to the scene (0 inside an
/// obstacle): the [`min_distance`] lower bound of the segment from `p` to `p` + step·x̂, step
/// = 1e-10·(1 + max |pᵢ|), as a cubic with λ = 0 and a tolerance of max(step, 1e-12). The
/// route search's validity checks call it for millions of points, with values already checked.
///
/// # Example
/// ```
/// use opah_core::scene::{point_bound, Obstacle, Scene, Workspace};
/// let scene = Scene::new(vec![Obstacle::Point([0.0, 2.0, 0.0])]).unwrap();
/// let d = point_bound([0.0; 3], &scene, &mut Workspace::new()).unwrap();
/// assert!(d <= 2.0 && d > 2.0 - 1e-9);
/// ```
pub fn point_bound(p: [f64; 3], scene: &Scene, ws: &mut Workspace) -> Result<f64> {
    if p.iter().any(|v| !v.is_finite()) {
        return Err(Error::invalid("point", "must be finite"));
    }
    let step = 1e-10 * (1.0 + p.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
    let mut q = p;
    q[0] += step;
    let mut flat = [0.0; 12];
    for i in 0..3 {
        let d = q[i] - p[i];
        flat[i] = p[i];
        flat[3 + i] = p[i] + d / 3.0;
        flat[6 + i] = p[i] + 2.0 * d / 3.0;
        flat[9 + i] = q[i];
    }
    let curve = Curve::new(Polygon::new(&flat, 3)?, [0.0; 3], Domain::Nonnegative)?;
    Ok(min_distance(curve.power_coefficients(), scene, step.max(1e-12), ws)?.lower_bound)
}

/// Paper Algorithm 3 on the raw distance: is the curve at distance ≥ `threshold` from every
/// obstacle? Stops as soon as that is decided; see [`MarginCheck`] for what `value` is.
pub fn margin_check(
    c: &Coefficients,
    scene: &Scene,
    threshold: f64,
    tolerance: f64,
    ws: &mut Workspace,
) -> Result<MarginCheck> {
    check_tol(tolerance)?;
    if !threshold.is_finite() {
        return Err(Error::non_finite("margin", "is not finite").with_value(threshold));
    }
    Ok(certified_margin(c, scene, threshold, tolerance, ws, None))
}

/// Options of [`batch_clearance`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatchOptions {
    /// The end effector's radius ρ ≥ 0: clearance = distance − ρ.
    pub tool_radius: f64,
    /// With a margin, stop each sample once clearance ≥ margin is decided.
    pub margin: Option<f64>,
    /// Absolute tolerance; None = [`DEFAULT_RELATIVE_TOLERANCE`] × polygon size.
    pub tolerance: Option<f64>,
    /// The box every λ must lie in.
    pub domain: Domain,
}

impl Default for BatchOptions {
    fn default() -> Self {
        BatchOptions { tool_radius: 0.0, margin: None, tolerance: None, domain: Domain::Nonnegative }
    }
}

/// The clearance (distance − tool radius) of every curve r(·; λ_s) on `polygon`, in parallel.
///
/// Without a margin: the certified minimum of [`min_distance`] minus ρ. With a margin m:
/// value ≥ m means certified valid (clearance ≥ m exactly, whichever way m + ρ rounds: see
/// [`margin_threshold`]) and value is a certified lower bound of the clearance (not the
/// clearance itself). value < m means not certified: a curve point is that close (the true
/// clearance is ≤ value, to an ulp of m), or a bracket narrower than the tolerance straddles
/// m (≤ value + tolerance), or the work cap or the depth limit stopped first (only ≥ value is
/// known). A clearance below m is never reported ≥ m; one within the tolerance above it may
/// be reported below. Each sample depends only on its λ: the output is the same for any
/// number of threads.
pub fn batch_clearance(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    scene: &Scene,
    opt: BatchOptions,
) -> Result<Vec<f64>> {
    batch_clearance_cancellable(polygon, shapes, scene, opt, &Cancel::new())
}

/// The clearance of one sample (see [`batch_clearance`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn one(
    polygon: &Polygon,
    shape: &[f64; 3],
    scene: &Scene,
    margin: Option<f64>,
    rho: f64,
    tol: f64,
    ws: &mut Workspace,
    near: Option<&Nearby>,
) -> f64 {
    let c = polygon.coefficients(shape);
    match margin {
        None => match run(&c, scene, Mode::Min, tol, ws, None) {
            // Capped: the certified lower bound, so that a value ≥ m is never a false "clear".
            Outcome::Done { best, lower, capped: true, .. } => {
                let s = margin_allowance(&c, best.upper);
                sub_down(sub_down(lower.min(best.upper), s).max(0.0), rho)
            }
            Outcome::Done { best, .. } => best.upper - rho,
            Outcome::Invalid { .. } => unreachable!("min mode never stops on a margin"),
        },
        Some(m) => match certified_margin(&c, scene, margin_threshold(m, rho), tol, ws, near) {
            // value ≥ the threshold ≥ m + ρ exactly, so value − ρ ≥ m, and so is its float
            // below.
            MarginCheck { valid: true, value, .. } => sub_down(value, rho),
            // value < the threshold, so value − ρ < m exactly, but it may round to m.
            MarginCheck { value, .. } => (value - rho).min(m.next_down()),
        },
    }
}

/// The rounding a margin check allows for at threshold `thr`: the curve's slack (its boxes
/// and chord distances, 64 ε × its coefficients' size) and 16 ulps of the threshold (the box
/// and leaf distances). Leaf boxes are rounded outward when the scene is built, so they
/// contain their obstacles exactly, and one that matters lies within thr of the curve: the
/// box distances are differences of numbers no larger than the curve and thr, which these
/// two terms cover. A distance computed from an obstacle's own larger numbers (a sphere of
/// radius 1e12 reaching a 10-unit curve) carries that leaf's allowance (`Leaf::err`), so no
/// term here grows with the scene's largest coordinate: one far huge obstacle no longer
/// makes every decision cautious. 0 when thr ≤ 0, which every distance meets, or infinite
/// (an empty scene).
fn margin_allowance(c: &Coefficients, thr: f64) -> f64 {
    if !(thr > 0.0 && thr.is_finite()) {
        return 0.0;
    }
    slack_of(c) + threshold_ulps(thr)
}

/// The allowance's part for the box and leaf distances at threshold `thr` > 0: 16 ulps of it.
#[inline(always)]
fn threshold_ulps(thr: f64) -> f64 {
    16.0 * f64::EPSILON * thr
}

/// How far from a chunk's curves (their box, padded by 1e-9 × their magnitude, which covers
/// each curve's slack) the leaves its margin checks at `thr` can query lie.
fn nearby_reach(thr: f64) -> f64 {
    if thr <= 0.0 {
        return thr;
    }
    thr + threshold_ulps(thr)
}

/// [`margin_check`]'s verdict at `thr`, certified through the rounding: the search runs at
/// thr + the allowance, so that a leaf box or distance rounded up by a few ulps cannot make
/// a curve closer than `thr` read as clear; a valid value is ≥ thr and ≤ the true distance,
/// an invalid one < thr (a curve within the allowance above thr is reported invalid, value
/// just below thr).
#[inline(always)]
fn certified_margin(
    c: &Coefficients,
    scene: &Scene,
    thr: f64,
    tol: f64,
    ws: &mut Workspace,
    near: Option<&Nearby>,
) -> MarginCheck {
    let s = margin_allowance(c, thr);
    match run(c, scene, Mode::Margin(thr + s), tol, ws, near) {
        // The true distance is ≥ lower − s and ≥ thr.
        Outcome::Done { lower, .. } => {
            MarginCheck { valid: true, value: sub_down(lower, s).max(thr), t: f64::NAN, obstacle: None }
        }
        Outcome::Invalid { value, t, obstacle } => {
            MarginCheck { valid: false, value: value.min(thr.next_down()), t, obstacle }
        }
    }
}

/// The least float64 ≥ m + ρ exactly: the distance a curve must keep for clearance ≥ m.
/// m + ρ rounded to nearest can fall half an ulp short, and then a distance equal to it
/// would give a clearance half an ulp below m that reads as m.
pub fn margin_threshold(m: f64, rho: f64) -> f64 {
    add_up(m, rho)
}

/// The per-sample loop, compiled for AVX2 and baseline and picked at run time: the box
/// filters' lanes and the scalar code get the wider and three-operand instructions where the
/// CPU has them. IEEE results do not depend on the instruction set (no reassociation or
/// contraction is allowed), so the output is the same. No AVX-512 build: on an AVX-512 CPU
/// it was about 1.5× slower than the AVX2 one (single-thread CPU time, Example 1 r_4 margin
/// 0.5, 0.5 against 0.8 µs per sample, alternated runs; the same bits).
#[multiversion(targets("x86_64+avx2+fma"))]
#[allow(clippy::too_many_arguments)]
fn clearance_chunk(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    out: &mut [f64],
    scene: &Scene,
    margin: Option<f64>,
    rho: f64,
    tol: f64,
    ws: &mut Workspace,
    near: Option<&Nearby>,
) {
    for (v, shape) in out.iter_mut().zip(shapes) {
        *v = one(polygon, shape, scene, margin, rho, tol, ws, near);
    }
}

/// Samples per parallel task of [`batch_clearance`], and the polling period of its cancel token.
pub const CHUNK: usize = 256;

/// [`batch_clearance`] that stops with [`Error::Cancelled`] once `cancel` is cancelled. The
/// token is polled once per chunk of [`CHUNK`] samples.
pub fn batch_clearance_cancellable(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    scene: &Scene,
    opt: BatchOptions,
    cancel: &Cancel,
) -> Result<Vec<f64>> {
    check_shapes(shapes, opt.domain)?;
    check_tool_radius(opt.tool_radius)?;
    let tol = opt.tolerance.unwrap_or(DEFAULT_RELATIVE_TOLERANCE * polygon.scale());
    check_tol(tol)?;
    check_margin(opt.margin)?;
    let mut out = vec![0.0; shapes.len()];
    out.par_chunks_mut(CHUNK).zip(shapes.par_chunks(CHUNK)).try_for_each_init(
        || (Workspace::new(), Nearby::new()),
        |(ws, nearby), (o, s)| {
            cancel.check()?;
            chunk_into(polygon, s, o, scene, opt, tol, ws, nearby);
            Ok(())
        },
    )?;
    Ok(out)
}

fn check_tool_radius(rho: f64) -> Result<()> {
    if !(rho.is_finite() && rho >= 0.0) {
        return Err(Error::invalid("tool_radius", format!("must be a finite number ≥ 0, got {rho}")));
    }
    // A distance is at most a few coordinates' worth: a larger radius or margin is a unit
    // mistake, and margin + ρ + the certificate's allowances would overflow near 1e308.
    check_magnitude("tool_radius", rho)
}

fn check_margin(margin: Option<f64>) -> Result<()> {
    if let Some(m) = margin {
        if !m.is_finite() {
            return Err(Error::non_finite("margin", "is not finite").with_value(m));
        }
        check_magnitude("margin", m)?;
    }
    Ok(())
}

/// One chunk of [`batch_clearance_cancellable`] (its options checked, `tol` resolved): with a
/// margin and a hierarchy, the few leaves near the chunk's curves, if few, then each sample.
#[allow(clippy::too_many_arguments)]
fn chunk_into(
    polygon: &Polygon,
    s: &[[f64; 3]],
    o: &mut [f64],
    scene: &Scene,
    opt: BatchOptions,
    tol: f64,
    ws: &mut Workspace,
    nearby: &mut Nearby,
) {
    let rho = opt.tool_radius;
    let near = match (opt.margin, &scene.flat) {
        (Some(m), Some(flat)) => family_box(polygon, s).and_then(|(lo, hi)| {
            let (qlo, qhi) = inflate(&lo, &hi, nearby_reach(margin_threshold(m, rho)));
            nearby.gather(flat, scene, &qlo, &qhi, &mut ws.query).then_some(&*nearby)
        }),
        _ => None,
    };
    clearance_chunk(polygon, s, o, scene, opt.margin, rho, tol, ws, near);
}

/// The scratch space of [`ClearanceRuns::chunk`]: one per thread, reused across chunks and
/// polygons (a chunk's values do not depend on what the workspace held before).
#[derive(Default)]
pub(crate) struct RunScratch {
    ws: Workspace,
    nearby: Nearby,
}

/// [`batch_clearance_cancellable`]'s options, checked once for many chunks on many polygons:
/// [`ClearanceRuns::chunk`] gives a chunk of rows on one polygon the values that batch gives
/// them (chunks of at most [`CHUNK`] rows, starting where the batch's would).
#[derive(Clone, Copy)]
pub(crate) struct ClearanceRuns {
    opt: BatchOptions,
}

impl ClearanceRuns {
    /// Checks the options as [`batch_clearance_cancellable`] does (except the tolerance,
    /// checked per polygon by [`ClearanceRuns::chunk`]).
    pub(crate) fn new(opt: BatchOptions) -> Result<Self> {
        check_tool_radius(opt.tool_radius)?;
        if let Some(t) = opt.tolerance {
            check_tol(t)?;
        }
        check_margin(opt.margin)?;
        Ok(ClearanceRuns { opt })
    }

    /// The clearance of the rows `shapes` (λ already checked) on `polygon`, into `out`.
    pub(crate) fn chunk(
        &self,
        polygon: &Polygon,
        shapes: &[[f64; 3]],
        out: &mut [f64],
        scene: &Scene,
        scratch: &mut RunScratch,
    ) -> Result<()> {
        let tol = self.opt.tolerance.unwrap_or(DEFAULT_RELATIVE_TOLERANCE * polygon.scale());
        check_tol(tol)?;
        chunk_into(polygon, shapes, out, scene, self.opt, tol, &mut scratch.ws, &mut scratch.nearby);
        Ok(())
    }
}

/// The clearance of every curve r(·; polygon_s, λ_s), each row on its own polygon (a
/// free-polygon family): as [`batch_clearance_cancellable`] row by row, so row s is the value
/// that batch gives for polygon_s and λ_s (its default tolerance is relative to polygon_s).
/// The same for any number of threads; `cancel` is polled once per chunk of [`CHUNK`] rows.
///
/// # Example
/// ```
/// use opah_core::curve::Polygon;
/// use opah_core::scene::{batch_clearance, batch_clearance_per_polygon, BatchOptions, Obstacle, Scene};
/// use opah_core::Cancel;
/// let a = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let b = Polygon::new(&[0., 0., 0., 1., -1., 0., 2., -1., 0., 3., 0., 0.], 3).unwrap();
/// let scene = Scene::new(vec![Obstacle::Point([1.5, 2.0, 0.0])]).unwrap();
/// let s = [[0.0; 3], [0.0; 3]];
/// let opt = BatchOptions::default();
/// let c = batch_clearance_per_polygon(&[a.clone(), b], &s, &scene, opt, &Cancel::new()).unwrap();
/// assert_eq!(c[0], batch_clearance(&a, &s[..1], &scene, opt).unwrap()[0]);
/// assert!(c[1] > c[0]); // b bends away from the point
/// ```
pub fn batch_clearance_per_polygon(
    polygons: &[Polygon],
    shapes: &[[f64; 3]],
    scene: &Scene,
    opt: BatchOptions,
    cancel: &Cancel,
) -> Result<Vec<f64>> {
    if polygons.len() != shapes.len() {
        return Err(Error::shape(
            "shapes",
            format!("({}, 3), one λ per control polygon", polygons.len()),
            format!("({}, 3)", shapes.len()),
        ));
    }
    check_shapes(shapes, opt.domain)?;
    let rho = opt.tool_radius;
    ClearanceRuns::new(opt)?;
    let mut out = vec![0.0; shapes.len()];
    out.par_chunks_mut(CHUNK)
        .zip(shapes.par_chunks(CHUNK))
        .zip(polygons.par_chunks(CHUNK))
        .try_for_each_init(
            || (Workspace::new(), Nearby::new()),
            |(ws, nearby), ((o, s), p)| {
                cancel.check()?;
                // The leaves near the union of the rows' curve boxes: the lists every row's own
                // walk would give (see Nearby), so the values are the per-row batch's.
                let near = match (opt.margin, &scene.flat) {
                    (Some(m), Some(flat)) => union_box(p, s).and_then(|(lo, hi)| {
                        let (qlo, qhi) = inflate(&lo, &hi, nearby_reach(margin_threshold(m, rho)));
                        nearby.gather(flat, scene, &qlo, &qhi, &mut ws.query).then_some(&*nearby)
                    }),
                    _ => None,
                };
                for ((v, shape), polygon) in o.iter_mut().zip(s).zip(p) {
                    let tol = opt.tolerance.unwrap_or(DEFAULT_RELATIVE_TOLERANCE * polygon.scale());
                    *v = one(polygon, shape, scene, opt.margin, rho, tol, ws, near);
                }
                Ok(())
            },
        )?;
    Ok(out)
}

/// The smallest box holding [`family_box`] of every row (polygon_s, λ_s); None if one is.
fn union_box(polygons: &[Polygon], shapes: &[[f64; 3]]) -> Option<(V3, V3)> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (p, s) in polygons.iter().zip(shapes) {
        let (l, h) = family_box(p, std::slice::from_ref(s))?;
        for j in 0..3 {
            lo[j] = lo[j].min(l[j]);
            hi[j] = hi[j].max(h[j]);
        }
    }
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::obstacles::Obstacle;
    use crate::scene::test_rng::lcg;

    #[test]
    fn per_polygon_rows_are_the_one_polygon_batch_of_their_polygon() {
        let mut seed = 5u64;
        let mut r = |a: f64, b: f64| a + (b - a) * lcg(&mut seed);
        // Enough spheres for a hierarchy (and the chunk's nearby leaves), and a few points.
        let mut obs: Vec<Obstacle> = (0..120)
            .map(|_| Obstacle::Sphere { center: [r(0., 10.), r(-3., 3.), r(-3., 3.)], radius: r(0.05, 0.3) })
            .collect();
        obs.push(Obstacle::Point([5.0, 1.0, 0.5]));
        let scene = Scene::new(obs).unwrap();
        assert!(scene.flat.is_some());
        let n = 700;
        let polys: Vec<Polygon> = (0..n)
            .map(|_| {
                let pts = [
                    0.,
                    0.,
                    0.,
                    r(1., 5.),
                    r(-3., 3.),
                    r(-3., 3.),
                    r(5., 9.),
                    r(-3., 3.),
                    r(-3., 3.),
                    10.,
                    0.,
                    0.,
                ];
                Polygon::new(&pts, 3).unwrap()
            })
            .collect();
        let shapes: Vec<[f64; 3]> = (0..n).map(|_| [r(-1.9, 0.9), r(-0.9, 1.9), r(-0.9, 2.9)]).collect();
        let c = Cancel::new();
        for margin in [None, Some(0.05), Some(0.4)] {
            let opt = BatchOptions { margin, tool_radius: 0.01, domain: Domain::Paper, ..Default::default() };
            let got = batch_clearance_per_polygon(&polys, &shapes, &scene, opt, &c).unwrap();
            for (s, (p, sh)) in polys.iter().zip(&shapes).enumerate().step_by(5) {
                let want = batch_clearance(p, &[*sh], &scene, opt).unwrap()[0];
                assert_eq!(got[s].to_bits(), want.to_bits(), "row {s}, margin {margin:?}");
            }
        }
        let opt = BatchOptions { domain: Domain::Paper, ..Default::default() };
        let e = batch_clearance_per_polygon(&polys[..3], &shapes[..2], &scene, opt, &c).unwrap_err();
        assert!(e.to_string().contains("one λ per control polygon"), "{e}");
        let bad = BatchOptions { margin: Some(f64::NAN), ..opt };
        assert!(batch_clearance_per_polygon(&polys, &shapes, &scene, bad, &c).is_err());
        c.cancel();
        assert_eq!(batch_clearance_per_polygon(&polys, &shapes, &scene, opt, &c), Err(Error::Cancelled));
    }

    /// Dense sampling plus golden-section refinement around the best samples.
    fn brute(c: &Coefficients, scene: &Scene) -> f64 {
        let f = |t: f64| {
            (0..scene.leaf_count())
                .map(|k| scene.leaf_point_distance(k, &horner(c, t)))
                .fold(f64::INFINITY, f64::min)
        };
        let n = 4000;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let t0 = i as f64 / n as f64;
            best = best.min(f(t0));
            let (mut lo, mut hi) = (((i as f64) - 1.0) / n as f64, ((i as f64) + 1.0) / n as f64);
            lo = lo.max(0.0);
            hi = hi.min(1.0);
            for _ in 0..60 {
                let m1 = lo + (hi - lo) * 0.382;
                let m2 = lo + (hi - lo) * 0.618;
                if f(m1) < f(m2) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            best = best.min(f(0.5 * (lo + hi)));
        }
        best
    }

    #[test]
    fn agrees_with_brute_force() {
        let mut seed = 7u64;
        for _ in 0..20 {
            let mut flat = [0.0; 12];
            for x in flat.iter_mut() {
                *x = 10.0 * lcg(&mut seed);
            }
            let poly = Polygon::new(&flat, 3).unwrap();
            let obs: Vec<Obstacle> = (0..5)
                .map(|_| Obstacle::Sphere {
                    center: [10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed)],
                    radius: 0.1 + lcg(&mut seed),
                })
                .collect();
            let scene = Scene::new(obs).unwrap();
            let lam = [lcg(&mut seed) * 3.0 - 2.0, lcg(&mut seed) * 3.0 - 1.0, lcg(&mut seed) * 3.9 - 1.0];
            let c = poly.coefficients(&lam);
            let tol = 1e-9 * poly.scale();
            let got = min_distance(&c, &scene, tol, &mut Workspace::new()).unwrap();
            let want = brute(&c, &scene);
            assert!(got.distance <= want + tol, "{} > {}", got.distance, want);
            assert!(got.lower_bound <= want && got.distance - got.lower_bound <= tol);
            if want > 0.0 {
                assert!(want - got.distance <= 1e-7, "{} vs {}", got.distance, want);
            }
        }
    }

    /// A margin check's root pieces computed together give what each piece gives alone:
    /// `geo_roots` is `geo` on each piece bit for bit, and `root_lists` keeps the leaves (in
    /// order) and finds the nearest far distance of one `BoxFilter` per piece.
    #[test]
    fn root_pieces_together_match_each_alone() {
        let mut seed = 17u64;
        for case in 0..40 {
            let mut flat = [0.0; 12];
            for x in flat.iter_mut() {
                *x = 10.0 * lcg(&mut seed);
            }
            let poly = Polygon::new(&flat, 3).unwrap();
            let n = 1 + case % 40;
            let obs: Vec<Obstacle> = (0..n)
                .map(|i| {
                    let c = [10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed), 10.0 * lcg(&mut seed)];
                    if i % 2 == 0 {
                        Obstacle::Point(c)
                    } else {
                        Obstacle::Sphere { center: c, radius: 0.1 + lcg(&mut seed) }
                    }
                })
                .collect();
            let scene = Scene::new(obs).unwrap();
            assert!(scene.bvh.is_none());
            let c = poly.coefficients(&[lcg(&mut seed) * 2.0 - 1.0, lcg(&mut seed), lcg(&mut seed)]);
            let mut ws = Workspace::new();
            geo_roots(&c, &mut ws.roots);
            for (i, g) in (0..ROOTS).map(|i| (i, ws.roots.geo(i))) {
                let want = geo(&c, i as f64 / 4.0, (i + 1) as f64 / 4.0);
                let bits = |g: &Geo| -> Vec<u64> {
                    let mut v: Vec<f64> = g.bz.iter().chain(&g.dd).flatten().copied().collect();
                    v.extend(g.lo.iter().chain(&g.hi));
                    v.iter().map(|x| x.to_bits()).collect()
                };
                assert_eq!(bits(&g), bits(&want), "case {case} piece {i}");
            }
            for thr in [0.5, 2.0, 0.0] {
                let whole = geo(&c, 0.0, 1.0);
                let mut filter = BoxFilter::new(thr);
                ws.buf.clear();
                filter.near_into(&whole.lo, &whole.hi, scene.lanes.as_ref().unwrap(), &mut ws.buf);
                let root: Vec<u32> = ws.buf.clone();
                let lower = root_lists(&scene, thr, &mut ws, root.len());
                let mut want_lower = f64::INFINITY;
                for (i, g) in (0..ROOTS).map(|i| (i, ws.roots.geo(i))) {
                    let mut one = BoxFilter::new(thr);
                    let want: Vec<u32> = root
                        .iter()
                        .copied()
                        .filter(|&k| {
                            let leaf = &scene.leaves[k as usize];
                            !one.far(&g.lo, &g.hi, &leaf.lo, &leaf.hi)
                        })
                        .collect();
                    want_lower = want_lower.min(one.nearest_far());
                    let (start, len) = ws.lists[i];
                    assert_eq!(&ws.buf[start as usize..(start + len) as usize], &want[..], "case {case}");
                }
                assert_eq!(lower.to_bits(), want_lower.to_bits(), "case {case} thr {thr}");
                // The lists follow the root leaves, last piece first.
                assert_eq!(ws.lists[ROOTS - 1].0 as usize, root.len());
                for i in 1..ROOTS {
                    assert_eq!(ws.lists[i - 1].0, ws.lists[i].0 + ws.lists[i].1);
                }
            }
        }
    }

    /// A margin check with a hierarchy gives the same bits whether its root pieces are
    /// queried together beforehand or each when it is reached.
    #[test]
    fn root_queries_together_or_alone_agree() {
        let poly = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let mut seed = 5u64;
        let pts: Vec<V3> = (0..400)
            .map(|_| [5.0 * lcg(&mut seed) - 0.5, 3.0 * lcg(&mut seed) - 0.5, 2.0 * lcg(&mut seed) - 0.5])
            .collect();
        let scene = Scene::new(vec![Obstacle::PointCloud { points: pts }]).unwrap();
        assert!(scene.flat.is_some());
        let tol = 1e-9 * poly.scale();
        let (mut ws, mut valid) = (Workspace::new(), [0; 2]);
        for i in 0..300 {
            let c = poly.coefficients(&[lcg(&mut seed) * 2.0 - 1.0, lcg(&mut seed), lcg(&mut seed)]);
            let thr = [0.02, 0.1, 0.3][i % 3];
            let mut got = [None; 2];
            for (together, g) in got.iter_mut().enumerate() {
                ws.reached_last_root = together == 1;
                let r = margin_check(&c, &scene, thr, tol, &mut ws).unwrap();
                assert_eq!(ws.roots_found, together == 1);
                *g = Some((r.valid, r.value.to_bits(), r.t.to_bits(), r.obstacle));
            }
            assert_eq!(got[0], got[1], "sample {i}");
            valid[got[0].unwrap().0 as usize] += 1;
        }
        // Both verdicts occur.
        assert!(valid[0] > 30 && valid[1] > 30, "{valid:?}");
    }

    /// A batch's chunks filter the few leaves near their curves instead of walking the
    /// hierarchy: the same bits as each sample checked alone, with the chunk's leaves few (a
    /// far cloud and points among the curves) or many (the walk is kept), and every box a
    /// piece makes lies in the chunk's.
    #[test]
    fn chunk_leaves_give_each_samples_bits() {
        let poly = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let mut seed = 11u64;
        let mut near: Vec<V3> = (0..30)
            .map(|_| [5.0 * lcg(&mut seed) - 0.5, 3.0 * lcg(&mut seed) - 0.5, 2.0 * lcg(&mut seed) - 0.5])
            .collect();
        // A far wall of 2000 points, and (second scene) 400 more points among the curves.
        let wall: Vec<V3> = (0..2000).map(|_| [40.0, 30.0 * lcg(&mut seed), 30.0 * lcg(&mut seed)]).collect();
        let few = Scene::new(vec![
            Obstacle::PointCloud { points: near.clone() },
            Obstacle::PointCloud { points: wall.clone() },
        ])
        .unwrap();
        near.extend(
            (0..400).map(|_| {
                [5.0 * lcg(&mut seed) - 0.5, 3.0 * lcg(&mut seed) - 0.5, 2.0 * lcg(&mut seed) - 0.5]
            }),
        );
        let many =
            Scene::new(vec![Obstacle::PointCloud { points: near }, Obstacle::PointCloud { points: wall }])
                .unwrap();
        let shapes: Vec<[f64; 3]> = (0..2 * CHUNK + 37)
            .map(|_| [3.0 * lcg(&mut seed) - 2.0, 3.0 * lcg(&mut seed) - 1.0, 4.0 * lcg(&mut seed) - 1.0])
            .collect();
        let tol = DEFAULT_RELATIVE_TOLERANCE * poly.scale();
        let mut valid = [0; 2];
        for (scene, filtered) in [(&few, true), (&many, false)] {
            let flat = scene.flat.as_ref().unwrap();
            let (lo, hi) = family_box(&poly, &shapes[..CHUNK]).unwrap();
            for (m, rho) in [(0.02, 0.0), (0.05, 0.02)] {
                let (qlo, qhi) = inflate(&lo, &hi, nearby_reach(margin_threshold(m, rho)));
                let mut nearby = Nearby::new();
                assert_eq!(nearby.gather(flat, scene, &qlo, &qhi, &mut vec![]), filtered);
                let opt = BatchOptions {
                    margin: Some(m),
                    tool_radius: rho,
                    domain: Domain::Paper,
                    ..Default::default()
                };
                let got = batch_clearance(&poly, &shapes, scene, opt).unwrap();
                for (s, g) in shapes.iter().zip(&got) {
                    let c = poly.coefficients(s);
                    let thr = margin_threshold(m, rho);
                    let r = margin_check(&c, scene, thr, tol, &mut Workspace::new()).unwrap();
                    let want =
                        if r.valid { sub_down(r.value, rho) } else { (r.value - rho).min(f64::next_down(m)) };
                    assert_eq!(g.to_bits(), want.to_bits(), "{s:?} margin {m}");
                    assert!(r.valid == (r.value >= thr), "{r:?}");
                    valid[r.valid as usize] += 1;
                }
            }
        }
        // Both verdicts occur.
        assert!(valid[0] > 100 && valid[1] > 100, "{valid:?}");
        // Every piece's box, down to a 2^-8 piece, lies in the chunk's box.
        let (lo, hi) = family_box(&poly, &shapes[..CHUNK]).unwrap();
        for s in &shapes[..CHUNK] {
            let c = poly.coefficients(s);
            for i in 0..256 {
                let g = geo(&c, i as f64 / 256.0, (i + 1) as f64 / 256.0);
                assert!((0..3).all(|j| lo[j] <= g.lo[j] && g.hi[j] <= hi[j]), "{s:?} piece {i}");
            }
        }
    }

    #[test]
    fn the_margin_threshold_is_the_least_float_at_or_above_the_exact_sum() {
        // The expected values from Python's fractions.Fraction: m + ρ exactly, then the least
        // float64 not below it.
        let up = |x: f64| x.next_up();
        for (m, rho, want) in [
            (0.003_076_171_875_000_000_3, 0.001_318_359_374_999_999_9, up(0.004_394_531_25)),
            (0.1, 0.2, 0.1 + 0.2),
            (0.5, 0.25, 0.75),
            (1e-300, 1.0, up(1.0)),
            (1.0, 1e-300, up(1.0)),
            (0.0, 0.7, 0.7),
        ] {
            assert_eq!(margin_threshold(m, rho).to_bits(), want.to_bits(), "{m} {rho}");
        }
    }

    #[test]
    fn margin_agrees_with_min() {
        let poly = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let mut pts = vec![];
        let mut seed = 3u64;
        for _ in 0..200 {
            pts.push([5.0 * lcg(&mut seed) - 0.5, 3.0 * lcg(&mut seed) - 0.5, 2.0 * lcg(&mut seed) - 0.5]);
        }
        let scene = Scene::new(vec![Obstacle::PointCloud { points: pts }]).unwrap();
        assert!(scene.bvh.is_some());
        let shapes: Vec<[f64; 3]> =
            (0..200).map(|_| [lcg(&mut seed) * 2.0 - 1.0, lcg(&mut seed), lcg(&mut seed)]).collect();
        let exact = batch_clearance(&poly, &shapes, &scene, BatchOptions::default()).unwrap();
        let m = 0.1;
        let opt = BatchOptions { margin: Some(m), ..Default::default() };
        let fast = batch_clearance(&poly, &shapes, &scene, opt).unwrap();
        for (e, f) in exact.iter().zip(&fast) {
            assert_eq!(*e >= m, *f >= m, "{e} {f}");
            if *f >= m {
                assert!(*f <= *e + 1e-12);
            } else {
                assert!(*e <= *f + 1e-8);
            }
        }
    }

    #[test]
    fn cancelled_before_or_while_running() {
        let poly = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let scene = Scene::new(vec![Obstacle::Sphere { center: [2.0, 3.0, 0.5], radius: 0.5 }]).unwrap();
        let few = vec![[0.5, 0.5, 0.5]; 4 * CHUNK];
        let cancel = Cancel::new();
        let opt = BatchOptions::default();
        let whole = batch_clearance_cancellable(&poly, &few, &scene, opt, &cancel).unwrap();
        assert_eq!(whole, batch_clearance(&poly, &few, &scene, opt).unwrap());
        cancel.cancel();
        assert_eq!(batch_clearance_cancellable(&poly, &few, &scene, opt, &cancel), Err(Error::Cancelled));
        // Seconds of work, cancelled after a few milliseconds from another thread.
        let many = vec![[0.5, 0.5, 0.5]; 1 << 21];
        let cancel = Cancel::new();
        let remote = cancel.clone();
        let t = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(5));
            remote.cancel();
        });
        assert_eq!(batch_clearance_cancellable(&poly, &many, &scene, opt, &cancel), Err(Error::Cancelled));
        t.join().unwrap();
    }
}
