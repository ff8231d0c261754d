//! The clearance's box filter: is a leaf's box at least `thr` from a piece's box?
//!
//! It is the hot loop of a margin check on a few dozen obstacles (about 50 box tests per
//! sample against 0.3 segment distances), so it avoids the square root and NaN handling while
//! giving, bit for bit, the verdicts and the smallest far distance of
//! [`crate::geom::box_distance`] (see [`BoxFilter`]).

use crate::geom::{box_distance, norm_robust, V3};

/// Boxes tested at once by the hierarchy's nodes: 8 doubles fill an AVX-512 register.
pub(crate) const LANES: usize = 8;

/// max(a, b) for finite a, b. Unlike `f64::max` it needs no NaN handling (one `maxsd`); it
/// can differ from `f64::max` only in the sign of a zero result, which the filter squares
/// away (and `norm_robust` takes absolute values).
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The per-axis gap between the boxes [lo1, hi1] and [lo2, hi2] (0 where they overlap), as
/// [`box_distance`] computes it (up to the sign of a zero).
#[inline(always)]
fn gap(lo1: f64, hi1: f64, lo2: f64, hi2: f64) -> f64 {
    fmax(fmax(lo2 - hi1, lo1 - hi2), 0.0)
}

/// The box filter `box_distance(lo1, hi1, lo2, hi2) >= thr`, without its square root in all
/// but the closest calls, and the same verdict bit for bit.
///
/// The distance is √s of the squared gap s (when s is inside [`norm_robust`]'s plain range).
/// √ is correctly rounded, hence monotone: s ≥ thr²(1 + 1e-14) implies √s ≥ thr, and
/// s ≤ thr²(1 − 1e-14) implies √s < thr; only in between (or out of range) is √s taken.
/// The far leaves' smallest s is kept, and √ of it is their smallest distance (monotone again).
pub(crate) struct BoxFilter {
    thr: f64,
    above: f64,
    below: f64,
    /// The smallest squared gap of the far leaves decided without a root.
    far2: f64,
    /// The smallest distance of the far leaves whose root was taken.
    far: f64,
}

impl BoxFilter {
    #[inline(always)]
    pub(crate) fn new(thr: f64) -> Self {
        let t2 = thr * thr;
        // thr ≤ 0: every distance passes; thr² out of range or not finite: always take the root.
        let plain = thr > 0.0 && t2 > 1e-280 && t2 < 1e280;
        let (above, below) =
            if plain { (t2 * (1.0 + 1e-14), t2 * (1.0 - 1e-14)) } else { (f64::INFINITY, -1.0) };
        BoxFilter { thr, above, below, far2: f64::INFINITY, far: f64::INFINITY }
    }

    /// The smallest distance of the far leaves (+inf if none).
    #[inline(always)]
    pub(crate) fn nearest_far(&self) -> f64 {
        self.far.min(self.far2.sqrt())
    }

    /// True when the boxes are at least `thr` apart (the leaf is far). All coordinates finite.
    #[inline(always)]
    pub(crate) fn far(&mut self, lo1: &V3, hi1: &V3, lo2: &V3, hi2: &V3) -> bool {
        if self.thr <= 0.0 {
            // Every distance is ≥ 0 ≥ thr.
            let d = box_distance(lo1, hi1, lo2, hi2);
            self.far = self.far.min(d);
            return true;
        }
        let g = [
            gap(lo1[0], hi1[0], lo2[0], hi2[0]),
            gap(lo1[1], hi1[1], lo2[1], hi2[1]),
            gap(lo1[2], hi1[2], lo2[2], hi2[2]),
        ];
        let s = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        let in_range = s > 1e-290 && s < 1e290;
        if in_range && s >= self.above {
            // Plain compare: s and far2 are never NaN.
            if s < self.far2 {
                self.far2 = s;
            }
            return true;
        }
        if in_range && s <= self.below {
            return false;
        }
        let d = norm_robust(&g);
        if d >= self.thr {
            self.far = self.far.min(d);
            return true;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The filter gives the verdicts and nearest far distance of one box_distance per box,
    /// including boxes at exactly the threshold, overlapping and touching ones.
    #[test]
    fn filter_matches_box_distance() {
        let mut seed = 5u64;
        let boxes: Vec<(V3, V3)> = (0..40)
            .map(|_| {
                let lo = [4.0 * lcg(&mut seed), 4.0 * lcg(&mut seed), 4.0 * lcg(&mut seed)];
                let w = lcg(&mut seed);
                (lo, [lo[0] + w, lo[1], lo[2] + 0.5 * w])
            })
            .collect();
        let (lo, hi) = ([1.0, 1.0, 1.0], [2.0, 1.5, 2.5]);
        let mut thrs = vec![-1.0, 0.0, 0.3, 1.0, 1e-200, 1e200];
        // Thresholds equal to a box's own distance: the undecided band.
        thrs.extend(boxes.iter().take(3).map(|(l, h)| box_distance(&lo, &hi, l, h)));
        for thr in thrs {
            let mut f = BoxFilter::new(thr);
            let (mut far, mut nfar) = (f64::INFINITY, 0);
            for (l, h) in &boxes {
                let d = box_distance(&lo, &hi, l, h);
                assert_eq!(f.far(&lo, &hi, l, h), d >= thr, "thr {thr} d {d}");
                if d >= thr {
                    far = far.min(d);
                    nfar += 1;
                }
            }
            assert!(nfar > 0 || thr > 1.0);
            assert_eq!(f.nearest_far().to_bits(), far.to_bits(), "thr {thr}");
        }
    }
}
