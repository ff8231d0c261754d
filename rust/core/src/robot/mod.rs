//! One concept: serial arms (Kinova Gen3).
//!
//! - `chain` (re-exported here): joints and frames (the tests' Gen3 chain is read from the
//!   shipped URDF, `python/opah/data/gen3.urdf`);
//! - [`kinematics`]: forward kinematics and the geometric Jacobian;
//! - [`ik`]: path inverse kinematics;
//! - [`arm_clearance`]: continuous whole-arm clearance of link capsules against a scene;
//! - [`capsule_distance`]: signed segment–scene distances (penetration depth kept).

pub mod arm_clearance;
pub mod capsule_distance;
mod chain;
pub mod ik;
pub mod kinematics;

#[cfg(test)]
mod gen3_urdf;
pub use chain::{Chain, Frame, Joint, JointKind, JointSpec};
#[cfg(test)]
pub use gen3_urdf::gen3;
pub use ik::{solve_path, IkOptions, IkPath, Orientation, Reason};
pub use kinematics::{fk, fk_jacobian_unchecked, fk_unchecked, jacobian};
