//! One curve: a control polygon with a fixed shape λ, evaluated through its power form.

use crate::curve::polygon::{Coefficients, Polygon};
use crate::curve::quadrature::{integrate, Integrand, Tolerance, Workspace, NP};
use crate::curve::shape::Domain;
use crate::error::{check_finite, Error, Result};

pub(crate) type V3 = [f64; 3];

#[inline(always)]
pub(crate) fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline(always)]
pub(crate) fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}

#[inline(always)]
fn dist(a: &V3, b: &V3) -> f64 {
    norm(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

/// r, r', r'', r''' at t by Horner's rule on the power form.
#[inline(always)]
pub(crate) fn jet(c: &Coefficients, t: f64) -> [V3; 4] {
    let mut out = [[0.0; 3]; 4];
    for j in 0..3 {
        let (c0, c1, c2, c3, c4) = (c[0][j], c[1][j], c[2][j], c[3][j], c[4][j]);
        out[0][j] = (((c4 * t + c3) * t + c2) * t + c1) * t + c0;
        out[1][j] = ((4.0 * c4 * t + 3.0 * c3) * t + 2.0 * c2) * t + c1;
        out[2][j] = (12.0 * c4 * t + 6.0 * c3) * t + 2.0 * c2;
        out[3][j] = 24.0 * c4 * t + 6.0 * c3;
    }
    out
}

/// κ = ||r' × r''|| / ||r'||³; +inf at a stationary point (r' = 0), where it is unbounded.
#[inline(always)]
pub(crate) fn curvature_of(d1: &V3, d2: &V3) -> f64 {
    let s2 = dot(d1, d1);
    let c = cross(d1, d2);
    let n = dot(&c, &c).sqrt();
    if s2 == 0.0 {
        return f64::INFINITY;
    }
    n / (s2 * s2.sqrt())
}

/// τ = (r' × r'')·r''' / ||r' × r''||²; 0 where r' × r'' vanishes (straight pieces,
/// inflections, 2-D curves), where torsion is undefined.
#[inline(always)]
pub(crate) fn torsion_of(d1: &V3, d2: &V3, d3: &V3) -> f64 {
    let c = cross(d1, d2);
    let n2 = dot(&c, &c);
    // Relative test: r' × r'' is rounding noise compared with |r'||r''|.
    let floor = 1e-28 * dot(d1, d1) * dot(d2, d2);
    if n2 <= floor || n2 == 0.0 {
        return 0.0;
    }
    dot(&c, d3) / n2
}

/// A cubic Bézier curve with three shape parameters (paper Eq. 2).
///
/// # Example
/// ```
/// use opah_core::{curve::Curve, polygon::Polygon, shape::Domain};
/// let p = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let c = Curve::new(p, [0.5, -0.2, 1.0], Domain::Nonnegative).unwrap();
/// assert_eq!(c.point(0.0).unwrap(), [0., 0., 0.]);
/// assert_eq!(c.point(1.0).unwrap(), [3., 0., 0.]);
/// // r'(0) = (3 + λ1)(P1 - P0)
/// assert!((c.derivative(0.0, 1).unwrap()[0] - 3.5).abs() < 1e-14);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    polygon: Polygon,
    shape: [f64; 3],
    coef: Coefficients,
    /// Power form in s = 1 - t, used for t > 1/2 so both halves are evaluated near their
    /// expansion point (|t| ≤ 1/2): smaller rounding, and r(1) = P3 exactly.
    coef_end: Coefficients,
}

fn check_t(t: f64) -> Result<()> {
    if !t.is_finite() {
        return Err(Error::non_finite("t", format!("t = {t} is not finite")));
    }
    if !(0.0..=1.0).contains(&t) {
        return Err(Error::invalid("t", format!("t = {t} is outside [0, 1]")));
    }
    Ok(())
}

/// Derivative coefficients of the power form, hoisted out of the node loops:
/// r' = Σ e_k t^k (k < 4), r'' = Σ f_k t^k (k < 3), r''' = Σ g_k t^k (k < 2).
#[inline(always)]
fn derivative_coefficients(c: &Coefficients) -> ([V3; 4], [V3; 3], [V3; 2]) {
    let mut e = [[0.0; 3]; 4];
    let mut f = [[0.0; 3]; 3];
    let mut g = [[0.0; 3]; 2];
    for k in 0..3 {
        e[0][k] = c[1][k];
        e[1][k] = 2.0 * c[2][k];
        e[2][k] = 3.0 * c[3][k];
        e[3][k] = 4.0 * c[4][k];
        f[0][k] = 2.0 * c[2][k];
        f[1][k] = 6.0 * c[3][k];
        f[2][k] = 12.0 * c[4][k];
        g[0][k] = 6.0 * c[3][k];
        g[1][k] = 24.0 * c[4][k];
    }
    (e, f, g)
}

/// Σ||r - P_i||: smooth and square-root heavy (4 per node), so it is integrated on its own
/// partition, which needs fewer intervals than the curvature terms.
pub(crate) struct Distance<'a> {
    coef: &'a Coefficients,
    points: &'a [[f64; 3]; 4],
}

impl Integrand<1> for Distance<'_> {
    const NONNEGATIVE: bool = true;

    #[inline(always)]
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 1]) {
        let (c, pts) = (self.coef, self.points);
        // One fused, branch-free loop over the lanes: no scratch arrays, vectorised whole.
        for j in 0..NP {
            let x = t[j];
            let mut r = [0.0; 3];
            for k in 0..3 {
                r[k] = (((c[4][k] * x + c[3][k]) * x + c[2][k]) * x + c[1][k]) * x + c[0][k];
            }
            let mut dsum = 0.0;
            for p in pts {
                let (ex, ey, ez) = (r[0] - p[0], r[1] - p[1], r[2] - p[2]);
                dsum += (ex * ex + ey * ey + ez * ez).sqrt();
            }
            out[0][j] = dsum;
        }
    }
}

/// Speed, κ², κ and |τ|: the terms that peak or turn sharp where the speed is small, refined
/// together (the length rides on the intervals κ² needs, as it always did).
///
/// The derivatives are evaluated scaled by an exact power of two 1/σ (σ ≈ max |r' coefficient|),
/// so that the one division per node, 1 / (|r' × r''|² |r'|³), can neither overflow nor
/// underflow for any polygon scale; [`Bending::unscale`] undoes it exactly.
pub(crate) struct Bending {
    e: [V3; 4],
    f: [V3; 3],
    g: [V3; 2],
    sigma: f64,
}

/// 2^⌊log₂ m⌋ for a normal m > 0, else 1: a scale factor that multiplies exactly.
#[inline(always)]
fn power_of_two_below(m: f64) -> f64 {
    if m.is_normal() {
        f64::from_bits(m.to_bits() & 0x7ff0_0000_0000_0000)
    } else {
        1.0
    }
}

impl Bending {
    #[inline(always)]
    pub(crate) fn new(coef: &Coefficients) -> Self {
        let (mut e, mut f, mut g) = derivative_coefficients(coef);
        let mut m = 0.0f64;
        for v in &e {
            m = m.max(v[0].abs()).max(v[1].abs()).max(v[2].abs());
        }
        let sigma = power_of_two_below(m);
        let inv = 1.0 / sigma;
        for k in 0..3 {
            for v in e.iter_mut() {
                v[k] *= inv;
            }
            for v in f.iter_mut() {
                v[k] *= inv;
            }
            for v in g.iter_mut() {
                v[k] *= inv;
            }
        }
        Bending { e, f, g, sigma }
    }

    /// The factors taking (speed, κ², κ, |τ|) of the scaled derivatives to the true ones:
    /// speed scales as σ, κ and τ as 1/σ.
    #[inline(always)]
    pub(crate) fn unscale(&self) -> [f64; 4] {
        let inv = 1.0 / self.sigma;
        [self.sigma, inv * inv, inv, inv]
    }
}

impl Integrand<4> for Bending {
    const NONNEGATIVE: bool = true;

    #[inline(always)]
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 4]) {
        let (e, f, g) = (&self.e, &self.f, &self.g);
        for j in 0..NP {
            let x = t[j];
            let mut a = [0.0; 3];
            let mut b = [0.0; 3];
            let mut d = [0.0; 3];
            for k in 0..3 {
                a[k] = ((e[3][k] * x + e[2][k]) * x + e[1][k]) * x + e[0][k];
                b[k] = (f[2][k] * x + f[1][k]) * x + f[0][k];
                d[k] = g[1][k] * x + g[0][k];
            }
            let s2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
            let (cx, cy, cz) =
                (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
            let n2 = cx * cx + cy * cy + cz * cz;
            let s = s2.sqrt();
            // One division for both: κ = |c| / s³ = |c| · |c|² · q and τ = g / |c|² = g · s³ · q
            // with q = 1 / (|c|² s³). q is finite whenever the speed and r' × r'' are nonzero
            // (the scaling keeps |c|² s³ in range); κ = 0 where either vanishes, as before.
            let s3 = s2 * s;
            let den = n2 * s3;
            let q = 1.0 / den;
            let k = if den > 0.0 { n2.sqrt() * (n2 * q) } else { 0.0 };
            // τ is undefined where r' × r'' is rounding noise compared with |r'||r''|: 0 there.
            let floor = 1e-28 * s2 * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
            let gt = cx * d[0] + cy * d[1] + cz * d[2];
            let tau = if n2 > floor && den > 0.0 { gt * (s3 * q) } else { 0.0 };
            out[0][j] = s;
            out[1][j] = k * k;
            out[2][j] = k;
            out[3][j] = tau.abs();
        }
    }
}

/// Scratch for [`metrics_of`]: one quadrature workspace per integrand group.
#[derive(Debug, Clone)]
pub(crate) struct MetricsWorkspace {
    distance: Workspace<1>,
    bending: Workspace<4>,
}

impl MetricsWorkspace {
    pub(crate) fn new(max_intervals: usize) -> Self {
        MetricsWorkspace { distance: Workspace::new(max_intervals), bending: Workspace::new(max_intervals) }
    }
}

/// The integrated metrics of one curve (docs/design.md §2 step 3), all in the curve's parameter u.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// L = ∫ ||r'|| du.
    pub length: f64,
    /// O_κ = ∫ κ² du.
    pub curvature_energy: f64,
    /// O_J = ∫ ||r'''||² du (closed form).
    pub jerk_energy: f64,
    /// ∫ κ du.
    pub mean_curvature: f64,
    /// ∫ |τ| du.
    pub mean_abs_torsion: f64,
    /// O_d = ∫ Σ_i ||r - P_i|| du.
    pub distance_objective: f64,
}

/// Accuracy requested of the quadrature; see [`Accuracy::batch`], [`Accuracy::fast`] and
/// [`Accuracy::single`].
#[derive(Debug, Clone, Copy)]
pub struct Accuracy {
    /// Relative (and absolute) tolerance of (length, ∫κ², ∫κ, ∫|τ|, O_d).
    pub tol: Tolerance<5>,
    pub max_intervals: usize,
    /// Start O_d from the halves of [0, 1] (true) or from [0, 1] itself (false: at the fast
    /// tier's tolerance one K31 rule on [0, 1] meets it for most samples).
    pub distance_from_halves: bool,
    /// Start (speed, κ², κ, |τ|) from the halves (true) or from [0, 1] (false; both are split
    /// further at τ's sign changes and near an end whose speed is small).
    pub bending_from_halves: bool,
}

impl Accuracy {
    /// Used by the batch sweeps: length to 1e-11 relative, ∫κ², ∫κ and O_d to 1e-8, ∫|τ| to 1e-6.
    pub fn batch() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-11, 1e-8, 1e-8, 1e-6, 1e-8], atol: [0.0; 5] },
            max_intervals: 200,
            distance_from_halves: true,
            bending_from_halves: true,
        }
    }
    /// The fast tier of the batches, for ranking: every integral to 1e-6 relative, O_d
    /// started from [0, 1]; the same error estimate as [`Accuracy::batch`].
    pub fn fast() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-6; 5], atol: [0.0; 5] },
            distance_from_halves: false,
            ..Accuracy::batch()
        }
    }
    /// Used for one curve: every integral to 1e-13 relative (length) or 1e-11 (the others).
    pub fn single() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-13, 1e-11, 1e-11, 1e-9, 1e-13], atol: [0.0; 5] },
            max_intervals: 2000,
            distance_from_halves: true,
            bending_from_halves: true,
        }
    }
}

/// Square roots and divisions per integrand lane of one rule evaluation: [`Bending`] takes
/// √|r'|², √|r' × r''|² and one division; [`Distance`] the four √|r − P_i|².
pub(crate) const BENDING_SQRT_DIV: [usize; 2] = [2, 1];
pub(crate) const DISTANCE_SQRT_DIV: [usize; 2] = [4, 0];

/// What [`metrics_of`] did: rule evaluations of each integrand group, and whether every
/// component met its tolerance.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Work {
    pub(crate) bending_rules: usize,
    pub(crate) distance_rules: usize,
    pub(crate) converged: bool,
}

/// The sign changes of g = (r' × r'')·r''' on (0, 1): where |τ| has a kink. Returns the number
/// of breakpoints written after `breaks[0] = 0`; `breaks[n + 1] = 1`.
///
/// For the quartic power form g is a cubic (the parallel terms cancel):
/// g(t) = 12[c1 c2 c3] + 48[c1 c2 c4] t + 72[c1 c3 c4] t² + 48[c2 c3 c4] t³, [·] = det.
/// The roots of g' split [0, 1] into monotone pieces; each piece whose ends have opposite
/// signs holds exactly one root, bracketed to rounding by bisection on the power form.
#[inline(always)]
pub(crate) fn torsion_breaks(coef: &Coefficients, breaks: &mut [f64; 19]) -> usize {
    let det = |a: &V3, b: &V3, c: &V3| dot(&cross(a, b), c);
    let [_, c1, c2, c3, c4] = coef;
    let p = [12.0 * det(c1, c2, c3), 48.0 * det(c1, c2, c4), 72.0 * det(c1, c3, c4), 48.0 * det(c2, c3, c4)];
    let g = |t: f64| ((p[3] * t + p[2]) * t + p[1]) * t + p[0];
    // Critical points: g' = p1 + 2 p2 t + 3 p3 t² = 0 (stable quadratic formula).
    let (qa, qb, qc) = (3.0 * p[3], 2.0 * p[2], p[1]);
    let mut knots = [0.0; 4];
    let mut nk = 1;
    let mut push = |t: f64| {
        if t > 0.0 && t < 1.0 {
            knots[nk] = t;
            nk += 1;
        }
    };
    if qa == 0.0 {
        if qb != 0.0 {
            push(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc > 0.0 {
            let q = -0.5 * (qb + disc.sqrt().copysign(qb));
            push(q / qa);
            if q != 0.0 {
                push(qc / q);
            }
        }
    }
    if nk == 3 && knots[1] > knots[2] {
        knots.swap(1, 2);
    }
    knots[nk] = 1.0;
    let mut n = 0;
    breaks[0] = 0.0;
    for w in knots[..=nk].windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (glo, ghi) = (g(lo), g(hi));
        if !((glo < 0.0 && ghi > 0.0) || (glo > 0.0 && ghi < 0.0)) {
            continue;
        }
        // A break within ~1e-13 of the kink leaves a quadrature error far below rounding.
        while hi - lo > 1e-13 {
            let m = 0.5 * (lo + hi);
            let gm = g(m);
            if (gm < 0.0) == (glo < 0.0) && gm != 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        n += 1;
        breaks[n] = 0.5 * (lo + hi);
    }
    breaks[n + 1] = 1.0;
    n
}

/// All integrated metrics of the curve with coefficients `coef` over polygon `points`.
///
/// Two integrand groups, each adaptive on its own partition of [0, 1] (every integral is
/// still one rule summed over one partition): Σ||r − P_i||, and (speed, κ², κ, |τ|).
#[inline(always)]
pub(crate) fn metrics_of(
    coef: &Coefficients,
    points: &[[f64; 3]; 4],
    jerk_energy: f64,
    acc: &Accuracy,
    ws: &mut MetricsWorkspace,
) -> (Metrics, bool, Work) {
    let (rt, at) = (&acc.tol.rtol, &acc.tol.atol);
    // O_d is smooth on [0, 1] (its square roots vanish only at the ends, where |r − P_0| and
    // |r − P_3| are t·√(…) and (1 − t)·√(…), analytic there).
    let tol = Tolerance { rtol: [rt[4]], atol: [at[4]] };
    let halves: &[f64] = if acc.distance_from_halves { &[0.0, 0.5, 1.0] } else { &[0.0, 1.0] };
    let di = integrate(&mut Distance { coef, points }, halves, &tol, &mut ws.distance);
    // The bending terms start from the halves (almost every sample needs them anyway) and are
    // split further at the sign changes of τ, where |τ| has a kink.
    let mut breaks = [0.0; 19];
    let n = torsion_breaks(coef, &mut breaks);
    let mut m = n + 2;
    // Where the end speed is small against the polygon's legs, κ peaks within a few percent
    // of that end; a break 5% from it saves the bisections the peak would cost (measured on
    // r_4 of Example 1 over the paper's box: 3.84 → 3.38 evaluations of the rule per sample).
    let legs = dist(&points[1], &points[0]) + dist(&points[2], &points[1]) + dist(&points[3], &points[2]);
    let mut end_speed = [0.0; 3];
    for (k, v) in end_speed.iter_mut().enumerate() {
        *v = coef[1][k] + 2.0 * coef[2][k] + 3.0 * coef[3][k] + 4.0 * coef[4][k];
    }
    let half = if acc.bending_from_halves { f64::NEG_INFINITY } else { f64::INFINITY };
    for (t, speed) in [(0.5, half), (0.05, norm(&coef[1])), (0.95, norm(&end_speed))] {
        if speed < 0.25 * legs && !breaks[..m].contains(&t) {
            breaks[m] = t;
            m += 1;
        }
    }
    breaks[..m].sort_unstable_by(f64::total_cmp);
    let mut bending = Bending::new(coef);
    let unscale = bending.unscale();
    let tol = Tolerance {
        rtol: [rt[0], rt[1], rt[2], rt[3]],
        atol: [at[0] / unscale[0], at[1] / unscale[1], at[2] / unscale[2], at[3] / unscale[3]],
    };
    let mut be = integrate(&mut bending, &breaks[..m], &tol, &mut ws.bending);
    for (v, u) in be.value.iter_mut().zip(unscale) {
        *v *= u;
    }
    (
        Metrics {
            length: be.value[0],
            curvature_energy: be.value[1],
            jerk_energy,
            mean_curvature: be.value[2],
            mean_abs_torsion: be.value[3],
            distance_objective: di.value[0],
        },
        di.converged && be.converged,
        Work { bending_rules: be.rules, distance_rules: di.rules, converged: di.converged && be.converged },
    )
}

/// ∫||r'''||² from the two top power coefficients: r''' = 6 c3 + 24 c4 t.
#[inline]
pub(crate) fn jerk_energy_of(c: &Coefficients) -> f64 {
    36.0 * dot(&c[3], &c[3]) + 144.0 * dot(&c[3], &c[4]) + 192.0 * dot(&c[4], &c[4])
}

/// ||r'(t)||, the arc-length integrand (also used by [`super::arclength`]).
pub(crate) struct Speed<'a>(pub(crate) &'a Coefficients);

impl Integrand<1> for Speed<'_> {
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 1]) {
        for j in 0..NP {
            let [_, d1, _, _] = jet(self.0, t[j]);
            out[0][j] = dot(&d1, &d1).sqrt();
        }
    }
}

impl Curve {
    /// A curve on `polygon` with shape λ, checked against `domain`.
    pub fn new(polygon: Polygon, shape: [f64; 3], domain: Domain) -> Result<Self> {
        domain.check("shape", &shape)?;
        let coef = polygon.coefficients(&shape);
        let coef_end = polygon.reversed().coefficients(&[-shape[2], -shape[1], -shape[0]]);
        Ok(Curve { polygon, shape, coef, coef_end })
    }

    /// r and its first three derivatives at t, from the power form expanded at the nearer end.
    fn jet_at(&self, t: f64) -> [V3; 4] {
        if t <= 0.5 {
            return jet(&self.coef, t);
        }
        let [r, d1, d2, d3] = jet(&self.coef_end, 1.0 - t);
        // d/dt = -d/ds: odd derivatives change sign.
        [r, d1.map(|v| -v), d2, d3.map(|v| -v)]
    }

    pub fn polygon(&self) -> &Polygon {
        &self.polygon
    }

    pub fn shape(&self) -> [f64; 3] {
        self.shape
    }

    /// Power-form coefficients c_0..c_4 (rows), r(t) = Σ c_k t^k.
    pub fn power_coefficients(&self) -> &Coefficients {
        &self.coef
    }

    /// r(t), t ∈ [0, 1].
    pub fn point(&self, t: f64) -> Result<V3> {
        check_t(t)?;
        Ok(self.jet_at(t)[0])
    }

    /// The derivative of order 1..=4 with respect to t.
    pub fn derivative(&self, t: f64, order: usize) -> Result<V3> {
        check_t(t)?;
        match order {
            1..=3 => Ok(self.jet_at(t)[order]),
            4 => {
                let c4 = self.coef[4];
                Ok([24.0 * c4[0], 24.0 * c4[1], 24.0 * c4[2]])
            }
            _ => Err(Error::invalid("order", format!("order = {order}; expected 1, 2, 3 or 4"))),
        }
    }

    /// Curvature κ(t); +inf where the speed is exactly zero.
    pub fn curvature(&self, t: f64) -> Result<f64> {
        check_t(t)?;
        let [_, d1, d2, _] = self.jet_at(t);
        Ok(curvature_of(&d1, &d2))
    }

    /// Torsion τ(t); 0 where r' × r'' = 0 (undefined there), and always 0 for 2-D curves.
    pub fn torsion(&self, t: f64) -> Result<f64> {
        check_t(t)?;
        let [_, d1, d2, d3] = self.jet_at(t);
        Ok(torsion_of(&d1, &d2, &d3))
    }

    /// ∫₀ᵗ ||r'(u)|| du, adaptive Gauss–Kronrod to ~1e-13 relative.
    ///
    /// (The rule's rounding floor is 50 ε ≈ 1.1e-14 of ∫|f|, so tighter requests cannot be met.)
    pub fn arc_length(&self, t: f64) -> Result<f64> {
        check_t(t)?;
        Ok(self.arc_length_unchecked(t))
    }

    fn arc_length_unchecked(&self, t: f64) -> f64 {
        let mut ws = Workspace::new(2000);
        let tol = Tolerance { rtol: [1e-13], atol: [1e-15 * self.polygon.scale()] };
        integrate(&mut Speed(&self.coef), &[0.0, t], &tol, &mut ws).value[0]
    }

    /// L = ∫₀¹ ||r'|| du.
    pub fn length(&self) -> f64 {
        self.arc_length_unchecked(1.0)
    }

    /// The parameter t with arc_length(t) = s, s ∈ [0, L]: safeguarded Newton on the
    /// monotone arc length, to 1e-13 × L.
    pub fn parameter_at_length(&self, s: f64) -> Result<f64> {
        if !s.is_finite() {
            return Err(Error::non_finite("s", format!("s = {s} is not finite")));
        }
        let total = self.length();
        if s < 0.0 || s > total * (1.0 + 1e-12) {
            return Err(Error::invalid("s", format!("s = {s} is outside [0, L = {total}]")));
        }
        let s = s.min(total);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut t = s / total;
        for _ in 0..100 {
            let f = self.arc_length_unchecked(t) - s;
            if f.abs() <= 1e-13 * total {
                return Ok(t);
            }
            if f > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let [_, d1, _, _] = self.jet_at(t);
            let speed = dot(&d1, &d1).sqrt();
            let newton = t - f / speed;
            t = if speed > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            if hi - lo <= 4.0 * f64::EPSILON {
                return Ok(t);
            }
        }
        Ok(t)
    }

    /// O_J = ∫₀¹ ||r'''||² du, exact (r''' is linear in t).
    pub fn jerk_energy(&self) -> f64 {
        jerk_energy_of(&self.coef)
    }

    /// All integrated metrics at the tight single-curve accuracy ([`Accuracy::single`]).
    pub fn metrics(&self) -> Metrics {
        let acc = Accuracy::single();
        let mut ws = MetricsWorkspace::new(acc.max_intervals);
        metrics_of(&self.coef, self.polygon.points(), self.jerk_energy(), &acc, &mut ws).0
    }
}

/// Evaluates the basis-function check helper for many t (used by the binding).
pub fn check_ts(ts: &[f64]) -> Result<()> {
    check_finite("t", ts, 1)?;
    if let Some(i) = ts.iter().position(|t| !(0.0..=1.0).contains(t)) {
        return Err(Error::invalid("t", format!("t[{i}] = {} is outside [0, 1]", ts[i])));
    }
    Ok(())
}
