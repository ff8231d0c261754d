//! Metrics of many shape samples on one polygon, in parallel.
//!
//! Each sample's result depends only on its own λ, so the output is bitwise the same
//! whatever the number of threads. Memory is O(S): one [`Metrics`] per sample.

use multiversion::multiversion;
use rayon::prelude::*;

use crate::curve::{jerk_energy_of, metrics_of, Accuracy, Metrics, MetricsWorkspace};
use crate::error::{Error, Result};
use crate::polygon::Polygon;
use crate::shape::Domain;

/// Checks every row of `shapes` against `domain`, naming the first bad row.
pub fn check_shapes(shapes: &[[f64; 3]], domain: Domain) -> Result<()> {
    for (i, s) in shapes.iter().enumerate() {
        if let Err(e) = domain.check("shapes", s) {
            let detail = match &e {
                Error::NonFinite { detail, .. } | Error::Domain { detail, .. } => detail.clone(),
                other => other.to_string(),
            };
            let detail = format!("row {i}: {}", detail.trim_start_matches("shapes: "));
            return Err(match e {
                Error::NonFinite { .. } => Error::non_finite("shapes", detail),
                _ => Error::domain("shapes", detail),
            });
        }
    }
    Ok(())
}

/// Metrics of the curves r(·; λ_s) on `polygon` for every row λ_s of `shapes`.
///
/// # Arguments
/// * `polygon` - the control polygon.
/// * `shapes` - S shape parameters.
/// * `domain` - the box every λ must lie in.
///
/// # Returns
/// One [`Metrics`] per row, in order, at [`Accuracy::batch`].
///
/// # Example
/// ```
/// use opah_core::{metrics::batch_metrics, polygon::Polygon, shape::Domain};
/// let p = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let m = batch_metrics(&p, &[[0.0; 3], [0.5, 0.5, 0.5]], Domain::Nonnegative).unwrap();
/// assert_eq!(m.len(), 2);
/// assert!(m[0].length > 3.0); // longer than the chord
/// ```
pub fn batch_metrics(polygon: &Polygon, shapes: &[[f64; 3]], domain: Domain) -> Result<Vec<Metrics>> {
    check_shapes(shapes, domain)?;
    let mut out = vec![Metrics::default(); shapes.len()];
    out.par_chunks_mut(CHUNK).zip(shapes.par_chunks(CHUNK)).for_each(|(o, s)| metrics_chunk(polygon, s, o));
    Ok(out)
}

/// Samples per parallel task: large enough to amortise scheduling, small enough to balance.
const CHUNK: usize = 512;

/// The per-sample loop, compiled for several instruction sets and picked at run time, so the
/// node loops of the integrand vectorise (AVX2/AVX-512) where the CPU has them. IEEE results
/// do not depend on the vector width: no reassociation is allowed, so the output is the same.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
fn metrics_chunk(polygon: &Polygon, shapes: &[[f64; 3]], out: &mut [Metrics]) {
    let acc = Accuracy::batch();
    let mut ws = MetricsWorkspace::new(acc.max_intervals);
    let points = polygon.points();
    for (o, shape) in out.iter_mut().zip(shapes) {
        let coef = polygon.coefficients(shape);
        *o = metrics_of(&coef, points, jerk_energy_of(&coef), &acc, &mut ws).0;
    }
}
