//! Points of constant arc-length spacing along one curve, in one sweep.
//!
//! For targets s_i = i·L/(n−1) the parameters t_i with s(t_i) = s_i are found in increasing
//! order. Each t_i is a safeguarded Newton iteration on g(t) = s(t_{i−1}) + ∫_{t_{i−1}}^t ||r'||
//! − s_i over the bracket [t_{i−1}, 1], so every quadrature covers only the short step from
//! the previous point (the curve's own adaptive Gauss–Kronrod integrand and rule, as
//! [`Curve::arc_length`]), and the whole table costs O(n) short integrals instead of the
//! O(n) integrals from 0 that n calls of [`Curve::parameter_at_length`] would make.
//!
//! Accuracy: each t_i meets |s(t_i) − s_i| ≤ 1e-13·L (the tolerance of
//! `parameter_at_length`); the running sum s(t_{i−1}) adds at most n rounding errors of its
//! increments, ~n·1e-16·L.

use crate::curve::bezier::{Curve, Speed};
use crate::curve::quadrature::{integrate, Tolerance, Workspace};
use crate::error::{Error, Result};

/// n parameters of constant arc-length spacing and the curve's length.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcLengthPoints {
    /// t_0 = 0 < t_1 < ... < t_{n−1} = 1 with s(t_i) = i·L/(n−1).
    pub t: Vec<f64>,
    /// The normalised arc length i/(n−1) of each point.
    pub s: Vec<f64>,
    /// L = s(1), in the units of the control points.
    pub length: f64,
}

/// Relative accuracy of each point's arc length (that of [`Curve::parameter_at_length`]).
const RTOL: f64 = 1e-13;

/// The `n` (≥ 2) points of constant arc-length spacing of `curve`.
///
/// Errors: `n_points` < 2; a curve of zero length (`curve`), whose arc length cannot be
/// inverted.
pub fn arc_length_points(curve: &Curve, n: usize) -> Result<ArcLengthPoints> {
    if n < 2 {
        return Err(Error::invalid("n_points", format!("at least 2 points are needed, got {n}")));
    }
    let length = curve.length();
    if length.is_nan() || length <= 0.0 {
        return Err(Error::degenerate("curve", "the curve has zero length: no arc-length spacing"));
    }
    let mut ws = Workspace::new(200);
    let tol = Tolerance { rtol: [RTOL], atol: [1e-15 * curve.polygon().scale()] };
    let mut speed = Speed(curve.power_coefficients());
    let mut step = |a: f64, b: f64| integrate(&mut speed, &[a, b], &tol, &mut ws).value[0];

    let last = (n - 1) as f64;
    let mut t = Vec::with_capacity(n);
    let mut s = Vec::with_capacity(n);
    t.push(0.0);
    s.push(0.0);
    // (t, s(t)) of the previous point: the start of every integral below.
    let (mut t0, mut s0) = (0.0f64, 0.0f64);
    for i in 1..n - 1 {
        let target = length * (i as f64 / last);
        let (mut lo, mut hi) = (t0, 1.0f64);
        // Linear guess within the bracket: the remaining length spread over the remaining t.
        let mut ti = t0 + (target - s0) / (length - s0) * (1.0 - t0);
        let mut si = s0 + step(t0, ti);
        for _ in 0..100 {
            let g = si - target;
            if g.abs() <= RTOL * length {
                break;
            }
            if g > 0.0 {
                hi = ti;
            } else {
                lo = ti;
            }
            let v = curve.derivative(ti, 1).map(|d| d.iter().map(|x| x * x).sum::<f64>().sqrt())?;
            let newton = ti - g / v;
            ti = if v > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            si = s0 + step(t0, ti);
            if hi - lo <= 4.0 * f64::EPSILON {
                break;
            }
        }
        t.push(ti);
        s.push(i as f64 / last);
        (t0, s0) = (ti, si);
    }
    t.push(1.0);
    s.push(1.0);
    Ok(ArcLengthPoints { t, s, length })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::polygon::Polygon;
    use crate::curve::shape::Domain;

    fn curve(shape: [f64; 3]) -> Curve {
        let p = Polygon::new(&[0.0, 0.0, 0.0, 1.0, 3.0, 0.5, 4.0, -1.0, 2.0, 5.0, 2.0, 1.0], 3).unwrap();
        Curve::new(p, shape, Domain::Any).unwrap()
    }

    #[test]
    fn points_have_the_arc_length_they_claim() {
        for shape in [[0.0, 0.0, 0.0], [-2.0, 1.5, 2.9], [0.9, -0.9, -0.5]] {
            let c = curve(shape);
            let n = 37;
            let p = arc_length_points(&c, n).unwrap();
            assert_eq!(p.t.len(), n);
            assert_eq!((p.t[0], p.t[n - 1]), (0.0, 1.0));
            assert!(p.t.windows(2).all(|w| w[1] > w[0]), "increasing");
            for (i, &ti) in p.t.iter().enumerate() {
                // Each point independently, from 0, by the curve's own arc length.
                let want = p.length * i as f64 / (n - 1) as f64;
                let got = c.arc_length(ti).unwrap();
                assert!((got - want).abs() <= 2e-13 * p.length, "{shape:?} {i}: {got} vs {want}");
                assert_eq!(p.s[i], i as f64 / (n - 1) as f64);
            }
        }
    }

    #[test]
    fn agrees_with_parameter_at_length() {
        let c = curve([-1.0, 2.0, 1.0]);
        let p = arc_length_points(&c, 9).unwrap();
        for (i, &ti) in p.t.iter().enumerate() {
            let t = c.parameter_at_length(p.length * i as f64 / 8.0).unwrap();
            // Both stop within 1e-13·L in s; the speed is ≥ L/10 here, so t agrees to ~1e-12.
            assert!((t - ti).abs() <= 1e-12, "{i}: {t} vs {ti}");
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let c = curve([0.0, 0.0, 0.0]);
        assert!(arc_length_points(&c, 1).is_err());
        // Zero length is refused earlier, with the polygon (the check above is a guard only).
        assert!(Polygon::new(&[1.0; 12], 3).is_err());
    }
}
