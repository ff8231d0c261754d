//! Whole-arm clearance for Python: the Rust half of opah.robot.arm_clearance.

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArrayDyn};
use opah_core::nalgebra::{Matrix3, Vector3};
use opah_core::robot::arm_clearance::{
    arm_clearance, default_max_evaluations, ArmMode, ArmModel, LinkCapsule, Motion, SceneFrame,
};
use opah_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{rows3, slice};
use crate::error::to_py;
use crate::robot::ChainCore;
use crate::scene::SceneCore;

/// ArmCore(chain, frames (k,), a (k, 3), b (k, 3), radius (k,)): a chain and its link capsules.
#[pyclass(module = "opah._core", frozen)]
pub struct ArmCore {
    inner: ArmModel,
}

#[pymethods]
impl ArmCore {
    #[new]
    fn new(
        chain: &ChainCore,
        frames: Vec<usize>,
        a: PyReadonlyArrayDyn<'_, f64>,
        b: PyReadonlyArrayDyn<'_, f64>,
        radius: PyReadonlyArrayDyn<'_, f64>,
    ) -> PyResult<Self> {
        let k = frames.len();
        let (a, b) = (rows3(&a, "a")?, rows3(&b, "b")?);
        let r = slice(&radius, "radius", &format!("({k},)"), |s| s == [k])?;
        if a.len() != k || b.len() != k {
            return Err(to_py(Error::shape("a, b", format!("({k}, 3)"), format!("({}, 3)", a.len()))));
        }
        let caps = (0..k).map(|i| LinkCapsule { frame: frames[i], a: a[i], b: b[i], radius: r[i] }).collect();
        Ok(ArmCore { inner: ArmModel::new(chain.inner.clone(), caps).map_err(to_py)? })
    }

    /// (k, dof) lever bounds (m/rad; 1 for prismatic joints).
    fn lever<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        PyArray2::from_vec2(py, self.inner.lever()).map_err(|e| to_py(Error::invalid("lever", e.to_string())))
    }

    /// (n, k, 2, 3): the capsules' segment end points in the base frame for q (n, dof).
    fn segments<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let dof = self.inner.chain().dof();
        let data = slice(&q, "q", &format!("(n, {dof})"), |s| s.len() == 2 && s[1] == dof)?;
        opah_core::error::check_finite("q", data, dof).map_err(to_py)?;
        let n = data.len() / dof;
        let k = self.inner.capsules().len();
        let mut out = Array3::<f64>::zeros((n, k, 6));
        for (i, row) in data.chunks_exact(dof).enumerate() {
            for c in 0..k {
                let (a, b) = self.inner.capsule_at(c, row);
                for j in 0..3 {
                    out[(i, c, j)] = a[j];
                    out[(i, c, 3 + j)] = b[j];
                }
            }
        }
        let out = out.into_shape_with_order((n, k * 2, 3)).expect("same size");
        Ok(out.into_pyarray(py))
    }

    /// clearance(t (m,), q (m, dof), qdd_bound (dof,) or None, scene, rotation (3, 3),
    /// offset (3,), scale, mode "min" | "margin", value, max_evaluations=None) -> one dict per
    /// capsule (distance, time, obstacle, lower_bound, bound_time, valid, capped, exact,
    /// evaluations; signed metres, seconds). Releases the GIL. Base → scene:
    /// x_scene = (rotation x + offset) / scale. max_evaluations: per capsule (default 4 m + 4096).
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (t, q, qdd_bound, scene, rotation, offset, scale, mode, value, max_evaluations=None))]
    fn clearance<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'_, f64>,
        q: PyReadonlyArrayDyn<'_, f64>,
        qdd_bound: Option<PyReadonlyArrayDyn<'_, f64>>,
        scene: &SceneCore,
        rotation: PyReadonlyArrayDyn<'_, f64>,
        offset: PyReadonlyArrayDyn<'_, f64>,
        scale: f64,
        mode: &str,
        value: f64,
        max_evaluations: Option<usize>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let dof = self.inner.chain().dof();
        let t = slice(&t, "t", "(m,)", |s| s.len() == 1)?;
        let q = slice(&q, "q", &format!("({}, {dof})", t.len()), |s| s == [t.len(), dof])?;
        let acc = match &qdd_bound {
            Some(a) => Some(slice(a, "qdd_bound", &format!("({dof},)"), |s| s == [dof])?),
            None => None,
        };
        let r = slice(&rotation, "rotation", "(3, 3)", |s| s == [3, 3])?;
        let p = slice(&offset, "offset", "(3,)", |s| s == [3])?;
        let frame = SceneFrame { r: Matrix3::from_row_slice(r), p: Vector3::new(p[0], p[1], p[2]), scale };
        let mode = match mode {
            "min" => ArmMode::Min { tolerance: value },
            "margin" => ArmMode::Margin { margin: value },
            other => {
                return Err(to_py(Error::invalid(
                    "mode",
                    format!("expected 'min' or 'margin', got {other:?}"),
                )))
            }
        };
        let scene = scene.inner.clone();
        let motion = Motion { t, q, qdd_bound: acc };
        let cap = max_evaluations.unwrap_or_else(|| default_max_evaluations(t.len()));
        let out =
            py.detach(|| arm_clearance(&self.inner, &motion, &scene, &frame, mode, cap)).map_err(to_py)?;
        out.into_iter()
            .map(|c| {
                let d = PyDict::new(py);
                d.set_item("distance", c.distance)?;
                d.set_item("time", c.time)?;
                d.set_item("obstacle", c.obstacle)?;
                d.set_item("lower_bound", c.lower_bound)?;
                d.set_item("bound_time", c.bound_time)?;
                d.set_item("valid", c.valid)?;
                d.set_item("capped", c.capped)?;
                d.set_item("exact", c.exact)?;
                d.set_item("evaluations", c.evaluations)?;
                Ok(d)
            })
            .collect()
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ArmCore>()?;
    Ok(())
}
