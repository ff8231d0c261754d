//! opah-core: the pure-Rust core of opah.
//!
//! Cubic Bézier curves with three shape parameters λ = (λ1, λ2, λ3) (Bulut, Robotica 2022),
//! their differential geometry and integrated metrics, evaluated for millions of λ samples in
//! parallel. No Python here: the PyO3 binding lives in `rust/python`.
//!
//! The modules are grouped by concept:
//! - [`curve`]: basis, shape parameters, control polygons, one curve, quadrature, batch metrics;
//! - [`scene`]: obstacles, exact primitive distances, certified clearance;
//! - [`robot`]: serial chains (Kinova Gen3), kinematics, path IK;
//! - [`evaluate`]: one batch over λ: metrics and, with a scene, clearance;
//! - [`geom`]: the one vector type and the one Horner evaluator;
//! - [`stream`]: the λ draws of a sweep block, bit for bit numpy's;
//! - [`cells`]: a uniform grid of λ-cells and the lookup of a block's rows in it;
//! - [`dense_block`]: one sweep block's margin check, metrics, OP, summaries and archive;
//! - [`dense_chunk`]: several dense blocks of one polygon, reduced (counts, summaries, best K,
//!   archive);
//! - [`reduce`]: what a sweep block reduces to: metric summaries, the ε-dominance archive;
//! - [`cancel`]: a cancellation token polled by the batch loops;
//! - [`error`]: the error type.

pub mod cancel;
pub mod cells;
pub mod curve;
pub mod dense_block;
pub mod dense_chunk;
pub mod error;
pub mod evaluate;
pub mod geom;
pub mod reduce;
pub mod robot;
pub mod scene;
pub mod stream;

pub use cancel::Cancel;
pub use error::{Error, Result};
/// Re-exported so the binding crate uses the same nalgebra version.
pub use nalgebra;
