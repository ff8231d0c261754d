//! The core's one vector type and its few operations, and the one Horner evaluator.
//!
//! A point or vector is a plain `[f64; 3]` ([`V3`]): the batch loops keep arrays of them per
//! lane, the scene stores them in its leaves, and the binding hands rows of numpy arrays over
//! as they are. nalgebra's `Vector3<f64>` measured the same on the clearance kernel (Horner
//! points and point–segment distances: equal times within noise, bitwise equal results), so
//! the plain array wins by needing no conversions; the robot modules keep nalgebra for their
//! matrices (rotations, Jacobians). See docs/core.md.
//!
//! Every operation is written out in a fixed order (no reassociation, no fused multiply-add),
//! so results are bitwise the same on every instruction set and vector width.

/// A point or vector in 3-D (a 2-D polygon has z = 0 throughout).
pub type V3 = [f64; 3];

/// a − b.
#[inline(always)]
pub fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a + s d.
#[inline(always)]
pub fn add_scaled(a: &V3, s: f64, d: &V3) -> V3 {
    [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]]
}

/// a · b.
#[inline(always)]
pub fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
#[inline(always)]
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// ||a|| = √(a·a): for the curve's own quantities, whose squares stay inside float64's range
/// (coordinates ≤ [`crate::error::MAX_COORDINATE`]).
#[inline(always)]
pub fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}

/// ||a − b||.
#[inline(always)]
pub fn dist(a: &V3, b: &V3) -> f64 {
    norm(&sub(a, b))
}

/// ||a||, without overflow or underflow (a scaled hypot): plain √(a·a) while the squares
/// stay well inside float64's range, else scaled by the largest component first. The
/// certified distances use it, so that a tiny gap is never rounded to 0 nor a huge one to inf.
#[inline(always)]
pub fn norm_robust(a: &V3) -> f64 {
    let s = dot(a, a);
    if s > 1e-290 && s < 1e290 {
        return s.sqrt();
    }
    let m = a[0].abs().max(a[1].abs()).max(a[2].abs());
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    let b = [a[0] / m, a[1] / m, a[2] / m];
    m * dot(&b, &b).sqrt()
}

/// The Euclidean distance between the boxes [lo1, hi1] and [lo2, hi2] (0 if they overlap).
#[inline(always)]
pub fn box_distance(lo1: &V3, hi1: &V3, lo2: &V3, hi2: &V3) -> f64 {
    let mut g = [0.0; 3];
    for j in 0..3 {
        g[j] = (lo2[j] - hi1[j]).max(lo1[j] - hi2[j]).max(0.0);
    }
    norm_robust(&g)
}

/// Σ_k c_k t^k by Horner's rule, for a vector polynomial given by its power coefficients
/// c_0..c_{N−1} (N ≥ 1): ((c_{N−1} t + c_{N−2}) t + …) t + c_0, componentwise.
///
/// The one evaluator of the core: a curve's point (N = 5), its derivatives from their own
/// coefficient rows ([`derivative_rows`]), the clearance's curve points and the quadrature's
/// integrands all call it, so they agree bit for bit.
#[inline(always)]
pub fn horner<const N: usize>(c: &[V3; N], t: f64) -> V3 {
    let mut p = c[N - 1];
    for k in (0..N - 1).rev() {
        for j in 0..3 {
            p[j] = p[j] * t + c[k][j];
        }
    }
    p
}

/// The power coefficients of r', r'' and r''' of r = Σ_k c_k t^k (degree 4):
/// r' = Σ e_k t^k (k < 4), r'' = Σ f_k t^k (k < 3), r''' = Σ g_k t^k (k < 2).
#[inline(always)]
pub fn derivative_rows(c: &[V3; 5]) -> ([V3; 4], [V3; 3], [V3; 2]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horner_is_the_written_out_polynomial() {
        let c = [[1.0, -2.0, 0.5], [0.25, 3.0, -1.0], [2.0, 0.0, 1.5], [-0.75, 1.0, 4.0], [0.5, -0.5, 2.0]];
        for t in [0.0, 0.3, 0.5, 0.9, 1.0] {
            let p = horner(&c, t);
            for j in 0..3 {
                let want = (((c[4][j] * t + c[3][j]) * t + c[2][j]) * t + c[1][j]) * t + c[0][j];
                assert_eq!(p[j].to_bits(), want.to_bits());
            }
            // r' from its own rows equals the written-out derivative, bit for bit.
            let (e, f, g) = derivative_rows(&c);
            let (d1, d2, d3) = (horner(&e, t), horner(&f, t), horner(&g, t));
            for j in 0..3 {
                let (c1, c2, c3, c4) = (c[1][j], c[2][j], c[3][j], c[4][j]);
                assert_eq!(d1[j].to_bits(), (((4.0 * c4 * t + 3.0 * c3) * t + 2.0 * c2) * t + c1).to_bits());
                assert_eq!(d2[j].to_bits(), ((12.0 * c4 * t + 6.0 * c3) * t + 2.0 * c2).to_bits());
                assert_eq!(d3[j].to_bits(), (24.0 * c4 * t + 6.0 * c3).to_bits());
            }
        }
        assert_eq!(horner(&[[1.0, 2.0, 3.0]], 7.0), [1.0, 2.0, 3.0]);
    }

    #[test]
    fn robust_norm_neither_overflows_nor_underflows() {
        assert!((norm_robust(&[3e200, 4e200, 0.0]) / 5e200 - 1.0).abs() < 1e-15);
        assert!((norm_robust(&[3e-200, 4e-200, 0.0]) / 5e-200 - 1.0).abs() < 1e-15);
        assert_eq!(norm_robust(&[0.0; 3]), 0.0);
        assert_eq!(norm(&[3.0, 4.0, 0.0]), 5.0);
        assert_eq!(box_distance(&[0.0; 3], &[1.0; 3], &[4.0, 5.0, 0.5], &[6.0; 3]), 5.0);
    }
}
