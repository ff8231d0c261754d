//! Metrics that compare curves whatever their parametrisation: the arc-length jerk
//! J = ∫ ‖d³r/ds³‖² ds and the largest curvature max κ.
//!
//! The paper's jerk O_J = ∫ ‖r'''‖² du depends on how fast the parameter runs along the
//! curve (a straight segment traversed unevenly has O_J > 0), so it cannot rank curves of
//! different polygons or families. J and max κ are geometric: invariant under
//! reparametrisation and rigid motion; J scales as length⁻³, κ as length⁻¹.
//!
//! With a = r', b = r'', c = r''' and v = ‖a‖,
//!
//! d³r/ds³ = X / v⁷,  X = v⁴ c − 3 v² (a·b) b + (4 (a·b)² − v² (b·b + a·c)) a,
//!
//! so ‖d³r/ds³‖² ds = ‖X‖² / v¹³ dt: X is a polynomial in t (v² = a·a needs no root), one
//! square root and one division per node. In the Frenet frame d³r/ds³ = −κ² T + κ_s N + κτ B,
//! hence J = ∫ (κ_s² + κ⁴ + κ²τ²) ds; the tests check the two forms against each other.

use rayon::prelude::*;

use super::check_shapes;
use super::CHUNK;
use crate::cancel::Cancel;
use crate::curve::polygon::{Coefficients, Polygon};
use crate::curve::quadrature::{integrate, Integrand, Tolerance, Workspace, NP, NP2};
use crate::curve::shape::Domain;
use crate::error::Result;
use crate::geom::{cross, derivative_rows, dist, dot, horner, norm, sub, V3};

/// The two geometric metrics of one curve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Smoothness {
    /// J = ∫ ‖d³r/ds³‖² ds (length⁻³): relative error ≤ [`ARC_JERK_RTOL`], or an absolute
    /// [`ARC_JERK_ATOL`] / σ³ (σ ≈ the largest power coefficient of r'), which a straight
    /// curve's J = 0 meets at once. +inf when r' vanishes on a curve that is not straight (a
    /// cusp, where J diverges).
    pub arc_jerk: f64,
    /// max over t ∈ [0, 1] of κ(t) (length⁻¹); +inf when r' vanishes somewhere.
    pub max_curvature: f64,
}

/// The relative tolerance requested of J.
pub const ARC_JERK_RTOL: f64 = 1e-8;
/// The absolute tolerance of J in the scaled units (J · σ³).
pub const ARC_JERK_ATOL: f64 = 1e-14;
/// Intervals the adaptive quadrature of J may use.
pub(crate) const MAX_INTERVALS: usize = 400;
/// Points of the grid on which max κ is bracketed: t_i = (1 − cos(π i / n)) / 2, dense
/// near the ends, where a small end speed makes κ peak sharply.
pub const CURVATURE_GRID: usize = 96;
/// Golden-section refinement stops when the bracket is this narrow (in t).
const BRACKET: f64 = 1e-13;

/// The derivative rows r', r'', r''' of one power form, divided by σ.
struct Rows {
    e: [V3; 4],
    f: [V3; 3],
    g: [V3; 2],
}

/// The scaled derivative rows of a curve: r', r'', r''' divided by an exact power of two σ, so
/// that v¹³ neither overflows nor underflows for any polygon scale, from the power form
/// expanded at the nearer end (as `Curve` does): where an end speed is small the far
/// expansion loses digits to cancellation (κ at λ3 = 3 − 10⁻⁵ by 1e-10 relative).
struct Scaled {
    start: Rows,
    end: Rows,
    inv: f64,
}

impl Scaled {
    fn new(coef: &Coefficients, coef_end: &Coefficients) -> Self {
        let (e, f, g) = derivative_rows(coef);
        let mut m = 0.0f64;
        for v in &e {
            m = m.max(v[0].abs()).max(v[1].abs()).max(v[2].abs());
        }
        let sigma = if m.is_normal() { f64::from_bits(m.to_bits() & 0x7ff0_0000_0000_0000) } else { 1.0 };
        let inv = 1.0 / sigma;
        let scale = |(mut e, mut f, mut g): ([V3; 4], [V3; 3], [V3; 2])| {
            for v in e.iter_mut().chain(f.iter_mut()).chain(g.iter_mut()) {
                for x in v.iter_mut() {
                    *x *= inv;
                }
            }
            Rows { e, f, g }
        };
        Scaled { start: scale((e, f, g)), end: scale(derivative_rows(coef_end)), inv }
    }

    /// r', r'', r''' at t (scaled), up to the signs of r' and r''' for t > 1/2 (the end
    /// expansion runs in s = 1 − t): ‖X‖² and κ² do not depend on those signs.
    #[inline(always)]
    fn jet(&self, t: f64) -> (V3, V3, V3) {
        let (r, u) = if t <= 0.5 { (&self.start, t) } else { (&self.end, 1.0 - t) };
        (horner(&r.e, u), horner(&r.f, u), horner(&r.g, u))
    }

    /// ‖X‖² / v¹³ at t, in scaled units: 0 where X = 0 (straight), +inf where only v = 0.
    /// (a → −a, c → −c takes X to −X: the end expansion gives the same density.)
    #[inline(always)]
    fn arc_jerk_density(&self, t: f64) -> f64 {
        let (a, b, c) = self.jet(t);
        let v2 = dot(&a, &a);
        let ab = dot(&a, &b);
        let (k0, k1, k2) = (v2 * v2, -3.0 * v2 * ab, 4.0 * ab * ab - v2 * (dot(&b, &b) + dot(&a, &c)));
        let x = [
            k0 * c[0] + k1 * b[0] + k2 * a[0],
            k0 * c[1] + k1 * b[1] + k2 * a[1],
            k0 * c[2] + k1 * b[2] + k2 * a[2],
        ];
        let x2 = dot(&x, &x);
        let v6 = v2 * v2 * v2;
        let den = v6 * v6 * v2.sqrt();
        if den > 0.0 {
            x2 / den
        } else if x2 == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    }

    /// κ² at t, in scaled units (κ² / σ⁻²); +inf where the speed is exactly zero.
    #[inline(always)]
    fn curvature_squared(&self, t: f64) -> f64 {
        let (a, b, _) = self.jet(t);
        let v2 = dot(&a, &a);
        let w = cross(&a, &b);
        let den = v2 * v2 * v2;
        if den > 0.0 {
            dot(&w, &w) / den
        } else {
            f64::INFINITY
        }
    }
}

struct ArcJerk<'a>(&'a Scaled);

impl Integrand<1> for ArcJerk<'_> {
    const NONNEGATIVE: bool = true;

    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 1]) {
        for (o, &tj) in out[0].iter_mut().zip(t) {
            *o = self.0.arc_jerk_density(tj);
        }
    }

    fn eval_pair(&mut self, t: &[f64; NP2], out: &mut [[f64; NP2]; 1]) {
        for (o, &tj) in out[0].iter_mut().zip(t) {
            *o = self.0.arc_jerk_density(tj);
        }
    }
}

/// J of the curve with power coefficients `coef` over `points` (adaptive Gauss–Kronrod).
fn arc_jerk_of(coef: &Coefficients, points: &[V3; 4], s: &Scaled, ws: &mut Workspace<1>) -> f64 {
    // As for κ² (metrics_of): where an end speed is small against the legs the integrand
    // peaks within a few percent of that end, so a break 5% from it saves bisections.
    let legs = dist(&points[1], &points[0]) + dist(&points[2], &points[1]) + dist(&points[3], &points[2]);
    let mut end_speed = [0.0; 3];
    for (k, v) in end_speed.iter_mut().enumerate() {
        *v = coef[1][k] + 2.0 * coef[2][k] + 3.0 * coef[3][k] + 4.0 * coef[4][k];
    }
    let mut breaks = [0.0, 0.05, 0.5, 0.95, 1.0];
    if norm(&coef[1]) >= 0.25 * legs {
        breaks[1] = 0.0;
    }
    if norm(&end_speed) >= 0.25 * legs {
        breaks[3] = 0.5;
    }
    let tol = Tolerance { rtol: [ARC_JERK_RTOL], atol: [ARC_JERK_ATOL] };
    let est = integrate(&mut ArcJerk(s), &breaks, &tol, ws);
    let v = est.value[0] * (s.inv * s.inv * s.inv);
    // A vanishing speed makes some node +inf (and the rule's error estimate NaN): J diverges.
    if v.is_finite() {
        v
    } else {
        f64::INFINITY
    }
}

/// max κ: the largest κ² of a grid dense near the ends, every grid-local maximum refined by
/// golden-section search on its two neighbouring grid intervals.
fn max_curvature_of(s: &Scaled) -> f64 {
    let n = CURVATURE_GRID;
    let ts: Vec<f64> =
        (0..=n).map(|i| 0.5 * (1.0 - (std::f64::consts::PI * i as f64 / n as f64).cos())).collect();
    let ks: Vec<f64> = ts.iter().map(|&t| s.curvature_squared(t)).collect();
    let mut best = ks.iter().copied().fold(0.0f64, f64::max);
    if !best.is_finite() {
        return f64::INFINITY;
    }
    for i in 0..=n {
        let left = if i == 0 { f64::NEG_INFINITY } else { ks[i - 1] };
        let right = if i == n { f64::NEG_INFINITY } else { ks[i + 1] };
        if ks[i] >= left && ks[i] >= right {
            let (lo, hi) = (ts[i.saturating_sub(1)], ts[(i + 1).min(n)]);
            best = best.max(golden_max(|t| s.curvature_squared(t), lo, hi));
        }
    }
    if best.is_finite() {
        best.sqrt() * s.inv
    } else {
        f64::INFINITY
    }
}

/// The largest value golden-section search finds of `f` on [lo, hi] (the ends included).
fn golden_max(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    const R: f64 = 0.618_033_988_749_894_9;
    let mut best = f(lo).max(f(hi));
    let (mut x1, mut x2) = (hi - R * (hi - lo), lo + R * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > BRACKET {
        if f1 >= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - R * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + R * (hi - lo);
            f2 = f(x2);
        }
        best = best.max(f1).max(f2);
    }
    best
}

/// Whether the polygon's points lie on one line, to 1e-12 relative: every curve on it is a
/// segment (its points are affine combinations of the polygon's), with J = 0 and κ = 0.
fn is_straight(points: &[V3; 4]) -> bool {
    let d = sub(&points[3], &points[0]);
    points[1..3].iter().all(|p| {
        let q = sub(p, &points[0]);
        norm(&cross(&q, &d)) <= 1e-12 * norm(&q) * norm(&d)
    })
}

/// [`Smoothness`] of the curve with shape `shape` on `polygon`.
pub(crate) fn smoothness_of(polygon: &Polygon, shape: &[f64; 3], ws: &mut Workspace<1>) -> Smoothness {
    let points = polygon.points();
    if is_straight(points) {
        return Smoothness::default();
    }
    let coef = polygon.coefficients(shape);
    let coef_end = polygon.reversed().coefficients(&[-shape[2], -shape[1], -shape[0]]);
    let s = Scaled::new(&coef, &coef_end);
    let max_curvature = max_curvature_of(&s);
    // The grid holds both ends: an end speed of exactly 0 makes max κ infinite, and J with it
    // (a cusp; the quadrature's nodes never reach the end, so J is decided here).
    let arc_jerk = if max_curvature.is_finite() { arc_jerk_of(&coef, points, &s, ws) } else { f64::INFINITY };
    Smoothness { arc_jerk, max_curvature }
}

/// [`Smoothness`] of the curves r(·; λ_s) on `polygon` for every row of `shapes`, in order;
/// stops with [`crate::Error::Cancelled`] once `cancel` is cancelled (polled per chunk).
/// Each row depends only on its own λ: bitwise the same for any number of threads.
///
/// # Example
/// ```
/// use opah_core::curve::{batch_smoothness, Domain, Polygon};
/// use opah_core::Cancel;
/// // A straight polygon: J = 0 and κ = 0 for every λ.
/// let p = Polygon::new(&[0., 0., 0., 1., 0., 0., 2., 0., 0., 3., 0., 0.], 3).unwrap();
/// let m = batch_smoothness(&p, &[[0.0; 3], [0.5, -0.5, 1.5]], Domain::Paper, &Cancel::new()).unwrap();
/// assert!(m.iter().all(|m| m.arc_jerk == 0.0 && m.max_curvature == 0.0));
/// ```
pub fn batch_smoothness(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    domain: Domain,
    cancel: &Cancel,
) -> Result<Vec<Smoothness>> {
    check_shapes(shapes, domain)?;
    let mut out = vec![Smoothness::default(); shapes.len()];
    out.par_chunks_mut(CHUNK).zip(shapes.par_chunks(CHUNK)).try_for_each(|(o, s)| {
        cancel.check()?;
        let mut ws = Workspace::new(MAX_INTERVALS);
        for (oi, shape) in o.iter_mut().zip(s) {
            *oi = smoothness_of(polygon, shape, &mut ws);
        }
        Ok(())
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::bezier::Curve;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    fn example1_r4() -> Polygon {
        Polygon::new(&[27.25, 9., 14., 22., 15., 12., 22., 14., 22., 37.25, 29., 29.], 3).unwrap()
    }

    fn random_polygon(rng: &mut StdRng) -> Polygon {
        let flat: Vec<f64> = (0..12).map(|_| rng.random_range(-10.0..10.0)).collect();
        Polygon::new(&flat, 3).unwrap()
    }

    fn paper_lambda(rng: &mut StdRng) -> [f64; 3] {
        [rng.random_range(-1.95..0.95), rng.random_range(-0.95..1.95), rng.random_range(-0.95..2.9)]
    }

    /// J from the Frenet form ∫ (κ_s² + κ⁴ + κ²τ²) v dt by 2000 panels of 5-point
    /// Gauss–Legendre, with κ, τ from the public pointwise API and κ_s from
    /// dκ/dt = (w·(a × c)) / (|w| v³) − 3 |w| (a·b) / v⁵ (w = a × b): a formula that shares
    /// nothing with the vector X of the module.
    fn frenet_arc_jerk(c: &Curve) -> f64 {
        let x = [
            0.0,
            0.538_469_310_105_683_1,
            -0.538_469_310_105_683_1,
            0.906_179_845_938_664,
            -0.906_179_845_938_664,
        ];
        let w = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let panels = 2000;
        let mut sum = 0.0;
        for p in 0..panels {
            let (lo, h) = (p as f64 / panels as f64, 0.5 / panels as f64);
            for (xi, wi) in x.iter().zip(&w) {
                let t = lo + h * (1.0 + xi);
                let (a, b, cc) =
                    (c.derivative(t, 1).unwrap(), c.derivative(t, 2).unwrap(), c.derivative(t, 3).unwrap());
                let v = norm(&a);
                let wv = crate::geom::cross(&a, &b);
                let wn = norm(&wv);
                let dk = dot(&wv, &crate::geom::cross(&a, &cc)) / (wn * v.powi(3))
                    - 3.0 * wn * dot(&a, &b) / v.powi(5);
                let k = c.curvature(t).unwrap();
                let tau = c.torsion(t).unwrap();
                let ks = dk / v;
                sum += wi * h * (ks * ks + k.powi(4) + k * k * tau * tau) * v;
            }
        }
        sum
    }

    fn one(polygon: &Polygon, shape: [f64; 3]) -> Smoothness {
        batch_smoothness(polygon, &[shape], Domain::Any, &Cancel::new()).unwrap()[0]
    }

    #[test]
    fn arc_jerk_matches_the_frenet_form_by_composite_gauss_legendre() {
        // 2000 panels of a 10th-order rule on smooth integrands: the reference's own error is
        // far below 1e-10 relative on these curves (their speed stays ≥ 5% of the legs), so
        // a 1e-8 request is held to 2e-8 (the estimate is QUADPACK's, not a bound).
        let mut rng = StdRng::seed_from_u64(41);
        let polygons = [example1_r4(), random_polygon(&mut rng), random_polygon(&mut rng)];
        let mut worst = 0.0f64;
        for polygon in &polygons {
            for _ in 0..8 {
                let s = paper_lambda(&mut rng);
                let got = one(polygon, s).arc_jerk;
                let want = frenet_arc_jerk(&Curve::new(polygon.clone(), s, Domain::Any).unwrap());
                let rel = ((got - want) / want).abs();
                worst = worst.max(rel);
                assert!(rel <= 2e-8, "λ = {s:?}: {got} vs {want}");
            }
        }
        println!("arc jerk: worst relative error against the Frenet form {worst:.1e}");
    }

    #[test]
    fn max_curvature_matches_a_dense_scan_refined() {
        // The reference: κ on 200 001 uniform points, its best point refined by 200 steps of
        // ternary search on the two neighbouring intervals (κ is smooth there). Requested
        // and held: 1e-10 relative, including λ3 near 3, where κ peaks sharply at t → 1.
        let mut rng = StdRng::seed_from_u64(42);
        let polygons = [example1_r4(), random_polygon(&mut rng), random_polygon(&mut rng)];
        for polygon in &polygons {
            for i in 0..12 {
                let mut s = paper_lambda(&mut rng);
                if i % 3 == 0 {
                    s[2] = 3.0 - 10f64.powi(-(i / 3 + 2)); // 3 − 1e-2 … 3 − 1e-5
                }
                let c = Curve::new(polygon.clone(), s, Domain::Any).unwrap();
                let n = 200_000;
                let k = |t: f64| c.curvature(t).unwrap();
                let (mut bi, mut bk) = (0, 0.0);
                for j in 0..=n {
                    let v = k(j as f64 / n as f64);
                    if v > bk {
                        (bi, bk) = (j, v);
                    }
                }
                let (mut lo, mut hi) =
                    ((bi.max(1) - 1) as f64 / n as f64, ((bi + 1).min(n)) as f64 / n as f64);
                for _ in 0..200 {
                    let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                    if k(m1) < k(m2) {
                        lo = m1;
                    } else {
                        hi = m2;
                    }
                }
                let want = bk.max(k(0.5 * (lo + hi)));
                let got = one(polygon, s).max_curvature;
                assert!(((got - want) / want).abs() <= 1e-10, "λ = {s:?}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn straight_curves_have_no_jerk_and_no_curvature() {
        let p = Polygon::new(&[1., 2., 3., 2., 3., 4., 4., 5., 6., 5., 6., 7.], 3).unwrap();
        for s in [[0.0; 3], [0.9, -0.9, 2.9], [-1.9, 1.9, -0.9]] {
            let m = one(&p, s);
            assert!(m.arc_jerk.abs() <= 1e-20 && m.max_curvature <= 1e-12, "{s:?}: {m:?}");
        }
    }

    #[test]
    fn scaling_by_a_power_of_two_scales_jerk_and_curvature_exactly() {
        // J has units length⁻³ and κ length⁻¹; σ absorbs a power-of-two scale exactly, so the
        // scaled computation is the same bits and J(8P) = J(P)/512, max κ(8P) = max κ(P)/8.
        let p = example1_r4();
        let s = [-0.4, 0.3, 1.2];
        let m = one(&p, s);
        let flat: Vec<f64> = p.points().iter().flatten().map(|v| v * 8.0).collect();
        let q = Polygon::new(&flat, 3).unwrap();
        let n = one(&q, s);
        assert_eq!(n.arc_jerk, m.arc_jerk / 512.0);
        assert_eq!(n.max_curvature, m.max_curvature / 8.0);
    }

    #[test]
    fn a_vanishing_end_speed_gives_infinite_jerk_and_curvature() {
        // λ3 = 3 stops the curve at t = 1 (r'(1) = 0): a cusp, J and max κ unbounded.
        let m = one(&example1_r4(), [0.0, 0.0, 3.0]);
        assert_eq!((m.arc_jerk, m.max_curvature), (f64::INFINITY, f64::INFINITY));
    }

    #[test]
    fn batch_is_bitwise_independent_of_the_thread_count_and_cancellable() {
        let mut rng = StdRng::seed_from_u64(43);
        let p = random_polygon(&mut rng);
        let shapes: Vec<[f64; 3]> = (0..3 * CHUNK).map(|_| paper_lambda(&mut rng)).collect();
        let many = batch_smoothness(&p, &shapes, Domain::Paper, &Cancel::new()).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let single = pool.install(|| batch_smoothness(&p, &shapes, Domain::Paper, &Cancel::new()).unwrap());
        let bits = |m: &Smoothness| (m.arc_jerk.to_bits(), m.max_curvature.to_bits());
        assert!(many.iter().zip(&single).all(|(a, b)| bits(a) == bits(b)));
        let cancel = Cancel::new();
        cancel.cancel();
        assert_eq!(batch_smoothness(&p, &shapes, Domain::Paper, &cancel), Err(crate::Error::Cancelled));
        let e = batch_smoothness(&p, &[[0.0, 0.0, 9.0]], Domain::Paper, &Cancel::new()).unwrap_err();
        assert_eq!(e.arg(), "shapes");
    }
}
