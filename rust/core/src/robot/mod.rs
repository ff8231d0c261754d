//! One concept: serial arms (Kinova Gen3).
//!
//! - `chain` (re-exported here): joints, frames and the Gen3 chain;
//! - [`kinematics`]: forward kinematics and the geometric Jacobian;
//! - [`ik`]: path inverse kinematics;
//! - [`arm_clearance`]: continuous whole-arm clearance of link capsules against a scene;
//! - [`capsule_distance`]: signed segment–scene distances (penetration depth kept).

pub mod arm_clearance;
pub mod capsule_distance;
mod chain;
pub mod ik;
pub mod kinematics;

pub use chain::{gen3, Chain, Frame, Joint, JointKind, JointSpec};
pub use ik::{solve_path, IkOptions, IkPath, Orientation, Reason};
pub use kinematics::{fk, fk_jacobian_unchecked, fk_unchecked, jacobian};
