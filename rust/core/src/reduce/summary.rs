//! Summary statistics of one metric over a segment of values: count, min, max, the correctly
//! rounded sum (`math.fsum`'s), and a log-bucket histogram (opah.engine.histogram).

/// Sub-buckets per octave of the histogram (opah.engine.histogram.SUB).
pub const HIST_SUB: i64 = 128;

/// The summary of the finite values of one segment; `nonfinite` counts the rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Stats {
    pub count: i64,
    pub min: f64,
    pub max: f64,
    /// The correctly rounded sum of the finite values; None on an intermediate overflow
    /// (the caller then sums another way, as `math.fsum` raises there).
    pub sum: Option<f64>,
    pub nonfinite: i64,
    pub zeros: i64,
    pub negatives: i64,
    /// (bucket id, count) of the positive values, ids ascending.
    pub histogram: Vec<(i64, i64)>,
}

/// Python's `math.frexp` for finite x > 0: (m, e) with x = m·2^e, m ∈ [0.5, 1).
fn frexp(x: f64) -> (f64, i64) {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i64;
    if exp == 0 {
        // Subnormal: scale into the normal range first (exact).
        let (m, e) = frexp(x * f64::from_bits(0x43f0_0000_0000_0000)); // 2^64
        return (m, e - 64);
    }
    let m = f64::from_bits((bits & !(0x7ff << 52)) | (1022 << 52));
    (m, exp - 1022)
}

/// The histogram bucket of a finite x > 0 (opah.engine.histogram.bucket_ids).
pub fn bucket_id(x: f64) -> i64 {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i64;
    if exp != 0 {
        // Normal: 2m − 1 is the fraction field over 2^52, so j is its top 7 bits.
        return (exp - 1022) * HIST_SUB + ((bits & FRACTION) >> (52 - 7)) as i64;
    }
    let (m, e) = frexp(x);
    let j = ((2.0 * m - 1.0) * HIST_SUB as f64).floor() as i64; // exact: 2m − 1 ∈ [0, 1)
    e * HIST_SUB + j.min(HIST_SUB - 1)
}

const FRACTION: u64 = (1 << 52) - 1;
/// Exponent fields of the values [`ExactSum`] takes: |x| in [2^-960, 2^960). Their multiples
/// of 2^-1012 are normal and sums of fewer than 2^40 of them stay below 2^1000, so the exact
/// sum rounds to a normal float and `fsum`'s partials never overflow.
const SAFE_EXP: std::ops::RangeInclusive<usize> = 63..=1982;

/// The exact sum of floats as one integer per exponent field (value = Σ bins[e]·2^(e − 1075));
/// 2^74 mantissas fit in an i128 bin. `bins` has 2048 entries, zero outside `lo..=hi`.
struct ExactSum<'a> {
    bins: &'a mut [i128],
    lo: usize,
    hi: usize,
}

impl ExactSum<'_> {
    /// Adds x; false (and nothing added) when x is outside [`SAFE_EXP`] or zero.
    fn add(&mut self, x: f64) -> bool {
        let bits = x.to_bits();
        let e = ((bits >> 52) & 0x7ff) as usize;
        if !SAFE_EXP.contains(&e) {
            return false;
        }
        let m = ((bits & FRACTION) | (1 << 52)) as i128;
        self.bins[e] += if bits >> 63 == 1 { -m } else { m };
        self.lo = self.lo.min(e);
        self.hi = self.hi.max(e);
        true
    }

    /// The sum rounded to nearest, ties to even (None: zero, left to `fsum`); clears the bins.
    fn round(self) -> Option<f64> {
        if self.lo > self.hi {
            return None;
        }
        // Carry upwards in floor arithmetic: bit (e − lo) of the exact integer Σ bins[e]·2^(e − lo)
        // (two's complement) falls out at each step; what is left on top is `top`.
        let k = self.hi - self.lo;
        let mut low = vec![0u64; k / 64 + 1];
        let mut carry: i128 = 0;
        for e in self.lo..self.hi {
            let c = carry + self.bins[e];
            self.bins[e] = 0;
            if c & 1 == 1 {
                let i = e - self.lo;
                low[i / 64] |= 1 << (i % 64);
            }
            carry = c >> 1;
        }
        let mut top = carry + self.bins[self.hi];
        self.bins[self.hi] = 0;
        let negative = top < 0;
        if negative {
            // |B| = (−top − 1)·2^k + (2^k − L) when L ≠ 0, else (−top)·2^k.
            let zero = low.iter().all(|&w| w == 0);
            top = if zero { -top } else { -top - 1 };
            if !zero {
                negate_low(&mut low, k);
            }
        }
        let top = top as u128;
        let bit = |i: usize| -> bool {
            if i < k {
                low[i / 64] >> (i % 64) & 1 == 1
            } else {
                i - k < 128 && (top >> (i - k)) & 1 == 1
            }
        };
        let width = if top > 0 {
            k + 128 - top.leading_zeros() as usize
        } else {
            match (0..k).rev().find(|&i| bit(i)) {
                Some(i) => i + 1,
                None => return None,
            }
        };
        let shift = width.saturating_sub(53);
        let mut mant: u64 = 0;
        for i in (shift..width).rev() {
            mant = (mant << 1) | bit(i) as u64;
        }
        let mut exp = shift as i64 + self.lo as i64 - 1075;
        if shift > 0 && bit(shift - 1) && ((mant & 1 == 1) || (0..shift - 1).any(bit)) {
            mant += 1;
            if mant == 1 << 53 {
                mant >>= 1;
                exp += 1;
            }
        }
        // mant < 2^53 and 2^exp a normal power of two: the product is exact.
        let value = mant as f64 * f64::from_bits(((exp + 1023) as u64) << 52);
        Some(if negative { -value } else { value })
    }
}

/// `low` := 2^k − `low` over its k bits (two's complement), for `low` ≠ 0.
fn negate_low(low: &mut [u64], k: usize) {
    let mut carry = 1u64;
    for w in low.iter_mut() {
        let (v, c) = (!*w).overflowing_add(carry);
        *w = v;
        carry = c as u64;
    }
    let last = low.len() - 1;
    let keep = k - 64 * last;
    if keep < 64 {
        low[last] &= (1u64 << keep) - 1;
    }
}

/// The correctly rounded sum of finite `values` (CPython's `math.fsum`: Shewchuk's partials,
/// then round-half-even of their exact sum). None on an intermediate overflow.
pub fn fsum(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let mut partials: Vec<f64> = Vec::new();
    for mut x in values {
        let mut i = 0;
        for j in 0..partials.len() {
            let mut y = partials[j];
            if x.abs() < y.abs() {
                std::mem::swap(&mut x, &mut y);
            }
            let hi = x + y;
            let lo = y - (hi - x);
            if lo != 0.0 {
                partials[i] = lo;
                i += 1;
            }
            x = hi;
        }
        if !x.is_finite() {
            return None;
        }
        partials.truncate(i);
        partials.push(x);
    }
    Some(round_partials(&partials))
}

/// The exact sum of non-overlapping partials (ascending magnitude), rounded once.
fn round_partials(p: &[f64]) -> f64 {
    let mut n = p.len();
    if n == 0 {
        return 0.0;
    }
    n -= 1;
    let mut hi = p[n];
    let mut lo = 0.0;
    while n > 0 {
        let x = hi;
        let y = p[n - 1];
        n -= 1;
        hi = x + y;
        let yr = hi - x;
        lo = y - yr;
        if lo != 0.0 {
            break;
        }
    }
    // Half-way cases: round towards the sign of the rest, as CPython does.
    if n > 0 && ((lo < 0.0 && p[n - 1] < 0.0) || (lo > 0.0 && p[n - 1] > 0.0)) {
        let y = lo * 2.0;
        let x = hi + y;
        if y == x - hi {
            hi = x;
        }
    }
    hi
}

/// (id, count) of `ids`, ids ascending: by a dense count when they span few buckets (the
/// usual case: a metric spans a few octaves), else by sorting.
fn count_ids(mut ids: Vec<i64>) -> Vec<(i64, i64)> {
    let (Some(&lo), Some(&hi)) = (ids.iter().min(), ids.iter().max()) else {
        return Vec::new();
    };
    let span = (hi - lo) as usize + 1;
    if span <= 4 * ids.len() + 1024 {
        let mut dense = vec![0i64; span];
        for id in &ids {
            dense[(id - lo) as usize] += 1;
        }
        return (lo..=hi).zip(dense).filter(|&(_, c)| c > 0).collect();
    }
    ids.sort_unstable();
    let mut out: Vec<(i64, i64)> = Vec::new();
    for id in ids {
        match out.last_mut() {
            Some((last, c)) if *last == id => *c += 1,
            _ => out.push((id, 1)),
        }
    }
    out
}

/// The summary of `values` (opah.engine.reducers.summary.MetricStats.of).
pub fn segment_stats(values: &[f64]) -> Stats {
    segment_stats_with(values, &mut vec![0; 2048])
}

/// [`segment_stats`] with the exact sum's bins (2048 zeros, left zero) supplied.
fn segment_stats_with(values: &[f64], bins: &mut [i128]) -> Stats {
    let mut s = Stats {
        count: 0,
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        sum: Some(0.0),
        nonfinite: 0,
        zeros: 0,
        negatives: 0,
        histogram: Vec::new(),
    };
    let mut ids = Vec::with_capacity(values.len());
    let mut exact = ExactSum { bins, lo: usize::MAX, hi: 0 };
    let mut fast = true;
    for &x in values {
        if !x.is_finite() {
            s.nonfinite += 1;
            continue;
        }
        fast &= x == 0.0 || exact.add(x);
        if s.count == 0 || x < s.min {
            s.min = x;
        }
        if s.count == 0 || x > s.max {
            s.max = x;
        }
        s.count += 1;
        if x > 0.0 {
            ids.push(bucket_id(x));
        } else if x == 0.0 {
            s.zeros += 1;
        } else {
            s.negatives += 1;
        }
    }
    // The exact sum, rounded once, is fsum's value; outside its range (and for a zero sum,
    // whose sign fsum decides) fsum itself.
    let rounded = exact.round();
    s.sum = match rounded {
        Some(v) if fast => Some(v),
        _ => fsum(values.iter().copied().filter(|x| x.is_finite())),
    };
    s.histogram = count_ids(ids);
    s
}

/// The summaries of `rows` metrics (row-major, `rows × n`) over each segment
/// `offsets[j]..offsets[j + 1]` of the columns: (segment, metric) in row-major order, computed
/// in parallel (each value depends only on its segment).
pub fn batch_segment_stats(values: &[f64], rows: usize, offsets: &[usize]) -> Vec<Stats> {
    use rayon::prelude::*;
    let n = values.len().checked_div(rows).unwrap_or(0);
    let segments = offsets.len().saturating_sub(1);
    (0..segments * rows)
        .into_par_iter()
        .map_init(
            || vec![0i128; 2048],
            |bins, k| {
                let (j, c) = (k / rows, k % rows);
                segment_stats_with(&values[c * n + offsets[j]..c * n + offsets[j + 1]], bins)
            },
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fsum_is_exact_where_naive_sums_are_not() {
        assert_eq!(fsum([1e100, 1.0, -1e100, 1e-100, 1e50, -1.0, -1e50]), Some(1e-100));
        assert_eq!(fsum([0.1; 10]), Some(1.0));
        assert_eq!(fsum([]), Some(0.0));
        // Half-way: 2^53 + 1 + tiny rounds up, not to even.
        let big = 9007199254740992.0;
        assert_eq!(fsum([big, 1.0, 1e-16]), Some(big + 2.0));
        assert_eq!(fsum([big, 1.0]), Some(big));
        assert_eq!(fsum([f64::MAX, f64::MAX]), None);
    }

    #[test]
    fn buckets_cut_octaves_into_equal_parts() {
        assert_eq!(bucket_id(1.0), HIST_SUB); // 1 = 0.5·2^1, j = 0
        assert_eq!(bucket_id(1.5), HIST_SUB + 64);
        assert_eq!(bucket_id(0.75), 64);
        let tiny = f64::from_bits(1); // 2^-1074 = 0.5·2^-1073
        assert_eq!(bucket_id(tiny), -1073 * HIST_SUB);
        assert_eq!(bucket_id(f64::MAX), 1024 * HIST_SUB + HIST_SUB - 1);
        // The bit-field path for normal numbers is frexp's arithmetic.
        for x in [1e-300, 0.3, 1.0 - 1e-16, 7.0, 1e300, f64::MIN_POSITIVE] {
            let (m, e) = frexp(x);
            assert_eq!(bucket_id(x), e * HIST_SUB + ((2.0 * m - 1.0) * HIST_SUB as f64).floor() as i64);
        }
    }

    fn exact(values: &[f64]) -> Option<f64> {
        let mut bins = vec![0i128; 2048];
        let mut sum = ExactSum { bins: &mut bins, lo: usize::MAX, hi: 0 };
        assert!(values.iter().all(|&x| x == 0.0 || sum.add(x)));
        let out = sum.round();
        assert!(bins.iter().all(|&b| b == 0), "the bins are left zero");
        out
    }

    #[test]
    fn the_exact_sum_rounds_as_fsum_does() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let big = 9007199254740992.0; // 2^53: ties at the last place
        let fixed: Vec<Vec<f64>> = vec![
            vec![big, 1.0],
            vec![big, 1.0, 1e-16],
            vec![big, -1.0, -1e-16],
            vec![-big, -1.0],
            vec![big + 2.0, 1.0],
            vec![1e100, 1.0, -1e100, 1e-100, 1e50, -1.0, -1e50],
            vec![0.1; 10],
            vec![1.0, -1.0, 2f64.powi(-900)],
            vec![2f64.powi(959) * 1.999, 2f64.powi(959) * 1.999, -3.0],
            vec![-0.5, 0.25, -2f64.powi(-700)],
        ];
        for v in &fixed {
            assert_eq!(exact(v), fsum(v.iter().copied()), "{v:?}");
        }
        for case in 0..3000 {
            let n = rng.random_range(1..200);
            let spread = [2.0, 60.0, 600.0][case % 3];
            let v: Vec<f64> = (0..n)
                .map(|_| {
                    let m: f64 = rng.random_range(-1.0..1.0);
                    let m = if case % 5 == 0 { (m * 64.0).round() / 64.0 } else { m }; // ties
                    let x = m * 2f64.powf(rng.random_range(-spread..spread));
                    if case % 2 == 0 {
                        x.abs()
                    } else {
                        x
                    }
                })
                .filter(|&x| x != 0.0)
                .collect();
            let want = fsum(v.iter().copied());
            match exact(&v) {
                Some(got) => assert_eq!(got.to_bits(), want.unwrap().to_bits(), "{v:?}"),
                None => assert_eq!(want, Some(0.0), "{v:?}"), // an exact zero goes to fsum
            }
        }
    }

    #[test]
    fn values_outside_the_exact_range_go_to_fsum() {
        for x in [f64::MAX, 2f64.powi(961), 2f64.powi(-961), f64::from_bits(1)] {
            let mut bins = vec![0i128; 2048];
            let mut sum = ExactSum { bins: &mut bins, lo: usize::MAX, hi: 0 };
            assert!(!sum.add(x));
        }
        let s = segment_stats(&[1e300, 1e300, 1e-320, 3.0]);
        assert_eq!(s.sum, fsum([1e300, 1e300, 1e-320, 3.0]));
        assert_eq!(segment_stats(&[f64::MAX, f64::MAX]).sum, None);
        assert_eq!(segment_stats(&[-0.0]).sum, fsum([-0.0]));
        assert_eq!(segment_stats(&[1.5, -1.5]).sum, fsum([1.5, -1.5]));
    }

    #[test]
    fn stats_skip_nonfinite_and_count_zeros() {
        let s = segment_stats(&[2.0, f64::NAN, 0.0, 3.0, f64::INFINITY, 2.0]);
        assert_eq!((s.count, s.nonfinite, s.zeros, s.negatives), (4, 2, 1, 0));
        assert_eq!((s.min, s.max, s.sum), (0.0, 3.0, Some(7.0)));
        assert_eq!(s.histogram, vec![(2 * HIST_SUB, 2), (2 * HIST_SUB + 64, 1)]);
    }
}
