//! One concept: the scene of obstacles and the certified curve–scene distance.
//!
//! - [`obstacles`]: obstacles and the scene (parry shapes, a BVH);
//! - `distance`: exact primitive distances (segment–segment, segment–triangle, segment–box);
//! - `bvh`: a flat, wide box hierarchy in parry's leaf order, for the clearance's queries;
//! - `nearby`: the few leaves near a whole chunk of a batch's curves, filtered instead of a walk;
//! - `rounding`: directed rounding (TwoSum), for certified bounds and boxes that contain their obstacle;
//! - `boxes`: leaf boxes as coordinate arrays and the clearance's box filters over them;
//! - [`clearance`]: certified curve–scene distance, batched.

mod boxes;
mod bvh;
pub mod clearance;
pub(crate) mod distance;
mod nearby;
pub mod obstacles;
pub(crate) mod rounding;
#[cfg(test)]
pub(crate) mod test_rng;

pub use clearance::{
    batch_clearance, batch_clearance_cancellable, batch_clearance_per_polygon, margin_check,
    margin_threshold, min_clearance, min_distance, point_bound, BatchOptions, Clearance, MarginCheck,
    Workspace, DEFAULT_RELATIVE_TOLERANCE, MAX_PIECES,
};
pub use obstacles::{Obstacle, Scene};
