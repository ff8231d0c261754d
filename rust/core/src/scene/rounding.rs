//! Directed rounding from round-to-nearest: the results are the float on the safe side of
//! the exact value, and equal to the nearest float whenever that is exact (so exact inputs
//! keep their bits). Used for the certificate's lower bounds and thresholds, and for the
//! obstacles' leaf boxes, which must contain their obstacle exactly.

/// TwoSum (Knuth): (s, e) with s = fl(a + b) and s + e = a + b exactly (e = 0 when the sum
/// is exact, NaN when a or b is infinite: the callers then keep s).
#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// The largest float64 ≤ a − b exactly: a lower bound less ρ is still a lower bound (the
/// nearest float can be half an ulp above it).
#[inline]
pub(crate) fn sub_down(a: f64, b: f64) -> f64 {
    let (d, e) = two_sum(a, -b);
    if e < 0.0 {
        d.next_down()
    } else {
        d
    }
}

/// The least float64 ≥ a + b exactly.
#[inline]
pub(crate) fn add_up(a: f64, b: f64) -> f64 {
    let (s, e) = two_sum(a, b);
    if e > 0.0 {
        s.next_up()
    } else {
        s
    }
}

/// A float64 ≥ a · b exactly (a, b ≥ 0): the product itself when exact (its error, from a
/// fused multiply-add, is 0), else the float above it.
#[inline]
pub(crate) fn mul_up(a: f64, b: f64) -> f64 {
    let p = a * b;
    if a.mul_add(b, -p) > 0.0 {
        p.next_up()
    } else {
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_difference_rounds_down_and_a_sum_or_product_up() {
        // From fractions.Fraction: the exact result, then the float on the safe side.
        for (a, b, want) in [
            (0.3, 0.1, 0.3 - 0.1),
            (1.0, 1e-300, 1.0f64.next_down()),
            (0.75, 0.25, 0.5),
            (f64::INFINITY, 0.5, f64::INFINITY),
        ] {
            assert_eq!(sub_down(a, b).to_bits(), want.to_bits(), "{a} {b}");
        }
        for (a, b, want) in [(1.0, 1e-300, 1.0f64.next_up()), (0.5, 0.25, 0.75), (1e12, -1.0, 1e12 - 1.0)] {
            assert_eq!(add_up(a, b).to_bits(), want.to_bits(), "{a} {b}");
        }
        // From Fraction too: 0.7 · 3 and 1.1 · 1.1 round below the exact product (up one
        // float), 0.2 · 3 above it (kept), 0.5 · 6 is exact.
        let up = |x: f64| x.next_up();
        for (a, b, want) in
            [(0.7, 3.0, up(0.7 * 3.0)), (1.1, 1.1, up(1.1 * 1.1)), (0.2, 3.0, 0.2 * 3.0), (0.5, 6.0, 3.0)]
        {
            assert_eq!(mul_up(a, b).to_bits(), want.to_bits(), "{a} {b}");
        }
    }
}
