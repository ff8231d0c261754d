//! Inverse kinematics along a path: damped least squares, seeded with the previous solution.
//!
//! Each target is solved from the previous solution (the seed `q0` for the first), so the joint
//! path is continuous and stays on one IK branch. Joint limits are enforced by projection: a
//! step is clamped to the limits and joints at a limit that the step would push further out
//! are frozen (their Jacobian column zeroed) and the step recomputed. Continuous joints are not
//! reduced to (-π, π]: each value is the representative nearest the previous solution, so the
//! path has no 2π jumps (the seed itself is reduced to (-π, π] first).
//!
//! When a target is not reached from the previous solution, or the joint jump exceeds
//! `max_jump`, the Cartesian segment from the previous target is subdivided (2, 4, … up to
//! 2^`max_subdivision` pieces) and tracked piece by piece; only the end is kept. If that still
//! fails, the path stops at that index with a [`Reason`].

use std::f64::consts::PI;

use nalgebra::{Matrix3, Matrix6, Matrix6xX, Rotation3, UnitQuaternion, Vector3, Vector6};

use crate::error::{check_finite, Error, Result};
use crate::robot::chain::{Chain, JointKind};
use crate::robot::kinematics::fk_jacobian_unchecked;

/// The orientation the tool must have along the path.
#[derive(Debug, Clone, PartialEq)]
pub enum Orientation {
    /// Position only (3 equations, the 7-DOF arm keeps 4 degrees of redundancy).
    Free,
    /// One rotation for every point (tool frame in the base frame).
    Fixed(Matrix3<f64>),
    /// A rotation per point.
    PerPoint(Vec<Matrix3<f64>>),
    /// The tool's z axis along this unit direction (base frame) at every point; the roll about
    /// it is free (5 equations: a gripper pointing into a shelf, a drill along its bore).
    Axis(Vector3<f64>),
}

/// Solver settings. Lengths in m, angles in rad.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Position tolerance (m).
    pub tol: f64,
    /// Orientation tolerance (rad), when an orientation is asked for.
    pub rot_tol: f64,
    /// Damped-least-squares iterations per target.
    pub max_iter: usize,
    /// Largest allowed ∞-norm joint change between consecutive path points (rad or m).
    pub max_jump: f64,
    /// Subdivide a failing segment into up to 2^max_subdivision pieces.
    pub max_subdivision: usize,
    /// Damping λ of (J Jᵀ + λ² I).
    pub damping: f64,
    /// Largest ∞-norm joint change in one iteration (keeps the linearisation honest).
    pub max_step: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tol: 1e-9,
            rot_tol: 1e-9,
            max_iter: 100,
            max_jump: 0.25,
            max_subdivision: 6,
            damping: 1e-3,
            max_step: 0.3,
        }
    }
}

/// Why a path point could not be reached.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    /// Farther than `reach` from the shoulder `center` (a necessary condition fails).
    OutOfReach { distance: f64, reach: f64 },
    /// Within the reach ball but not reached: the solver stalled with the arm stretched out
    /// (singular) towards a target more than 80 % of the reach bound from the shoulder.
    Stretched { distance: f64, reach: f64, error: f64 },
    /// The solver stalled with this joint (0-based) at a position limit.
    JointLimit { joint: usize, error: f64 },
    /// The solver stalled at a singular configuration (smallest singular value of J).
    Singular { sigma_min: f64, error: f64 },
    /// No convergence within `max_iter` iterations, for no clearer reason.
    NotConverged { error: f64 },
    /// Reached, but the joint change from the previous point exceeds `max_jump`.
    Jump { joint: usize, jump: f64, max_jump: f64 },
}

impl Reason {
    /// A sentence for error messages.
    pub fn describe(&self) -> String {
        match self {
            Reason::OutOfReach { distance, reach } => format!(
                "out of reach: {distance:.4} m from the shoulder, beyond the arm's reach of {reach:.4} m"
            ),
            Reason::Stretched { distance, reach, error } => format!(
                "out of reach: {distance:.4} m from the shoulder; the arm is stretched out (singular) \
                 and stalls {error:.3e} m short (the reach bound is {reach:.4} m)"
            ),
            Reason::JointLimit { joint, error } => format!(
                "joint limit: the solver stalled with joint {} at its limit, {error:.3e} from the target",
                joint + 1
            ),
            Reason::Singular { sigma_min, error } => format!(
                "singular: the solver stalled at a singular configuration (smallest singular value \
                 {sigma_min:.2e}), {error:.3e} from the target"
            ),
            Reason::NotConverged { error } => format!("not converged: {error:.3e} from the target"),
            Reason::Jump { joint, jump, max_jump } => format!(
                "joint jump: joint {} moves {jump:.4} from the previous point, more than max_jump = \
                 {max_jump} (sample the path more densely or raise max_jump)",
                joint + 1
            ),
        }
    }
}

/// Joint solutions along a path; on failure, the points before `failure.0` are solved.
#[derive(Debug, Clone, PartialEq)]
pub struct IkPath {
    /// n × dof, row-major; rows from the failing index on are NaN.
    pub q: Vec<f64>,
    /// Position error (m) per point.
    pub error: Vec<f64>,
    /// Orientation error (rad) per point (0 for position-only).
    pub rot_error: Vec<f64>,
    /// DLS iterations per point (summed over subdivisions).
    pub iterations: Vec<u32>,
    /// The first point not solved, and why.
    pub failure: Option<(usize, Reason)>,
}

/// Wraps to (-π, π].
#[inline]
pub fn wrap_angle(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(2.0 * PI) - PI;
    if y <= -PI {
        y + 2.0 * PI
    } else {
        y
    }
}

struct Target {
    p: Vector3<f64>,
    r: Option<Matrix3<f64>>,
    /// The tool z axis asked for (roll free); never together with `r`.
    axis: Option<Vector3<f64>>,
}

impl Target {
    /// Task rows: 3 (position), 5 (position and axis) or 6 (position and rotation).
    fn rows(&self) -> usize {
        if self.r.is_some() {
            6
        } else if self.axis.is_some() {
            5
        } else {
            3
        }
    }
}

struct PointSolution {
    iterations: u32,
    error: f64,
    rot_error: f64,
    failure: Option<Reason>,
}

struct Solver<'a> {
    chain: &'a Chain,
    opts: &'a IkOptions,
    jac: Matrix6xX<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// The rotation vector (angle in [0, π]) that turns the unit vector `from` onto `to`, about
/// an axis perpendicular to both (any perpendicular axis when they are opposite).
fn axis_error(from: &Vector3<f64>, to: &Vector3<f64>) -> Vector3<f64> {
    let c = from.cross(to);
    let s = c.norm();
    let angle = s.atan2(from.dot(to));
    if s > 1e-300 {
        c * (angle / s)
    } else if angle > 1.0 {
        perpendicular(from) * PI
    } else {
        Vector3::zeros()
    }
}

/// A unit vector perpendicular to the unit vector `z`.
fn perpendicular(z: &Vector3<f64>) -> Vector3<f64> {
    let k = z.iamin();
    let mut e = Vector3::zeros();
    e[k] = 1.0;
    z.cross(&e).normalize()
}

fn rot_error(target: &Matrix3<f64>, current: &Matrix3<f64>) -> Vector3<f64> {
    // Rotation vector of R_target R_currentᵀ: the base-frame angular error, which the angular
    // rows of the geometric Jacobian act on.
    log_rotation(&(target * current.transpose()))
}

/// The rotation vector (axis × angle, angle in [0, π]) of a rotation matrix. atan2 of the
/// skew and symmetric parts stays accurate (and finite) at small angles, where acos of the
/// trace loses half the digits or returns NaN for a trace a rounding above 3.
fn log_rotation(m: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) * 0.5;
    let s = v.norm();
    let c = ((m.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let angle = s.atan2(c);
    if angle < PI - 1e-6 {
        if s < 1e-300 {
            Vector3::zeros()
        } else {
            v * (angle / s)
        }
    } else {
        // Near π the skew part vanishes: take the axis from the quaternion (Shepperd's method).
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m)).scaled_axis()
    }
}

impl Solver<'_> {
    /// Error vector (linear, angular) at q, filling the Jacobian.
    /// For an axis target, the angular rows are the two directions u, v perpendicular to
    /// the tool's current z axis (row 5 is zero): turning about z changes nothing asked for.
    fn residual(&mut self, target: &Target, q: &[f64]) -> Vector6<f64> {
        let f = fk_jacobian_unchecked(self.chain, q, &mut self.jac);
        let ep = target.p - f.p;
        if let Some(a) = target.axis.as_ref() {
            let z: Vector3<f64> = f.r.column(2).into_owned();
            let w = axis_error(&z, a);
            let u = perpendicular(&z);
            let v = z.cross(&u);
            let jw = self.jac.rows(3, 3).into_owned();
            let (ju, jv) = (u.transpose() * &jw, v.transpose() * &jw);
            self.jac.row_mut(3).copy_from(&ju);
            self.jac.row_mut(4).copy_from(&jv);
            self.jac.row_mut(5).fill(0.0);
            return Vector6::new(ep[0], ep[1], ep[2], u.dot(&w), v.dot(&w), 0.0);
        }
        let ew = target.r.as_ref().map_or(Vector3::zeros(), |r| rot_error(r, &f.r));
        Vector6::new(ep[0], ep[1], ep[2], ew[0], ew[1], ew[2])
    }

    /// One damped-least-squares step with `frozen` columns zeroed; position-only uses rows 0–2.
    fn step(&self, e: &Vector6<f64>, rows: usize, frozen: &[bool], dq: &mut [f64]) {
        let n = self.chain.dof();
        let mut j = self.jac.clone();
        for (i, &fz) in frozen.iter().enumerate() {
            if fz {
                j.column_mut(i).fill(0.0);
            }
        }
        for r in rows..6 {
            j.row_mut(r).fill(0.0);
        }
        let lam2 = self.opts.damping * self.opts.damping;
        let mut a: Matrix6<f64> = &j * j.transpose();
        for k in 0..6 {
            a[(k, k)] += if k < rows { lam2 } else { 1.0 };
        }
        let mut rhs = *e;
        for k in rows..6 {
            rhs[k] = 0.0;
        }
        let y = match a.cholesky() {
            Some(c) => c.solve(&rhs),
            None => Vector6::zeros(),
        };
        let d = j.transpose() * y;
        dq[..n].copy_from_slice(d.as_slice());
    }

    fn norm(e: &Vector6<f64>, rows: usize) -> f64 {
        e.rows(0, rows).norm()
    }

    /// Solves one target from the seed in `q` (overwritten with the result).
    fn solve(&mut self, target: &Target, q: &mut [f64]) -> PointSolution {
        let n = self.chain.dof();
        let rows = target.rows();
        let opts = self.opts;
        let mut dq = vec![0.0; n];
        let mut trial = vec![0.0; n];
        let mut frozen = vec![false; n];
        let mut e = self.residual(target, q);
        let mut err = Self::norm(&e, rows);
        let mut iterations = 0u32;
        let done = |e: &Vector6<f64>| {
            e.fixed_rows::<3>(0).norm() <= opts.tol
                && (rows == 3 || e.fixed_rows::<3>(3).norm() <= opts.rot_tol)
        };
        while !done(&e) && (iterations as usize) < opts.max_iter {
            iterations += 1;
            frozen.fill(false);
            self.step(&e, rows, &frozen, &mut dq);
            // Freeze joints at a limit that the step pushes outward, then recompute.
            let mut any = false;
            for i in 0..n {
                let at_low = q[i] <= self.lower[i] && dq[i] < 0.0;
                let at_up = q[i] >= self.upper[i] && dq[i] > 0.0;
                if at_low || at_up {
                    frozen[i] = true;
                    any = true;
                }
            }
            if any {
                self.step(&e, rows, &frozen, &mut dq);
            }
            let big = dq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
            let mut alpha = if big > opts.max_step { opts.max_step / big } else { 1.0 };
            // Backtrack until the error decreases (a few halvings at most).
            let mut accepted = false;
            for _ in 0..8 {
                for i in 0..n {
                    trial[i] = (q[i] + alpha * dq[i]).clamp(self.lower[i], self.upper[i]);
                }
                let e_new = self.residual(target, &trial);
                let err_new = Self::norm(&e_new, rows);
                if err_new < err || done(&e_new) {
                    q.copy_from_slice(&trial);
                    e = e_new;
                    err = err_new;
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                // Stalled: leave the Jacobian at q for the diagnosis.
                e = self.residual(target, q);
                break;
            }
        }
        let error = e.fixed_rows::<3>(0).norm();
        let rot_error = if rows > 3 { e.fixed_rows::<3>(3).norm() } else { 0.0 };
        let failure = if done(&e) {
            None
        } else {
            let distance = (target.p - self.chain.reach_center).norm();
            let reach = self.chain.reach_radius;
            match self.diagnose(q, rows, err) {
                Reason::Singular { error, .. } if distance > 0.8 * reach => {
                    Some(Reason::Stretched { distance, reach, error })
                }
                r => Some(r),
            }
        };
        PointSolution { iterations, error, rot_error, failure }
    }

    /// Why the solver stalled at q (the Jacobian is current).
    fn diagnose(&self, q: &[f64], rows: usize, error: f64) -> Reason {
        let eps = 1e-9;
        let at_limit = q
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .position(|(&x, (&lo, &hi))| x <= lo + eps || x >= hi - eps);
        if let Some(joint) = at_limit {
            return Reason::JointLimit { joint, error };
        }
        let j = self.jac.rows(0, rows).into_owned();
        let jjt = &j * j.transpose();
        let smin = jjt.symmetric_eigenvalues().iter().fold(f64::INFINITY, |m, &v| m.min(v)).max(0.0).sqrt();
        if smin < 1e-3 {
            Reason::Singular { sigma_min: smin, error }
        } else {
            Reason::NotConverged { error }
        }
    }
}

fn check_rotation(arg: &str, r: &Matrix3<f64>) -> Result<()> {
    let ortho = (r.transpose() * r - Matrix3::identity()).abs().max();
    if ortho > 1e-6 || (r.determinant() - 1.0).abs() > 1e-6 {
        return Err(Error::invalid(
            arg,
            "is not a rotation matrix (orthonormal with determinant +1, within 1e-6)",
        ));
    }
    Ok(())
}

fn interpolate_rotation(a: &Matrix3<f64>, b: &Matrix3<f64>, s: f64) -> Matrix3<f64> {
    let w = log_rotation(&(a.transpose() * b));
    a * Rotation3::new(w * s).into_inner()
}

/// The checks of [`solve_path`]'s input: sizes, finite numbers, rotations, options.
fn check_path_input(
    chain: &Chain,
    points: &[[f64; 3]],
    orientation: &Orientation,
    q0: &[f64],
    opts: &IkOptions,
) -> Result<()> {
    let n = chain.dof();
    if q0.len() != n {
        return Err(Error::shape("q0", format!("({n},)"), format!("({},)", q0.len())));
    }
    check_finite("q0", q0, 1)?;
    check_finite("points", points.as_flattened(), 3)?;
    for (name, v) in [("tol", opts.tol), ("rot_tol", opts.rot_tol), ("max_jump", opts.max_jump)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid(name, format!("must be a finite number > 0, got {v}")));
        }
    }
    let damping_ok = opts.damping.is_finite() && opts.damping >= 0.0;
    if !(damping_ok && opts.max_step.is_finite() && opts.max_step > 0.0) {
        return Err(Error::invalid("damping", "damping must be ≥ 0 and max_step > 0"));
    }
    if opts.max_subdivision > 20 {
        return Err(Error::invalid("max_subdivision", "at most 20 (2^20 pieces per segment)"));
    }
    match orientation {
        Orientation::Fixed(r) => check_rotation("orientation", r)?,
        Orientation::PerPoint(rs) => {
            if rs.len() != points.len() {
                return Err(Error::shape(
                    "orientation",
                    format!("({}, 3, 3)", points.len()),
                    format!("({}, 3, 3)", rs.len()),
                ));
            }
            for (i, r) in rs.iter().enumerate() {
                check_finite("orientation", r.as_slice(), 1)?;
                check_rotation(&format!("orientation[{i}]"), r)?;
            }
        }
        Orientation::Axis(a) => {
            check_finite("orientation", a.as_slice(), 1)?;
            if (a.norm() - 1.0).abs() > 1e-6 {
                return Err(Error::invalid(
                    "orientation",
                    format!("the tool axis must be a unit vector (within 1e-6), its norm is {}", a.norm()),
                ));
            }
        }
        Orientation::Free => {}
    }
    Ok(())
}

/// Solves IK along `points` (base frame, m), starting from the seed `q0`.
///
/// # Arguments
/// * `points` – n target positions of the tool origin.
/// * `orientation` – [`Orientation::Free`] (position only), a fixed rotation, or one per point.
/// * `q0` – the seed (dof); also where the motion starts: the first target is approached
///   from fk(q0) by subdivision when needed. The jump bound does not apply to the first point.
///
/// # Returns
/// An [`IkPath`]; an unreachable point is reported in `failure`, not as an `Err`.
///
/// # Errors
/// Bad input: wrong sizes, non-finite numbers, rotations that are not rotations, bad options.
pub fn solve_path(
    chain: &Chain,
    points: &[[f64; 3]],
    orientation: &Orientation,
    q0: &[f64],
    opts: &IkOptions,
) -> Result<IkPath> {
    check_path_input(chain, points, orientation, q0, opts)?;
    let n = chain.dof();

    let lower: Vec<f64> = chain.joints.iter().map(|j| j.lower).collect();
    let upper: Vec<f64> = chain.joints.iter().map(|j| j.upper).collect();
    let continuous: Vec<bool> = chain.joints.iter().map(|j| j.kind == JointKind::Continuous).collect();
    let mut seed: Vec<f64> = q0
        .iter()
        .enumerate()
        .map(|(i, &v)| if continuous[i] { wrap_angle(v) } else { v.clamp(lower[i], upper[i]) })
        .collect();
    let mut solver = Solver { chain, opts, jac: Matrix6xX::zeros(n), lower, upper };

    let m = points.len();
    let mut out = IkPath {
        q: vec![f64::NAN; m * n],
        error: vec![f64::NAN; m],
        rot_error: vec![f64::NAN; m],
        iterations: vec![0; m],
        failure: None,
    };
    let home = {
        let mut jac = Matrix6xX::zeros(n);
        fk_jacobian_unchecked(chain, &seed, &mut jac)
    };
    let target_r = |i: usize| -> Option<Matrix3<f64>> {
        match orientation {
            Orientation::Free | Orientation::Axis(_) => None,
            Orientation::Fixed(r) => Some(*r),
            Orientation::PerPoint(rs) => Some(rs[i]),
        }
    };
    let axis = match orientation {
        Orientation::Axis(a) => Some(*a),
        _ => None,
    };
    let mut prev_p = home.p;
    let mut prev_r = home.r;
    let mut q = seed.clone();
    for (i, pt) in points.iter().enumerate() {
        let p = Vector3::from(*pt);
        let r = target_r(i);
        let distance = (p - chain.reach_center).norm();
        if distance > chain.reach_radius {
            out.failure = Some((i, Reason::OutOfReach { distance, reach: chain.reach_radius }));
            return Ok(out);
        }
        let mut last_failure = None;
        let mut solved = None;
        for depth in 0..=opts.max_subdivision {
            let pieces = 1usize << depth;
            q.copy_from_slice(&seed);
            let mut iters = 0u32;
            let mut result = None;
            let mut failed = None;
            for s in 1..=pieces {
                let frac = s as f64 / pieces as f64;
                let sub = Target {
                    p: prev_p + (p - prev_p) * frac,
                    r: r.as_ref().map(|rt| {
                        if s == pieces {
                            *rt
                        } else {
                            interpolate_rotation(&prev_r, rt, frac)
                        }
                    }),
                    // From the previous tool axis to the asked one, by the shortest turn.
                    axis: axis.map(|a| {
                        let z: Vector3<f64> = prev_r.column(2).into_owned();
                        if s == pieces {
                            a
                        } else {
                            Rotation3::new(axis_error(&z, &a) * frac) * z
                        }
                    }),
                };
                let before = q.clone();
                let sol = solver.solve(&sub, &mut q);
                iters += sol.iterations;
                for k in 0..n {
                    if continuous[k] {
                        q[k] = before[k] + wrap_angle(q[k] - before[k]);
                    }
                }
                if let Some(f) = sol.failure {
                    failed = Some(f);
                    break;
                }
                if i > 0 {
                    if let Some(jump) = max_jump(&before, &q, opts.max_jump) {
                        failed = Some(jump);
                        break;
                    }
                }
                if s == pieces {
                    result = Some(sol);
                }
            }
            match (result, failed) {
                (Some(sol), None) => {
                    solved = Some((sol, iters));
                    break;
                }
                (_, f) => last_failure = f,
            }
        }
        let Some((sol, iters)) = solved else {
            let reason = last_failure.unwrap_or(Reason::NotConverged { error: f64::NAN });
            out.failure = Some((i, reason));
            return Ok(out);
        };
        if i > 0 {
            if let Some(jump) = max_jump(&seed, &q, opts.max_jump) {
                out.failure = Some((i, jump));
                return Ok(out);
            }
        }
        out.q[i * n..(i + 1) * n].copy_from_slice(&q);
        out.error[i] = sol.error;
        out.rot_error[i] = sol.rot_error;
        out.iterations[i] = iters;
        seed.copy_from_slice(&q);
        prev_p = p;
        if let Some(rt) = r {
            prev_r = rt;
        } else if axis.is_some() {
            prev_r = fk_jacobian_unchecked(chain, &q, &mut solver.jac).r;
        }
    }
    Ok(out)
}

/// The largest joint change if it exceeds `bound`.
fn max_jump(a: &[f64], b: &[f64], bound: f64) -> Option<Reason> {
    let (joint, jump) = a
        .iter()
        .zip(b)
        .map(|(x, y)| (y - x).abs())
        .enumerate()
        .fold((0, 0.0), |m, (i, d)| if d > m.1 { (i, d) } else { m });
    (jump > bound).then_some(Reason::Jump { joint, jump, max_jump: bound })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::gen3;
    use crate::robot::kinematics::fk;

    fn home() -> Vec<f64> {
        [0.0, 15.0, 180.0, -130.0, 0.0, 55.0, 90.0].iter().map(|d: &f64| d.to_radians()).collect()
    }

    #[test]
    fn line_is_tracked() {
        let chain = gen3();
        let pts: Vec<[f64; 3]> = (0..50).map(|k| [0.45, -0.1 + 0.004 * k as f64, 0.35]).collect();
        let sol = solve_path(&chain, &pts, &Orientation::Free, &home(), &IkOptions::default()).unwrap();
        assert!(sol.failure.is_none(), "{:?}", sol.failure);
        for (i, p) in pts.iter().enumerate() {
            let f = fk(&chain, &sol.q[i * 7..(i + 1) * 7]).unwrap();
            assert!((f.p - Vector3::from(*p)).norm() < 1e-8);
        }
    }

    #[test]
    fn fixed_orientation_is_kept() {
        let chain = gen3();
        let r0 = fk(&chain, &home()).unwrap().r;
        let pts: Vec<[f64; 3]> = (0..20).map(|k| [0.45, 0.0, 0.40 - 0.005 * k as f64]).collect();
        let sol = solve_path(&chain, &pts, &Orientation::Fixed(r0), &home(), &IkOptions::default()).unwrap();
        assert!(sol.failure.is_none(), "{:?}", sol.failure);
        for i in 0..pts.len() {
            let f = fk(&chain, &sol.q[i * 7..(i + 1) * 7]).unwrap();
            assert!((f.r - r0).abs().max() < 1e-8);
        }
    }

    #[test]
    fn tool_axis_is_held_with_the_roll_free() {
        let chain = gen3();
        let a = Vector3::new(1.0, 0.0, -1.0).normalize();
        let pts: Vec<[f64; 3]> = (0..30).map(|k| [0.5, -0.1 + 0.007 * k as f64, 0.3]).collect();
        let sol = solve_path(&chain, &pts, &Orientation::Axis(a), &home(), &IkOptions::default()).unwrap();
        assert!(sol.failure.is_none(), "{:?}", sol.failure);
        let mut rolls = vec![];
        for (i, p) in pts.iter().enumerate() {
            let f = fk(&chain, &sol.q[i * 7..(i + 1) * 7]).unwrap();
            assert!((f.p - Vector3::from(*p)).norm() < 1e-8);
            let z: Vector3<f64> = f.r.column(2).into_owned();
            assert!(z.cross(&a).norm() < 1e-8 && z.dot(&a) > 0.0, "{z:?}");
            assert!((sol.rot_error[i] - z.cross(&a).norm().asin()).abs() < 1e-12);
            rolls.push(f.r.column(0).into_owned());
        }
        // The roll is not pinned: the tool x axis turns about z along the line.
        assert!((rolls[0] - rolls[29]).norm() > 1e-6);
        let bad = Orientation::Axis(Vector3::new(1.0, 1.0, 0.0));
        let err = solve_path(&chain, &pts, &bad, &home(), &IkOptions::default()).unwrap_err();
        assert!(err.to_string().contains("unit vector"), "{err}");
    }

    #[test]
    fn axis_error_turns_one_vector_onto_another() {
        let (x, z) = (Vector3::x(), Vector3::z());
        let w = axis_error(&z, &x);
        assert!((Rotation3::new(w) * z - x).norm() < 1e-15);
        assert!((axis_error(&z, &-z).norm() - PI).abs() < 1e-15);
        assert_eq!(axis_error(&x, &x), Vector3::zeros());
    }

    #[test]
    fn far_point_is_out_of_reach() {
        let chain = gen3();
        let pts = [[0.45, 0.0, 0.35], [0.46, 0.0, 0.35], [2.0, 0.0, 0.3]];
        let sol = solve_path(&chain, &pts, &Orientation::Free, &home(), &IkOptions::default()).unwrap();
        assert!(matches!(sol.failure, Some((2, Reason::OutOfReach { .. }))), "{:?}", sol.failure);
    }

    #[test]
    fn log_rotation_inverts_exp() {
        for w in
            [Vector3::new(1e-9, -2e-9, 0.0), Vector3::new(0.3, -1.2, 0.5), Vector3::new(0.0, 0.0, PI - 1e-9)]
        {
            let m = Rotation3::new(w).into_inner();
            assert!((log_rotation(&m) - w).norm() < 1e-12, "{w:?}");
        }
        assert_eq!(log_rotation(&Matrix3::identity()), Vector3::zeros());
    }

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
    }
}
