//! Several dense blocks of one polygon in one call, reduced as the sweep's default reducers
//! reduce them: the valid counts, the summaries, the best K pairs and the ε-archive.
//!
//! Each block is [`dense_block`] on its own rows, as the one-block call runs it; what the
//! Python reducers then did per block and merged (opah.engine.reducers: counts, MetricSummary,
//! BestPairs, EpsilonFront) is done here over the chunk. The merges are exact, so the chunk's
//! partials merge to the bits the blocks' partials merge to: counts and histograms add, min
//! and max are taken, the best K under (OP_sum, sample) is the best K of the blocks' best K,
//! the archive of the blocks' archives is the archive of their union. Only the sums are kept
//! per block (each block's correctly rounded sum is part of the result's definition): the
//! caller adds them exactly.

use std::cmp::Ordering;

use crate::cancel::Cancel;
use crate::curve::polygon::Polygon;
use crate::dense_block::{dense_block, metric_column, metric_row, ArchiveSpec, Cells, DenseBlock};
use crate::dense_block::{DenseBlockInput, OpTerm, OBJECTIVES};
use crate::error::Result;
use crate::reduce::{epsilon_archive, ArchiveInput, Stats};
use crate::scene::clearance::BatchOptions;
use crate::scene::obstacles::Scene;

/// One block of a chunk: its 2n rows (the n pairs' first curves, then their partners') and
/// the n pairs' sample indices.
pub struct ChunkBlock<'a> {
    pub shapes: &'a [[f64; 3]],
    pub samples: &'a [i64],
}

/// The ε-archive's box origin, widths and hint boxes (opah.engine.reducers.epsilon).
#[derive(Clone, Copy)]
pub struct ChunkArchive<'a> {
    pub lo: [f64; 4],
    pub widths: [f64; 4],
    pub hint: &'a [[f64; 4]],
}

/// What one call evaluates and reduces: blocks of polygon `polygon_index`.
pub struct DenseChunkInput<'a> {
    pub polygon: &'a Polygon,
    pub polygon_index: i64,
    pub blocks: &'a [ChunkBlock<'a>],
    pub cells: Option<Cells<'a>>,
    pub scene: &'a Scene,
    pub clearance: BatchOptions,
    pub op: &'a [OpTerm],
    pub summary: bool,
    /// K of the best pairs (0: none kept).
    pub best: usize,
    pub archive: Option<ChunkArchive<'a>>,
}

/// A valid pair: its sample, both curves' λ, metrics (opah.METRICS order) and OP.
#[derive(Debug, Clone, PartialEq)]
pub struct BestPair {
    pub sample: i64,
    pub shape: [[f64; 3]; 2],
    pub metrics: [[f64; 6]; 2],
    pub op: [f64; 2],
}

impl BestPair {
    fn op_sum(&self) -> f64 {
        self.op[0] + self.op[1]
    }
}

/// A curve the archive keeps: sample, side (0: r(λ), 1: r(λ*)), objectives (O_J, O_κ, O_d,
/// O_L) and λ.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchiveCurve {
    pub sample: i64,
    pub side: i64,
    pub objectives: [f64; 4],
    pub shape: [f64; 3],
}

/// The chunk's reductions.
#[derive(Debug, Default)]
pub struct DenseChunk {
    /// Curves, valid curves, valid pairs.
    pub counts: [i64; 3],
    /// With `summary`: the seven summaries (metrics, then OP) over the chunk's valid curves;
    /// their `sum` is None, the sums are in `block_sums`.
    pub stats: Vec<Stats>,
    /// Per block, the seven correctly rounded sums of its valid curves (None: the block had
    /// none finite; or an intermediate overflow, then `overflow`).
    pub block_sums: Vec<[Option<f64>; 7]>,
    pub overflow: bool,
    /// The best K valid pairs by (OP_sum, NaN last; sample).
    pub best: Vec<BestPair>,
    /// The ε-archive of the chunk's valid curves with finite objectives, by (sample, side).
    pub archive: Vec<ArchiveCurve>,
}

/// The best pairs' order on (OP_sum, sample): OP_sum ascending, NaN last (numpy's sort; −0
/// and +0 tie), then the sample.
fn best_order(x: f64, a: i64, y: f64, b: i64) -> Ordering {
    let by_sum = match (x.is_nan(), y.is_nan()) {
        (false, false) => x.partial_cmp(&y).expect("not NaN"),
        (nx, ny) => nx.cmp(&ny),
    };
    by_sum.then(a.cmp(&b))
}

/// Sorts `items` by `key` under [`best_order`] and keeps the first `k`.
fn keep_best<T>(items: &mut Vec<T>, k: usize, key: impl Fn(&T) -> (f64, i64)) {
    let cmp = |a: &T, b: &T| {
        let ((x, i), (y, j)) = (key(a), key(b));
        best_order(x, i, y, j)
    };
    if items.len() > k && k > 0 {
        items.select_nth_unstable_by(k - 1, cmp);
    }
    items.truncate(k);
    items.sort_unstable_by(cmp);
}

/// Adds the histogram `b` into `a` (both by id ascending).
fn merge_histograms(a: &[(i64, i64)], b: &[(i64, i64)]) -> Vec<(i64, i64)> {
    let mut out = Vec::with_capacity(a.len().max(b.len()));
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let next = match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if x.0 == y.0 => {
                (i, j) = (i + 1, j + 1);
                (x.0, x.1 + y.1)
            }
            (Some(x), Some(y)) if x.0 < y.0 => {
                i += 1;
                *x
            }
            (Some(x), None) => {
                i += 1;
                *x
            }
            (_, Some(y)) => {
                j += 1;
                *y
            }
            (None, None) => unreachable!("the loop's condition"),
        };
        out.push(next);
    }
    out
}

/// `b` added into `a` as MetricStats.merge does (the sum left out: None).
fn merge_stats(a: &mut Stats, b: &Stats) {
    a.nonfinite += b.nonfinite;
    if b.count == 0 {
        return;
    }
    if a.count == 0 {
        *a = Stats { nonfinite: a.nonfinite, sum: None, ..b.clone() };
        return;
    }
    a.count += b.count;
    a.min = a.min.min(b.min);
    a.max = a.max.max(b.max);
    a.zeros += b.zeros;
    a.negatives += b.negatives;
    a.histogram = merge_histograms(&a.histogram, &b.histogram);
}

/// The index of valid row `r` in `out.rows` (ascending), if valid.
fn at(out: &DenseBlock, r: usize) -> Option<usize> {
    out.rows.binary_search(&r).ok()
}

/// Adds block `block`'s reductions to `acc`.
fn reduce_block(acc: &mut DenseChunk, block: &ChunkBlock<'_>, out: &DenseBlock, k: usize) {
    let n = block.samples.len();
    // (OP_sum, sample, row, its index in out.rows, its partner's) of every valid pair.
    let mut pairs = Vec::new();
    for (i, &r) in out.rows.iter().enumerate().take_while(|&(_, &r)| r < n) {
        if let Some(j) = at(out, r + n) {
            pairs.push((out.op[i] + out.op[j], block.samples[r], r, i, j));
        }
    }
    acc.counts[0] += 2 * n as i64;
    acc.counts[1] += out.rows.len() as i64;
    acc.counts[2] += pairs.len() as i64;
    if k > 0 {
        keep_best(&mut pairs, k, |p| (p.0, p.1));
        acc.best.extend(pairs.iter().map(|&(_, sample, r, i, j)| BestPair {
            sample,
            shape: [block.shapes[r], block.shapes[r + n]],
            metrics: [metric_row(&out.metrics[i]), metric_row(&out.metrics[j])],
            op: [out.op[i], out.op[j]],
        }));
        keep_best(&mut acc.best, k, |p| (p.op_sum(), p.sample));
    }
    if !out.stats.is_empty() {
        let mut sums = [None; 7];
        for (c, s) in out.stats.iter().enumerate() {
            if s.count > 0 {
                sums[c] = s.sum;
                acc.overflow |= s.sum.is_none();
            }
        }
        acc.block_sums.push(sums);
        if acc.stats.is_empty() {
            acc.stats = out.stats.iter().map(|s| Stats { sum: None, ..s.clone() }).collect();
        } else {
            acc.stats.iter_mut().zip(&out.stats).for_each(|(a, b)| merge_stats(a, b));
        }
    }
    for &kept in &out.archive {
        let i = at(out, kept).expect("the archive keeps valid rows");
        acc.archive.push(ArchiveCurve {
            sample: block.samples[kept % n],
            side: (kept / n) as i64,
            objectives: OBJECTIVES.map(|c| metric_column(&out.metrics[i], c)),
            shape: block.shapes[kept],
        });
    }
}

/// The archive of `curves` (the blocks' archives, one polygon) under `a`, by (sample, side).
fn merge_archives(curves: Vec<ArchiveCurve>, polygon: i64, a: &ChunkArchive<'_>) -> Vec<ArchiveCurve> {
    let objectives: Vec<[f64; 4]> = curves.iter().map(|c| c.objectives).collect();
    let sample: Vec<i64> = curves.iter().map(|c| c.sample).collect();
    let side: Vec<i64> = curves.iter().map(|c| c.side).collect();
    let polygons = vec![polygon; curves.len()];
    let input = ArchiveInput {
        objectives: &objectives,
        polygon: &polygons,
        sample: &sample,
        side: &side,
        lo: a.lo,
        widths: a.widths,
    };
    epsilon_archive(&input, a.hint).into_iter().map(|i| curves[i].clone()).collect()
}

/// Evaluates and reduces a chunk (see the module's docs). `cancel` is polled per chunk of
/// samples within each block, and between blocks.
pub fn dense_chunk(input: &DenseChunkInput<'_>, cancel: &Cancel) -> Result<DenseChunk> {
    let mut acc = DenseChunk::default();
    for block in input.blocks {
        cancel.check()?;
        let archive = input.archive.map(|a| ArchiveSpec {
            polygon: input.polygon_index,
            samples: block.samples,
            lo: a.lo,
            widths: a.widths,
            hint: a.hint,
        });
        let one = DenseBlockInput {
            polygon: input.polygon,
            shapes: block.shapes,
            cells: input.cells.clone(),
            scene: input.scene,
            clearance: input.clearance,
            op: input.op,
            summary: input.summary,
            archive,
        };
        let out = dense_block(&one, cancel)?;
        reduce_block(&mut acc, block, &out, input.best);
    }
    if let Some(a) = &input.archive {
        if input.blocks.len() > 1 && !acc.archive.is_empty() {
            acc.archive = merge_archives(std::mem::take(&mut acc.archive), input.polygon_index, a);
        }
    }
    Ok(acc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::shape::Domain;
    use crate::reduce::segment_stats;
    use crate::scene::clearance::batch_clearance_cancellable;
    use crate::scene::obstacles::Obstacle;

    /// The reductions over the union of the blocks, computed from each block's dense_block
    /// output directly: what the chunk's must equal.
    #[test]
    fn is_the_union_of_its_blocks() {
        let p = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let scene = Scene::new(vec![Obstacle::Sphere { center: [2.0, 2.0, 0.5], radius: 0.3 }]).unwrap();
        let sizes = [120usize, 120, 37];
        let mut all: Vec<Vec<[f64; 3]>> = Vec::new();
        let mut samples: Vec<Vec<i64>> = Vec::new();
        let mut seed = 7u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (b, &n) in sizes.iter().enumerate() {
            all.push((0..2 * n).map(|_| [next() * 2.0 - 1.0, next(), next()]).collect());
            samples.push((0..n as i64).map(|i| 120 * b as i64 + i).collect());
        }
        let free = BatchOptions { domain: Domain::Any, ..Default::default() };
        let mut c = batch_clearance_cancellable(&p, &all[0], &scene, free, &Cancel::new()).unwrap();
        c.sort_by(f64::total_cmp);
        let opt = BatchOptions { margin: Some(c[c.len() / 3]), ..free };
        let terms = [
            OpTerm { column: 2, scale: Some(0.5), weight: 0.25 },
            OpTerm { column: 1, scale: None, weight: 0.5 },
            OpTerm { column: 0, scale: Some(0.7), weight: 0.25 },
        ];
        let hint = [[1e9, 1e9, 1e9, 1e9]];
        let archive = ChunkArchive { lo: [0.0; 4], widths: [0.5, 0.5, 0.05, 0.05], hint: &hint };
        let blocks: Vec<ChunkBlock> =
            all.iter().zip(&samples).map(|(s, t)| ChunkBlock { shapes: s, samples: t }).collect();
        let k = 25;
        let input = DenseChunkInput {
            polygon: &p,
            polygon_index: 4,
            blocks: &blocks,
            cells: None,
            scene: &scene,
            clearance: opt,
            op: &terms,
            summary: true,
            best: k,
            archive: Some(archive),
        };
        let got = dense_chunk(&input, &Cancel::new()).unwrap();
        // The union, block by block.
        let (mut counts, mut pairs, mut curves) = ([0i64; 3], Vec::new(), Vec::new());
        let mut columns = vec![Vec::new(); 7];
        for (b, block) in blocks.iter().enumerate() {
            let n = block.samples.len();
            let one = DenseBlockInput {
                polygon: &p,
                shapes: block.shapes,
                cells: None,
                scene: &scene,
                clearance: opt,
                op: &terms,
                summary: true,
                archive: None,
            };
            let out = dense_block(&one, &Cancel::new()).unwrap();
            assert_eq!(
                got.block_sums[b].map(|s| s.unwrap()),
                std::array::from_fn(|c| out.stats[c].sum.unwrap())
            );
            counts[0] += 2 * n as i64;
            counts[1] += out.rows.len() as i64;
            for (i, &r) in out.rows.iter().enumerate() {
                let row = metric_row(&out.metrics[i]);
                (0..6).for_each(|c| columns[c].push(row[c]));
                columns[6].push(out.op[i]);
                curves.push((OBJECTIVES.map(|c| row[c]), block.samples[r % n], (r / n) as i64));
                if let (true, Some(j)) = (r < n, out.rows.iter().position(|&x| x == r + n)) {
                    counts[2] += 1;
                    let op = [out.op[i], out.op[j]];
                    pairs.push((op[0] + op[1], block.samples[r], op));
                }
            }
        }
        assert_eq!(got.counts, counts);
        assert!(counts[1] > 0 && counts[1] < counts[0] && counts[2] > k as i64, "{counts:?}");
        for (c, values) in columns.iter().enumerate() {
            assert_eq!(got.stats[c], Stats { sum: None, ..segment_stats(values) });
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let want: Vec<(i64, [f64; 2])> = pairs.iter().take(k).map(|p| (p.1, p.2)).collect();
        let best: Vec<(i64, [f64; 2])> = got.best.iter().map(|p| (p.sample, p.op)).collect();
        assert_eq!(best, want);
        let objectives: Vec<[f64; 4]> = curves.iter().map(|c| c.0).collect();
        let sample: Vec<i64> = curves.iter().map(|c| c.1).collect();
        let side: Vec<i64> = curves.iter().map(|c| c.2).collect();
        let polygon = vec![4; curves.len()];
        let union = ArchiveInput {
            objectives: &objectives,
            polygon: &polygon,
            sample: &sample,
            side: &side,
            lo: archive.lo,
            widths: archive.widths,
        };
        let kept: Vec<(i64, i64)> =
            epsilon_archive(&union, &hint).into_iter().map(|i| (sample[i], side[i])).collect();
        let arch: Vec<(i64, i64)> = got.archive.iter().map(|c| (c.sample, c.side)).collect();
        assert!(kept.len() > 1);
        assert_eq!(arch, kept);
    }

    #[test]
    fn the_best_order_is_numpys() {
        assert_eq!(best_order(-0.0, 2, 0.0, 1), Ordering::Greater); // −0 and +0 tie: by sample
        assert_eq!(best_order(f64::NAN, 1, 5.0, 2), Ordering::Greater);
        assert_eq!(best_order(f64::NAN, 1, f64::NAN, 2), Ordering::Less);
        assert_eq!(best_order(1.0, 9, 2.0, 1), Ordering::Less);
        let mut v = vec![(3.0, 1), (f64::NAN, 0), (1.0, 5), (1.0, 2), (-1.0, 7)];
        keep_best(&mut v, 3, |x| *x);
        assert_eq!(v, vec![(-1.0, 7), (1.0, 2), (1.0, 5)]);
        assert_eq!(
            merge_histograms(&[(1, 2), (4, 1)], &[(0, 1), (4, 3), (9, 1)]),
            vec![(0, 1), (1, 2), (4, 4), (9, 1)]
        );
    }
}
