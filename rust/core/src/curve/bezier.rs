//! One curve: a control polygon with a fixed shape λ, evaluated through its power form.

use crate::curve::metrics::engine::{jerk_energy_of, metrics_of, MetricsWorkspace};
use crate::curve::metrics::{Accuracy, Metrics};
use crate::curve::polygon::{Coefficients, Polygon};
use crate::curve::quadrature::{integrate, Integrand, Tolerance, Workspace, NP};
use crate::curve::shape::Domain;
use crate::error::{check_finite, Error, Index, Location, Result};
use crate::geom::{cross, derivative_rows, dot, horner, V3};

/// r, r', r'', r''' at t by Horner's rule on the power form.
#[inline(always)]
pub(crate) fn jet(c: &Coefficients, t: f64) -> [V3; 4] {
    let (e, f, g) = derivative_rows(c);
    [horner(c, t), horner(&e, t), horner(&f, t), horner(&g, t)]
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
/// use opah_core::curve::{Curve, Domain, Polygon};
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
        return Err(Error::non_finite("t", "is not finite").with_value(t));
    }
    if !(0.0..=1.0).contains(&t) {
        return Err(Error::invalid("t", "is outside [0, 1]").with_value(t));
    }
    Ok(())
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
            return Err(Error::non_finite("s", "is not finite").with_value(s));
        }
        let total = self.length();
        if s < 0.0 || s > total * (1.0 + 1e-12) {
            return Err(Error::invalid("s", format!("is outside [0, L = {total}]")).with_value(s));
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
        return Err(
            Error::invalid(Location::new("t").at(Index::Item(i)), "is outside [0, 1]").with_value(ts[i])
        );
    }
    Ok(())
}
