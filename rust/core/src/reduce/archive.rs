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
    let (lo, w) = (input.lo, input.widths);
    let n = input.objectives.len();
    let mut boxes = Vec::with_capacity(n);
    let mut scaled = Vec::with_capacity(n);
    for f in input.objectives {
        let s: [f64; 4] = std::array::from_fn(|d| (f[d] - lo[d]) / w[d]);
        boxes.push(s.map(f64::floor));
        scaled.push(((s[0] + s[1]) + s[2]) + s[3]); // numpy's sum over 4 columns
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
    let within = |i: usize, j: usize| {
        cmp(scaled[i], scaled[j])
            .then(cmp4(&input.objectives[i], &input.objectives[j]))
            .then(input.polygon[i].cmp(&input.polygon[j]))
            .then(input.sample[i].cmp(&input.sample[j]))
            .then(input.side[i].cmp(&input.side[j]))
            .then(i.cmp(&j))
    };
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
    kept.sort_unstable_by(|&i, &j| {
        (input.polygon[i], input.sample[i], input.side[i], i).cmp(&(
            input.polygon[j],
            input.sample[j],
            input.side[j],
            j,
        ))
    });
    kept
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

    #[test]
    fn ties_in_a_box_fall_to_the_sample_index() {
        let obj = [[0.5; 4], [0.5; 4], [0.25, 0.75, 0.5, 0.5]];
        assert_eq!(run(&obj, &[]), vec![2]); // same sum; lexicographically smaller
        assert_eq!(run(&obj[..2], &[]), vec![0]);
    }
}
