//! Exact (closed-form) distances between a segment and the primitives of the scene.
//!
//! The clearance lower bounds need segment distances that never come out too large: GJK
//! (parry's generic convex query) stops at a relative gap of ~1e-9, more than the clearance
//! tolerance, so boxes, capsules and triangles are measured here in closed form (Ericson,
//! Real-Time Collision Detection, §5.1), exact up to rounding. Each function returns the
//! distance and the parameter u ∈ [0, 1] of the nearest segment point.

use crate::geom::{add_scaled, cross, dot, norm_robust, sub, V3};

/// (distance from p to segment a–b, parameter u ∈ [0, 1] of the nearest segment point).
#[inline(always)]
pub(crate) fn point_segment(p: &V3, a: &V3, b: &V3) -> (f64, f64) {
    let ab = sub(b, a);
    let l2 = dot(&ab, &ab);
    let u = if l2 > 0.0 { (dot(&sub(p, a), &ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (norm_robust(&sub(p, &add_scaled(a, u, &ab))), u)
}

/// (distance between segments p1–q1 and p2–q2, parameter s on the first).
pub(crate) fn segment_segment(p1: &V3, q1: &V3, p2: &V3, q2: &V3) -> (f64, f64) {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let r = sub(p1, p2);
    let (a, e, f) = (dot(&d1, &d1), dot(&d2, &d2), dot(&d2, &r));
    let (s, t);
    if a == 0.0 && e == 0.0 {
        (s, t) = (0.0, 0.0);
    } else if a == 0.0 {
        (s, t) = (0.0, (f / e).clamp(0.0, 1.0));
    } else {
        let c = dot(&d1, &r);
        if e == 0.0 {
            (s, t) = ((-c / a).clamp(0.0, 1.0), 0.0);
        } else {
            let b = dot(&d1, &d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 0.0 { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t) = (s0, t0);
        }
    }
    let c1 = add_scaled(p1, s, &d1);
    let c2 = add_scaled(p2, t, &d2);
    (norm_robust(&sub(&c1, &c2)), s)
}

/// The point of triangle abc nearest to p (Ericson's Voronoi-region walk).
pub(crate) fn closest_on_triangle(p: &V3, a: &V3, b: &V3, c: &V3) -> V3 {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let (d1, d2) = (dot(&ab, &ap), dot(&ac, &ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(&ab, &bp), dot(&ac, &bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add_scaled(a, d1 / (d1 - d3), &ab);
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(&ab, &cp), dot(&ac, &cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add_scaled(a, d2 / (d2 - d6), &ac);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return add_scaled(b, w, &sub(c, b));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    add_scaled(&add_scaled(a, v, &ab), w, &ac)
}

/// (distance between segment p–q and triangle abc, parameter u on the segment).
pub(crate) fn segment_triangle(p: &V3, q: &V3, a: &V3, b: &V3, c: &V3) -> (f64, f64) {
    let n = cross(&sub(b, a), &sub(c, a));
    let (dp, dq) = (dot(&n, &sub(p, a)), dot(&n, &sub(q, a)));
    if dp * dq <= 0.0 && dp != dq {
        let u = dp / (dp - dq);
        let x = add_scaled(p, u, &sub(q, p));
        let inside = dot(&cross(&sub(b, a), &sub(&x, a)), &n) >= 0.0
            && dot(&cross(&sub(c, b), &sub(&x, b)), &n) >= 0.0
            && dot(&cross(&sub(a, c), &sub(&x, c)), &n) >= 0.0;
        if inside {
            return (0.0, u);
        }
    }
    let mut best = (norm_robust(&sub(p, &closest_on_triangle(p, a, b, c))), 0.0);
    let dq = norm_robust(&sub(q, &closest_on_triangle(q, a, b, c)));
    if dq < best.0 {
        best = (dq, 1.0);
    }
    for (e0, e1) in [(a, b), (b, c), (c, a)] {
        let d = segment_segment(p, q, e0, e1);
        if d.0 < best.0 {
            best = d;
        }
    }
    best
}

/// (distance between segment p–q and the solid box |x_j| ≤ h_j, in the box's frame, u).
///
/// Along the segment the squared distance is a piecewise quadratic in u whose pieces end
/// where a coordinate crosses ±h_j; each piece is minimised in closed form.
pub(crate) fn segment_box(p: &V3, q: &V3, h: &V3) -> (f64, f64) {
    let d = sub(q, p);
    let mut cuts = [0.0f64; 8];
    let mut n = 0;
    cuts[n] = 0.0;
    n += 1;
    for j in 0..3 {
        if d[j] != 0.0 {
            for s in [-h[j], h[j]] {
                let u = (s - p[j]) / d[j];
                if u > 0.0 && u < 1.0 {
                    cuts[n] = u;
                    n += 1;
                }
            }
        }
    }
    cuts[n] = 1.0;
    n += 1;
    cuts[..n].sort_unstable_by(|a, b| a.total_cmp(b));
    let dist2 = |u: f64| -> f64 {
        let mut s = 0.0;
        for j in 0..3 {
            let x = p[j] + u * d[j];
            let g = (x.abs() - h[j]).max(0.0);
            s += g * g;
        }
        s
    };
    let mut best = (dist2(0.0), 0.0);
    let d1 = dist2(1.0);
    if d1 < best.0 {
        best = (d1, 1.0);
    }
    for w in cuts[..n].windows(2) {
        let (u0, u1) = (w[0], w[1]);
        if u1 <= u0 {
            continue;
        }
        let um = 0.5 * (u0 + u1);
        // On this piece each axis is below, inside or above its slab throughout.
        let (mut num, mut den) = (0.0, 0.0);
        for j in 0..3 {
            let x = p[j] + um * d[j];
            let s = if x > h[j] {
                h[j]
            } else if x < -h[j] {
                -h[j]
            } else {
                continue;
            };
            num -= (p[j] - s) * d[j];
            den += d[j] * d[j];
        }
        let u = if den > 0.0 { (num / den).clamp(u0, u1) } else { um };
        let v = dist2(u);
        if v < best.0 {
            best = (v, u);
        }
    }
    (best.0.sqrt(), best.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute<F: Fn(&V3) -> f64>(p: &V3, q: &V3, f: F) -> f64 {
        (0..=200_000)
            .map(|i| f(&add_scaled(p, i as f64 / 200_000.0, &sub(q, p))))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn box_and_triangle_match_sampling() {
        let h = [1.0, 0.5, 2.0];
        let boxd = |x: &V3| {
            let g: V3 =
                [(x[0].abs() - h[0]).max(0.0), (x[1].abs() - h[1]).max(0.0), (x[2].abs() - h[2]).max(0.0)];
            norm_robust(&g)
        };
        let (a, b, c) = ([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 1.0]);
        let trid = |x: &V3| norm_robust(&sub(x, &closest_on_triangle(x, &a, &b, &c)));
        let segs = [
            ([3.0, 2.0, -4.0], [-2.0, 1.5, 3.5]),
            ([1.5, -3.0, 0.3], [1.2, 3.0, 0.1]),
            ([-3.0, -1.0, 2.5], [3.0, 1.0, 2.7]),
            ([0.5, 0.5, 2.0], [0.5, 0.5, -2.0]),
        ];
        for (p, q) in segs {
            let (d, u) = segment_box(&p, &q, &h);
            assert!(d <= brute(&p, &q, boxd) + 1e-15 && brute(&p, &q, boxd) - d < 1e-9, "{d}");
            assert!((boxd(&add_scaled(&p, u, &sub(&q, &p))) - d).abs() < 1e-12);
            let (d, u) = segment_triangle(&p, &q, &a, &b, &c);
            assert!(d <= brute(&p, &q, trid) + 1e-15 && brute(&p, &q, trid) - d < 1e-9, "{d}");
            assert!((trid(&add_scaled(&p, u, &sub(&q, &p))) - d).abs() < 1e-12);
        }
    }
}
