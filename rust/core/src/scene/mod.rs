//! One concept: the scene of obstacles and the certified curve–scene distance.
//!
//! - [`obstacles`]: obstacles and the scene (parry shapes, a BVH);
//! - `distance`: exact primitive distances (segment–segment, segment–triangle, segment–box);
//! - [`clearance`]: certified curve–scene distance, batched.

pub mod clearance;
mod distance;
pub mod obstacles;
