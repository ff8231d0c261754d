//! Serial arms for Python: the Rust half of opah.robot.Robot (FK, Jacobian, path IK).

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArrayDyn};
use opah_core::error::check_finite;
use opah_core::nalgebra;
use opah_core::robot::{
    fk_jacobian_unchecked, fk_unchecked, jacobian, solve_path, Chain, IkOptions, JointKind, JointSpec,
    Orientation,
};
use opah_core::Error;
use pyo3::prelude::*;

use crate::convert::{rows3, slice};
use crate::error::to_py;

/// The Rust half of opah.robot.Robot: a serial chain with fixed joints folded.
#[pyclass(module = "opah._core", frozen)]
pub struct ChainCore {
    pub(crate) inner: Chain,
}

/// A (n, dof) array of finite joint values, flat.
fn joint_rows<'a>(q: &'a PyReadonlyArrayDyn<'_, f64>, dof: usize) -> PyResult<&'a [f64]> {
    let data = slice(q, "q", &format!("(n, {dof})"), |s| s.len() == 2 && s[1] == dof)?;
    check_finite("q", data, dof).map_err(to_py)?;
    Ok(data)
}

fn vec3s(arr: &PyReadonlyArrayDyn<'_, f64>, arg: &str, m: usize) -> PyResult<Vec<[f64; 3]>> {
    let rows = rows3(arr, arg)?;
    if rows.len() != m {
        return Err(to_py(Error::shape(arg, format!("({m}, 3)"), format!("({}, 3)", rows.len()))));
    }
    Ok(rows.to_vec())
}

fn vec1(arr: &PyReadonlyArrayDyn<'_, f64>, arg: &str, m: usize) -> PyResult<Vec<f64>> {
    Ok(slice(arr, arg, &format!("({m},)"), |s| s == [m])?.to_vec())
}

#[pymethods]
impl ChainCore {
    /// ChainCore(kinds, xyz (m, 3), rpy (m, 3), axis (m, 3), lower (m,), upper (m,)), the joints
    /// in order from the base; kinds are URDF type names.
    #[new]
    fn new(
        kinds: Vec<String>,
        xyz: PyReadonlyArrayDyn<'_, f64>,
        rpy: PyReadonlyArrayDyn<'_, f64>,
        axis: PyReadonlyArrayDyn<'_, f64>,
        lower: PyReadonlyArrayDyn<'_, f64>,
        upper: PyReadonlyArrayDyn<'_, f64>,
    ) -> PyResult<Self> {
        let m = kinds.len();
        let xyz = vec3s(&xyz, "xyz", m)?;
        let rpy = vec3s(&rpy, "rpy", m)?;
        let axis = vec3s(&axis, "axis", m)?;
        let lower = vec1(&lower, "lower", m)?;
        let upper = vec1(&upper, "upper", m)?;
        let mut specs = Vec::with_capacity(m);
        for (i, k) in kinds.iter().enumerate() {
            let kind = JointKind::parse(k).ok_or_else(|| {
                to_py(Error::invalid(
                    format!("kinds[{i}]"),
                    format!("unknown joint type {k:?} (revolute, continuous, prismatic, fixed)"),
                ))
            })?;
            specs.push(JointSpec {
                kind,
                xyz: xyz[i],
                rpy: rpy[i],
                axis: axis[i],
                lower: lower[i],
                upper: upper[i],
            });
        }
        Ok(ChainCore { inner: Chain::new(&specs).map_err(to_py)? })
    }

    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// (center (3,), radius): a ball containing every reachable tool position.
    #[getter]
    fn reach<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, f64) {
        let c = self.inner.reach_center;
        (PyArray1::from_vec(py, vec![c[0], c[1], c[2]]), self.inner.reach_radius)
    }

    /// fk(q (n, dof)) -> (n, 4, 4) tool transforms in the base frame.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let dof = self.inner.dof();
        let data = joint_rows(&q, dof)?;
        let n = data.len() / dof.max(1);
        let chain = &self.inner;
        let flat = py.detach(|| {
            let mut flat = Vec::with_capacity(n * 16);
            for row in data.chunks_exact(dof) {
                flat.extend_from_slice(&fk_unchecked(chain, row).to_homogeneous());
            }
            flat
        });
        Ok(Array3::from_shape_vec((n, 4, 4), flat).expect("length matches").into_pyarray(py))
    }

    /// jacobian(q (dof,)) -> (6, dof): linear velocity rows 0–2, angular rows 3–5, base frame.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dof = self.inner.dof();
        let data = slice(&q, "q", &format!("({dof},)"), |s| s == [dof])?;
        let j = jacobian(&self.inner, data).map_err(to_py)?;
        let mut out = Array2::zeros((6, dof));
        for r in 0..6 {
            for c in 0..dof {
                out[(r, c)] = j[(r, c)];
            }
        }
        Ok(out.into_pyarray(py))
    }

    /// jacobians(q (n, dof)) -> (n, 6, dof).
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let dof = self.inner.dof();
        let data = joint_rows(&q, dof)?;
        let n = data.len() / dof.max(1);
        let mut out = Array3::zeros((n, 6, dof));
        let mut jac = nalgebra_jac(dof);
        for (i, row) in data.chunks_exact(dof).enumerate() {
            fk_jacobian_unchecked(&self.inner, row, &mut jac);
            for r in 0..6 {
                for c in 0..dof {
                    out[(i, r, c)] = jac[(r, c)];
                }
            }
        }
        Ok(out.into_pyarray(py))
    }

    /// ik(points (n, 3), q0 (dof,), mode, rotations (n|1, 3, 3) or None, options...)
    /// -> (q (n, dof), error (n,), rot_error (n,), iterations (n,), failed index or None, reason).
    /// mode: "free" | "fixed" (rotations[0] for every point) | "per_point" | "axis" (rotations
    /// is the tool z axis, (3,); the roll is free).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (points, q0, mode, rotations, tol, rot_tol, max_iter, max_jump, max_subdivision, damping, max_step))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArrayDyn<'py, f64>,
        q0: PyReadonlyArrayDyn<'py, f64>,
        mode: &str,
        rotations: Option<PyReadonlyArrayDyn<'py, f64>>,
        tol: f64,
        rot_tol: f64,
        max_iter: usize,
        max_jump: f64,
        max_subdivision: usize,
        damping: f64,
        max_step: f64,
    ) -> PyResult<IkOut<'py>> {
        let dof = self.inner.dof();
        let pts = rows3(&points, "points")?;
        let q0 = slice(&q0, "q0", &format!("({dof},)"), |s| s == [dof])?;
        let rots = |arr: &PyReadonlyArrayDyn<'py, f64>| -> PyResult<Vec<nalgebra::Matrix3<f64>>> {
            let d = slice(arr, "orientation", "(n, 3, 3)", |s| s.len() == 3 && s[1] == 3 && s[2] == 3)?;
            // Row-major input; nalgebra's from_row_slice reads it as such.
            Ok(d.chunks_exact(9).map(nalgebra::Matrix3::from_row_slice).collect())
        };
        let orientation = match (mode, rotations.as_ref()) {
            ("free", _) => Orientation::Free,
            ("fixed", Some(r)) => {
                let rs = rots(r)?;
                match rs.first() {
                    Some(r0) => Orientation::Fixed(*r0),
                    None => return Err(to_py(Error::shape("orientation", "(3, 3)", "(0, 3, 3)"))),
                }
            }
            ("per_point", Some(r)) => Orientation::PerPoint(rots(r)?),
            ("axis", Some(r)) => {
                let a = slice(r, "orientation", "(3,)", |s| s == [3])?;
                Orientation::Axis(nalgebra::Vector3::new(a[0], a[1], a[2]))
            }
            _ => return Err(to_py(Error::invalid("orientation", format!("bad mode {mode:?}")))),
        };
        let opts = IkOptions { tol, rot_tol, max_iter, max_jump, max_subdivision, damping, max_step };
        let chain = &self.inner;
        let sol = py.detach(|| solve_path(chain, pts, &orientation, q0, &opts)).map_err(to_py)?;
        let n = pts.len();
        let (index, reason) = match &sol.failure {
            Some((i, r)) => (Some(*i), r.describe()),
            None => (None, String::new()),
        };
        Ok((
            Array2::from_shape_vec((n, dof), sol.q).expect("length matches").into_pyarray(py),
            PyArray1::from_vec(py, sol.error),
            PyArray1::from_vec(py, sol.rot_error),
            Array1::from_vec(sol.iterations).into_pyarray(py),
            index,
            reason,
        ))
    }
}

type IkOut<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<u32>>,
    Option<usize>,
    String,
);

fn nalgebra_jac(dof: usize) -> nalgebra::Matrix6xX<f64> {
    nalgebra::Matrix6xX::zeros(dof)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ChainCore>()?;
    Ok(())
}
