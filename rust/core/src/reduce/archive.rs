//! The ε-dominance archive of a set of curves (opah.engine.reducers.epsilon): objective space
//! cut into boxes ⌊(f − lo) / ε⌋; kept are the boxes no other box of the set dominates, each
//! with its least curve under (Σ (f − lo)/ε, f lexicographically, polygon, sample, side).

use std::cmp::Ordering;
use std::collections::HashMap;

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

/// Box a dominates box b: a ≤ b everywhere and a ≠ b.
fn dominates(a: &[f64; 4], b: &[f64; 4]) -> bool {
    let mut strict = false;
    for d in 0..4 {
        if a[d] > b[d] {
            return false;
        }
        strict |= a[d] < b[d];
    }
    strict
}

/// Some box of `by` dominates `b`; the one that does moves to the front of `by`.
fn culled(by: &mut [[f64; 4]], b: &[f64; 4]) -> bool {
    match by.iter().position(|a| dominates(a, b)) {
        Some(k) => {
            by[..=k].rotate_right(1);
            true
        }
        None => false,
    }
}

/// Floats compared as numpy's lexsort does for finite values (−0 equals +0).
fn cmp(a: f64, b: f64) -> Ordering {
    a.partial_cmp(&b).unwrap_or(Ordering::Equal)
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
    // Hint boxes that cull a row move to the front: a dominated row usually falls to the
    // first few tried.
    let mut hint: Vec<[f64; 4]> = hint.to_vec();
    let mut rows: Vec<usize> = (0..n).filter(|&i| !culled(&mut hint, &boxes[i])).collect();
    // The least row of each box under the order within a box; then the boxes in
    // lexicographic order.
    let within = |i: usize, j: usize| {
        cmp(scaled[i], scaled[j])
            .then(cmp4(&input.objectives[i], &input.objectives[j]))
            .then(input.polygon[i].cmp(&input.polygon[j]))
            .then(input.sample[i].cmp(&input.sample[j]))
            .then(input.side[i].cmp(&input.side[j]))
            .then(i.cmp(&j))
    };
    let mut least: HashMap<[u64; 4], usize> = HashMap::with_capacity(rows.len() / 4);
    for i in rows.drain(..) {
        let key = boxes[i].map(|b| (b + 0.0).to_bits()); // −0 and +0 are one box
        least
            .entry(key)
            .and_modify(|j| {
                if within(i, *j).is_lt() {
                    *j = i;
                }
            })
            .or_insert(i);
    }
    rows.extend(least.into_values());
    rows.sort_unstable_by(|&i, &j| cmp4(&boxes[i], &boxes[j]));
    // In lexicographic box order a dominator comes before what it dominates.
    // Dominators found move to the front of `front` (its order is free).
    let mut front: Vec<[f64; 4]> = Vec::new();
    let mut kept: Vec<usize> = Vec::new();
    for i in rows {
        if !culled(&mut front, &boxes[i]) {
            front.push(boxes[i]);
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
