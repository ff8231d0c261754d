//! The ε-dominance archive of a set of curves (opah.engine.reducers.epsilon): objective space
//! cut into boxes ⌊(f − lo) / ε⌋; kept are the boxes no other box of the set dominates, each
//! with its least curve under (Σ (f − lo)/ε, f lexicographically, polygon, sample, side).

use std::cmp::Ordering;

/// The curves of one archive call: row i is curve (polygon[i], sample[i], side[i]) with
/// objectives `objectives[i]` (finite).
pub struct ArchiveInput<'a> {
    pub objectives: &'a [[f64; 4]],
    pub polygon: &'a [i64],
    pub sample: &'a [i64],
    pub side: &'a [i64],
    pub lo: [f64; 4],
    pub widths: [f64; 4],
}

/// Box a dominates box b: a ≤ b everywhere and a ≠ b (branch-free: most checks fail late).
fn dominates(a: &[f64; 4], b: &[f64; 4]) -> bool {
    let le = (a[0] <= b[0]) & (a[1] <= b[1]) & (a[2] <= b[2]) & (a[3] <= b[3]);
    let lt = (a[0] < b[0]) | (a[1] < b[1]) | (a[2] < b[2]) | (a[3] < b[3]);
    le & lt
}

/// Boxes asked "does one of you dominate b?". A dominator of b is ≤ b on every axis, so it
/// lies in the prefix of each axis's sorted order up to b's coordinate: only the shortest of
/// the four prefixes is scanned, after the few boxes that answered last (neighbouring rows
/// tend to share a dominator). Only the speed depends on these orders, never the answer.
struct Dominators {
    /// Per axis: the boxes sorted by their coordinate on that axis.
    sorted: [Vec<[f64; 4]>; 4],
    recent: Vec<[f64; 4]>,
}

/// Dominators tried first, most recent first.
const RECENT: usize = 4;
/// Rows of least scaled sum whose boxes cull the rest before the sort.
const ELITE: usize = 64;

impl Dominators {
    fn new(boxes: &[[f64; 4]]) -> Self {
        let sorted = std::array::from_fn(|d| {
            let mut v = boxes.to_vec();
            v.sort_by(|x, y| cmp(x[d], y[d]));
            v
        });
        Dominators { sorted, recent: Vec::with_capacity(RECENT + 1) }
    }

    fn insert(&mut self, b: [f64; 4]) {
        for (d, v) in self.sorted.iter_mut().enumerate() {
            let at = v.partition_point(|x| x[d] <= b[d]);
            v.insert(at, b);
        }
    }

    fn remember(&mut self, a: [f64; 4]) {
        self.recent.retain(|r| r != &a);
        self.recent.insert(0, a);
        self.recent.truncate(RECENT);
    }

    fn dominate(&mut self, b: &[f64; 4]) -> bool {
        if let Some(at) = self.recent.iter().position(|a| dominates(a, b)) {
            let a = self.recent[at];
            self.remember(a);
            return true;
        }
        let (axis, end) = (0..4)
            .map(|d| (d, self.sorted[d].partition_point(|x| x[d] <= b[d])))
            .min_by_key(|&(_, end)| end)
            .expect("four axes");
        match self.sorted[axis][..end].iter().find(|a| dominates(a, b)) {
            Some(&a) => {
                self.remember(a);
                true
            }
            None => false,
        }
    }
}

/// ⌊x⌋ (the sign of a zero aside: boxes are only compared), inline: `f64::floor` is a libm
/// call on the baseline x86-64 target, a tenth of the archive's time.
fn floor(x: f64) -> f64 {
    const EXACT: f64 = (1u64 << 52) as f64; // from here on every float is an integer
    if x.abs() < EXACT {
        let t = x as i64 as f64;
        if t > x {
            t - 1.0
        } else {
            t
        }
    } else {
        x // also ±inf and NaN
    }
}

/// Floats compared as numpy's lexsort does for finite values (−0 equals +0).
fn cmp(a: f64, b: f64) -> Ordering {
    a.partial_cmp(&b).unwrap_or(Ordering::Equal)
}

/// A key whose unsigned order is the numeric order of non-NaN floats, −0 and +0 one key.
fn order_key(x: f64) -> u64 {
    let bits = (x + 0.0).to_bits(); // −0 + 0 = +0
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | (1 << 63)
    }
}

fn cmp4(a: &[f64; 4], b: &[f64; 4]) -> Ordering {
    (0..4).map(|d| cmp(a[d], b[d])).find(|o| o.is_ne()).unwrap_or(Ordering::Equal)
}

/// Indices of the rows kept by the archive, sorted by (polygon, sample, side). Rows whose box
/// a box of `hint` dominates are left out first (the hint holds boxes of valid curves, so
/// such rows are in no archive of a superset).
pub fn epsilon_archive(input: &ArchiveInput<'_>, hint: &[[f64; 4]]) -> Vec<usize> {
    preculled(input, hint).unwrap_or_else(|| archive_with(input, hint, true))
}

/// [`epsilon_archive`], by the box sweep when `sweep` and the boxes fit it, else by scans.
fn archive_with(input: &ArchiveInput<'_>, hint: &[[f64; 4]], sweep: bool) -> Vec<usize> {
    let (lo, w) = (input.lo, input.widths);
    let n = input.objectives.len();
    let mut boxes = Vec::with_capacity(n);
    let mut scaled = Vec::with_capacity(n);
    for f in input.objectives {
        let s: [f64; 4] = std::array::from_fn(|d| (f[d] - lo[d]) / w[d]);
        boxes.push(s.map(floor));
        scaled.push(((s[0] + s[1]) + s[2]) + s[3]); // numpy's sum over 4 columns
    }
    let within = |i: usize, j: usize| {
        cmp(scaled[i], scaled[j])
            .then(cmp4(&input.objectives[i], &input.objectives[j]))
            .then(input.polygon[i].cmp(&input.polygon[j]))
            .then(input.sample[i].cmp(&input.sample[j]))
            .then(input.side[i].cmp(&input.side[j]))
            .then(i.cmp(&j))
    };
    if sweep {
        if let Some(mut kept) = super::box_sweep::nondominated(&boxes, hint, |i, j| within(i, j).is_lt()) {
            sort_kept(input, &mut kept);
            return kept;
        }
    }
    // Culled first by the hint and by the boxes of the rows of least scaled sum (boxes of this
    // set: a row one of them dominates is in no archive of it), so that few rows are sorted.
    let mut by = boxes.clone();
    let head = ELITE.min(n);
    if head > 0 && head < n {
        let mut order: Vec<usize> = (0..n).collect();
        order.select_nth_unstable_by(head - 1, |&i, &j| cmp(scaled[i], scaled[j]));
        by = order[..head].iter().map(|&i| boxes[i]).collect();
    }
    by.truncate(head);
    by.extend_from_slice(hint);
    let mut culls = Dominators::new(&by);
    // The least row of each box under the order within a box: rows sorted by box (then row),
    // and of each run of equal boxes the least under that order. The boxes are then in
    // lexicographic order. The row is a usize: a u32 would save nothing (the key's alignment
    // pads it to 40 bytes either way) and would wrap past 2³² rows.
    let mut keyed: Vec<([u64; 4], usize)> =
        (0..n).filter(|&i| !culls.dominate(&boxes[i])).map(|i| (boxes[i].map(order_key), i)).collect();
    keyed.sort_unstable();
    let mut rows: Vec<usize> = Vec::new();
    for (t, &(key, i)) in keyed.iter().enumerate() {
        match rows.last_mut() {
            Some(last) if t > 0 && keyed[t - 1].0 == key => {
                if within(i, *last).is_lt() {
                    *last = i;
                }
            }
            _ => rows.push(i),
        }
    }
    // In lexicographic box order a dominator comes before what it dominates.
    let mut front = Dominators::new(&[]);
    let mut kept: Vec<usize> = Vec::new();
    for i in rows {
        if !front.dominate(&boxes[i]) {
            front.insert(boxes[i]);
            kept.push(i);
        }
    }
    sort_kept(input, &mut kept);
    kept
}

/// Hint boxes every row is tried against before the archive proper (those of least sums).
const PRECULL: usize = 4;

/// The archive of the rows no box of a few of `hint`'s dominates, when that leaves some out
/// (else None). The rows left out are what the archive leaves out first anyway (a row a hint
/// box dominates is in no archive), so the kept rows are the same; a block's rows late in a
/// sweep are mostly all dominated by one of the front's corner boxes, and then no sort runs.
fn preculled(input: &ArchiveInput<'_>, hint: &[[f64; 4]]) -> Option<Vec<usize>> {
    if hint.is_empty() {
        return None;
    }
    let (lo, w) = (input.lo, input.widths);
    let boxes: Vec<[f64; 4]> =
        input.objectives.iter().map(|f| std::array::from_fn(|d| floor((f[d] - lo[d]) / w[d]))).collect();
    let mut first: Vec<&[f64; 4]> = hint.iter().collect();
    let sum = |b: &[f64; 4]| ((b[0] + b[1]) + b[2]) + b[3];
    if first.len() > PRECULL {
        first.select_nth_unstable_by(PRECULL - 1, |a, b| sum(a).total_cmp(&sum(b)));
        first.truncate(PRECULL);
    }
    let rows: Vec<usize> =
        (0..boxes.len()).filter(|&i| !first.iter().any(|h| dominates(h, &boxes[i]))).collect();
    if rows.len() == boxes.len() {
        return None;
    }
    if rows.is_empty() {
        return Some(rows);
    }
    let pick = |v: &[i64]| rows.iter().map(|&i| v[i]).collect::<Vec<i64>>();
    let objectives: Vec<[f64; 4]> = rows.iter().map(|&i| input.objectives[i]).collect();
    let (polygon, sample, side) = (pick(input.polygon), pick(input.sample), pick(input.side));
    let sub =
        ArchiveInput { objectives: &objectives, polygon: &polygon, sample: &sample, side: &side, ..*input };
    // Row order is kept, so the order's last tie-break (the row) is the same.
    Some(archive_with(&sub, hint, true).into_iter().map(|k| rows[k]).collect())
}

fn sort_kept(input: &ArchiveInput<'_>, kept: &mut [usize]) {
    kept.sort_unstable_by_key(|&i| (input.polygon[i], input.sample[i], input.side[i], i));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(obj: &[[f64; 4]], hint: &[[f64; 4]]) -> Vec<usize> {
        let n = obj.len();
        let ids: Vec<i64> = (0..n as i64).collect();
        let zeros = vec![0; n];
        let input = ArchiveInput {
            objectives: obj,
            polygon: &zeros,
            sample: &ids,
            side: &zeros,
            lo: [0.0; 4],
            widths: [1.0; 4],
        };
        epsilon_archive(&input, hint)
    }

    #[test]
    fn a_row_index_of_full_width_costs_no_memory_in_the_sort_keys() {
        // Why the keys carry a usize row, not a u32 (which wrapped past 2³² rows).
        assert_eq!(std::mem::size_of::<([u64; 4], usize)>(), std::mem::size_of::<([u64; 4], u32)>());
    }

    #[test]
    fn keeps_the_least_curve_of_each_nondominated_box() {
        let obj = [
            [0.5, 0.5, 3.5, 0.5], // box (0, 0, 3, 0)
            [0.2, 0.2, 3.2, 0.2], // same box, smaller sum: kept
            [3.5, 0.5, 0.5, 0.5], // box (3, 0, 0, 0): kept
            [0.5, 0.5, 4.5, 0.5], // box (0, 0, 4, 0): dominated by (0, 0, 3, 0)
        ];
        assert_eq!(run(&obj, &[]), vec![1, 2]);
        // A hint box (0, 0, 0, 0) dominates every box here but itself.
        assert_eq!(run(&obj, &[[0.0; 4]]), Vec::<usize>::new());
        assert_eq!(run(&obj, &[[3.0, 0.0, 0.0, 0.0]]), vec![1, 2]);
    }

    /// A small generator (the core has no rand dependency).
    fn lcg(x: &mut u64) -> f64 {
        *x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*x >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn the_box_sweep_keeps_what_the_scans_keep() {
        let mut x = 7u64;
        let (mut swept, mut culled) = (0, 0);
        for case in 0..300 {
            let n = 1 + (lcg(&mut x) * 600.0) as usize;
            // Coarse values: equal boxes, equal points, points on box edges; some cases spread
            // one axis wide (a heavy tail), some with negative boxes.
            let grid = [2.0, 5.0, 20.0, 80.0][case % 4];
            let wide = case % 3 == 0;
            let obj: Vec<[f64; 4]> = (0..n)
                .map(|_| {
                    std::array::from_fn(|d| {
                        let v = (lcg(&mut x) * grid).round() / 4.0 - 1.0;
                        if wide && d == 1 {
                            v * v * v * 30.0
                        } else {
                            v
                        }
                    })
                })
                .collect();
            let ids: Vec<i64> = (0..n as i64).map(|i| (i * 7919) % 1009).collect();
            let sides: Vec<i64> = (0..n as i64).map(|i| i % 2).collect();
            let zeros = vec![0; n];
            let input = ArchiveInput {
                objectives: &obj,
                polygon: &zeros,
                sample: &ids,
                side: &sides,
                lo: [0.1, -0.2, 0.0, 0.05],
                widths: [0.25, 0.5, 0.3, 0.25],
            };
            // Hints: boxes of some rows, shifted (below the rows, between integers, above).
            let hint: Vec<[f64; 4]> = (0..case % 7)
                .map(|_| {
                    let f = obj[(lcg(&mut x) * n as f64) as usize];
                    let (axis, by) = ((lcg(&mut x) * 4.0) as usize, (lcg(&mut x) * 7.0) as usize);
                    std::array::from_fn(|d| {
                        let b = ((f[d] - input.lo[d]) / input.widths[d]).floor();
                        b + if d == axis { [0.0, 1.0, -1.0, 0.5, -0.5, -30.0, 1e3][by] } else { 0.0 }
                    })
                })
                .collect();
            let want = archive_with(&input, &hint, false);
            assert_eq!(archive_with(&input, &hint, true), want, "case {case}");
            // The hint's few least boxes tried on every row first: the same rows.
            assert_eq!(epsilon_archive(&input, &hint), want, "case {case}");
            culled += usize::from(preculled(&input, &hint).is_some());
            let boxes: Vec<[f64; 4]> = obj
                .iter()
                .map(|f| std::array::from_fn(|d| ((f[d] - input.lo[d]) / input.widths[d]).floor()))
                .collect();
            swept +=
                usize::from(super::super::box_sweep::nondominated(&boxes, &hint, |i, j| i < j).is_some());
        }
        assert_eq!(swept, 300, "every case took the box sweep");
        assert!(culled > 50, "the hint culled rows first in {culled} cases");
    }

    #[test]
    fn floor_is_libm_floor() {
        for x in
            [0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5 - 1e-16, -7.25, 4.5e15 + 0.5, -4.5e15 - 0.5, 1e300, -1e300]
        {
            assert_eq!(floor(x), x.floor(), "{x}");
        }
        assert!(floor(f64::NAN).is_nan());
        assert_eq!(floor(f64::NEG_INFINITY), f64::NEG_INFINITY);
    }

    #[test]
    fn ties_in_a_box_fall_to_the_sample_index() {
        let obj = [[0.5; 4], [0.5; 4], [0.25, 0.75, 0.5, 0.5]];
        assert_eq!(run(&obj, &[]), vec![2]); // same sum; lexicographically smaller
        assert_eq!(run(&obj[..2], &[]), vec![0]);
    }
}
