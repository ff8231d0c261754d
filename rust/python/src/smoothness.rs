//! The geometric metrics for Python: arc-length jerk J and max κ of many λ on one polygon.

use numpy::{PyArray1, PyReadonlyArrayDyn};
use opah_core::curve::{batch_smoothness as core_smoothness, Smoothness};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::cancel::{token, CancelToken};
use crate::convert::{batch_args, polygon_from};
use crate::error::to_py;

/// The columns of `batch_smoothness`, in order (Python's `opah.curve.SMOOTHNESS`).
pub const SMOOTHNESS_NAMES: [&str; 2] = ["arc_jerk", "max_curvature"];

/// batch_smoothness(control_points, shapes, domain, cancel=None) -> dict of (S,) arrays:
/// "arc_jerk" (J = ∫‖d³r/ds³‖² ds) and "max_curvature" (max κ over t ∈ [0, 1]). Releases the
/// GIL; a cancelled token raises Cancelled.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, domain, cancel=None))]
pub fn batch_smoothness<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
    cancel: Option<&CancelToken>,
) -> PyResult<Bound<'py, PyDict>> {
    let cancel = token(cancel);
    let (polygon, rows, domain) = batch_args(|| polygon_from(&control_points), &shapes, domain)?;
    let out = py.detach(|| core_smoothness(&polygon, rows, domain, &cancel)).map_err(to_py)?;
    smoothness_dict(py, &out)
}

/// The columns of `batch_smoothness` (and its per-polygon batch) as a dict of (S,) arrays.
pub fn smoothness_dict<'py>(py: Python<'py>, out: &[Smoothness]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(SMOOTHNESS_NAMES[0], PyArray1::from_vec(py, out.iter().map(|m| m.arc_jerk).collect()))?;
    d.set_item(SMOOTHNESS_NAMES[1], PyArray1::from_vec(py, out.iter().map(|m| m.max_curvature).collect()))?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(batch_smoothness, m)?)?;
    m.add("SMOOTHNESS_NAMES", PyTuple::new(m.py(), SMOOTHNESS_NAMES)?)?;
    Ok(())
}
