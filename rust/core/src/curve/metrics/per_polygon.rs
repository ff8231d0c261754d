//! Batches whose rows each carry their own control polygon: (polygon_s, λ_s) for s = 0..S.
//!
//! The paper's families sample many λ on a few fixed polygons; a free-polygon family draws the
//! inner control points with λ, so every row is a different polygon. Each row's values are
//! computed by the same per-curve code as the one-polygon batches ([`super::batch_metrics_with`],
//! [`super::batch_jerk_energy`], [`super::batch_smoothness`]), so row s is bitwise what that
//! batch gives for polygon_s alone, whatever the number of threads.

use rayon::prelude::*;

use super::engine::{jerk_energy_of, metrics_of, MetricsWorkspace};
use super::smoothness::{smoothness_of, Smoothness, MAX_INTERVALS};
use super::{check_shapes, AccuracyTier, Metrics, CHUNK};
use crate::cancel::Cancel;
use crate::curve::polygon::Polygon;
use crate::curve::quadrature::Workspace;
use crate::curve::shape::Domain;
use crate::error::{Error, Result};

/// One validated [`Polygon`] per row of 3-D control points (4 points each); a bad row is
/// named by its index.
pub fn polygons_of_rows(rows: &[[[f64; 3]; 4]]) -> Result<Vec<Polygon>> {
    rows.iter().enumerate().map(|(s, p)| Polygon::from_points(*p, 3).map_err(|e| e.in_row(s))).collect()
}

fn check_rows(polygons: &[Polygon], shapes: &[[f64; 3]], domain: Domain) -> Result<()> {
    if polygons.len() != shapes.len() {
        return Err(Error::shape(
            "shapes",
            format!("({}, 3), one λ per control polygon", polygons.len()),
            format!("({}, 3)", shapes.len()),
        ));
    }
    check_shapes(shapes, domain)
}

/// The [`Metrics`] of every curve r(·; polygon_s, λ_s) at the accuracy `tier`, in order.
/// Stops with [`Error::Cancelled`] once `cancel` is cancelled (polled per chunk).
///
/// # Example
/// ```
/// use opah_core::curve::{batch_metrics, batch_metrics_per_polygon, AccuracyTier, Domain, Polygon};
/// use opah_core::Cancel;
/// let a = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let b = Polygon::new(&[0., 0., 0., 1., -2., 1., 2., 2., 0., 3., 0., 0.], 3).unwrap();
/// let s = [[0.2, 0.1, 0.0], [0.5, -0.5, 1.5]];
/// let m = batch_metrics_per_polygon(&[a.clone(), b], &s, Domain::Paper,
///     AccuracyTier::Default, &Cancel::new()).unwrap();
/// assert_eq!(m[0], batch_metrics(&a, &s[..1], Domain::Paper).unwrap()[0]);
/// ```
pub fn batch_metrics_per_polygon(
    polygons: &[Polygon],
    shapes: &[[f64; 3]],
    domain: Domain,
    tier: AccuracyTier,
    cancel: &Cancel,
) -> Result<Vec<Metrics>> {
    check_rows(polygons, shapes, domain)?;
    let acc = tier.accuracy();
    let mut out = vec![Metrics::default(); shapes.len()];
    out.par_chunks_mut(CHUNK).zip(shapes.par_chunks(CHUNK)).zip(polygons.par_chunks(CHUNK)).try_for_each(
        |((o, s), p)| {
            cancel.check()?;
            let mut ws = MetricsWorkspace::new(acc.max_intervals);
            for ((oi, shape), polygon) in o.iter_mut().zip(s).zip(p) {
                let coef = polygon.coefficients(shape);
                *oi = metrics_of(&coef, polygon.points(), jerk_energy_of(&coef), &acc, &mut ws).0;
            }
            Ok(())
        },
    )?;
    Ok(out)
}

/// The jerk energy ∫₀¹ ‖r‴‖² dt of every curve r(·; polygon_s, λ_s): closed form, the same
/// bits as [`batch_metrics_per_polygon`]'s `jerk_energy`. One thread.
pub fn batch_jerk_energy_per_polygon(
    polygons: &[Polygon],
    shapes: &[[f64; 3]],
    domain: Domain,
) -> Result<Vec<f64>> {
    check_rows(polygons, shapes, domain)?;
    Ok(shapes.iter().zip(polygons).map(|(s, p)| jerk_energy_of(&p.coefficients(s))).collect())
}

/// The [`Smoothness`] (arc-length jerk J, max κ) of every curve r(·; polygon_s, λ_s).
/// Stops with [`Error::Cancelled`] once `cancel` is cancelled (polled per chunk).
pub fn batch_smoothness_per_polygon(
    polygons: &[Polygon],
    shapes: &[[f64; 3]],
    domain: Domain,
    cancel: &Cancel,
) -> Result<Vec<Smoothness>> {
    check_rows(polygons, shapes, domain)?;
    let mut out = vec![Smoothness::default(); shapes.len()];
    out.par_chunks_mut(CHUNK).zip(shapes.par_chunks(CHUNK)).zip(polygons.par_chunks(CHUNK)).try_for_each(
        |((o, s), p)| {
            cancel.check()?;
            let mut ws = Workspace::new(MAX_INTERVALS);
            for ((oi, shape), polygon) in o.iter_mut().zip(s).zip(p) {
                *oi = smoothness_of(polygon, shape, &mut ws);
            }
            Ok(())
        },
    )?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::metrics::{batch_jerk_energy, batch_metrics_with, batch_smoothness};
    use rand::{rngs::StdRng, Rng, SeedableRng};

    fn rows(n: usize, seed: u64) -> (Vec<Polygon>, Vec<[f64; 3]>) {
        let mut rng = StdRng::seed_from_u64(seed);
        let polys = (0..n)
            .map(|_| {
                let flat: Vec<f64> = (0..12).map(|_| rng.random_range(-10.0..10.0)).collect();
                Polygon::new(&flat, 3).unwrap()
            })
            .collect();
        let shapes = (0..n)
            .map(|_| [rng.random_range(-1.9..0.9), rng.random_range(-0.9..1.9), rng.random_range(-0.9..2.9)])
            .collect();
        (polys, shapes)
    }

    #[test]
    fn every_row_is_the_one_polygon_batch_of_its_polygon() {
        let (polys, shapes) = rows(1200, 7);
        let c = Cancel::new();
        for tier in [AccuracyTier::Default, AccuracyTier::Fast] {
            let got = batch_metrics_per_polygon(&polys, &shapes, Domain::Paper, tier, &c).unwrap();
            for (s, (p, sh)) in polys.iter().zip(&shapes).enumerate().step_by(7) {
                let want = batch_metrics_with(p, &[*sh], Domain::Paper, tier, &c).unwrap();
                assert_eq!(got[s], want[0], "row {s}");
            }
        }
        let jerk = batch_jerk_energy_per_polygon(&polys, &shapes, Domain::Paper).unwrap();
        let smooth = batch_smoothness_per_polygon(&polys, &shapes, Domain::Paper, &c).unwrap();
        for (s, (p, sh)) in polys.iter().zip(&shapes).enumerate().step_by(11) {
            assert_eq!(jerk[s], batch_jerk_energy(p, &[*sh], Domain::Paper).unwrap()[0]);
            assert_eq!(smooth[s], batch_smoothness(p, &[*sh], Domain::Paper, &c).unwrap()[0]);
        }
    }

    #[test]
    fn the_same_bits_on_one_thread_and_on_many() {
        let (polys, shapes) = rows(3000, 11);
        let c = Cancel::new();
        let many =
            batch_metrics_per_polygon(&polys, &shapes, Domain::Paper, AccuracyTier::Default, &c).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let one = pool
            .install(|| batch_metrics_per_polygon(&polys, &shapes, Domain::Paper, AccuracyTier::Default, &c))
            .unwrap();
        assert_eq!(many, one);
    }

    #[test]
    fn mismatched_rows_bad_polygons_and_cancel_are_errors() {
        let (polys, shapes) = rows(4, 3);
        let c = Cancel::new();
        let e = batch_metrics_per_polygon(&polys, &shapes[..3], Domain::Paper, AccuracyTier::Default, &c)
            .unwrap_err();
        assert!(e.to_string().contains("one λ per control polygon"), "{e}");
        let mut bad = [[[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 1.0, 0.0], [3.0, 0.0, 0.0]]; 3];
        bad[2][1][0] = f64::NAN;
        let e = polygons_of_rows(&bad).unwrap_err();
        assert!(e.to_string().contains("control_points") && e.to_string().contains('2'), "{e}");
        bad[2][1][0] = 0.5;
        bad[1][3] = bad[1][0];
        assert!(polygons_of_rows(&bad).unwrap_err().to_string().contains("coincide"));
        c.cancel();
        let e = batch_smoothness_per_polygon(&polys, &shapes, Domain::Paper, &c).unwrap_err();
        assert_eq!(e, Error::Cancelled);
    }
}
