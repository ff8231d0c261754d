//! One curve: a control polygon with a fixed shape λ, evaluated through its power form.

use crate::error::{check_finite, Error, Result};
use crate::polygon::{Coefficients, Polygon};
use crate::quadrature::{integrate, Integrand, Tolerance, Workspace, NP};
use crate::shape::Domain;

pub(crate) type V3 = [f64; 3];

#[inline(always)]
pub(crate) fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline(always)]
pub(crate) fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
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

/// Integrands for a single curve: speed, κ², κ, |τ|, Σ||r - P_i||.
pub struct CurveIntegrand<'a> {
    pub coef: &'a Coefficients,
    pub points: &'a [[f64; 3]; 4],
}

impl Integrand<5> for CurveIntegrand<'_> {
    #[inline(always)]
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 5]) {
        // Structure of arrays, one simple loop per quantity: the compiler vectorises each.
        let mut r = [[0.0; NP]; 3];
        let mut d1 = [[0.0; NP]; 3];
        let mut d2 = [[0.0; NP]; 3];
        let mut d3 = [[0.0; NP]; 3];
        for k in 0..3 {
            let c = self.coef;
            let (c0, c1, c2, c3, c4) = (c[0][k], c[1][k], c[2][k], c[3][k], c[4][k]);
            for j in 0..NP {
                let x = t[j];
                r[k][j] = (((c4 * x + c3) * x + c2) * x + c1) * x + c0;
                d1[k][j] = ((4.0 * c4 * x + 3.0 * c3) * x + 2.0 * c2) * x + c1;
                d2[k][j] = (12.0 * c4 * x + 6.0 * c3) * x + 2.0 * c2;
                d3[k][j] = 24.0 * c4 * x + 6.0 * c3;
            }
        }
        let mut dsum = [0.0; NP];
        for p in self.points {
            for j in 0..NP {
                let (ex, ey, ez) = (r[0][j] - p[0], r[1][j] - p[1], r[2][j] - p[2]);
                dsum[j] += (ex * ex + ey * ey + ez * ez).sqrt();
            }
        }
        for j in 0..NP {
            let (ax, ay, az) = (d1[0][j], d1[1][j], d1[2][j]);
            let (bx, by, bz) = (d2[0][j], d2[1][j], d2[2][j]);
            let s2 = ax * ax + ay * ay + az * az;
            let s = s2.sqrt();
            let (cx, cy, cz) = (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx);
            let n2 = cx * cx + cy * cy + cz * cz;
            let k = if s2 > 0.0 { n2.sqrt() / (s2 * s) } else { 0.0 };
            // τ is undefined where r' × r'' is rounding noise compared with |r'||r''|: 0 there.
            let floor = 1e-28 * s2 * (bx * bx + by * by + bz * bz);
            let g = cx * d3[0][j] + cy * d3[1][j] + cz * d3[2][j];
            let tau = if n2 > floor && n2 > 0.0 { g / n2 } else { 0.0 };
            out[0][j] = s;
            out[1][j] = k * k;
            out[2][j] = k;
            out[3][j] = tau.abs();
            out[4][j] = dsum[j];
        }
    }
}

/// The integrated metrics of one curve (DESIGN §2.3–2.4), all in the curve's parameter u.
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

/// Accuracy requested of the quadrature; see [`Accuracy::batch`] and [`Accuracy::single`].
#[derive(Debug, Clone, Copy)]
pub struct Accuracy {
    pub tol: Tolerance<5>,
    pub max_intervals: usize,
}

impl Accuracy {
    /// Used by the batch sweeps: length to 1e-11 relative, ∫κ², ∫κ and O_d to 1e-8, ∫|τ| to 1e-6.
    pub fn batch() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-11, 1e-8, 1e-8, 1e-6, 1e-8], atol: [0.0; 5] },
            max_intervals: 200,
        }
    }
    /// Used for one curve: every integral to 1e-13 relative (length) or 1e-11 (the others).
    pub fn single() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-13, 1e-11, 1e-11, 1e-9, 1e-13], atol: [0.0; 5] },
            max_intervals: 2000,
        }
    }
}

/// The sign changes of (r' × r'')·r''' on (0, 1): where |τ| has a kink. Returns the number of
/// breakpoints written after `breaks[0] = 0`; `breaks[n + 1] = 1`.
#[inline(always)]
pub(crate) fn torsion_breaks(coef: &Coefficients, breaks: &mut [f64; 19]) -> usize {
    // g(t) = (r' × r'')·r''' sampled on 16 cells; each sign change is bisected to rounding.
    let g = |t: f64| {
        let [_, d1, d2, d3] = jet(coef, t);
        dot(&cross(&d1, &d2), &d3)
    };
    const CELLS: usize = 16;
    let mut n = 0;
    breaks[0] = 0.0;
    let mut t0 = 0.0;
    let mut g0 = g(0.0);
    for i in 1..=CELLS {
        let t1 = i as f64 / CELLS as f64;
        let g1 = g(t1);
        if (g0 < 0.0 && g1 > 0.0) || (g0 > 0.0 && g1 < 0.0) {
            let (mut lo, mut hi, glo) = (t0, t1, g0);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if !(m > lo && m < hi) {
                    break;
                }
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
        t0 = t1;
        g0 = g1;
    }
    breaks[n + 1] = 1.0;
    n
}

/// All integrated metrics of the curve with coefficients `coef` over polygon `points`.
#[inline(always)]
pub(crate) fn metrics_of(
    coef: &Coefficients,
    points: &[[f64; 3]; 4],
    jerk_energy: f64,
    acc: &Accuracy,
    ws: &mut Workspace<5>,
) -> (Metrics, bool) {
    // Start from the halves (almost every sample needs them anyway) split further at the
    // sign changes of τ, where |τ| has a kink.
    let mut breaks = [0.0; 19];
    let n = torsion_breaks(coef, &mut breaks);
    let mut m = n + 2;
    if !breaks[..m].contains(&0.5) {
        breaks[m] = 0.5;
        m += 1;
        breaks[..m].sort_unstable_by(f64::total_cmp);
    }
    let mut f = CurveIntegrand { coef, points };
    let est = integrate(&mut f, &breaks[..m], &acc.tol, ws);
    let v = est.value;
    (
        Metrics {
            length: v[0],
            curvature_energy: v[1],
            jerk_energy,
            mean_curvature: v[2],
            mean_abs_torsion: v[3],
            distance_objective: v[4],
        },
        est.converged,
    )
}

/// ∫||r'''||² from the two top power coefficients: r''' = 6 c3 + 24 c4 t.
#[inline]
pub(crate) fn jerk_energy_of(c: &Coefficients) -> f64 {
    36.0 * dot(&c[3], &c[3]) + 144.0 * dot(&c[3], &c[4]) + 192.0 * dot(&c[4], &c[4])
}

struct Speed<'a>(&'a Coefficients);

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

    /// ∫₀ᵗ ||r'(u)|| du, adaptive Gauss–Kronrod to ~1e-14 relative.
    pub fn arc_length(&self, t: f64) -> Result<f64> {
        check_t(t)?;
        Ok(self.arc_length_unchecked(t))
    }

    fn arc_length_unchecked(&self, t: f64) -> f64 {
        let mut ws = Workspace::new(2000);
        let tol = Tolerance { rtol: [1e-14], atol: [1e-15 * self.polygon.scale()] };
        integrate(&mut Speed(&self.coef), &[0.0, t], &tol, &mut ws).value[0]
    }

    /// L = ∫₀¹ ||r'|| du.
    pub fn length(&self) -> f64 {
        self.arc_length_unchecked(1.0)
    }

    /// The parameter t with arc_length(t) = s, s ∈ [0, L]: safeguarded Newton on the
    /// monotone arc length, to 1e-14 × L.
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
            if f.abs() <= 1e-14 * total {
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
        let mut ws = Workspace::new(acc.max_intervals);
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
#[doc(hidden)]
pub fn torsion_breaks_pub(coef: &Coefficients, breaks: &mut [f64; 19]) -> usize {
    torsion_breaks(coef, breaks)
}
