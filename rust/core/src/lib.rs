//! opah-core: the pure-Rust core of opah.
//!
//! Cubic Bézier curves with three shape parameters λ = (λ1, λ2, λ3) (Bulut, Robotica 2022),
//! their differential geometry and integrated metrics, evaluated for millions of λ samples in
//! parallel. No Python here: the PyO3 binding lives in `rust/python`.
//!
//! Where to find each concept:
//! - [`basis`]: the four basis functions (paper Eq. 1);
//! - [`shape`]: λ and its boxes ([`shape::Domain`]);
//! - [`polygon`]: control polygons and the affine-in-λ power form;
//! - [`curve`]: one curve: points, derivatives, κ, τ, length, energies;
//! - [`quadrature`]: adaptive Gauss–Kronrod;
//! - [`metrics`]: batch metrics over many λ;
//! - [`robot`], [`kinematics`], [`ik`]: serial arms (Kinova Gen3), FK, Jacobian, path IK;
//! - [`obstacles`]: obstacles and the scene (parry shapes, a BVH);
//! - [`clearance`]: certified curve–scene distance, batched;
//! - [`error`]: the error type.

pub mod arm_clearance;
pub mod basis;
pub mod clearance;
pub mod curve;
mod distance;
pub mod error;
pub mod ik;
pub mod kinematics;
pub mod metrics;
pub mod obstacles;
pub mod polygon;
pub mod quadrature;
pub mod robot;
pub mod shape;

pub use error::{Error, Result};
/// Re-exported so the binding crate uses the same nalgebra version.
pub use nalgebra;
