//! The integrands of the metrics, evaluated on the [`NP`] lanes of one quadrature rule.
//!
//! Two groups, each integrated on its own adaptive partition by [`super::engine::metrics_of`]:
//! [`Distance`] (Σ‖r − P_i‖) and [`Bending`] (speed, κ², κ, |τ|).

use super::taylor::{mirror, scaled, taylor_nearer};
use crate::curve::polygon::Coefficients;
use crate::curve::quadrature::{Integrand, HALF, NP, NP2, X2P, XP};
use crate::geom::{derivative_rows, horner, V3};

/// Σ||r - P_i||: smooth and square-root heavy (4 per node), so it is integrated on its own
/// partition, which needs fewer intervals than the curvature terms.
pub(crate) struct Distance<'a> {
    pub(crate) coef: &'a Coefficients,
    /// The same curve's power form in s = 1 − t (the reversed polygon's).
    pub(crate) coef_end: &'a Coefficients,
    pub(crate) points: &'a [[f64; 3]; 4],
}

impl Distance<'_> {
    /// Σ||r − P_i|| from r (sums of squares fused).
    #[inline(always)]
    fn at(&self, r: V3) -> f64 {
        let mut dsum = 0.0;
        for p in self.points {
            let (ex, ey, ez) = (r[0] - p[0], r[1] - p[1], r[2] - p[2]);
            dsum += ez.mul_add(ez, ey.mul_add(ey, ex * ex)).sqrt();
        }
        dsum
    }

    /// The integrand at the lanes of R rules ((centre, half-width) each; L = R·NP lanes): r
    /// from its Taylor shift to each rule's centre, both mirror nodes of a lane pair at once.
    /// One branch-free loop per rule, no scratch arrays, vectorised whole.
    #[inline(always)]
    fn rules<const R: usize, const L: usize>(&self, rules: [(f64, f64); R], out: &mut [f64; L]) {
        for (i, (c, h)) in rules.into_iter().enumerate() {
            let q = scaled(taylor_nearer(self.coef, self.coef_end, c), h);
            for m in 0..HALF {
                let (plus, minus) = mirror(&q, XP[m], X2P[m]);
                out[i * NP + m] = self.at(plus);
                out[i * NP + HALF + m] = self.at(minus);
            }
        }
    }
}

impl Integrand<1> for Distance<'_> {
    const NONNEGATIVE: bool = true;

    /// At any points, by Horner's scheme (the quadrature uses [`Integrand::eval_rule`]).
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 1]) {
        for j in 0..NP {
            out[0][j] = self.at(horner(self.coef, t[j]));
        }
    }

    #[inline(always)]
    fn eval_rule(&mut self, c: f64, h: f64, out: &mut [[f64; NP]; 1]) {
        self.rules::<1, NP>([(c, h)], &mut out[0]);
    }

    #[inline(always)]
    fn eval_rule_pair(&mut self, rules: [(f64, f64); 2], out: &mut [[f64; NP2]; 1]) {
        self.rules::<2, NP2>(rules, &mut out[0]);
    }
}

/// Speed, κ², κ and |τ|: the terms that peak or turn sharp where the speed is small, refined
/// together (the length rides on the intervals κ² needs, as it always did).
///
/// The derivatives are evaluated scaled by an exact power of two 1/σ (σ ≈ max |r' coefficient|),
/// so that the one division per node, 1 / (|r' × r''|² |r'|³), can neither overflow nor
/// underflow for any polygon scale; [`Bending::unscale`] undoes it exactly.
pub(crate) struct Bending {
    /// r in t and in s = 1 − t, scaled by 1/σ (for the rules' Taylor shifts).
    at0: Coefficients,
    at1: Coefficients,
    /// r', r'' and r''' in t, scaled by 1/σ (for [`Integrand::eval`] at any points).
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
    pub(crate) fn new(coef: &Coefficients, coef_end: &Coefficients) -> Self {
        let (mut e, mut f, mut g) = derivative_rows(coef);
        let (mut at0, mut at1) = (*coef, *coef_end);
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
            for v in at0.iter_mut().chain(at1.iter_mut()) {
                v[k] *= inv;
            }
        }
        Bending { at0, at1, e, f, g, sigma }
    }

    /// The factors taking (speed, κ², κ, |τ|) of the scaled derivatives to the true ones:
    /// speed scales as σ, κ and τ as 1/σ.
    #[inline(always)]
    pub(crate) fn unscale(&self) -> [f64; 4] {
        let inv = 1.0 / self.sigma;
        [self.sigma, inv * inv, inv, inv]
    }

    /// (speed, κ², κ, |τ|) from the scaled r', r'' and r''' at one node.
    #[inline(always)]
    fn at(a: V3, b: V3, d: V3) -> [f64; 4] {
        let s2 = a[2].mul_add(a[2], a[1].mul_add(a[1], a[0] * a[0]));
        let (cx, cy, cz) = (
            a[1].mul_add(b[2], -(a[2] * b[1])),
            a[2].mul_add(b[0], -(a[0] * b[2])),
            a[0].mul_add(b[1], -(a[1] * b[0])),
        );
        let n2 = cz.mul_add(cz, cy.mul_add(cy, cx * cx));
        let s = s2.sqrt();
        // One division for both: κ = |c| / s³ = |c| · |c|² · q and τ = g / |c|² = g · s³ · q
        // with q = 1 / (|c|² s³). q is finite whenever the speed and r' × r'' are nonzero
        // (the scaling keeps |c|² s³ in range); κ = 0 where either vanishes, as before.
        let s3 = s2 * s;
        let den = n2 * s3;
        let q = 1.0 / den;
        let k = if den > 0.0 { n2.sqrt() * (n2 * q) } else { 0.0 };
        // τ is undefined where r' × r'' is rounding noise compared with |r'||r''|: 0 there.
        let floor = 1e-28 * s2 * b[2].mul_add(b[2], b[1].mul_add(b[1], b[0] * b[0]));
        let gt = cz.mul_add(d[2], cy.mul_add(d[1], cx * d[0]));
        let tau = if n2 > floor && den > 0.0 { gt * (s3 * q) } else { 0.0 };
        [s, k * k, k, tau.abs()]
    }

    /// The integrand at the lanes of R rules ((centre, half-width) each; L = R·NP lanes).
    ///
    /// Per rule, r is shifted to the centre once (its Taylor coefficients q_k at c, from the
    /// power form at the nearer end), r', r'' and r''' are taken as the derivatives of that form
    /// (k·q_k), all scaled to x = (t − c)/h; then both mirror nodes of every lane pair come from
    /// one even/odd evaluation. One loop per rule, vectorised whole.
    #[inline(always)]
    fn rules<const R: usize, const L: usize>(&self, rules: [(f64, f64); R], out: &mut [[f64; L]; 4]) {
        for (i, (c, h)) in rules.into_iter().enumerate() {
            let p = taylor_nearer(&self.at0, &self.at1, c);
            // The Taylor coefficients of r' at c.
            let q: [V3; 4] = std::array::from_fn(|k| std::array::from_fn(|j| (k + 1) as f64 * p[k + 1][j]));
            let (h2, h3) = (h * h, h * h * h);
            let mut d1 = [[0.0; 3]; 4];
            let mut d2 = [[0.0; 3]; 3];
            let mut d3 = [[0.0; 3]; 2];
            for k in 0..3 {
                d1[0][k] = q[0][k];
                d1[1][k] = q[1][k] * h;
                d1[2][k] = q[2][k] * h2;
                d1[3][k] = q[3][k] * h3;
                d2[0][k] = q[1][k];
                d2[1][k] = 2.0 * (q[2][k] * h);
                d2[2][k] = 3.0 * (q[3][k] * h2);
                d3[0][k] = 2.0 * q[2][k];
                d3[1][k] = 6.0 * (q[3][k] * h);
            }
            for m in 0..HALF {
                let (x, x2) = (XP[m], X2P[m]);
                let (a_plus, a_minus) = mirror(&d1, x, x2);
                let (b_plus, b_minus) = mirror(&d2, x, x2);
                let (d_plus, d_minus) = mirror(&d3, x, x2);
                let plus = Self::at(a_plus, b_plus, d_plus);
                let minus = Self::at(a_minus, b_minus, d_minus);
                for c in 0..4 {
                    out[c][i * NP + m] = plus[c];
                    out[c][i * NP + HALF + m] = minus[c];
                }
            }
        }
    }
}

impl Integrand<4> for Bending {
    const NONNEGATIVE: bool = true;

    /// At any points, by Horner's scheme (the quadrature uses [`Integrand::eval_rule`]).
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 4]) {
        for j in 0..NP {
            let v = Self::at(horner(&self.e, t[j]), horner(&self.f, t[j]), horner(&self.g, t[j]));
            for c in 0..4 {
                out[c][j] = v[c];
            }
        }
    }

    #[inline(always)]
    fn eval_rule(&mut self, c: f64, h: f64, out: &mut [[f64; NP]; 4]) {
        self.rules::<1, NP>([(c, h)], out);
    }

    #[inline(always)]
    fn eval_rule_pair(&mut self, rules: [(f64, f64); 2], out: &mut [[f64; NP2]; 4]) {
        self.rules::<2, NP2>(rules, out);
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

    /// Two random rules' (centre, half-width) in [0, 1]: the whole, pieces at either end, or
    /// inside.
    fn intervals(rng: &mut StdRng) -> [(f64, f64); 2] {
        std::array::from_fn(|_| {
            let (x, y) = (rng.random_range(0.0..1.0f64), rng.random_range(0.0..1.0f64));
            let (a, b) = match rng.random_range(0..4) {
                0 => (0.0, 1.0),
                1 => (0.0, x),
                2 => (x, 1.0),
                _ => (x.min(y), x.max(y)),
            };
            (0.5 * (a + b), 0.5 * (b - a))
        })
    }

    /// A random polygon and shape: the power forms in t and in s = 1 − t.
    fn random_curve(rng: &mut StdRng) -> (Polygon, Coefficients, Coefficients) {
        let flat: Vec<f64> = (0..12).map(|_| rng.random_range(-10.0..10.0)).collect();
        let polygon = Polygon::new(&flat, 3).unwrap();
        let l = [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..3.0)];
        let coef = polygon.coefficients(&l);
        let coef_end = polygon.reversed().coefficients(&[-l[2], -l[1], -l[0]]);
        (polygon, coef, coef_end)
    }

    #[test]
    fn paired_rules_are_bitwise_the_single_rules() {
        // Integrand::eval_rule_pair must compute every lane exactly as eval_rule does (the
        // quadrature pairs rules on that promise).
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..50 {
            let (polygon, coef, coef_end) = random_curve(&mut rng);
            let rules = intervals(&mut rng);
            let mut bending = Bending::new(&coef, &coef_end);
            let mut distance = Distance { coef: &coef, coef_end: &coef_end, points: polygon.points() };
            let (mut b2, mut d2) = ([[0.0; NP2]; 4], [[0.0; NP2]; 1]);
            bending.eval_rule_pair(rules, &mut b2);
            distance.eval_rule_pair(rules, &mut d2);
            for (i, (c, h)) in rules.into_iter().enumerate() {
                let (mut b1, mut d1) = ([[0.0; NP]; 4], [[0.0; NP]; 1]);
                bending.eval_rule(c, h, &mut b1);
                distance.eval_rule(c, h, &mut d1);
                for j in 0..NP {
                    for k in 0..4 {
                        assert_eq!(b2[k][i * NP + j].to_bits(), b1[k][j].to_bits(), "bending {k}, lane {j}");
                    }
                    assert_eq!(d2[0][i * NP + j].to_bits(), d1[0][j].to_bits(), "distance, lane {j}");
                }
            }
        }
    }

    #[test]
    fn rule_lanes_from_the_taylor_shift_are_the_pointwise_integrands() {
        // eval_rule (shifted, even/odd, fused) against eval (Horner at the rounded points
        // c + h·x): the same values to rounding. Tolerances: 1e-13 of the rule's largest value
        // for the speed and Σ||r − P_i|| (a few ulps of the polynomials' scale); 1e-9 for κ², κ
        // and |τ|, whose divisions by |r'|³ and |r' × r''|² amplify rounding where those are small
        // (still ≥ 100× below the 1e-8 / 1e-6 the batches request).
        let mut rng = StdRng::seed_from_u64(4);
        for _ in 0..200 {
            let (polygon, coef, coef_end) = random_curve(&mut rng);
            let [(c, h), _] = intervals(&mut rng);
            let mut t = [0.0; NP];
            crate::curve::quadrature::lanes(c, h, &mut t);
            let mut bending = Bending::new(&coef, &coef_end);
            let mut distance = Distance { coef: &coef, coef_end: &coef_end, points: polygon.points() };
            let (mut br, mut bp, mut dr, mut dp) =
                ([[0.0; NP]; 4], [[0.0; NP]; 4], [[0.0; NP]; 1], [[0.0; NP]; 1]);
            bending.eval_rule(c, h, &mut br);
            bending.eval(&t, &mut bp);
            distance.eval_rule(c, h, &mut dr);
            distance.eval(&t, &mut dp);
            let check = |got: &[f64; NP], want: &[f64; NP], tol: f64, what: &str| {
                let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for j in 0..NP {
                    assert!(
                        (got[j] - want[j]).abs() <= tol * scale,
                        "{what}, lane {j}: {} vs {}",
                        got[j],
                        want[j]
                    );
                }
            };
            check(&br[0], &bp[0], 1e-13, "speed");
            check(&br[1], &bp[1], 1e-9, "κ²");
            check(&br[2], &bp[2], 1e-9, "κ");
            check(&br[3], &bp[3], 1e-9, "|τ|");
            check(&dr[0], &dp[0], 1e-13, "distance");
        }
    }
}
