//! One batch over many λ on one polygon: the metrics and, with a scene, the clearance.
//!
//! This is the one core call behind `opah.batch_metrics(..., scene=...)`: it joins the curve
//! concept (metrics) and the scene concept (clearance), so neither depends on the other and the
//! binding stays a thin conversion layer.

use crate::cancel::Cancel;
use crate::curve::metrics::{batch_metrics_with, AccuracyTier};
use crate::curve::polygon::Polygon;
use crate::curve::shape::Domain;
use crate::curve::Metrics;
use crate::error::Result;
use crate::scene::clearance::{batch_clearance_cancellable, BatchOptions};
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
}
