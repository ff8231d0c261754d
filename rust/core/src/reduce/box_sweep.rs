//! The ε-archive's dominance filter when the boxes span small integer ranges (the common
//! case): every box packed into one u64 whose order is the boxes' lexicographic order, the
//! keys sorted and swept in that order, and a 2-D Fenwick tree of prefix minima answering
//! "does an earlier box dominate this one?" in O(log² range) per box. A dominator of a box
//! is lexicographically smaller, so it is swept first. The answer is the general path's
//! (archive.rs, a scan of sorted prefixes), which runs when the boxes do not fit.

/// Cells of the Fenwick tree at most (8 bytes each; filled per call).
const CELLS: usize = 1 << 17;
/// Widest range of box indices on one axis the keys take.
const RANGE: f64 = (1u64 << 40) as f64;
/// Bits of the key the radix sort orders per pass.
const DIGIT: u32 = 11;

/// Prefix minima over a (n1, n2) grid: `min(i, j)` is the least value inserted at any
/// (a ≤ i, b ≤ j).
struct PrefixMin {
    n1: usize,
    n2: usize,
    t: Vec<u64>,
}

impl PrefixMin {
    fn new(n1: usize, n2: usize) -> Self {
        PrefixMin { n1, n2, t: vec![u64::MAX; n1 * n2] }
    }

    fn insert(&mut self, i: usize, j: usize, v: u64) {
        let mut a = i + 1;
        while a <= self.n1 {
            let row = (a - 1) * self.n2;
            let mut b = j + 1;
            while b <= self.n2 {
                let c = &mut self.t[row + b - 1];
                if v < *c {
                    *c = v;
                }
                b += b & b.wrapping_neg();
            }
            a += a & a.wrapping_neg();
        }
    }

    fn min(&self, i: usize, j: usize) -> u64 {
        let mut m = u64::MAX;
        let mut a = i + 1;
        while a > 0 {
            let row = (a - 1) * self.n2;
            let mut b = j + 1;
            while b > 0 {
                m = m.min(self.t[row + b - 1]);
                b -= b & b.wrapping_neg();
            }
            a -= a & a.wrapping_neg();
        }
        m
    }
}

/// The packing of boxes into keys: per axis the least row index and the bits of its range;
/// `order` the axes from the most significant field to the least: (primary, value, i, j),
/// where (i, j) index the Fenwick tree and `value` is the minimum it holds.
struct Packing {
    min: [f64; 4],
    range: [u64; 4],
    bits: [u32; 4],
    order: [usize; 4],
}

impl Packing {
    fn new(boxes: &[[f64; 4]]) -> Option<Packing> {
        let mut min = [f64::INFINITY; 4];
        let mut max = [f64::NEG_INFINITY; 4];
        for b in boxes {
            for d in 0..4 {
                min[d] = min[d].min(b[d]);
                max[d] = max[d].max(b[d]);
            }
        }
        let mut range = [0u64; 4];
        for d in 0..4 {
            let r = max[d] - min[d];
            if !(r.is_finite() && r < RANGE) {
                return None;
            }
            range[d] = r as u64;
        }
        let bits = range.map(|r| 64 - r.leading_zeros());
        let mut by: [usize; 4] = [0, 1, 2, 3];
        by.sort_by_key(|&d| (range[d], d));
        // The tree on the two narrowest axes, the minimum on the next (it sits in 32 bits).
        let order = [by[3], by[2], by[0], by[1]];
        let cells = (range[by[0]] as usize + 1).saturating_mul(range[by[1]] as usize + 1);
        if bits.iter().sum::<u32>() > 64 || range[by[2]] >= 1 << 32 || cells > CELLS {
            return None;
        }
        Some(Packing { min, range, bits, order })
    }

    fn pack(&self, o: [u64; 4]) -> u64 {
        self.order.iter().fold(0u64, |k, &d| if self.bits[d] == 0 { k } else { (k << self.bits[d]) | o[d] })
    }

    /// Offsets per axis (in axis order) of key `k`.
    fn unpack(&self, mut k: u64) -> [u64; 4] {
        let mut o = [0u64; 4];
        for &d in self.order.iter().rev() {
            o[d] = k & ((1u64 << self.bits[d]) - 1); // bits ≤ 40 (RANGE)
            k >>= self.bits[d];
        }
        o
    }

    /// A hint box's key and whether it is strict, or None when it is above every row on
    /// some axis (then it dominates none). Strict: below every row on some axis (clamped
    /// there) or between integers, so it also dominates the rows of its own key.
    fn hint(&self, h: &[f64; 4]) -> Option<(u64, bool)> {
        let mut o = [0u64; 4];
        let mut strict = false;
        for d in 0..4 {
            let up = h[d].ceil();
            let off = up - self.min[d];
            if off.is_nan() || off > self.range[d] as f64 {
                return None; // above the rows, or NaN
            }
            strict |= up != h[d] || up < self.min[d];
            o[d] = (up - self.min[d]).max(0.0) as u64;
        }
        Some((self.pack(o), strict))
    }
}

/// The rows kept by the ε-archive's box rules (in no particular order), or None when the
/// boxes do not fit the packing (then the general path answers). `boxes`: every row's box
/// (finite integers); `before(i, j)`: row i precedes row j under the order within a box.
pub(crate) fn nondominated(
    boxes: &[[f64; 4]],
    hint: &[[f64; 4]],
    before: impl Fn(usize, usize) -> bool,
) -> Option<Vec<usize>> {
    let n = boxes.len();
    if n == 0 {
        return None;
    }
    let p = Packing::new(boxes)?;
    // Entries as (key, tag) in one u64: tags are rows (< n), then a hint, then a strict one.
    let (hint_tag, strict_tag) = (n as u64, n as u64 + 1);
    let tag_bits = 64 - strict_tag.leading_zeros();
    let bits = p.bits.iter().sum::<u32>() + tag_bits;
    if bits > 64 {
        return None;
    }
    let mut keys: Vec<u64> = Vec::with_capacity(n + hint.len());
    for b in boxes {
        let o: [u64; 4] = std::array::from_fn(|d| (b[d] - p.min[d]) as u64);
        keys.push(p.pack(o) << tag_bits | keys.len() as u64);
    }
    for h in hint {
        if let Some((k, strict)) = p.hint(h) {
            keys.push(k << tag_bits | if strict { strict_tag } else { hint_tag });
        }
    }
    radix_sort(&mut keys, bits);
    let tag_mask = (1u64 << tag_bits) - 1;
    let keys: Vec<(u64, u64)> = keys.iter().map(|&v| (v >> tag_bits, v & tag_mask)).collect();
    let [_, value, ti, tj] = p.order;
    let mut tree = PrefixMin::new(p.range[ti] as usize + 1, p.range[tj] as usize + 1);
    let mut swept: Vec<[u64; 4]> = Vec::new(); // the boxes in the tree
    let mut recent: Option<usize> = None; // the last dominator found: neighbours share one
    let mut kept = Vec::new();
    let mut s = 0;
    while s < keys.len() {
        let key = keys[s].0;
        let mut e = s + 1;
        while e < keys.len() && keys[e].0 == key {
            e += 1;
        }
        let o = p.unpack(key);
        // Every box in the tree is another box, earlier in lexicographic order.
        let covers = |a: &[u64; 4]| (0..4).all(|d| a[d] <= o[d]);
        let mut dominated = recent.is_some_and(|r| covers(&swept[r]));
        if !dominated {
            let m = tree.min(o[ti] as usize, o[tj] as usize);
            if m != u64::MAX && m >> 32 <= o[value] {
                dominated = true;
                recent = Some((m & 0xffff_ffff) as usize);
            }
        }
        if !dominated {
            // Its dominators go in; a strict hint's box too (it stands for the hint).
            tree.insert(o[ti] as usize, o[tj] as usize, (o[value] << 32) | swept.len() as u64);
            swept.push(o);
            let run = &keys[s..e];
            if !run.iter().any(|&(_, t)| t == strict_tag) {
                let least = run
                    .iter()
                    .filter(|&&(_, t)| t < hint_tag)
                    .map(|&(_, t)| t as usize)
                    .reduce(|a, b| if before(b, a) { b } else { a });
                kept.extend(least);
            }
        }
        s = e;
    }
    Some(kept)
}

/// Sorts `v` by its low `bits` bits (the rest are zero): LSD radix, [`DIGIT`] bits a pass.
fn radix_sort(v: &mut Vec<u64>, bits: u32) {
    let mut tmp = vec![0u64; v.len()];
    let mut shift = 0;
    while shift < bits {
        let mut at = [0usize; 1 << DIGIT];
        let digit = |x: u64| ((x >> shift) & ((1 << DIGIT) - 1)) as usize;
        for &x in v.iter() {
            at[digit(x)] += 1;
        }
        let mut sum = 0;
        for c in at.iter_mut() {
            (*c, sum) = (sum, sum + *c);
        }
        for &x in v.iter() {
            let d = digit(x);
            tmp[at[d]] = x;
            at[d] += 1;
        }
        std::mem::swap(v, &mut tmp);
        shift += DIGIT;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefix_minima_are_the_brute_force_ones() {
        let mut t = PrefixMin::new(7, 5);
        let mut pts = Vec::new();
        let mut x = 12345u64;
        for v in 0..40u64 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let (i, j) = ((x >> 33) as usize % 7, (x >> 45) as usize % 5);
            let w = (x >> 20) % 100 + v;
            t.insert(i, j, w);
            pts.push((i, j, w));
            for qi in 0..7 {
                for qj in 0..5 {
                    let want = pts.iter().filter(|p| p.0 <= qi && p.1 <= qj).map(|p| p.2).min();
                    assert_eq!(t.min(qi, qj), want.unwrap_or(u64::MAX));
                }
            }
        }
    }

    #[test]
    fn the_radix_sort_sorts() {
        let mut x = 99u64;
        for bits in [1, 11, 12, 40, 64] {
            let mut v: Vec<u64> = (0..3000)
                .map(|_| {
                    x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    if bits == 64 {
                        x
                    } else {
                        x & ((1 << bits) - 1)
                    }
                })
                .collect();
            let mut want = v.clone();
            want.sort_unstable();
            radix_sort(&mut v, bits);
            assert_eq!(v, want);
        }
    }

    #[test]
    fn keys_round_trip_and_order_as_the_boxes() {
        let boxes =
            [[3.0, -2.0, 7.0, 0.0], [3.0, -1.0, 0.0, 9.0], [-4.0, 5.0, 7.0, 1.0], [3.0, -2.0, 7.0, 0.0]];
        let p = Packing::new(&boxes).unwrap();
        let off = |b: &[f64; 4]| -> [u64; 4] { std::array::from_fn(|d| (b[d] - p.min[d]) as u64) };
        for a in &boxes {
            assert_eq!(p.unpack(p.pack(off(a))), off(a));
            for b in &boxes {
                // Lexicographic in the packing's axis order: a dominator sorts first.
                let lex = p.order.map(|d| off(a)[d]).cmp(&p.order.map(|d| off(b)[d]));
                assert_eq!(p.pack(off(a)).cmp(&p.pack(off(b))), lex);
            }
        }
        assert!(Packing::new(&[[0.0; 4], [1e13, 0.0, 0.0, 0.0]]).is_none()); // too wide
    }
}
