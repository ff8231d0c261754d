//! The metrics' polynomials at a rule's mirror nodes c ± h·x, from one Taylor shift per rule.
//!
//! Horner's scheme at each of a rule's 31 nodes costs one multiply and one add per degree,
//! component and node. Shifted to the rule's centre c and scaled by its half-width h, a
//! polynomial is p(c + h·x) = E(x²) + x·O(x²), and the even and odd parts E, O give both mirror
//! nodes of a lane pair ([`crate::curve::quadrature::XP`]) from one evaluation each: about half
//! of Horner's work, every step one fused multiply-add. `f64::mul_add` is exactly rounded on
//! every target (one instruction where the CPU has FMA, libm's correctly rounded `fma`
//! otherwise), so the bits do not depend on the SIMD width or the instruction set.

use crate::geom::V3;

/// The Taylor coefficients of p(t) = Σ_k a_k t^k at t = c: p(c + u) = Σ_k q_k u^k
/// (repeated synthetic division, N(N−1)/2 fused steps per component).
#[inline(always)]
pub(crate) fn taylor<const N: usize>(a: &[V3; N], c: f64) -> [V3; N] {
    let mut q = *a;
    for i in 0..N - 1 {
        for j in (i..N - 1).rev() {
            let next = q[j + 1];
            for (v, n) in q[j].iter_mut().zip(next) {
                *v = n.mul_add(c, *v);
            }
        }
    }
    q
}

/// The Taylor coefficients at t = c of the curve whose power form is `at0` in t and `at1` in
/// s = 1 − t, taken from the form expanded at the nearer end: where an end speed is small,
/// r′ near that end is a small difference of large terms in the far end's form, and the near
/// end's form gives it to a few ulps of itself instead (as `Curve` does for its points).
/// 1 − c is exact for c ≥ 1/2.
#[inline(always)]
pub(crate) fn taylor_nearer<const N: usize>(at0: &[V3; N], at1: &[V3; N], c: f64) -> [V3; N] {
    // Selected, not branched on: a pair of rules often has one centre on each side of 1/2.
    let upper = c > 0.5;
    let (form, at) = if upper { (at1, 1.0 - c) } else { (at0, c) };
    let mut q = taylor(form, at);
    // r(c + u) = R(1 − c − u): the odd coefficients change sign (× ±1 is exact).
    let sign = if upper { -1.0 } else { 1.0 };
    for qk in q.iter_mut().skip(1).step_by(2) {
        for v in qk.iter_mut() {
            *v *= sign;
        }
    }
    q
}

/// q_k·h^k: the coefficients of p(c + h·x) in x from the Taylor coefficients q at c.
#[inline(always)]
pub(crate) fn scaled<const N: usize>(mut q: [V3; N], h: f64) -> [V3; N] {
    let mut hk = h;
    for qj in q.iter_mut().skip(1) {
        for v in qj.iter_mut() {
            *v *= hk;
        }
        hk *= h;
    }
    q
}

/// (p(c + h·x), p(c − h·x)) from the scaled coefficients `q` of p(c + h·x) ([`scaled`]), with
/// x2 = x²: the even and odd parts by Horner's scheme in x², then E ± x·O.
#[inline(always)]
pub(crate) fn mirror<const N: usize>(q: &[V3; N], x: f64, x2: f64) -> (V3, V3) {
    let (mut plus, mut minus) = ([0.0; 3], [0.0; 3]);
    // The highest even and odd indices (N ≥ 1; an empty odd part is 0).
    let top_even = (N - 1) & !1;
    for k in 0..3 {
        let mut even = q[top_even][k];
        let mut j = top_even;
        while j >= 2 {
            j -= 2;
            even = even.mul_add(x2, q[j][k]);
        }
        if N >= 2 {
            let top_odd = (N - 2) | 1;
            let mut odd = q[top_odd][k];
            let mut j = top_odd;
            while j >= 3 {
                j -= 2;
                odd = odd.mul_add(x2, q[j][k]);
            }
            plus[k] = odd.mul_add(x, even);
            minus[k] = odd.mul_add(-x, even);
        } else {
            plus[k] = even;
            minus[k] = even;
        }
    }
    (plus, minus)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::horner;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    fn close(a: &V3, b: &V3, scale: f64) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() <= 1e-14 * scale)
    }

    #[test]
    fn mirror_nodes_from_the_shift_are_horner_to_rounding() {
        // Against Horner's scheme at the two points c ± h·x, for degrees 0 to 4 and intervals
        // across [0, 1]; the tolerance is rounding on the scale Σ|a_k| of the values.
        let mut rng = StdRng::seed_from_u64(11);
        for _ in 0..200 {
            let a: [V3; 5] = std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-50.0..50.0)));
            let scale: f64 = a.iter().flatten().map(|v| v.abs()).sum();
            let (lo, hi) = (rng.random_range(0.0..1.0f64), rng.random_range(0.0..1.0f64));
            let (a0, b0) = (lo.min(hi), lo.max(hi));
            let (c, h) = (0.5 * (a0 + b0), 0.5 * (b0 - a0));
            let x: f64 = rng.random_range(0.0..1.0);
            let (t_plus, t_minus) = (c + h * x, c - h * x);
            macro_rules! check {
                ($n:literal) => {{
                    let p: [V3; $n] = a[..$n].try_into().unwrap();
                    let (plus, minus) = mirror(&scaled(taylor(&p, c), h), x, x * x);
                    assert!(close(&plus, &horner(&p, t_plus), scale), "degree {}: {plus:?}", $n - 1);
                    assert!(close(&minus, &horner(&p, t_minus), scale), "degree {}: {minus:?}", $n - 1);
                }};
            }
            check!(1);
            check!(2);
            check!(3);
            check!(4);
            check!(5);
        }
    }

    #[test]
    fn the_centre_pair_is_the_value_at_the_centre() {
        let a = [[1.0, -2.0, 0.5], [0.25, 3.0, -1.0], [2.0, 0.0, 1.5], [-0.75, 1.0, 4.0], [0.5, -0.5, 2.0]];
        let (plus, minus) = mirror(&scaled(taylor(&a, 0.5), 0.25), 0.0, 0.0);
        assert_eq!(plus, minus);
        assert!(close(&plus, &horner(&a, 0.5), 10.0));
    }
}
