//! Forward kinematics and the geometric Jacobian of a [`Chain`].
//!
//! Conventions: q in rad (revolute, continuous) or m (prismatic); transforms map the tool frame
//! into the base frame; the Jacobian is 6 × dof with the linear velocity of the tool origin in
//! rows 0–2 and the angular velocity in rows 3–5, both in the base frame.

use nalgebra::{Matrix6xX, Vector3};

use crate::error::{check_finite, Error, Result};
use crate::robot::chain::{Chain, Frame};

fn check_q(chain: &Chain, q: &[f64]) -> Result<()> {
    if q.len() != chain.dof() {
        return Err(Error::shape("q", format!("({},)", chain.dof()), format!("({},)", q.len())));
    }
    check_finite("q", q, 1)
}

/// The tool frame for joint positions `q` (length dof). No checks: see [`fk`].
#[inline]
pub fn fk_unchecked(chain: &Chain, q: &[f64]) -> Frame {
    let mut f = Frame::identity();
    for (j, &qi) in chain.joints.iter().zip(q) {
        f = f.compose(&j.origin).compose(&j.motion(qi));
    }
    f.compose(&chain.tool)
}

/// The tool frame for joint positions `q`.
///
/// # Errors
/// `q` of the wrong length or not finite.
pub fn fk(chain: &Chain, q: &[f64]) -> Result<Frame> {
    check_q(chain, q)?;
    Ok(fk_unchecked(chain, q))
}

/// Tool frame and geometric Jacobian (6 × dof, linear rows first) at `q`. No checks.
pub fn fk_jacobian_unchecked(chain: &Chain, q: &[f64], jac: &mut Matrix6xX<f64>) -> Frame {
    let n = chain.dof();
    // Joint axes and origins in the base frame, then the tool frame.
    let mut axes = [Vector3::zeros(); 32];
    let mut origins = [Vector3::zeros(); 32];
    let mut axes_v = Vec::new();
    let mut origins_v = Vec::new();
    let big = n > 32;
    if big {
        axes_v.resize(n, Vector3::zeros());
        origins_v.resize(n, Vector3::zeros());
    }
    let (axes, origins): (&mut [Vector3<f64>], &mut [Vector3<f64>]) =
        if big { (&mut axes_v, &mut origins_v) } else { (&mut axes[..n], &mut origins[..n]) };
    let mut f = Frame::identity();
    for (i, (j, &qi)) in chain.joints.iter().zip(q).enumerate() {
        f = f.compose(&j.origin);
        axes[i] = f.r * j.axis.into_inner();
        origins[i] = f.p;
        f = f.compose(&j.motion(qi));
    }
    let tool = f.compose(&chain.tool);
    for (i, j) in chain.joints.iter().enumerate() {
        let a = axes[i];
        let (lin, ang) =
            if j.is_revolute() { (a.cross(&(tool.p - origins[i])), a) } else { (a, Vector3::zeros()) };
        for k in 0..3 {
            jac[(k, i)] = lin[k];
            jac[(k + 3, i)] = ang[k];
        }
    }
    tool
}

/// The geometric Jacobian (6 × dof: linear velocity rows 0–2, angular velocity rows 3–5, base
/// frame) at `q`.
///
/// # Errors
/// `q` of the wrong length or not finite.
pub fn jacobian(chain: &Chain, q: &[f64]) -> Result<Matrix6xX<f64>> {
    check_q(chain, q)?;
    let mut jac = Matrix6xX::zeros(chain.dof());
    fk_jacobian_unchecked(chain, q, &mut jac);
    Ok(jac)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::gen3;

    #[test]
    fn home_pose_matches_kinova() {
        let q: Vec<f64> =
            [0.0, 15.0, 180.0, -130.0, 0.0, 55.0, 90.0].iter().map(|d: &f64| d.to_radians()).collect();
        let f = fk(&gen3(), &q).unwrap();
        let want = Vector3::new(0.456, 0.001, 0.434);
        // Kinova quotes the home position to the millimetre.
        assert!((f.p - want).norm() < 2e-3, "{:?}", f.p);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let chain = gen3();
        let q = [0.3, -0.4, 1.1, 1.2, -0.7, 0.5, 0.2];
        let jac = jacobian(&chain, &q).unwrap();
        let f0 = fk(&chain, &q).unwrap();
        let h = 1e-6;
        for i in 0..7 {
            let mut qp = q;
            qp[i] += h;
            let f1 = fk(&chain, &qp).unwrap();
            let dp = (f1.p - f0.p) / h;
            // Angular velocity from R' R^T ≈ (R1 - R0)/h R0^T (skew part).
            let w = (f1.r - f0.r) * f0.r.transpose() / h;
            let dw = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            for k in 0..3 {
                // Forward differences: error O(h) ≈ 1e-6 times the second derivative (~1).
                assert!((jac[(k, i)] - dp[k]).abs() < 1e-5);
                assert!((jac[(k + 3, i)] - dw[k]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn reach_ball_of_gen3() {
        let chain = gen3();
        assert!((chain.reach_center - Vector3::new(0.0, 0.0, 0.28481)).norm() < 1e-12);
        assert!((chain.reach_radius - 0.908).abs() < 2e-3);
    }

    #[test]
    fn bad_q_is_an_error() {
        let chain = gen3();
        assert!(fk(&chain, &[0.0; 6]).is_err());
        assert!(fk(&chain, &[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]).is_err());
    }
}
