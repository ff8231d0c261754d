//! Helpers shared by the integration tests: independent references (written out here, not
//! taken from the core) and seeded generators of polygons and shape parameters.
// Each test crate uses some of them.
#![allow(dead_code)]

use opah_core::curve::{Coefficients, Polygon};
use rand::{rngs::StdRng, Rng};

/// The README's example polygon, flat (4 points × xyz).
pub const README: [f64; 12] = [0., 0., 0., 1., 2., 0., 3., 2., 1., 4., 0., 0.];

// Written out here, not taken from opah_core::geom: an independent reference for the checks.
pub fn point_at(c: &Coefficients, t: f64) -> [f64; 3] {
    let mut p = [0.0; 3];
    for (j, pj) in p.iter_mut().enumerate() {
        *pj = (((c[4][j] * t + c[3][j]) * t + c[2][j]) * t + c[1][j]) * t + c[0][j];
    }
    p
}

/// min over t of `dist(r(t))`: 4001 samples, then golden-section search around the best five
/// (an upper bound of the true minimum, within ~1e-12 relative of it for these smooth curves).
pub fn dense_min(c: &Coefficients, dist: &dyn Fn(&[f64; 3]) -> f64) -> f64 {
    let n = 4000;
    let f = |t: f64| dist(&point_at(c, t));
    let mut vals: Vec<(f64, usize)> = (0..=n).map(|i| (f(i as f64 / n as f64), i)).collect();
    vals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = vals[0].0;
    for &(_, i) in vals.iter().take(5) {
        let (mut lo, mut hi) =
            (((i as f64) - 1.0).max(0.0) / n as f64, ((i as f64) + 1.0).min(n as f64) / n as f64);
        for _ in 0..80 {
            let (m1, m2) = (lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo));
            if f(m1) < f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        best = best.min(f(0.5 * (lo + hi)));
    }
    best
}

pub fn offset(flat: &[f64; 12], o: [f64; 3]) -> [f64; 12] {
    let mut out = *flat;
    for (i, v) in out.iter_mut().enumerate() {
        *v += o[i % 3];
    }
    out
}

// Independent of opah_core::geom::norm on purpose (a reference, like point_at).
pub fn norm(a: &[f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// A λ inside the non-negativity box, drawn from `rng`.
pub fn random_shape(rng: &mut StdRng) -> [f64; 3] {
    // The non-negativity box, ends included where the domain includes them.
    [rng.random_range(-2.999..=1.0), rng.random_range(-2.0..=2.0), rng.random_range(-1.0..2.999)]
}

/// A 3-D polygon of coordinates uniform in (-scale, scale), drawn from `rng`.
pub fn random_polygon(rng: &mut StdRng, scale: f64) -> Polygon {
    let mut flat = [0.0; 12];
    for v in flat.iter_mut() {
        *v = scale * rng.random_range(-1.0..1.0);
    }
    Polygon::new(&flat, 3).expect("random polygon is valid")
}
