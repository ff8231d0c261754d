//! The integrands of the metrics, evaluated on the [`NP`] lanes of one quadrature rule.
//!
//! Two groups, each integrated on its own adaptive partition by [`super::engine::metrics_of`]:
//! [`Distance`] (Σ‖r − P_i‖) and [`Bending`] (speed, κ², κ, |τ|).

use crate::curve::polygon::Coefficients;
use crate::curve::quadrature::{Integrand, NP, NP2};
use crate::geom::{derivative_rows, horner, V3};

/// Σ||r - P_i||: smooth and square-root heavy (4 per node), so it is integrated on its own
/// partition, which needs fewer intervals than the curvature terms.
pub(crate) struct Distance<'a> {
    pub(crate) coef: &'a Coefficients,
    pub(crate) points: &'a [[f64; 3]; 4],
}

impl Distance<'_> {
    /// The integrand on L lanes: one fused, branch-free loop, no scratch arrays, vectorised whole.
    #[inline(always)]
    fn lanes<const L: usize>(&self, t: &[f64; L], out: &mut [f64; L]) {
        let (c, pts) = (self.coef, self.points);
        for j in 0..L {
            let r = horner(c, t[j]);
            let mut dsum = 0.0;
            for p in pts {
                let (ex, ey, ez) = (r[0] - p[0], r[1] - p[1], r[2] - p[2]);
                dsum += (ex * ex + ey * ey + ez * ez).sqrt();
            }
            out[j] = dsum;
        }
    }
}

impl Integrand<1> for Distance<'_> {
    const NONNEGATIVE: bool = true;

    #[inline(always)]
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 1]) {
        self.lanes(t, &mut out[0]);
    }

    #[inline(always)]
    fn eval_pair(&mut self, t: &[f64; NP2], out: &mut [[f64; NP2]; 1]) {
        self.lanes(t, &mut out[0]);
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
        let (mut e, mut f, mut g) = derivative_rows(coef);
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

    /// The integrand on L lanes (one loop over the lanes, vectorised whole).
    #[inline(always)]
    fn lanes<const L: usize>(&self, t: &[f64; L], out: &mut [[f64; L]; 4]) {
        let (e, f, g) = (&self.e, &self.f, &self.g);
        for j in 0..L {
            let (a, b, d) = (horner(e, t[j]), horner(f, t[j]), horner(g, t[j]));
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

impl Integrand<4> for Bending {
    const NONNEGATIVE: bool = true;

    #[inline(always)]
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 4]) {
        self.lanes(t, out);
    }

    #[inline(always)]
    fn eval_pair(&mut self, t: &[f64; NP2], out: &mut [[f64; NP2]; 4]) {
        self.lanes(t, out);
    }
}

/// Square roots and divisions per integrand lane of one rule evaluation: [`Bending`] takes
/// √|r'|², √|r' × r''|² and one division; [`Distance`] the four √|r − P_i|².
pub(crate) const BENDING_SQRT_DIV: [usize; 2] = [2, 1];
pub(crate) const DISTANCE_SQRT_DIV: [usize; 2] = [4, 0];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::polygon::Polygon;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    #[test]
    fn paired_lanes_are_bitwise_the_single_rule_lanes() {
        // Integrand::eval_pair must compute every lane exactly as eval does (the quadrature
        // pairs rules on that promise). Lanes over all of [0, 1], the ends included.
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..50 {
            let flat: Vec<f64> = (0..12).map(|_| rng.random_range(-10.0..10.0)).collect();
            let polygon = Polygon::new(&flat, 3).unwrap();
            let lambda =
                [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..3.0)];
            let coef = polygon.coefficients(&lambda);
            let mut t = [0.0; NP2];
            for (j, tj) in t.iter_mut().enumerate() {
                *tj = if j % 9 == 0 { (j % 2) as f64 } else { rng.random_range(0.0..1.0) };
            }
            let mut bending = Bending::new(&coef);
            let mut distance = Distance { coef: &coef, points: polygon.points() };
            let (mut b2, mut d2) = ([[0.0; NP2]; 4], [[0.0; NP2]; 1]);
            bending.eval_pair(&t, &mut b2);
            distance.eval_pair(&t, &mut d2);
            for i in 0..2 {
                let ti: &[f64; NP] = t[i * NP..(i + 1) * NP].try_into().unwrap();
                let (mut b1, mut d1) = ([[0.0; NP]; 4], [[0.0; NP]; 1]);
                bending.eval(ti, &mut b1);
                distance.eval(ti, &mut d1);
                for j in 0..NP {
                    for c in 0..4 {
                        assert_eq!(b2[c][i * NP + j].to_bits(), b1[c][j].to_bits(), "bending {c}, lane {j}");
                    }
                    assert_eq!(d2[0][i * NP + j].to_bits(), d1[0][j].to_bits(), "distance, lane {j}");
                }
            }
        }
    }
}
