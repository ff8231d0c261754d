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
    let (m, e) = frexp(x);
    let j = ((2.0 * m - 1.0) * HIST_SUB as f64).floor() as i64; // exact: 2m − 1 ∈ [0, 1)
    e * HIST_SUB + j.min(HIST_SUB - 1)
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
    for &x in values {
        if !x.is_finite() {
            s.nonfinite += 1;
            continue;
        }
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
    s.sum = fsum(values.iter().copied().filter(|x| x.is_finite()));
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
        .map(|k| {
            let (j, c) = (k / rows, k % rows);
            segment_stats(&values[c * n + offsets[j]..c * n + offsets[j + 1]])
        })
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
    }

    #[test]
    fn stats_skip_nonfinite_and_count_zeros() {
        let s = segment_stats(&[2.0, f64::NAN, 0.0, 3.0, f64::INFINITY, 2.0]);
        assert_eq!((s.count, s.nonfinite, s.zeros, s.negatives), (4, 2, 1, 0));
        assert_eq!((s.min, s.max, s.sum), (0.0, 3.0, Some(7.0)));
        assert_eq!(s.histogram, vec![(2 * HIST_SUB, 2), (2 * HIST_SUB + 64, 1)]);
    }
}
