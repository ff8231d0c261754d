//! One batch over many λ on one polygon: the metrics and, with a scene, the clearance.
//!
//! This is the one core call behind `opah.batch_metrics(..., scene=...)`: it joins the curve
//! concept (metrics) and the scene concept (clearance), so neither depends on the other and the
//! binding stays a thin conversion layer.

use crate::cancel::Cancel;
use crate::curve::metrics::engine::MetricsWorkspace;
use crate::curve::metrics::{batch_metrics_with, AccuracyTier};
use crate::curve::metrics::{check_shapes, metrics_chunk_in};
use crate::curve::polygon::Polygon;
use crate::curve::shape::Domain;
use crate::curve::Metrics;
use crate::error::Result;
use crate::scene::clearance::{batch_clearance_cancellable, BatchOptions, ClearanceRuns, RunScratch, CHUNK};
use crate::scene::obstacles::Scene;

/// The result of [`batch_evaluate`]: one entry per λ row, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    pub metrics: Vec<Metrics>,
    /// With a scene: the clearance of each curve, as [`batch_clearance_cancellable`] returns it.
    pub clearance: Option<Vec<f64>>,
}

/// Metrics of every curve r(·; λ_s) on `polygon` at the accuracy `tier` and, given `scene`
/// with its options, their clearance. Every λ is checked against `domain` (the options' domain is overridden by it).
/// Bitwise the same for any number of threads; `cancel` is polled once per chunk of samples.
pub fn batch_evaluate(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    domain: Domain,
    tier: AccuracyTier,
    scene: Option<(&Scene, BatchOptions)>,
    cancel: &Cancel,
) -> Result<Evaluated> {
    let metrics = batch_metrics_with(polygon, shapes, domain, tier, cancel)?;
    let clearance = match scene {
        Some((s, opt)) => {
            Some(batch_clearance_cancellable(polygon, shapes, s, BatchOptions { domain, ..opt }, cancel)?)
        }
        None => None,
    };
    Ok(Evaluated { metrics, clearance })
}

/// Runs of consecutive equal entries of `index`: (polygon, first row, end row).
fn runs(index: &[usize]) -> Vec<(usize, usize, usize)> {
    let mut out: Vec<(usize, usize, usize)> = Vec::new();
    for (i, &k) in index.iter().enumerate() {
        match out.last_mut() {
            Some(r) if r.0 == k => r.2 = i + 1,
            _ => out.push((k, i, i + 1)),
        }
    }
    out
}

/// [`batch_evaluate`] over many polygons: row i of `shapes` is a curve on
/// `polygons[index[i]]` (every index < polygons.len()). Consecutive rows of one polygon form a
/// run, cut into chunks of at most [`CHUNK`] rows as [`batch_evaluate`]'s batches cut it;
/// chunks are evaluated in parallel, each thread in one workspace of its own for all of its
/// chunks (runs of a few rows each would otherwise set one up per run), so every curve's
/// values are the ones a call on its own polygon gives. `metrics` false skips the metrics
/// (then `Evaluated::metrics` is empty): the clearance alone. `cancel` is polled per chunk.
#[allow(clippy::too_many_arguments)]
pub fn batch_evaluate_runs(
    polygons: &[Polygon],
    index: &[usize],
    shapes: &[[f64; 3]],
    domain: Domain,
    tier: AccuracyTier,
    scene: Option<(&Scene, BatchOptions)>,
    metrics: bool,
    cancel: &Cancel,
) -> Result<Evaluated> {
    use rayon::prelude::*;
    check_shapes(shapes, domain)?;
    let clear = scene.map(|(s, opt)| ClearanceRuns::new(opt).map(|c| (s, c))).transpose()?;
    let acc = tier.accuracy();
    let n = shapes.len();
    let mut met = vec![Metrics::default(); if metrics { n } else { 0 }];
    let mut values = clear.map(|_| vec![0.0; n]);
    // Each chunk with its rows' outputs (disjoint slices, in row order).
    let mut jobs = Vec::new();
    let (mut met_rest, mut val_rest) = (met.as_mut_slice(), values.as_deref_mut());
    for (k, a, b) in runs(index) {
        for lo in (a..b).step_by(CHUNK) {
            let len = CHUNK.min(b - lo);
            let m = if metrics {
                let (head, tail) = std::mem::take(&mut met_rest).split_at_mut(len);
                met_rest = tail;
                Some(head)
            } else {
                None
            };
            let v = val_rest.take().map(|rest| {
                let (head, tail) = rest.split_at_mut(len);
                val_rest = Some(tail);
                head
            });
            jobs.push((k, lo, len, m, v));
        }
    }
    jobs.into_par_iter().try_for_each_init(
        || (MetricsWorkspace::new(acc.max_intervals), RunScratch::default()),
        |(mws, scratch), (k, lo, len, m, v)| {
            cancel.check()?;
            let (p, rows) = (&polygons[k], &shapes[lo..lo + len]);
            if let Some(m) = m {
                metrics_chunk_in(p, rows, m, &acc, mws);
            }
            if let (Some(v), Some((s, c))) = (v, clear) {
                c.chunk(p, rows, v, s, scratch)?;
            }
            Ok(())
        },
    )?;
    Ok(Evaluated { metrics: met, clearance: values })
}

/// The closed-form jerk energy of every curve of `shapes`, row i on `polygons[index[i]]`
/// (as `curve::batch_jerk_energy` on each polygon), the runs of one polygon in parallel.
pub fn batch_jerk_runs(
    polygons: &[Polygon],
    index: &[usize],
    shapes: &[[f64; 3]],
    domain: Domain,
) -> Result<Vec<f64>> {
    use rayon::prelude::*;
    let parts: Vec<Vec<f64>> = runs(index)
        .into_par_iter()
        .map(|(k, a, b)| crate::curve::batch_jerk_energy(&polygons[k], &shapes[a..b], domain))
        .collect::<Result<_>>()?;
    Ok(parts.concat())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::clearance::batch_clearance;
    use crate::scene::obstacles::Obstacle;

    #[test]
    fn is_the_two_batches_side_by_side() {
        let p = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let scene = Scene::new(vec![Obstacle::Sphere { center: [2.0, 3.0, 0.5], radius: 0.5 }]).unwrap();
        let shapes: Vec<[f64; 3]> = (0..300).map(|i| [0.003 * i as f64, 0.5, 0.002 * i as f64]).collect();
        let opt = BatchOptions { margin: Some(0.2), ..Default::default() };
        let got = batch_evaluate(
            &p,
            &shapes,
            Domain::Nonnegative,
            AccuracyTier::Default,
            Some((&scene, opt)),
            &Cancel::new(),
        )
        .unwrap();
        assert_eq!(
            got.metrics,
            crate::curve::metrics::batch_metrics(&p, &shapes, Domain::Nonnegative).unwrap()
        );
        assert_eq!(got.clearance.unwrap(), batch_clearance(&p, &shapes, &scene, opt).unwrap());
        let none = batch_evaluate(&p, &shapes, Domain::Nonnegative, AccuracyTier::Fast, None, &Cancel::new())
            .unwrap();
        assert!(none.clearance.is_none());
        let fast = crate::curve::metrics::batch_metrics_with(
            &p,
            &shapes,
            Domain::Nonnegative,
            AccuracyTier::Fast,
            &Cancel::new(),
        );
        assert_eq!(none.metrics, fast.unwrap());
    }

    #[test]
    fn runs_over_many_polygons_are_each_polygons_own_batch() {
        let a = Polygon::new(&[0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.], 3).unwrap();
        let b = Polygon::new(&[0., 0., 0., 1., -1., 0.5, 2., 2., 0., 3., 0., 1.], 3).unwrap();
        let scene = Scene::new(vec![Obstacle::Sphere { center: [2.0, 3.0, 0.5], radius: 0.5 }]).unwrap();
        let shapes: Vec<[f64; 3]> = (0..90).map(|i| [0.01 * i as f64, 0.5, 0.02 * i as f64]).collect();
        let index: Vec<usize> = (0..90).map(|i| [0, 1, 0][i / 30]).collect();
        let opt = BatchOptions { margin: Some(0.2), ..Default::default() };
        let (d, t, c) = (Domain::Nonnegative, AccuracyTier::Default, Cancel::new());
        let got = batch_evaluate_runs(
            &[a.clone(), b.clone()],
            &index,
            &shapes,
            d,
            t,
            Some((&scene, opt)),
            true,
            &c,
        )
        .unwrap();
        let mut want = batch_evaluate(&a, &shapes[..30], d, t, Some((&scene, opt)), &c).unwrap();
        for (p, r) in [(&b, 30..60), (&a, 60..90)] {
            let e = batch_evaluate(p, &shapes[r], d, t, Some((&scene, opt)), &c).unwrap();
            want.metrics.extend(e.metrics);
            want.clearance.as_mut().unwrap().extend(e.clearance.unwrap());
        }
        assert_eq!(got, want);
        let clear = batch_evaluate_runs(
            &[a.clone(), b.clone()],
            &index,
            &shapes,
            d,
            t,
            Some((&scene, opt)),
            false,
            &c,
        )
        .unwrap();
        assert!(clear.metrics.is_empty());
        assert_eq!(clear.clearance, want.clearance);
        let jerk: Vec<f64> = want.metrics.iter().map(|m| m.jerk_energy).collect();
        assert_eq!(batch_jerk_runs(&[a, b], &index, &shapes, d).unwrap(), jerk);
    }

    #[test]
    fn long_runs_on_a_cloud_are_each_polygons_own_batch() {
        // Runs longer than a chunk, and 400 points: the hierarchy and the chunks' nearby
        // leaves are used, and one workspace serves every chunk of a thread.
        let mut seed = 7u64;
        let mut r = || crate::scene::test_rng::lcg(&mut seed);
        let pts: Vec<Obstacle> = (0..400)
            .map(|_| Obstacle::Point([25.0 + 15.0 * r(), 5.0 + 25.0 * r(), 10.0 + 20.0 * r()]))
            .collect();
        let scene = Scene::new(pts).unwrap();
        let polys: Vec<Polygon> = (0..3)
            .map(|k| {
                let (a, b) = (k as f64, 2.0 * k as f64);
                Polygon::new(&[27.25, 9., 14., 30. + a, 15., 20. - b, 33., 22. + b, 18., 37.25, 29., 29.], 3)
                    .unwrap()
            })
            .collect();
        let lens = [600usize, 10, 300, 257];
        let which = [0usize, 1, 2, 0];
        let (mut index, mut shapes) = (Vec::new(), Vec::new());
        for (&n, &k) in lens.iter().zip(&which) {
            for _ in 0..n {
                index.push(k);
                shapes.push([2.0 * r() - 0.5, 2.0 * r() - 0.5, 2.0 * r() - 0.5]);
            }
        }
        let (d, t, c) = (Domain::Any, AccuracyTier::Default, Cancel::new());
        for margin in [Some(0.5), None] {
            let opt = BatchOptions { margin, tool_radius: 0.1, ..Default::default() };
            let got =
                batch_evaluate_runs(&polys, &index, &shapes, d, t, Some((&scene, opt)), true, &c).unwrap();
            let (mut want, mut a) = (Evaluated { metrics: Vec::new(), clearance: Some(Vec::new()) }, 0);
            for (&n, &k) in lens.iter().zip(&which) {
                let e = batch_evaluate(&polys[k], &shapes[a..a + n], d, t, Some((&scene, opt)), &c).unwrap();
                want.metrics.extend(e.metrics);
                want.clearance.as_mut().unwrap().extend(e.clearance.unwrap());
                a += n;
            }
            assert_eq!(got, want);
        }
        let stop = Cancel::new();
        stop.cancel();
        let opt = BatchOptions { margin: Some(0.5), ..Default::default() };
        assert!(batch_evaluate_runs(&polys, &index, &shapes, d, t, Some((&scene, opt)), true, &stop).is_err());
    }
}
