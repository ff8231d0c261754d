//! The clearance's box filters: is a leaf's box at least `thr` from a piece's box?
//!
//! They are the hot loop of a margin check on a few dozen obstacles (about 50 box tests per
//! sample against 0.3 segment distances), so they avoid the square root and NaN handling while
//! giving, bit for bit, the verdicts and the smallest far distance of
//! [`crate::geom::box_distance`] (see [`BoxFilter`]). Two forms run [`W`] lanes at a time
//! (plain per-lane loops of IEEE compares, min and max with no branch, which the compiler
//! vectorises for the instruction set the clearance's chunk is compiled for: the same bits on
//! every one): one piece box against a scene's leaves ([`BoxFilter::near_into`] over
//! [`LeafLanes`]), and a margin check's [`ROOTS`] root piece boxes against one leaf
//! ([`RootFilter`]). `wide`'s vectors did the same, but they are chosen when `wide` is
//! compiled (SSE2 for a portable build), so in the AVX2/AVX-512 chunk they stayed 128-bit
//! (valgrind on Example 1, AVX2 chunk: 2.86 K → 2.47 K instructions per sample).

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

/// min(a, b) for a, b never NaN (one `minsd`).
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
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
    /// One leaf at a time (the exact minimum's pieces); a margin check's hot paths take
    /// [`BoxFilter::near_into`] and [`RootFilter`], [`W`] lanes at a time without a branch on
    /// the verdicts (a mispredicted branch per leaf cost more than the test itself).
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
        let (far, near) = self.classify(s);
        if !(far | near) {
            return self.far_by_root(&g);
        }
        self.far2 = fmin(self.far2, if far { s } else { f64::INFINITY });
        far
    }

    /// (certainly far, certainly near) from the squared gap s; neither: take the root.
    ///
    /// Near also covers s ≤ 1e-290 (overlapping boxes, s = 0, are common), where √s is not
    /// the distance: then every |g_j| ≤ about 1e-145, so the distance is < thr (thr > 1e-140
    /// whenever `below` ≥ 0), the verdict √ would give.
    #[inline(always)]
    fn classify(&self, s: f64) -> (bool, bool) {
        ((s >= self.above) & (s < 1e290), s <= self.below)
    }

    /// The verdict from the distance itself (s in the undecided band or out of range).
    #[cold]
    #[inline(never)]
    fn far_by_root(&mut self, g: &V3) -> bool {
        let d = norm_robust(g);
        if d >= self.thr {
            self.far = self.far.min(d);
            return true;
        }
        false
    }
}

/// [`BoxFilter`] for [`ROOTS`] piece boxes at once against the same leaf: lane l gives, bit
/// for bit, the verdicts and the nearest far distance of a [`BoxFilter`] of piece l alone.
/// The lanes are the root pieces of a margin check, which share the threshold.
pub(crate) struct RootFilter {
    one: BoxFilter,
    lo: [[f64; ROOTS]; 3],
    hi: [[f64; ROOTS]; 3],
    far2: [f64; ROOTS],
    far: [f64; ROOTS],
}

/// The root pieces of a margin check (see `clearance::initial_pieces`).
pub(crate) const ROOTS: usize = 4;

impl RootFilter {
    /// Piece l's box is [(lo[j][l]), (hi[j][l])] (coordinate j), threshold `thr`.
    #[inline(always)]
    pub(crate) fn new(thr: f64, lo: &[[f64; ROOTS]; 3], hi: &[[f64; ROOTS]; 3]) -> Self {
        let one = BoxFilter::new(thr);
        RootFilter { one, lo: *lo, hi: *hi, far2: [f64::INFINITY; ROOTS], far: [f64::INFINITY; ROOTS] }
    }

    /// The smallest distance of piece l's far leaves (+inf if none).
    #[inline(always)]
    pub(crate) fn nearest_far(&self, l: usize) -> f64 {
        self.far[l].min(self.far2[l].sqrt())
    }

    /// Bit l set when the leaf box [lo2, hi2] is near piece l's box (not certainly ≥ thr).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // lanes l across the rows j
    pub(crate) fn near(&mut self, lo2: &V3, hi2: &V3) -> u32 {
        let mut g = [[0.0; ROOTS]; 3];
        for j in 0..3 {
            for l in 0..ROOTS {
                g[j][l] = gap(self.lo[j][l], self.hi[j][l], lo2[j], hi2[j]);
            }
        }
        let (s, decided, near) = self.one.classify_lanes(&g, &mut self.far2);
        if decided != (1 << ROOTS) - 1 {
            return self.near_slow(&s, &g, near);
        }
        near
    }

    /// The lanes the squares did not decide, as [`BoxFilter::far`] decides them (this also
    /// covers thr ≤ 0, where no square decides and every leaf is far at √s).
    #[cold]
    #[inline(never)]
    fn near_slow(&mut self, s: &[f64; ROOTS], g: &[[f64; ROOTS]; 3], mut near: u32) -> u32 {
        for l in 0..ROOTS {
            let (far, nr) = self.one.classify(s[l]);
            if far | nr {
                continue;
            }
            let d = norm_robust(&[g[0][l], g[1][l], g[2][l]]);
            if d >= self.one.thr {
                self.far[l] = self.far[l].min(d);
            } else {
                near |= 1 << l;
            }
        }
        near
    }
}

/// Leaves per chunk of [`LeafLanes`]: two SSE2 registers, one AVX2 register.
pub(crate) const W: usize = 4;

/// A scene's leaf boxes as coordinate arrays in chunks of [`W`] (the last chunk padded with
/// copies of the last leaf), for [`BoxFilter::near_into`].
#[derive(Debug, Clone)]
pub(crate) struct LeafLanes {
    lo: Vec<[[f64; W]; 3]>,
    hi: Vec<[[f64; W]; 3]>,
    n: usize,
}

impl LeafLanes {
    /// The boxes `boxes[k] = (lo, hi)` (at least one).
    pub(crate) fn new(boxes: &[(V3, V3)]) -> Self {
        let chunks = boxes.len().div_ceil(W);
        let mut lo = vec![[[0.0; W]; 3]; chunks];
        let mut hi = vec![[[0.0; W]; 3]; chunks];
        for i in 0..chunks * W {
            let (bl, bh) = boxes[i.min(boxes.len() - 1)];
            for j in 0..3 {
                lo[i / W][j][i % W] = bl[j];
                hi[i / W][j][i % W] = bh[j];
            }
        }
        LeafLanes { lo, hi, n: boxes.len() }
    }
}

impl BoxFilter {
    /// Sets `out` to the indices of the leaves of `lanes` whose box is near [lo1, hi1] (not
    /// [`BoxFilter::far`]), in order: the same verdicts and nearest far distance as `far` on
    /// each leaf in turn, [`W`] leaves at a time and without a branch on the verdicts (the
    /// far leaves' smallest s is a min over lanes, the indices are written and kept by
    /// advancing). A padding lane repeats the last leaf: it changes no minimum, and its
    /// index is never kept.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // lanes l across the rows j
    pub(crate) fn near_into(&mut self, lo1: &V3, hi1: &V3, lanes: &LeafLanes, out: &mut Vec<u32>) {
        out.resize(lanes.lo.len() * W, 0);
        let mut kept = 0;
        let mut far2 = [f64::INFINITY; W];
        let valid_last = (1u32 << (lanes.n - (lanes.lo.len() - 1) * W)) - 1;
        for (c, (clo, chi)) in lanes.lo.iter().zip(&lanes.hi).enumerate() {
            let mut g = [[0.0; W]; 3];
            for j in 0..3 {
                for l in 0..W {
                    g[j][l] = gap(lo1[j], hi1[j], clo[j][l], chi[j][l]);
                }
            }
            let (s, decided, mut near) = self.classify_lanes(&g, &mut far2);
            if decided != ALL {
                // The band and out-of-range squares (and thr ≤ 0): as `far` decides them.
                for l in 0..W {
                    let (far, nr) = self.classify(s[l]);
                    if !(far | nr) && !self.far_by_root(&[g[0][l], g[1][l], g[2][l]]) {
                        near |= 1 << l;
                    }
                }
            }
            if c + 1 == lanes.lo.len() {
                near &= valid_last;
            }
            for l in 0..W {
                out[kept] = (c * W + l) as u32;
                kept += ((near >> l) & 1) as usize;
            }
        }
        out.truncate(kept);
        for f in far2 {
            self.far2 = fmin(self.far2, f);
        }
    }

    /// [`BoxFilter::classify`] on N lanes of gaps `g[j][l]`: (the squared gaps, the
    /// decided lanes' bits, the near lanes' bits), and `far2[l]` lowered to the far lanes'
    /// squares. Plain per-lane loops with no branch, which the compiler turns into vector
    /// instructions of the width at hand (the same IEEE operations, so the same bits).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // lanes l across the rows j
    fn classify_lanes<const N: usize>(&self, g: &[[f64; N]; 3], far2: &mut [f64; N]) -> ([f64; N], u32, u32) {
        let mut s = [0.0; N];
        let (mut decided, mut near) = (0, 0);
        for l in 0..N {
            s[l] = g[0][l] * g[0][l] + g[1][l] * g[1][l] + g[2][l] * g[2][l];
            let (f, n) = self.classify(s[l]);
            far2[l] = fmin(far2[l], if f { s[l] } else { f64::INFINITY });
            decided |= ((f | n) as u32) << l;
            near |= (n as u32) << l;
        }
        (s, decided, near)
    }
}

/// All [`W`] lanes' bits.
const ALL: u32 = (1 << W) - 1;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::test_rng::lcg;

    /// 40 boxes around [1, 2] × [1, 1.5] × [1, 2.5] (flat in y), plus an overlapping one and
    /// two at gaps whose squares underflow (1e-160) or are subnormal-adjacent (1e-150).
    fn boxes(seed: &mut u64) -> Vec<(V3, V3)> {
        let mut b: Vec<(V3, V3)> = (0..40)
            .map(|_| {
                let lo = [4.0 * lcg(seed), 4.0 * lcg(seed), 4.0 * lcg(seed)];
                let w = lcg(seed);
                (lo, [lo[0] + w, lo[1], lo[2] + 0.5 * w])
            })
            .collect();
        b.push(([1.5, 1.2, 1.5], [1.6, 1.3, 1.6]));
        b.push(([2.0 + 1e-160, 1.0, 1.0], [3.0, 1.0, 1.0]));
        b.push(([1.0, 1.5 + 1e-150, 1.0], [1.0, 3.0, 1.0]));
        b
    }

    /// Thresholds: none, zero, tiny, huge, plain ones and exactly some boxes' own distances
    /// (the undecided band).
    fn thresholds(lo: &V3, hi: &V3, boxes: &[(V3, V3)]) -> Vec<f64> {
        let mut thrs = vec![-1.0, 0.0, 0.3, 1.0, 1e-200, 1e-155, 1e200];
        thrs.extend(boxes.iter().take(3).map(|(l, h)| box_distance(lo, hi, l, h)));
        thrs
    }

    /// The filter gives the verdicts and nearest far distance of one box_distance per box,
    /// including boxes at exactly the threshold, overlapping and touching ones.
    #[test]
    fn filter_matches_box_distance() {
        let mut seed = 5u64;
        let boxes = boxes(&mut seed);
        let (lo, hi) = ([1.0, 1.0, 1.0], [2.0, 1.5, 2.5]);
        for thr in thresholds(&lo, &hi, &boxes) {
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

    /// `near_into` (W leaves at a time, with padding lanes) keeps exactly the leaves `far`
    /// rejects, in order, and finds the same nearest far distance, bit for bit.
    #[test]
    fn lanes_match_the_one_leaf_filter() {
        let mut seed = 9u64;
        let all = boxes(&mut seed);
        let (lo, hi) = ([1.0, 1.0, 1.0], [2.0, 1.5, 2.5]);
        for n in [1, 3, 4, 5, all.len()] {
            let boxes = &all[all.len() - n..];
            let lanes = LeafLanes::new(boxes);
            for thr in thresholds(&lo, &hi, boxes) {
                let mut one = BoxFilter::new(thr);
                let want: Vec<u32> = (0..n as u32)
                    .filter(|&k| !one.far(&lo, &hi, &boxes[k as usize].0, &boxes[k as usize].1))
                    .collect();
                let mut f = BoxFilter::new(thr);
                let mut got = vec![7; 3];
                f.near_into(&lo, &hi, &lanes, &mut got);
                assert_eq!(got, want, "n {n} thr {thr}");
                assert_eq!(f.nearest_far().to_bits(), one.nearest_far().to_bits(), "n {n} thr {thr}");
            }
        }
    }

    /// `RootFilter` lane l gives piece l's own `BoxFilter` verdicts and nearest far distance.
    #[test]
    fn root_filter_matches_one_filter_per_piece() {
        let mut seed = 13u64;
        let boxes = boxes(&mut seed);
        let pieces: [(V3, V3); ROOTS] = [
            ([1.0, 1.0, 1.0], [2.0, 1.5, 2.5]),
            ([0.5, 2.0, 0.0], [1.0, 2.0, 0.5]),
            ([2.0, 0.0, 3.0], [3.5, 1.0, 3.0]),
            ([3.0, 3.0, 3.0], [3.0, 3.0, 3.0]),
        ];
        for thr in thresholds(&pieces[0].0, &pieces[0].1, &boxes) {
            let lanes = |b: usize| {
                std::array::from_fn(|j| {
                    std::array::from_fn(|l| if b == 0 { pieces[l].0[j] } else { pieces[l].1[j] })
                })
            };
            let mut f = RootFilter::new(thr, &lanes(0), &lanes(1));
            let mut one: Vec<BoxFilter> = (0..ROOTS).map(|_| BoxFilter::new(thr)).collect();
            for (lo2, hi2) in &boxes {
                let near = f.near(lo2, hi2);
                for (l, (lo1, hi1)) in pieces.iter().enumerate() {
                    assert_eq!((near >> l) & 1 == 1, !one[l].far(lo1, hi1, lo2, hi2), "thr {thr} piece {l}");
                }
            }
            for (l, o) in one.iter().enumerate() {
                assert_eq!(f.nearest_far(l).to_bits(), o.nearest_far().to_bits(), "thr {thr} piece {l}");
            }
        }
    }
}
