//! One concept: the cubic Bézier curve with three shape parameters and its metrics.
//!
//! - [`basis`]: the four basis functions (paper Eq. 1);
//! - [`shape`]: λ and its boxes ([`shape::Domain`]);
//! - [`polygon`]: control polygons and the affine-in-λ power form;
//! - [`Curve`] (file `bezier.rs`): one curve: points, derivatives, κ, τ, length, energies;
//! - [`quadrature`]: adaptive Gauss–Kronrod;
//! - [`arclength`]: points of constant arc-length spacing, in one sweep;
//! - [`metrics`]: the metrics engine (integrands, error control) and batch metrics over many λ.

pub mod arclength;
pub mod basis;
mod bezier;
pub mod metrics;
pub mod polygon;
pub mod quadrature;
pub mod shape;

pub use basis::basis;
pub use bezier::{check_ts, Curve};
pub use metrics::{
    batch_jerk_energy, batch_jerk_energy_per_polygon, batch_metrics, batch_metrics_cancellable,
    batch_metrics_per_polygon, batch_metrics_with, batch_smoothness, batch_smoothness_per_polygon,
    batch_work, check_shapes, polygons_of_rows, Accuracy, AccuracyTier, BatchWork, Metrics, Smoothness,
};
pub use polygon::{Coefficients, Polygon};
pub use shape::Domain;
