//! Where |τ| has a kink: the sign changes of (r' × r'')·r''' on (0, 1).

use crate::curve::polygon::Coefficients;
use crate::geom::{cross, dot, V3};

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
