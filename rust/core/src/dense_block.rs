//! One dense block of a sweep in one call: the certified margin check, the metrics and OP of
//! the valid curves, their summaries and their ε-dominance archive.
//!
//! A sweep block that reduces every valid curve (opah.engine.block.BlockData with the
//! "summary" or "pareto" reducer) used to walk its samples once per stage, each stage a core
//! call with its own arrays built in Python. Here the stages run back to back on the same
//! rows, and each is the function the separate calls ran, on the same inputs: every value is
//! bitwise what those calls give (the Python tests compare the two paths).

use crate::cancel::Cancel;
use crate::cells::{lookup, CellGrid};
use crate::curve::metrics::{batch_metrics_with, AccuracyTier};
use crate::curve::polygon::Polygon;
use crate::curve::Metrics;
use crate::error::Result;
use crate::reduce::{batch_segment_stats, epsilon_archive, ArchiveInput, Stats};
use crate::scene::clearance::{batch_clearance_cancellable, BatchOptions};
use crate::scene::obstacles::Scene;

/// Certified λ-cells (opah.engine.cells.ClearCells): rows in a decided cell take its value.
#[derive(Clone)]
pub struct Cells<'a> {
    pub grid: CellGrid,
    /// One verdict per cell: 0 undecided, 1 clear, 2 blocked.
    pub verdict: &'a [i8],
    pub clear_value: f64,
    pub blocked_value: f64,
}

/// One weighted term of OP: metric column `column` (an index of [`metric_column`]), times
/// `scale` when the objective normalises (None: raw), times `weight`.
#[derive(Clone, Copy, Debug)]
pub struct OpTerm {
    pub column: usize,
    pub scale: Option<f64>,
    pub weight: f64,
}

/// The ε-archive's parameters (opah.engine.reducers.epsilon.EpsilonFront).
pub struct ArchiveSpec<'a> {
    /// The polygon every row belongs to.
    pub polygon: i64,
    /// (n,) the sample index of each pair; rows are the n pairs' first curves, then their
    /// partners' (side 1).
    pub samples: &'a [i64],
    pub lo: [f64; 4],
    pub widths: [f64; 4],
    pub hint: &'a [[f64; 4]],
}

/// What one call evaluates for a block of 2n curves (rows: side 0's n, then side 1's n).
pub struct DenseBlockInput<'a> {
    pub polygon: &'a Polygon,
    pub shapes: &'a [[f64; 3]],
    pub cells: Option<Cells<'a>>,
    pub scene: &'a Scene,
    /// The margin check's options (margin set; the domain every λ is checked against).
    pub clearance: BatchOptions,
    pub op: &'a [OpTerm],
    /// The summaries of the six metrics and OP over the valid curves.
    pub summary: bool,
    pub archive: Option<ArchiveSpec<'a>>,
}

/// The result: per row the margin pass's value, and for the valid rows (ascending) their
/// metrics and OP.
pub struct DenseBlock {
    /// (2n,) as opah.batch_clearance with the margin, or a decided cell's value.
    pub clearance: Vec<f64>,
    /// The valid rows (clearance ≥ margin), ascending.
    pub rows: Vec<usize>,
    pub metrics: Vec<Metrics>,
    pub op: Vec<f64>,
    /// With `summary`: seven [`Stats`] (the metrics in [`metric_column`] order, then OP)
    /// over the valid rows in order.
    pub stats: Vec<Stats>,
    /// With an archive: the rows it keeps (valid, finite objectives), by (sample, side).
    pub archive: Vec<usize>,
}

/// The metrics of `m` in the order of opah.METRICS.
#[inline]
pub fn metric_row(m: &Metrics) -> [f64; 6] {
    [m.length, m.curvature_energy, m.jerk_energy, m.mean_curvature, m.mean_abs_torsion, m.distance_objective]
}

/// Metric column `c` (< 6) of `m`, in the order of opah.METRICS (a match, not an indexed
/// array: this runs per curve and term).
#[inline]
pub fn metric_column(m: &Metrics, c: usize) -> f64 {
    match c {
        0 => m.length,
        1 => m.curvature_energy,
        2 => m.jerk_energy,
        3 => m.mean_curvature,
        4 => m.mean_abs_torsion,
        5 => m.distance_objective,
        _ => panic!("metric column {c} of 6"),
    }
}

/// The archive's objectives (O_J, O_κ, O_d, O_L) as metric columns.
pub const OBJECTIVES: [usize; 4] = [2, 1, 5, 0];

/// OP of one curve as opah.objectives.Objective.op computes a batch's rows: the terms in two
/// lanes (even-indexed, odd-indexed), each summed in order, then added.
pub fn op_of(m: &Metrics, terms: &[OpTerm]) -> f64 {
    let mut lanes = [0.0f64; 2];
    for (j, t) in terms.iter().enumerate() {
        let raw = metric_column(m, t.column);
        let part = t.scale.map_or(raw, |s| raw * s) * t.weight;
        lanes[j % 2] = if j < 2 { part } else { lanes[j % 2] + part };
    }
    lanes[0] + lanes[1]
}

/// Evaluates a dense block (see the module's docs). `cancel` is polled per chunk of samples.
pub fn dense_block(input: &DenseBlockInput<'_>, cancel: &Cancel) -> Result<DenseBlock> {
    let (p, shapes, opt) = (input.polygon, input.shapes, input.clearance);
    let margin = opt.margin.unwrap_or(f64::NEG_INFINITY);
    let clearance = match &input.cells {
        None => batch_clearance_cancellable(p, shapes, input.scene, opt, cancel)?,
        Some(c) => {
            let verdict = lookup(&c.grid, c.verdict, 0, shapes)?;
            let mut out: Vec<f64> =
                verdict.iter().map(|&v| if v == 1 { c.clear_value } else { c.blocked_value }).collect();
            let rest: Vec<usize> = (0..shapes.len()).filter(|&i| verdict[i] == 0).collect();
            if !rest.is_empty() {
                let sub: Vec<[f64; 3]> = rest.iter().map(|&i| shapes[i]).collect();
                let got = batch_clearance_cancellable(p, &sub, input.scene, opt, cancel)?;
                for (&i, v) in rest.iter().zip(got) {
                    out[i] = v;
                }
            }
            out
        }
    };
    let rows: Vec<usize> = (0..shapes.len()).filter(|&i| clearance[i] >= margin).collect();
    let sub: Vec<[f64; 3]> = rows.iter().map(|&i| shapes[i]).collect();
    let metrics = batch_metrics_with(p, &sub, opt.domain, AccuracyTier::Default, cancel)?;
    let op: Vec<f64> = metrics.iter().map(|m| op_of(m, input.op)).collect();
    // The summaries (parallel over their rows) and the archive (one thread) side by side.
    let (stats, archive) = rayon::join(
        || {
            if input.summary {
                let nv = rows.len();
                let mut values = Vec::with_capacity(7 * nv);
                for c in 0..6 {
                    values.extend(metrics.iter().map(|m| metric_column(m, c)));
                }
                values.extend_from_slice(&op);
                batch_segment_stats(&values, 7, &[0, nv])
            } else {
                Vec::new()
            }
        },
        || match &input.archive {
            None => Vec::new(),
            Some(a) => {
                let n = shapes.len() / 2;
                let mut objectives = Vec::with_capacity(rows.len());
                let (mut sample, mut side, mut at) = (Vec::new(), Vec::new(), Vec::new());
                for (m, &r) in metrics.iter().zip(&rows) {
                    let f = OBJECTIVES.map(|c| metric_column(m, c));
                    if f.iter().all(|v| v.is_finite()) {
                        objectives.push(f);
                        sample.push(a.samples[r % n]);
                        side.push((r / n) as i64);
                        at.push(r);
                    }
                }
                let polygon = vec![a.polygon; at.len()];
                let arch = ArchiveInput {
                    objectives: &objectives,
                    polygon: &polygon,
                    sample: &sample,
                    side: &side,
                    lo: a.lo,
                    widths: a.widths,
                };
                if at.is_empty() {
                    Vec::new()
                } else {
                    epsilon_archive(&arch, a.hint).into_iter().map(|k| at[k]).collect()
                }
            }
        },
    );
    Ok(DenseBlock { clearance, rows, metrics, op, stats, archive })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::metrics::batch_metrics;
    use crate::curve::shape::Domain;
    use crate::reduce::segment_stats;
    use crate::scene::obstacles::Obstacle;

    #[test]
    fn is_the_separate_stages_back_to_back() {
        let p = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let scene = Scene::new(vec![Obstacle::Sphere { center: [2.0, 2.0, 0.5], radius: 0.3 }]).unwrap();
        let n = 200;
        let shapes: Vec<[f64; 3]> =
            (0..2 * n).map(|i| [0.004 * i as f64, 0.5 + 0.001 * i as f64, 0.9 - 0.002 * i as f64]).collect();
        // The margin at the median clearance: about half the curves are valid.
        let free = BatchOptions { domain: Domain::Any, ..Default::default() };
        let mut c = batch_clearance_cancellable(&p, &shapes, &scene, free, &Cancel::new()).unwrap();
        c.sort_by(f64::total_cmp);
        let margin = c[n];
        let opt = BatchOptions { margin: Some(margin), ..free };
        let terms = [
            OpTerm { column: 2, scale: Some(0.5), weight: 0.25 },
            OpTerm { column: 1, scale: Some(2.0), weight: 0.25 },
            OpTerm { column: 5, scale: Some(0.7), weight: 0.25 },
            OpTerm { column: 0, scale: Some(0.7), weight: 0.25 },
        ];
        let samples: Vec<i64> = (0..n as i64).collect();
        let input = DenseBlockInput {
            polygon: &p,
            shapes: &shapes,
            cells: None,
            scene: &scene,
            clearance: opt,
            op: &terms,
            summary: true,
            archive: Some(ArchiveSpec {
                polygon: 3,
                samples: &samples,
                lo: [0.0; 4],
                widths: [0.1; 4],
                hint: &[],
            }),
        };
        let got = dense_block(&input, &Cancel::new()).unwrap();
        let clear = batch_clearance_cancellable(&p, &shapes, &scene, opt, &Cancel::new()).unwrap();
        assert_eq!(got.clearance, clear);
        let rows: Vec<usize> = (0..2 * n).filter(|&i| clear[i] >= margin).collect();
        assert!(!rows.is_empty() && rows.len() < 2 * n, "some valid, some not");
        assert_eq!(got.rows, rows);
        let sub: Vec<[f64; 3]> = rows.iter().map(|&i| shapes[i]).collect();
        let met = batch_metrics(&p, &sub, Domain::Any).unwrap();
        assert_eq!(got.metrics, met);
        for (m, &o) in met.iter().zip(&got.op) {
            let want = (m.jerk_energy * 0.5 * 0.25 + m.distance_objective * 0.7 * 0.25)
                + (m.curvature_energy * 2.0 * 0.25 + m.length * 0.7 * 0.25);
            assert_eq!(o.to_bits(), want.to_bits());
        }
        let lengths: Vec<f64> = met.iter().map(|m| m.length).collect();
        assert_eq!(got.stats[0], segment_stats(&lengths));
        assert_eq!(got.stats[6], segment_stats(&got.op));
        assert!(!got.archive.is_empty());
        assert!(got.archive.iter().all(|r| rows.contains(r)));
    }
}
