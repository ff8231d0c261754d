//! A serial robot arm: a chain of joints as a URDF describes it (origin xyz/rpy, axis, limits).
//!
//! Fixed joints are folded into the origin of the next moving joint (or into the tool frame when
//! they end the chain), so kinematics only ever loops over the moving joints.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::error::{check_finite, Error, Result};

/// The kind of a joint, as in URDF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis within [lower, upper].
    Revolute,
    /// Rotation about the axis without limits (wrapped by inverse kinematics).
    Continuous,
    /// Translation along the axis within [lower, upper] (metres).
    Prismatic,
    /// No motion: folded into the neighbouring frames.
    Fixed,
}

impl JointKind {
    /// Parses the URDF type name.
    pub fn parse(name: &str) -> Option<JointKind> {
        match name {
            "revolute" => Some(JointKind::Revolute),
            "continuous" => Some(JointKind::Continuous),
            "prismatic" => Some(JointKind::Prismatic),
            "fixed" => Some(JointKind::Fixed),
            _ => None,
        }
    }
}

/// A rigid transform: x ↦ r x + p. Kept as a plain matrix and vector (not a quaternion) so the
/// forward kinematics is exactly the product of homogeneous transforms a reader would write.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub r: Matrix3<f64>,
    pub p: Vector3<f64>,
}

impl Frame {
    pub fn identity() -> Self {
        Frame { r: Matrix3::identity(), p: Vector3::zeros() }
    }
    /// The URDF origin: translation `xyz`, then fixed-axis roll–pitch–yaw, R = Rz(y) Ry(p) Rx(r).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
        Frame { r, p: Vector3::from(xyz) }
    }
    /// self ∘ other (apply `other` first, in the frame of `self`).
    #[inline]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame { r: self.r * other.r, p: self.r * other.p + self.p }
    }
    /// Row-major 4 × 4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> [f64; 16] {
        let (r, p) = (&self.r, &self.p);
        [
            r[(0, 0)],
            r[(0, 1)],
            r[(0, 2)],
            p[0],
            r[(1, 0)],
            r[(1, 1)],
            r[(1, 2)],
            p[1],
            r[(2, 0)],
            r[(2, 1)],
            r[(2, 2)],
            p[2],
            0.0,
            0.0,
            0.0,
            1.0,
        ]
    }
}

/// One joint as given by a URDF (or the table of docs/design.md §5), before fixed joints are folded.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    pub kind: JointKind,
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
    pub axis: [f64; 3],
    /// Lower and upper position limit (rad or m); ignored for continuous and fixed joints.
    pub lower: f64,
    pub upper: f64,
}

/// A moving joint of a [`Chain`].
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub kind: JointKind,
    /// From the previous moving joint's frame (after its motion) to this joint's frame.
    pub origin: Frame,
    pub axis: Unit<Vector3<f64>>,
    /// Position limits; (-inf, inf) for continuous joints.
    pub lower: f64,
    pub upper: f64,
}

impl Joint {
    /// The joint's motion for position `q`.
    #[inline]
    pub fn motion(&self, q: f64) -> Frame {
        match self.kind {
            JointKind::Prismatic => Frame { r: Matrix3::identity(), p: self.axis.into_inner() * q },
            _ => Frame { r: Rotation3::from_axis_angle(&self.axis, q).into_inner(), p: Vector3::zeros() },
        }
    }
    pub fn is_revolute(&self) -> bool {
        self.kind != JointKind::Prismatic
    }
}

/// A serial chain of moving joints and the fixed tool frame after the last one.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub joints: Vec<Joint>,
    /// From the last moving joint's frame to the tool frame.
    pub tool: Frame,
    /// A base-frame point and a radius such that every reachable tool position lies within the
    /// ball (a necessary condition, used to tell "out of reach" from other IK failures).
    pub reach_center: Vector3<f64>,
    pub reach_radius: f64,
}

impl Chain {
    /// Builds a chain from its joints in order from the base. Fixed joints are folded.
    ///
    /// # Errors
    /// Non-finite numbers, a zero axis, lower > upper on a limited joint, or no moving joint.
    pub fn new(specs: &[JointSpec]) -> Result<Chain> {
        let mut joints = Vec::new();
        let mut pending = Frame::identity();
        for (i, s) in specs.iter().enumerate() {
            let arg = format!("joints[{i}]");
            check_finite(&format!("{arg}.xyz"), &s.xyz, 1)?;
            check_finite(&format!("{arg}.rpy"), &s.rpy, 1)?;
            let origin = pending.compose(&Frame::from_xyz_rpy(s.xyz, s.rpy));
            if s.kind == JointKind::Fixed {
                pending = origin;
                continue;
            }
            check_finite(&format!("{arg}.axis"), &s.axis, 1)?;
            let axis = Vector3::from(s.axis);
            let norm = axis.norm();
            if norm < 1e-12 {
                return Err(Error::invalid(format!("{arg}.axis"), "the joint axis is the zero vector"));
            }
            let (lower, upper) = if s.kind == JointKind::Continuous {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                if s.lower.is_nan() || s.upper.is_nan() {
                    return Err(Error::non_finite(format!("{arg}.limit"), "a joint limit is NaN"));
                }
                if s.lower > s.upper {
                    return Err(Error::invalid(
                        format!("{arg}.limit"),
                        format!("lower = {} exceeds upper = {}", s.lower, s.upper),
                    ));
                }
                (s.lower, s.upper)
            };
            joints.push(Joint { kind: s.kind, origin, axis: Unit::new_unchecked(axis / norm), lower, upper });
            pending = Frame::identity();
        }
        if joints.is_empty() {
            return Err(Error::invalid("joints", "the chain has no moving joint"));
        }
        let (reach_center, reach_radius) = reach_ball(&joints, &pending);
        Ok(Chain { joints, tool: pending, reach_center, reach_radius })
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
}

/// A ball containing every reachable tool position. For a revolute first joint the centre is
/// the point of its axis nearest the second joint's origin (the "shoulder"): that origin moves
/// on a circle of radius ρ about it and everything after it is within the sum of the link
/// lengths (plus prismatic travel). For a Gen3 this gives ≈ 0.908 m about (0, 0, 0.2848).
fn reach_ball(joints: &[Joint], tool: &Frame) -> (Vector3<f64>, f64) {
    let travel =
        |j: &Joint| if j.kind == JointKind::Prismatic { j.lower.abs().max(j.upper.abs()) } else { 0.0 };
    let tail = |from: usize| -> f64 {
        joints[from..].iter().map(|j| j.origin.p.norm() + travel(j)).sum::<f64>() + tool.p.norm()
    };
    let j0 = &joints[0];
    if joints.len() >= 2 && j0.is_revolute() {
        // Joint 0's frame in the base; joint 1's origin in the base at q0 = 0.
        let f0 = &j0.origin;
        let a = f0.r * j0.axis.into_inner();
        let o1 = f0.p + f0.r * joints[1].origin.p;
        let c = f0.p + a * a.dot(&(o1 - f0.p));
        let rho = (o1 - c).norm();
        (c, rho + travel(&joints[1]) + tail(2))
    } else {
        (Vector3::zeros(), tail(0))
    }
}
